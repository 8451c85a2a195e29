//! What lowering inferred of the declarations written without a unit: the dimension of each
//! parameter, `let`, output and state whose unit follows from its value. The editor shows
//! them inline; they are read off the memos lowering filled, so they are what the compiler
//! itself uses, never a second inference.

use super::Lowerer;
use super::scope::DeclId;
use crate::ast;
use crate::diag::Span;
use crate::units::Dimension;

/// A declaration's inferred dimension, at the span of its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InferredDimension {
    pub name: Span,
    pub dim: Dimension,
}

impl Lowerer<'_> {
    /// Every declaration written without a unit whose dimension lowering found, once per
    /// name: a component instantiated several times gives its declaration's dimension when
    /// every instance agrees, and nothing when instances differ (a parameter that takes its
    /// dimension from each instance's argument).
    pub(super) fn inferred_dimensions(&self) -> Vec<InferredDimension> {
        // By name: the dimension of its first instance, and whether every other agrees.
        let mut found: std::collections::HashMap<Span, (Dimension, bool)> =
            std::collections::HashMap::new();
        for (index, decl) in self.flat.decls.iter().enumerate() {
            let id = DeclId(index as u32);
            let (name, dim) = match decl.item {
                ast::Item::Param(p) if p.unit.is_none() => {
                    (&p.name, self.values.param_slots.get(&id).map(|t| t.dim))
                }
                ast::Item::Let(l) if l.unit.is_none() => {
                    (&l.name, self.values.let_slots.get(&id).map(|t| t.dim))
                }
                ast::Item::Output(o) if o.unit.is_none() => {
                    (&o.name, self.values.let_slots.get(&id).map(|t| t.dim))
                }
                ast::Item::State(s) if s.unit.is_none() => {
                    (&s.name, self.states.state_dims.get(&id).copied())
                }
                _ => continue,
            };
            let Some(dim) = dim else { continue };
            found
                .entry(name.span)
                .and_modify(|(first, agree)| *agree &= *first == dim)
                .or_insert((dim, true));
        }
        let mut inferred: Vec<InferredDimension> = found
            .into_iter()
            .filter(|(_, (_, agree))| *agree)
            .map(|(name, (dim, _))| InferredDimension { name, dim })
            .collect();
        inferred.sort_by_key(|f| (f.name.file, f.name.start));
        inferred
    }
}
