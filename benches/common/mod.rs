//! What the benchmark binaries share: compiling an in-memory model the way `emtm` does. Runs
//! are configured as `emtm run` configures them by the runtime's `Config::adaptive` and
//! `RunSettings`.

#![allow(dead_code, reason = "each benchmark uses a different subset")]

use emtm_compiler::diag::{Diagnostics, SourceMap};
use emtm_compiler::pipeline::{self, CompileOptions, System, Timings};
use emtm_compiler::resolve::NoFiles;

/// Compile `source` as the root file `name` (imports: the standard library only), recording
/// the stage times in `timings`; panics with the rendered diagnostics if it does not compile.
pub fn compile_system(name: &str, source: &str, timings: &mut Timings) -> System {
    compile_model(name, source, None, timings)
}

/// [`compile_system`] for the model `model` of a file that declares several.
pub fn compile_model(
    name: &str,
    source: &str,
    model: Option<&str>,
    timings: &mut Timings,
) -> System {
    let mut sources = SourceMap::default();
    let root = sources.add(name, source);
    let options = CompileOptions {
        model: model.map(str::to_string),
        overrides: Vec::new(),
        simplify: true,
        form: None,
    };
    let mut diags = Diagnostics::default();
    let system = pipeline::compile(&mut sources, root, &NoFiles, &options, &mut diags, timings);
    system.unwrap_or_else(|| {
        panic!(
            "{name} does not compile:\n{}",
            emtm_compiler::diag::render::render(&diags.items, &sources, false)
        )
    })
}
