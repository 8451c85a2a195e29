//! Printing: golden strings for text and LaTeX, parenthesization, and the shared listing.

use super::super::expr::{Arena, CmpOp, ExprId, Func1, Func2, Var};
use super::super::print::{to_latex, to_text, to_text_with_shared};
use super::names;

fn latex_names(var: Var) -> String {
    match var {
        Var::Coord(i) => format!("q_{{{i}}}"),
        Var::Rate(i) => format!("\\dot q_{{{i}}}"),
        other => names(other),
    }
}

fn setup() -> (Arena, ExprId, ExprId, ExprId) {
    let mut arena = Arena::new();
    let q0 = arena.var(Var::Coord(0));
    let q1 = arena.var(Var::Coord(1));
    let p0 = arena.var(Var::Param(0));
    (arena, q0, q1, p0)
}

#[test]
fn text_uses_minimal_parentheses() {
    let (mut arena, q0, q1, p0) = setup();
    let sin = arena.func1(Func1::Sin, q0);
    let cos = arena.func1(Func1::Cos, q0);
    let two = arena.constant(2.0);
    let sc = arena.mul(sin, cos);
    let e = arena.mul(two, sc);
    assert_eq!(to_text(&arena, e, &names), "2*sin(q0)*cos(q0)");

    let sum = arena.add(q0, q1);
    let difference = arena.sub(p0, sum);
    assert_eq!(to_text(&arena, difference, &names), "p0 - (q0 + q1)");

    let product = arena.mul(q1, p0);
    let quotient = arena.div(q0, product);
    assert_eq!(to_text(&arena, quotient, &names), "q0/(q1*p0)");

    let negated = arena.neg(q0);
    let square = arena.intern(super::super::expr::Node::Powi(negated, 2));
    let inverse = arena.powi(q1, -2);
    let both = arena.add(square, inverse);
    assert_eq!(to_text(&arena, both, &names), "(-q0)^2 + q1^(-2)");

    let minus_three = arena.constant(-3.0);
    let scaled = arena.mul(minus_three, q1);
    let with_scaled = arena.add(q0, scaled);
    assert_eq!(to_text(&arena, with_scaled, &names), "q0 - 3*q1");

    let less = arena.cmp(CmpOp::Lt, q0, sum);
    let atan2 = arena.func2(Func2::Atan2, q1, q0);
    let chosen = arena.select(less, atan2, minus_three);
    assert_eq!(
        to_text(&arena, chosen, &names),
        "select(q0 < q0 + q1, atan2(q1, q0), -3)"
    );
}

#[test]
fn latex_golden_strings() {
    let (mut arena, q0, q1, p0) = setup();
    let sin = arena.func1(Func1::Sin, q0);
    let square = arena.powi(sin, 2);
    let half = arena.constant(0.5);
    let sqrt = arena.func1(Func1::Sqrt, q1);
    let quotient = arena.div(square, sqrt);
    let scaled = arena.mul(half, quotient);
    let rate = arena.var(Var::Rate(0));
    let term = arena.mul(p0, rate);
    let e = arena.sub(scaled, term);
    assert_eq!(
        to_latex(&arena, e, &latex_names),
        "0.5 \\frac{\\sin\\left(q_{0}\\right)^{2}}{\\sqrt{q_{1}}} - p0 \\dot q_{0}"
    );
    let abs = arena.func1(Func1::Abs, q0);
    let le = arena.cmp(CmpOp::Le, abs, p0);
    assert_eq!(
        to_latex(&arena, le, &latex_names),
        "\\left|q_{0}\\right| \\le p0"
    );
}

#[test]
fn shared_listing_names_repeated_subexpressions() {
    let (mut arena, q0, q1, p0) = setup();
    let sum = arena.add(q0, q1);
    let sin = arena.func1(Func1::Sin, sum);
    let shared = arena.mul(p0, sin);
    let a = arena.powi(shared, 2);
    let cos = arena.func1(Func1::Cos, q0);
    let b = arena.add(shared, cos);
    let listing = to_text_with_shared(
        &arena,
        &[
            ("a".to_owned(), a),
            ("b".to_owned(), b),
            ("c".to_owned(), shared),
        ],
        &names,
    );
    assert_eq!(
        listing,
        "let t1 = p0*sin(q0 + q1);\na = t1^2;\nb = t1 + cos(q0);\nc = t1;\n"
    );
    // Small repeats (a lone sin) stay inline.
    let twice = arena.add(cos, a);
    let listing = to_text_with_shared(
        &arena,
        &[("d".to_owned(), twice), ("e".to_owned(), cos)],
        &names,
    );
    assert_eq!(
        listing,
        "d = (p0*sin(q0 + q1))^2 + cos(q0);\ne = cos(q0);\n"
    );
}
