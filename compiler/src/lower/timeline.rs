//! The time diagram: `timeline` blocks lowered to events with their triggers and actions.
//!
//! Every expression an event needs becomes an SI expression in the arena; code generation
//! turns them into the zero-crossing and event-value functions the runtime calls. Here the
//! rules that make an event meaningful are checked: an `at` time fixed for the run, a `when`
//! condition that is one comparison of compatible quantities which can change during the run
//! (plus discrete conditions joined with `and`), assignments only to discrete variables and
//! `reinit` only of continuous states.

use std::collections::HashMap;
use std::ops::Div as _;

use emtm_runtime::model::hybrid::Direction;

use crate::ast::{self, BinOp, ExprKind};
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::discrete::DiscreteType;
use crate::lower::expr::Target;
use crate::lower::scope::{DeclId, ScopeId};
use crate::lower::{Lowerer, ir};
use crate::symbolic::expr::{ExprId, Node, Var};
use crate::units::Dimension;

/// What an expression can depend on, for the rules above.
#[derive(Clone, Copy, Debug, Default)]
struct Dependencies {
    /// `time`, a coordinate, a rate or a state: it changes continuously during a run.
    continuous: bool,
    /// A discrete variable: it changes only at events.
    discrete: bool,
}

impl<'a> Lowerer<'a> {
    fn dependencies(&self, expr: ExprId) -> Dependencies {
        let n_params = self.values.params.len() as u32;
        let mut deps = Dependencies::default();
        for node in self.arena.reachable(&[expr]) {
            if let Node::Var(var) = self.arena.node(node) {
                match var {
                    Var::Param(j) if j >= n_params => deps.discrete = true,
                    Var::Param(_) => {}
                    Var::Time | Var::Coord(_) | Var::Rate(_) | Var::State(_) => {
                        deps.continuous = true;
                    }
                }
            }
        }
        deps
    }

    /// Lower every event of every `timeline` block, in declaration order.
    pub(super) fn events(&mut self, decls: &[DeclId]) -> Option<Vec<ir::Event>> {
        // Event names first, so `after` may refer to an event declared later.
        let mut index: HashMap<(ScopeId, String), usize> = HashMap::new();
        let mut written: Vec<(ScopeId, &'a ast::Event)> = Vec::new();
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Timeline(timeline) = decl.item else {
                continue;
            };
            for event in &timeline.events {
                let key = (decl.scope, event.name.name.clone());
                if let Some(&first) = index.get(&key) {
                    let first_span = written[first].1.name.span;
                    let what = format!("event `{}`", self.flat.qualified(decl.scope, &key.1));
                    self.error(Diagnostic::duplicate(&what, event.name.span, first_span));
                    continue;
                }
                index.insert(key, written.len());
                written.push((decl.scope, event));
            }
        }
        let mut events = Vec::new();
        let mut ok = true;
        for &(scope, event) in &written {
            match self.event(scope, event, &index) {
                Some(lowered) => events.push(lowered),
                None => ok = false,
            }
        }
        ok.then_some(events)
    }

    fn event(
        &mut self,
        scope: ScopeId,
        event: &ast::Event,
        index: &HashMap<(ScopeId, String), usize>,
    ) -> Option<ir::Event> {
        let trigger = self.trigger(scope, event, index);
        let mut actions = Vec::new();
        let mut ok = true;
        for action in &event.actions {
            match self.action(scope, action) {
                Some(lowered) => actions.push(lowered),
                None => ok = false,
            }
        }
        let (trigger, shown) = trigger?;
        if !ok {
            return None;
        }
        Some(ir::Event {
            name: self.flat.qualified(scope, &event.name.name),
            trigger,
            actions,
            trigger_text: String::new(),
            trigger_span: event.trigger.span(),
            shown,
            span: event.name.span,
        })
    }

    fn trigger(
        &mut self,
        scope: ScopeId,
        event: &ast::Event,
        index: &HashMap<(ScopeId, String), usize>,
    ) -> Option<(ir::Trigger, Vec<ir::Shown>)> {
        match &event.trigger {
            ast::Trigger::At { time, .. } => {
                let at = self.scalar_of(scope, time, Dimension::TIME, "an event time")?;
                let deps = self.dependencies(at);
                if deps.continuous || deps.discrete {
                    let what = self
                        .first_non_param(at)
                        .or_else(|| self.first_discrete(at))
                        .unwrap_or_default();
                    self.error(
                        Diagnostic::new(
                            Code::EventTimeNotConstant,
                            "an `at` time must be fixed for the whole run",
                        )
                        .primary(time.span, format!("this depends on {what}"))
                        .help("use parameters and constants; for a time that depends on the state, use `when time >= ...` or `after`"),
                    );
                    return None;
                }
                Some((ir::Trigger::At(at), Vec::new()))
            }
            ast::Trigger::After {
                event: earlier,
                delay,
                ..
            } => {
                let Some(&target) = index.get(&(scope, earlier.name.clone())) else {
                    let mut names: Vec<&str> = index
                        .keys()
                        .filter(|(s, _)| *s == scope)
                        .map(|(_, n)| n.as_str())
                        .collect();
                    names.sort_unstable();
                    let mut d = Diagnostic::new(
                        Code::UnknownEvent,
                        format!("no event `{}` in this timeline", earlier.name),
                    )
                    .primary(earlier.span, "not an event of this model or component");
                    if let Some(s) = crate::diag::suggest::did_you_mean(&earlier.name, names) {
                        d = d.help(format!("did you mean `{s}`?"));
                    }
                    self.error(d);
                    return None;
                };
                let delay = match delay {
                    Some(delay) => self.scalar_of(scope, delay, Dimension::TIME, "a delay")?,
                    None => self.arena.zero(),
                };
                Some((
                    ir::Trigger::After {
                        event: target,
                        delay,
                    },
                    Vec::new(),
                ))
            }
            ast::Trigger::When {
                condition,
                hysteresis,
                ..
            } => self.when(scope, condition, hysteresis.as_ref()),
        }
    }

    /// `when crossing and guard and ...`: one comparison that can change continuously, and
    /// any number of discrete conditions.
    fn when(
        &mut self,
        scope: ScopeId,
        condition: &ast::Expr,
        hysteresis: Option<&ast::Expr>,
    ) -> Option<(ir::Trigger, Vec<ir::Shown>)> {
        let mut conjuncts = Vec::new();
        flatten_and(condition, &mut conjuncts);

        let mut crossing: Option<(ExprId, Direction, Dimension, Vec<ir::Shown>, Span)> = None;
        let mut guards: Vec<ExprId> = Vec::new();
        let mut ok = true;
        for conjunct in conjuncts {
            if let ExprKind::Binary { op, lhs, rhs } = &conjunct.kind {
                let direction = match op {
                    BinOp::Gt | BinOp::Ge => Some(Direction::Rising),
                    BinOp::Lt | BinOp::Le => Some(Direction::Falling),
                    BinOp::Crosses => Some(Direction::Both),
                    _ => None,
                };
                if let Some(direction) = direction {
                    let Some((root, dim, shown, continuous)) =
                        self.comparison(scope, op, lhs, rhs, conjunct.span)
                    else {
                        ok = false;
                        continue;
                    };
                    if continuous || *op == BinOp::Crosses {
                        if let Some((.., first_span)) = &crossing {
                            self.error(
                                Diagnostic::new(
                                    Code::SeveralCrossings,
                                    "a `when` condition can watch one crossing",
                                )
                                .primary(conjunct.span, "second comparison that changes during the run")
                                .secondary(*first_span, "first one")
                                .help("declare a second event, or make the further conditions discrete"),
                            );
                            ok = false;
                            continue;
                        }
                        crossing = Some((root, direction, dim, shown, conjunct.span));
                        continue;
                    }
                }
            }
            // A further condition: it may only change at events.
            let Some(typed) = self.expr(scope, conjunct) else {
                ok = false;
                continue;
            };
            let Some(guard) = self.expect_boolean(&typed, conjunct.span) else {
                ok = false;
                continue;
            };
            if self.dependencies(guard).continuous {
                let what = self.first_non_param(guard).unwrap_or_default();
                let equality = matches!(
                    conjunct.kind,
                    ExprKind::Binary {
                        op: BinOp::Eq | BinOp::Ne,
                        ..
                    }
                );
                let mut d = Diagnostic::new(
                    Code::EventConditionNotCrossing,
                    "this part of a `when` condition changes during the run but is not a crossing",
                )
                .primary(conjunct.span, format!("depends on {what}"));
                d = if equality {
                    d.help("a continuous value never equals another exactly: write `a crosses b`")
                } else {
                    d.help("write it as a comparison `a < b`, `a > b` or `a crosses b`")
                };
                self.error(d);
                ok = false;
                continue;
            }
            guards.push(guard);
        }
        if !ok {
            return None;
        }
        let guard = guards.into_iter().reduce(|a, b| self.arena.and(a, b));
        let Some((root, direction, dim, shown, _)) = crossing else {
            // Only discrete conditions: the event fires when they become true at an event
            // instant, which the runtime sees as a guard on a comparison that always holds.
            let guard = guard?;
            if !self.dependencies(guard).discrete {
                self.never_fires(condition.span);
                return None;
            }
            if let Some(band) = hysteresis {
                self.error(
                    Diagnostic::new(
                        Code::InvalidHysteresis,
                        "a condition of discrete values has no band to keep",
                    )
                    .primary(
                        band.span,
                        "a hysteresis needs a crossing of a continuous value",
                    )
                    .help("remove it: a mode changes only at events, so it cannot chatter"),
                );
                return None;
            }
            let one = self.arena.one();
            return Some((
                ir::Trigger::When {
                    root: one,
                    direction: Direction::Rising,
                    hysteresis: None,
                    guard: Some(guard),
                },
                Vec::new(),
            ));
        };
        let hysteresis = match hysteresis {
            Some(band) => {
                let value = self.scalar_of(scope, band, dim, "a hysteresis band")?;
                let deps = self.dependencies(value);
                if deps.continuous {
                    let what = self.first_non_param(value).unwrap_or_default();
                    self.error(
                        Diagnostic::new(
                            Code::InvalidHysteresis,
                            "a hysteresis band must not change during a segment",
                        )
                        .primary(band.span, format!("this depends on {what}")),
                    );
                    return None;
                }
                if let Some(width) = self.arena.as_const(value).filter(|w| *w < 0.0) {
                    self.error(
                        Diagnostic::new(
                            Code::InvalidHysteresis,
                            "a hysteresis band cannot be negative",
                        )
                        .primary(band.span, format!("this is {width} in SI units")),
                    );
                    return None;
                }
                Some(value)
            }
            None => None,
        };
        Some((
            ir::Trigger::When {
                root,
                direction,
                hysteresis,
                guard,
            },
            shown,
        ))
    }

    /// The two sides of a comparison in a `when` condition: `lhs - rhs` as the root, its
    /// dimension, the values to show in the event log, and whether it can change
    /// continuously. A `crosses` of constants and parameters only is reported; other
    /// comparisons of them are further conditions, checked as a whole condition.
    fn comparison(
        &mut self,
        scope: ScopeId,
        op: &BinOp,
        lhs: &ast::Expr,
        rhs: &ast::Expr,
        span: Span,
    ) -> Option<(ExprId, Dimension, Vec<ir::Shown>, bool)> {
        let a = self.expr(scope, lhs);
        let b = self.expr(scope, rhs);
        let (a, b) = (a?, b?);
        for (t, t_span) in [(&a, lhs.span), (&b, rhs.span)] {
            if t.boolean || t.enumeration.is_some() || t.as_scalar().is_none() {
                self.error(
                    Diagnostic::new(
                        Code::EventConditionUnits,
                        "a crossing compares two scalar quantities",
                    )
                    .primary(t_span, format!("this is {}", t.shape_name())),
                );
                return None;
            }
        }
        if a.dim != b.dim {
            self.error(
                Diagnostic::new(
                    Code::EventConditionUnits,
                    "the two sides of this condition have different dimensions",
                )
                .primary(rhs.span, format!("this has dimension {}", b.dim.describe()))
                .secondary(lhs.span, format!("this has dimension {}", a.dim.describe())),
            );
            return None;
        }
        let (x, y) = (a.as_scalar()?, b.as_scalar()?);
        let root = self.arena.sub(x, y);
        let deps = self.dependencies(root);
        if *op == BinOp::Crosses && !deps.continuous && !deps.discrete {
            // A crossing of constants can never happen, whatever else the condition says.
            self.never_fires(span);
            return None;
        }
        let (scale, unit) = self.display_unit(rhs, a.dim);
        let shown = vec![
            ir::Shown {
                label: String::new(),
                label_span: lhs.span,
                value: x,
                scale,
                unit: unit.clone(),
            },
            ir::Shown {
                label: String::new(),
                label_span: rhs.span,
                value: y,
                scale,
                unit,
            },
        ];
        Some((root, a.dim, shown, deps.continuous))
    }

    fn never_fires(&mut self, span: Span) {
        self.error(
            Diagnostic::new(Code::EventNeverFires, "this condition can never change during a run")
                .primary(span, "it involves only constants and parameters")
                .help("compare something that moves: a coordinate, a state, `time`, or a discrete variable"),
        );
    }

    /// The unit the event log prints a crossing's values in: the unit of a literal on the
    /// right (`1.3 m`, `150 bar`), else SI.
    fn display_unit(&mut self, rhs: &ast::Expr, dim: Dimension) -> (f64, String) {
        if let ExprKind::Number {
            unit: Some(unit), ..
        } = &rhs.kind
            && let Some((scale, _)) = self.unit(unit)
        {
            return (scale, crate::lower::items::unit_text(unit));
        }
        let unit = if dim.is_dimensionless() {
            String::new()
        } else {
            dim.symbol()
        };
        (1.0, unit)
    }

    fn action(&mut self, scope: ScopeId, action: &ast::Action) -> Option<ir::Action> {
        match action {
            ast::Action::Assign { target, value, .. } => {
                let (var, ty) = self.assigned_discrete(scope, target)?;
                let expected = match ty {
                    DiscreteType::Enum(e) => Some(e),
                    DiscreteType::Int | DiscreteType::Bool => None,
                };
                let typed = self.expr_expecting(scope, value, expected)?;
                let what = format!("the value assigned to `{}`", target.dotted());
                let value = self.check_discrete_value(ty, &typed, value.span, &what)?;
                Some(ir::Action::Assign { var, value })
            }
            ast::Action::Reinit {
                target,
                rate,
                value,
                ..
            } => {
                let (state, dim) = self.reinit_target(scope, target, *rate)?;
                let what = format!("the new value of `{}`", target.dotted());
                let value = self.scalar_of(scope, value, dim, &what)?;
                Some(ir::Action::Reinit {
                    target: state,
                    value,
                })
            }
            ast::Action::Stop { reason, .. } => Some(ir::Action::Stop {
                reason: reason.clone().unwrap_or_default(),
            }),
            ast::Action::Log { text, .. } => Some(ir::Action::Log { text: text.clone() }),
            ast::Action::Warn { text, .. } => Some(ir::Action::Warn { text: text.clone() }),
        }
    }

    /// The discrete variable an assignment writes.
    fn assigned_discrete(
        &mut self,
        scope: ScopeId,
        target: &ast::Path,
    ) -> Option<(usize, DiscreteType)> {
        let Target::Decl(id) = self.resolve_path(scope, target)? else {
            self.not_assignable(target, "this is not a variable");
            return None;
        };
        match self.flat.decl(id).item {
            ast::Item::Discrete(discrete) => {
                let ty = self.discrete_type(&discrete.ty)?;
                Some((self.states.discrete_index[&id] as usize, ty))
            }
            ast::Item::State(_) | ast::Item::Node(_) => {
                self.error(
                    Diagnostic::new(
                        Code::AssignContinuous,
                        format!("`{}` is a continuous state", target.dotted()),
                    )
                    .primary(target.span, "only discrete variables can be assigned")
                    .help(format!(
                        "set a state with `reinit({}, value);`",
                        target.dotted()
                    )),
                );
                None
            }
            ast::Item::Joint(joint) if joint.kind != ast::JointKind::Fixed => {
                self.error(
                    Diagnostic::new(
                        Code::AssignContinuous,
                        format!("`{}` is a joint coordinate", target.dotted()),
                    )
                    .primary(target.span, "only discrete variables can be assigned")
                    .help(format!(
                        "set it with `reinit({0}, value);` or its rate with `reinit(der({0}), value);`",
                        target.dotted()
                    )),
                );
                None
            }
            other => {
                let what = crate::lower::expr::item_kind_name(other);
                self.not_assignable(target, &format!("this is {what}"));
                None
            }
        }
    }

    fn not_assignable(&mut self, target: &ast::Path, label: &str) {
        self.error(
            Diagnostic::new(
                Code::AssignContinuous,
                format!("`{}` cannot be assigned", target.dotted()),
            )
            .primary(target.span, label)
            .note("events assign discrete variables (`discrete valve: Valve = lock;`)"),
        );
    }

    /// The state a `reinit` writes, with its dimension.
    fn reinit_target(
        &mut self,
        scope: ScopeId,
        target: &ast::Path,
        rate: bool,
    ) -> Option<(ir::StateRef, Dimension)> {
        let Target::Decl(id) = self.resolve_path(scope, target)? else {
            self.not_reinitializable(target, "this is not a state");
            return None;
        };
        match self.flat.decl(id).item {
            ast::Item::State(_) if !rate => {
                let k = self.states.state_index[&id];
                let dim = self.decl_value_dim(id, target.span)?;
                Some((ir::StateRef::State(k), dim))
            }
            // A compressible node's pressure is a state; a node of given pressure has none.
            ast::Item::Node(_) if !rate => match self.states.state_index.get(&id) {
                Some(&k) => Some((ir::StateRef::State(k), Dimension::PRESSURE)),
                None => {
                    self.not_reinitializable(
                        target,
                        "a node of given pressure has no state: its pressure is an expression",
                    );
                    None
                }
            },
            ast::Item::Joint(joint) if joint.kind != ast::JointKind::Fixed => {
                let k = self.mechanism.coord_index[&id];
                let dim = self.mechanism.coord_dims[k as usize];
                if rate {
                    Some((ir::StateRef::Rate(k), dim.div(Dimension::TIME)))
                } else {
                    Some((ir::StateRef::Coord(k), dim))
                }
            }
            ast::Item::State(_) | ast::Item::Node(_) => {
                self.not_reinitializable(
                    target,
                    "a first-order state has no rate of its own: reinitialize the state",
                );
                None
            }
            ast::Item::Discrete(_) => {
                self.error(
                    Diagnostic::new(
                        Code::ReinitDiscrete,
                        format!("`{}` is a discrete variable", target.dotted()),
                    )
                    .primary(target.span, "`reinit` sets continuous states")
                    .help(format!("assign it: `{} = value;`", target.dotted())),
                );
                None
            }
            other => {
                let what = crate::lower::expr::item_kind_name(other);
                self.not_reinitializable(target, &format!("this is {what}"));
                None
            }
        }
    }

    fn decl_value_dim(&mut self, id: DeclId, span: Span) -> Option<Dimension> {
        let value = self.target_value(Target::Decl(id), span)?;
        Some(value.dim)
    }

    fn not_reinitializable(&mut self, target: &ast::Path, label: &str) {
        self.error(
            Diagnostic::new(
                Code::ReinitTarget,
                format!("`{}` cannot be reinitialized", target.dotted()),
            )
            .primary(target.span, label)
            .note("`reinit` sets a state, a joint coordinate, or a joint's rate with `der(joint)`"),
        );
    }
}

/// The conjuncts of `a and b and c`, left to right.
fn flatten_and<'e>(expr: &'e ast::Expr, out: &mut Vec<&'e ast::Expr>) {
    match &expr.kind {
        ExprKind::Binary {
            op: BinOp::And,
            lhs,
            rhs,
        } => {
            flatten_and(lhs, out);
            flatten_and(rhs, out);
        }
        _ => out.push(expr),
    }
}
