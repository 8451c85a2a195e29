//! Golden tests of the rendered diagnostics: every `tests/diagnostics/NAME.emtm` is compiled
//! through the whole pipeline and its report, rendered without colour, is compared with
//! `tests/diagnostics/NAME.diag`.
//!
//! Each source opens with a header comment `// code: CODE` naming the diagnostic it exists to
//! show; the harness checks that this code is reported, so a golden cannot silently drift into
//! showing some other error. An optional `// model: NAME` header selects a model, as
//! `--model NAME` does on the command line, and `// set: NAME=VALUE` headers override
//! parameters, as `--set` does.
//!
//! `EMTM_UPDATE_GOLDEN=1 cargo test --release --test integration diagnostics::` rewrites the `.diag` files;
//! review the diff before committing it.

use crate::common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use emtm_compiler::diag::{Code, Severity};
use emtm_compiler::pipeline::Override;
use emtm_compiler::units;

/// What a golden source declares about itself in its header comments.
struct Header {
    expected_code: Option<String>,
    model: Option<String>,
    overrides: Vec<Override>,
}

fn parse_header(source: &str) -> Header {
    let mut header = Header {
        expected_code: None,
        model: None,
        overrides: Vec::new(),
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
        } else if let Some(setting) = comment.strip_prefix("set:") {
            header.overrides.push(parse_override(setting));
        }
    }
    header
}

/// `NAME=VALUE` with a unit, e.g. `m_cargo=450 kg`.
fn parse_override(setting: &str) -> Override {
    let (name, value) = setting
        .split_once('=')
        .unwrap_or_else(|| panic!("`// set:{setting}`: expected NAME=VALUE"));
    let (number, unit) =
        units::parse_quantity(value.trim()).unwrap_or_else(|e| panic!("`// set:{setting}`: {e}"));
    Override {
        name: name.trim().to_owned(),
        value: number * unit.scale,
        dim: unit.dim,
    }
}

/// The outcome of compiling one golden source.
struct Outcome {
    rendered: String,
    codes: Vec<&'static str>,
}

fn compile_golden(file_name: &str, source: &str, header: Header) -> Outcome {
    // Only the diagnostics matter here; a golden that happens to compile is caught below
    // because it reports nothing.
    let compilation =
        common::compile_source_with(file_name, source, header.model, None, header.overrides);
    Outcome {
        rendered: compilation.rendered(),
        codes: compilation
            .diags
            .items
            .iter()
            .map(|d| d.code.as_str())
            .collect(),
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
        let expected_code = header.expected_code.clone();
        let outcome = compile_golden(&file_name, &source, header);

        if outcome.codes.is_empty() {
            failures.push(format!("{file_name}: reports no diagnostic"));
        }
        match &expected_code {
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
    let header = parse_header(
        "// code: unit-mismatch\n// model: B\n// set: k = 2 kN/m\nmodel A {}\n// code: other\n",
    );
    assert_eq!(header.expected_code.as_deref(), Some("unit-mismatch"));
    assert_eq!(header.model.as_deref(), Some("B"));
    assert_eq!(header.overrides.len(), 1);
    assert_eq!(header.overrides[0].name, "k");
    assert_eq!(header.overrides[0].value, 2000.0);
}

/// The codes documented in `spec/diagnostics.md` are exactly the compiler's codes, with the
/// same severities, and each has a golden file (file names start with their code), apart from
/// `internal-error`, which no model should cause.
#[test]
fn every_code_is_documented_with_its_severity_and_has_a_golden_file() {
    const WITHOUT_GOLDEN: [&str; 1] = ["internal-error"];
    let spec = std::fs::read_to_string(format!(
        "{}/spec/diagnostics.md",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("spec/diagnostics.md");
    // `| `code` | ...` or `| `code` (warning) | ...`; a code may have rows in two tables.
    let mut documented: BTreeMap<String, Severity> = BTreeMap::new();
    for rest in spec.lines().filter_map(|line| line.strip_prefix("| `")) {
        let Some((code, after)) = rest.split_once('`') else {
            continue;
        };
        let severity = match after.trim_start().split('|').next().map(str::trim) {
            Some("(warning)") => Severity::Warning,
            _ => Severity::Error,
        };
        documented.insert(code.to_owned(), severity);
    }
    let compiler: BTreeMap<String, Severity> = Code::ALL
        .iter()
        .map(|row| (row.text.to_owned(), row.severity))
        .collect();
    assert_eq!(
        documented, compiler,
        "spec/diagnostics.md and the compiler's code table differ"
    );

    let goldens: Vec<String> = golden_sources()
        .iter()
        .filter_map(|path| path.file_stem()?.to_str().map(str::to_owned))
        .collect();
    for code in documented.keys() {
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
            .keys()
            .any(|code| name == code || name.starts_with(&format!("{code}-")));
        assert!(is_documented, "golden `{name}` names no documented code");
    }
}
