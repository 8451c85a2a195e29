//! The units written in a file: after numbers, vectors and calls, and in annotations.

use crate::ast::{self, ExprKind};
use crate::diag::Span;

/// A unit as written, with what it scales.
#[derive(Clone, Debug, PartialEq)]
pub struct WrittenUnit {
    /// The unit's text span.
    pub unit: Span,
    /// The literal with its unit (`1.5 bar`), or the annotation's unit alone.
    pub span: Span,
    /// The number in front, for a scalar literal.
    pub value: Option<f64>,
}

/// Every unit written in `file`, in no particular order.
pub fn units(file: &ast::File) -> Vec<WrittenUnit> {
    let mut out = Vec::new();
    for item in &file.items {
        match item {
            ast::TopItem::Model(m) => items(&m.items, &mut out),
            ast::TopItem::Component(c) => {
                for param in &c.params {
                    match &param.kind {
                        ast::ComponentParamKind::Quantity(unit) => annotation(unit, &mut out),
                        ast::ComponentParamKind::Table { x, y } => {
                            annotation(x, &mut out);
                            annotation(y, &mut out);
                        }
                        _ => {}
                    }
                    if let Some(default) = &param.default {
                        expr(default, &mut out);
                    }
                }
                items(&c.items, &mut out);
            }
            ast::TopItem::Use(_) | ast::TopItem::Enum(_) => {}
        }
    }
    out
}

fn annotation(unit: &ast::UnitExpr, out: &mut Vec<WrittenUnit>) {
    out.push(WrittenUnit {
        unit: unit.span,
        span: unit.span,
        value: None,
    });
}

fn props(props: &[ast::Property], out: &mut Vec<WrittenUnit>) {
    for p in props {
        expr(&p.value, out);
    }
}

fn items(items: &[ast::Item], out: &mut Vec<WrittenUnit>) {
    for item in items {
        match item {
            ast::Item::Param(p) => {
                if let Some(unit) = &p.unit {
                    annotation(unit, out);
                }
                if let Some(value) = &p.value {
                    expr(value, out);
                }
                if let Some(random) = &p.random {
                    expr(&random.distribution, out);
                }
            }
            ast::Item::Sampling(block) => {
                for entry in &block.entries {
                    match entry {
                        ast::SamplingEntry::Setting(p) => props(std::slice::from_ref(p), out),
                        ast::SamplingEntry::Correlation { value, .. } => expr(value, out),
                        ast::SamplingEntry::Summary(s) | ast::SamplingEntry::Rainflow(s) => {
                            if let Some(unit) = &s.unit {
                                annotation(unit, out);
                            }
                            expr(&s.value, out);
                            props(&s.props, out);
                        }
                    }
                }
            }
            ast::Item::State(s) => {
                if let Some(unit) = &s.unit {
                    annotation(unit, out);
                }
                expr(&s.initial, out);
                props(&s.props, out);
            }
            ast::Item::Let(ast::Let { unit, value, .. })
            | ast::Item::Output(ast::Output { unit, value, .. }) => {
                if let Some(unit) = unit {
                    annotation(unit, out);
                }
                expr(value, out);
            }
            ast::Item::Der(d) => expr(&d.value, out),
            ast::Item::Gravity(g) => expr(&g.value, out),
            ast::Item::World(w) => w.markers.iter().for_each(|m| expr(&m.position, out)),
            ast::Item::Body(b) => {
                props(&b.props, out);
                b.markers.iter().for_each(|m| expr(&m.position, out));
            }
            ast::Item::Joint(ast::Joint { props: p, .. })
            | ast::Item::PointMass(ast::PointMass { props: p, .. })
            | ast::Item::Spring(ast::Spring { props: p, .. })
            | ast::Item::Actuator(ast::Actuator { props: p, .. })
            | ast::Item::Table(ast::Table { props: p, .. })
            | ast::Item::Simulation(ast::Simulation { props: p, .. })
            | ast::Item::Node(ast::Node { props: p, .. }) => props(p, out),
            ast::Item::Flow(f) => expr(&f.value, out),
            ast::Item::Drive(d) => expr(&d.value, out),
            ast::Item::Instance(i) => i.args.iter().for_each(|a| expr(&a.value, out)),
            ast::Item::Discrete(d) => expr(&d.initial, out),
            ast::Item::Timeline(t) => {
                for event in &t.events {
                    match &event.trigger {
                        ast::Trigger::At { time, .. } => expr(time, out),
                        ast::Trigger::After { delay, .. } => {
                            if let Some(d) = delay {
                                expr(d, out);
                            }
                        }
                        ast::Trigger::When {
                            condition,
                            hysteresis,
                            ..
                        } => {
                            expr(condition, out);
                            if let Some(h) = hysteresis {
                                expr(h, out);
                            }
                        }
                    }
                    for action in &event.actions {
                        match action {
                            ast::Action::Assign { value, .. }
                            | ast::Action::Reinit { value, .. } => expr(value, out),
                            ast::Action::Stop { .. }
                            | ast::Action::Log { .. }
                            | ast::Action::Warn { .. } => {}
                        }
                    }
                }
            }
        }
    }
}

fn expr(e: &ast::Expr, out: &mut Vec<WrittenUnit>) {
    // An explicit stack: expressions may be deep, and this must not overflow on any input.
    let mut stack = vec![e];
    while let Some(e) = stack.pop() {
        match &e.kind {
            ExprKind::Number { value, unit } => {
                if let Some(unit) = unit {
                    out.push(WrittenUnit {
                        unit: unit.span,
                        span: e.span,
                        value: Some(*value),
                    });
                }
            }
            ExprKind::Vector { elements, unit } => {
                if let Some(unit) = unit {
                    out.push(WrittenUnit {
                        unit: unit.span,
                        span: e.span,
                        value: None,
                    });
                }
                stack.extend(elements);
            }
            ExprKind::Path(_) | ExprKind::Time | ExprKind::Bool(_) => {}
            ExprKind::Unary { operand, .. } => stack.push(operand),
            ExprKind::Binary { lhs, rhs, .. } => {
                stack.push(lhs);
                stack.push(rhs);
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                stack.push(cond);
                stack.push(then);
                stack.push(otherwise);
            }
            ExprKind::Call { args, .. } => stack.extend(args),
            ExprKind::Field { base, .. } => stack.push(base),
            ExprKind::Match { scrutinee, arms } => {
                stack.push(scrutinee);
                stack.extend(arms.iter().map(|a| &a.value));
            }
        }
    }
}
