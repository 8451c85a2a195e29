//! The stepper of explicit Runge–Kutta pairs given by their tableau ([`Pair`]): Tsitouras
//! 5(4) ([`super::Tsit5`]) and Verner's efficient 7(6) ([`super::Vern7`]).
//!
//! A step evaluates the method's stages, propagates the higher-order solution (local
//! extrapolation) and estimates the error with the embedded one; the derivative at the new
//! point, `F(t + h, y_new)`, becomes the next step's first stage. A pair whose error estimate
//! uses that derivative evaluates it inside the attempt (Tsit5, like DOPRI5: six evaluations
//! per attempt); the others evaluate it once the attempt is accepted (Vern7: ten per accepted
//! step, nine per rejected one). Dense output is the pair's own continuous extension
//! `y(t + θh) = y + h Σ b_i(θ) k_i` over the method's stages, the new point and, for Vern7,
//! extra stages evaluated only in steps that are interpolated.
//!
//! The bookkeeping is [`StepState`]'s and the step-size control the shared
//! [`StepController`], configured per pair by its [`Gains`].

use super::control::{Gains, StepController, keep_finite, scaled_rms_norm};
use super::state::{Attempt, BadStep, StepCounts, StepState};
use super::{Config, Solver};
use crate::error::{RhsError, SolveError};
use crate::system::OdeSystem;

/// The tableau of an explicit pair, with stages numbered from 0: `0..N_STAGES` the method's,
/// `N_STAGES` the derivative at the new point (its coupling row is the weights), and any
/// further ones the extra stages of the dense output.
pub(crate) trait Pair {
    const NAME: &'static str;
    /// Order of the propagated solution, used by the starting-step heuristic.
    const ORDER: u32;
    const GAINS: Gains;
    /// Stages of the method proper, before the new point.
    const N_STAGES: usize;
    /// Nodes `c_i` of all stages.
    const NODES: &'static [f64];
    /// Coupling rows `a_ij` of all stages (row `i` has `i` entries).
    const COUPLING: &'static [&'static [f64]];
    /// Weights `b_i` of the propagated solution (over the method's stages).
    const WEIGHTS: &'static [f64];
    /// `b_i - b̂_i` with `b̂` the embedded solution's weights, over the method's stages and,
    /// if the estimate uses it, the new point.
    const ERROR_WEIGHTS: &'static [f64];

    /// The continuous weights `b_i(θ)` of the dense output over all stages into `weights`.
    fn dense_weights(theta: f64, weights: &mut [f64]);
}

/// Whether `P`'s error estimate needs the derivative at the new point.
fn error_uses_new_point<P: Pair>() -> bool {
    P::ERROR_WEIGHTS.len() > P::N_STAGES
}

/// The stepper of a [`Pair`]. Keeps its buffers between integrations; steps do not
/// allocate.
pub(crate) struct ExplicitRk<P: Pair> {
    workspace: Workspace,
    /// The current step; while it has one, `workspace.y` holds its start, `workspace.y_new`
    /// its end and `workspace.stages[P::N_STAGES]` the derivative there.
    state: StepState,
    controller: StepController,
    is_dense_ready: bool,
    pair: std::marker::PhantomData<P>,
}

impl<P: Pair> Default for ExplicitRk<P> {
    fn default() -> Self {
        ExplicitRk {
            workspace: Workspace::default(),
            state: StepState::default(),
            controller: StepController::new(P::GAINS),
            is_dense_ready: false,
            pair: std::marker::PhantomData,
        }
    }
}

impl<P: Pair> ExplicitRk<P> {
    /// Make the end of the last accepted step the start of the next.
    fn advance(&mut self) {
        if self.state.has_step {
            self.workspace.stages.swap(0, P::N_STAGES);
            std::mem::swap(&mut self.workspace.y, &mut self.workspace.y_new);
            self.state.has_step = false;
        }
    }

    /// A failed attempt: in fixed-step mode it ends the integration, otherwise the step
    /// shrinks, so a failure inside it is either avoided or pinned down to within rounding of
    /// its time. `t` is the attempt's start.
    fn reject_bad(&mut self, bad: BadStep, t: f64, h: f64) -> Result<f64, SolveError> {
        if self.state.is_fixed() {
            return Err(bad.into_error(t, &self.workspace.y, &self.workspace.y_stage));
        }
        self.state.reject(Some(bad));
        Ok(self.controller.reject_bad(h))
    }

    /// One attempt: its scaled error norm (0 for fixed steps), or why it failed.
    fn try_step(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        attempt: &Attempt,
    ) -> Result<f64, BadStep> {
        let ws = &mut self.workspace;
        let counts = &mut self.state.counts;
        take_step::<P>(ws, system, (t, attempt.h, attempt.t_end), counts).map_err(BadStep::Rhs)?;
        if error_uses_new_point::<P>() {
            evaluate_new_point::<P>(ws, system, attempt.t_end, counts)?;
            error_estimate::<P>(ws, attempt.h);
        }
        let settings = &self.state.settings;
        let error_norm = if self.state.settings.is_fixed {
            0.0
        } else {
            scaled_rms_norm(
                &ws.error_estimate,
                &ws.y,
                &ws.y_new,
                &settings.atol,
                settings.rtol,
            )
        };
        if error_norm.is_finite() && ws.y_new.iter().all(|value| value.is_finite()) {
            Ok(error_norm)
        } else {
            Err(BadStep::NonFinite)
        }
    }
}

impl<P: Pair> Solver for ExplicitRk<P> {
    fn name(&self) -> &'static str {
        P::NAME
    }

    fn reset(&mut self, config: &Config, n: usize) -> Result<(), SolveError> {
        self.state.reset(config, n)?;
        self.workspace.resize(n, P::NODES.len());
        Ok(())
    }

    fn start(&mut self, system: &mut dyn OdeSystem, t: f64, y: &[f64]) -> Result<(), SolveError> {
        let ws = &mut self.workspace;
        ws.y.copy_from_slice(y);
        self.is_dense_ready = false;
        self.controller = StepController::new(P::GAINS);
        let [f0, f_trial, ..] = ws.stages.as_mut_slice() else {
            unreachable!("every pair has more than two stages");
        };
        self.state
            .start(system, (t, &ws.y, f0), P::ORDER, (&mut ws.y_stage, f_trial))
    }

    fn step(&mut self, system: &mut dyn OdeSystem, t_limit: f64) -> Result<(), SolveError> {
        debug_assert!(
            t_limit > self.state.t,
            "step to {t_limit} from {}",
            self.state.t
        );
        self.advance();
        let t = self.state.t;
        let is_fixed = self.state.is_fixed();
        let mut h = self.state.h;
        loop {
            let ws = &self.workspace;
            let attempt = self.state.attempt(h, t_limit, (&ws.y, &ws.y_stage))?;
            h = attempt.h;
            let error_norm = match self.try_step(system, t, &attempt) {
                Ok(error_norm) => error_norm,
                Err(bad) => {
                    h = self.reject_bad(bad, t, h)?;
                    continue;
                }
            };
            if error_norm > 1.0 {
                self.state.reject(None);
                h = self.controller.reject(h, error_norm);
                continue;
            }
            if !error_uses_new_point::<P>() {
                let counts = &mut self.state.counts;
                let new_point =
                    evaluate_new_point::<P>(&mut self.workspace, system, attempt.t_end, counts);
                if let Err(bad) = new_point {
                    h = self.reject_bad(bad, t, h)?;
                    continue;
                }
            }

            self.is_dense_ready = false;
            let proposal = if is_fixed {
                h
            } else {
                self.controller
                    .accept(h, error_norm, self.state.settings.h_max)
            };
            self.state.accept(&attempt, proposal);
            return Ok(());
        }
    }

    fn t_prev(&self) -> f64 {
        self.state.t_prev
    }

    fn t(&self) -> f64 {
        self.state.t
    }

    fn y(&self) -> &[f64] {
        if self.state.has_step {
            &self.workspace.y_new
        } else {
            &self.workspace.y
        }
    }

    fn interpolate(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        out: &mut [f64],
    ) -> Result<bool, SolveError> {
        if !self.state.has_step || t == self.state.t {
            out.copy_from_slice(self.y());
            return Ok(true);
        }
        let (t_prev, h_step) = (self.state.t_prev, self.state.h_step);
        if !self.is_dense_ready {
            let counts = &mut self.state.counts;
            if let Err(bad) =
                evaluate_dense_stages::<P>(&mut self.workspace, system, (t_prev, h_step), counts)
            {
                // The extra stages failed: the step is withdrawn as if it had been rejected,
                // so the retry is shorter.
                self.state.withdraw();
                self.state.h = self.reject_bad(bad, t_prev, h_step)?;
                return Ok(false);
            }
            self.is_dense_ready = true;
        }
        let theta = (t - t_prev) / h_step;
        let ws = &mut self.workspace;
        P::dense_weights(theta, &mut ws.dense_weights);
        combine(&ws.y, h_step, &ws.dense_weights, &ws.stages, out);
        keep_finite(theta, (&ws.y, &ws.y_new), out);
        Ok(true)
    }

    fn counts(&self) -> StepCounts {
        self.state.counts
    }
}

#[derive(Default)]
struct Workspace {
    /// Stage derivatives: the method's, the new point's, the dense output's.
    stages: Vec<Vec<f64>>,
    /// Solution at the start of the current step.
    y: Vec<f64>,
    /// Propagated solution at the end of the current step.
    y_new: Vec<f64>,
    /// Argument of the stage being evaluated (kept on failure for the report).
    y_stage: Vec<f64>,
    /// `h Σ e_i k_i`, the local error estimate.
    error_estimate: Vec<f64>,
    /// `b_i(θ)` of the last interpolation, one per stage.
    dense_weights: Vec<f64>,
}

impl Workspace {
    fn resize(&mut self, n: usize, n_stages: usize) {
        self.stages.resize_with(n_stages, Vec::new);
        let buffers = self.stages.iter_mut().chain([
            &mut self.y,
            &mut self.y_new,
            &mut self.y_stage,
            &mut self.error_estimate,
        ]);
        for buffer in buffers {
            buffer.clear();
            buffer.resize(n, 0.0);
        }
        self.dense_weights.clear();
        self.dense_weights.resize(n_stages, 0.0);
    }
}

/// `out = y + h Σ_j weights[j] k_j` over the stages with a weight. The sum is formed before
/// adding `y`, so large cancelling coefficients round against the increment, not against `y`.
fn combine(y: &[f64], h: f64, weights: &[f64], stages: &[Vec<f64>], out: &mut [f64]) {
    out.fill(0.0);
    for (weight, stage) in weights.iter().zip(stages) {
        if *weight == 0.0 {
            continue;
        }
        for (value, derivative) in out.iter_mut().zip(stage) {
            *value += weight * derivative;
        }
    }
    for (value, start) in out.iter_mut().zip(y) {
        *value = start + h * *value;
    }
}

/// Stages `1..N_STAGES` from `(t, ws.y)` with `ws.stages[0] = F(t, y)`, then `ws.y_new` and,
/// unless it needs the new point, the error estimate.
fn take_step<P: Pair>(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    (t, h, t_end): (f64, f64, f64),
    counts: &mut StepCounts,
) -> Result<(), RhsError> {
    for stage_idx in 1..P::N_STAGES {
        let (done, rest) = ws.stages.split_at_mut(stage_idx);
        combine(&ws.y, h, P::COUPLING[stage_idx], done, &mut ws.y_stage);
        counts.n_rhs_evals += 1;
        let node = P::NODES[stage_idx];
        // A node of exactly 1 is evaluated where the step ends.
        let t_stage = if node == 1.0 { t_end } else { t + node * h };
        system.rhs(t_stage, &ws.y_stage, &mut rest[0])?;
    }
    combine(&ws.y, h, P::WEIGHTS, &ws.stages, &mut ws.y_new);
    if !error_uses_new_point::<P>() {
        error_estimate::<P>(ws, h);
    }
    Ok(())
}

/// `ws.error_estimate = h Σ e_i k_i`.
fn error_estimate<P: Pair>(ws: &mut Workspace, h: f64) {
    let estimate = &mut ws.error_estimate;
    estimate.fill(0.0);
    for (weight, stage) in P::ERROR_WEIGHTS.iter().zip(&ws.stages) {
        for (value, derivative) in estimate.iter_mut().zip(stage) {
            *value += weight * derivative;
        }
    }
    for value in estimate.iter_mut() {
        *value *= h;
    }
}

/// `ws.stages[N_STAGES] = F(t_new, y_new)`.
fn evaluate_new_point<P: Pair>(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    t_new: f64,
    counts: &mut StepCounts,
) -> Result<(), BadStep> {
    counts.n_rhs_evals += 1;
    let derivative = &mut ws.stages[P::N_STAGES];
    if let Err(error) = system.rhs(t_new, &ws.y_new, derivative) {
        ws.y_stage.copy_from_slice(&ws.y_new);
        return Err(BadStep::Rhs(error));
    }
    if !derivative.iter().all(|value| value.is_finite()) {
        return Err(BadStep::NonFinite);
    }
    Ok(())
}

/// The dense output's extra stages (after the new point) for the step `(t, h)` just accepted.
fn evaluate_dense_stages<P: Pair>(
    ws: &mut Workspace,
    system: &mut dyn OdeSystem,
    (t, h): (f64, f64),
    counts: &mut StepCounts,
) -> Result<(), BadStep> {
    for stage_idx in P::N_STAGES + 1..P::NODES.len() {
        let (done, rest) = ws.stages.split_at_mut(stage_idx);
        combine(&ws.y, h, P::COUPLING[stage_idx], done, &mut ws.y_stage);
        counts.n_rhs_evals += 1;
        system
            .rhs(t + P::NODES[stage_idx] * h, &ws.y_stage, &mut rest[0])
            .map_err(BadStep::Rhs)?;
        if rest[0].iter().any(|value| !value.is_finite()) {
            return Err(BadStep::NonFinite);
        }
    }
    Ok(())
}

/// A public stepper type wrapping `ExplicitRk<$pair>`: `new`, `Default`, [`Solver`], and the
/// tableau as constants, so tests check the order conditions of the numbers the stepper runs.
macro_rules! explicit_pair {
    ($(#[$doc:meta])* $name:ident, $pair:ty) => {
        $(#[$doc])*
        #[derive(Default)]
        pub struct $name(super::explicit_rk::ExplicitRk<$pair>);

        impl $name {
            /// Nodes `c_i` of all stages (0-based; index `N_STAGES` is the new point, later
            /// ones the dense output's).
            pub const NODES: &'static [f64] = <$pair as super::explicit_rk::Pair>::NODES;
            /// Coupling rows `a_ij` of all stages (row `i` has `i` entries).
            pub const COUPLING: &'static [&'static [f64]] =
                <$pair as super::explicit_rk::Pair>::COUPLING;
            /// Weights `b_i` of the propagated solution.
            pub const WEIGHTS: &'static [f64] = <$pair as super::explicit_rk::Pair>::WEIGHTS;
            /// `b_i - b̂_i` of the error estimate.
            pub const ERROR_WEIGHTS: &'static [f64] =
                <$pair as super::explicit_rk::Pair>::ERROR_WEIGHTS;
            /// Stages of the method proper (the new point is the next).
            pub const N_STAGES: usize = <$pair as super::explicit_rk::Pair>::N_STAGES;

            pub fn new() -> Self {
                Self::default()
            }

            /// The continuous weights `b_i(θ)` of the dense output over all stages.
            pub fn dense_output_weights(theta: f64) -> Vec<f64> {
                let mut weights = vec![0.0; Self::NODES.len()];
                <$pair as super::explicit_rk::Pair>::dense_weights(theta, &mut weights);
                weights
            }
        }

        impl super::Solver for $name {
            fn name(&self) -> &'static str {
                self.0.name()
            }

            fn reset(
                &mut self,
                config: &super::Config,
                n: usize,
            ) -> Result<(), crate::error::SolveError> {
                self.0.reset(config, n)
            }

            fn start(
                &mut self,
                system: &mut dyn crate::system::OdeSystem,
                t: f64,
                y: &[f64],
            ) -> Result<(), crate::error::SolveError> {
                self.0.start(system, t, y)
            }

            fn step(
                &mut self,
                system: &mut dyn crate::system::OdeSystem,
                t_limit: f64,
            ) -> Result<(), crate::error::SolveError> {
                self.0.step(system, t_limit)
            }

            fn t_prev(&self) -> f64 {
                self.0.t_prev()
            }

            fn t(&self) -> f64 {
                self.0.t()
            }

            fn y(&self) -> &[f64] {
                self.0.y()
            }

            fn interpolate(
                &mut self,
                system: &mut dyn crate::system::OdeSystem,
                t: f64,
                out: &mut [f64],
            ) -> Result<bool, crate::error::SolveError> {
                self.0.interpolate(system, t, out)
            }

            fn counts(&self) -> super::StepCounts {
                self.0.counts()
            }
        }
    };
}

pub(crate) use explicit_pair;
