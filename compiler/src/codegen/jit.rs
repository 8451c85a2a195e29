//! Cranelift JIT of a tape.
