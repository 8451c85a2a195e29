//! Values computed from parameters at compile time, recorded so that binding other parameter
//! values after lowering (`--set`, [`crate::pipeline::System::bind`]) can compute them again.

use super::Lowerer;
use super::ir;
use crate::diag::Span;
use crate::symbolic::expr::{ExprId, Node, Var};

impl Lowerer<'_> {
    /// [`Lowerer::constant_value`] of an expression whose value the lowered model keeps (at
    /// `span`, going to `slot`); one that depends on a parameter is recorded.
    pub(super) fn folded_value(
        &mut self,
        expr: ExprId,
        span: Span,
        slot: ir::FoldSlot,
    ) -> Option<f64> {
        let value = self.constant_value(expr)?;
        let n_params = self.values.params.len() as u32;
        let uses_parameter = self
            .arena
            .reachable(&[expr])
            .into_iter()
            .any(|id| matches!(self.arena.node(id), Node::Var(Var::Param(j)) if j < n_params));
        if uses_parameter {
            self.values.folds.push(ir::Fold {
                expr,
                value,
                span,
                slot,
            });
        }
        Some(value)
    }
}
