//! The whole compiler must turn any input into diagnostics or a model, never a panic.
//!
//! A property test mutates the example models and the golden diagnostic sources (delete,
//! duplicate or swap tokens and lines, extreme numbers, other units, renamed identifiers), runs
//! `pipeline::compile`, and when that succeeds also builds the interpreted model and evaluates
//! its dynamics once at the initial state. Each step runs under `catch_unwind`, so a failure
//! names the step and prints the offending source in full.
//!
//! The seed is fixed so that a failure reproduces; `EMTM_PROPTEST_CASES` scales the number of
//! cases (the default keeps the test within a few seconds in release). A hang or an exhausted
//! memory cannot be caught by `catch_unwind`; `EMTM_FUZZ_TRACE=1` prints every case before it
//! runs, so the last one printed is the culprit.

mod common;

use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_runtime::model::Model;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

const DEFAULT_CASES: u32 = 300;

/// Replacement numbers that probe overflow, zero division and odd literal forms.
const NUMBERS: &[&str] = &[
    "0", "-1", "1", "1e308", "1e309", "1e-320", "0.0", "-0", "1e", "NaN", "inf", "9e99999", "00",
    "1.5e-7",
];

/// Units of every common dimension, plus a few that do not exist or are malformed.
const UNITS: &[&str] = &[
    "m", "kg", "s", "N", "rad", "deg", "N*m", "m/s^2", "kg*m^2", "rpm", "MPa", "mm", "1/s", "m^-2",
    "m^127", "m^128", "km/h", "furlong", "kg*", "s^-",
];

/// Identifiers that collide with builtins, keywords and reserved names.
const IDENTS: &[&str] = &[
    "x", "world", "time", "pi", "sin", "der", "pos", "rate", "length", "b", "q", "model", "origin",
    "com", "mass", "axis", "init", "_",
];

/// One edit to a source text; positions are reduced modulo the current length when applied.
#[derive(Clone, Debug)]
enum Mutation {
    DeleteToken(usize),
    DuplicateToken(usize),
    SwapTokens(usize, usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    ReplaceNumber(usize, usize),
    ReplaceUnit(usize, usize),
    RenameIdent(usize, usize),
    TruncateAt(usize),
}

fn mutation_strategy() -> impl Strategy<Value = Mutation> {
    let any_pos = any::<usize>();
    prop_oneof![
        any_pos.prop_map(Mutation::DeleteToken),
        any_pos.prop_map(Mutation::DuplicateToken),
        (any_pos, any_pos).prop_map(|(a, b)| Mutation::SwapTokens(a, b)),
        any_pos.prop_map(Mutation::DeleteLine),
        any_pos.prop_map(Mutation::DuplicateLine),
        (any_pos, any_pos).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (any_pos, 0..NUMBERS.len()).prop_map(|(a, b)| Mutation::ReplaceNumber(a, b)),
        (any_pos, 0..UNITS.len()).prop_map(|(a, b)| Mutation::ReplaceUnit(a, b)),
        (any_pos, 0..IDENTS.len()).prop_map(|(a, b)| Mutation::RenameIdent(a, b)),
        any_pos.prop_map(Mutation::TruncateAt),
    ]
}

/// What kind of text a token is, so that mutations can pick numbers, units or names.
#[derive(Clone, Copy, PartialEq, Eq)]
enum TokenKind {
    Number,
    Word,
    Punct,
}

/// A crude lexer: numbers, words and single punctuation characters with their byte ranges. It
/// only needs to find plausible edit points, not to agree with the real grammar.
fn tokens(text: &str) -> Vec<(usize, usize, TokenKind)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let kind = if c.is_ascii_digit() {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'.') {
                i += 1;
            }
            TokenKind::Number
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            TokenKind::Word
        } else {
            // Step over a whole UTF-8 character so that edits keep the text valid.
            i += text[i..].chars().next().map_or(1, char::len_utf8);
            TokenKind::Punct
        };
        out.push((start, i, kind));
    }
    out
}

/// Words that directly follow a number, a `]` or a `:`: the unit positions.
fn unit_tokens(text: &str) -> Vec<(usize, usize)> {
    let all = tokens(text);
    all.windows(2)
        .filter(|w| {
            w[1].2 == TokenKind::Word
                && (w[0].2 == TokenKind::Number || matches!(&text[w[0].0..w[0].1], "]" | ":"))
        })
        .map(|w| (w[1].0, w[1].1))
        .collect()
}

fn replace_range(text: &str, start: usize, end: usize, with: &str) -> String {
    format!("{}{with}{}", &text[..start], &text[end..])
}

fn apply(text: &str, mutation: &Mutation) -> String {
    let all = tokens(text);
    let pick = |list: &[(usize, usize)], k: usize| list.get(k % list.len().max(1)).copied();
    let spans_of = |kind: Option<TokenKind>| -> Vec<(usize, usize)> {
        all.iter()
            .filter(|t| kind.is_none_or(|k| t.2 == k))
            .map(|t| (t.0, t.1))
            .collect()
    };
    let lines: Vec<&str> = text.lines().collect();
    let n_lines = lines.len().max(1);
    match *mutation {
        Mutation::DeleteToken(k) => match pick(&spans_of(None), k) {
            Some((s, e)) => replace_range(text, s, e, ""),
            None => text.to_owned(),
        },
        Mutation::DuplicateToken(k) => match pick(&spans_of(None), k) {
            Some((s, e)) => replace_range(text, s, s, &format!("{} ", &text[s..e])),
            None => text.to_owned(),
        },
        Mutation::SwapTokens(a, b) => {
            let spans = spans_of(None);
            match (pick(&spans, a), pick(&spans, b)) {
                (Some(x), Some(y)) if x != y => {
                    let (first, second) = if x.0 < y.0 { (x, y) } else { (y, x) };
                    format!(
                        "{}{}{}{}{}",
                        &text[..first.0],
                        &text[second.0..second.1],
                        &text[first.1..second.0],
                        &text[first.0..first.1],
                        &text[second.1..]
                    )
                }
                _ => text.to_owned(),
            }
        }
        Mutation::DeleteLine(k) => {
            let mut v = lines.clone();
            if !v.is_empty() {
                v.remove(k % n_lines);
            }
            v.join("\n")
        }
        Mutation::DuplicateLine(k) => {
            let mut v = lines.clone();
            if !v.is_empty() {
                let i = k % n_lines;
                v.insert(i, lines[i]);
            }
            v.join("\n")
        }
        Mutation::SwapLines(a, b) => {
            let mut v = lines.clone();
            if !v.is_empty() {
                v.swap(a % n_lines, b % n_lines);
            }
            v.join("\n")
        }
        Mutation::ReplaceNumber(k, n) => match pick(&spans_of(Some(TokenKind::Number)), k) {
            Some((s, e)) => replace_range(text, s, e, NUMBERS[n]),
            None => text.to_owned(),
        },
        Mutation::ReplaceUnit(k, u) => match pick(&unit_tokens(text), k) {
            Some((s, e)) => replace_range(text, s, e, UNITS[u]),
            None => text.to_owned(),
        },
        Mutation::RenameIdent(k, name) => match pick(&spans_of(Some(TokenKind::Word)), k) {
            Some((s, e)) => replace_range(text, s, e, IDENTS[name]),
            None => text.to_owned(),
        },
        Mutation::TruncateAt(k) => {
            let mut cut = k % (text.len() + 1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
    }
}

/// The example models and the golden diagnostic sources.
fn seed_sources() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in ["examples", "tests/diagnostics"] {
        let entries =
            std::fs::read_dir(root.join(dir)).unwrap_or_else(|e| panic!("cannot list {dir}: {e}"));
        let mut paths: Vec<_> = entries
            .map(|entry| entry.expect("readable directory entry").path())
            .filter(|p| p.extension().is_some_and(|ext| ext == "emtm"))
            .collect();
        paths.sort();
        for path in paths {
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
            out.push((path.display().to_string(), text));
        }
    }
    out
}

/// Whether the rendered golden beside the source `name` holds warnings and no error.
fn golden_shows_only_warnings(name: &str) -> bool {
    let golden = Path::new(name).with_extension("diag");
    std::fs::read_to_string(golden)
        .is_ok_and(|text| text.contains("warning[") && !text.contains("error["))
}

/// How far the cases got, so that the test can tell whether the back end was exercised at all.
#[derive(Default)]
struct Reached {
    compiled: AtomicUsize,
    evaluated: AtomicUsize,
}

/// Compile, build and evaluate once; `Err` names the step that panicked.
fn run_whole_pipeline(source: &str, reached: &Reached) -> Result<(), String> {
    let step = |name: &str, f: &mut dyn FnMut()| {
        panic::catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_else(|| "non-string panic".to_owned());
            format!("{name} panicked: {message}")
        })
    };

    let mut system = None;
    step("pipeline::compile", &mut || {
        let compilation = common::compile_source("fuzz.emtm", source, None, None);
        // Rendering is part of what a user sees; it must not panic on any span either.
        let _text = compilation.rendered();
        system = compilation.system;
    })?;
    let Some(system) = system else {
        return Ok(());
    };
    reached.compiled.fetch_add(1, Ordering::Relaxed);

    let mut model = None;
    step("CompiledModel::build", &mut || {
        model = CompiledModel::build(&system, Backend::Interpreter).ok();
    })?;
    let Some(model) = model else {
        return Ok(());
    };

    step("eval_dynamics", &mut || {
        let dims = model.dims();
        let p = model.default_prepared();
        let mut y0 = vec![0.0; dims.n_y()];
        model.initial_state(&p, &mut y0);
        let mut out = vec![0.0; dims.n_dynamics()];
        model.eval_dynamics(0.0, &y0, &p, &mut out);
    })?;
    reached.evaluated.fetch_add(1, Ordering::Relaxed);
    Ok(())
}

fn case_count() -> u32 {
    std::env::var("EMTM_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

#[test]
fn mutated_sources_never_panic_the_compiler() {
    let seeds = seed_sources();
    assert!(seeds.len() > 4, "expected the examples and golden sources");

    // The default hook would print every caught panic; the report below is enough.
    let default_hook = panic::take_hook();
    panic::set_hook(Box::new(|_| {}));

    let config = Config {
        cases: case_count(),
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[0x5e; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    // Half of the cases start from an example, which compiles, so that mutations also reach
    // the derivation, code generation and evaluation; the rest start from a golden source.
    let n_examples = seeds
        .iter()
        .filter(|(name, _)| name.contains("examples"))
        .count();
    let seed_choice = prop_oneof![0..n_examples, n_examples..seeds.len()];
    let strategy = (
        seed_choice,
        proptest::collection::vec(mutation_strategy(), 1..4),
    );
    let reached = Reached::default();
    let trace = std::env::var_os("EMTM_FUZZ_TRACE").is_some_and(|v| v == "1");
    let result = runner.run(&strategy, |(seed_idx, mutations)| {
        let mut text = seeds[seed_idx].1.clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        if trace {
            eprintln!("--- case from {}\n{text}", seeds[seed_idx].0);
        }
        if let Err(why) = run_whole_pipeline(&text, &reached) {
            return Err(TestCaseError::fail(format!(
                "{why}\nseed file: {}\nmutations: {mutations:?}\n--- source\n{text}\n---",
                seeds[seed_idx].0
            )));
        }
        Ok(())
    });

    panic::set_hook(default_hook);
    if let Err(e) = result {
        panic!("{e}");
    }
    let cases = case_count() as usize;
    let evaluated = reached.evaluated.load(Ordering::Relaxed);
    eprintln!(
        "{cases} cases: {} compiled, {evaluated} evaluated",
        reached.compiled.load(Ordering::Relaxed)
    );
    // Single mutations of a working example often leave it working; if none did, the mutator
    // only ever exercised the front end and the test would prove much less than it claims.
    assert!(
        evaluated * 50 >= cases,
        "only {evaluated} of {cases} mutated sources reached evaluation"
    );
}

#[test]
fn unmutated_seeds_never_panic_the_compiler() {
    let reached = Reached::default();
    for (name, text) in seed_sources() {
        if let Err(why) = run_whole_pipeline(&text, &reached) {
            panic!("{name}: {why}");
        }
    }
    // The examples compile and evaluate (those that declare one model: a file with several
    // needs `--model`, which the fuzzed compilation does not give), and so do the golden
    // sources that show a warning or whose diagnostic comes from a `// set:` override (which
    // the fuzzed compilation does not give either); every other golden source is rejected.
    let n_accepted = seed_sources()
        .iter()
        .filter(|(name, text)| {
            (name.contains("examples") && common::model_names(text).len() == 1)
                || golden_shows_only_warnings(name)
                || text.lines().any(|line| line.starts_with("// set:"))
        })
        .count();
    assert_eq!(reached.evaluated.load(Ordering::Relaxed), n_accepted);
}

#[test]
fn mutations_keep_text_valid_utf8_and_change_it() {
    let text = "model M { param k: kg = 2 kg; // µ\n state x = 0; }";
    let renamed = apply(text, &Mutation::RenameIdent(2, 0));
    assert_ne!(renamed, text);
    let annotation = apply(text, &Mutation::ReplaceUnit(0, 0));
    assert!(annotation.contains("k: m = 2 kg;"), "{annotation}");
    let literal = apply(text, &Mutation::ReplaceUnit(1, 0));
    assert!(literal.contains("k: kg = 2 m;"), "{literal}");
    let number = apply(text, &Mutation::ReplaceNumber(0, 3));
    assert!(number.contains("1e308 kg"), "{number}");
    for cut in 0..text.len() + 3 {
        let truncated = apply(text, &Mutation::TruncateAt(cut));
        assert!(text.starts_with(&truncated));
    }
}
