//! Tests of the symbolic engine.
