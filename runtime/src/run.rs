//! One run of a model, as a value: the model and its inputs, the span, and the solver settings
//! ([`RunPlan`]) — and `emtm run`'s defaults for the settings a run does not give
//! ([`RunSettings`]).
//!
//! Every run of a model goes through a plan: the command line's, each Monte-Carlo sample's
//! (whose factors change the inputs), the benchmarks' and the tests'. Every failure, including
//! bad inputs, ends up in the run's result, so callers have a single place to look and always
//! get the samples that were computed.

use crate::error::InputError;
use crate::integrate::{Failure, Integrate, Observer, RunResult};
use crate::model::{Inputs, Model};
use crate::output::{Recorder, Solution};
use crate::solvers::{AbsoluteTolerance, Config, OutputGrid, Solver};
use crate::system::MechanicalSystem;

/// The end time of a run that gives none.
pub const DEFAULT_T_END: f64 = 10.0;

/// The relative tolerance of a run that gives none.
pub const DEFAULT_RTOL: f64 = 1e-6;

/// The settings of a run, each given or not. The resolved value of each is the given one, or
/// `emtm run`'s default: `t_end` 10 s, a row every `t_end / 1000`, `rtol` 1e-6 and `atol`
/// three digits below `rtol`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunSettings {
    /// End time, s.
    pub t_end: Option<f64>,
    /// Output interval, s.
    pub dt_out: Option<f64>,
    pub rtol: Option<f64>,
    /// The absolute tolerance of every state.
    pub atol: Option<f64>,
}

impl RunSettings {
    /// Each setting from `self` where given, else from `fallback` (the command line's over
    /// the model's `simulation` block).
    pub fn or(self, fallback: RunSettings) -> RunSettings {
        RunSettings {
            t_end: self.t_end.or(fallback.t_end),
            dt_out: self.dt_out.or(fallback.dt_out),
            rtol: self.rtol.or(fallback.rtol),
            atol: self.atol.or(fallback.atol),
        }
    }

    pub fn t_end(&self) -> f64 {
        self.t_end.unwrap_or(DEFAULT_T_END)
    }

    /// The given interval, else a thousand intervals over the run.
    pub fn dt_out(&self) -> f64 {
        self.dt_out.unwrap_or(self.t_end() / 1000.0)
    }

    pub fn rtol(&self) -> f64 {
        self.rtol.unwrap_or(DEFAULT_RTOL)
    }

    /// The given tolerance, else three digits below the relative one.
    pub fn atol(&self) -> f64 {
        self.atol.unwrap_or(self.rtol() * 1e-3)
    }

    /// The solver settings with the resolved tolerances and a row every [`Self::dt_out`],
    /// otherwise [`Config::adaptive`].
    pub fn config(&self) -> Config {
        self.config_with(AbsoluteTolerance::Scalar(self.atol()))
    }

    /// [`RunSettings::config`] with the absolute tolerance `atol` (per state, where the model
    /// or the command line gives states their own).
    pub fn config_with(&self, atol: AbsoluteTolerance) -> Config {
        Config::adaptive(self.rtol(), atol, OutputGrid::Interval(self.dt_out()))
    }
}

/// Everything one run needs: the model, its inputs, the end time (runs start at 0 from the
/// model's initial state) and the solver settings, whose output grid and event limits the
/// driver applies.
#[derive(Clone)]
pub struct RunPlan<'m> {
    pub model: &'m dyn Model,
    /// The parameters and the discrete values to start from.
    pub inputs: Inputs,
    pub t_end: f64,
    pub config: Config,
}

impl<'m> RunPlan<'m> {
    /// `model` at its [`Model::default_inputs`] until `t_end` with `config`.
    pub fn new(model: &'m dyn Model, t_end: f64, config: Config) -> RunPlan<'m> {
        RunPlan {
            model,
            inputs: model.default_inputs(),
            t_end,
            config,
        }
    }

    /// `model` at its default inputs with `settings`, resolved ([`RunSettings`]).
    pub fn from_settings(model: &'m dyn Model, settings: &RunSettings) -> RunPlan<'m> {
        RunPlan::new(model, settings.t_end(), settings.config())
    }

    /// The plan with the parameters `params` at the initial discrete values.
    pub fn with_params(self, params: &[f64]) -> RunPlan<'m> {
        let inputs = self.model.inputs(params);
        self.with_inputs(inputs)
    }

    /// The plan with the inputs `inputs`.
    pub fn with_inputs(self, inputs: Inputs) -> RunPlan<'m> {
        RunPlan { inputs, ..self }
    }

    /// The first-order system the run integrates; fails on inputs the model does not take.
    pub fn system(&self) -> Result<MechanicalSystem<'m>, InputError> {
        MechanicalSystem::new(self.model, &self.inputs)
    }

    /// Integrate with `solver` from the model's initial state, handing the rows and event
    /// records to `observer`.
    pub fn run(&self, solver: &mut dyn Solver, observer: &mut dyn Observer) -> RunResult {
        let mut system = match self.system() {
            Ok(system) => system,
            Err(error) => return Err(Box::new(Failure::before_start(error.into()))),
        };
        let y0 = system.initial_state();
        solver.integrate(&mut system, 0.0, &y0, self.t_end, &self.config, observer)
    }

    /// [`RunPlan::run`] into a [`Solution`]: `y`, the discrete values and the model's outputs
    /// on the output grid and at every event instant, and the event log.
    pub fn simulate(&self, solver: &mut dyn Solver) -> Solution {
        let mut recorder = Recorder::with_model_outputs(self.model);
        let result = self.run(solver, &mut recorder);
        recorder.finish(result)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::{DEFAULT_MAX_STEPS, Dopri5};
    use crate::test_models::HarmonicOscillator;

    #[test]
    fn settings_fill_what_is_not_given_with_the_defaults() {
        let none = RunSettings::default();
        assert_eq!(
            (none.t_end(), none.dt_out(), none.rtol(), none.atol()),
            (10.0, 10.0 / 1000.0, 1e-6, 1e-6 * 1e-3)
        );
        let command_line = RunSettings {
            t_end: Some(2.0),
            ..RunSettings::default()
        };
        let model = RunSettings {
            t_end: Some(5.0),
            rtol: Some(1e-8),
            ..RunSettings::default()
        };
        let merged = command_line.or(model);
        // atol is `rtol · 1e-3` as computed, which is not the literal 1e-11.
        let resolved = (
            merged.t_end(),
            merged.dt_out(),
            merged.rtol(),
            merged.atol(),
        );
        assert_eq!(resolved, (2.0, 2.0 / 1000.0, 1e-8, 1e-8 * 1e-3));
        let config = merged.config();
        assert_eq!(config.max_steps, DEFAULT_MAX_STEPS);
        assert_eq!(config.output, OutputGrid::Interval(0.002));
    }

    #[test]
    fn bad_inputs_fail_the_run_before_it_starts() {
        let plan = RunPlan::from_settings(&HarmonicOscillator, &RunSettings::default())
            .with_params(&[1.0, 1.0]);
        let solution = plan.simulate(&mut Dopri5::new());
        assert_eq!(solution.n_samples(), 0);
        assert!(matches!(
            solution.failure,
            Some(crate::error::SolveError::Input(InputError::Length {
                what: "parameters",
                expected: 4,
                found: 2
            }))
        ));
    }

    #[test]
    fn a_plan_runs_the_model_from_its_initial_state() {
        // ω = 1 from q = 1 at rest: q(t) = cos t.
        let plan = RunPlan::new(
            &HarmonicOscillator,
            3.0,
            Config::adaptive(1e-9, 1e-12, OutputGrid::Interval(0.5)),
        );
        let solution = plan.simulate(&mut Dopri5::new());
        assert!(solution.is_complete());
        assert_eq!(solution.times, [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
        for (k, &t) in solution.times.iter().enumerate() {
            let q = solution.y(k).expect("sample")[0];
            assert!((q - t.cos()).abs() < 1e-8, "q({t}) = {q}");
        }
    }
}
