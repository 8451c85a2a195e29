//! Printing: golden strings for text and LaTeX, parenthesization, the shared listings, and
//! their size on DAGs whose trees are exponentially larger.

use super::super::expr::{Arena, CmpOp, ExprId, Func1, Func2, Node, Var};
use super::super::print::{
    latex_escape, latex_listing, latex_name, text_listing, to_latex, to_latex_with_shared, to_text,
    to_text_with_shared,
};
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
    let square = arena.intern(Node::Powi(negated, 2));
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

/// Names as `emit::latex` gives them: `\mathrm{}`, rates dotted.
fn mathrm_names(var: Var) -> String {
    match var {
        Var::Rate(i) => format!("\\dot{{{}}}", latex_name(&format!("q_{i}"))),
        other => latex_name(&latex_names(other)),
    }
}

#[test]
fn latex_names_escape_every_special_character() {
    assert_eq!(latex_name("p_lift_hold"), "\\mathrm{p\\_lift\\_hold}");
    assert_eq!(latex_name("lift.bore"), "\\mathrm{lift.bore}");
    assert_eq!(
        latex_escape("a#b$c%d&e{f}g~h^i\\j"),
        "a\\#b\\$c\\%d\\&e\\{f\\}g\\sim{}h\\text{\\textasciicircum}i\\backslash{}j"
    );
}

#[test]
fn latex_folds_negative_addends_into_subtractions() {
    let (mut arena, q0, q1, p0) = setup();
    let sin = arena.func1(Func1::Sin, q0);
    let minus_sin = arena.intern(Node::Neg(sin));
    let product = arena.intern(Node::Mul(minus_sin, p0));
    let scaled = arena.intern(Node::Mul(product, q1));
    let sum = arena.intern(Node::Add(q1, scaled));
    assert_eq!(
        to_latex(&arena, sum, &latex_names),
        "q_{1} - \\sin\\left(q_{0}\\right) p0 q_{1}"
    );
    // Text keeps its simple folds only.
    assert_eq!(to_text(&arena, sum, &names), "q1 + (-sin(q0)*p0*q1)");
    let minus_two = arena.constant(-2.0);
    let twice = arena.intern(Node::Mul(minus_two, q0));
    let times = arena.intern(Node::Mul(twice, p0));
    let sum = arena.intern(Node::Add(q1, times));
    assert_eq!(to_latex(&arena, sum, &latex_names), "q_{1} - 2 q_{0} p0");
    let minus_three = arena.constant(-3.0);
    let sum = arena.intern(Node::Add(q1, minus_three));
    assert_eq!(to_latex(&arena, sum, &latex_names), "q_{1} - 3");
    // A negated negative keeps its own minus, in parentheses.
    let double = arena.intern(Node::Neg(minus_sin));
    let sum = arena.intern(Node::Add(q1, double));
    assert_eq!(
        to_latex(&arena, sum, &latex_names),
        "q_{1} - \\left(-\\sin\\left(q_{0}\\right)\\right)"
    );
}

#[test]
fn latex_products_separate_numbers_with_cdot() {
    let (mut arena, q0, q1, _) = setup();
    let two = arena.constant(2.0);
    let scaled = arena.intern(Node::Mul(two, q1));
    let product = arena.intern(Node::Mul(q0, scaled));
    assert_eq!(
        to_latex(&arena, product, &latex_names),
        "q_{0} \\cdot 2 q_{1}"
    );
    let square = arena.intern(Node::Powi(two, 2));
    let product = arena.intern(Node::Mul(q0, square));
    assert_eq!(
        to_latex(&arena, product, &latex_names),
        "q_{0} \\cdot 2^{2}"
    );
    let product = arena.intern(Node::Mul(two, q0));
    assert_eq!(to_latex(&arena, product, &latex_names), "2 q_{0}");
}

#[test]
fn latex_listing_names_shared_subexpressions_like_the_text_listing() {
    let (mut arena, q0, q1, p0) = setup();
    let sum = arena.add(q0, q1);
    let sin = arena.func1(Func1::Sin, sum);
    let shared = arena.mul(p0, sin);
    let a = arena.powi(shared, 2);
    let rate = arena.var(Var::Rate(0));
    let b = arena.add(shared, rate);
    let text = text_listing(&arena, &[a, b, shared], &names, "s");
    assert_eq!(
        text.shared,
        vec![("s1".to_owned(), "p0*sin(q0 + q1)".to_owned())]
    );
    assert_eq!(text.roots, vec!["s1^2", "s1 + qd0", "s1"]);
    let latex = latex_listing(&arena, &[a, b, shared], &mathrm_names);
    assert_eq!(
        latex.shared,
        vec![(
            "s_{1}".to_owned(),
            "\\mathrm{p0} \\sin\\left(\\mathrm{q\\_\\{0\\}} + \\mathrm{q\\_\\{1\\}}\\right)"
                .to_owned()
        )]
    );
    assert_eq!(
        latex.roots,
        vec!["s_{1}^{2}", "s_{1} + \\dot{\\mathrm{q\\_0}}", "s_{1}"]
    );
    let rows = to_latex_with_shared(
        &arena,
        &[("A".to_owned(), a), ("B".to_owned(), b)],
        &latex_names,
    );
    assert_eq!(
        rows,
        "  s_{1} &= p0 \\sin\\left(q_{0} + q_{1}\\right) \\notag \\\\\n  A &= s_{1}^{2} \\\\\n  B &= s_{1} + \\dot q_{0}\n"
    );
}

#[test]
fn long_latex_rows_are_continued_on_more_rows() {
    let (mut arena, q0, q1, _) = setup();
    let mut sum = q0;
    for k in 0..200 {
        let term = arena.func1(Func1::Sin, q1);
        let k = arena.constant(f64::from(k) + 1.5);
        let term = arena.intern(Node::Mul(k, term));
        sum = arena.intern(Node::Add(sum, term));
    }
    let rows = to_latex_with_shared(&arena, &[("y".to_owned(), sum)], &latex_names);
    let continued = rows.matches("\\notag \\\\\n  &\\quad + ").count();
    assert!(continued > 20, "{rows}");
    for line in rows.lines() {
        assert!(line.len() < 160, "{line}");
    }
    // Only spaces became line breaks, and continuations rows.
    let joined = rows
        .replace(" \\notag \\\\\n  &\\quad", "")
        .split('\n')
        .map(str::trim_start)
        .collect::<Vec<_>>()
        .join(" ");
    let single = to_latex(&arena, sum, &latex_names);
    assert_eq!(joined.trim_end(), format!("y &= {single}"));
    // Inside parentheses, closed with `\right.` and reopened with `\left.`; the last row
    // alone is numbered.
    let product = arena.intern(Node::Mul(q0, sum));
    let rows = to_latex_with_shared(&arena, &[("z".to_owned(), product)], &latex_names);
    assert!(
        rows.contains("\\right. \\notag \\\\\n  &\\quad \\left. + "),
        "{rows}"
    );
    let lines: Vec<&str> = rows.lines().collect();
    assert!(lines.last().is_some_and(|line| !line.contains("\\notag")));
    assert_eq!(
        rows.matches("\\left").count(),
        rows.matches("\\right").count()
    );
    // Nothing is broken inside braces (`\frac{..}{..}`) or environments (`cases`).
    let quotient = arena.intern(Node::Div(sum, q1));
    let rows = to_latex_with_shared(&arena, &[("w".to_owned(), quotient)], &latex_names);
    assert!(!rows.contains("\\notag"), "{rows}");
}

/// `l0 = q0`, `l{k} = sin(l{k-1})*cos(l{k-1}) + 0.5*l{k-1}`: the tree of `l{depth}` has about
/// 3^depth nodes, the DAG about 5 per level.
fn doubling_chain(depth: usize) -> (Arena, ExprId) {
    let (mut arena, q0, _, _) = setup();
    let half = arena.constant(0.5);
    let mut level = q0;
    for _ in 0..depth {
        let sin = arena.func1(Func1::Sin, level);
        let cos = arena.func1(Func1::Cos, level);
        let product = arena.mul(sin, cos);
        let scaled = arena.mul(half, level);
        level = arena.add(product, scaled);
    }
    let minus = arena.neg(level);
    (arena, minus)
}

fn listing_size(listing: &super::super::print::Listing) -> usize {
    let shared: usize = listing.shared.iter().map(|(n, b)| n.len() + b.len()).sum();
    shared + listing.roots.iter().map(String::len).sum::<usize>()
}

#[test]
fn shared_listings_grow_linearly_with_the_dag() {
    let sizes = |depth: usize| {
        let (arena, root) = doubling_chain(depth);
        let text = listing_size(&text_listing(&arena, &[root], &names, "s"));
        let latex = listing_size(&latex_listing(&arena, &[root], &mathrm_names));
        let rows = to_latex_with_shared(&arena, &[("y".to_owned(), root)], &mathrm_names).len();
        (text, latex, rows)
    };
    let (text20, latex20, rows20) = sizes(20);
    let (text40, latex40, rows40) = sizes(40);
    assert!(
        text20 < 2_000 && latex20 < 5_000 && rows20 < 5_000,
        "{text20} {latex20} {rows20}"
    );
    for (small, large) in [(text20, text40), (latex20, latex40), (rows20, rows40)] {
        assert!(large < 2 * small + 200, "{small} -> {large}");
    }
}
