//! emtm-runtime: integrates models that implement [`model::Model`].
//!
//! It never depends on the compiler: compiled models and hand-written ones meet the solvers
//! through the same trait.

pub mod model;
