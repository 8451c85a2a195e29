//! Any bytes through what `emtm check` does: parse, load the library, lower, derive, check,
//! and render the diagnostics. Beyond not panicking: a file that does not compile says why
//! (at least one error), and every label points into its file.

#![no_main]

use emtm_fuzz::{MAX_SOURCE_BYTES, compile, source_text};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_SOURCE_BYTES {
        return;
    }
    let source = source_text(data);
    let compilation = compile(&source, None);
    assert!(
        compilation.system.is_some() || compilation.diags.has_errors(),
        "no model and no error"
    );
    for diagnostic in &compilation.diags.items {
        for label in &diagnostic.labels {
            let span = label.span;
            let file = compilation.sources.files().nth(span.file.0 as usize);
            let Some((_, file)) = file else {
                panic!("{}: label in unknown file {:?}", diagnostic.code, span.file);
            };
            assert!(
                span.start <= span.end && span.end as usize <= file.text.len(),
                "{}: label {}..{} outside {} ({} bytes)",
                diagnostic.code,
                span.start,
                span.end,
                file.name,
                file.text.len()
            );
        }
        let _line = emtm_compiler::diag::render::render_short(diagnostic, &compilation.sources);
    }
    let _text = compilation.render();
});
