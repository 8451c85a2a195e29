//! Numeric evaluation of expressions.
