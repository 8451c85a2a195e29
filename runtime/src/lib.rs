//! emtm-runtime: integrates models that implement [`model::Model`].
//!
//! It never depends on the compiler: compiled models and hand-written ones meet the solvers
//! through the same trait.
//!
//! The pieces, in the order data flows through them:
//!
//! - [`model::Model`]: `M(t, y) q̈ = f`, `x' = g`, as the compiler emits it.
//! - [`system::MechanicalSystem`] turns a model into a first-order [`system::OdeSystem`]
//!   (the model's own solve of `M q̈ = f` when it has one and it checks out, else a Cholesky
//!   solve, [`linalg`]).
//! - [`solvers`]: steppers (the explicit [`solvers::Dopri5`] and [`solvers::Dop853`], the
//!   implicit [`solvers::Radau5`] for stiff systems, which uses the system's Jacobian);
//!   [`solvers::select`] picks one by name or by a stiffness test.
//! - [`events`]: the model's time diagram — time, after and state events, their detection,
//!   location and firing, with the semantics spelled out.
//! - [`integrate`]: the one driver above both, which integrates any `OdeSystem` with any
//!   stepper and hands samples on the output grid to an [`integrate::Observer`].
//! - [`output::Recorder`] collects them (with the model's outputs) into an
//!   [`output::Solution`]; [`output::csv`] writes it.
//! - [`run::RunPlan`] runs that whole chain for one model, its inputs, a span and solver
//!   settings; [`run::RunSettings`] fills in `emtm run`'s defaults for the settings not given.
//!
//! Failures are values ([`error`]): a failed run still returns the samples computed before it,
//! with a [`error::SolveError`] that names the time and state.
//!
//! ```
//! use emtm_runtime::run::RunPlan;
//! use emtm_runtime::solvers::{Config, Dopri5, OutputGrid};
//! use emtm_runtime::test_models::HarmonicOscillator;
//!
//! // mass 2, stiffness 8 (so ω = 2), q0 = 1, v0 = 0
//! let config = Config::adaptive(1e-8, 1e-10, OutputGrid::Interval(0.5));
//! let plan = RunPlan::new(&HarmonicOscillator, 3.0, config).with_params(&[2.0, 8.0, 1.0, 0.0]);
//! let solution = plan.simulate(&mut Dopri5::new());
//! assert!(solution.is_complete());
//! let q_end = solution.last_y().expect("samples were recorded")[0];
//! assert!((q_end - (2.0 * 3.0_f64).cos()).abs() < 1e-6);
//! ```

pub mod error;
pub mod events;
pub mod integrate;
pub mod linalg;
pub mod model;
pub mod monte_carlo;
pub mod output;
pub mod run;
pub mod solvers;
pub mod system;
pub mod test_models;
