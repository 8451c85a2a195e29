//! A derived [`System`] turned into executable code: the [`emtm_runtime::model::Model`] the
//! solvers integrate.
//!
//! The tapes of a model: dynamics (`[M, f, g]`, so the mass matrix and the forcing share their
//! common subexpressions), solved dynamics (the same with `M q̈ = f` solved in the code, the
//! one the solvers call), outputs, energy (`[T, Π]`), initial state, the parameter prelude, and,
//! when asked for ([`BuildOptions::jacobian`]), the exact Jacobian implicit solvers use. Each
//! runs on the JIT, or on the reference interpreter for differential testing.

use std::time::Instant;

use emtm_runtime::model::hybrid::{self, DiscreteVar, EventSpec};
use emtm_runtime::model::{Dims, InputLayout, Inputs, Model, Prepared};

use crate::codegen::hoist::hoist_parameters;
use crate::codegen::interp::Interpreter;
use crate::codegen::jit::{self, JitFunction};
use crate::codegen::tape::{Input, Tape, VarLayout};
use crate::lower::ir;
use crate::pipeline::System;
use crate::symbolic::expr::{ExprId, Var};
use crate::symbolic::jacobian::{Dynamics, derive_jacobian, mass_depends_on_states};
use crate::symbolic::solve::solve_accelerations;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Jit,
    Interpreter,
}

/// What to generate beyond what every run needs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BuildOptions {
    /// Derive and compile [`Model::eval_jacobian`]. Only implicit solvers use it, and it is
    /// not cheap: on the crane its tape is twice the dynamics tape and it adds about half to
    /// the build time; `∂M/∂q` grows like `n⁴` on long chains (see the `derive_scaling`
    /// benchmark). So explicit runs go without.
    pub jacobian: bool,
}

/// Where each symbolic leaf lives in the solver's `y = [q, q̇, x]` and the parameter vector.
pub struct SolverLayout {
    pub n_coords: usize,
}

impl VarLayout for SolverLayout {
    fn input(&self, var: Var) -> Input {
        let n = self.n_coords as u32;
        match var {
            Var::Time => Input::Time,
            Var::Coord(k) => Input::State(k),
            Var::Rate(k) => Input::State(n + k),
            Var::State(k) => Input::State(2 * n + k),
            Var::Param(j) => Input::Param(j),
        }
    }
}

enum Code {
    Jit(JitFunction),
    Interpreter(Interpreter),
}

impl Code {
    fn call(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        match self {
            Code::Jit(f) => f.call(t, y, p, out),
            Code::Interpreter(i) => i.eval(t, y, p, out),
        }
    }
}

/// Up to this many coordinates the solve of `M q̈ = f` is generated into the code (see
/// [`crate::symbolic::solve`]). Measured: on the 3-coordinate crane it cuts q̈ from 94 to
/// 62 ns; on planar 6- and 12-link chains the evaluation of `M` and `f` dominates and run times
/// do not differ measurably; on a 24-link chain the generated solve runs a few per cent slower
/// than the runtime's Cholesky loop and nearly doubles code generation time. Larger models use
/// that loop.
pub const MAX_SOLVED_COORDS: usize = 8;

/// The tapes of a system, before code generation.
pub struct Tapes {
    pub dynamics: Tape,
    /// `[q̈, g, d, diag M]` with the solve generated in (for at most [`MAX_SOLVED_COORDS`]
    /// coordinates, and at least one).
    pub solved: Option<Tape>,
    pub outputs: Tape,
    /// What Monte-Carlo summaries and rainflow counts watch ([`System::monitors`]).
    pub monitors: Tape,
    /// The quantities that must be positive ([`System::positive`]).
    pub positive: Tape,
    pub energy: Tape,
    pub initial: Tape,
    /// Computes the hoisted values from the user's parameters and the discrete values.
    pub prelude: Tape,
    /// The events' zero-crossing functions.
    pub roots: Tape,
    /// Every value an event refers to, by slot.
    pub event_values: Tape,
    /// `[M, f, g, ∂f/∂y, ∂g/∂y, ∂M/∂q]` (`∂M/∂(q, x)` when `M` depends on states) as
    /// [`Model::eval_jacobian`] writes it, when asked for.
    /// `M`, `f` and `g` are the dynamics tape's own expressions, so they come out bit for bit
    /// as [`Model::eval_dynamics`] computes them.
    pub jacobian: Option<Tape>,
    /// Seconds spent deriving, simplifying and linearizing the Jacobian (0 without it); its
    /// share of the common hoisting is not counted.
    pub jacobian_seconds: f64,
    /// Length of the prepared parameter vector: user parameters, discrete values, then the
    /// prelude's values.
    pub n_prepared: usize,
}

/// The events of a system in the runtime's form, with the expressions of their slots and
/// roots.
pub struct EventTables {
    pub specs: Vec<EventSpec>,
    pub roots: Vec<ExprId>,
    pub values: Vec<ExprId>,
}

impl EventTables {
    pub fn build(system: &System) -> EventTables {
        let n = system.n_coords() as u32;
        let mut roots = Vec::new();
        let mut values = Vec::new();
        let slot = |values: &mut Vec<ExprId>, expr: ExprId| {
            values.push(expr);
            values.len() - 1
        };
        let mut specs = Vec::new();
        for event in &system.events {
            let trigger = match &event.trigger {
                ir::Trigger::At(time) => hybrid::Trigger::At {
                    time: slot(&mut values, *time),
                },
                ir::Trigger::After { event, delay } => hybrid::Trigger::After {
                    event: *event,
                    delay: slot(&mut values, *delay),
                },
                ir::Trigger::When {
                    root,
                    direction,
                    hysteresis,
                    guard,
                } => {
                    roots.push(*root);
                    hybrid::Trigger::When {
                        root: roots.len() - 1,
                        direction: *direction,
                        hysteresis: hysteresis.map(|h| slot(&mut values, h)),
                        guard: guard.map(|g| slot(&mut values, g)),
                    }
                }
            };
            let actions = event
                .actions
                .iter()
                .map(|action| match action {
                    ir::Action::Assign { var, value } => hybrid::Action::Assign {
                        var: *var,
                        value: slot(&mut values, *value),
                    },
                    ir::Action::Reinit { target, value } => hybrid::Action::Reinit {
                        y_index: match *target {
                            ir::StateRef::Coord(k) => k,
                            ir::StateRef::Rate(k) => n + k,
                            ir::StateRef::State(k) => 2 * n + k,
                        } as usize,
                        value: slot(&mut values, *value),
                    },
                    ir::Action::Stop { reason } => hybrid::Action::Stop {
                        reason: reason.clone(),
                    },
                    ir::Action::Log { text } => hybrid::Action::Log { text: text.clone() },
                    ir::Action::Warn { text } => hybrid::Action::Warn { text: text.clone() },
                })
                .collect();
            let shown = event
                .shown
                .iter()
                .map(|shown| hybrid::Shown {
                    label: shown.label.clone(),
                    slot: slot(&mut values, shown.value),
                    scale: shown.scale,
                    unit: shown.unit.clone(),
                })
                .collect();
            specs.push(EventSpec {
                name: event.name.clone(),
                trigger,
                actions,
                trigger_text: event.trigger_text.clone(),
                shown,
            });
        }
        EventTables {
            specs,
            roots,
            values,
        }
    }
}

impl Tapes {
    /// The tapes every run needs (no Jacobian).
    pub fn build(system: &System, events: &EventTables) -> Tapes {
        Tapes::build_with(system, events, &BuildOptions::default())
    }

    /// [`Tapes::build`] with the tapes `options` adds, hoisted together with the others.
    pub fn build_with(system: &System, events: &EventTables, options: &BuildOptions) -> Tapes {
        let n = system.n_coords();
        let layout = SolverLayout { n_coords: n };
        let n_y = 2 * n + system.states.len();
        // Discrete values are inputs like the parameters, so what depends only on both is
        // hoisted into the prelude, which runs again after each mode change.
        let n_p = system.params.len() + system.discretes.len();
        let mut roots: Vec<ExprId> = system.mass_matrix.clone();
        roots.extend(&system.forcing);
        roots.extend(&system.state_rates);
        let n_dynamics = roots.len();
        roots.extend(system.outputs.iter().map(|o| o.value));
        let monitors = system.monitors();
        roots.extend(&monitors);
        let n_outputs = system.outputs.len();
        let n_monitors = monitors.len();
        let positive: Vec<ExprId> = system.positive.iter().map(|(_, e)| *e).collect();
        roots.push(system.kinetic);
        roots.push(system.potential);
        let n_before_events = roots.len();
        roots.extend(&events.roots);
        roots.extend(&events.values);
        let n_before_solved = roots.len();
        let mut arena = system.arena.clone();
        let has_solved = (1..=MAX_SOLVED_COORDS).contains(&n);
        if has_solved {
            let solved = solve_accelerations(&mut arena, &system.mass_matrix, &system.forcing);
            roots.extend(solved.accelerations);
            roots.extend(&system.state_rates);
            roots.extend(solved.pivots);
            roots.extend(solved.diagonal);
        }
        let n_before_jacobian = roots.len();
        // Derived from the expressions before hoisting, where parameters are still leaves (and
        // constants to the derivative), in the same arena as everything else, so the
        // derivatives share the dynamics' nodes and hoisted slots.
        let start = Instant::now();
        let jacobian = options.jacobian.then(|| {
            let dynamics = Dynamics {
                mass_matrix: &system.mass_matrix,
                forcing: &system.forcing,
                state_rates: &system.state_rates,
            };
            derive_jacobian(&mut arena, &dynamics, true)
        });
        if let Some(jacobian) = &jacobian {
            roots.extend(jacobian.roots());
        }
        let mut jacobian_seconds = start.elapsed().as_secs_f64();
        // One hoisting over all evaluation tapes, so they share the prepared slots.
        let hoisted = hoist_parameters(&mut arena, &roots, n_p as u32);
        let n_prepared = n_p + hoisted.prelude.len();
        let (before_jacobian, jacobian_roots) = hoisted.roots.split_at(n_before_jacobian);
        let (evaluated_roots, solved_roots) = before_jacobian.split_at(n_before_solved);
        let (dynamics_roots, rest) = evaluated_roots.split_at(n_dynamics);
        let (output_roots, rest) = rest.split_at(n_outputs);
        let (monitor_roots, rest) = rest.split_at(n_monitors);
        let (energy_roots, rest) =
            rest.split_at(n_before_events - n_dynamics - n_outputs - n_monitors);
        let (event_roots, event_values) = rest.split_at(events.roots.len());
        let tape =
            |roots: &[ExprId], n_param: usize| Tape::build(&arena, roots, &layout, n_y, n_param);
        let start = Instant::now();
        let jacobian = jacobian.map(|_| {
            let mut roots = dynamics_roots.to_vec();
            roots.extend(jacobian_roots);
            tape(&roots, n_prepared)
        });
        jacobian_seconds += start.elapsed().as_secs_f64();
        Tapes {
            dynamics: tape(dynamics_roots, n_prepared),
            solved: has_solved.then(|| tape(solved_roots, n_prepared)),
            outputs: tape(output_roots, n_prepared),
            monitors: tape(monitor_roots, n_prepared),
            energy: tape(energy_roots, n_prepared),
            initial: tape(&system.initial, n_prepared),
            positive: tape(&positive, n_prepared),
            prelude: tape(&hoisted.prelude, n_p),
            roots: tape(event_roots, n_prepared),
            event_values: tape(event_values, n_prepared),
            jacobian,
            jacobian_seconds,
            n_prepared,
        }
    }
}

/// One tape on `backend`, in a module of its own. The Jacobian gets its own module because the
/// JIT chooses its register allocator per module, by the largest tape: the Jacobian, often
/// past that threshold when the dynamics are not, must not change the code of the functions
/// every run calls.
fn generate(backend: Backend, tape: Tape) -> Result<Code, BuildError> {
    match backend {
        Backend::Jit => jit::compile(&tape)
            .map(Code::Jit)
            .map_err(|e| BuildError(e.to_string())),
        Backend::Interpreter => Interpreter::new(tape)
            .map(Code::Interpreter)
            .map_err(|e| BuildError(e.to_string())),
    }
}

/// A model ready to integrate.
pub struct CompiledModel {
    dims: Dims,
    y_names: Vec<String>,
    output_names: Vec<String>,
    /// Per output: divide the SI value by this to report it in its declared unit.
    pub output_scales: Vec<f64>,
    pub param_names: Vec<String>,
    /// The parameters' nominal values and the initial discrete values.
    default_inputs: Inputs,
    layout: InputLayout,
    dynamics: Code,
    solved: Option<Code>,
    outputs: Code,
    monitors: Code,
    n_monitors: usize,
    positive: Code,
    positive_names: Vec<String>,
    energy: Code,
    initial: Code,
    prelude: Code,
    roots: Code,
    event_values: Code,
    discrete_vars: Vec<DiscreteVar>,
    events: Vec<EventSpec>,
    n_roots: usize,
    n_event_values: usize,
    /// A state of zeros for the tapes that read none (prelude, initial state).
    zero_state: Vec<f64>,
    /// Seconds spent generating code, the Jacobian's included.
    pub codegen_seconds: f64,
    /// Instruction count of the dynamics tape.
    pub dynamics_ops: usize,
    /// Instruction count of the solved-dynamics tape (`None` when M is solved by the runtime).
    pub solved_ops: Option<usize>,
    jacobian: Option<Code>,
    /// Instruction count of the Jacobian tape (`None` when it was not asked for).
    pub jacobian_ops: Option<usize>,
    /// Seconds of [`CompiledModel::codegen_seconds`] that the Jacobian adds: its derivation,
    /// simplification, tape and code (`None` when it was not asked for).
    pub jacobian_seconds: Option<f64>,
}

#[derive(Debug)]
pub struct BuildError(pub String);

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "code generation failed: {}", self.0)
    }
}

impl std::error::Error for BuildError {}

impl CompiledModel {
    /// The model every run needs, without the Jacobian.
    pub fn build(system: &System, backend: Backend) -> Result<CompiledModel, BuildError> {
        CompiledModel::build_with(system, backend, BuildOptions::default())
    }

    /// [`CompiledModel::build`] with what `options` adds. Every function `build` makes computes
    /// the same values here (the prepared parameter vector is longer, by the Jacobian's hoisted
    /// slots).
    pub fn build_with(
        system: &System,
        backend: Backend,
        options: BuildOptions,
    ) -> Result<CompiledModel, BuildError> {
        let start = Instant::now();
        let event_tables = EventTables::build(system);
        let tapes = Tapes::build_with(system, &event_tables, &options);
        let dynamics_ops = tapes.dynamics.ops.len();
        let solved_ops = tapes.solved.as_ref().map(|tape| tape.ops.len());
        let jacobian_ops = tapes.jacobian.as_ref().map(|tape| tape.ops.len());
        let jacobian_start = Instant::now();
        let jacobian = tapes
            .jacobian
            .map(|tape| generate(backend, tape))
            .transpose()?;
        let jacobian_seconds = jacobian
            .is_some()
            .then(|| tapes.jacobian_seconds + jacobian_start.elapsed().as_secs_f64());
        let n_prepared = tapes.n_prepared;
        let has_solved = tapes.solved.is_some();
        let n_monitors = tapes.monitors.outputs.len();
        let mut all_tapes = vec![
            tapes.dynamics,
            tapes.outputs,
            tapes.monitors,
            tapes.positive,
            tapes.energy,
            tapes.initial,
            tapes.prelude,
            tapes.roots,
            tapes.event_values,
        ];
        all_tapes.extend(tapes.solved);
        let mut codes = match backend {
            Backend::Jit => {
                let refs: Vec<&Tape> = all_tapes.iter().collect();
                jit::compile_many(&refs)
                    .map_err(|e| BuildError(e.to_string()))?
                    .into_iter()
                    .map(Code::Jit)
                    .collect::<Vec<_>>()
            }
            Backend::Interpreter => all_tapes
                .into_iter()
                .map(|t| {
                    Interpreter::new(t)
                        .map(Code::Interpreter)
                        .map_err(|e| BuildError(e.to_string()))
                })
                .collect::<Result<Vec<_>, _>>()?,
        }
        .into_iter();
        let mut next = || {
            codes
                .next()
                .ok_or_else(|| BuildError("missing function".into()))
        };
        let [
            dynamics,
            outputs,
            monitors,
            positive,
            energy,
            initial,
            prelude,
            roots,
            event_values,
        ] = [
            next()?,
            next()?,
            next()?,
            next()?,
            next()?,
            next()?,
            next()?,
            next()?,
            next()?,
        ];
        let solved = if has_solved { Some(next()?) } else { None };
        Ok(CompiledModel {
            dims: Dims {
                n_coords: system.n_coords(),
                n_states: system.states.len(),
                n_params: system.params.len(),
                n_outputs: system.outputs.len(),
                mass_depends_on_states: mass_depends_on_states(&system.arena, &system.mass_matrix),
            },
            y_names: system.y_names(),
            output_names: system.outputs.iter().map(|o| o.name.clone()).collect(),
            output_scales: system.outputs.iter().map(|o| o.unit_scale).collect(),
            param_names: system.params.iter().map(|p| p.name.clone()).collect(),
            default_inputs: system.input_values(),
            layout: InputLayout {
                n_params: system.params.len(),
                n_discrete: system.discretes.len(),
                n_derived: n_prepared - system.params.len() - system.discretes.len(),
            },
            dynamics,
            solved,
            outputs,
            monitors,
            n_monitors,
            positive,
            positive_names: system.positive.iter().map(|(n, _)| n.clone()).collect(),
            energy,
            initial,
            prelude,
            roots,
            event_values,
            discrete_vars: system
                .discretes
                .iter()
                .map(|d| DiscreteVar {
                    name: d.name.clone(),
                    kind: d.kind.clone(),
                    initial: d.initial,
                })
                .collect(),
            n_roots: event_tables.roots.len(),
            n_event_values: event_tables.values.len(),
            events: event_tables.specs,
            zero_state: vec![0.0; 2 * system.n_coords() + system.states.len()],
            codegen_seconds: start.elapsed().as_secs_f64(),
            dynamics_ops,
            solved_ops,
            jacobian,
            jacobian_ops,
            jacobian_seconds,
        })
    }

    /// Kinetic and potential energy at `(t, y)` for the prepared parameter vector `p`.
    pub fn energy(&self, t: f64, y: &[f64], p: &[f64]) -> (f64, f64) {
        let mut out = [0.0; 2];
        self.energy.call(t, y, p, &mut out);
        (out[0], out[1])
    }

    /// The dynamics function's entry point when it is JIT-compiled, for benchmarks.
    pub fn dynamics_jit(&self) -> Option<&JitFunction> {
        match &self.dynamics {
            Code::Jit(f) => Some(f),
            Code::Interpreter(_) => None,
        }
    }
}

impl Model for CompiledModel {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn y_names(&self) -> Vec<String> {
        self.y_names.clone()
    }

    fn output_names(&self) -> Vec<String> {
        self.output_names.clone()
    }

    fn input_layout(&self) -> InputLayout {
        self.layout
    }

    fn default_inputs(&self) -> Inputs {
        self.default_inputs.clone()
    }

    /// The generated code reads every input, so inputs of another shape give NaN where they
    /// lack values rather than a read past the end.
    fn prepare_into(&self, inputs: &Inputs, prepared: &mut Prepared) {
        let (inputs, derived) = prepared.write(&self.layout, inputs);
        self.prelude.call(0.0, &self.zero_state, inputs, derived);
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        self.initial.call(0.0, &self.zero_state, p, y0);
    }

    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.dynamics.call(t, y, p, out);
    }

    fn has_solved_dynamics(&self) -> bool {
        self.solved.is_some()
    }

    fn eval_solved_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        if let Some(solved) = &self.solved {
            solved.call(t, y, p, out);
        }
    }

    fn has_jacobian(&self) -> bool {
        self.jacobian.is_some()
    }

    fn eval_jacobian(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        if let Some(jacobian) = &self.jacobian {
            jacobian.call(t, y, p, out);
        }
    }

    fn eval_outputs(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.outputs.call(t, y, p, out);
    }

    fn discrete_vars(&self) -> &[DiscreteVar] {
        &self.discrete_vars
    }

    fn events(&self) -> &[EventSpec] {
        &self.events
    }

    fn n_roots(&self) -> usize {
        self.n_roots
    }

    fn eval_roots(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.roots.call(t, y, p, out);
    }

    fn positive_quantities(&self) -> &[String] {
        &self.positive_names
    }

    /// At the initial state, because a mass may depend on a first-order state; once per
    /// run, so the state buffer is allocated here.
    fn eval_positive_quantities(&self, p: &[f64], out: &mut [f64]) {
        let mut y0 = self.zero_state.clone();
        self.initial.call(0.0, &self.zero_state, p, &mut y0);
        self.positive.call(0.0, &y0, p, out);
    }

    fn n_monitors(&self) -> usize {
        self.n_monitors
    }

    fn eval_monitors(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.monitors.call(t, y, p, out);
    }

    fn n_event_values(&self) -> usize {
        self.n_event_values
    }

    fn eval_event_values(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.event_values.call(t, y, p, out);
    }
}
