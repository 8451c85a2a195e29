//! First-order systems `y' = F(t, y)`, the form every solver integrates, and the adapter that
//! turns a mass-matrix [`Model`] into one.
//!
//! Solvers only see [`OdeSystem`], so hand-written test problems (Arenstorf, decay) and
//! compiled mechanical models share one code path; implicit solvers also ask it for the
//! Jacobian `∂F/∂y` (for a model: assembled from its exact derivatives, [`jacobian`]). The discrete side of a system (its
//! modes and events, [`crate::events`]) is part of the same trait, with defaults for systems
//! that have none.

mod jacobian;

use jacobian::{JacobianFailure, MechanicalJacobian};

use crate::error::{InputError, RhsError};
use crate::linalg::spectrum::{Spectrum, spectrum};
use crate::linalg::{
    NotPositiveDefinite, RELATIVE_PIVOT_THRESHOLD, cholesky_in_place, cholesky_solve_in_place,
};
use crate::model::hybrid::{DiscreteVar, EventSpec};
use crate::model::{Dims, Inputs, Model, Prepared};

/// A first-order ODE system `y' = F(t, y)` of fixed dimension [`OdeSystem::n`].
///
/// `rhs` takes `&mut self` so systems can own scratch buffers and counters; it must not
/// allocate, because solvers call it several times per step.
pub trait OdeSystem {
    /// Length of `y` and `dy`.
    fn n(&self) -> usize;

    /// Write `F(t, y)` into `dy`. Both slices have length [`OdeSystem::n`].
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError>;

    /// Whether [`OdeSystem::jacobian`] is implemented. Implicit solvers approximate the
    /// Jacobian by finite differences of [`OdeSystem::rhs`] when it is not.
    fn has_jacobian(&self) -> bool {
        false
    }

    /// Write the Jacobian `∂F/∂y` at `(t, y)` into `jac` (`n × n`, row-major: entry
    /// `(i, j)` = `∂F_i/∂y_j` at `i * n + j`). Must not allocate. Only called when
    /// [`OdeSystem::has_jacobian`] is true.
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        let _ = (t, y, jac);
        Ok(())
    }

    /// The parameter vector the system is evaluated with right now (for a model: the prepared
    /// parameters, which depend on the discrete values); observers compute outputs with it.
    /// Empty for systems without parameters.
    fn params(&self) -> &[f64] {
        &[]
    }

    /// The discrete variables (modes).
    fn discrete_vars(&self) -> &[DiscreteVar] {
        &[]
    }

    /// The current discrete values, one per [`OdeSystem::discrete_vars`] entry.
    fn discrete_values(&self) -> &[f64] {
        &[]
    }

    /// Set the discrete values (one per variable, each accepted by its variable), which
    /// changes the right-hand side from now on. Called by the event driver only.
    fn set_discrete_values(&mut self, values: &[f64]) {
        let _ = values;
    }

    /// The events of the system's time diagram, in declaration order.
    fn events(&self) -> &[EventSpec] {
        &[]
    }

    /// Number of zero-crossing functions.
    fn n_roots(&self) -> usize {
        0
    }

    /// Write the zero-crossing functions at `(t, y)` (length [`OdeSystem::n_roots`]).
    fn eval_roots(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let _ = (t, y, out);
    }

    /// Length of the vector of event values.
    fn n_event_values(&self) -> usize {
        0
    }

    /// Write the event values at `(t, y)` (length [`OdeSystem::n_event_values`]).
    fn eval_event_values(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let _ = (t, y, out);
    }
}

/// A [`Model`] with fixed parameters, seen as the first-order system
/// `[q, q̇, x]' = [q̇, M⁻¹ f, g]`.
///
/// A model that solves `M q̈ = f` itself ([`Model::has_solved_dynamics`]: compiled models
/// generate the factorization into their code) is asked for `q̈` directly, and its result is
/// used when its pivots pass the positive-definiteness test and it is finite. Otherwise, and
/// for models without that fast path, `M q̈ = f` is solved here by a Cholesky factorisation of
/// `M`, in a buffer allocated once; that path also produces the errors, so they name the
/// failing pivot or equation whichever path was tried first. Only the lower triangle of `M`
/// is read (`M` is symmetric by contract).
///
/// The system holds the model's discrete state: `inputs` are the user's parameters followed
/// by the current discrete values, and the model is evaluated with them prepared
/// ([`Model::prepare_into`]), again after every change of a discrete value.
pub struct MechanicalSystem<'m> {
    model: &'m dyn Model,
    /// The user's parameters followed by the current discrete values.
    inputs: Inputs,
    /// `inputs` prepared ([`Model::prepare_into`]).
    params: Prepared,
    dims: Dims,
    /// `[M (row-major), f, g]` as written by `eval_dynamics`; `M` is factored in place.
    dynamics: Vec<f64>,
    /// `[q̈, g, d, diag M]` from [`Model::eval_solved_dynamics`], when the model has it and
    /// it is enabled; empty otherwise.
    solved: Vec<f64>,
    /// Buffers for the Jacobian, when the model has one ([`Model::has_jacobian`]).
    jacobian: Option<MechanicalJacobian>,
    n_evals: u64,
}

impl<'m> MechanicalSystem<'m> {
    /// The model with the inputs `inputs` (its parameters and the discrete values to start
    /// from, usually [`Model::inputs`] or [`Model::default_inputs`]). Fails if they do not
    /// have the model's shape or a discrete value is not one its variable can hold.
    pub fn new(model: &'m dyn Model, inputs: &Inputs) -> Result<Self, InputError> {
        let dims = model.dims();
        if inputs.params().len() != dims.n_params {
            return Err(InputError::Length {
                what: "parameters",
                expected: dims.n_params,
                found: inputs.params().len(),
            });
        }
        let vars = model.discrete_vars();
        if inputs.discrete().len() != vars.len() {
            return Err(InputError::Length {
                what: "discrete values",
                expected: vars.len(),
                found: inputs.discrete().len(),
            });
        }
        if let Some((var, &value)) = vars
            .iter()
            .zip(inputs.discrete())
            .find(|(var, value)| !var.accepts(**value))
        {
            return Err(InputError::DiscreteValue {
                variable: var.name.clone(),
                value,
            });
        }
        let prepared = model.prepare(inputs);
        let names = model.positive_quantities();
        if !names.is_empty() {
            let mut values = vec![0.0; names.len()];
            model.eval_positive_quantities(&prepared, &mut values);
            if let Some((what, &value)) = names
                .iter()
                .zip(&values)
                .find(|(_, v)| !v.is_finite() || **v <= 0.0)
            {
                return Err(InputError::NotPositive {
                    what: what.clone(),
                    value,
                });
            }
        }
        Ok(MechanicalSystem {
            model,
            params: prepared,
            inputs: inputs.clone(),
            dims,
            dynamics: vec![0.0; dims.n_dynamics()],
            solved: if model.has_solved_dynamics() {
                vec![0.0; dims.n_solved()]
            } else {
                Vec::new()
            },
            jacobian: model.has_jacobian().then(|| MechanicalJacobian::new(dims)),
            n_evals: 0,
        })
    }

    /// Use the model's own solve of `M q̈ = f` when it has one (the default), or always
    /// factor `M` here — for comparing the two.
    pub fn set_solved_dynamics(&mut self, enabled: bool) {
        self.solved = if enabled && self.model.has_solved_dynamics() {
            vec![0.0; self.dims.n_solved()]
        } else {
            Vec::new()
        };
    }

    pub fn model(&self) -> &'m dyn Model {
        self.model
    }

    /// The prepared parameter vector the model is evaluated with (for the current discrete
    /// values).
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The current discrete values, in [`Model::discrete_vars`] order.
    pub fn discrete_values(&self) -> &[f64] {
        self.inputs.discrete()
    }

    /// The inputs the model is evaluated with now: the user's parameters and the current
    /// discrete values.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// Set the discrete values and prepare the parameters for them ([`Model::prepare_into`],
    /// in place). Values beyond the model's variables are ignored; missing ones keep their
    /// value. The caller checks them ([`crate::model::hybrid::DiscreteVar::accepts`]).
    pub fn set_discrete_values(&mut self, values: &[f64]) {
        for (slot, value) in self.inputs.discrete_mut().iter_mut().zip(values) {
            *slot = *value;
        }
        self.model.prepare_into(&self.inputs, &mut self.params);
    }

    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// The model's initial state for these parameters.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y0 = vec![0.0; self.dims.n_y()];
        self.model.initial_state(&self.params, &mut y0);
        y0
    }

    /// Number of [`OdeSystem::rhs`] calls so far, including failed ones.
    pub fn n_evals(&self) -> u64 {
        self.n_evals
    }
}

impl OdeSystem for MechanicalSystem<'_> {
    fn n(&self) -> usize {
        self.dims.n_y()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.n_evals += 1;
        let n_coords = self.dims.n_coords;
        let n_states = self.dims.n_states;
        debug_assert_eq!(y.len(), self.dims.n_y());
        debug_assert_eq!(dy.len(), self.dims.n_y());

        if !self.solved.is_empty() && self.try_solved(t, y, dy) {
            return Ok(());
        }
        self.model
            .eval_dynamics(t, y, &self.params, &mut self.dynamics);
        let (mass, forces_and_rates) = self.dynamics.split_at_mut(n_coords * n_coords);
        let (forces, rates) = forces_and_rates.split_at_mut(n_coords);

        // f and g are checked before the solve so a NaN is blamed on the equation that made it,
        // not smeared over every q̈ by the triangular solves.
        check_finite(t, forces, n_coords)?;
        check_finite(t, rates, 2 * n_coords)?;

        if let Err(failure) = cholesky_in_place(mass, n_coords) {
            return Err(self.singular_mass_error(t, y, failure));
        }
        cholesky_solve_in_place(mass, n_coords, forces);
        // A positive-definite but nearly singular M can still overflow q̈.
        check_finite(t, forces, n_coords)?;

        dy[..n_coords].copy_from_slice(&y[n_coords..2 * n_coords]);
        dy[n_coords..2 * n_coords].copy_from_slice(forces);
        dy[2 * n_coords..2 * n_coords + n_states].copy_from_slice(rates);
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        self.jacobian.is_some()
    }

    /// `∂F/∂y` from the model's exact derivatives (see [`jacobian`]); errors name the time
    /// and the failing equation, pivot or Jacobian entry.
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        let Some(buffers) = self.jacobian.as_mut() else {
            return Ok(());
        };
        match buffers.assemble(self.model, (t, y, &self.params), jac) {
            Ok(()) => Ok(()),
            Err(JacobianFailure::Rhs(error)) => Err(error),
            Err(JacobianFailure::SingularMass(failure)) => {
                Err(self.singular_mass_error(t, y, failure))
            }
        }
    }

    fn params(&self) -> &[f64] {
        &self.params
    }

    fn discrete_vars(&self) -> &[DiscreteVar] {
        self.model.discrete_vars()
    }

    fn discrete_values(&self) -> &[f64] {
        MechanicalSystem::discrete_values(self)
    }

    fn set_discrete_values(&mut self, values: &[f64]) {
        MechanicalSystem::set_discrete_values(self, values);
    }

    fn events(&self) -> &[EventSpec] {
        self.model.events()
    }

    fn n_roots(&self) -> usize {
        self.model.n_roots()
    }

    fn eval_roots(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.model.eval_roots(t, y, &self.params, out);
    }

    fn n_event_values(&self) -> usize {
        self.model.n_event_values()
    }

    fn eval_event_values(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.model.eval_event_values(t, y, &self.params, out);
    }
}

impl MechanicalSystem<'_> {
    /// The model's own solve: fills `dy` and returns true when every pivot passes and every
    /// derivative is finite. Otherwise the caller takes the general path, which repeats the
    /// work in a form that can say exactly what went wrong.
    #[inline]
    fn try_solved(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> bool {
        let n_coords = self.dims.n_coords;
        let n_states = self.dims.n_states;
        self.model
            .eval_solved_dynamics(t, y, &self.params, &mut self.solved);
        let (derivatives, checks) = self.solved.split_at(n_coords + n_states);
        let (pivots, diagonal) = checks.split_at(n_coords);
        // Same test as `cholesky_in_place`; `>` is false for NaN.
        let pivots_pass = pivots.iter().zip(diagonal).all(|(&pivot, &diagonal)| {
            pivot > RELATIVE_PIVOT_THRESHOLD * diagonal.abs() && pivot.is_finite()
        });
        if !pivots_pass || !derivatives.iter().all(|value| value.is_finite()) {
            return false;
        }
        dy[..n_coords].copy_from_slice(&y[n_coords..2 * n_coords]);
        dy[n_coords..].copy_from_slice(derivatives);
        true
    }

    /// The error for a failed factorization, with the eigen-analysis of `M` at `(t, y)`.
    /// `M` was overwritten by the factorization, so it is evaluated again: this is the
    /// failure path, where clarity is worth an evaluation.
    #[cold]
    fn singular_mass_error(&mut self, t: f64, y: &[f64], failure: NotPositiveDefinite) -> RhsError {
        let n_coords = self.dims.n_coords;
        self.model
            .eval_dynamics(t, y, &self.params, &mut self.dynamics);
        let analysis = spectrum(&self.dynamics[..n_coords * n_coords], n_coords);
        RhsError::SingularMass {
            time: t,
            pivot_index: failure.pivot_index,
            pivot: failure.pivot,
            threshold: failure.threshold,
            weakest: analysis
                .as_ref()
                .map(Spectrum::weakest_components)
                .unwrap_or_default(),
            condition_number: analysis
                .as_ref()
                .map_or(f64::NAN, Spectrum::condition_number),
        }
    }
}

/// `values` are the derivatives of `y[first_index..]`.
fn check_finite(t: f64, values: &[f64], first_index: usize) -> Result<(), RhsError> {
    match values.iter().position(|value| !value.is_finite()) {
        Some(offset) => Err(RhsError::NonFinite {
            time: t,
            index: first_index + offset,
            value: values[offset],
        }),
        None => Ok(()),
    }
}
