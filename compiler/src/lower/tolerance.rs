//! Per-state absolute tolerances: `atol = VALUE` on a `state`, a joint (its coordinate, and
//! `rate_atol` for the coordinate's rate) or a compressible hydraulic node. The solver
//! weighs each state's error by `atol + rtol·|y|`, so a state whose values stay far below
//! the model-wide absolute tolerance needs one of its own.

use super::Lowerer;
use super::ir;
use super::scope::ScopeId;
use crate::ast;
use crate::units::Dimension;

impl Lowerer<'_> {
    /// The value of the property `name` among `props`, if given: a positive constant of the
    /// state's dimension `dim`, in SI. `None` (with a diagnostic) where it is not one, or
    /// where it is not given.
    pub(super) fn absolute_tolerance(
        &mut self,
        scope: ScopeId,
        props: &[ast::Property],
        name: &str,
        dim: Dimension,
        owner: &str,
        slot: ir::FoldSlot,
    ) -> Option<f64> {
        let prop = props.iter().find(|p| p.name.name == name)?;
        let what = format!("the absolute tolerance `{name}` of {owner}");
        let value = self.scalar_of(scope, &prop.value, dim, &what)?;
        if self.frozen_random(value, prop.value.span, &what) {
            return None;
        }
        match self.folded_value(value, prop.value.span, slot) {
            Some(v) if v.is_finite() && v > 0.0 => Some(v),
            _ => {
                self.not_a_positive_setting(prop.value.span, &what);
                None
            }
        }
    }
}
