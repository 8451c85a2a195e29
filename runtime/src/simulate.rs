//! One call from a model and parameter vector to a [`Solution`]: the path the CLI and Monte
//! Carlo runs take.
//!
//! Every failure, including bad parameters, ends up in [`Solution::failure`], so callers have a
//! single place to look and always get the samples that were computed.

use crate::integrate::{Failure, Integrate};
use crate::model::Model;
use crate::output::{Recorder, Solution};
use crate::solvers::{Config, Solver};
use crate::system::MechanicalSystem;

/// Integrate `model` with parameters `params` from its initial state at `t0` to `t_end`,
/// recording `y`, the discrete values and the model's outputs on `config.output` and at every
/// event instant, and the event log.
pub fn simulate_model(
    solver: &mut dyn Solver,
    model: &dyn Model,
    params: &[f64],
    t0: f64,
    t_end: f64,
    config: &Config,
) -> Solution {
    let mut recorder = Recorder::with_model_outputs(model);
    let mut system = match MechanicalSystem::new(model, &model.inputs(params)) {
        Ok(system) => system,
        Err(error) => {
            return recorder.finish(Err(Box::new(Failure::before_start(error.into()))));
        }
    };
    let y0 = system.initial_state();
    let result = solver.integrate(&mut system, t0, &y0, t_end, config, &mut recorder);
    recorder.finish(result)
}
