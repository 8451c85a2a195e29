//! Algebraic simplification beyond the constructors.
