//! Exact symbolic differentiation.
