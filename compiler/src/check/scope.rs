//! The names each model and component declares, and the tables the binder looks names up
//! in: components, enumerations and their variants, bodies' markers.
//!
//! Components are closed: inside one, a name means its own declaration or parameter; a model
//! or component reaches inside an instance with a dot (`lift.pressure`). So every model and
//! every component has one [`Scope`], whatever instantiates it, and binding a name never
//! depends on the instance it is read through.

use std::collections::HashMap;

use super::decls::{Decl, DeclId, DeclKind};
use crate::diag::Span;
use crate::resolve::ComponentTable;

/// The names visible inside one model or component.
#[derive(Clone, Debug, Default)]
pub struct Scope {
    /// Items, instances and (in a component) parameters: the first declaration of each name,
    /// as lowering keeps it.
    pub names: HashMap<String, DeclId>,
    /// The events of its timelines, which only `after` names.
    pub events: HashMap<String, DeclId>,
    /// The markers of its `world` blocks (`world.anchor`).
    pub world_markers: HashMap<String, DeclId>,
}

/// Everything a name can be looked up in.
#[derive(Debug, Default)]
pub(super) struct Tables {
    pub scopes: HashMap<DeclId, Scope>,
    /// Components by the names the compiler's component table has for them.
    pub components: HashMap<String, DeclId>,
    /// Enumerations by name, the first of each name in load order.
    pub enums: HashMap<String, DeclId>,
    /// Variants by (enumeration, name).
    pub variants: HashMap<(DeclId, String), DeclId>,
    /// The first variant of each name in any enumeration.
    pub any_variant: HashMap<String, DeclId>,
    /// Markers by (body, name).
    pub markers: HashMap<(DeclId, String), DeclId>,
}

impl Tables {
    pub fn new(decls: &[Decl], components: &ComponentTable<'_>) -> Tables {
        let mut tables = Tables::default();
        let mut by_name_span: HashMap<Span, DeclId> = HashMap::new();
        for (index, decl) in decls.iter().enumerate() {
            let id = DeclId(index as u32);
            let parent = decl.parent.map(|p| (p, &decls[p.0 as usize]));
            match decl.kind {
                DeclKind::Model | DeclKind::Component => {
                    tables.scopes.insert(id, Scope::default());
                    if decl.kind == DeclKind::Component {
                        by_name_span.insert(decl.name_span, id);
                    }
                }
                DeclKind::Enum => {
                    tables.enums.entry(decl.name.clone()).or_insert(id);
                }
                DeclKind::Variant => {
                    if let Some((e, _)) = parent {
                        tables.variants.entry((e, decl.name.clone())).or_insert(id);
                    }
                    tables.any_variant.entry(decl.name.clone()).or_insert(id);
                }
                DeclKind::Marker => match parent {
                    Some((body, b)) if b.kind == DeclKind::Body => {
                        tables
                            .markers
                            .entry((body, decl.name.clone()))
                            .or_insert(id);
                    }
                    Some((_, world)) if world.kind == DeclKind::World => {
                        if let Some(scope) = world.parent.and_then(|c| tables.scopes.get_mut(&c)) {
                            scope.world_markers.entry(decl.name.clone()).or_insert(id);
                        }
                    }
                    _ => {}
                },
                DeclKind::Event => {
                    let container = parent.and_then(|(_, timeline)| timeline.parent);
                    if let Some(scope) = container.and_then(|c| tables.scopes.get_mut(&c)) {
                        scope.events.entry(decl.name.clone()).or_insert(id);
                    }
                }
                DeclKind::World | DeclKind::Timeline => {}
                _ => {
                    let Some((container, _)) = parent else {
                        continue;
                    };
                    if !is_named(decl) {
                        continue;
                    }
                    if let Some(scope) = tables.scopes.get_mut(&container) {
                        scope.names.entry(decl.name.clone()).or_insert(id);
                    }
                }
            }
        }
        for (name, component) in components {
            if let Some(&id) = by_name_span.get(&component.name.span) {
                tables.components.insert(name.clone(), id);
            }
        }
        tables
    }

    pub fn scope(&self, container: DeclId) -> Option<&Scope> {
        self.scopes.get(&container)
    }
}

/// Whether a declaration enters its scope's names: lowering leaves out reserved names and
/// tables named like a built-in function (a call always means the function).
fn is_named(decl: &Decl) -> bool {
    if crate::lexicon::is_reserved_name(&decl.name) {
        return false;
    }
    !(decl.kind == DeclKind::Table && crate::lexicon::is_function(&decl.name))
}
