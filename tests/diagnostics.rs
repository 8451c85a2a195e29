//! Golden tests of the rendered diagnostics: every `tests/diagnostics/NAME.emtm` is compiled
//! through the whole pipeline and its report, rendered without colour, is compared with
//! `tests/diagnostics/NAME.diag`.
//!
//! Each source opens with a header comment `// code: CODE` naming the diagnostic it exists to
//! show; the harness checks that this code is reported, so a golden cannot silently drift into
//! showing some other error. An optional `// model: NAME` header selects a model, as
//! `--model NAME` does on the command line.
//!
//! `EMTM_UPDATE_GOLDEN=1 cargo test --release --test diagnostics` rewrites the `.diag` files;
//! review the diff before committing it.

mod common;

use std::path::{Path, PathBuf};

/// What a golden source declares about itself in its header comments.
struct Header {
    expected_code: Option<String>,
    model: Option<String>,
}

fn parse_header(source: &str) -> Header {
    let mut header = Header {
        expected_code: None,
        model: None,
    };
    for line in source.lines() {
        let Some(comment) = line.trim().strip_prefix("//") else {
            break;
        };
        let comment = comment.trim();
        if let Some(code) = comment.strip_prefix("code:") {
            header.expected_code = Some(code.trim().to_owned());
        } else if let Some(model) = comment.strip_prefix("model:") {
            header.model = Some(model.trim().to_owned());
        }
    }
    header
}

/// The outcome of compiling one golden source.
struct Outcome {
    rendered: String,
    codes: Vec<&'static str>,
}

fn compile_golden(file_name: &str, source: &str, model: Option<String>) -> Outcome {
    // Only the diagnostics matter here; a golden that happens to compile is caught below
    // because it reports nothing.
    let compilation = common::compile_source(file_name, source, model, None);
    Outcome {
        rendered: compilation.rendered(),
        codes: compilation.diags.items.iter().map(|d| d.code).collect(),
    }
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/diagnostics")
}

fn golden_sources() -> Vec<PathBuf> {
    let dir = golden_dir();
    let entries =
        std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
    let mut paths: Vec<PathBuf> = entries
        .map(|entry| entry.expect("readable directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "emtm"))
        .collect();
    paths.sort();
    paths
}

#[test]
fn rendered_diagnostics_match_the_golden_files() {
    let update = std::env::var_os("EMTM_UPDATE_GOLDEN").is_some_and(|v| v == "1");
    let paths = golden_sources();
    assert!(!paths.is_empty(), "no golden sources in tests/diagnostics");

    let mut failures = Vec::new();
    for path in &paths {
        let file_name = path
            .file_name()
            .and_then(|n| n.to_str())
            .expect("golden file names are UTF-8")
            .to_owned();
        let source = std::fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        let header = parse_header(&source);
        let outcome = compile_golden(&file_name, &source, header.model);

        if outcome.codes.is_empty() {
            failures.push(format!("{file_name}: reports no diagnostic"));
        }
        match &header.expected_code {
            None => failures.push(format!("{file_name}: no `// code: CODE` header")),
            Some(code) if !outcome.codes.iter().any(|c| c == code) => failures.push(format!(
                "{file_name}: expected a diagnostic `{code}`, got {:?}",
                outcome.codes
            )),
            Some(_) => {}
        }

        let diag_path = path.with_extension("diag");
        if update {
            std::fs::write(&diag_path, &outcome.rendered)
                .unwrap_or_else(|e| panic!("cannot write {}: {e}", diag_path.display()));
            continue;
        }
        match std::fs::read_to_string(&diag_path) {
            Ok(expected) if expected == outcome.rendered => {}
            Ok(expected) => failures.push(format!(
                "{file_name}: rendering differs from {}\n--- expected\n{expected}--- actual\n{}",
                diag_path.display(),
                outcome.rendered
            )),
            Err(e) => failures.push(format!(
                "{file_name}: cannot read {} ({e}); run with EMTM_UPDATE_GOLDEN=1",
                diag_path.display()
            )),
        }
    }

    // Every .diag must belong to a source, so that a renamed golden leaves nothing stale.
    let dir = golden_dir();
    for entry in std::fs::read_dir(&dir).expect("golden directory is listable") {
        let path = entry.expect("readable directory entry").path();
        if path.extension().is_some_and(|ext| ext == "diag")
            && !path.with_extension("emtm").exists()
        {
            failures.push(format!("{}: no matching .emtm", path.display()));
        }
    }

    assert!(
        failures.is_empty(),
        "{} of {} golden files failed:\n\n{}",
        failures.len(),
        paths.len(),
        failures.join("\n\n")
    );
}

#[test]
fn header_names_the_code_and_the_model() {
    let header = parse_header("// code: unit-mismatch\n// model: B\nmodel A {}\n// code: other\n");
    assert_eq!(header.expected_code.as_deref(), Some("unit-mismatch"));
    assert_eq!(header.model.as_deref(), Some("B"));
}

/// The codes documented in `spec/diagnostics.md` are exactly the codes with a golden file
/// (file names start with their code), apart from the two the page names as exceptions.
#[test]
fn every_documented_code_has_a_golden_file_and_every_golden_is_documented() {
    const WITHOUT_GOLDEN: [&str; 2] = ["unknown-parameter", "internal-error"];
    let spec = std::fs::read_to_string(format!(
        "{}/spec/diagnostics.md",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("spec/diagnostics.md");
    let documented: std::collections::BTreeSet<String> = spec
        .lines()
        .filter_map(|line| line.strip_prefix("| `"))
        .filter_map(|rest| rest.split('`').next())
        .map(str::to_owned)
        .collect();
    assert!(documented.len() >= 40, "found only {documented:?}");
    let goldens: Vec<String> = golden_sources()
        .iter()
        .filter_map(|path| path.file_stem()?.to_str().map(str::to_owned))
        .collect();
    for code in &documented {
        let has_golden = goldens
            .iter()
            .any(|name| name == code || name.starts_with(&format!("{code}-")));
        assert!(
            has_golden || WITHOUT_GOLDEN.contains(&code.as_str()),
            "`{code}` is documented but has no golden file"
        );
    }
    for name in &goldens {
        let is_documented = documented
            .iter()
            .any(|code| name == code || name.starts_with(&format!("{code}-")));
        assert!(is_documented, "golden `{name}` names no documented code");
    }
}
