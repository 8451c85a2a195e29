//! A pendulum on a sprung, damped cart pushed by a first-order actuator: a mass matrix that
//! depends on the coordinates, velocity-dependent forces and a state, with the exact
//! derivatives [`Model::eval_jacobian`] asks for — the test bed of the mechanical Jacobian.

use crate::model::{Dims, Inputs, Model};

/// Cart position `x`, pendulum angle `θ` (from hanging straight down), actuator force `s`:
///
/// ```text
///   M(θ) = [[m_c + m, m l cos θ], [m l cos θ, m l²]]
///   f    = [m l sin θ θ̇² − k x − c ẋ + s,  −m g l sin θ − d θ̇]
///   s'   = (F0 sin t − s) / τ
/// ```
///
/// Parameters `[m_c, m, l, g, k, c, d, τ, F0, x0, θ0]`; starts at rest with `s = 0`. A stiff
/// spring or a fast actuator (small `τ`) makes it stiff.
pub struct CartPendulum;

impl CartPendulum {
    /// Moderate parameters: 2 kg cart, 0.5 kg bob on 0.8 m, spring 40 N/m, light damping,
    /// actuator lag `tau`, starting 0.1 m and 1 rad out.
    pub fn params(tau: f64) -> [f64; 11] {
        [2.0, 0.5, 0.8, 9.81, 40.0, 0.3, 0.05, tau, 5.0, 0.1, 1.0]
    }
}

impl Model for CartPendulum {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 2,
            n_states: 1,
            n_params: 11,
            n_outputs: 0,
            mass_depends_on_states: false,
        }
    }

    /// [`CartPendulum::params`] with an actuator lag of 0.1 s.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&CartPendulum::params(0.1))
    }

    fn y_names(&self) -> Vec<String> {
        ["x", "theta", "der(x)", "der(theta)", "s"]
            .iter()
            .map(|name| (*name).to_string())
            .collect()
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        y0.copy_from_slice(&[p[9], p[10], 0.0, 0.0, 0.0]);
    }

    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let terms = Terms::new(t, y, p);
        out[..4].copy_from_slice(&terms.mass);
        out[4..6].copy_from_slice(&terms.forces);
        out[6] = terms.rate;
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn eval_jacobian(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let [
            bob_mass,
            length,
            gravity,
            stiffness,
            cart_damping,
            pivot_damping,
            tau,
        ] = [p[1], p[2], p[3], p[4], p[5], p[6], p[7]];
        let terms = Terms::new(t, y, p);
        let (sin, cos) = y[1].sin_cos();
        let omega = y[3];
        let ml = bob_mass * length;
        out.fill(0.0);
        out[..4].copy_from_slice(&terms.mass);
        out[4..6].copy_from_slice(&terms.forces);
        out[6] = terms.rate;
        // ∂f/∂y, 2 × 5 row-major from index 7.
        let force_derivatives = &mut out[7..17];
        force_derivatives[..5].copy_from_slice(&[
            -stiffness,
            ml * cos * omega * omega,
            -cart_damping,
            2.0 * ml * sin * omega,
            1.0,
        ]);
        force_derivatives[5..].copy_from_slice(&[
            0.0,
            -ml * gravity * cos,
            0.0,
            -pivot_damping,
            0.0,
        ]);
        // ∂g/∂y, 1 × 5.
        out[17..22].copy_from_slice(&[0.0, 0.0, 0.0, 0.0, -1.0 / tau]);
        // ∂M/∂q, entry (i, j, k) at 22 + (i·2 + j)·2 + k: only M01 = M10 = m l cos θ moves,
        // with θ (k = 1).
        out[22 + 2 + 1] = -ml * sin;
        out[22 + 4 + 1] = -ml * sin;
    }

    fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

/// `M`, `f` and `g` at one point, shared by the dynamics and the Jacobian.
struct Terms {
    mass: [f64; 4],
    forces: [f64; 2],
    rate: f64,
}

impl Terms {
    fn new(t: f64, y: &[f64], p: &[f64]) -> Self {
        let [
            cart_mass,
            bob_mass,
            length,
            gravity,
            stiffness,
            cart_damping,
            pivot_damping,
            tau,
        ] = [p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]];
        let amplitude = p[8];
        let (x, theta, velocity, omega, actuator) = (y[0], y[1], y[2], y[3], y[4]);
        let (sin, cos) = theta.sin_cos();
        let ml = bob_mass * length;
        Terms {
            mass: [cart_mass + bob_mass, ml * cos, ml * cos, ml * length],
            forces: [
                ml * sin * omega * omega - stiffness * x - cart_damping * velocity + actuator,
                -ml * gravity * sin - pivot_damping * omega,
            ],
            rate: (amplitude * t.sin() - actuator) / tau,
        }
    }
}
