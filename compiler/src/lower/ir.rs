//! The lowered model: every quantity an SI expression in the symbolic arena.
//!
//! This is what the Lagrange derivation and code generation consume. Names are the qualified
//! user-facing names (`lift.pressure`); spans point back at the declarations for diagnostics
//! found later (a singular mass matrix, a state that blows up).

use crate::diag::Span;
use crate::symbolic::expr::{Arena, ExprId};
use crate::units::Dimension;

pub type Vec3 = [ExprId; 3];
pub type Mat3 = [[ExprId; 3]; 3];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyIdx(pub u32);

#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub dim: Dimension,
    /// Default value in SI, after evaluating the declaration (and any override).
    pub value: f64,
    /// The declared unit, for printing values the way the user wrote them.
    pub unit_text: Option<String>,
    pub unit_scale: f64,
    /// The value as an expression of other parameters (a parameter-only expression).
    pub expr: ExprId,
    /// Computed from other parameters: the model uses `expr`, not an input of its own, and
    /// the entry of the parameter vector is informative only.
    pub derived: bool,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Coord {
    pub name: String,
    /// Dimension of the coordinate: dimensionless (angle) or length.
    pub dim: Dimension,
    pub initial: ExprId,
    pub initial_rate: ExprId,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct StateVar {
    pub name: String,
    pub dim: Dimension,
    pub initial: ExprId,
    /// Right-hand side of `der(x) = ...`.
    pub rate: ExprId,
    pub span: Span,
}

/// A mass-carrying element: a body, or a point mass riding on one.
#[derive(Clone, Debug)]
pub struct Inertial {
    pub name: String,
    pub mass: ExprId,
    /// Centre of mass in the world frame, as an expression of the coordinates.
    pub com_world: Vec3,
    /// Inertia tensor about the centre of mass in the body frame (zero for point masses).
    pub inertia_body: Mat3,
    /// Body-frame angular velocity Jacobian: `ω_body = Σ_k omega_jacobian[k] q̇_k`.
    pub omega_jacobian: Vec<Vec3>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Output {
    pub name: String,
    /// The value in SI.
    pub value: ExprId,
    /// Divide the SI value by this to report it in `unit_text`.
    pub unit_scale: f64,
    pub unit_text: Option<String>,
    pub dim: Dimension,
    pub span: Span,
}

#[derive(Clone, Debug, Default)]
pub struct Simulation {
    pub t_end: Option<f64>,
    pub dt_out: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
}

/// A model after lowering, before the derivation.
#[derive(Clone, Debug)]
pub struct Lowered {
    pub name: String,
    pub arena: Arena,
    pub params: Vec<Param>,
    pub coords: Vec<Coord>,
    pub states: Vec<StateVar>,
    pub inertials: Vec<Inertial>,
    /// Gravity vector in the world frame (m/s²).
    pub gravity: Vec3,
    /// Generalized forces from force elements and drives, one per coordinate.
    pub generalized_forces: Vec<ExprId>,
    /// Potential energy of the conservative elements other than gravity (linear springs).
    pub elastic_potential: ExprId,
    pub outputs: Vec<Output>,
    pub simulation: Simulation,
}
