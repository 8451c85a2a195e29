//! The exact derivatives an implicit solver needs, derived from the equations of motion.
//!
//! For `M(q) q̈ = f(t, y)` and `ẋ = g(t, y)` with `y = [q, q̇, x]`, a Newton iteration needs the
//! Jacobian of `[q̇, M⁻¹ f, g]`. Its only non-trivial parts are `∂f/∂y`, `∂g/∂y` and, because
//! `∂(M⁻¹ f)/∂y = M⁻¹ (∂f/∂y − (∂M/∂y) q̈)`, the derivatives of `M`. `M` depends on the
//! coordinates and parameters, and on the first-order states only where a mass does (a soil
//! prism, a filling bucket; inertia tensors are constant, and no mass depends on a rate). So
//! `∂M/∂q` is all of `∂M/∂y` for most models, and `∂M/∂(q, x)` is formed only for those whose
//! `M` reads a state ([`mass_depends_on_states`]), so that the others keep their layout and
//! cost. Differencing the right-hand side instead
//! costs `n_y` extra evaluations per Jacobian and loses half the digits; these expressions cost
//! one evaluation of a longer tape and are exact.
//!
//! Derivatives with respect to time are not formed (solvers do not need them), and parameters
//! and discrete values are constants here, as they are between events.
//!
//! One [`DiffCache`] serves every derivative, so a subexpression shared by several entries of
//! `f`, `g` or `M` is differentiated once per variable. `M` is symmetric and hash-consing makes
//! `M_ij` and `M_ji` one node: only the upper triangle is differentiated and simplified, and the
//! lower triangle of each `∂M/∂q_k` is the same ids. The derivatives are simplified together,
//! as the pipeline simplifies the dynamics, so that the terms they share stay shared.

use super::diff::{DiffCache, diff};
use super::expr::{Arena, ExprId, Node, Var};
use super::simplify::simplify_smallest;

/// The equations to differentiate, as the pipeline's `System` holds them.
#[derive(Clone, Copy, Debug)]
pub struct Dynamics<'a> {
    /// `n × n`, row-major, symmetric.
    pub mass_matrix: &'a [ExprId],
    /// `f`, length `n`.
    pub forcing: &'a [ExprId],
    /// `g`, the first-order states' right-hand sides.
    pub state_rates: &'a [ExprId],
}

impl Dynamics<'_> {
    pub fn n_coords(&self) -> usize {
        self.forcing.len()
    }

    pub fn n_states(&self) -> usize {
        self.state_rates.len()
    }

    /// Length of `y = [q, q̇, x]`.
    pub fn n_y(&self) -> usize {
        2 * self.n_coords() + self.n_states()
    }

    /// Number of variables `M` is differentiated by: the coordinates, then every state when
    /// `M` depends on one.
    pub fn n_mass_columns(&self, arena: &Arena) -> usize {
        if mass_depends_on_states(arena, self.mass_matrix) {
            self.n_coords() + self.n_states()
        } else {
            self.n_coords()
        }
    }

    /// The leaf `y_j` stands for.
    pub fn y_var(&self, j: usize) -> Var {
        let n = self.n_coords();
        let index = |k: usize| k as u32;
        if j < n {
            Var::Coord(index(j))
        } else if j < 2 * n {
            Var::Rate(index(j - n))
        } else {
            Var::State(index(j - 2 * n))
        }
    }
}

/// Whether an entry of the mass matrix depends on a first-order state (a mass does).
pub fn mass_depends_on_states(arena: &Arena, mass_matrix: &[ExprId]) -> bool {
    arena
        .reachable(mass_matrix)
        .into_iter()
        .any(|id| matches!(arena.node(id), Node::Var(Var::State(_))))
}

/// The derivative blocks, each row-major, in the order `Model::eval_jacobian` writes them after
/// `[M, f, g]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Jacobian {
    /// `∂f_i/∂y_j` at `i * n_y + j`.
    pub forcing: Vec<ExprId>,
    /// `∂g_i/∂y_j` at `i * n_y + j`.
    pub state_rates: Vec<ExprId>,
    /// `∂M_ij/∂z_k` at `(i * n + j) * mass_columns + k`, `z = [q, x]` cut to its first
    /// `mass_columns` entries (see [`Dynamics::n_mass_columns`]); entries `(i, j, k)` and
    /// `(j, i, k)` are one id.
    pub mass_matrix: Vec<ExprId>,
    /// `n`, or `n + n_states` when `M` depends on states.
    pub mass_columns: usize,
}

impl Jacobian {
    /// Every block in output order: `∂f/∂y`, `∂g/∂y`, `∂M/∂q` (or `∂M/∂(q, x)`).
    pub fn roots(&self) -> Vec<ExprId> {
        let mut roots = self.forcing.clone();
        roots.extend(&self.state_rates);
        roots.extend(&self.mass_matrix);
        roots
    }

    /// Number of expressions [`Jacobian::roots`] returns.
    pub fn len(&self) -> usize {
        self.forcing.len() + self.state_rates.len() + self.mass_matrix.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// `∂f/∂y`, `∂g/∂y` and `∂M/∂q` (`∂M/∂(q, x)` when `M` depends on states) of `dynamics`,
/// built in `arena` (which must hold the dynamics), then simplified together when `simplify`
/// is set.
pub fn derive_jacobian(arena: &mut Arena, dynamics: &Dynamics<'_>, simplify: bool) -> Jacobian {
    let n = dynamics.n_coords();
    let n_y = dynamics.n_y();
    let mass_columns = dynamics.n_mass_columns(arena);
    // Column k of ∂M: coordinate k, then state k − n (y index n + k, past the rates).
    let mass_var = |k: usize| {
        if k < n {
            dynamics.y_var(k)
        } else {
            dynamics.y_var(n + k)
        }
    };
    let mut cache = DiffCache::new();
    let mut forcing = vec![ExprId::default(); n * n_y];
    let mut state_rates = vec![ExprId::default(); dynamics.n_states() * n_y];
    for j in 0..n_y {
        let var = dynamics.y_var(j);
        for (i, &f) in dynamics.forcing.iter().enumerate() {
            forcing[i * n_y + j] = diff(arena, f, var, &mut cache);
        }
        for (i, &g) in dynamics.state_rates.iter().enumerate() {
            state_rates[i * n_y + j] = diff(arena, g, var, &mut cache);
        }
    }
    // Upper triangle only: (i, j, k) for i <= j, k fastest.
    let mut mass_upper = Vec::with_capacity(n * (n + 1) / 2 * mass_columns);
    for i in 0..n {
        for j in i..n {
            let m = dynamics.mass_matrix[i * n + j];
            for k in 0..mass_columns {
                mass_upper.push(diff(arena, m, mass_var(k), &mut cache));
            }
        }
    }

    if simplify {
        let mut roots = forcing;
        roots.extend(&state_rates);
        roots.extend(&mass_upper);
        let simplified = simplify_smallest(arena, &roots);
        let (f_part, rest) = simplified.split_at(n * n_y);
        let (g_part, m_part) = rest.split_at(state_rates.len());
        forcing = f_part.to_vec();
        state_rates = g_part.to_vec();
        mass_upper = m_part.to_vec();
    }

    let mut mass_matrix = vec![ExprId::default(); n * n * mass_columns];
    let mut upper = mass_upper.into_iter();
    for i in 0..n {
        for j in i..n {
            for k in 0..mass_columns {
                let d = upper
                    .next()
                    .expect("invariant: one derivative per upper-triangle entry and column");
                mass_matrix[(i * n + j) * mass_columns + k] = d;
                mass_matrix[(j * n + i) * mass_columns + k] = d;
            }
        }
    }
    Jacobian {
        forcing,
        state_rates,
        mass_matrix,
        mass_columns,
    }
}

#[cfg(test)]
mod tests {
    //! A pendulum on a cart, with a first-order state, against derivatives worked out by hand.
    //!
    //! Cart position `s = q0`, pendulum angle `θ = q1` from the downward vertical, cart mass
    //! `m_c`, bob mass `m` at length `l`, cart damping `c`, and a force state `x` that follows
    //! `u sin(θ)` with time constant `τ` and pushes the cart:
    //!
    //! ```text
    //!   M = [[m_c + m, m l cos θ], [m l cos θ, m l²]]
    //!   f = [m l θ̇² sin θ − c ṡ + x, −m g l sin θ]
    //!   g = [(u sin θ − x) / τ]
    //! ```

    use super::*;
    use crate::symbolic::eval::{Env, eval};
    use crate::symbolic::expr::Func1;

    const M_CART: u32 = 0;
    const M_BOB: u32 = 1;
    const LENGTH: u32 = 2;
    const GRAVITY: u32 = 3;
    const DAMPING: u32 = 4;
    const GAIN: u32 = 5;
    const TAU: u32 = 6;
    const PARAMS: [f64; 7] = [2.5, 0.7, 1.3, 9.81, 0.4, 3.0, 0.2];

    struct CartPendulum {
        arena: Arena,
        mass_matrix: Vec<ExprId>,
        forcing: Vec<ExprId>,
        state_rates: Vec<ExprId>,
    }

    fn cart_pendulum() -> CartPendulum {
        let mut a = Arena::new();
        let p = |a: &mut Arena, j: u32| a.var(Var::Param(j));
        let (m_c, m, l, g, c, u, tau) = (
            p(&mut a, M_CART),
            p(&mut a, M_BOB),
            p(&mut a, LENGTH),
            p(&mut a, GRAVITY),
            p(&mut a, DAMPING),
            p(&mut a, GAIN),
            p(&mut a, TAU),
        );
        let theta = a.var(Var::Coord(1));
        let s_dot = a.var(Var::Rate(0));
        let theta_dot = a.var(Var::Rate(1));
        let x = a.var(Var::State(0));
        let sin = a.func1(Func1::Sin, theta);
        let cos = a.func1(Func1::Cos, theta);
        let ml = a.mul(m, l);

        let m00 = a.add(m_c, m);
        let m01 = a.mul(ml, cos);
        let l2 = a.powi(l, 2);
        let m11 = a.mul(m, l2);

        let theta_dot2 = a.powi(theta_dot, 2);
        let centrifugal = a.mul(ml, theta_dot2);
        let centrifugal = a.mul(centrifugal, sin);
        let friction = a.mul(c, s_dot);
        let f0 = a.sub(centrifugal, friction);
        let f0 = a.add(f0, x);
        let mgl = a.mul(ml, g);
        let f1 = a.mul(mgl, sin);
        let f1 = a.neg(f1);

        let drive = a.mul(u, sin);
        let error = a.sub(drive, x);
        let g0 = a.div(error, tau);
        CartPendulum {
            arena: a,
            mass_matrix: vec![m00, m01, m01, m11],
            forcing: vec![f0, f1],
            state_rates: vec![g0],
        }
    }

    /// `y = [s, θ, ṡ, θ̇, x]`.
    const Y: [f64; 5] = [0.3, 0.8, -0.6, 1.7, 0.45];

    fn values(arena: &Arena, roots: &[ExprId]) -> Vec<f64> {
        let env = Env {
            time: 0.0,
            coords: &Y[0..2],
            rates: &Y[2..4],
            states: &Y[4..5],
            params: &PARAMS,
        };
        eval(arena, roots, &env)
    }

    /// The hand-derived blocks at [`Y`]: `(∂f/∂y, ∂g/∂y, ∂M/∂q)`.
    fn by_hand() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let [_, m, l, g, c, u, tau] = PARAMS;
        let [_, theta, _, theta_dot, _] = Y;
        let (sin, cos) = (theta.sin(), theta.cos());
        #[rustfmt::skip]
        let forcing = vec![
            // ∂f0/∂[s, θ, ṡ, θ̇, x]
            0.0, m * l * theta_dot * theta_dot * cos, -c, 2.0 * m * l * theta_dot * sin, 1.0,
            // ∂f1/∂[s, θ, ṡ, θ̇, x]
            0.0, -m * g * l * cos, 0.0, 0.0, 0.0,
        ];
        let state_rates = vec![0.0, u * cos / tau, 0.0, 0.0, -1.0 / tau];
        // (i, j, k) = ∂M_ij/∂q_k: only M01 = M10 = m l cos θ depends on θ.
        #[rustfmt::skip]
        let mass_matrix = vec![
            0.0, 0.0,   0.0, -m * l * sin,
            0.0, -m * l * sin,   0.0, 0.0,
        ];
        (forcing, state_rates, mass_matrix)
    }

    fn assert_close(what: &str, derived: &[f64], expected: &[f64]) {
        assert_eq!(derived.len(), expected.len(), "{what}: length");
        for (index, (d, e)) in derived.iter().zip(expected).enumerate() {
            // A few roundings of terms of order one: 1e-14 is far below any wrong term.
            assert!(
                (d - e).abs() <= 1e-14 * e.abs().max(1.0),
                "{what}[{index}]: derived {d}, by hand {e}"
            );
        }
    }

    fn check(simplify: bool) {
        let mut system = cart_pendulum();
        let dynamics = Dynamics {
            mass_matrix: &system.mass_matrix,
            forcing: &system.forcing,
            state_rates: &system.state_rates,
        };
        let jacobian = derive_jacobian(&mut system.arena, &dynamics, simplify);
        let (forcing, state_rates, mass_matrix) = by_hand();
        assert_close("∂f/∂y", &values(&system.arena, &jacobian.forcing), &forcing);
        assert_close(
            "∂g/∂y",
            &values(&system.arena, &jacobian.state_rates),
            &state_rates,
        );
        assert_close(
            "∂M/∂q",
            &values(&system.arena, &jacobian.mass_matrix),
            &mass_matrix,
        );
        assert_eq!(jacobian.len(), jacobian.roots().len());
    }

    #[test]
    fn cart_pendulum_derivatives_match_the_hand_derivation() {
        check(false);
        check(true);
    }

    #[test]
    fn symmetric_entries_of_the_mass_matrix_share_their_derivatives() {
        let mut system = cart_pendulum();
        let dynamics = Dynamics {
            mass_matrix: &system.mass_matrix,
            forcing: &system.forcing,
            state_rates: &system.state_rates,
        };
        let jacobian = derive_jacobian(&mut system.arena, &dynamics, true);
        let n = 2;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    assert_eq!(
                        jacobian.mass_matrix[(i * n + j) * n + k],
                        jacobian.mass_matrix[(j * n + i) * n + k]
                    );
                }
            }
        }
        // Constant entries have derivative zero as a node, not as an expression that
        // evaluates to zero: the tape spends nothing on them.
        let zero = system.arena.zero();
        assert_eq!(jacobian.mass_matrix[0], zero);
        assert_eq!(jacobian.forcing[0], zero);
    }

    #[test]
    fn a_mass_that_depends_on_a_state_is_differentiated_by_it() {
        // One coordinate, the mass a state: M = [m0 + x], f = [−c q̇ x], g = [k q̇²].
        let mut a = Arena::new();
        let m0 = a.var(Var::Param(0));
        let x = a.var(Var::State(0));
        let rate = a.var(Var::Rate(0));
        let mass = a.add(m0, x);
        let c = a.constant(0.3);
        let drag = a.mul(c, rate);
        let drag = a.mul(drag, x);
        let force = a.neg(drag);
        let k = a.constant(0.7);
        let rate2 = a.powi(rate, 2);
        let growth = a.mul(k, rate2);
        let (mass_matrix, forcing, state_rates) = (vec![mass], vec![force], vec![growth]);
        let dynamics = Dynamics {
            mass_matrix: &mass_matrix,
            forcing: &forcing,
            state_rates: &state_rates,
        };
        assert!(mass_depends_on_states(&a, &mass_matrix));
        assert_eq!(dynamics.n_mass_columns(&a), 2);
        let jacobian = derive_jacobian(&mut a, &dynamics, true);
        assert_eq!(jacobian.mass_columns, 2);
        // ∂M/∂[q, x] = [0, 1].
        assert_close(
            "∂M/∂(q, x)",
            &values(&a, &jacobian.mass_matrix),
            &[0.0, 1.0],
        );
        // The cart-pendulum's M reads no state: its layout stays n × n × n.
        let cart = cart_pendulum();
        assert!(!mass_depends_on_states(&cart.arena, &cart.mass_matrix));
    }

    #[test]
    fn a_model_without_coordinates_or_states_has_an_empty_jacobian() {
        let mut arena = Arena::new();
        let dynamics = Dynamics {
            mass_matrix: &[],
            forcing: &[],
            state_rates: &[],
        };
        let jacobian = derive_jacobian(&mut arena, &dynamics, true);
        assert!(jacobian.is_empty());
    }
}
