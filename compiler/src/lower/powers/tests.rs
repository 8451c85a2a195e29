//! Folding exponents in exact fractions: the reference is the fraction worked out by hand.

use super::exact_fold;
use crate::diag::FileId;
use crate::syntax::parse_expression;
use crate::units::Rational;

fn fold(text: &str) -> Option<Rational> {
    let (expr, diagnostics) = parse_expression(FileId(0), text);
    assert!(diagnostics.is_empty(), "{text}: {diagnostics:?}");
    exact_fold(&expr.expect("an expression"))
}

fn q(numerator: i64, denominator: i64) -> Option<Rational> {
    Rational::new(numerator, denominator)
}

#[test]
fn numbers_and_arithmetic_fold_exactly() {
    assert_eq!(fold("1/4"), q(1, 4));
    assert_eq!(fold("0.25"), q(1, 4));
    assert_eq!(fold("-(1/3)"), q(-1, 3));
    assert_eq!(fold("1 - 2/3"), q(1, 3));
    // The doubles sum to 0.30000000000000004; the fractions to 3/10.
    assert_eq!(fold("0.1 + 0.2"), q(3, 10));
    assert_eq!(fold("(1/2)^3"), q(1, 8));
    assert_eq!(fold("2^-2"), q(1, 4));
    assert_eq!(fold("3 * (1/6)"), q(1, 2));
    assert_eq!(fold("1.5"), q(3, 2));
}

#[test]
fn anything_else_is_left_to_the_value() {
    // A decimal that is no fraction with a small denominator.
    assert_eq!(fold("0.3333"), None);
    assert_eq!(fold("1e-3"), None);
    // Names, units, calls, a division by zero, a fractional or huge power.
    assert_eq!(fold("n"), None);
    assert_eq!(fold("1/n"), None);
    assert_eq!(fold("1 m"), None);
    assert_eq!(fold("sqrt(4)"), None);
    assert_eq!(fold("1/0"), None);
    assert_eq!(fold("4^(1/2)"), None);
    assert_eq!(fold("2^100"), None);
}
