//! Lowering: a resolved model's declarations become SI expressions in the symbolic arena.
//!
//! Names are resolved (declarations as the check stage bound them, `bound.rs`; the rest, and
//! the reports of what does not bind, in `expr.rs`), physical dimensions are checked on every
//! expression, and the mechanism (bodies, joints, force elements) is turned into the
//! [`ir::Lowered`] form the Lagrange derivation consumes. Declarations are lowered on demand, in dependency order, so `let`s and
//! `param`s may be written in any order; a definition that depends on itself is reported.
//! Every problem becomes a diagnostic and lowering carries on with the rest of the model.

mod bound;
mod builtins;
mod discrete;
mod domains;
mod expr;
mod folds;
mod hydraulics;
pub mod inferred;
pub mod ir;
mod items;
mod mechanics;
mod memo;
mod order;
mod powers;
mod random;
mod sampling;
pub mod scope;
mod timeline;
mod tolerance;
mod value;

pub(crate) use hydraulics::node_value_problem;
pub(crate) use mechanics::mass_problem;

use crate::ast;
use crate::diag::{Code, Diagnostic, Diagnostics, Span};
use crate::resolve::ComponentTable;
use crate::symbolic::expr::{Arena, ExprId, Var};
use scope::{DeclId, Flat};

/// What a model is lowered against: the components and enumerations of every loaded file, the
/// names the check bound in them, and the sources (event triggers are quoted in event logs as
/// written).
pub struct Context<'c, 'a> {
    pub components: &'c ComponentTable<'a>,
    pub enums: &'c [&'a ast::EnumDecl],
    pub checked: &'a crate::check::Checked,
    pub sources: &'c crate::diag::SourceMap,
}

/// What lowering one model gives: the model, unless errors make it meaningless (the
/// diagnostics say why), and what it inferred of the declarations, kept also when it fails.
pub struct Lowering {
    pub lowered: Option<ir::Lowered>,
    pub inferred: Vec<inferred::InferredDimension>,
}

/// Lower one model.
pub fn lower_model<'a>(
    model: &'a ast::Model,
    context: &Context<'_, 'a>,
    diags: &mut Diagnostics,
) -> Lowering {
    let flat = Flat::build(model, context.components, diags);
    let mut lowerer = Lowerer::new(flat, model.name.name.clone(), context);
    let lowered = lowerer.run().map(|mut lowered| {
        quote_source_texts(&mut lowered, context.sources);
        lowered
    });
    let inferred = lowerer.inferred_dimensions();
    diags.extend(std::mem::take(&mut lowerer.diags));
    for cycle in std::mem::take(&mut lowerer.cycles) {
        // A cycle found twice (through a probe and again for real) is reported once.
        if !diags
            .items
            .iter()
            .any(|d| d.code == cycle.code && d.labels == cycle.labels)
        {
            diags.push(cycle);
        }
    }
    if lowered.is_none() && !diags.has_errors() {
        diags.push(
            Diagnostic::new(
                Code::InternalError,
                format!(
                    "model `{}` could not be lowered, and no reason was recorded",
                    model.name.name
                ),
            )
            .primary(model.name.span, "in this model")
            .note("this is a bug in emtm: please report it with the model file"),
        );
    }
    Lowering {
        lowered: if diags.has_errors() { None } else { lowered },
        inferred,
    }
}

/// Event triggers, the values an event log shows and what summaries reduce are quoted as the
/// user wrote them.
fn quote_source_texts(lowered: &mut ir::Lowered, sources: &crate::diag::SourceMap) {
    let text = |span: Span| -> String {
        let file = sources.get(span.file);
        let raw = file
            .text
            .get(span.start as usize..span.end as usize)
            .unwrap_or("");
        raw.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    for event in &mut lowered.events {
        event.trigger_text = text(event.trigger_span);
        for shown in &mut event.shown {
            shown.label = text(shown.label_span);
        }
    }
    // Summaries made up for a model without any (the outputs' extremes) have their text.
    for summary in &mut lowered.sampling.summaries {
        if summary.text.is_empty() {
            summary.text = text(summary.text_span);
        }
    }
    for rainflow in &mut lowered.sampling.rainflows {
        rainflow.text = text(rainflow.text_span);
    }
}

pub(crate) struct Lowerer<'a> {
    flat: Flat<'a>,
    /// The names the check bound: plain names are read from it (`bound.rs`).
    checked: &'a crate::check::Checked,
    /// Enumerations, indexed by `Typed::enumeration`.
    enums: Vec<&'a ast::EnumDecl>,
    /// While lowering the other side of a comparison with an enum value (or an assignment to
    /// one, or a match arm), bare names that are not in scope may be that enum's variants.
    expected_enum: Option<u32>,
    name: String,
    arena: Arena,
    diags: Diagnostics,
    /// Cycle errors: kept apart from `diags` so that no probe (a lowering whose diagnostics
    /// are discarded) can swallow them.
    cycles: Vec<Diagnostic>,
    /// Parameters, `let`s, component arguments and tables.
    values: domains::Values,
    /// Continuous states and discrete variables.
    states: domains::States,
    /// Bodies, joints, markers and the kinematics built from them.
    mechanism: domains::Mechanism,
}

impl<'a> Lowerer<'a> {
    fn new(flat: Flat<'a>, name: String, context: &Context<'_, 'a>) -> Lowerer<'a> {
        let mut values = domains::Values::default();
        let mut states = domains::States::default();
        let mut mechanism = domains::Mechanism::default();
        // Indices are given up front, in declaration order, so that the numbering is stable
        // whatever order lowering visits the declarations in.
        for (i, decl) in flat.decls.iter().enumerate() {
            let id = DeclId(i as u32);
            values.number(id, decl.item);
            states.number(id, decl.item);
            mechanism.number(id, decl.item);
        }
        // Discrete values follow the parameters in the generated code's input; their slots in
        // `param_values` hold the initial values once those are lowered.
        values
            .param_values
            .extend(std::iter::repeat_n(f64::NAN, states.discretes.len()));
        Lowerer {
            flat,
            checked: context.checked,
            enums: context.enums.to_vec(),
            expected_enum: None,
            name,
            arena: Arena::new(),
            diags: Diagnostics::default(),
            cycles: Vec::new(),
            values,
            states,
            mechanism,
        }
    }

    fn error(&mut self, diagnostic: Diagnostic) {
        self.diags.push(diagnostic);
    }

    /// Report a definition that depends on itself; survives probes, reported once.
    fn cycle_error(&mut self, diagnostic: Diagnostic) {
        if !self.cycles.iter().any(|d| d.labels == diagnostic.labels) {
            self.cycles.push(diagnostic);
        }
    }

    /// Run `lower` as part of a frame's geometry (`what`, e.g. "marker `tip`").
    fn in_frame_geometry<T>(&mut self, what: &str, lower: impl FnOnce(&mut Self) -> T) -> T {
        self.mechanism.frame_geometry.push(what.to_string());
        let result = lower(self);
        self.mechanism.frame_geometry.pop();
        result
    }

    fn qualified_name(&self, id: DeclId) -> String {
        let decl = self.flat.decl(id);
        let name = scope::declared_name(decl.item).map_or("", |n| n.name.as_str());
        self.flat.qualified(decl.scope, name)
    }

    fn coord_var(&mut self, coord: u32) -> ExprId {
        self.arena.var(Var::Coord(coord))
    }
}
