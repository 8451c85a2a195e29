//! Unit tests of the parser: precedence and associativity, where units attach, paths versus
//! fields, spans, keywords, the limits on hostile input, and a seeded property test that no
//! input makes the parser panic.
//!
//! Expected trees are written in the printer's span-free S-expression form; the printer is
//! exercised separately by the golden files under `tests/parse/`.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use super::print::{self, Spans};
use super::{parse, parse_expression};
use crate::ast::{self, ExprKind};
use crate::diag::{Code, Diagnostic, FileId};

const FILE: FileId = FileId(7);

/// The span-free tree of one expression, or the first diagnostic's message.
fn tree(source: &str) -> String {
    let (expr, diagnostics) = parse_expression(FILE, source);
    match (expr, diagnostics.first()) {
        (Some(expr), None) => print::expr(&expr, Spans::Hide),
        (_, Some(diagnostic)) => format!("error: {}", diagnostic.message),
        (None, None) => "error: none reported".to_owned(),
    }
}

fn parse_clean(source: &str) -> ast::File {
    let (file, diagnostics) = parse(FILE, source);
    assert!(diagnostics.is_empty(), "{source:?}: {diagnostics:#?}");
    file
}

fn only_error(source: &str) -> Diagnostic {
    let (_, diagnostics) = parse(FILE, source);
    assert_eq!(diagnostics.len(), 1, "{source:?}: {diagnostics:#?}");
    diagnostics.into_iter().next().expect("one diagnostic")
}

#[test]
fn additive_and_multiplicative_operators_associate_to_the_left() {
    assert_eq!(tree("a - b - c"), "(- (- (path a) (path b)) (path c))");
    assert_eq!(tree("a / b / c"), "(/ (/ (path a) (path b)) (path c))");
    assert_eq!(tree("a - b + c"), "(+ (- (path a) (path b)) (path c))");
    assert_eq!(tree("a + b * c"), "(+ (path a) (* (path b) (path c)))");
    assert_eq!(tree("a * b + c"), "(+ (* (path a) (path b)) (path c))");
}

#[test]
fn power_is_right_associative_and_binds_tighter_than_minus() {
    assert_eq!(tree("a ^ b ^ c"), "(^ (path a) (^ (path b) (path c)))");
    assert_eq!(tree("-x^2"), "(neg (^ (path x) (num 2.0)))");
    assert_eq!(tree("(-x)^2"), "(^ (neg (path x)) (num 2.0))");
    assert_eq!(tree("2^-x"), "(^ (num 2.0) (neg (path x)))");
    assert_eq!(tree("-a * b"), "(* (neg (path a)) (path b))");
    assert_eq!(tree("a * -b"), "(* (path a) (neg (path b)))");
}

#[test]
fn logic_sits_below_comparison() {
    assert_eq!(
        tree("not a < b and c"),
        "(and (not (< (path a) (path b))) (path c))"
    );
    assert_eq!(
        tree("a or b and c"),
        "(or (path a) (and (path b) (path c)))"
    );
    assert_eq!(tree("a + 1 >= b"), "(>= (+ (path a) (num 1.0)) (path b))");
}

#[test]
fn if_is_the_loosest_form_and_its_else_extends_right() {
    assert_eq!(
        tree("if a then b else c + 1"),
        "(if (path a) (path b) (+ (path c) (num 1.0)))"
    );
    assert_eq!(
        tree("(if a then b else c) + 1"),
        "(+ (if (path a) (path b) (path c)) (num 1.0))"
    );
    assert_eq!(tree("if a then b"), "error: expected `else` or an operator");
    assert!(tree("1 + if a then b else c").starts_with("error: expected an expression"));
}

#[test]
fn chained_comparisons_are_rejected() {
    let diagnostic = only_error("model M { let x = a < b < c; }");
    assert_eq!(diagnostic.code, Code::SyntaxError);
    assert_eq!(diagnostic.message, "comparison operators cannot be chained");
    let primary = &diagnostic.labels[0];
    assert!(primary.primary);
    // The second `<` is at byte 24.
    assert_eq!((primary.span.start, primary.span.end), (24, 25));
    // One comparison, or two joined by `and`, is fine.
    assert_eq!(tree("a < b"), "(< (path a) (path b))");
    assert_eq!(
        tree("a < b and b < c"),
        "(and (< (path a) (path b)) (< (path b) (path c)))"
    );
}

#[test]
fn units_attach_to_the_literal_before_them() {
    assert_eq!(tree("2 m * x"), "(* (num 2.0 <m>) (path x))");
    assert_eq!(tree("x * 2 m"), "(* (path x) (num 2.0 <m>))");
    assert_eq!(tree("2m*x"), "(num 2.0 <m x>)");
    assert_eq!(tree("x / 2 s"), "(/ (path x) (num 2.0 <s>))");
    assert_eq!(tree("2 / s"), "(/ (num 2.0) (path s))");
    assert_eq!(tree("2/s"), "(/ (num 2.0) (path s))");
    assert_eq!(tree("2 m ^ 2"), "(^ (num 2.0 <m>) (num 2.0))");
    assert_eq!(tree("2 m^2"), "(num 2.0 <m^2>)");
    assert_eq!(tree("[1, 2] m/s"), "(vec (num 1.0) (num 2.0) <m s^-1>)");
    assert_eq!(tree("[1 m, 2] s"), "(vec (num 1.0 <m>) (num 2.0) <s>)");
    // A keyword is never a unit.
    assert_eq!(
        tree("if c then 2 else 3"),
        "(if (path c) (num 2.0) (num 3.0))"
    );
    // Only spaces and tabs may separate a literal from its unit.
    assert_eq!(tree("2\tkg"), "(num 2.0 <kg>)");
    assert!(tree("2\nkg").starts_with("error: expected"));
    // A unit after a call scales it.
    assert_eq!(
        tree("diag(1, 2) kg*m^2"),
        "(* (call diag (num 1.0) (num 2.0)) (num 1.0 <kg m^2>))"
    );
}

#[test]
fn unit_factors_keep_their_written_order_and_sign() {
    let file = parse_clean(
        "model M { param a: kg*m^2/s^2 = 1 m/s/s; param b: 1 = 2; param c: 1/s = 3 s^-1; }",
    );
    let ast::TopItem::Model(model) = &file.items[0] else {
        panic!("expected a model");
    };
    let factors = |unit: &ast::UnitExpr| -> Vec<(String, i32)> {
        unit.factors
            .iter()
            .map(|factor| (factor.name.name.clone(), factor.exponent))
            .collect()
    };
    let params: Vec<&ast::Param> = model
        .items
        .iter()
        .filter_map(|item| match item {
            ast::Item::Param(param) => Some(param),
            _ => None,
        })
        .collect();
    let own = |s: &str, e: i32| (s.to_owned(), e);
    let annotation = params[0].unit.as_ref().expect("annotated");
    assert_eq!(
        factors(annotation),
        vec![own("kg", 1), own("m", 2), own("s", -2)]
    );
    let ExprKind::Number {
        unit: Some(literal_unit),
        value,
    } = &params[0].value.as_ref().expect("a value").kind
    else {
        panic!("expected a number with a unit");
    };
    assert_eq!(*value, 1.0);
    assert_eq!(
        factors(literal_unit),
        vec![own("m", 1), own("s", -1), own("s", -1)]
    );
    assert!(
        params[1]
            .unit
            .as_ref()
            .expect("annotated")
            .factors
            .is_empty()
    );
    assert_eq!(
        factors(params[2].unit.as_ref().expect("annotated")),
        vec![own("s", -1)]
    );
    // `1/` is for annotations only.
    assert_eq!(
        only_error("model M { param r = 2 1/s; }").message,
        "expected `;`, `~` or an operator"
    );
}

#[test]
fn dotted_names_are_paths_and_fields_follow_calls_or_brackets() {
    assert_eq!(tree("jib.tip"), "(path jib tip)");
    assert_eq!(tree("v.x"), "(path v x)");
    assert_eq!(tree("world.anchor"), "(path world anchor)");
    assert_eq!(
        tree("pos(jib.tip).z"),
        "(field (call pos (path jib tip)) z)"
    );
    assert_eq!(tree("vel(a.b).x"), "(field (call vel (path a b)) x)");
    assert_eq!(tree("(v).y"), "(field (path v) y)");
    assert_eq!(
        tree("[1, 2, 3].y"),
        "(field (vec (num 1.0) (num 2.0) (num 3.0)) y)"
    );
    assert_eq!(tree("der(s)"), "(call der (path s))");
    assert_eq!(tree("time"), "time");
    assert!(tree("a.b(1)").starts_with("error: expected"));
}

#[test]
fn numbers_parse_exactly_and_overflow_is_reported() {
    assert_eq!(tree("2.5E+4"), "(num 25000.0)");
    assert_eq!(tree("1e-3"), "(num 0.001)");
    assert_eq!(
        tree("1.7976931348623157e308"),
        "(num 1.7976931348623157e308)"
    );
    let diagnostic = only_error("model M { param p = 1.8e308; }");
    assert_eq!(diagnostic.code, Code::InvalidNumber);
    assert_eq!(
        (
            diagnostic.labels[0].span.start,
            diagnostic.labels[0].span.end
        ),
        (20, 27)
    );
    assert!(tree(".5").starts_with("error: expected"));
    assert!(tree("1.").starts_with("error: expected"));
}

#[test]
fn unit_exponents_must_fit_in_i32() {
    assert_eq!(tree("1 s^-2147483648"), "(num 1.0 <s^-2147483648>)");
    assert_eq!(tree("1 m/s^2147483647"), "(num 1.0 <m s^-2147483647>)");
    for source in [
        "model M { param p = 1 m/s^-2147483648; }",
        "model M { param p = 1 s^2147483648; }",
        "model M { param p: m^99999999999 = 1; }",
    ] {
        assert_eq!(only_error(source).code, Code::InvalidNumber, "{source}");
    }
}

#[test]
fn every_keyword_is_reserved_but_may_begin_a_name() {
    let reserved = crate::lexicon::KEYWORDS.iter().filter(|k| k.reserved);
    for keyword in reserved.map(|k| k.word) {
        let diagnostic = only_error(&format!("model M {{ param {keyword} = 1; }}"));
        assert_eq!(diagnostic.message, "expected a name", "{keyword}");
        let file = parse_clean(&format!(
            "model M {{ param {keyword}_x = 1; let y = {keyword}2; }}"
        ));
        assert_eq!(file.items.len(), 1);
    }
}

#[test]
fn node_and_flow_start_items_and_stay_names_elsewhere() {
    let source = "component C(a: node, flow: L/min, node = 1) { flow q(a -> b.c) = flow * node; }\n\
                  model M { param flow = 2; node n { pressure = flow * 1 bar; } }";
    let file = parse_clean(source);
    let ast::TopItem::Component(component) = &file.items[0] else {
        panic!("expected a component");
    };
    let kinds: Vec<&ast::ComponentParamKind> = component.params.iter().map(|p| &p.kind).collect();
    assert!(matches!(
        kinds[..],
        [
            ast::ComponentParamKind::Node,
            ast::ComponentParamKind::Quantity(_),
            ast::ComponentParamKind::Dimensionless
        ]
    ));
    let [ast::Item::Flow(flow)] = &component.items[..] else {
        panic!("expected one flow");
    };
    assert_eq!(
        (
            flow.name.name.as_str(),
            flow.from.dotted(),
            flow.to.dotted()
        ),
        ("q", "a".to_owned(), "b.c".to_owned())
    );
    let ast::TopItem::Model(model) = &file.items[1] else {
        panic!("expected a model");
    };
    assert!(
        matches!(&model.items[..], [ast::Item::Param(p), ast::Item::Node(n)]
        if p.name.name == "flow" && n.name.name == "n" && n.props.len() == 1)
    );
    // A node's block is braced: `;` alone is not an empty node.
    assert_eq!(only_error("model M { node n; }").code, Code::SyntaxError);
}

#[test]
fn misspelled_joint_kind_lists_the_kinds() {
    let diagnostic = only_error("model M { joint j: revolut(a -> b); }");
    assert_eq!(diagnostic.code, Code::SyntaxError);
    assert_eq!(
        diagnostic.message,
        "expected `revolute`, `prismatic` or `fixed`"
    );
    assert_eq!(
        (
            diagnostic.labels[0].span.start,
            diagnostic.labels[0].span.end
        ),
        (19, 26)
    );
}

#[test]
fn ident_and_item_spans_cover_their_text() {
    let source = "model Crane {\n  param m_cargo: kg = 450 kg;\n}\n";
    let file = parse_clean(source);
    let ast::TopItem::Model(model) = &file.items[0] else {
        panic!("expected a model");
    };
    let text = |span: crate::diag::Span| &source[span.start as usize..span.end as usize];
    assert_eq!(text(model.name.span), "Crane");
    assert_eq!(
        text(model.span),
        "model Crane {\n  param m_cargo: kg = 450 kg;\n}"
    );
    let ast::Item::Param(param) = &model.items[0] else {
        panic!("expected a param");
    };
    assert_eq!(text(param.span), "param m_cargo: kg = 450 kg;");
    assert_eq!(text(param.name.span), "m_cargo");
    assert_eq!(text(param.unit.as_ref().expect("annotated").span), "kg");
    let value = param.value.as_ref().expect("a value");
    assert_eq!(text(value.span), "450 kg");
    assert!(value.span.file == FILE);
}

#[test]
fn trailing_trivia_is_not_part_of_a_span() {
    let source = "model M { let x = (a /* c */ + b /* d */ ) * c // e\n ; }";
    let file = parse_clean(source);
    let ast::TopItem::Model(model) = &file.items[0] else {
        panic!("expected a model");
    };
    let ast::Item::Let(binding) = &model.items[0] else {
        panic!("expected a let");
    };
    let text = |span: crate::diag::Span| &source[span.start as usize..span.end as usize];
    assert_eq!(text(binding.value.span), "(a /* c */ + b /* d */ ) * c");
    let ExprKind::Binary { lhs, .. } = &binding.value.kind else {
        panic!("expected a product");
    };
    assert_eq!(text(lhs.span), "(a /* c */ + b /* d */ )");
}

#[test]
fn items_around_a_syntax_error_are_returned() {
    let (file, diagnostics) = parse(
        FILE,
        "use std.a;\nmodel Good { param a = 1; }\nmodel Bad { param b = ; param c = 2; }\n",
    );
    assert_eq!(diagnostics.len(), 1);
    assert_eq!(diagnostics[0].message, "expected an expression");
    assert_eq!(file.items.len(), 3);
    let ast::TopItem::Model(good) = &file.items[1] else {
        panic!("expected the good model");
    };
    assert_eq!(good.name.name, "Good");
    assert_eq!(good.items.len(), 1);
    // The model with the error keeps the item after it.
    let ast::TopItem::Model(bad) = &file.items[2] else {
        panic!("expected the model with the error");
    };
    assert_eq!(bad.items.len(), 1);
    assert_eq!(file.skipped.len(), 1);
}

#[test]
fn unclosed_brace_points_at_its_opening() {
    let diagnostic = only_error("model M {\n  body b { mass = 1 kg; }\n");
    assert_eq!(diagnostic.message, "expected `}` or an item");
    let secondary = diagnostic
        .labels
        .iter()
        .find(|label| !label.primary)
        .expect("secondary");
    assert_eq!(secondary.span.start, 8);
}

#[test]
fn deep_nesting_is_rejected_without_overflowing_the_stack() {
    let within = format!("{}1{}", "(".repeat(64), ")".repeat(64));
    assert_eq!(tree(&within), "(num 1.0)");
    let beyond = format!("{}1{}", "(".repeat(65), ")".repeat(65));
    assert!(tree(&beyond).starts_with("error: brackets are nested more than 64"));
    let minus_chain = format!("{}x", "- ".repeat(100_000));
    assert!(tree(&minus_chain).starts_with("error:"));
    let long_sum = vec!["x"; 5_000].join(" + ");
    assert_eq!(tree(&long_sum), "error: expression is nested too deeply");
    let moderate_sum = vec!["x"; 500].join(" + ");
    assert!(tree(&moderate_sum).starts_with("(+ (+"));
}

/// The deepest inputs the limits admit must parse on a small thread stack, so that the limits
/// and not the stack decide what is rejected.
#[test]
fn accepted_nesting_fits_in_a_small_stack() {
    // Each prefix operator and each `^` is one level of the builder's depth limit.
    let near_limit = super::expr::MAX_EXPR_DEPTH - 6;
    let deepest_brackets = format!("{}1{}", "(-".repeat(64), ")".repeat(64));
    let deepest_prefix = format!("{}x", "-".repeat(near_limit));
    let deepest_powers = vec!["x"; near_limit].join("^");
    let handle = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || {
            [deepest_brackets, deepest_prefix, deepest_powers]
                .iter()
                .map(|source| tree(source))
                .collect::<Vec<_>>()
        })
        .expect("thread starts");
    let trees = handle.join().expect("no stack overflow");
    assert!(trees[0].starts_with("(neg (neg"), "{}", trees[0]);
    assert!(trees[1].starts_with("(neg (neg"), "{}", trees[1]);
    assert!(trees[2].starts_with("(^ (path x) (^"), "{}", trees[2]);
}

/// Every expression node in `expr`, parents before children.
fn each_expr<'a>(expr: &'a ast::Expr, out: &mut Vec<&'a ast::Expr>) {
    out.push(expr);
    match &expr.kind {
        ExprKind::Number { .. } | ExprKind::Path(_) | ExprKind::Time | ExprKind::Bool(_) => {}
        ExprKind::Match { scrutinee, arms } => {
            each_expr(scrutinee, out);
            arms.iter().for_each(|arm| each_expr(&arm.value, out));
        }
        ExprKind::Vector { elements, .. } => elements.iter().for_each(|e| each_expr(e, out)),
        ExprKind::Call { args, .. } => args.iter().for_each(|e| each_expr(e, out)),
        ExprKind::Unary { operand, .. } => each_expr(operand, out),
        ExprKind::Binary { lhs, rhs, .. } => {
            each_expr(lhs, out);
            each_expr(rhs, out);
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            each_expr(cond, out);
            each_expr(then, out);
            each_expr(otherwise, out);
        }
        ExprKind::Field { base, .. } => each_expr(base, out),
    }
}

fn property_values(props: &[ast::Property]) -> Vec<&ast::Expr> {
    props.iter().map(|property| &property.value).collect()
}

fn item_exprs(item: &ast::Item) -> Vec<&ast::Expr> {
    let props = property_values;
    match item {
        ast::Item::Param(param) => param
            .value
            .iter()
            .chain(param.random.iter().map(|r| &r.distribution))
            .collect(),
        ast::Item::Let(binding) => vec![&binding.value],
        ast::Item::State(state) => vec![&state.initial],
        ast::Item::Der(der) => vec![&der.value],
        ast::Item::Gravity(gravity) => vec![&gravity.value],
        ast::Item::World(world) => world.markers.iter().map(|m| &m.position).collect(),
        ast::Item::Body(body) => {
            let mut exprs = props(&body.props);
            exprs.extend(body.markers.iter().map(|m| &m.position));
            exprs
        }
        ast::Item::Joint(joint) => props(&joint.props),
        ast::Item::PointMass(point_mass) => props(&point_mass.props),
        ast::Item::Spring(spring) => props(&spring.props),
        ast::Item::Actuator(actuator) => props(&actuator.props),
        ast::Item::Drive(drive) => vec![&drive.value],
        ast::Item::Table(table) => props(&table.props),
        ast::Item::Output(output) => vec![&output.value],
        ast::Item::Instance(instance) => instance.args.iter().map(|a| &a.value).collect(),
        ast::Item::Simulation(simulation) => props(&simulation.props),
        ast::Item::Node(node) => props(&node.props),
        ast::Item::Flow(flow) => vec![&flow.value],
        ast::Item::Sampling(sampling) => sampling
            .entries
            .iter()
            .flat_map(|entry| match entry {
                ast::SamplingEntry::Setting(setting) => vec![&setting.value],
                ast::SamplingEntry::Correlation { value, .. } => vec![value],
                ast::SamplingEntry::Summary(s) | ast::SamplingEntry::Rainflow(s) => {
                    let mut exprs = vec![&s.value];
                    exprs.extend(props(&s.props));
                    exprs
                }
            })
            .collect(),
        ast::Item::Discrete(discrete) => vec![&discrete.initial],
        ast::Item::Timeline(timeline) => {
            let mut exprs = Vec::new();
            for event in &timeline.events {
                match &event.trigger {
                    ast::Trigger::At { time, .. } => exprs.push(time),
                    ast::Trigger::After { delay, .. } => exprs.extend(delay.iter()),
                    // A `crosses` condition is not an expression of its own: its operands are.
                    ast::Trigger::When {
                        condition,
                        hysteresis,
                        ..
                    } => {
                        let mut conjuncts = vec![condition];
                        while let Some(conjunct) = conjuncts.pop() {
                            match &conjunct.kind {
                                ExprKind::Binary {
                                    op: ast::BinOp::Crosses,
                                    lhs,
                                    rhs,
                                } => exprs.extend([&**lhs, &**rhs]),
                                ExprKind::Binary {
                                    op: ast::BinOp::And,
                                    lhs,
                                    rhs,
                                } if contains_crossing(conjunct) => {
                                    conjuncts.extend([&**lhs, &**rhs]);
                                }
                                _ => exprs.push(conjunct),
                            }
                        }
                        exprs.extend(hysteresis.iter());
                    }
                }
                for action in &event.actions {
                    match action {
                        ast::Action::Assign { value, .. } | ast::Action::Reinit { value, .. } => {
                            exprs.push(value);
                        }
                        ast::Action::Stop { .. }
                        | ast::Action::Log { .. }
                        | ast::Action::Warn { .. } => {}
                    }
                }
            }
            exprs
        }
    }
}

fn contains_crossing(expr: &ast::Expr) -> bool {
    match &expr.kind {
        ExprKind::Binary {
            op: ast::BinOp::Crosses,
            ..
        } => true,
        ExprKind::Binary {
            op: ast::BinOp::And,
            lhs,
            ..
        } => contains_crossing(lhs),
        _ => false,
    }
}

/// A second derivation of every expression span in the golden corpus: the text under a node's
/// span, parsed on its own, must give the same tree. Names and unit factors must span exactly
/// their own text, and children must lie inside their parents.
#[test]
fn expression_spans_reparse_to_the_same_tree() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/parse/ok");
    let mut n_checked = 0;
    for entry in std::fs::read_dir(&dir).expect("golden dir") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|ext| ext != "emtm") {
            continue;
        }
        let source = std::fs::read_to_string(&path).expect("readable");
        let file = parse_clean(&source);
        let text = |span: crate::diag::Span| &source[span.start as usize..span.end as usize];
        let mut items = Vec::new();
        for top in &file.items {
            match top {
                ast::TopItem::Model(model) => items.extend(model.items.iter()),
                ast::TopItem::Component(component) => items.extend(component.items.iter()),
                ast::TopItem::Use(_) | ast::TopItem::Enum(_) => {}
            }
        }
        for item in items {
            for root in item_exprs(item) {
                let mut nodes = Vec::new();
                each_expr(root, &mut nodes);
                for node in nodes {
                    assert!(root.span.start <= node.span.start && node.span.end <= root.span.end);
                    let node_text = text(node.span);
                    match &node.kind {
                        // The scale factor of a call with a unit spans only the unit.
                        ExprKind::Number {
                            unit: Some(unit), ..
                        } if !node_text.starts_with(|c: char| c.is_ascii_digit()) => {
                            assert_eq!(text(unit.span), node_text);
                            continue;
                        }
                        ExprKind::Number {
                            unit: Some(unit), ..
                        }
                        | ExprKind::Vector {
                            unit: Some(unit), ..
                        } => {
                            for factor in &unit.factors {
                                assert_eq!(text(factor.name.span), factor.name.name);
                            }
                        }
                        ExprKind::Path(path) => {
                            for segment in &path.segments {
                                assert_eq!(text(segment.span), segment.name);
                            }
                        }
                        ExprKind::Call { func, .. } => assert_eq!(text(func.span), func.name),
                        ExprKind::Field { field, .. } => assert_eq!(text(field.span), field.name),
                        _ => {}
                    }
                    let reparsed = tree(node_text);
                    assert_eq!(
                        reparsed,
                        print::expr(node, Spans::Hide),
                        "{node_text:?} in {}",
                        path.display()
                    );
                    n_checked += 1;
                }
            }
        }
    }
    assert!(n_checked > 300, "only {n_checked} expressions checked");
}

/// A diagnostic's labels must lie inside the text and on character boundaries, so renderers
/// can slice the source with them.
fn assert_labels_fit(source: &str, diagnostics: &[Diagnostic]) {
    for diagnostic in diagnostics {
        assert!(!diagnostic.message.is_empty());
        assert!(
            diagnostic.labels.iter().any(|label| label.primary),
            "{diagnostic:?}"
        );
        for label in &diagnostic.labels {
            let (start, end) = (label.span.start as usize, label.span.end as usize);
            assert!(
                start <= end && end <= source.len(),
                "{diagnostic:?} in {source:?}"
            );
            assert!(source.is_char_boundary(start) && source.is_char_boundary(end));
        }
    }
}

fn property_cases() -> u32 {
    std::env::var("EMTM_PROPTEST_CASES")
        .ok()
        .and_then(|value| value.parse().ok())
        .unwrap_or(512)
}

fn seeded_runner() -> TestRunner {
    let config = Config {
        cases: property_cases(),
        failure_persistence: None,
        ..Config::default()
    };
    let seed = [0x5e; 32];
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

const VALID_MODEL: &str = include_str!("../../../tests/parse/ok/crane.emtm");

#[test]
fn random_text_never_panics() {
    let alphabet = prop_oneof![
        4 => proptest::char::range(' ', '~'),
        1 => prop_oneof![Just('\n'), Just('\t'), Just('é'), Just('∞'), Just('\u{0}')],
    ];
    let strategy = proptest::collection::vec(alphabet, 0..200)
        .prop_map(|chars| chars.into_iter().collect::<String>());
    seeded_runner()
        .run(&strategy, |source| {
            let (_, diagnostics) = parse(FILE, &source);
            assert_labels_fit(&source, &diagnostics);
            Ok(())
        })
        .expect("no panic on random text");
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Insert(usize, &'static str),
    Duplicate(usize, usize),
}

#[test]
fn mutated_models_never_panic() {
    let fragments = prop_oneof![
        Just(";"),
        Just("{"),
        Just("}"),
        Just("("),
        Just(")"),
        Just("["),
        Just("]"),
        Just(","),
        Just("."),
        Just("->"),
        Just("^"),
        Just("^-"),
        Just("1e999"),
        Just(" kg"),
        Just("/*"),
        Just("//"),
        Just("\""),
        Just("if "),
        Just(" then "),
        Just(" else "),
        Just("<"),
        Just("model"),
        Just("="),
        Just("-"),
        Just("not "),
        Just("1/"),
        Just(" "),
        Just("\n"),
    ];
    let mutation = prop_oneof![
        (0..VALID_MODEL.len()).prop_map(Mutation::Delete),
        (0..VALID_MODEL.len(), fragments).prop_map(|(at, text)| Mutation::Insert(at, text)),
        (0..VALID_MODEL.len(), 1usize..40).prop_map(|(at, len)| Mutation::Duplicate(at, len)),
    ];
    let strategy = proptest::collection::vec(mutation, 1..6);
    seeded_runner()
        .run(&strategy, |mutations| {
            let mut source = VALID_MODEL.to_owned();
            for mutation in mutations {
                let clamp = |at: usize, text: &str| {
                    let mut at = at.min(text.len());
                    while !text.is_char_boundary(at) {
                        at -= 1;
                    }
                    at
                };
                match mutation {
                    Mutation::Delete(at) => {
                        let at = clamp(at, &source);
                        if at < source.len() {
                            source.remove(at);
                        }
                    }
                    Mutation::Insert(at, text) => {
                        let at = clamp(at, &source);
                        source.insert_str(at, text);
                    }
                    Mutation::Duplicate(at, len) => {
                        let start = clamp(at, &source);
                        let end = clamp(start + len, &source);
                        let copy = source[start..end].to_owned();
                        source.insert_str(end, &copy);
                    }
                }
            }
            let (_, diagnostics) = parse(FILE, &source);
            assert_labels_fit(&source, &diagnostics);
            Ok(())
        })
        .expect("no panic on mutated models");
}

/// The `emtm` blocks of `spec/syntax.md` are complete files: `emtm` blocks must parse cleanly
/// and `emtm,error` blocks must be rejected, so the chapter cannot drift from the grammar.
#[test]
fn spec_examples_parse() {
    let spec = include_str!("../../../spec/syntax.md");
    let mut n_ok = 0;
    let mut n_err = 0;
    let mut lines = spec.lines();
    while let Some(line) = lines.next() {
        let expect_error = match line.trim_end() {
            "```emtm" => false,
            "```emtm,error" => true,
            _ => continue,
        };
        let block: Vec<&str> = lines
            .by_ref()
            .take_while(|l| l.trim_end() != "```")
            .collect();
        let source = block.join("\n");
        let (_, diagnostics) = parse(FILE, &source);
        if expect_error {
            assert!(!diagnostics.is_empty(), "should fail:\n{source}");
            n_err += 1;
        } else {
            assert!(diagnostics.is_empty(), "{source}\n{diagnostics:#?}");
            n_ok += 1;
        }
    }
    assert!(
        n_ok >= 9 && n_err >= 6,
        "{n_ok} ok and {n_err} error blocks"
    );
}

/// A missing `;` is reported at the next line's first token, with a second label at the end
/// of the line where it belongs — past a trailing comment and blank lines.
#[test]
fn a_missing_semicolon_is_pointed_at_where_it_belongs() {
    let source = "model M {\n    param m: kg = 1 kg  // the mass\n\n    param l: m = 1 m;\n}\n";
    let (_, diagnostics) = parse(FileId(0), source);
    let diagnostic = diagnostics.first().expect("a syntax error");
    let secondary = diagnostic
        .labels
        .iter()
        .find(|label| !label.primary)
        .expect("a label where the `;` belongs");
    let at = secondary.span.start as usize..secondary.span.end as usize;
    assert_eq!(&source[at.clone()], "g");
    assert_eq!(at.end, source.find("kg  //").expect("kg") + 2);
    assert_eq!(secondary.message, "expected `;` after this");
}
