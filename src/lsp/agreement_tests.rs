//! The editor's diagnostics against `emtm check`'s, for every model file of the repository
//! (`examples/`, `stdlib/`, `tests/`) and every `emtm` block of `spec/`: the same diagnostics
//! in the same order and at the same places, `no-model` aside (an editor does not flag a file
//! of components). Both come from `emtm_compiler::pipeline::check`; this checks that the two
//! ways in (a path on the command line read by `FsLoader`, a document's text and URI read
//! through the open documents) give it the same file, options and imports.

use std::path::{Path, PathBuf};

use clap::Parser as _;
use emtm_compiler::diag;
use emtm_compiler::ide::lines::LineIndex;
use lsp_types::{DiagnosticSeverity, NumberOrString};

use super::check::{check, shown_in_editor};
use super::documents::Documents;
use super::uri;
use crate::cli::{Cli, Command};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[path = "../../compiler/src/syntax/model_files.rs"]
mod model_files;

fn model_files() -> Vec<PathBuf> {
    model_files::model_files(&root())
}

/// Every ```` ```emtm ```` block of the spec chapters, written to files of their own under
/// `dir`.
fn spec_blocks(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut chapters: Vec<PathBuf> = std::fs::read_dir(root().join("spec"))
        .expect("spec/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    chapters.sort();
    for chapter in chapters {
        let text = std::fs::read_to_string(&chapter).expect("chapter");
        let stem = chapter
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("spec");
        let mut body: Option<Vec<&str>> = None;
        for line in text.lines() {
            let trimmed = line.trim();
            match body.take() {
                None => {
                    let info = trimmed.strip_prefix("```").unwrap_or_default();
                    if info.split(',').next().map(str::trim) == Some("emtm") {
                        body = Some(Vec::new());
                    }
                }
                Some(lines) if trimmed == "```" => {
                    let path = dir.join(format!("{stem}-{}.emtm", files.len()));
                    std::fs::write(&path, lines.join("\n")).expect("write a block");
                    files.push(path);
                }
                Some(mut lines) => {
                    lines.push(line);
                    body = Some(lines);
                }
            }
        }
    }
    files
}

/// How many diagnostics the editor shows for the file at `path`, or where it and `emtm check`
/// differ.
fn compare(path: &Path) -> Result<usize, String> {
    let what = path.display();
    let args = Cli::try_parse_from(["emtm", "check", &path.display().to_string()])
        .map_err(|e| format!("{what}: {e}"))?;
    let Command::Check(args) = args.command else {
        return Err(format!("{what}: not parsed as `emtm check`"));
    };
    let (_, sources, diags) = crate::run::diagnose(&args).map_err(|e| format!("{what}: {e}"))?;
    let expected: Vec<&diag::Diagnostic> =
        diags.items.iter().filter(|d| shown_in_editor(d)).collect();

    let text = crate::load::read_text(path).map_err(|e| format!("{what}: {e}"))?;
    let uri = uri::from_path(path).ok_or_else(|| format!("{what}: no file URI"))?;
    let shown = check(&uri, &text, &Documents::default()).diagnostics;

    if shown.len() != expected.len() {
        let codes = |c: Vec<String>| c.join(", ");
        return Err(format!(
            "{what}: emtm check reports [{}], the editor [{}]",
            codes(
                expected
                    .iter()
                    .map(|d| d.code.as_str().to_owned())
                    .collect()
            ),
            codes(
                shown
                    .iter()
                    .map(|d| match &d.code {
                        Some(NumberOrString::String(s)) => s.clone(),
                        _ => String::new(),
                    })
                    .collect()
            )
        ));
    }
    let index = LineIndex::new(&text);
    for (d, e) in expected.iter().zip(&shown) {
        let code = Some(NumberOrString::String(d.code.as_str().to_owned()));
        let severity = match d.severity {
            diag::Severity::Error => DiagnosticSeverity::ERROR,
            diag::Severity::Warning => DiagnosticSeverity::WARNING,
        };
        let primary = d.labels.iter().find(|l| l.primary).or(d.labels.first());
        let in_root =
            primary.is_some_and(|l| sources.get(l.span.file).name == path.display().to_string());
        let same_text = if in_root {
            e.message.starts_with(&d.message)
        } else {
            e.message.contains(&d.message)
        };
        let same_place = match primary {
            Some(label) if in_root => {
                let p = index.position(&text, label.span.start as usize);
                (e.range.start.line, e.range.start.character) == (p.line, p.character)
            }
            _ => true,
        };
        if e.code != code || e.severity != Some(severity) || !same_text || !same_place {
            return Err(format!(
                "{what}: emtm check reports\n{d:#?}\nthe editor\n{e:#?}"
            ));
        }
    }
    Ok(shown.len())
}

#[test]
fn the_editor_reports_what_emtm_check_reports() {
    let dir = std::env::temp_dir().join(format!("emtm-agreement-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let files: Vec<PathBuf> = model_files().into_iter().chain(spec_blocks(&dir)).collect();
    let mut failures = Vec::new();
    let mut with_diagnostics = 0;
    for path in &files {
        match compare(path) {
            Ok(0) => {}
            Ok(_) => with_diagnostics += 1,
            Err(failure) => failures.push(failure),
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    // 283 model files and 49 spec examples when this was written.
    assert!(files.len() > 300, "only {} files", files.len());
    // The goldens of tests/diagnostics alone report something in more than 150 files.
    assert!(
        with_diagnostics > 150,
        "only {with_diagnostics} files report anything"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
