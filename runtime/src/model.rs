//! The one boundary between a compiled model and the solvers.
//!
//! A [`Model`] describes a system in the form the compiler derives:
//!
//! ```text
//!   y = [q (n_coords), q̇ (n_coords), x (n_states)]
//!   q' = q̇
//!   M(t, y) q̈ = f(t, y)          (M symmetric positive definite, n_coords × n_coords)
//!   x' = g(t, y)
//! ```
//!
//! The runtime never depends on the compiler; hand-written models (tests, benchmarks) implement
//! the same trait. Evaluation must not allocate: the solvers call it in their inner loop.
//!
//! Its parameters and discrete values reach the code as one vector ([`inputs`]): the user's
//! [`Inputs`], prepared once per parameter set into the [`Prepared`] vector every evaluation
//! method reads as `p`.
//!
//! A model may also have discrete variables and events ([`hybrid`]); every method has a
//! default for models without them.

pub mod hybrid;
pub mod inputs;

use hybrid::{DiscreteVar, EventSpec};
pub use inputs::{InputLayout, Inputs, Prepared};

/// Sizes of a model's vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    pub n_coords: usize,
    pub n_states: usize,
    pub n_params: usize,
    pub n_outputs: usize,
    /// Whether `M` depends on first-order states (a mass that grows or shrinks during the run,
    /// a soil prism or a filling bucket), so that [`Model::eval_jacobian`] also writes its
    /// derivatives by the states. Models whose `M` depends on the coordinates alone leave it
    /// false and keep the shorter layout.
    pub mass_depends_on_states: bool,
}

impl Dims {
    /// Length of the solver state `y`.
    pub fn n_y(&self) -> usize {
        2 * self.n_coords + self.n_states
    }

    /// Length of the buffer [`Model::eval_dynamics`] writes: M row-major, then f, then g.
    pub fn n_dynamics(&self) -> usize {
        self.n_coords * self.n_coords + self.n_coords + self.n_states
    }

    /// Length of the buffer [`Model::eval_solved_dynamics`] writes: q̈, g, the pivots d, and
    /// the diagonal of M.
    pub fn n_solved(&self) -> usize {
        3 * self.n_coords + self.n_states
    }

    /// Number of variables the last block of [`Model::eval_jacobian`] differentiates `M` by:
    /// the coordinates, followed by the states when `M` depends on them.
    pub fn n_mass_columns(&self) -> usize {
        if self.mass_depends_on_states {
            self.n_coords + self.n_states
        } else {
            self.n_coords
        }
    }

    /// Length of the buffer [`Model::eval_jacobian`] writes:
    /// `[M, f, g, ∂f/∂y, ∂g/∂y, ∂M/∂q]` (the last `∂M/∂(q, x)` when `M` depends on states).
    pub fn n_jacobian(&self) -> usize {
        let (n, s, y) = (self.n_coords, self.n_states, self.n_y());
        n * n + n + s + n * y + s * y + n * n * self.n_mass_columns()
    }
}

pub trait Model: Send + Sync {
    fn dims(&self) -> Dims;

    /// Names of the entries of `y`, for output headers and error messages
    /// (`q` names, then `der(q)` names, then state names).
    fn y_names(&self) -> Vec<String>;

    /// Names of the outputs, in [`Model::eval_outputs`] order.
    fn output_names(&self) -> Vec<String>;

    /// Where the parameters, the discrete values and the derived values sit in the vectors of
    /// [`Inputs`] and [`Prepared`]. Models that derive nothing keep the default.
    fn input_layout(&self) -> InputLayout {
        InputLayout {
            n_params: self.dims().n_params,
            n_discrete: self.discrete_vars().len(),
            n_derived: 0,
        }
    }

    /// The model's nominal parameters at the initial discrete values: what a run uses unless
    /// told otherwise.
    fn default_inputs(&self) -> Inputs;

    /// The parameters `params` at the initial discrete values.
    fn inputs(&self, params: &[f64]) -> Inputs {
        Inputs::new(params, self.discrete_vars().iter().map(|var| var.initial))
    }

    /// Write the prepared vector for `inputs` into `out`: the inputs followed by whatever the
    /// model computes from them alone. Called once per parameter set and again whenever an
    /// event changes a discrete value, so that work leaves the inner loop; `out` keeps its
    /// buffer, so re-preparing does not allocate.
    fn prepare_into(&self, inputs: &Inputs, out: &mut Prepared) {
        let _ = out.write(&self.input_layout(), inputs);
    }

    /// [`Model::prepare_into`] into a new vector.
    fn prepare(&self, inputs: &Inputs) -> Prepared {
        let mut prepared = Prepared::default();
        self.prepare_into(inputs, &mut prepared);
        prepared
    }

    /// The prepared vector of [`Model::default_inputs`].
    fn default_prepared(&self) -> Prepared {
        self.prepare(&self.default_inputs())
    }

    /// Write the initial state `y0` (length `n_y`) for the prepared vector `p` (see
    /// [`Prepared`]; the same `p` in every method below).
    fn initial_state(&self, p: &[f64], y0: &mut [f64]);

    /// Write `[M (row-major), f, g]` (length `n_dynamics`) at `(t, y)` for the prepared
    /// vector `p`.
    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]);

    /// Whether the model implements [`Model::eval_solved_dynamics`].
    fn has_solved_dynamics(&self) -> bool {
        false
    }

    /// The fast path of a model that solves `M q̈ = f` itself (a compiled model generates the
    /// factorization into its code): write `[q̈, g, d, diag M]` (length
    /// [`Dims::n_solved`]), where `d` are the pivots of `M = L D Lᵀ`. The caller trusts `q̈`
    /// only if every pivot passes the test of [`crate::linalg::cholesky_in_place`] against its
    /// diagonal entry and everything is finite; otherwise it evaluates
    /// [`Model::eval_dynamics`] and factors `M` itself, which also makes the error precise.
    /// Only called when [`Model::has_solved_dynamics`] is true.
    fn eval_solved_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, y, p, out);
    }

    /// Whether the model implements [`Model::eval_jacobian`]. Implicit solvers difference the
    /// right-hand side numerically when it does not.
    fn has_jacobian(&self) -> bool {
        false
    }

    /// The derivatives an implicit solver needs, exact (a compiled model derives them
    /// symbolically), at `(t, y)` for the prepared parameters `p`. Writes (length
    /// [`Dims::n_jacobian`]), each block row-major:
    ///
    /// ```text
    ///   M        n_coords × n_coords
    ///   f        n_coords
    ///   g        n_states
    ///   ∂f/∂y    n_coords × n_y
    ///   ∂g/∂y    n_states × n_y
    ///   ∂M/∂q    n_coords × n_coords × n_coords, entry (i, j, k) = ∂M_ij/∂q_k
    /// ```
    ///
    /// When [`Dims::mass_depends_on_states`] is set, the last block is `∂M/∂(q, x)` instead,
    /// `n_coords × n_coords × (n_coords + n_states)`: entry `(i, j, k)` is `∂M_ij/∂q_k` for
    /// `k < n_coords` and `∂M_ij/∂x_(k − n_coords)` after.
    ///
    /// From these the runtime forms the Jacobian of `[q̇, M⁻¹ f, g]`, where
    /// `∂q̈/∂y = M⁻¹ (∂f/∂y − (∂M/∂y) q̈)` carries the dependence of `M` on `q` (and `x`).
    /// Only called when [`Model::has_jacobian`] is true.
    fn eval_jacobian(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, y, p, out);
    }

    /// Write the outputs (length `n_outputs`) for the prepared vector `p`.
    fn eval_outputs(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]);

    /// The discrete variables, in the order their values follow the parameters in
    /// [`Inputs`].
    fn discrete_vars(&self) -> &[DiscreteVar] {
        &[]
    }

    /// The events of the time diagram, in declaration order (the order in which events that
    /// fire at the same instant are processed).
    fn events(&self) -> &[EventSpec] {
        &[]
    }

    /// Number of zero-crossing functions [`Model::eval_roots`] writes.
    fn n_roots(&self) -> usize {
        0
    }

    /// Write the zero-crossing functions (length [`Model::n_roots`]).
    fn eval_roots(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, y, p, out);
    }

    /// Quantities that must be positive for a parameter vector to make sense (the masses of
    /// bodies and point masses), by name; checked before every run, since drawn or `--set`
    /// parameters may violate them.
    fn positive_quantities(&self) -> &[String] {
        &[]
    }

    /// Write the values of [`Model::positive_quantities`] for the prepared parameters, at the
    /// initial state (a mass may depend on a first-order state).
    fn eval_positive_quantities(&self, p: &[f64], out: &mut [f64]) {
        let _ = (p, out);
    }

    /// Number of values [`Model::eval_monitors`] writes: the expressions a Monte-Carlo run
    /// reduces per sample (summaries, rainflow counts), apart from the outputs.
    fn n_monitors(&self) -> usize {
        0
    }

    /// Write the monitored values (length [`Model::n_monitors`]) for the prepared parameters.
    fn eval_monitors(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, y, p, out);
    }

    /// Length of the vector [`Model::eval_event_values`] writes.
    fn n_event_values(&self) -> usize {
        0
    }

    /// Write every slot the events refer to ([`hybrid::Trigger`], [`hybrid::Action`]) at
    /// `(t, y)`.
    fn eval_event_values(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let _ = (t, y, p, out);
    }
}
