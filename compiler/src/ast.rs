//! The owned syntax tree of one `.emtm` file, with spans.
//!
//! The parser (`syntax/`) builds it; name resolution, unit checking and lowering read it. It is
//! a faithful picture of the text: nothing is resolved or converted here, so diagnostics can
//! point at exactly what the user wrote.

use crate::diag::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A possibly dotted name as written: `lift`, `jib.tip`, `cyl.rod.area`.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub segments: Vec<Ident>,
    pub span: Span,
}

impl Path {
    pub fn dotted(&self) -> String {
        let names: Vec<&str> = self.segments.iter().map(|s| s.name.as_str()).collect();
        names.join(".")
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct File {
    /// Every item that parsed, in order, also those after a syntax error.
    pub items: Vec<TopItem>,
    /// The text skipped after each syntax error of the grammar, in order: an item that did
    /// not parse, from its start to where parsing resumed. Empty when the file parsed. Later
    /// stages run only on files without any, since a skipped item may declare what the
    /// others use.
    pub skipped: Vec<Span>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TopItem {
    Use(Use),
    Component(Component),
    Model(Model),
    Enum(EnumDecl),
}

impl TopItem {
    /// From its keyword to its final `}` or `;`.
    pub fn span(&self) -> Span {
        match self {
            TopItem::Use(x) => x.span,
            TopItem::Component(x) => x.span,
            TopItem::Model(x) => x.span,
            TopItem::Enum(x) => x.span,
        }
    }
}

/// `enum Valve { lock, extend, retract }` — the values of a discrete variable.
#[derive(Clone, Debug, PartialEq)]
pub struct EnumDecl {
    pub name: Ident,
    pub variants: Vec<Ident>,
    pub span: Span,
}

/// `use std.hydraulics;` or `use "parts/boom.emtm";`
#[derive(Clone, Debug, PartialEq)]
pub struct Use {
    pub target: UseTarget,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum UseTarget {
    /// A library module: `std.hydraulics` names `stdlib/hydraulics.emtm`.
    Library(Path),
    /// A file path relative to the importing file.
    File { path: String, span: Span },
}

/// `component Name(param: unit = default, a: point, ...) { items }`
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub name: Ident,
    pub params: Vec<ComponentParam>,
    pub items: Vec<Item>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ComponentParam {
    pub name: Ident,
    pub kind: ComponentParamKind,
    pub default: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ComponentParamKind {
    /// A quantity with this unit (the unit fixes the dimension).
    Quantity(UnitExpr),
    /// A quantity without a declared unit: dimensionless.
    Dimensionless,
    /// A reference to a marker point (`body.marker`, `world.marker`).
    Point,
    /// A reference to a body (or `world`).
    Body,
    /// A reference to a joint coordinate.
    Joint,
    /// A reference to a hydraulic node: a port. Inside the component it is the node's
    /// pressure as a value and an endpoint of flows.
    Node,
    /// `table(1/s -> N*m)`: a reference to an interpolation table whose argument and result
    /// have these units' dimensions. Inside the component its name is called like a table
    /// declared there, so characteristics (an engine's torque curve) come from the user.
    Table { x: UnitExpr, y: UnitExpr },
}

/// `model Name { items }`
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: Ident,
    pub items: Vec<Item>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Param(Param),
    Let(Let),
    State(State),
    Der(DerEquation),
    Gravity(Gravity),
    World(WorldBlock),
    Body(Body),
    Joint(Joint),
    PointMass(PointMass),
    Spring(Spring),
    Actuator(Actuator),
    Drive(Drive),
    Table(Table),
    Output(Output),
    Instance(Instance),
    Simulation(Simulation),
    Discrete(Discrete),
    Timeline(Timeline),
    Sampling(Sampling),
    Node(Node),
    Flow(Flow),
}

impl Item {
    /// From its keyword to its final `}` or `;`.
    pub fn span(&self) -> Span {
        match self {
            Item::Param(x) => x.span,
            Item::Let(x) => x.span,
            Item::State(x) => x.span,
            Item::Der(x) => x.span,
            Item::Gravity(x) => x.span,
            Item::World(x) => x.span,
            Item::Body(x) => x.span,
            Item::Joint(x) => x.span,
            Item::PointMass(x) => x.span,
            Item::Spring(x) => x.span,
            Item::Actuator(x) => x.span,
            Item::Drive(x) => x.span,
            Item::Table(x) => x.span,
            Item::Output(x) => x.span,
            Item::Instance(x) => x.span,
            Item::Simulation(x) => x.span,
            Item::Discrete(x) => x.span,
            Item::Timeline(x) => x.span,
            Item::Sampling(x) => x.span,
            Item::Node(x) => x.span,
            Item::Flow(x) => x.span,
        }
    }
}

/// `node supply { volume = 2 L; bulk_modulus = 1.4 GPa; init = 1 bar; }` (a compressible oil
/// volume, whose pressure is a state) or `node tank { pressure = 1 bar; }` (a node of given
/// pressure). Which form it is follows from its properties; lowering checks them.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub name: Ident,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `flow pump(tank -> supply) = 20 L/min;` — a volume flow, positive from `from` to `to`.
#[derive(Clone, Debug, PartialEq)]
pub struct Flow {
    pub name: Ident,
    pub from: Path,
    pub to: Path,
    pub value: Expr,
    pub span: Span,
}

/// `discrete valve: Valve = lock;` — a value that only events change. The type is an enum's
/// name, `int` or `bool`.
#[derive(Clone, Debug, PartialEq)]
pub struct Discrete {
    pub name: Ident,
    pub ty: Ident,
    pub initial: Expr,
    pub span: Span,
}

/// `timeline { event ... }` — the time diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    pub events: Vec<Event>,
    pub span: Span,
}

/// `event boom_up when length(lift_cyl) >= 1.3 m { valve = lock; }`
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub name: Ident,
    pub trigger: Trigger,
    pub actions: Vec<Action>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// `at 2 s`
    At { time: Expr, span: Span },
    /// `after boom_up + 1.5 s` (no delay: `after boom_up`)
    After {
        event: Ident,
        delay: Option<Expr>,
        span: Span,
    },
    /// `when h < 0 m`, `when x crosses 1 m and valve == extend hysteresis 1 mm`. A crossing
    /// condition is a `Binary` with [`BinOp::Crosses`] at the top, and its further conditions
    /// are joined with `and` on its right.
    When {
        condition: Expr,
        hysteresis: Option<Expr>,
        span: Span,
    },
}

impl Trigger {
    pub fn span(&self) -> Span {
        match self {
            Trigger::At { span, .. } | Trigger::After { span, .. } | Trigger::When { span, .. } => {
                *span
            }
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// `valve = extend;`
    Assign {
        target: Path,
        value: Expr,
        span: Span,
    },
    /// `reinit(v, -e * v);` or `reinit(der(z), 0 m/s);`
    Reinit {
        target: Path,
        /// The target is written `der(joint)`: the joint's rate.
        rate: bool,
        value: Expr,
        span: Span,
    },
    /// `stop "cycle complete";`
    Stop { reason: Option<String>, span: Span },
    /// `log "boom up";`
    Log { text: String, span: Span },
    /// `warn "engine power exceeded";`: logged like `log`, and reported as a warning in the
    /// run's summary (how often, first and last time; in how many samples).
    Warn { text: String, span: Span },
}

impl Action {
    pub fn span(&self) -> Span {
        match self {
            Action::Assign { span, .. }
            | Action::Reinit { span, .. }
            | Action::Stop { span, .. }
            | Action::Log { span, .. }
            | Action::Warn { span, .. } => *span,
        }
    }
}

/// `param m_cargo: kg = 450 kg;` (the unit is optional: dimensionless then, or inferred from
/// the value when it carries a unit). A random parameter adds its distribution:
/// `param m_cargo: kg = 450 kg ~ normal(450 kg, 40 kg) per cycle;`, and may then leave out the
/// value (its nominal value is the distribution's mean).
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub unit: Option<UnitExpr>,
    /// The nominal value; `None` only for a random parameter.
    pub value: Option<Expr>,
    pub random: Option<RandomSpec>,
    pub span: Span,
}

/// `~ normal(450 kg, 40 kg) per cycle`
#[derive(Clone, Debug, PartialEq)]
pub struct RandomSpec {
    /// The distribution, written as a call (`truncated(normal(..), lo, hi)` nests).
    pub distribution: Expr,
    /// `per cycle`: drawn anew for every work cycle of a sample, not once per sample.
    pub per_cycle: Option<Span>,
    pub span: Span,
}

/// `sampling { cycles = 4; correlation a, b = 0.5; summary peak: kN = max(force) { .. } }`
#[derive(Clone, Debug, PartialEq)]
pub struct Sampling {
    pub entries: Vec<SamplingEntry>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SamplingEntry {
    /// `cycles = 4;`, `seed = 7;`, `samples = 1000;`, `quantiles = [0.05, 0.5, 0.95];`
    Setting(Property),
    /// `correlation m_cargo, wind = 0.3;`
    Correlation {
        first: Path,
        second: Path,
        value: Expr,
        span: Span,
    },
    /// `summary peak: kN = max(abs(force)) { exceed = [20 kN, 25 kN]; }`
    Summary(Summarized),
    /// `rainflow blocks: kN = force { range = bins(0 kN, 40 kN, 20); }`
    Rainflow(Summarized),
}

impl SamplingEntry {
    pub fn span(&self) -> Span {
        match self {
            SamplingEntry::Setting(property) => property.span,
            SamplingEntry::Correlation { span, .. } => *span,
            SamplingEntry::Summary(s) | SamplingEntry::Rainflow(s) => s.span,
        }
    }
}

/// A named, unit-annotated expression with options: a `summary` or a `rainflow` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct Summarized {
    pub name: Ident,
    pub unit: Option<UnitExpr>,
    pub value: Expr,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `let name: unit = expr;` (unit optional: a check when given).
#[derive(Clone, Debug, PartialEq)]
pub struct Let {
    pub name: Ident,
    pub unit: Option<UnitExpr>,
    pub value: Expr,
    pub span: Span,
}

/// `state p: MPa = 0.1 MPa;` — a first-order state with its initial value, and optionally
/// its properties: `state p: MPa = 0.1 MPa { atol = 1 Pa; }`.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub name: Ident,
    pub unit: Option<UnitExpr>,
    pub initial: Expr,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `der(p) = expr;`
#[derive(Clone, Debug, PartialEq)]
pub struct DerEquation {
    pub target: Path,
    pub value: Expr,
    pub span: Span,
}

/// `gravity = [0, 0, -9.81] m/s^2;`
#[derive(Clone, Debug, PartialEq)]
pub struct Gravity {
    pub value: Expr,
    pub span: Span,
}

/// `world { marker anchor = [1, 0, 0] m; }` — named points fixed to the ground frame.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldBlock {
    pub markers: Vec<Marker>,
    pub span: Span,
}

/// `body boom { mass = 120 kg; com = [..]; inertia = diag(..); marker tip = [..]; }`
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub name: Ident,
    pub props: Vec<Property>,
    pub markers: Vec<Marker>,
    pub span: Span,
}

/// `name = expr;` inside a block.
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `marker tip = [1.2, 0, 0] m;`
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    pub name: Ident,
    pub position: Expr,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
    Fixed,
}

/// `joint slew: revolute(world -> column) { axis = [0, 0, 1]; origin = [..]; init = 0 deg; }`
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: Ident,
    pub kind: JointKind,
    pub kind_span: Span,
    pub parent: Ident,
    pub child: Ident,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `point_mass cargo on jib { mass = m_cargo; at = tip; }`
#[derive(Clone, Debug, PartialEq)]
pub struct PointMass {
    pub name: Ident,
    pub body: Ident,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `spring name(a.p -> b.q) { stiffness = ..; damping = ..; free_length = ..; }` or with
/// `tension = expr;` — tension is positive when the element pulls its ends together.
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    pub name: Ident,
    pub from: Path,
    pub to: Path,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `actuator lift(column.a -> boom.b) { force = expr; }` — force is positive when the
/// element pushes its ends apart (a cylinder extending).
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator {
    pub name: Ident,
    pub from: Path,
    pub to: Path,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `drive motor on slew = expr;` — a generalized force along a joint coordinate (a torque for a
/// revolute joint, a force for a prismatic one).
#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    pub name: Ident,
    pub joint: Ident,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableMethod {
    Linear,
    /// Monotone piecewise-cubic (Fritsch–Carlson) interpolation.
    Cubic,
}

/// `table torque(cubic) { x = [800, 1200] rpm; y = [400, 520] N*m; }`, used as `torque(omega)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub name: Ident,
    pub method: TableMethod,
    pub method_span: Span,
    pub props: Vec<Property>,
    pub span: Span,
}

/// `output reach: m = pos(jib.tip).x;` — the unit, when given, is the unit the value is
/// reported in.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    pub name: Ident,
    pub unit: Option<UnitExpr>,
    pub value: Expr,
    pub span: Span,
}

/// `instance lift: Cylinder(area = 50 cm^2, from = column.a, to = boom.b);`
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    pub name: Ident,
    pub component: Path,
    pub args: Vec<Argument>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Argument {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `simulation { t_end = 10 s; dt_out = 10 ms; rtol = 1e-8; atol = 1e-10; }` — defaults the
/// command line can override.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation {
    pub props: Vec<Property>,
    pub span: Span,
}

/// A unit as written: `kN*m`, `m/s^2`, `L/min`, `1` (dimensionless).
#[derive(Clone, Debug, PartialEq)]
pub struct UnitExpr {
    /// Each factor with its signed exponent (`m/s^2` is `[(m, 1), (s, -2)]`).
    pub factors: Vec<UnitFactor>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct UnitFactor {
    pub name: Ident,
    pub exponent: i32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
    /// `a crosses b`: only at the top of a `when` condition.
    Crosses,
}

impl BinOp {
    /// The operator as written in source.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::And => "and",
            BinOp::Or => "or",
            BinOp::Crosses => "crosses",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Not,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// `9.81`, `450 kg`, `1e-3 m^3/s`
    Number {
        value: f64,
        unit: Option<UnitExpr>,
    },
    /// `[a, b, c]` or `[[..], [..], [..]]`, optionally scaled by a unit: `[0, 0, -9.81] m/s^2`.
    Vector {
        elements: Vec<Expr>,
        unit: Option<UnitExpr>,
    },
    /// A name: a param, let, state, coordinate, or a dotted reference such as `jib.tip`.
    Path(Path),
    /// `time`
    Time,
    Unary {
        op: UnOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `if c then a else b`
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
    /// `f(args)`: a built-in function (`sin`, `pos`, `length`, `der`, `diag`, ...) or a table.
    Call {
        func: Ident,
        args: Vec<Expr>,
    },
    /// `expr.x` / `.y` / `.z` component of a vector.
    Field {
        base: Box<Expr>,
        field: Ident,
    },
    /// `true`, `false`
    Bool(bool),
    /// `match valve { lock => a, extend | retract => b, _ => c }`
    Match {
        scrutinee: Box<Expr>,
        arms: Vec<MatchArm>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct MatchArm {
    pub patterns: Vec<Pattern>,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// An enum variant.
    Name(Ident),
    /// An enum variant written with its enum: `Valve.lock`.
    Qualified {
        enumeration: Ident,
        variant: Ident,
    },
    /// An integer.
    Int {
        value: i64,
        span: Span,
    },
    Bool {
        value: bool,
        span: Span,
    },
    /// `_`: every value not matched by an earlier arm.
    Wildcard(Span),
}

impl Pattern {
    pub fn span(&self) -> Span {
        match self {
            Pattern::Name(ident) => ident.span,
            Pattern::Qualified {
                enumeration,
                variant,
            } => enumeration.span.to(variant.span),
            Pattern::Int { span, .. } | Pattern::Bool { span, .. } | Pattern::Wildcard(span) => {
                *span
            }
        }
    }
}
