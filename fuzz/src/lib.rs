//! What the fuzz targets share: turning bytes into source text and running the compiler the way
//! `emtm check` runs it.

use emtm_compiler::ast;
use emtm_compiler::diag::{Diagnostics, FileId, SourceMap, render};
use emtm_compiler::pipeline::{self, CompileOptions, System};
use emtm_compiler::syntax;

/// Inputs longer than this are not compiled: a model this large is not what the fuzzer looks
/// for, and one execution must stay within the run's per-input timeout. The scaling tests
/// (`tests/scale.rs`) cover large models.
pub const MAX_SOURCE_BYTES: usize = 64 * 1024;

/// The fuzzer's bytes as source text: invalid UTF-8 becomes U+FFFD, as a lossy editor would
/// show it, so that inputs with stray bytes still reach the parser.
pub fn source_text(data: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(data)
}

/// A compilation of one in-memory file (imports: the standard library only).
pub struct Compilation {
    pub system: Option<System>,
    pub diags: Diagnostics,
    pub sources: SourceMap,
}

impl Compilation {
    /// The diagnostics as `emtm check` prints them (plain and coloured: both paths must
    /// handle every span).
    pub fn render(&self) -> String {
        let plain = render::render(&self.diags.items, &self.sources, false);
        let coloured = render::render(&self.diags.items, &self.sources, true);
        plain + &coloured
    }
}

/// Compile `source` as `emtm check` does (`model`: `--model`).
pub fn compile(source: &str, model: Option<String>) -> Compilation {
    let options = CompileOptions {
        model,
        ..CompileOptions::default()
    };
    let compiled = pipeline::compile_text("fuzz.emtm", source, &options);
    Compilation {
        system: compiled.system,
        diags: compiled.diags,
        sources: compiled.sources,
    }
}

/// The names of the models `source` declares, as the parser sees them.
pub fn model_names(source: &str) -> Vec<String> {
    let (file, _) = syntax::parse(FileId(0), source);
    file.items
        .iter()
        .filter_map(|item| match item {
            ast::TopItem::Model(m) => Some(m.name.name.clone()),
            _ => None,
        })
        .collect()
}
