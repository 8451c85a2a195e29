//! Code generation: the tape both back ends run, the cranelift JIT and the reference interpreter.

pub mod hoist;
pub mod interp;
pub mod jit;
pub mod libm;
pub mod tape;

#[cfg(test)]
mod tests;
