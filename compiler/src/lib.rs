//! emtm-compiler: from `.emtm` text to a checked, derived and JIT-compiled model.
//!
//! The pipeline is the module list: [`syntax`] parses text into an [`ast`]; [`resolve`] expands
//! imports and components and binds names; [`check`] infers physical units; [`lower`] builds the
//! mechanical model and its expressions in the [`symbolic`] arena; [`symbolic::lagrange`]
//! derives `M(q) q̈ = f`; [`codegen`] turns the result into a [`codegen::tape::Tape`] and then
//! machine code. Every stage reports problems as [`diag::Diagnostic`]s and keeps going.

pub mod ast;
pub mod codegen;
pub mod compiled;
pub mod diag;
pub mod lower;
pub mod pipeline;
pub mod resolve;
pub mod symbolic;
pub mod syntax;
pub mod units;
