//! Names that bind to nothing: the check's one report.
//!
//! A name use whose first segment (after the instances it enters) is no declaration of the
//! scope it is written in, no enumeration, no variant, nor `world` or a constant means nothing
//! anywhere: that is `unknown-name` (or `unknown-variant`, for a misspelt variant where the
//! context expects one enumeration's). What a name that binds means in its place — a variant
//! outside its enumeration's context, a member of a value, a point where a value is needed —
//! is lowering's to judge, since it needs the types.

use super::bind::Binder;
use super::decls::{DeclId, DeclKind};
use crate::ast;
use crate::diag::suggest::did_you_mean;
use crate::diag::{Code, Diagnostic, Span};

/// An unknown name, with the model or component it is written in.
#[derive(Clone, Debug)]
pub struct Unbound {
    pub container: DeclId,
    pub diagnostic: Diagnostic,
}

impl Binder<'_> {
    /// Report the name `path`, written in `container` where a value of `expect` (if any) is
    /// expected, if it binds to nothing; `bound` is what its segments bound to.
    pub(super) fn report_unbound(
        &mut self,
        container: DeclId,
        path: &ast::Path,
        expect: Option<DeclId>,
        bound: &[(Span, DeclId)],
    ) {
        let segments = &path.segments;
        // The instances the name enters; the first other segment is looked up in the scope
        // the last of them reaches.
        let mut scope = container;
        let mut index = 0;
        while let (Some(segment), Some(&(span, decl))) = (segments.get(index), bound.get(index))
            && span == segment.span
            && self.decls[decl.0 as usize].kind == DeclKind::Instance
        {
            match self.component_of(decl) {
                Some(component) => scope = component,
                // An unknown component is reported where it is instantiated.
                None => return,
            }
            index += 1;
        }
        let Some(first) = segments.get(index) else {
            return;
        };
        if bound
            .get(index)
            .is_some_and(|(span, _)| *span == first.span)
            || crate::lexicon::is_reserved_name(&first.name)
            || (segments.len() == index + 2 && self.tables.enums.contains_key(&first.name))
        {
            return;
        }
        let diagnostic = match expect {
            Some(enumeration) if !self.tables.any_variant.contains_key(&first.name) => {
                self.misspelt_variant(enumeration, first)
            }
            _ => None,
        }
        .unwrap_or_else(|| self.unknown_name(container, scope, first));
        self.unbound.push(Unbound {
            container,
            diagnostic,
        });
    }

    /// `unknown-variant` for a name close to a variant of `enumeration`, which the context
    /// expects.
    fn misspelt_variant(&self, enumeration: DeclId, name: &ast::Ident) -> Option<Diagnostic> {
        let decl = &self.decls[enumeration.0 as usize];
        let variants = self.variants_of(enumeration);
        let suggestion = did_you_mean(&name.name, variants.iter().copied())?;
        Some(
            Diagnostic::new(
                Code::UnknownVariant,
                format!("enum `{}` has no variant `{}`", decl.name, name.name),
            )
            .primary(name.span, "not a variant of this enum")
            .secondary(decl.name_span, "enum defined here")
            .note(format!("its variants: {}", variants.join(", ")))
            .help(format!("did you mean `{suggestion}`?")),
        )
    }

    fn unknown_name(&self, container: DeclId, scope: DeclId, name: &ast::Ident) -> Diagnostic {
        let place = if scope != container {
            format!(
                "not declared in component `{}`",
                self.decls[scope.0 as usize].name
            )
        } else if self.decls[scope.0 as usize].kind == DeclKind::Component {
            "not defined in this component".to_owned()
        } else {
            "not defined in this model".to_owned()
        };
        let mut diagnostic =
            Diagnostic::new(Code::UnknownName, format!("unknown name `{}`", name.name))
                .primary(name.span, place);
        if let Some(&variant) = self.tables.any_variant.get(&name.name) {
            // Bound only where no value of its enumeration is expected: name the enumeration.
            let owner = self.decls[variant.0 as usize]
                .parent
                .map_or("", |e| self.decls[e.0 as usize].name.as_str());
            return diagnostic.note(format!(
                "`{0}` is a variant of enum `{owner}`: compare a `{owner}` value with it, or \
                 write `{owner}.{0}`",
                name.name
            ));
        }
        // Sorted, so that a tie between equally close names is broken the same way every run.
        let mut candidates: Vec<&str> = self
            .tables
            .scope(scope)
            .map(|s| s.names.keys().map(String::as_str).collect())
            .unwrap_or_default();
        candidates.sort_unstable();
        if let Some(s) = did_you_mean(&name.name, candidates) {
            diagnostic = diagnostic.help(format!("did you mean `{s}`?"));
        }
        diagnostic
    }

    /// The variants of `enumeration`, in declaration order.
    fn variants_of(&self, enumeration: DeclId) -> Vec<&str> {
        let file = self.decls[enumeration.0 as usize].span.file;
        self.decls
            .iter()
            .filter(|d| d.kind == DeclKind::Variant && d.parent == Some(enumeration))
            .filter(|d| d.span.file == file)
            .map(|d| d.name.as_str())
            .collect()
    }
}
