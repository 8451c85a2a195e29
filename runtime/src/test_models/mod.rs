//! Hand-written problems with known solutions, for tests, benchmarks and doc examples.
//!
//! They are public (not `#[cfg(test)]`) because integration tests and criterion benches can
//! only use the crate's public API. Nothing else in the runtime depends on them.
//!
//! - [`first_order`]: plain [`crate::system::OdeSystem`]s (decay, the Arenstorf orbit).
//! - [`mechanical`]: [`crate::model::Model`]s in mass-matrix form (oscillators, a degenerating
//!   mass matrix, a force that turns NaN).
//! - [`cart_pendulum`]: a model with a coordinate-dependent mass matrix and exact
//!   derivatives for [`crate::model::Model::eval_jacobian`].
//! - [`stiff`]: the stiff problems of the Bari/Hairer test set (Robertson, HIRES, Van der
//!   Pol) with exact Jacobians, and a stiff linear system with a closed-form solution.
//! - [`hybrid`]: models with discrete variables and events (a bouncing ball, a two-mode
//!   decay, a sliding mode, events that trigger each other, and a builder for more).

pub mod cart_pendulum;
pub mod first_order;
pub mod hybrid;
pub mod mechanical;
pub mod stiff;

pub use cart_pendulum::CartPendulum;
pub use first_order::{Arenstorf, ExponentialDecay};
pub use hybrid::{BouncingBall, ScriptedModel};
pub use mechanical::{CoupledOscillators, DegeneratingMass, HarmonicOscillator, NanForceAfter};
pub use stiff::{Hires, ProtheroRobinson, Robertson, StiffLinear, VanDerPol};
