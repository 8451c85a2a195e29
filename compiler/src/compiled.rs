//! A derived [`System`] turned into executable code: the [`emtm_runtime::model::Model`] the
//! solvers integrate.
//!
//! The tapes of a model: dynamics (`[M, f, g]`, so the mass matrix and the forcing share their
//! common subexpressions), solved dynamics (the same with `M q̈ = f` solved in the code, the
//! one the solvers call), outputs, energy (`[T, Π]`), initial state, and the parameter
//! prelude. Each runs on the JIT, or on the reference interpreter for differential testing.

use std::time::Instant;

use emtm_runtime::model::{Dims, Model};

use crate::codegen::hoist::hoist_parameters;
use crate::codegen::interp::Interpreter;
use crate::codegen::jit::{self, JitFunction};
use crate::codegen::tape::{Input, Tape, VarLayout};
use crate::pipeline::System;
use crate::symbolic::expr::{ExprId, Var};
use crate::symbolic::solve::solve_accelerations;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Jit,
    Interpreter,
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
    pub energy: Tape,
    pub initial: Tape,
    /// Computes the hoisted parameter-only values from the user's parameters.
    pub prelude: Tape,
    /// Length of the prepared parameter vector: user parameters, then the prelude's values.
    pub n_prepared: usize,
}

impl Tapes {
    pub fn build(system: &System) -> Tapes {
        let n = system.n_coords();
        let layout = SolverLayout { n_coords: n };
        let n_y = 2 * n + system.states.len();
        let n_p = system.params.len();
        let mut roots: Vec<ExprId> = system.mass_matrix.clone();
        roots.extend(&system.forcing);
        roots.extend(&system.state_rates);
        let n_dynamics = roots.len();
        roots.extend(system.outputs.iter().map(|o| o.value));
        let n_outputs = system.outputs.len();
        roots.push(system.kinetic);
        roots.push(system.potential);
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
        // One hoisting over all evaluation tapes, so they share the prepared slots.
        let hoisted = hoist_parameters(&mut arena, &roots, n_p as u32);
        let n_prepared = n_p + hoisted.prelude.len();
        let (evaluated_roots, solved_roots) = hoisted.roots.split_at(n_before_solved);
        let (dynamics_roots, rest) = evaluated_roots.split_at(n_dynamics);
        let (output_roots, energy_roots) = rest.split_at(n_outputs);
        let tape =
            |roots: &[ExprId], n_param: usize| Tape::build(&arena, roots, &layout, n_y, n_param);
        Tapes {
            dynamics: tape(dynamics_roots, n_prepared),
            solved: has_solved.then(|| tape(solved_roots, n_prepared)),
            outputs: tape(output_roots, n_prepared),
            energy: tape(energy_roots, n_prepared),
            initial: tape(&system.initial, n_prepared),
            prelude: tape(&hoisted.prelude, n_p),
            n_prepared,
        }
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
    pub param_values: Vec<f64>,
    dynamics: Code,
    solved: Option<Code>,
    outputs: Code,
    energy: Code,
    initial: Code,
    prelude: Code,
    n_prepared: usize,
    /// Seconds spent generating code.
    pub codegen_seconds: f64,
    /// Instruction count of the dynamics tape.
    pub dynamics_ops: usize,
    /// Instruction count of the solved-dynamics tape (`None` when M is solved by the runtime).
    pub solved_ops: Option<usize>,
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
    pub fn build(system: &System, backend: Backend) -> Result<CompiledModel, BuildError> {
        let start = Instant::now();
        let tapes = Tapes::build(system);
        let dynamics_ops = tapes.dynamics.ops.len();
        let solved_ops = tapes.solved.as_ref().map(|tape| tape.ops.len());
        let n_prepared = tapes.n_prepared;
        let has_solved = tapes.solved.is_some();
        let mut all_tapes = vec![
            tapes.dynamics,
            tapes.outputs,
            tapes.energy,
            tapes.initial,
            tapes.prelude,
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
        let [dynamics, outputs, energy, initial, prelude] =
            [next()?, next()?, next()?, next()?, next()?];
        let solved = if has_solved { Some(next()?) } else { None };
        Ok(CompiledModel {
            dims: Dims {
                n_coords: system.n_coords(),
                n_states: system.states.len(),
                n_params: system.params.len(),
                n_outputs: system.outputs.len(),
            },
            y_names: system.y_names(),
            output_names: system.outputs.iter().map(|o| o.name.clone()).collect(),
            output_scales: system.outputs.iter().map(|o| o.unit_scale).collect(),
            param_names: system.params.iter().map(|p| p.name.clone()).collect(),
            param_values: system.param_values(),
            dynamics,
            solved,
            outputs,
            energy,
            initial,
            prelude,
            n_prepared,
            codegen_seconds: start.elapsed().as_secs_f64(),
            dynamics_ops,
            solved_ops,
        })
    }

    /// The prepared parameter vector for the default parameter values.
    pub fn default_params(&self) -> Vec<f64> {
        self.prepare_params(&self.param_values)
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

    fn prepare_params(&self, p: &[f64]) -> Vec<f64> {
        let mut prepared = vec![0.0; self.n_prepared];
        prepared[..p.len()].copy_from_slice(p);
        let zeros = vec![0.0; self.dims.n_y()];
        let (user, derived) = prepared.split_at_mut(p.len());
        self.prelude.call(0.0, &zeros, user, derived);
        prepared
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        let zeros = vec![0.0; self.dims.n_y()];
        self.initial.call(0.0, &zeros, p, y0);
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

    fn eval_outputs(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.outputs.call(t, y, p, out);
    }
}
