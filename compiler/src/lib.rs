//! emtm-compiler: from `.emtm` text to a checked, derived and JIT-compiled model.
//!
//! The pipeline is the module list: [`syntax`] parses text into an [`ast`]; [`resolve`] loads the
//! files a model imports and the standard library; [`check`] binds every name use to its
//! declaration (the editor, [`ide`], answers from the same binding); [`lower`] flattens
//! components, checks the physical dimension of every expression ([`units`]) and builds the
//! mechanism and its expressions in the [`symbolic`] arena; [`symbolic::lagrange`] derives `M(q) q̈ = f`;
//! [`pipeline`] runs these stages in order; [`codegen`] turns the result into a
//! [`codegen::tape::Tape`] and then machine code, which [`compiled`] wraps as the runtime's
//! `Model`. Every stage reports problems as [`diag::Diagnostic`]s and keeps going.

pub mod ast;
pub mod check;
pub mod codegen;
pub mod compiled;
pub mod diag;
pub mod emit;
pub mod format;
pub mod ide;
pub mod lexicon;
pub mod lower;
pub mod pipeline;
pub mod resolve;
pub mod symbolic;
pub mod syntax;
pub mod units;
