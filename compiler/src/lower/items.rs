//! Lowering the non-mechanical declarations: parameters, lets, states and their equations,
//! outputs, the simulation block; and the driver that visits every declaration.

use crate::ast;
use crate::diag::{Code, Diagnostic};
use crate::lower::Lowerer;
use crate::lower::ir;
use crate::lower::scope::DeclId;
use crate::lower::value::{Typed, Value};
use crate::symbolic::eval::{Env, eval_one};
use crate::symbolic::expr::{ExprId, Node, Var};
use std::ops::Div as _;

use crate::units::Dimension;
use emtm_runtime::solvers::{MAX_OUTPUT_ROWS, MIN_RTOL};

impl<'a> Lowerer<'a> {
    /// Lower everything and assemble the model.
    pub(super) fn run(&mut self) -> Option<ir::Lowered> {
        // Parameters first: their values are needed to check masses and inertias.
        let decls: Vec<DeclId> = (0..self.flat.decls.len() as u32).map(DeclId).collect();
        // Long chains of definitions are lowered dependencies first, so that lowering one on
        // demand never recurses far (see `order.rs`).
        let plan = self.plan_definitions();
        for &id in &plan.for_params {
            self.lower_definition(id);
        }
        for &id in &decls {
            if let ast::Item::Param(_) = self.flat.decl(id).item {
                self.param(id);
            }
        }
        // Then the initial modes, with which compile-time checks evaluate expressions.
        let discretes = self.discretes(&decls);
        self.collect_world_markers();
        self.check_body_markers();
        let kinematics = self.kinematics();
        for &id in &plan.rest {
            self.lower_definition(id);
        }
        for &id in &decls {
            match self.flat.decl(id).item {
                ast::Item::Let(_) => {
                    self.let_value(id);
                }
                ast::Item::Table(_) => {
                    self.table(id);
                }
                _ => {}
            }
        }
        self.check_table_arguments();
        let states = self.states(&decls);
        let coords = self.coords(&decls);
        let generalized_forces = self.generalized_forces(&decls);
        let elastic_potential = self.elastic_potential(&decls);
        let inertials = self.inertials(&decls, states.as_deref());
        let gravity = self.gravity(&decls);
        let outputs = self.outputs(&decls);
        let events = self.events(&decls);
        let simulation = self.simulation(&decls);
        let sampling = self.sampling(&decls, outputs.as_deref().unwrap_or(&[]));
        let params: Vec<ir::Param> = self.values.params.iter().flatten().cloned().collect();
        if params.len() != self.values.params.len() || self.diags.has_errors() {
            return None;
        }
        let inertials = inertials?;
        let figure = self.figure(&decls, &inertials)?;
        // Every coordinate's joint carries a body, so every axis is known.
        let axes = kinematics?
            .axes
            .iter()
            .cloned()
            .collect::<Option<Vec<_>>>()?;
        Some(ir::Lowered {
            name: self.name.clone(),
            arena: std::mem::take(&mut self.arena),
            params,
            coords: coords?,
            states: states?,
            inertials,
            axes,
            gravity: gravity?,
            generalized_forces: generalized_forces?,
            elastic_potential: elastic_potential?,
            outputs: outputs?,
            discretes: discretes?,
            events: events?,
            simulation,
            sampling,
            folds: std::mem::take(&mut self.values.folds),
            figure,
        })
    }

    /// A parameter's symbolic value (its variable) with its dimension; lowers the declaration
    /// on first use.
    pub(super) fn param(&mut self, id: DeclId) -> Option<Typed> {
        self.memoized(
            |l| &mut l.values.param_slots,
            id,
            |l| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    format!("parameter `{}` depends on itself", l.qualified_name(id)),
                )
                .primary(l.decl_span(id), "its value refers back to it")
            },
            |l| l.lower_param(id),
        )
    }

    fn lower_param(&mut self, id: DeclId) -> Option<Typed> {
        let decl = self.flat.decl(id);
        let ast::Item::Param(p) = decl.item else {
            return None;
        };
        let name = self.qualified_name(id);
        let index = self.values.param_index[&id];
        let declared = match &p.unit {
            Some(u) => Some((self.unit(u)?, u)),
            None => None,
        };
        let random = match &p.random {
            Some(spec) => {
                let dim = declared.map(|((_, dim), _)| dim);
                let (law, law_dim) = self.distribution(decl.scope, &spec.distribution, dim)?;
                Some((spec, law, law_dim))
            }
            None => None,
        };
        let (expr, value_dim, value_span) = match (&p.value, &random) {
            (Some(value_expr), _) => {
                let value = self.expr(decl.scope, value_expr)?;
                let Some(expr) = value.as_scalar() else {
                    self.error(
                        Diagnostic::new(Code::TypeMismatch, "parameters are scalars")
                            .primary(value_expr.span, format!("this is {}", value.shape_name())),
                    );
                    return None;
                };
                (expr, value.dim, value_expr.span)
            }
            // Without a value the nominal one (for runs that do not sample) is the mean.
            (None, Some((spec, law, law_dim))) => {
                (self.arena.constant(law.mean()), *law_dim, spec.span)
            }
            (None, None) => return None,
        };
        if let (Some((spec, _, law_dim)), Some(_)) = (&random, &p.value)
            && *law_dim != value_dim
        {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("the distribution of `{name}` does not match its value"),
                )
                .primary(
                    spec.distribution.span,
                    format!("this draws values of dimension {}", law_dim.describe()),
                )
                .secondary(
                    value_span,
                    format!("this has dimension {}", value_dim.describe()),
                ),
            );
            return None;
        }
        let dim = match declared {
            Some(((_, dim), unit)) => {
                if value_dim != dim {
                    self.error(
                        Diagnostic::new(
                            Code::UnitMismatch,
                            format!("the value of `{name}` does not match its unit"),
                        )
                        .primary(
                            value_span,
                            format!("this has dimension {}", value_dim.describe()),
                        )
                        .secondary(unit.span, format!("declared as {}", dim.describe())),
                    );
                    return None;
                }
                dim
            }
            None => value_dim,
        };
        if let Some(var) = self
            .first_non_param(expr)
            .or_else(|| self.first_discrete(expr))
        {
            self.error(
                Diagnostic::new(
                    Code::ParamNotConstant,
                    format!("parameter `{name}` depends on {var}"),
                )
                .primary(
                    value_span,
                    "a parameter's value may use only numbers and other parameters",
                )
                .help("use `let` for quantities that change during the run"),
            );
            return None;
        }
        let si_value = eval_one(&self.arena, expr, &self.param_env());
        let mut param_expr = expr;
        if !si_value.is_finite() {
            self.error(
                Diagnostic::new(
                    Code::NonFiniteValue,
                    format!("parameter `{name}` evaluates to {si_value}"),
                )
                .primary(value_span, "this is not a finite number"),
            );
            return None;
        }
        self.values.param_values[index as usize] = si_value;
        // Monte-Carlo runs draw a random parameter, unless a `--set` binds it.
        let mut is_random = false;
        if let Some((spec, law, _)) = random {
            is_random = true;
            self.values.random_params.push(ir::RandomParam {
                param: index,
                name: name.clone(),
                distribution: law,
                per_cycle: spec.per_cycle.is_some(),
                span: spec.span,
            });
            // The parameter is an input of its own even when its nominal value is computed
            // from others, so that the drawn value is the one used.
            param_expr = self.arena.var(Var::Param(index));
        }
        let (unit_text, unit_scale) = match declared {
            Some(((scale, _), unit)) => (Some(unit_text(unit)), scale),
            None => (None, 1.0),
        };
        let derived = !is_random
            && self
                .arena
                .reachable(&[param_expr])
                .iter()
                .any(|&n| matches!(self.arena.node(n), Node::Var(Var::Param(_))));
        self.values.params[index as usize] = Some(ir::Param {
            derived,
            name,
            dim,
            value: si_value,
            unit_text,
            unit_scale,
            expr: param_expr,
            span: p.span,
            name_span: p.name.span,
        });
        if derived {
            // A parameter computed from others stays their function, so that changing an
            // input parameter at run time (a parameter sweep, Monte Carlo) updates it too.
            return Some(Typed::scalar(param_expr, dim));
        }
        let var = self.arena.var(Var::Param(index));
        Some(Typed::scalar(var, dim))
    }

    /// Evaluation environment holding the parameter values known so far.
    pub(super) fn param_env(&self) -> Env<'_> {
        Env {
            time: 0.0,
            coords: &[],
            rates: &[],
            states: &[],
            params: &self.values.param_values,
        }
    }

    /// Evaluate a parameter-only expression with the current parameter values.
    pub(super) fn constant_value(&self, expr: ExprId) -> Option<f64> {
        if self.first_non_param(expr).is_some() {
            return None;
        }
        Some(eval_one(&self.arena, expr, &self.param_env()))
    }

    /// The first variable other than a parameter that `expr` depends on, described in words.
    pub(super) fn first_non_param(&self, expr: ExprId) -> Option<String> {
        for node in self.arena.reachable(&[expr]) {
            if let Node::Var(var) = self.arena.node(node) {
                let what = match var {
                    Var::Param(_) => continue,
                    Var::Time => "`time`".to_string(),
                    Var::Coord(k) => format!("coordinate `{}`", self.coord_name(k)),
                    Var::Rate(k) => format!("the rate of coordinate `{}`", self.coord_name(k)),
                    Var::State(k) => format!("state `{}`", self.state_name(k)),
                };
                return Some(what);
            }
        }
        None
    }

    /// The first discrete variable `expr` depends on, described in words. Discrete values
    /// are inputs of the code like parameters, but change at events.
    pub(super) fn first_discrete(&self, expr: ExprId) -> Option<String> {
        let n_params = self.values.params.len() as u32;
        for node in self.arena.reachable(&[expr]) {
            if let Node::Var(Var::Param(j)) = self.arena.node(node)
                && j >= n_params
            {
                let name = self
                    .states
                    .discretes
                    .get((j - n_params) as usize)
                    .and_then(|d| d.as_ref())
                    .map(|d| d.name.clone())
                    .or_else(|| {
                        let index = j - n_params;
                        self.states
                            .discrete_index
                            .iter()
                            .find(|(_, k)| **k == index)
                            .map(|(decl, _)| self.qualified_name(*decl))
                    })
                    .unwrap_or_else(|| format!("#{j}"));
                return Some(format!("discrete variable `{name}`"));
            }
        }
        None
    }

    pub(super) fn coord_name(&self, k: u32) -> String {
        let decl = self
            .mechanism
            .coord_index
            .iter()
            .find(|(_, c)| **c == k)
            .map(|(d, _)| *d);
        decl.map_or_else(|| format!("#{k}"), |d| self.qualified_name(d))
    }

    pub(super) fn state_name(&self, k: u32) -> String {
        let decl = self
            .states
            .state_index
            .iter()
            .find(|(_, c)| **c == k)
            .map(|(d, _)| *d);
        decl.map_or_else(|| format!("#{k}"), |d| self.qualified_name(d))
    }

    pub(super) fn decl_span(&self, id: DeclId) -> crate::diag::Span {
        let item = self.flat.decl(id).item;
        match crate::lower::scope::declared_name(item) {
            Some(name) => name.span,
            None => crate::diag::Span::default(),
        }
    }

    pub(super) fn let_value(&mut self, id: DeclId) -> Option<Typed> {
        self.memoized(
            |l| &mut l.values.let_slots,
            id,
            |l| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    format!("`{}` depends on itself", l.qualified_name(id)),
                )
                .primary(l.decl_span(id), "its value refers back to it")
            },
            |l| {
                let decl = l.flat.decl(id);
                match decl.item {
                    ast::Item::Let(v) => {
                        l.checked_expr(decl.scope, &v.value, v.unit.as_ref(), &v.name.name)
                    }
                    // An output is a named value too; other expressions may use it.
                    ast::Item::Output(o) => {
                        l.checked_expr(decl.scope, &o.value, o.unit.as_ref(), &o.name.name)
                    }
                    _ => None,
                }
            },
        )
    }

    /// Lower an expression and check it against an optional declared unit.
    pub(super) fn checked_expr(
        &mut self,
        scope: crate::lower::scope::ScopeId,
        expr: &ast::Expr,
        unit: Option<&ast::UnitExpr>,
        name: &str,
    ) -> Option<Typed> {
        let declared = match unit {
            Some(u) => Some((self.unit(u)?.1, u.span)),
            None => None,
        };
        let value = self.expr(scope, expr)?;
        if let Some((dim, span)) = declared
            && dim != value.dim
        {
            self.cycle_error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("`{name}` does not have its declared unit"),
                )
                .primary(
                    expr.span,
                    format!("this has dimension {}", value.dim.describe()),
                )
                .secondary(span, format!("declared as {}", dim.describe())),
            );
            return None;
        }
        Some(value)
    }

    /// The dimension of an undeclared-unit state, from its initial value.
    pub(super) fn state_initial_dim(&mut self, id: DeclId) -> Option<Dimension> {
        let decl = self.flat.decl(id);
        let ast::Item::State(s) = decl.item else {
            return None;
        };
        self.memoized(
            |l| &mut l.states.state_dims,
            id,
            |l| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    format!(
                        "the unit of state `{}` comes from its initial value, which depends on the state itself",
                        l.qualified_name(id)
                    ),
                )
                .primary(s.name.span, "no unit declared here")
                .help(format!("declare the unit: `state {}: <unit> = ...;`", s.name.name))
            },
            |l| {
                let mut probe = crate::diag::Diagnostics::default();
                std::mem::swap(&mut probe, &mut l.diags);
                let t = l.expr(decl.scope, &s.initial);
                std::mem::swap(&mut probe, &mut l.diags);
                // Errors in the initial value are reported once, where the state is lowered.
                t.map(|t| t.dim)
            },
        )
    }

    fn states(&mut self, decls: &[DeclId]) -> Option<Vec<ir::StateVar>> {
        let mut states: Vec<Option<ir::StateVar>> = vec![None; self.states.state_index.len()];
        let mut ok = true;
        let mut equations: Vec<Vec<(DeclId, &'a ast::DerEquation)>> =
            vec![Vec::new(); states.len()];
        for &id in decls {
            let decl = self.flat.decl(id);
            if let ast::Item::Der(eq) = decl.item {
                match self.resolve_path(decl.scope, &eq.target) {
                    Some(crate::lower::expr::Target::Decl(target)) => {
                        match self.flat.decl(target).item {
                            ast::Item::State(_) => {
                                equations[self.states.state_index[&target] as usize].push((id, eq))
                            }
                            other => {
                                let what = crate::lower::expr::item_kind_name(other);
                                let mut d = Diagnostic::new(
                                    Code::DerOfNonState,
                                    format!(
                                        "`der({})` needs a state, but `{}` is {what}",
                                        eq.target.dotted(),
                                        eq.target.dotted()
                                    ),
                                )
                                .primary(eq.target.span, "not declared with `state`");
                                if matches!(other, ast::Item::Joint(_)) {
                                    d = d.note("joint coordinates get their equations from the Lagrange derivation");
                                }
                                if matches!(other, ast::Item::Node(_)) {
                                    d = d.note("a node's pressure equation is generated from its volume and the flows into and out of it");
                                }
                                self.error(d);
                                ok = false;
                            }
                        }
                    }
                    Some(_) => {
                        self.error(
                            Diagnostic::new(
                                Code::DerOfNonState,
                                format!("`der({})` needs a state", eq.target.dotted()),
                            )
                            .primary(eq.target.span, "not declared with `state`"),
                        );
                        ok = false;
                    }
                    None => ok = false,
                }
            }
        }
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::State(s) = decl.item else {
                continue;
            };
            let k = self.states.state_index[&id] as usize;
            let name = self.qualified_name(id);
            let dim = match &s.unit {
                Some(u) => self.unit(u).map(|(_, d)| d),
                None => self.state_initial_dim(id),
            };
            let initial = self.checked_expr(decl.scope, &s.initial, s.unit.as_ref(), &name);
            let initial = initial.and_then(|t| self.initial_scalar(t, &s.initial, &name));
            let eqs = &equations[k];
            if eqs.is_empty() {
                self.error(
                    Diagnostic::new(
                        Code::MissingEquation,
                        format!("state `{name}` has no equation"),
                    )
                    .primary(s.name.span, "declared here")
                    .help(format!("add `der({}) = ...;`", s.name.name)),
                );
                ok = false;
                continue;
            }
            for extra in &eqs[1..] {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateEquation,
                        format!("state `{name}` has more than one equation"),
                    )
                    .primary(extra.1.span, "second equation")
                    .secondary(eqs[0].1.span, "first equation"),
                );
                ok = false;
            }
            let (eq_id, eq) = eqs[0];
            let Some(dim) = dim else {
                ok = false;
                continue;
            };
            self.check_props(&s.props, &["atol"], "a state");
            let atol = self.absolute_tolerance(
                decl.scope,
                &s.props,
                "atol",
                dim,
                &format!("state `{name}`"),
                ir::FoldSlot::StateAtol(k as u32),
            );
            let eq_scope = self.flat.decl(eq_id).scope;
            let rate_dim = dim.div(Dimension::TIME);
            let rate = self.scalar_of(eq_scope, &eq.value, rate_dim, &format!("`der({name})`"));
            match (initial, rate) {
                (Some(initial), Some(rate)) => {
                    states[k] = Some(ir::StateVar {
                        name,
                        dim,
                        initial,
                        rate,
                        atol,
                        span: s.name.span,
                    });
                }
                _ => ok = false,
            }
        }
        // Nodes last: a volume's rate of change may need the declared states' equations.
        ok &= self.node_states(decls, &mut states);
        if !ok {
            return None;
        }
        states.into_iter().collect()
    }

    /// An initial value must be a scalar known before the run starts (numbers and parameters).
    pub(super) fn initial_scalar(
        &mut self,
        t: Typed,
        expr: &ast::Expr,
        name: &str,
    ) -> Option<ExprId> {
        let Value::Scalar(id) = t.value else {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    format!("the initial value of `{name}` must be a scalar"),
                )
                .primary(expr.span, format!("this is {}", t.shape_name())),
            );
            return None;
        };
        if let Some(var) = self.first_non_param(id) {
            self.error(
                Diagnostic::new(
                    Code::InitialNotConstant,
                    format!("the initial value of `{name}` depends on {var}"),
                )
                .primary(
                    expr.span,
                    "initial values may use only numbers and parameters",
                ),
            );
            return None;
        }
        // Evaluated with the declared parameter values; binding others (`--set`) checks again.
        if let Some(value) = self.constant_value(id).filter(|v| !v.is_finite()) {
            self.error(
                Diagnostic::new(
                    Code::NonFiniteValue,
                    format!("the initial value of `{name}` evaluates to {value}"),
                )
                .primary(expr.span, "this is not a finite number"),
            );
            return None;
        }
        Some(id)
    }

    fn outputs(&mut self, decls: &[DeclId]) -> Option<Vec<ir::Output>> {
        let mut outputs = Vec::new();
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Output(o) = decl.item else {
                continue;
            };
            let name = self.qualified_name(id);
            let Some(value) = self.let_value(id) else {
                ok = false;
                continue;
            };
            let Value::Scalar(expr) = value.value else {
                self.error(
                    Diagnostic::new(Code::TypeMismatch, "outputs are scalars")
                        .primary(o.value.span, format!("this is {}", value.shape_name()))
                        .help("output one component, e.g. `pos(jib.tip).z`"),
                );
                ok = false;
                continue;
            };
            let (unit_scale, unit_text) = match &o.unit {
                Some(u) => (self.unit(u).map_or(1.0, |(s, _)| s), Some(unit_text(u))),
                None => (1.0, None),
            };
            outputs.push(ir::Output {
                name,
                value: expr,
                unit_scale,
                unit_text,
                dim: value.dim,
                span: o.name.span,
            });
        }
        ok.then_some(outputs)
    }

    fn simulation(&mut self, decls: &[DeclId]) -> ir::Simulation {
        let mut sim = ir::Simulation::default();
        let mut seen: Option<crate::diag::Span> = None;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Simulation(block) = decl.item else {
                continue;
            };
            if let Some(first) = seen {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateDefinition,
                        "the simulation block is given twice",
                    )
                    .primary(block.span, "second block")
                    .secondary(first, "first block"),
                );
                continue;
            }
            seen = Some(block.span);
            if decl.scope != crate::lower::scope::ROOT_SCOPE {
                self.error(
                    Diagnostic::new(
                        Code::MisplacedItem,
                        "the simulation block belongs to the model, not to a component",
                    )
                    .primary(block.span, "declared inside a component"),
                );
                continue;
            }
            let mut dt_out_span = None;
            for prop in &block.props {
                let dim = match prop.name.name.as_str() {
                    "t_end" | "dt_out" => Dimension::TIME,
                    "rtol" | "atol" => Dimension::DIMENSIONLESS,
                    other => {
                        self.unknown_property(
                            &prop.name,
                            other,
                            &["t_end", "dt_out", "rtol", "atol"],
                            "the simulation block",
                        );
                        continue;
                    }
                };
                let what = format!("`{}`", prop.name.name);
                let Some(e) = self.scalar_of(decl.scope, &prop.value, dim, &what) else {
                    continue;
                };
                if self.frozen_random(e, prop.value.span, &what) {
                    continue;
                }
                let setting = match prop.name.name.as_str() {
                    "t_end" => ir::Setting::TEnd,
                    "dt_out" => ir::Setting::DtOut,
                    "rtol" => ir::Setting::Rtol,
                    _ => ir::Setting::Atol,
                };
                match self.folded_value(e, prop.value.span, ir::FoldSlot::Simulation(setting)) {
                    Some(v)
                        if prop.name.name == "rtol"
                            && v.is_finite()
                            && !(MIN_RTOL..1.0).contains(&v) =>
                    {
                        self.error(
                            Diagnostic::new(
                                Code::InvalidSetting,
                                format!("`rtol` must be at least {MIN_RTOL:e} and less than 1"),
                            )
                            .primary(prop.value.span, format!("this is {v}")),
                        );
                    }
                    Some(v) if v.is_finite() && v > 0.0 => match prop.name.name.as_str() {
                        "t_end" => sim.t_end = Some(v),
                        "dt_out" => {
                            sim.dt_out = Some(v);
                            dt_out_span = Some(prop.value.span);
                        }
                        "rtol" => sim.rtol = Some(v),
                        _ => sim.atol = Some(v),
                    },
                    _ => self.not_a_positive_setting(prop.value.span, &what),
                }
            }
            if let (Some(t_end), Some(dt_out), Some(span)) = (sim.t_end, sim.dt_out, dt_out_span) {
                let n_rows = (t_end / dt_out).floor() + 1.0;
                if n_rows > MAX_OUTPUT_ROWS {
                    self.error(
                        Diagnostic::new(
                            Code::InvalidSetting,
                            format!(
                                "`dt_out` would write {n_rows:.0} rows over `t_end` (at most {MAX_OUTPUT_ROWS:.0})"
                            ),
                        )
                        .primary(span, "choose a larger output interval"),
                    );
                    sim.dt_out = None;
                }
            }
        }
        sim
    }

    /// `invalid-setting`: a solver setting (`what`, at `span`) that is not a positive
    /// constant.
    pub(super) fn not_a_positive_setting(&mut self, span: crate::diag::Span, what: &str) {
        self.error(
            Diagnostic::new(
                Code::InvalidSetting,
                format!("{what} must be a positive constant"),
            )
            .primary(span, "not a positive number known before the run"),
        );
    }

    pub(super) fn unknown_property(
        &mut self,
        name: &ast::Ident,
        given: &str,
        known: &[&str],
        block: &str,
    ) {
        let mut d = Diagnostic::new(
            Code::UnknownProperty,
            format!("{block} has no property `{given}`"),
        )
        .primary(name.span, "unknown property")
        .note(format!("known properties: {}", known.join(", ")));
        if let Some(s) = crate::diag::suggest::did_you_mean(given, known.iter().copied()) {
            d = d.help(format!("did you mean `{s}`?"));
        }
        self.error(d);
    }
}

/// The unit as the user wrote it, for reports.
pub(crate) fn unit_text(unit: &ast::UnitExpr) -> String {
    let mut out = String::new();
    for (i, f) in unit.factors.iter().enumerate() {
        if i > 0 {
            out.push(if f.exponent < 0 { '/' } else { '*' });
        } else if f.exponent < 0 {
            out.push_str("1/");
        }
        out.push_str(&f.name.name);
        let e = f.exponent.abs();
        if e != 1 {
            out.push_str(&format!("^{e}"));
        }
    }
    if out.is_empty() {
        out.push('1');
    }
    out
}
