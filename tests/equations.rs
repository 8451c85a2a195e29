//! Golden emitted equations: `emit::equations` of the examples against
//! `tests/equations/NAME.txt` (`EMTM_UPDATE_GOLDEN=1` rewrites them). `tests/cli.rs` checks
//! that `emtm compile --emit equations` prints exactly this text.

use crate::common;

use common::{compile_source, example, root};
use emtm_compiler::emit;

fn golden_equations(example_file: &str, golden: &str) {
    let compilation = compile_source(example_file, &example(example_file), None, None);
    let rendered = compilation.rendered();
    let system = compilation
        .system
        .unwrap_or_else(|| panic!("{example_file} does not compile:\n{rendered}"));
    let mut text = Vec::new();
    emit::equations(&mut text, &system).expect("writing to memory");
    common::check_golden(
        &root().join("tests/equations").join(golden),
        &String::from_utf8(text).expect("utf-8"),
        "emitted equations",
    );
}

#[test]
fn pendulum_equations_are_stable() {
    golden_equations("pendulum.emtm", "pendulum.txt");
}

#[test]
fn double_pendulum_equations_are_stable() {
    golden_equations("double_pendulum.emtm", "double_pendulum.txt");
}

/// The time diagram's listing: discrete variables, each event's root function (simplified
/// like the dynamics), guard and actions.
#[test]
fn crane_cycle_equations_and_events_are_stable() {
    golden_equations("crane_cycle.emtm", "crane_cycle.txt");
}
