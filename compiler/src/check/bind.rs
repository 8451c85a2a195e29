//! The binding pass: every name use in the models and components of the loaded files, bound
//! to the declaration it means.
//!
//! The rules are lowering's (`lower/expr.rs`): a dotted name enters instances segment by
//! segment (`lift.rod.area`), then names a declaration of the scope it reached, an
//! enumeration's variant (`Valve.extend`), a world marker (`world.anchor`) or a body's marker
//! (`boom.tip`); a bare variant binds where the context expects that enumeration (a discrete
//! variable's value, a `match` on one, a comparison with one). A name that binds to nothing
//! is reported (`unbound.rs`).

use super::Reference;
use super::decls::{Decl, DeclId, DeclKind, Port};
use super::scope::Tables;
use crate::ast::{self, BinOp, ExprKind};
use crate::diag::Span;

pub(super) struct Binder<'t> {
    pub decls: &'t [Decl],
    pub tables: &'t Tables,
    pub refs: Vec<Reference>,
    /// Names that bind to nothing (`unbound.rs`).
    pub unbound: Vec<super::Unbound>,
}

impl Binder<'_> {
    fn record(&mut self, span: Span, decl: DeclId) {
        self.refs.push(Reference { span, decl });
    }

    fn decl(&self, id: DeclId) -> &Decl {
        &self.decls[id.0 as usize]
    }

    fn name(&self, container: DeclId, name: &str) -> Option<DeclId> {
        self.tables.scope(container)?.names.get(name).copied()
    }

    /// The component an instance instantiates.
    pub(super) fn component_of(&self, instance: DeclId) -> Option<DeclId> {
        let name = self.decl(instance).type_name.as_deref()?;
        self.tables.components.get(name).copied()
    }

    /// The enumeration a discrete variable is declared with.
    fn enum_of_discrete(&self, discrete: DeclId) -> Option<DeclId> {
        let decl = self.decl(discrete);
        if decl.kind != DeclKind::Discrete {
            return None;
        }
        self.tables.enums.get(decl.type_name.as_deref()?).copied()
    }

    /// What each segment of `path`, written in `container`, names, as far as it binds.
    pub fn resolve(&self, container: DeclId, path: &ast::Path) -> Vec<(Span, DeclId)> {
        self.resolve_expecting(container, path, None)
    }

    fn resolve_expecting(
        &self,
        container: DeclId,
        path: &ast::Path,
        expect: Option<DeclId>,
    ) -> Vec<(Span, DeclId)> {
        let segments = &path.segments;
        let mut out = Vec::new();
        let mut scope = container;
        let mut index = 0;
        while let Some(seg) = segments.get(index)
            && let Some(instance) = self.name(scope, &seg.name)
            && self.decl(instance).kind == DeclKind::Instance
        {
            out.push((seg.span, instance));
            let Some(component) = self.component_of(instance) else {
                return out;
            };
            scope = component;
            index += 1;
        }
        let Some(first) = segments.get(index) else {
            return out;
        };
        let local = self.name(scope, &first.name);
        if segments.len() == index + 2
            && local.is_none()
            && let Some(&enumeration) = self.tables.enums.get(&first.name)
        {
            out.push((first.span, enumeration));
            let variant = &segments[index + 1];
            if let Some(&v) = self
                .tables
                .variants
                .get(&(enumeration, variant.name.clone()))
            {
                out.push((variant.span, v));
            }
            return out;
        }
        if first.name == "world" {
            if let Some(seg) = segments.get(index + 1)
                && let Some(&marker) = self
                    .tables
                    .scope(scope)
                    .and_then(|s| s.world_markers.get(&seg.name))
            {
                out.push((seg.span, marker));
            }
            return out;
        }
        match local {
            Some(decl) => {
                out.push((first.span, decl));
                if self.decl(decl).kind == DeclKind::Body
                    && let Some(seg) = segments.get(index + 1)
                    && let Some(&marker) = self.tables.markers.get(&(decl, seg.name.clone()))
                {
                    out.push((seg.span, marker));
                }
            }
            // A variant alone; or an enumeration's name, which is no value (lowering says
            // so) but is what the editor shows for `Valve` while `Valve.` is being typed.
            None if segments.len() == index + 1 => {
                let found = self
                    .variant(expect, &first.name)
                    .or_else(|| self.tables.enums.get(&first.name).copied());
                if let Some(decl) = found {
                    out.push((first.span, decl));
                }
            }
            None => {}
        }
        out
    }

    /// A variant written alone: of the enumeration the context expects, else of the first
    /// enumeration that has one of this name.
    fn variant(&self, expect: Option<DeclId>, name: &str) -> Option<DeclId> {
        if let Some(e) = expect {
            return self.tables.variants.get(&(e, name.to_owned())).copied();
        }
        self.tables.any_variant.get(name).copied()
    }

    fn path(&mut self, container: DeclId, path: &ast::Path, expect: Option<DeclId>) {
        let bound = self.resolve_expecting(container, path, expect);
        self.report_unbound(container, path, expect, &bound);
        for (span, decl) in bound {
            self.record(span, decl);
        }
    }

    /// The declaration a whole name ends at, if every segment binds.
    fn target(&self, container: DeclId, path: &ast::Path) -> Option<DeclId> {
        let bound = self.resolve(container, path);
        (bound.len() == path.segments.len())
            .then(|| bound.last().map(|(_, d)| *d))
            .flatten()
    }

    /// The enumeration an expression's value belongs to, when it names a discrete variable
    /// of one or a variant.
    fn enum_of(&self, container: DeclId, expr: &ast::Expr) -> Option<DeclId> {
        let ExprKind::Path(path) = &expr.kind else {
            return None;
        };
        let target = self.target(container, path)?;
        match self.decl(target).kind {
            DeclKind::Variant => self.decl(target).parent,
            _ => self.enum_of_discrete(target),
        }
    }

    fn ident(&mut self, container: DeclId, ident: &ast::Ident) {
        if let Some(decl) = self.name(container, &ident.name) {
            self.record(ident.span, decl);
        }
    }

    pub fn expr(&mut self, container: DeclId, expr: &ast::Expr, expect: Option<DeclId>) {
        // An explicit stack: expressions may nest deeply, and no input may overflow it.
        let mut stack = vec![(expr, expect)];
        while let Some((e, expect)) = stack.pop() {
            match &e.kind {
                ExprKind::Number { .. } | ExprKind::Time | ExprKind::Bool(_) => {}
                ExprKind::Path(path) => self.path(container, path, expect),
                ExprKind::Vector { elements, .. } => {
                    stack.extend(elements.iter().map(|e| (e, None)));
                }
                ExprKind::Unary { operand, .. } => stack.push((operand, None)),
                ExprKind::Binary { op, lhs, rhs } => {
                    let expect = match op {
                        BinOp::Eq | BinOp::Ne => self
                            .enum_of(container, lhs)
                            .or_else(|| self.enum_of(container, rhs)),
                        _ => None,
                    };
                    stack.push((rhs, expect));
                    stack.push((lhs, expect));
                }
                ExprKind::If {
                    cond,
                    then,
                    otherwise,
                } => {
                    stack.push((otherwise, expect));
                    stack.push((then, expect));
                    stack.push((cond, None));
                }
                ExprKind::Call { func, args } => {
                    if let Some(table) = self.name(container, &func.name)
                        && self.is_table(table)
                    {
                        self.record(func.span, table);
                    }
                    stack.extend(args.iter().rev().map(|a| (a, None)));
                }
                ExprKind::Field { base, .. } => stack.push((base, None)),
                ExprKind::Match { scrutinee, arms } => {
                    let enumeration = self.enum_of(container, scrutinee);
                    for arm in arms {
                        for pattern in &arm.patterns {
                            self.pattern(pattern, enumeration);
                        }
                    }
                    stack.extend(arms.iter().rev().map(|a| (&a.value, expect)));
                    stack.push((scrutinee, None));
                }
            }
        }
    }

    fn is_table(&self, decl: DeclId) -> bool {
        let decl = self.decl(decl);
        decl.kind == DeclKind::Table
            || decl.kind == DeclKind::ComponentParam
                && matches!(decl.port, Some(Port::Table { .. }))
    }

    fn pattern(&mut self, pattern: &ast::Pattern, enumeration: Option<DeclId>) {
        match pattern {
            ast::Pattern::Name(name) => {
                if let Some(v) = self.variant(enumeration, &name.name) {
                    self.record(name.span, v);
                }
            }
            ast::Pattern::Qualified {
                enumeration,
                variant,
            } => {
                let Some(&e) = self.tables.enums.get(&enumeration.name) else {
                    return;
                };
                self.record(enumeration.span, e);
                if let Some(&v) = self.tables.variants.get(&(e, variant.name.clone())) {
                    self.record(variant.span, v);
                }
            }
            ast::Pattern::Int { .. } | ast::Pattern::Bool { .. } | ast::Pattern::Wildcard(_) => {}
        }
    }

    fn props(&mut self, container: DeclId, props: &[ast::Property]) {
        for p in props {
            self.expr(container, &p.value, None);
        }
    }

    /// A component's parameter defaults and items.
    pub fn component(&mut self, id: DeclId, component: &ast::Component) {
        for param in &component.params {
            if let Some(default) = &param.default {
                self.expr(id, default, None);
            }
        }
        self.items(id, &component.items);
    }

    pub fn items(&mut self, container: DeclId, items: &[ast::Item]) {
        for item in items {
            self.item(container, item);
        }
    }

    fn item(&mut self, c: DeclId, item: &ast::Item) {
        match item {
            ast::Item::Param(p) => {
                if let Some(value) = &p.value {
                    self.expr(c, value, None);
                }
                if let Some(random) = &p.random {
                    self.expr(c, &random.distribution, None);
                }
            }
            ast::Item::Let(ast::Let { value, .. })
            | ast::Item::Output(ast::Output { value, .. })
            | ast::Item::Gravity(ast::Gravity { value, .. }) => self.expr(c, value, None),
            ast::Item::State(s) => {
                self.expr(c, &s.initial, None);
                self.props(c, &s.props);
            }
            ast::Item::Der(d) => {
                self.path(c, &d.target, None);
                self.expr(c, &d.value, None);
            }
            ast::Item::World(w) => {
                for m in &w.markers {
                    self.expr(c, &m.position, None);
                }
            }
            ast::Item::Body(b) => {
                self.props(c, &b.props);
                for m in &b.markers {
                    self.expr(c, &m.position, None);
                }
            }
            ast::Item::Joint(j) => {
                self.ident(c, &j.parent);
                self.ident(c, &j.child);
                self.props(c, &j.props);
            }
            ast::Item::PointMass(pm) => self.point_mass(c, pm),
            ast::Item::Spring(ast::Spring {
                from, to, props, ..
            })
            | ast::Item::Actuator(ast::Actuator {
                from, to, props, ..
            }) => {
                self.path(c, from, None);
                self.path(c, to, None);
                self.props(c, props);
            }
            ast::Item::Drive(d) => {
                self.ident(c, &d.joint);
                self.expr(c, &d.value, None);
            }
            ast::Item::Table(t) => self.props(c, &t.props),
            ast::Item::Instance(i) => self.instance(c, i),
            ast::Item::Simulation(s) => self.props(c, &s.props),
            ast::Item::Discrete(d) => {
                let enumeration = self.tables.enums.get(&d.ty.name).copied();
                if let Some(e) = enumeration {
                    self.record(d.ty.span, e);
                }
                self.expr(c, &d.initial, enumeration);
            }
            ast::Item::Timeline(t) => {
                for event in &t.events {
                    self.event(c, event);
                }
            }
            ast::Item::Sampling(s) => self.sampling(c, s),
            ast::Item::Node(n) => self.props(c, &n.props),
            ast::Item::Flow(f) => {
                self.path(c, &f.from, None);
                self.path(c, &f.to, None);
                self.expr(c, &f.value, None);
            }
        }
    }

    fn point_mass(&mut self, c: DeclId, pm: &ast::PointMass) {
        let body = self.name(c, &pm.body.name);
        if let Some(body) = body {
            self.record(pm.body.span, body);
        }
        for p in &pm.props {
            // `at = tip` names a marker of the carrying body.
            if p.name.name == "at"
                && let ExprKind::Path(path) = &p.value.kind
                && let [marker] = path.segments.as_slice()
                && let Some(&m) =
                    body.and_then(|b| self.tables.markers.get(&(b, marker.name.clone())))
            {
                self.record(marker.span, m);
                continue;
            }
            self.expr(c, &p.value, None);
        }
    }

    fn instance(&mut self, c: DeclId, instance: &ast::Instance) {
        let component = self
            .tables
            .components
            .get(&instance.component.dotted())
            .copied();
        if let Some(component) = component {
            self.record(instance.component.span, component);
        }
        for arg in &instance.args {
            if let Some(param) = component.and_then(|k| self.name(k, &arg.name.name))
                && self.decl(param).kind == DeclKind::ComponentParam
            {
                self.record(arg.name.span, param);
            }
            self.expr(c, &arg.value, None);
        }
    }

    fn event(&mut self, c: DeclId, event: &ast::Event) {
        match &event.trigger {
            ast::Trigger::At { time, .. } => self.expr(c, time, None),
            ast::Trigger::After { event, delay, .. } => {
                if let Some(&e) = self.tables.scope(c).and_then(|s| s.events.get(&event.name)) {
                    self.record(event.span, e);
                }
                if let Some(delay) = delay {
                    self.expr(c, delay, None);
                }
            }
            ast::Trigger::When {
                condition,
                hysteresis,
                ..
            } => {
                self.expr(c, condition, None);
                if let Some(h) = hysteresis {
                    self.expr(c, h, None);
                }
            }
        }
        for action in &event.actions {
            match action {
                ast::Action::Assign { target, value, .. } => {
                    let enumeration = self
                        .target(c, target)
                        .and_then(|t| self.enum_of_discrete(t));
                    self.path(c, target, None);
                    self.expr(c, value, enumeration);
                }
                ast::Action::Reinit { target, value, .. } => {
                    self.path(c, target, None);
                    self.expr(c, value, None);
                }
                ast::Action::Stop { .. } | ast::Action::Log { .. } | ast::Action::Warn { .. } => {}
            }
        }
    }

    fn sampling(&mut self, c: DeclId, sampling: &ast::Sampling) {
        for entry in &sampling.entries {
            match entry {
                ast::SamplingEntry::Setting(p) => self.expr(c, &p.value, None),
                ast::SamplingEntry::Correlation {
                    first,
                    second,
                    value,
                    ..
                } => {
                    self.path(c, first, None);
                    self.path(c, second, None);
                    self.expr(c, value, None);
                }
                ast::SamplingEntry::Summary(s) | ast::SamplingEntry::Rainflow(s) => {
                    self.expr(c, &s.value, None);
                    self.props(c, &s.props);
                }
            }
        }
    }
}
