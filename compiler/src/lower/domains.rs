//! What lowering keeps per domain: the tables each part of a model is numbered and memoized
//! in. Each domain numbers its own declarations (in declaration order, before anything is
//! lowered, so indices do not depend on the order lowering visits them in) and owns the memos
//! of what it lowers; the [`super::Lowerer`] holds one of each beside the shared names, arena
//! and diagnostics.

use std::collections::HashMap;
use std::rc::Rc;

use super::memo::Memo;
use super::scope::{DeclId, ScopeId};
use super::value::Typed;
use super::{builtins, hydraulics, ir, mechanics};
use crate::ast;
use crate::diag::Span;
use crate::units::Dimension;

/// Parameters, `let`s, component arguments and tables (`items.rs`, `expr.rs`, `builtins.rs`,
/// `folds.rs`, `random.rs`).
#[derive(Default)]
pub(super) struct Values {
    /// Parameter index of each `param` declaration, in declaration order.
    pub param_index: HashMap<DeclId, u32>,
    pub params: Vec<Option<ir::Param>>,
    pub param_slots: Memo<DeclId, Typed>,
    /// Each parameter's declared value, then each discrete variable's initial value.
    pub param_values: Vec<f64>,
    /// Random parameters, in the order they were lowered (sorted by parameter at the end).
    pub random_params: Vec<ir::RandomParam>,
    /// Values computed from parameters that the lowered model keeps.
    pub folds: Vec<ir::Fold>,
    pub let_slots: Memo<DeclId, Typed>,
    /// Component arguments, by the instance's scope and the parameter's position.
    pub alias_slots: Memo<(ScopeId, usize), Typed>,
    pub table_slots: Memo<DeclId, builtins::TableInfo>,
}

impl Values {
    pub fn number(&mut self, id: DeclId, item: &ast::Item) {
        if let ast::Item::Param(_) = item {
            self.param_index.insert(id, self.params.len() as u32);
            self.params.push(None);
            self.param_values.push(f64::NAN);
        }
    }
}

/// Continuous states (declared ones and compressible nodes' pressures) and discrete variables
/// (`items.rs`, `hydraulics.rs`, `discrete.rs`, `timeline.rs`).
#[derive(Default)]
pub(super) struct States {
    pub state_index: HashMap<DeclId, u32>,
    /// Dimensions of states declared without a unit, inferred from their initial values.
    pub state_dims: Memo<DeclId, Dimension>,
    /// Discrete variable index of each `discrete` declaration, in declaration order.
    pub discrete_index: HashMap<DeclId, u32>,
    pub discretes: Vec<Option<ir::Discrete>>,
}

impl States {
    pub fn number(&mut self, id: DeclId, item: &ast::Item) {
        match item {
            ast::Item::State(_) => {
                let n = self.state_index.len() as u32;
                self.state_index.insert(id, n);
            }
            // A compressible node's pressure is a state, numbered with the declared ones.
            ast::Item::Node(node)
                if hydraulics::node_form(node) == hydraulics::NodeForm::Compressible =>
            {
                let n = self.state_index.len() as u32;
                self.state_index.insert(id, n);
            }
            ast::Item::Discrete(_) => {
                let n = self.discretes.len() as u32;
                self.discrete_index.insert(id, n);
                self.discretes.push(None);
            }
            _ => {}
        }
    }
}

/// Bodies, joints, markers and the kinematics built from them (`mechanics/`).
#[derive(Default)]
pub(super) struct Mechanism {
    /// Generalized coordinate of each joint that moves, in declaration order.
    pub coord_index: HashMap<DeclId, u32>,
    pub coord_dims: Vec<Dimension>,
    pub body_index: HashMap<DeclId, ir::BodyIdx>,
    pub body_decls: Vec<DeclId>,
    /// Shared: point positions read it for every element and marker they place.
    pub kinematics: Memo<(), Rc<mechanics::Kinematics>>,
    pub element_slots: Memo<DeclId, mechanics::ElementGeometry>,
    /// World markers by scope and name; `None` for one whose position was already reported
    /// as wrong, so that its uses stay silent.
    pub world_markers: HashMap<(ScopeId, String), (Option<ir::Vec3>, Span)>,
    /// Body-frame positions of body markers, checked once: `(body, marker index)`.
    pub marker_positions: Memo<(DeclId, usize), ir::Vec3>,
    /// What frame geometry is being lowered (innermost last): inside it, `pos()`, `vel()`,
    /// `length()` and `rate()` are errors, since they would depend on that geometry.
    pub frame_geometry: Vec<String>,
}

impl Mechanism {
    pub fn number(&mut self, id: DeclId, item: &ast::Item) {
        match item {
            ast::Item::Joint(j) if j.kind != ast::JointKind::Fixed => {
                let n = self.coord_index.len() as u32;
                self.coord_index.insert(id, n);
                self.coord_dims.push(match j.kind {
                    ast::JointKind::Prismatic => Dimension::LENGTH,
                    ast::JointKind::Revolute | ast::JointKind::Fixed => Dimension::DIMENSIONLESS,
                });
            }
            ast::Item::Body(_) => {
                self.body_index
                    .insert(id, ir::BodyIdx(self.body_decls.len() as u32));
                self.body_decls.push(id);
            }
            _ => {}
        }
    }
}
