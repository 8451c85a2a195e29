//! The symbolic engine: a hash-consed expression DAG, simplification, exact differentiation and
//! evaluation. Nothing here knows about syntax or units: inputs are SI numbers and variables.

pub mod diff;
pub mod eval;
pub mod expr;
pub mod jacobian;
pub mod lagrange;
pub mod print;
pub mod simplify;
pub mod solve;

#[cfg(test)]
mod tests;
