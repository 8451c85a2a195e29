//! Flattening a model into declarations and the names that reach them.
//!
//! A model's items, and the items of every component it instantiates (recursively), become one
//! flat list of [`Decl`]s. Each instance opens a new [`ScopeId`]; a component sees only its own
//! declarations and parameters (components are closed), while the model reaches inside an
//! instance with a dotted name (`lift.pressure`). Component parameters are [`Entity::Alias`]es:
//! the argument expression, resolved in the scope that wrote it.

use std::collections::HashMap;

use crate::ast;
use crate::diag::{Code, Diagnostic, Diagnostics, Span};
use crate::resolve::ComponentTable;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ScopeId(pub u32);

pub const ROOT_SCOPE: ScopeId = ScopeId(0);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DeclId(pub u32);

/// One declaration of the flattened model.
#[derive(Clone, Copy, Debug)]
pub struct Decl<'a> {
    pub scope: ScopeId,
    pub item: &'a ast::Item,
}

#[derive(Clone, Debug)]
pub struct Scope<'a> {
    /// Dotted prefix of names declared here (`""` for the model, `"lift."` inside instance lift).
    pub prefix: String,
    pub parent: Option<ScopeId>,
    /// The component this scope instantiates, with the instance that did it.
    pub origin: Option<(&'a ast::Component, &'a ast::Instance)>,
    pub names: HashMap<String, (Entity<'a>, Span)>,
}

/// What a name in a scope refers to.
#[derive(Clone, Copy, Debug)]
pub enum Entity<'a> {
    /// A declaration of the flat model (param, let, state, body, joint, element, table, ...).
    Decl(DeclId),
    /// A component instance: names inside are reached with a dot.
    Instance(ScopeId),
    /// A component parameter whose argument is missing (already reported): uses of it stay
    /// silent instead of adding an "unknown name" for every one.
    Missing,
    /// A component parameter bound to an expression written in another scope.
    Alias {
        scope: ScopeId,
        expr: &'a ast::Expr,
        param: &'a ast::ComponentParam,
    },
}

/// The flattened model.
#[derive(Clone, Debug, Default)]
pub struct Flat<'a> {
    pub decls: Vec<Decl<'a>>,
    pub scopes: Vec<Scope<'a>>,
    /// Each declaration by its scope and the span of its name as written: how a name the
    /// check bound to a declaration of the text finds that declaration in one instance.
    pub by_name_span: HashMap<(ScopeId, Span), DeclId>,
    /// Each instance's scope by the scope it is declared in and the span of its name.
    pub instance_scopes: HashMap<(ScopeId, Span), ScopeId>,
}

/// Deepest nesting of instances and largest number of instances in one model: bounds that keep
/// a pathological component graph (each level instantiating the next twice) from exhausting
/// memory.
const MAX_INSTANCE_DEPTH: usize = 32;
const MAX_SCOPES: usize = 20_000;

impl<'a> Flat<'a> {
    pub fn build(
        model: &'a ast::Model,
        components: &ComponentTable<'a>,
        diags: &mut Diagnostics,
    ) -> Flat<'a> {
        let mut flat = Flat::default();
        flat.scopes.push(Scope {
            prefix: String::new(),
            parent: None,
            origin: None,
            names: HashMap::new(),
        });
        flat.add_items(ROOT_SCOPE, &model.items, components, 0, diags);
        flat
    }

    pub fn scope(&self, id: ScopeId) -> &Scope<'a> {
        &self.scopes[id.0 as usize]
    }

    pub fn decl(&self, id: DeclId) -> Decl<'a> {
        self.decls[id.0 as usize]
    }

    /// The user-facing name of a declaration: `lift.pressure`.
    pub fn qualified(&self, scope: ScopeId, name: &str) -> String {
        format!("{}{}", self.scope(scope).prefix, name)
    }

    fn add_items(
        &mut self,
        scope: ScopeId,
        items: &'a [ast::Item],
        components: &ComponentTable<'a>,
        depth: usize,
        diags: &mut Diagnostics,
    ) {
        for item in items {
            if let ast::Item::Instance(instance) = item {
                self.add_instance(scope, instance, components, depth, diags);
                continue;
            }
            let id = DeclId(self.decls.len() as u32);
            // A declaration whose name is taken is reported and then left out, so that it does
            // not produce follow-up errors of its own.
            let defined = match declared_name(item) {
                // A call `abs(x)` always means the built-in function, so a table of that name
                // could never be used.
                Some(name)
                    if matches!(item, ast::Item::Table(_))
                        && crate::lexicon::is_function(&name.name) =>
                {
                    diags.push(
                        Diagnostic::new(
                            Code::ReservedName,
                            format!("a table cannot be named `{}`", name.name),
                        )
                        .primary(name.span, "this is a built-in function's name")
                        .note(format!(
                            "`{}(...)` always calls the built-in function",
                            name.name
                        ))
                        .help("rename the table"),
                    );
                    false
                }
                Some(name) => self.define(scope, name, Entity::Decl(id), diags),
                None => true,
            };
            if defined {
                if let Some(name) = declared_name(item) {
                    self.by_name_span.insert((scope, name.span), id);
                }
                self.decls.push(Decl { scope, item });
            }
        }
    }

    fn add_instance(
        &mut self,
        scope: ScopeId,
        instance: &'a ast::Instance,
        components: &ComponentTable<'a>,
        depth: usize,
        diags: &mut Diagnostics,
    ) {
        let comp_name = instance.component.dotted();
        let Some(component) = components.get(&comp_name).copied() else {
            let mut d = Diagnostic::new(
                Code::UnknownComponent,
                format!("unknown component `{comp_name}`"),
            )
            .primary(instance.component.span, "not a component in scope");
            // Sorted, so that a tie between equally close names is broken the same way every run.
            let mut names: Vec<&str> = components.keys().map(String::as_str).collect();
            names.sort_unstable();
            if let Some(s) = crate::diag::suggest::did_you_mean(&comp_name, names) {
                d = d.help(format!("did you mean `{s}`?"));
            } else {
                d = d.help("components come from this file or from a `use` of a library or file");
            }
            diags.push(d);
            return;
        };
        if self.expands(scope, &component.name.name) {
            diags.push(
                Diagnostic::new(
                    Code::RecursiveComponent,
                    format!("component `{comp_name}` instantiates itself"),
                )
                .primary(
                    instance.span,
                    "this instance is inside the expansion of the same component",
                )
                .secondary(component.name.span, "component defined here"),
            );
            return;
        }
        if depth >= MAX_INSTANCE_DEPTH || self.scopes.len() >= MAX_SCOPES {
            diags.push(
                Diagnostic::new(
                    Code::TooManyInstances,
                    "components nest too deeply or expand to too many instances",
                )
                .primary(
                    instance.span,
                    format!("limits: {MAX_INSTANCE_DEPTH} levels, {MAX_SCOPES} instances"),
                )
                .secondary(component.name.span, "component defined here"),
            );
            return;
        }
        let child = ScopeId(self.scopes.len() as u32);
        let prefix = format!("{}{}.", self.scope(scope).prefix, instance.name.name);
        self.scopes.push(Scope {
            prefix,
            parent: Some(scope),
            origin: Some((component, instance)),
            names: HashMap::new(),
        });
        if self.define(scope, &instance.name, Entity::Instance(child), diags) {
            self.instance_scopes
                .insert((scope, instance.name.span), child);
        }

        // Arguments bind component parameters; missing ones fall back to defaults.
        for arg in &instance.args {
            if !component
                .params
                .iter()
                .any(|p| p.name.name == arg.name.name)
            {
                let names: Vec<&str> = component
                    .params
                    .iter()
                    .map(|p| p.name.name.as_str())
                    .collect();
                let mut d = Diagnostic::new(
                    Code::UnknownArgument,
                    format!(
                        "component `{comp_name}` has no parameter `{}`",
                        arg.name.name
                    ),
                )
                .primary(arg.name.span, "unknown parameter")
                .secondary(component.name.span, "component defined here");
                if let Some(s) = crate::diag::suggest::did_you_mean(&arg.name.name, names) {
                    d = d.help(format!("did you mean `{s}`?"));
                }
                diags.push(d);
            }
        }
        for param in &component.params {
            let mut args = instance
                .args
                .iter()
                .filter(|a| a.name.name == param.name.name);
            let entity = match (args.next(), &param.default) {
                (Some(arg), _) => Entity::Alias {
                    scope,
                    expr: &arg.value,
                    param,
                },
                (None, Some(default)) => Entity::Alias {
                    scope: child,
                    expr: default,
                    param,
                },
                (None, None) => {
                    diags.push(
                        Diagnostic::new(
                            Code::MissingArgument,
                            format!(
                                "missing argument `{}` of component `{comp_name}`",
                                param.name.name
                            ),
                        )
                        .primary(instance.span, format!("`{}` is not given", param.name.name))
                        .secondary(param.span, "parameter declared here without a default"),
                    );
                    Entity::Missing
                }
            };
            if let Some(extra) = args.next() {
                diags.push(
                    Diagnostic::new(
                        Code::DuplicateDefinition,
                        format!("argument `{}` given twice", param.name.name),
                    )
                    .primary(extra.span, "second value")
                    .secondary(instance.span, "in this instance"),
                );
            }
            // As for a declared table: a call `abs(x)` always means the built-in function.
            if matches!(param.kind, ast::ComponentParamKind::Table { .. })
                && crate::lexicon::is_function(&param.name.name)
            {
                diags.push(
                    Diagnostic::new(
                        Code::ReservedName,
                        format!("a table parameter cannot be named `{}`", param.name.name),
                    )
                    .primary(param.name.span, "this is a built-in function's name")
                    .note(format!(
                        "`{}(...)` always calls the built-in function",
                        param.name.name
                    ))
                    .help("rename the parameter"),
                );
            }
            let _ = self.define(child, &param.name, entity, diags);
        }
        self.add_items(child, &component.items, components, depth + 1, diags);
    }

    fn define(
        &mut self,
        scope: ScopeId,
        name: &ast::Ident,
        entity: Entity<'a>,
        diags: &mut Diagnostics,
    ) -> bool {
        if is_reserved(&name.name) {
            diags.push(
                Diagnostic::new(
                    Code::ReservedName,
                    format!("`{}` is a reserved name", name.name),
                )
                .primary(name.span, "cannot be declared")
                .note("`world`, `time` and `pi` have built-in meanings"),
            );
            return false;
        }
        let qualified = self.qualified(scope, &name.name);
        let names = &mut self.scopes[scope.0 as usize].names;
        if let Some((_, first)) = names.get(&name.name) {
            diags.push(Diagnostic::duplicate(
                &format!("`{qualified}`"),
                name.span,
                *first,
            ));
            return false;
        }
        names.insert(name.name.clone(), (entity, name.span));
        true
    }

    /// Whether `scope` lies inside an expansion of the component named `component`.
    fn expands(&self, scope: ScopeId, component: &str) -> bool {
        let mut current = Some(scope);
        while let Some(id) = current {
            let s = self.scope(id);
            if s.origin.is_some_and(|(c, _)| c.name.name == component) {
                return true;
            }
            current = s.parent;
        }
        false
    }
}

pub fn is_reserved(name: &str) -> bool {
    crate::lexicon::is_reserved_name(name)
}

/// The name an item introduces, if any.
pub fn declared_name(item: &ast::Item) -> Option<&ast::Ident> {
    match item {
        ast::Item::Param(p) => Some(&p.name),
        ast::Item::Let(l) => Some(&l.name),
        ast::Item::State(s) => Some(&s.name),
        ast::Item::Body(b) => Some(&b.name),
        ast::Item::Joint(j) => Some(&j.name),
        ast::Item::PointMass(p) => Some(&p.name),
        ast::Item::Spring(s) => Some(&s.name),
        ast::Item::Actuator(a) => Some(&a.name),
        ast::Item::Drive(d) => Some(&d.name),
        ast::Item::Table(t) => Some(&t.name),
        ast::Item::Output(o) => Some(&o.name),
        ast::Item::Instance(i) => Some(&i.name),
        ast::Item::Discrete(d) => Some(&d.name),
        ast::Item::Node(n) => Some(&n.name),
        ast::Item::Flow(f) => Some(&f.name),
        ast::Item::Der(_)
        | ast::Item::Timeline(_)
        | ast::Item::Sampling(_)
        | ast::Item::Gravity(_)
        | ast::Item::World(_)
        | ast::Item::Simulation(_) => None,
    }
}
