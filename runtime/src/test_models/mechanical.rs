//! Mass-matrix test models (`M q̈ = f`) with analytic solutions or known failure points.
//!
//! Parameters travel through the parameter vector, as in compiled models, so the tests also
//! exercise that plumbing.

use crate::model::{Dims, Inputs, Model};

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|name| (*name).to_string()).collect()
}

/// `m q̈ = -k q`. Parameters `[mass, stiffness, q0, v0]`; output `energy`.
pub struct HarmonicOscillator;

impl HarmonicOscillator {
    /// `[q, q̇]` at time `t` for parameters `params`.
    pub fn exact(params: &[f64; 4], t: f64) -> [f64; 2] {
        let [mass, stiffness, q0, v0] = *params;
        let omega = (stiffness / mass).sqrt();
        let (sin, cos) = (omega * t).sin_cos();
        [q0 * cos + v0 / omega * sin, -q0 * omega * sin + v0 * cos]
    }

    pub fn energy(params: &[f64], y: &[f64]) -> f64 {
        0.5 * params[0] * y[1] * y[1] + 0.5 * params[1] * y[0] * y[0]
    }
}

impl Model for HarmonicOscillator {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 1,
            n_states: 0,
            n_params: 4,
            n_outputs: 1,
            mass_depends_on_states: false,
        }
    }

    /// Unit mass and stiffness (ω = 1), from `q = 1` at rest.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&[1.0, 1.0, 1.0, 0.0])
    }

    fn y_names(&self) -> Vec<String> {
        names(&["q", "der(q)"])
    }

    fn output_names(&self) -> Vec<String> {
        names(&["energy"])
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        y0[0] = p[2];
        y0[1] = p[3];
    }

    fn eval_dynamics(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = p[0];
        out[1] = -p[1] * y[0];
    }

    fn eval_outputs(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = Self::energy(p, y);
    }
}

/// Two masses with a non-diagonal constant mass matrix `M = [[a, c], [c, a]]` and stiffness
/// `K = [[k1 + k2, -k2], [-k2, k1 + k2]]`, `M q̈ = -K q`, starting at rest.
///
/// `M` and `K` share the eigenvectors `(1, 1)` and `(1, -1)`, which gives the modal solution
/// in closed form. Parameters `[a, c, k1, k2, q1_0, q2_0]`; output `energy`.
pub struct CoupledOscillators;

impl CoupledOscillators {
    /// `[q1, q2, q̇1, q̇2]` at time `t`, by superposing the two modes.
    pub fn exact(params: &[f64; 6], t: f64) -> [f64; 4] {
        let [
            mass_diagonal,
            mass_coupling,
            k_ground,
            k_coupling,
            q1_0,
            q2_0,
        ] = *params;
        let omega_in_phase = (k_ground / (mass_diagonal + mass_coupling)).sqrt();
        let omega_anti_phase =
            ((k_ground + 2.0 * k_coupling) / (mass_diagonal - mass_coupling)).sqrt();
        let amplitude_in_phase = 0.5 * (q1_0 + q2_0);
        let amplitude_anti_phase = 0.5 * (q1_0 - q2_0);
        let (sin_in, cos_in) = (omega_in_phase * t).sin_cos();
        let (sin_anti, cos_anti) = (omega_anti_phase * t).sin_cos();
        let q_in = amplitude_in_phase * cos_in;
        let q_anti = amplitude_anti_phase * cos_anti;
        let v_in = -amplitude_in_phase * omega_in_phase * sin_in;
        let v_anti = -amplitude_anti_phase * omega_anti_phase * sin_anti;
        [q_in + q_anti, q_in - q_anti, v_in + v_anti, v_in - v_anti]
    }

    /// `½ q̇ᵀ M q̇ + ½ qᵀ K q`.
    pub fn energy(params: &[f64], y: &[f64]) -> f64 {
        let (a, c, k1, k2) = (params[0], params[1], params[2], params[3]);
        let (q1, q2, v1, v2) = (y[0], y[1], y[2], y[3]);
        let kinetic = 0.5 * (a * v1 * v1 + 2.0 * c * v1 * v2 + a * v2 * v2);
        let potential = 0.5 * ((k1 + k2) * (q1 * q1 + q2 * q2) - 2.0 * k2 * q1 * q2);
        kinetic + potential
    }
}

impl Model for CoupledOscillators {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 2,
            n_states: 0,
            n_params: 6,
            n_outputs: 1,
            mass_depends_on_states: false,
        }
    }

    /// `a = 2`, `c = 1`, `k1 = 3`, `k2 = 1`, from `q = (1, 0)`.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&[2.0, 1.0, 3.0, 1.0, 1.0, 0.0])
    }

    fn y_names(&self) -> Vec<String> {
        names(&["q1", "q2", "der(q1)", "der(q2)"])
    }

    fn output_names(&self) -> Vec<String> {
        names(&["energy"])
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        y0.copy_from_slice(&[p[4], p[5], 0.0, 0.0]);
    }

    fn eval_dynamics(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let (a, c, k1, k2) = (p[0], p[1], p[2], p[3]);
        out[..4].copy_from_slice(&[a, c, c, a]);
        out[4] = -((k1 + k2) * y[0] - k2 * y[1]);
        out[5] = -(-k2 * y[0] + (k1 + k2) * y[1]);
    }

    fn eval_outputs(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = Self::energy(p, y);
    }
}

/// Force-free motion with `M = [[2, 1], [1, 1/2 + (t_s - t)]]`, whose determinant
/// `2 (t_s - t)` vanishes at `t = t_s`: the Cholesky pivot of coordinate 1 is `t_s - t`.
/// Parameters `[t_s]`; one state `x' = 1` so the adapter's state path is covered too.
pub struct DegeneratingMass;

impl Model for DegeneratingMass {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 2,
            n_states: 1,
            n_params: 1,
            n_outputs: 0,
            mass_depends_on_states: false,
        }
    }

    /// Singular at `t_s = 1.5`.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&[1.5])
    }

    fn y_names(&self) -> Vec<String> {
        names(&["q1", "q2", "der(q1)", "der(q2)", "x"])
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn initial_state(&self, _p: &[f64], y0: &mut [f64]) {
        y0.copy_from_slice(&[0.0, 0.0, 1.0, -1.0, 0.0]);
    }

    fn eval_dynamics(&self, t: f64, _y: &[f64], p: &[f64], out: &mut [f64]) {
        let t_singular = p[0];
        out[..4].copy_from_slice(&[2.0, 1.0, 1.0, 0.5 + (t_singular - t)]);
        out[4] = 0.0;
        out[5] = 0.0;
        out[6] = 1.0;
    }

    fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

/// `q̈ = -q` until `t_nan`, after which the force is NaN (a model bug surfacing mid-run).
/// Parameters `[t_nan]`; starts at `q = 1`, `q̇ = 0`.
pub struct NanForceAfter;

impl Model for NanForceAfter {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 1,
            n_states: 0,
            n_params: 1,
            n_outputs: 0,
            mass_depends_on_states: false,
        }
    }

    /// NaN from `t_nan = 1.5`.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&[1.5])
    }

    fn y_names(&self) -> Vec<String> {
        names(&["q", "der(q)"])
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn initial_state(&self, _p: &[f64], y0: &mut [f64]) {
        y0.copy_from_slice(&[1.0, 0.0]);
    }

    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        out[1] = if t < p[0] { -y[0] } else { f64::NAN };
    }

    fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
}
