//! Tests for edit distance and suggestions, against hand-counted edits.

use super::{did_you_mean, edit_distance};

#[test]
fn edit_distance_counts_each_kind_of_edit_once() {
    assert_eq!(edit_distance("", ""), 0);
    assert_eq!(edit_distance("", "abc"), 3);
    assert_eq!(edit_distance("abc", ""), 3);
    assert_eq!(edit_distance("kitten", "sitting"), 3);
    assert_eq!(edit_distance("length", "lenght"), 1);
    assert_eq!(edit_distance("bar", "bars"), 1);
    assert_eq!(edit_distance("µm", "um"), 1);
    // Symmetric, as a metric must be.
    assert_eq!(edit_distance("flaw", "lawn"), edit_distance("lawn", "flaw"));
    assert_eq!(edit_distance("flaw", "lawn"), 2);
}

#[test]
fn did_you_mean_prefers_case_slips_then_nearest() {
    let candidates = ["kN", "N", "Pa", "kPa", "stiffness", "damping"];
    assert_eq!(did_you_mean("KN", candidates), Some("kN"));
    assert_eq!(did_you_mean("PA", candidates), Some("Pa"));
    assert_eq!(did_you_mean("stifness", candidates), Some("stiffness"));
    assert_eq!(did_you_mean("dampign", candidates), Some("damping"));
    // Too far from everything: no suggestion rather than a random one.
    assert_eq!(did_you_mean("xyz", candidates), None);
    assert_eq!(did_you_mean("kN", ["kN"]), None);
    // A one-letter name is not one substitution away from every other letter.
    assert_eq!(did_you_mean("x", ["m", "y"]), None);
    assert_eq!(did_you_mean("X", ["m", "x"]), Some("x"));
    // Non-ASCII case folding counts as a case slip too.
    assert_eq!(did_you_mean("ΜM", ["μm"]), Some("μm"));
}

#[test]
fn very_long_names_get_no_suggestion() {
    let known = "a".repeat(64);
    let typo = format!("{}b", "a".repeat(63));
    assert_eq!(did_you_mean(&typo, [known.as_str()]), Some(known.as_str()));
    let long_known = "a".repeat(10_000);
    let long_typo = format!("{}b", "a".repeat(9_999));
    assert_eq!(did_you_mean(&long_typo, [long_known.as_str()]), None);
}
