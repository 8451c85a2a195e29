//! The loader crane of `examples/crane.emtm`, derived and coded by hand: the independent second
//! derivation the compiled model is tested against, and the native baseline the JIT is
//! benchmarked against.
//!
//! Everything is worked in the *column frame*: the world frame turned by the slew angle about
//! the vertical, with its origin at the slew joint. Slewing is a rotation about the vertical, so
//! kinetic energy, gravity potential and cylinder lengths do not depend on the slew angle, and
//! the column-frame position of every point depends on the lift and fold angles only.
//!
//! - `M = Σ m Jvᵀ Jv + Jωᵀ I Jω` with geometric Jacobians (joint axis × lever arm) and body-frame
//!   angular-velocity Jacobians, written out for this chain's axes (z, then y, y).
//! - `c(q, q̇) + ∂Π/∂q` by the recursive Newton–Euler algorithm with `q̈ = 0` and the base
//!   accelerated upwards at `g` (which stands in for gravity), not by Christoffel symbols as the
//!   compiler does, so the two derivations share no algebra.
//! - Cylinder forces by virtual work, `F ∂L/∂q` with `∂L/∂q = (d/L)·(axis × (end − joint))`.
//!
//! - The pressure states follow position servos: the valve commands the holding pressure plus
//!   a gain times the stroke error against a target length that ramps over the first 3 s.
//!
//! Masses, force-element and servo constants come from the parameter vector in the compiled
//! model's order ([`PARAM_NAMES`]); geometry, inertia tensors, gravity, initial angles and the
//! ramp are the example's numbers, hard-coded. Evaluation allocates nothing.

#![allow(dead_code, reason = "the test and the benchmark use different parts")]

use emtm_runtime::model::{Dims, Inputs, Model};

/// The compiled crane's parameters, in its order. Indices below point into this.
pub const PARAM_NAMES: [&str; 16] = [
    "m_column",
    "m_boom",
    "m_jib",
    "m_cargo",
    "area_lift",
    "area_fold",
    "c_cyl",
    "tau_valve",
    "p_lift_hold",
    "p_fold_hold",
    "gain_lift",
    "gain_fold",
    "lift_stroke",
    "fold_stroke",
    "slew_torque",
    "c_slew",
];
/// The example's parameter values in SI, in [`PARAM_NAMES`] order.
pub const NOMINAL_PARAMS: [f64; 16] = [
    180.0, 120.0, 80.0, 250.0, 78.5e-4, 50.3e-4, 5e4, 0.05, 2.7e6, 8.3e6, 50e6, 200e6, 0.15, 0.10,
    600.0, 2000.0,
];
const M_COLUMN: usize = 0;
const M_BOOM: usize = 1;
const M_JIB: usize = 2;
const M_CARGO: usize = 3;
const AREA_LIFT: usize = 4;
const AREA_FOLD: usize = 5;
const C_CYL: usize = 6;
const TAU_VALVE: usize = 7;
const P_LIFT_HOLD: usize = 8;
const P_FOLD_HOLD: usize = 9;
const GAIN_LIFT: usize = 10;
const GAIN_FOLD: usize = 11;
const LIFT_STROKE: usize = 12;
const FOLD_STROKE: usize = 13;
const SLEW_TORQUE: usize = 14;
const C_SLEW: usize = 15;

pub const N_COORDS: usize = 3;
pub const N_STATES: usize = 2;
pub const N_Y: usize = 2 * N_COORDS + N_STATES;
pub const N_DYNAMICS: usize = N_COORDS * N_COORDS + N_COORDS + N_STATES;

type Vec3 = [f64; 3];
type Mat3 = [[f64; 3]; 3];

const GRAVITY: f64 = 9.81;
/// Height of the slew joint (the column frame's origin) above the world origin.
const SLEW_JOINT_HEIGHT: f64 = 0.5;
/// The slew motor's torque switches off at this time.
const SLEW_CUTOFF_TIME: f64 = 2.0;

const COLUMN_COM: Vec3 = [0.05, 0.0, 0.6];
const COLUMN_INERTIA: Mat3 = [[30.0, 0.5, 2.0], [0.5, 32.0, 0.3], [2.0, 0.3, 6.0]];
const LIFT_BASE: Vec3 = [0.35, 0.0, 0.3];
/// The lift joint in the column frame.
const LIFT_JOINT: Vec3 = [0.0, 0.0, 1.2];

const BOOM_COM: Vec3 = [1.25, 0.0, 0.05];
const BOOM_INERTIA: Mat3 = [[1.2, 0.0, 0.8], [0.0, 65.0, 0.0], [0.8, 0.0, 64.5]];
const LIFT_END: Vec3 = [0.8, 0.0, -0.15];
const FOLD_BASE: Vec3 = [1.4, 0.0, 0.25];
/// The fold joint in the boom frame.
const FOLD_JOINT: Vec3 = [2.5, 0.0, 0.0];

const JIB_COM: Vec3 = [1.0, 0.02, 0.0];
const JIB_INERTIA: Mat3 = [[0.6, 0.05, 0.1], [0.05, 27.0, 0.0], [0.1, 0.0, 27.0]];
const FOLD_END: Vec3 = [-0.3, 0.0, -0.25];
const JIB_TIP: Vec3 = [2.0, 0.0, 0.0];

const INITIAL_LIFT_DEG: f64 = -20.0;
const INITIAL_FOLD_DEG: f64 = 40.0;

/// The cylinder length targets ramp by their strokes over this time, from these lengths.
const STROKE_RAMP_TIME: f64 = 3.0;
const LIFT_TARGET_START: f64 = 1.1277;
const FOLD_TARGET_START: f64 = 0.7518;

/// The hand-written crane. Stateless: every call derives from `(t, y, p)` alone.
#[derive(Clone, Copy, Debug, Default)]
pub struct HandCrane;

/// The two halves of `f = applied − inverse_dynamics`, kept apart so a test can scale its
/// tolerance by the size of the terms rather than by their (possibly cancelling) difference.
#[derive(Clone, Copy, Debug)]
pub struct ForcingParts {
    /// Generalized forces of the cylinders and the slew drive.
    pub applied: Vec3,
    /// `c(q, q̇) + ∂Π/∂q`: the joint torques that would hold `q̈ = 0`.
    pub inverse_dynamics: Vec3,
}

/// Column-frame positions (relative to the slew joint) that depend on lift and fold.
struct Pose {
    lift_sin: f64,
    lift_cos: f64,
    /// Sine and cosine of lift + fold, the jib's pitch.
    jib_sin: f64,
    jib_cos: f64,
    fold_joint: Vec3,
    boom_com: Vec3,
    jib_com: Vec3,
    cargo: Vec3,
}

impl Pose {
    fn new(lift: f64, fold: f64) -> Pose {
        let (lift_sin, lift_cos) = lift.sin_cos();
        let (jib_sin, jib_cos) = (lift + fold).sin_cos();
        let fold_joint = add(LIFT_JOINT, rotate_y(lift_cos, lift_sin, FOLD_JOINT));
        Pose {
            lift_sin,
            lift_cos,
            jib_sin,
            jib_cos,
            fold_joint,
            boom_com: add(LIFT_JOINT, rotate_y(lift_cos, lift_sin, BOOM_COM)),
            jib_com: add(fold_joint, rotate_y(jib_cos, jib_sin, JIB_COM)),
            cargo: add(fold_joint, rotate_y(jib_cos, jib_sin, JIB_TIP)),
        }
    }

    fn on_boom(&self, local: Vec3) -> Vec3 {
        add(LIFT_JOINT, rotate_y(self.lift_cos, self.lift_sin, local))
    }

    fn on_jib(&self, local: Vec3) -> Vec3 {
        add(self.fold_joint, rotate_y(self.jib_cos, self.jib_sin, local))
    }
}

impl HandCrane {
    /// The mass matrix, row-major.
    pub fn mass_matrix(&self, y: &[f64], p: &[f64]) -> Mat3 {
        let pose = Pose::new(y[1], y[2]);
        mass_matrix(&pose, p)
    }

    /// Applied generalized forces and inverse dynamics at `(t, y)`.
    pub fn forcing_parts(&self, t: f64, y: &[f64], p: &[f64]) -> ForcingParts {
        let pose = Pose::new(y[1], y[2]);
        forcing_parts(&pose, &Cylinders::new(&pose), t, y, p)
    }

    /// Lengths of the lift and fold cylinders.
    pub fn cylinder_lengths(&self, y: &[f64]) -> [f64; 2] {
        let cylinders = Cylinders::new(&Pose::new(y[1], y[2]));
        [cylinders.lift_length, cylinders.fold_length]
    }

    /// Kinetic and potential energy (gravity, zero at world height 0).
    pub fn energy(&self, y: &[f64], p: &[f64]) -> (f64, f64) {
        let pose = Pose::new(y[1], y[2]);
        let mass = mass_matrix(&pose, p);
        let rates = [y[3], y[4], y[5]];
        let kinetic = 0.5 * dot(rates, mat_vec(&mass, rates));
        let height = |z: f64| SLEW_JOINT_HEIGHT + z;
        let potential = GRAVITY
            * (p[M_COLUMN] * height(COLUMN_COM[2])
                + p[M_BOOM] * height(pose.boom_com[2])
                + p[M_JIB] * height(pose.jib_com[2])
                + p[M_CARGO] * height(pose.cargo[2]));
        (kinetic, potential)
    }
}

impl Model for HandCrane {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: N_COORDS,
            n_states: N_STATES,
            n_params: PARAM_NAMES.len(),
            n_outputs: 5,
            mass_depends_on_states: false,
        }
    }

    fn default_inputs(&self) -> Inputs {
        self.inputs(&NOMINAL_PARAMS)
    }

    fn y_names(&self) -> Vec<String> {
        [
            "slew",
            "lift",
            "fold",
            "der(slew)",
            "der(lift)",
            "der(fold)",
        ]
        .iter()
        .chain(&["p_lift", "p_fold"])
        .map(|name| name.to_string())
        .collect()
    }

    fn output_names(&self) -> Vec<String> {
        [
            "reach",
            "tip_height",
            "slew_angle",
            "lift_force",
            "lift_length",
        ]
        .iter()
        .map(|name| name.to_string())
        .collect()
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        y0.copy_from_slice(&[
            0.0,
            INITIAL_LIFT_DEG.to_radians(),
            INITIAL_FOLD_DEG.to_radians(),
            0.0,
            0.0,
            0.0,
            p[P_LIFT_HOLD],
            p[P_FOLD_HOLD],
        ]);
    }

    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        debug_assert_eq!(out.len(), N_DYNAMICS);
        let pose = Pose::new(y[1], y[2]);
        let mass = mass_matrix(&pose, p);
        let cylinders = Cylinders::new(&pose);
        let parts = forcing_parts(&pose, &cylinders, t, y, p);
        for row_idx in 0..N_COORDS {
            out[row_idx * N_COORDS..(row_idx + 1) * N_COORDS].copy_from_slice(&mass[row_idx]);
            out[N_COORDS * N_COORDS + row_idx] =
                parts.applied[row_idx] - parts.inverse_dynamics[row_idx];
        }
        let ramp = (t / STROKE_RAMP_TIME).min(1.0);
        let lift_target = LIFT_TARGET_START + p[LIFT_STROKE] * ramp;
        let fold_target = FOLD_TARGET_START + p[FOLD_STROKE] * ramp;
        let lift_command = p[P_LIFT_HOLD] + p[GAIN_LIFT] * (lift_target - cylinders.lift_length);
        let fold_command = p[P_FOLD_HOLD] + p[GAIN_FOLD] * (fold_target - cylinders.fold_length);
        let rates = &mut out[N_COORDS * N_COORDS + N_COORDS..];
        rates[0] = (lift_command - y[6]) / p[TAU_VALVE];
        rates[1] = (fold_command - y[7]) / p[TAU_VALVE];
    }

    fn eval_outputs(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let pose = Pose::new(y[1], y[2]);
        let tip_height = SLEW_JOINT_HEIGHT + pose.cargo[2];
        // The slew turns the tip about the vertical through the world origin, which leaves its
        // distance from the origin unchanged.
        out[0] = (pose.cargo[0] * pose.cargo[0]
            + pose.cargo[1] * pose.cargo[1]
            + tip_height * tip_height)
            .sqrt();
        out[1] = tip_height;
        out[2] = y[0];
        out[3] = y[6] * p[AREA_LIFT];
        out[4] = Cylinders::new(&pose).lift_length;
    }
}

/// `Σ m Jvᵀ Jv + Jωᵀ I Jω` in the column frame.
///
/// The translational Jacobian of a column-frame point `r` has columns `ẑ × r` (slew),
/// `ŷ × (r − lift joint)` and `ŷ × (r − fold joint)`, that is `[−r_y, r_x, 0]` and
/// `[d_z, 0, −d_x]`; their dot products are written out below.
fn mass_matrix(pose: &Pose, p: &[f64]) -> Mat3 {
    let mut m = [[0.0; 3]; 3];

    // Column: only the slew moves it.
    let r = COLUMN_COM;
    m[0][0] += p[M_COLUMN] * (r[0] * r[0] + r[1] * r[1]) + COLUMN_INERTIA[2][2];

    // Boom, body-frame ω-Jacobian columns [−sin lift, 0, cos lift] and [0, 1, 0].
    let r = pose.boom_com;
    let d = sub(r, LIFT_JOINT);
    let mass = p[M_BOOM];
    m[0][0] += mass * (r[0] * r[0] + r[1] * r[1]);
    m[0][1] += -mass * r[1] * d[2];
    m[1][1] += mass * (d[0] * d[0] + d[2] * d[2]);
    let (s, c) = (pose.lift_sin, pose.lift_cos);
    let i = &BOOM_INERTIA;
    m[0][0] += s * s * i[0][0] - 2.0 * s * c * i[0][2] + c * c * i[2][2];
    m[0][1] += -s * i[0][1] + c * i[2][1];
    m[1][1] += i[1][1];

    // Jib and cargo, body-frame ω-Jacobian columns [−sin(lift+fold), 0, cos(lift+fold)],
    // [0, 1, 0], [0, 1, 0].
    for (r, mass) in [(pose.jib_com, p[M_JIB]), (pose.cargo, p[M_CARGO])] {
        let d2 = sub(r, LIFT_JOINT);
        let d3 = sub(r, pose.fold_joint);
        m[0][0] += mass * (r[0] * r[0] + r[1] * r[1]);
        m[0][1] += -mass * r[1] * d2[2];
        m[0][2] += -mass * r[1] * d3[2];
        m[1][1] += mass * (d2[0] * d2[0] + d2[2] * d2[2]);
        m[1][2] += mass * (d2[0] * d3[0] + d2[2] * d3[2]);
        m[2][2] += mass * (d3[0] * d3[0] + d3[2] * d3[2]);
    }
    let (s, c) = (pose.jib_sin, pose.jib_cos);
    let i = &JIB_INERTIA;
    let slew_yaw = s * s * i[0][0] - 2.0 * s * c * i[0][2] + c * c * i[2][2];
    let slew_pitch = -s * i[0][1] + c * i[2][1];
    m[0][0] += slew_yaw;
    m[0][1] += slew_pitch;
    m[0][2] += slew_pitch;
    m[1][1] += i[1][1];
    m[1][2] += i[1][1];
    m[2][2] += i[1][1];

    m[1][0] = m[0][1];
    m[2][0] = m[0][2];
    m[2][1] = m[1][2];
    m
}

fn forcing_parts(pose: &Pose, cylinders: &Cylinders, t: f64, y: &[f64], p: &[f64]) -> ForcingParts {
    let rates = [y[3], y[4], y[5]];
    ForcingParts {
        applied: applied_forces(cylinders, t, y, p),
        inverse_dynamics: inverse_dynamics(pose, rates, p),
    }
}

/// Lengths of the two cylinders and their derivatives in the coordinates.
///
/// Both cylinders ride on the slewing column, so slewing does not change their lengths; the
/// lift cylinder sits before the fold joint and the fold cylinder after the lift joint, so
/// each depends on one angle only. Those derivatives are zero exactly and are not computed.
struct Cylinders {
    lift_length: f64,
    /// ∂(lift length)/∂(lift angle).
    dl_dlift: f64,
    fold_length: f64,
    /// ∂(fold length)/∂(fold angle).
    dl_dfold: f64,
}

impl Cylinders {
    /// `∂L/∂q = (d/L)·∂d/∂q`, and `∂d/∂q` is `ŷ × (moving end − joint)`.
    fn new(pose: &Pose) -> Cylinders {
        let lift_end = pose.on_boom(LIFT_END);
        let d = sub(lift_end, LIFT_BASE);
        let lift_length = norm(d);
        let dl_dlift = dot(d, cross_y(sub(lift_end, LIFT_JOINT))) / lift_length;

        let fold_end = pose.on_jib(FOLD_END);
        let d = sub(fold_end, pose.on_boom(FOLD_BASE));
        let fold_length = norm(d);
        let dl_dfold = dot(d, cross_y(sub(fold_end, pose.fold_joint))) / fold_length;
        Cylinders {
            lift_length,
            dl_dlift,
            fold_length,
            dl_dfold,
        }
    }
}

/// Cylinders (`F ∂L/∂q`) and slew drive by virtual work.
fn applied_forces(cylinders: &Cylinders, t: f64, y: &[f64], p: &[f64]) -> Vec3 {
    let Cylinders {
        dl_dlift, dl_dfold, ..
    } = *cylinders;
    let lift_force = y[6] * p[AREA_LIFT] - p[C_CYL] * dl_dlift * y[4];
    let fold_force = y[7] * p[AREA_FOLD] - p[C_CYL] * dl_dfold * y[5];
    let motor = if t < SLEW_CUTOFF_TIME {
        p[SLEW_TORQUE]
    } else {
        0.0
    };
    [
        motor - p[C_SLEW] * y[3],
        lift_force * dl_dlift,
        fold_force * dl_dfold,
    ]
}

/// Recursive Newton–Euler with `q̈ = 0`: `c(q, q̇) + ∂Π/∂q`.
///
/// Vectors are inertial (world) quantities written in the column-frame basis of this instant.
/// The joint axes there are ẑ, ŷ, ŷ; the body rotations are identity, `R_y(lift)` and
/// `R_y(lift + fold)`. Every body turns at `ω = [0, pitch rate, slew rate]` and, with `q̈ = 0`,
/// accelerates angularly only about x (`α = ω_parent × ŷ q̇`), which the helpers exploit; joint
/// torques need only the moments' ŷ and ẑ parts.
fn inverse_dynamics(pose: &Pose, rates: Vec3, p: &[f64]) -> Vec3 {
    let [slew_rate, lift_rate, fold_rate] = rates;
    let jib_pitch_rate = lift_rate + fold_rate;

    // The column turns steadily about the vertical through the slew joint, with gravity along
    // that axis: its inertial forces have no moment about the axis, so it adds nothing here.
    // The lift joint lies on the same axis, so it only sees the upward base acceleration g
    // that replaces gravity.
    let lift_joint_accel = [0.0, 0.0, GRAVITY];

    // Outward pass.
    let boom_alpha_x = -slew_rate * lift_rate;
    let boom_arm = sub(pose.boom_com, LIFT_JOINT);
    let boom_com_accel = point_accel(
        lift_joint_accel,
        boom_alpha_x,
        lift_rate,
        slew_rate,
        boom_arm,
    );
    let fold_arm = sub(pose.fold_joint, LIFT_JOINT);
    let fold_joint_accel = point_accel(
        lift_joint_accel,
        boom_alpha_x,
        lift_rate,
        slew_rate,
        fold_arm,
    );
    let jib_alpha_x = -slew_rate * jib_pitch_rate;
    let jib_arm = sub(pose.jib_com, pose.fold_joint);
    let jib_com_accel = point_accel(
        fold_joint_accel,
        jib_alpha_x,
        jib_pitch_rate,
        slew_rate,
        jib_arm,
    );
    let cargo_arm = sub(pose.cargo, pose.fold_joint);
    let cargo_accel = point_accel(
        fold_joint_accel,
        jib_alpha_x,
        jib_pitch_rate,
        slew_rate,
        cargo_arm,
    );

    // Inertial forces, and moments about each centre of mass.
    let boom_force = scale(p[M_BOOM], boom_com_accel);
    let jib_force = scale(p[M_JIB], jib_com_accel);
    let cargo_force = scale(p[M_CARGO], cargo_accel);
    let boom_moment = euler_moment(
        &BOOM_INERTIA,
        pose.lift_cos,
        pose.lift_sin,
        lift_rate,
        slew_rate,
        boom_alpha_x,
    );
    let jib_moment = euler_moment(
        &JIB_INERTIA,
        pose.jib_cos,
        pose.jib_sin,
        jib_pitch_rate,
        slew_rate,
        jib_alpha_x,
    );

    // Inward pass: moments each joint transmits, about the joint.
    let fold_joint_moment = jib_moment
        .plus(moment_of(jib_arm, jib_force))
        .plus(moment_of(cargo_arm, cargo_force));
    let lift_joint_moment = boom_moment
        .plus(moment_of(boom_arm, boom_force))
        .plus(fold_joint_moment)
        .plus(moment_of(fold_arm, add(jib_force, cargo_force)));
    [
        lift_joint_moment.yaw,
        lift_joint_moment.pitch,
        fold_joint_moment.pitch,
    ]
}

/// The ŷ (pitch) and ẑ (yaw) components of a moment in the column basis.
#[derive(Clone, Copy)]
struct PitchYaw {
    pitch: f64,
    yaw: f64,
}

impl PitchYaw {
    fn plus(self, other: PitchYaw) -> PitchYaw {
        PitchYaw {
            pitch: self.pitch + other.pitch,
            yaw: self.yaw + other.yaw,
        }
    }
}

/// `arm × force`, pitch and yaw parts.
fn moment_of(arm: Vec3, force: Vec3) -> PitchYaw {
    PitchYaw {
        pitch: arm[2] * force[0] - arm[0] * force[2],
        yaw: arm[0] * force[1] - arm[1] * force[0],
    }
}

/// `I α + ω × I ω` of a body pitched by `R_y` (given by cosine and sine) and turning at
/// `ω = [0, pitch_rate, yaw_rate]`, `α = [alpha_x, 0, 0]`: evaluated in the body frame, where `I`
/// is constant, and turned back into the column basis.
fn euler_moment(
    inertia: &Mat3,
    cos: f64,
    sin: f64,
    pitch_rate: f64,
    yaw_rate: f64,
    alpha_x: f64,
) -> PitchYaw {
    let omega_body = [-sin * yaw_rate, pitch_rate, cos * yaw_rate];
    let alpha_body = [cos * alpha_x, 0.0, sin * alpha_x];
    let moment = add(
        mat_vec(inertia, alpha_body),
        cross(omega_body, mat_vec(inertia, omega_body)),
    );
    PitchYaw {
        pitch: moment[1],
        yaw: -sin * moment[0] + cos * moment[2],
    }
}

/// Acceleration of the point at `arm` from a reference point of the same body, for
/// `ω = [0, pitch_rate, yaw_rate]` and `α = [alpha_x, 0, 0]`:
/// `a_ref + α × r + ω (ω·r) − r |ω|²`.
fn point_accel(reference: Vec3, alpha_x: f64, pitch_rate: f64, yaw_rate: f64, arm: Vec3) -> Vec3 {
    let omega_dot_arm = pitch_rate * arm[1] + yaw_rate * arm[2];
    let omega_squared = pitch_rate * pitch_rate + yaw_rate * yaw_rate;
    [
        reference[0] - omega_squared * arm[0],
        reference[1] - alpha_x * arm[2] + pitch_rate * omega_dot_arm - omega_squared * arm[1],
        reference[2] + alpha_x * arm[1] + yaw_rate * omega_dot_arm - omega_squared * arm[2],
    ]
}

/// `R_y(angle) v` for `angle` given by its cosine and sine.
fn rotate_y(cos: f64, sin: f64, v: Vec3) -> Vec3 {
    [cos * v[0] + sin * v[2], v[1], -sin * v[0] + cos * v[2]]
}

/// `ŷ × v`.
fn cross_y(v: Vec3) -> Vec3 {
    [v[2], 0.0, -v[0]]
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(k: f64, a: Vec3) -> Vec3 {
    [k * a[0], k * a[1], k * a[2]]
}

fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}
