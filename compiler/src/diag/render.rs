//! Rendering diagnostics as text (the only user of codespan-reporting).
