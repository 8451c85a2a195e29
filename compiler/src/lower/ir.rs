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
    /// Value in SI: the declaration's, until a `--set` binds another
    /// ([`crate::pipeline::System::bind`]).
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
    /// The declared name, where a `--set` of the wrong dimension points.
    pub name_span: Span,
}

#[derive(Clone, Debug)]
pub struct Coord {
    pub name: String,
    /// Dimension of the coordinate: dimensionless (angle) or length.
    pub dim: Dimension,
    pub initial: ExprId,
    pub initial_rate: ExprId,
    /// The absolute tolerances of the coordinate and of its rate (`atol`, `rate_atol`), SI.
    pub atol: Option<f64>,
    pub rate_atol: Option<f64>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct StateVar {
    pub name: String,
    pub dim: Dimension,
    pub initial: ExprId,
    /// Right-hand side of `der(x) = ...`.
    pub rate: ExprId,
    /// The state's own absolute tolerance (`atol`), SI.
    pub atol: Option<f64>,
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
    /// Rotation body → world (the identity for point masses, whose inertia is zero).
    pub rotation: Mat3,
    /// The coordinate of the nearest joint that moves this element (through fixed joints);
    /// `None` on the world.
    pub coord: Option<u32>,
    pub span: Span,
}

/// The motion a coordinate's joint allows, in the world frame: what the composite-inertia
/// form of the mass matrix is built from.
#[derive(Clone, Debug)]
pub struct JointAxis {
    /// Revolute (turning about `axis` through `point`) or prismatic (sliding along `axis`).
    pub revolute: bool,
    /// Unit axis in the world frame.
    pub axis: Vec3,
    /// A point of a revolute joint's axis in the world frame (the joint origin).
    pub point: Vec3,
    /// The nearest joint coordinate towards the world (through fixed joints).
    pub parent: Option<u32>,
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

/// A discrete variable: an input of the generated code after the parameters, changed only by
/// events (`Var::Param(n_params + index)`).
#[derive(Clone, Debug)]
pub struct Discrete {
    pub name: String,
    pub kind: emtm_runtime::model::hybrid::DiscreteKind,
    pub initial: f64,
    pub span: Span,
}

/// Where a `reinit` writes: a joint coordinate, its rate, or a first-order state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateRef {
    Coord(u32),
    Rate(u32),
    State(u32),
}

#[derive(Clone, Debug)]
pub enum Trigger {
    /// A parameter-only time.
    At(ExprId),
    /// `delay` after each firing of event `event` (an index into [`Lowered::events`]).
    After { event: usize, delay: ExprId },
    /// A zero crossing of `root` (`lhs - rhs` of the comparison, SI).
    When {
        root: ExprId,
        direction: emtm_runtime::model::hybrid::Direction,
        hysteresis: Option<ExprId>,
        /// The discrete conjuncts of the condition, as one truth value.
        guard: Option<ExprId>,
    },
}

/// An event's action, in SI; `Warn` is a `Log` that the run also reports as a warning.
#[derive(Clone, Debug)]
pub enum Action {
    Assign { var: usize, value: ExprId },
    Reinit { target: StateRef, value: ExprId },
    Stop { reason: String },
    Log { text: String },
    Warn { text: String },
}

/// A value printed in the event log when a state event fires.
#[derive(Clone, Debug)]
pub struct Shown {
    /// The expression as written (filled in from `label_span` after lowering).
    pub label: String,
    pub label_span: Span,
    pub value: ExprId,
    pub scale: f64,
    pub unit: String,
}

#[derive(Clone, Debug)]
pub struct Event {
    /// Qualified name (`lift.end_stop` for an event of instance `lift`).
    pub name: String,
    pub trigger: Trigger,
    pub actions: Vec<Action>,
    /// The trigger as written (filled in from `trigger_span` after lowering).
    pub trigger_text: String,
    pub trigger_span: Span,
    pub shown: Vec<Shown>,
    pub span: Span,
}

/// A parameter drawn from a distribution in Monte-Carlo runs (`param m ~ normal(..)`).
#[derive(Clone, Debug)]
pub struct RandomParam {
    /// Index into [`Lowered::params`].
    pub param: u32,
    pub name: String,
    /// In SI.
    pub distribution: emtm_runtime::monte_carlo::distribution::Distribution,
    /// Drawn anew for each work cycle of a sample (`per cycle`), else once per sample.
    pub per_cycle: bool,
    pub span: Span,
}

/// `correlation a, b = rho;` between two normal or lognormal parameters.
#[derive(Clone, Debug)]
pub struct Correlation {
    /// Indices into [`Sampling::random`].
    pub first: usize,
    pub second: usize,
    pub value: f64,
    pub span: Span,
}

/// How summaries reduce a sample and how classes are laid out: the runtime's own types.
pub use emtm_runtime::monte_carlo::plan::{Bins, Reducer};

/// A per-sample number summarized over all samples (`summary name: unit = max(expr) {..}`).
#[derive(Clone, Debug)]
pub struct Summary {
    pub name: String,
    pub reducer: Reducer,
    /// The expression reduced (`None` for `duration()`), any expression of the model.
    pub value: Option<ExprId>,
    pub dim: Dimension,
    pub unit_scale: f64,
    pub unit_text: Option<String>,
    /// Thresholds whose exceedance probability is reported (SI).
    pub exceed: Vec<f64>,
    pub histogram: Option<Bins>,
    /// The reduction as written (`max(abs(force))`), filled in from `text_span`.
    pub text: String,
    pub text_span: Span,
    pub span: Span,
}

/// Rainflow counting of an expression's history into loading blocks.
#[derive(Clone, Debug)]
pub struct Rainflow {
    pub name: String,
    pub value: ExprId,
    pub dim: Dimension,
    pub unit_scale: f64,
    pub unit_text: Option<String>,
    /// Classes of the cycle range (from 0).
    pub range: Bins,
    /// Classes of the cycle mean; `None`: one class for all means.
    pub mean: Option<Bins>,
    /// The counted expression as written, filled in from `text_span`.
    pub text: String,
    pub text_span: Span,
    pub span: Span,
}

/// What a Monte-Carlo run draws and summarizes: the random parameters and the `sampling`
/// block.
#[derive(Clone, Debug, Default)]
pub struct Sampling {
    pub random: Vec<RandomParam>,
    pub correlations: Vec<Correlation>,
    pub cycles: Option<u64>,
    pub samples: Option<u64>,
    pub seed: Option<u64>,
    pub quantiles: Option<Vec<f64>>,
    pub summaries: Vec<Summary>,
    pub rainflows: Vec<Rainflow>,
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
    /// One per coordinate.
    pub axes: Vec<JointAxis>,
    /// Gravity vector in the world frame (m/s²).
    pub gravity: Vec3,
    /// Generalized forces from force elements and drives, one per coordinate.
    pub generalized_forces: Vec<ExprId>,
    /// Potential energy of the conservative elements other than gravity (linear springs).
    pub elastic_potential: ExprId,
    pub outputs: Vec<Output>,
    pub discretes: Vec<Discrete>,
    pub events: Vec<Event>,
    pub simulation: Simulation,
    pub sampling: Sampling,
    /// Values computed from parameters at compile time.
    pub folds: Vec<Fold>,
    /// What `emtm view` draws.
    pub figure: Figure,
}

/// A value computed from parameters when the model is compiled (a setting, a tolerance, a
/// list entry, a distribution's argument): binding other parameter values (`--set`) computes
/// it again.
#[derive(Clone, Debug)]
pub struct Fold {
    pub expr: ExprId,
    /// The value with the declared parameter values.
    pub value: f64,
    /// The expression in the source.
    pub span: Span,
    /// Where the value went.
    pub slot: FoldSlot,
}

/// What a [`Fold`] is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FoldSlot {
    /// `t_end`, `dt_out`, `rtol` or `atol` of the `simulation` block.
    Simulation(Setting),
    /// `atol` of state `k` (declared or a node's pressure).
    StateAtol(u32),
    /// `atol` of coordinate `k`.
    CoordAtol(u32),
    /// `rate_atol` of coordinate `k`.
    CoordRateAtol(u32),
    /// The mass of the named body or point mass, which must be positive (checked only).
    Mass(String),
    /// A node's volume or bulk modulus (`what` names it), which must be positive (checked
    /// only).
    NodePositive(String),
    /// Fixed in the compiled model (a `sampling` setting, a table's entry, a distribution's
    /// argument, a class bound): a `--set` that changes it is refused.
    Fixed,
}

/// A solver setting of the `simulation` block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    TEnd,
    DtOut,
    Rtol,
    Atol,
}

/// What `emtm view` draws, as expressions of the coordinates and parameters: every body's
/// pose and the world positions of its points, and the point masses. Derived from the same
/// [poses](crate::lower::mechanics) the Lagrange derivation uses, so the picture is the model.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// In declaration order, as [`BodyIdx`] numbers them.
    pub bodies: Vec<BodyFigure>,
    pub point_masses: Vec<PointMassFigure>,
    /// Springs and actuators, in declaration order: lines between their two end points.
    pub elements: Vec<ElementFigure>,
    /// The markers of `world` blocks, fixed points.
    pub world_markers: Vec<WorldMarkerFigure>,
}

#[derive(Clone, Debug)]
pub struct BodyFigure {
    pub name: String,
    /// The joint that carries the body.
    pub joint: String,
    /// The parent body (an index into [`Figure::bodies`]; `None`: the world).
    pub parent: Option<usize>,
    /// Rotation body → world.
    pub rotation: Mat3,
    /// World position of the body frame origin (its joint's origin).
    pub origin: Vec3,
    /// The points the body's link reaches, in the world frame: the origins of the joints that
    /// carry its children, its markers, its centre of mass.
    pub points: Vec<FigurePoint>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FigurePointKind {
    /// The origin of a joint whose child is another body.
    ChildJoint,
    Marker,
    CentreOfMass,
}

#[derive(Clone, Debug)]
pub struct FigurePoint {
    /// `joint lift`, a marker's name, or `com`.
    pub name: String,
    pub kind: FigurePointKind,
    pub position: Vec3,
}

#[derive(Clone, Debug)]
pub struct PointMassFigure {
    pub name: String,
    /// The carrying body, an index into [`Figure::bodies`].
    pub body: usize,
    pub position: Vec3,
    /// Its mass (may depend on states: a filling bucket).
    pub mass: ExprId,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementKind {
    Spring,
    Actuator,
}

/// A two-point force element: where its ends are, as written `a -> b`.
#[derive(Clone, Debug)]
pub struct ElementFigure {
    /// Qualified (`lift_cyl`, `lift.element`).
    pub name: String,
    pub kind: ElementKind,
    pub from: Vec3,
    pub to: Vec3,
}

#[derive(Clone, Debug)]
pub struct WorldMarkerFigure {
    /// Qualified by the instance whose `world` block declares it (`rig.anchor`).
    pub name: String,
    pub position: Vec3,
}
