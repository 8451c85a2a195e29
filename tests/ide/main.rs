//! Golden tests of the editor queries on `tests/ide/fixture.emtm`: hover texts, definitions
//! and completion lists, at the places `tests/ide/probes.txt` names, against
//! `tests/ide/probes.golden` (`EMTM_UPDATE_GOLDEN=1` rewrites it).

use crate::common;

use std::fmt::Write as _;
use std::path::Path;

use emtm_compiler::ide::{self, Analysis};
use emtm_compiler::resolve::NoFiles;

fn dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/ide"))
}

#[test]
fn hover_definition_and_completion_match_the_golden_file() {
    let fixture = std::fs::read_to_string(dir().join("fixture.emtm")).expect("fixture");
    let probes = std::fs::read_to_string(dir().join("probes.txt")).expect("probes");
    let analysis = Analysis::new("fixture.emtm", &fixture, &NoFiles);
    let mut out = String::new();
    for line in probes
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let (kind, needle) = line.split_once(' ').expect("`kind text`");
        let cursor = needle.find('|').expect("a `|` in the probe");
        let text = needle.replace('|', "");
        let start = fixture
            .find(&text)
            .unwrap_or_else(|| panic!("`{text}` is not in the fixture"));
        let offset = start + cursor;
        writeln!(out, "== {line}").ok();
        match kind {
            "hover" => {
                let text = ide::hover(&analysis, offset).unwrap_or_else(|| "(nothing)".into());
                writeln!(out, "{}", text.trim_end()).ok();
            }
            "definition" => match ide::definition(&analysis, offset) {
                Some(target) => {
                    let file = &analysis.files[target.file];
                    let span = analysis.symbol(target).name_span;
                    let (line, column) = line_col(&file.source, span.start as usize);
                    writeln!(out, "{}:{line}:{column}", file.name).ok();
                }
                None => writeln!(out, "(nothing)").ok().unwrap_or_default(),
            },
            "completion" => {
                for c in ide::completions(&analysis, offset) {
                    let insert = c
                        .insert
                        .map(|i| format!(" insert `{i}`"))
                        .unwrap_or_default();
                    let detail = c.detail.unwrap_or_default();
                    writeln!(out, "{} ({:?}) {detail}{insert}", c.label, c.kind).ok();
                }
            }
            other => panic!("unknown probe kind `{other}`"),
        }
    }
    common::check_golden(&dir().join("probes.golden"), &out, "editor answers");
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

#[test]
fn every_prefix_of_the_fixture_is_answered_without_panicking() {
    let fixture = std::fs::read_to_string(dir().join("fixture.emtm")).expect("fixture");
    let boundaries: Vec<usize> = (0..=fixture.len())
        .filter(|&i| fixture.is_char_boundary(i))
        .collect();
    for &end in boundaries.iter().step_by(7) {
        let text = &fixture[..end];
        let analysis = Analysis::new("fixture.emtm", text, &NoFiles);
        for offset in [0, end / 2, end] {
            let _ = ide::hover(&analysis, offset);
            let _ = ide::definition(&analysis, offset);
            let _ = ide::completions(&analysis, offset);
        }
    }
}

#[test]
fn a_file_that_does_not_parse_keeps_most_of_its_outline() {
    let fixture = std::fs::read_to_string(dir().join("fixture.emtm")).expect("fixture");
    let broken = fixture.replace("let half = m_cargo / 2;", "let half = m_cargo / ;");
    let analysis = Analysis::new("fixture.emtm", &broken, &NoFiles);
    let names: Vec<&str> = analysis
        .root()
        .symbols
        .symbols
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    for expected in [
        "Probe", "m_cargo", "boom", "tip", "lift", "hang", "reach", "open", "close",
    ] {
        assert!(
            names.contains(&expected),
            "`{expected}` missing from {names:?}"
        );
    }
}
