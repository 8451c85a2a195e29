//! Names as the check bound them.
//!
//! The check ([`crate::check`]) bound every name use of the text to a declaration of the text;
//! a model's flattened scopes hold one copy of a component's declarations per instance. A
//! name written in scope `s` and bound to declaration `d` means the copy of `d` declared in
//! `s`, since components are closed; through instances (`lift.rod.area`), each segment but
//! the last is bound to an instance, whose scope the next is in. [`Lowerer::resolve_path`]
//! reads this first; names the check left unbound, and those that mean more than a
//! declaration (component parameters, markers, variants, fields, `world`), it resolves
//! itself, and it reports what does not bind.

use crate::ast;
use crate::check::{Decl, DeclKind};
use crate::lower::Lowerer;
use crate::lower::scope::{DeclId, ScopeId};

impl Lowerer<'_> {
    /// The declaration of the flattened model the name `path`, written in scope `scope`,
    /// means, read from the check's binding: a declaration of this scope or of an instance
    /// reached through it.
    pub(super) fn bound_decl(&self, scope: ScopeId, path: &ast::Path) -> Option<DeclId> {
        let (decl, used) = self.bound_prefix(scope, &path.segments)?;
        (used == path.segments.len()).then_some(decl)
    }

    /// The declaration the leading segments of a dotted name written in `scope` name, as the
    /// check bound them: instances entered, up to the first segment that is not an instance;
    /// with the number of segments that took (`lift.rod.area.x` → `area`, 3).
    pub(super) fn bound_prefix(
        &self,
        scope: ScopeId,
        segments: &[ast::Ident],
    ) -> Option<(DeclId, usize)> {
        let mut scope = scope;
        for (index, segment) in segments.iter().enumerate() {
            let decl = self.bound(segment)?;
            if decl.kind == DeclKind::Instance {
                scope = *self.flat.instance_scopes.get(&(scope, decl.name_span))?;
                continue;
            }
            if !is_flat_declaration(decl.kind) {
                return None;
            }
            let id = self.flat.by_name_span.get(&(scope, decl.name_span))?;
            return Some((*id, index + 1));
        }
        None
    }

    /// The declaration the check bound the use `name` to (not a declaration's own name).
    fn bound(&self, name: &ast::Ident) -> Option<&Decl> {
        let bound = self.checked.at(name.span.file, name.span.start)?;
        if bound.definition || bound.span != name.span {
            return None;
        }
        Some(self.checked.decl(bound.decl))
    }
}

/// Whether declarations of this kind are declarations of the flattened model (an item with a
/// name, [`crate::lower::scope::declared_name`]), not instances, component parameters,
/// markers, variants or events.
fn is_flat_declaration(kind: DeclKind) -> bool {
    matches!(
        kind,
        DeclKind::Param
            | DeclKind::Let
            | DeclKind::State
            | DeclKind::Output
            | DeclKind::Discrete
            | DeclKind::Body
            | DeclKind::Joint
            | DeclKind::PointMass
            | DeclKind::Spring
            | DeclKind::Actuator
            | DeclKind::Drive
            | DeclKind::Table
            | DeclKind::Node
            | DeclKind::Flow
    )
}

#[cfg(test)]
mod tests {
    use crate::ast;
    use crate::diag::{Diagnostics, SourceMap};
    use crate::lower::scope::{Entity, Flat, ROOT_SCOPE, ScopeId};
    use crate::lower::{Context, Lowerer};
    use crate::resolve::{Files, NoFiles};

    const SOURCE: &str = "component C(k: N/m) {
    param m: kg = 1 kg;
    let w: kg = m * 2;
    let s: N/m = k;
}
model M {
    param m: kg = 3 kg;
    instance a: C(k = 1 N/m);
    instance b: C(k = 2 N/m);
    output total: kg = m + a.w + b.w;
}
";

    /// The `let` of component `C` that reads a name, and the name it reads.
    fn first_name(expr: &ast::Expr) -> &ast::Path {
        match &expr.kind {
            ast::ExprKind::Binary { lhs, .. } => first_name(lhs),
            ast::ExprKind::Path(path) => path,
            other => panic!("no name in {other:?}"),
        }
    }

    #[test]
    fn a_plain_name_means_the_copy_of_its_declaration_in_each_instance() {
        let mut sources = SourceMap::default();
        let root = sources.add("m.emtm", SOURCE);
        let mut diags = Diagnostics::default();
        let files = Files::load(&mut sources, root, &NoFiles, &mut diags);
        let components = files.components(&sources, &mut diags);
        let enums = files.enums(&mut diags);
        let checked = crate::check::check(&files, &components);
        let models = files.models();
        let model = models[0];
        let flat = Flat::build(model, &components, &mut diags);
        assert!(diags.items.is_empty(), "{:?}", diags.items);
        let context = Context {
            components: &components,
            enums: &enums,
            checked: &checked,
            sources: &sources,
        };
        let lowerer = Lowerer::new(flat, "M".to_owned(), &context);
        let ast::TopItem::Component(component) = &files.root().items[0] else {
            panic!("the component comes first");
        };
        let value_of = |index: usize| match &component.items[index] {
            ast::Item::Let(l) => &l.value,
            other => panic!("not a let: {other:?}"),
        };
        let m_in_w = first_name(value_of(1));
        let k_in_s = first_name(value_of(2));
        let instance = |name: &str| match lowerer.flat.scope(ROOT_SCOPE).names.get(name) {
            Some((Entity::Instance(scope), _)) => *scope,
            _ => panic!("no instance `{name}`"),
        };
        let param_m = |scope: ScopeId| match lowerer.flat.scope(scope).names.get("m") {
            Some((Entity::Decl(id), _)) => *id,
            _ => panic!("no `m` in scope {scope:?}"),
        };
        let (a, b) = (instance("a"), instance("b"));
        assert_eq!(lowerer.bound_decl(a, m_in_w), Some(param_m(a)));
        assert_eq!(lowerer.bound_decl(b, m_in_w), Some(param_m(b)));
        assert_ne!(param_m(a), param_m(b));
        // The model's own `m` is another declaration; a component parameter is an alias,
        // resolved the long way.
        let ast::TopItem::Model(model) = &files.root().items[1] else {
            panic!("the model comes second");
        };
        let ast::Item::Output(total) = &model.items[3] else {
            panic!("the output comes fourth");
        };
        let m_in_total = first_name(&total.value);
        let m_in_total = match &m_in_total.segments[..] {
            [_] => m_in_total,
            _ => panic!("a plain name"),
        };
        assert_eq!(
            lowerer.bound_decl(ROOT_SCOPE, m_in_total),
            Some(param_m(ROOT_SCOPE))
        );
        assert_eq!(lowerer.bound_decl(a, k_in_s), None);
        // Through an instance: the copy in that instance's scope.
        let ast::ExprKind::Binary { lhs, rhs: b_w, .. } = &total.value.kind else {
            panic!("a sum");
        };
        let ast::ExprKind::Binary { rhs: a_w, .. } = &lhs.kind else {
            panic!("a sum");
        };
        let let_w = |scope: ScopeId| match lowerer.flat.scope(scope).names.get("w") {
            Some((Entity::Decl(id), _)) => *id,
            _ => panic!("no `w` in scope {scope:?}"),
        };
        let path = |e: &ast::Expr| match &e.kind {
            ast::ExprKind::Path(p) => p.clone(),
            other => panic!("not a name: {other:?}"),
        };
        assert_eq!(lowerer.bound_decl(ROOT_SCOPE, &path(a_w)), Some(let_w(a)));
        assert_eq!(lowerer.bound_decl(ROOT_SCOPE, &path(b_w)), Some(let_w(b)));
    }
}
