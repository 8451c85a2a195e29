//! The symbolically derived Jacobian of compiled models against finite differences of their
//! dynamics, on every example, the test models and the language reference's examples.
//!
//! `eval_jacobian` writes `[M, f, g, ∂f/∂y, ∂g/∂y, ∂M/∂q]` (the last `∂M/∂(q, x)` when a mass
//! depends on a state). The first three blocks are the
//! dynamics tape's own expressions and must equal `eval_dynamics` bit for bit. Each derivative
//! is compared with a Richardson-extrapolated central difference of `eval_dynamics` (error
//! `O(h⁴)`), to a relative error of 1e-6 above a floor of 1e-8 of the row's scale (rounding
//! noise of the differences). No one step suits every model: rounding noise grows like 1/h
//! where large terms cancel (flow balances of hydraulic nodes), truncation like h⁴ where a
//! smoothing scale is small (friction smoothed over 1 mm/s), so the derivative must match the
//! differences of either of two steps, 1e-4 and 1e-5 of `max(|y_j|, 1)`; a wrong derivative
//! matches neither. Where the stencil straddles a kink (`min`, `max`, `abs`, a branch of `if`,
//! a break point of a table) the central difference averages two slopes and the exact
//! derivative is that of one side: there it must match the forward or the backward one-sided
//! difference instead, each extrapolated to `O(h²)`. In smooth places the three agree, so the
//! fallback cannot hide a wrong derivative; only the entries that need it use it.

use crate::common;

use common::{Rng, compile_source, example, systems};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::pipeline::System;
use emtm_runtime::model::Model;

/// Relative tolerance of a derivative against the finite differences.
const RELATIVE: f64 = 1e-6;
/// Absolute floor of the comparison, relative to the row's scale (largest of `|F_i|` and
/// `|∂F_i/∂y_j| max(|y_j|, 1)` over the row): differences of order eps / h times the row's
/// terms are rounding noise, and entries that small do not steer a Newton iteration.
const FLOOR: f64 = 1e-8;
/// Finite-difference steps, relative to `max(|y_j|, 1)`.
const STEPS: [f64; 2] = [1e-4, 1e-5];

fn with_jacobian(system: &System, backend: Backend) -> CompiledModel {
    CompiledModel::build_with(system, backend, BuildOptions { jacobian: true })
        .expect("code generation with the Jacobian")
}

/// The compiled system of `source`, or `None` when it does not compile (reference blocks that
/// show an error).
fn try_system(name: &str, source: &str) -> Option<System> {
    compile_source(name, source, None, None).system
}

/// Offsets of the blocks of the Jacobian output.
struct Layout {
    n: usize,
    s: usize,
    n_y: usize,
    /// Variables `M` is differentiated by: the coordinates, then the states if `M` reads one.
    mass_columns: usize,
}

impl Layout {
    fn of(model: &dyn Model) -> Layout {
        let dims = model.dims();
        Layout {
            n: dims.n_coords,
            s: dims.n_states,
            n_y: dims.n_y(),
            mass_columns: dims.n_mass_columns(),
        }
    }

    /// The `y` index of column `k` of `∂M`: a coordinate, or a state past the rates.
    fn mass_column_y(&self, k: usize) -> usize {
        if k < self.n { k } else { self.n + k }
    }

    fn n_dynamics(&self) -> usize {
        self.n * self.n + self.n + self.s
    }

    /// Start of `∂f/∂y`.
    fn forcing(&self) -> usize {
        self.n_dynamics()
    }

    /// Start of `∂g/∂y`.
    fn state_rates(&self) -> usize {
        self.forcing() + self.n * self.n_y
    }

    /// Start of `∂M/∂q` (or `∂M/∂(q, x)`).
    fn mass_matrix(&self) -> usize {
        self.state_rates() + self.s * self.n_y
    }
}

/// What one model's check found, for the summary assertions.
#[derive(Default)]
struct Tally {
    /// Derivative entries compared.
    compared: usize,
    /// Entries that matched a one-sided difference only (a kink in the stencil).
    one_sided: usize,
}

/// `[M, f, g]` at `y`.
fn dynamics(model: &dyn Model, t: f64, y: &[f64], p: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; model.dims().n_dynamics()];
    model.eval_dynamics(t, y, p, &mut out);
    out
}

/// The finite-difference estimates of every `∂F/∂y_j`, `F = [M, f, g]` flattened: central
/// (Richardson of steps h and h/2), forward and backward (each Richardson of h and h/2).
struct Differences {
    central: Vec<f64>,
    forward: Vec<f64>,
    backward: Vec<f64>,
}

fn differences(
    model: &dyn Model,
    t: f64,
    y: &[f64],
    p: &[f64],
    j: usize,
    step: f64,
) -> Differences {
    let h = step * y[j].abs().max(1.0);
    let at = |offset: f64| {
        let mut shifted = y.to_vec();
        shifted[j] += offset;
        dynamics(model, t, &shifted, p)
    };
    let (centre, plus, minus, plus_half, minus_half) =
        (at(0.0), at(h), at(-h), at(h / 2.0), at(-h / 2.0));
    let n = centre.len();
    let mut result = Differences {
        central: vec![0.0; n],
        forward: vec![0.0; n],
        backward: vec![0.0; n],
    };
    for i in 0..n {
        let central_h = (plus[i] - minus[i]) / (2.0 * h);
        let central_half = (plus_half[i] - minus_half[i]) / h;
        result.central[i] = (4.0 * central_half - central_h) / 3.0;
        let forward_h = (plus[i] - centre[i]) / h;
        let forward_half = (plus_half[i] - centre[i]) / (h / 2.0);
        result.forward[i] = 2.0 * forward_half - forward_h;
        let backward_h = (centre[i] - minus[i]) / h;
        let backward_half = (centre[i] - minus_half[i]) / (h / 2.0);
        result.backward[i] = 2.0 * backward_half - backward_h;
    }
    result
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

/// Check `model`'s Jacobian at `(t, y)` against differences of its dynamics.
fn check_at(name: &str, model: &dyn Model, t: f64, y: &[f64], p: &[f64], tally: &mut Tally) {
    let layout = Layout::of(model);
    let (n, n_y, columns_of_m) = (layout.n, layout.n_y, layout.mass_columns);
    let mut jacobian = vec![f64::NAN; model.dims().n_jacobian()];
    assert_eq!(
        layout.mass_matrix() + n * n * columns_of_m,
        jacobian.len(),
        "the documented layout"
    );
    model.eval_jacobian(t, y, p, &mut jacobian);
    let base = dynamics(model, t, y, p);
    assert!(
        same_bits(&jacobian[..layout.n_dynamics()], &base),
        "{name}: [M, f, g] of the Jacobian differ from the dynamics at t = {t}, y = {y:?}"
    );

    // Per derivative: (row of F = [M, f, g] it differentiates, y index, its place in the
    // Jacobian output). M is differentiated by the coordinates, and by the states when a mass
    // depends on them; by the other entries of y it must not change at all.
    let mut entries: Vec<(usize, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in 0..n_y {
            entries.push((n * n + i, j, layout.forcing() + i * n_y + j));
        }
    }
    for i in 0..layout.s {
        for j in 0..n_y {
            entries.push((n * n + n + i, j, layout.state_rates() + i * n_y + j));
        }
    }
    for ij in 0..n * n {
        for k in 0..columns_of_m {
            let slot = layout.mass_matrix() + ij * columns_of_m + k;
            entries.push((ij, layout.mass_column_y(k), slot));
        }
    }
    // columns[s][j]: the differences in y_j with step STEPS[s].
    let columns: Vec<Vec<Differences>> = STEPS
        .iter()
        .map(|&step| {
            (0..n_y)
                .map(|j| differences(model, t, y, p, j, step))
                .collect()
        })
        .collect();
    let moves_mass = |j: usize| (0..columns_of_m).any(|k| layout.mass_column_y(k) == j);
    for j in (n..n_y).filter(|&j| !moves_mass(j)) {
        let mut shifted = y.to_vec();
        shifted[j] += STEPS[0] * y[j].abs().max(1.0);
        let moved = dynamics(model, t, &shifted, p);
        assert!(
            same_bits(&moved[..n * n], &base[..n * n]),
            "{name}: M depends on y[{j}], which it is not differentiated by"
        );
    }

    // The scale of each row of F: its value and its largest scaled sensitivity.
    let scale: Vec<f64> = (0..base.len())
        .map(|row| {
            (0..n_y).fold(base[row].abs(), |m, j| {
                m.max(columns[0][j].central[row].abs() * y[j].abs().max(1.0))
            })
        })
        .collect();
    for (row, j, slot) in entries {
        let exact = jacobian[slot];
        let estimates = || columns.iter().map(|by_column| &by_column[j]);
        let central: Vec<f64> = estimates().map(|d| d.central[row]).collect();
        assert!(
            central.iter().all(|c| c.is_finite()) && exact.is_finite(),
            "{name}: non-finite entry {slot} (∂F[{row}]/∂y[{j}]): exact {exact}, differences \
             {central:?}, at t = {t}, y = {y:?}"
        );
        let floor = FLOOR * scale[row] / y[j].abs().max(1.0);
        let tolerance = |reference: f64| RELATIVE * reference.abs() + floor;
        let matches = |reference: f64| (exact - reference).abs() <= tolerance(reference);
        tally.compared += 1;
        if central.iter().any(|&c| matches(c)) {
            continue;
        }
        // A kink in the stencil shows as one-sided slopes that disagree.
        let one_sided = estimates().any(|d| {
            let (forward, backward) = (d.forward[row], d.backward[row]);
            let kink = (forward - backward).abs() > 1e3 * tolerance(d.central[row]);
            kink && (matches(forward) || matches(backward))
        });
        assert!(
            one_sided,
            "{name}: ∂F[{row}]/∂y[{j}] (output {slot}) = {exact:e}, central differences \
             {central:?}, forward {:?}, backward {:?} (floor {floor:e}), at t = {t}, \
             y = {y:?}",
            estimates().map(|d| d.forward[row]).collect::<Vec<_>>(),
            estimates().map(|d| d.backward[row]).collect::<Vec<_>>(),
        );
        tally.one_sided += 1;
    }

    // ∂M_ij/∂q_k and ∂M_ji/∂q_k are one expression.
    for i in 0..n {
        for j in 0..n {
            for k in 0..columns_of_m {
                let upper = jacobian[layout.mass_matrix() + (i * n + j) * columns_of_m + k];
                let lower = jacobian[layout.mass_matrix() + (j * n + i) * columns_of_m + k];
                assert_eq!(
                    upper.to_bits(),
                    lower.to_bits(),
                    "{name}: ∂M/∂q not symmetric"
                );
            }
        }
    }
}

/// Check one model at its initial state and at a perturbed state, on the JIT; returns what it
/// compared.
fn check_system(name: &str, system: &System) -> Tally {
    let model = with_jacobian(system, Backend::Jit);
    assert!(model.has_jacobian(), "{name}: built with the Jacobian");
    let p = model.default_prepared();
    let n_y = model.dims().n_y();
    let mut y0 = vec![0.0; n_y];
    model.initial_state(&p, &mut y0);
    let mut tally = Tally::default();
    check_at(name, &model, 0.37, &y0, &p, &mut tally);
    let mut rng = Rng(0x1acb_0000 ^ name.len() as u64);
    let perturbed: Vec<f64> = y0
        .iter()
        .map(|&v| v + 0.1 * v.abs().max(1.0) * rng.uniform(-1.0, 1.0))
        .collect();
    check_at(name, &model, 1.3, &perturbed, &p, &mut tally);
    tally
}

fn emtm_files(dir: &str) -> Vec<std::path::PathBuf> {
    let path = format!("{}/{dir}", env!("CARGO_MANIFEST_DIR"));
    let Ok(entries) = std::fs::read_dir(&path) else {
        return Vec::new();
    };
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|ext| ext == "emtm"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_example_has_the_jacobian_of_its_dynamics() {
    let files = emtm_files("examples");
    assert!(files.len() >= 4, "expected the shipped examples");
    for file in files {
        let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
        let name = name.unwrap_or_default();
        for (label, system) in systems(&name, &example(&name)) {
            let tally = check_system(&label, &system);
            assert!(tally.compared > 0, "{label}: nothing compared");
            // The examples are smooth at the states checked except where an `if` or `min`
            // switches: one-sided matches must stay the exception.
            assert!(
                tally.one_sided * 10 <= tally.compared,
                "{label}: {} of {} entries only matched one-sided differences",
                tally.one_sided,
                tally.compared
            );
        }
    }
}

/// The test models of the run expectations, reference derivations, events, Monte-Carlo, stiff
/// problems and hydraulic circuits: states without mechanics, mechanics without states,
/// discrete modes, smoothed orifices and friction.
#[test]
fn every_test_model_has_the_jacobian_of_its_dynamics() {
    let mut checked = 0;
    for dir in [
        "tests/run",
        "tests/reference",
        "tests/events",
        "tests/monte_carlo",
        "tests/stiff",
        "tests/hydraulics",
        "tests/hydraulic_nodes",
        "tests/variable_mass",
    ] {
        for file in emtm_files(dir) {
            let source = std::fs::read_to_string(&file).expect("readable test model");
            let name = file.display().to_string();
            // Some of these exist to fail (at run time, not here), but all compile.
            for (label, system) in systems(&name, &source) {
                check_system(&label, &system);
                checked += 1;
            }
        }
    }
    assert!(checked >= 15, "found only {checked} test models");
}

/// Every complete example of the language reference: tables of rates, `max` in a spring's
/// tension, `if` of time, every built-in function.
#[test]
fn every_reference_example_has_the_jacobian_of_its_dynamics() {
    let path = format!("{}/spec/language.md", env!("CARGO_MANIFEST_DIR"));
    let markdown = std::fs::read_to_string(&path).expect("the language reference");
    let mut checked = 0;
    let mut block: Option<(usize, String)> = None;
    for (index, line) in markdown.lines().enumerate() {
        match &mut block {
            None if line.trim_end() == "```emtm" => block = Some((index + 1, String::new())),
            None => {}
            Some((start, text)) if line.trim_end() == "```" => {
                let name = format!("spec/language.md:{start}");
                if text.contains("model ")
                    && let Some(system) = try_system(&name, text)
                {
                    check_system(&name, &system);
                    checked += 1;
                }
                block = None;
            }
            Some((_, text)) => {
                text.push_str(line);
                text.push('\n');
            }
        }
    }
    assert!(checked >= 10, "found only {checked} reference examples");
}

/// Every kind of node the derivative rules treat specially, in states and forces coupled to a
/// two-joint mechanism. At the initial state `max(slide, 0 m)` sits on its kink.
const COVERAGE: &str = "
model JacobianCoverage {
    param k: N/m = 400 N/m;
    param c: N*m*s = 0.3 N*m*s;
    table stiffness(cubic) { x = [-0.2, 0, 0.1, 0.3] m; y = [600, 400, 450, 900] N/m; }
    table valve(linear) { x = [-1, 0, 0.5, 2] m/s; y = [-30, 0, 12, 20] N; }
    gravity = [0, 0, -9.81] m/s^2;
    world { marker anchor = [1, 0, 0.5] m; }
    body cart { mass = 5 kg; inertia = diag(0.1, 0.1, 0.1) kg*m^2; }
    body arm {
        mass = 1.5 kg;
        com = [0.4, 0, 0] m;
        inertia = diag(0.01, 0.08, 0.08) kg*m^2;
        marker tip = [0.8, 0, 0] m;
    }
    joint slide: prismatic(world -> cart) { axis = [1, 0, 0]; init = 0 m; rate = 0.2 m/s; }
    joint swing: revolute(cart -> arm) { axis = [0, 1, 0]; init = 30 deg; rate = -0.5 rad/s; }
    spring cord(world.anchor -> arm.tip) {
        tension = max(length(cord) - 0.3 m, 0 m) * 200 N/m + 5 N*s/m * rate(cord);
    }
    state z: m = 0.02 m;
    state w = 0.5;
    der(z) = min(der(slide), 0.1 m/s) - z / 0.3 s + max(slide, 0 m) / 1 s;
    der(w) = (if z > 0 m then -w else 0.5 * w) / 1 s + abs(sin(swing)) / 1 s
        + sqrt(1 + w^2) * atan2(pos(arm.tip).z, pos(arm.tip).x) / 1 s
        + exp(-w) * tanh(der(swing) * 1 s) / 1 s + (1.5 + w)^0.7 / 1 s;
    drive push on slide = -stiffness(slide) * slide - valve(der(slide)) + k * z;
    drive hinge on swing = -c * der(swing) * (1 + w^2) + 2 N*m * cos(swing) * log(2 + z / 1 m);
    simulation { t_end = 1 s; }
}
";

#[test]
fn every_special_derivative_rule_matches_differences() {
    let system = try_system("coverage.emtm", COVERAGE).expect("the coverage model compiles");
    let tally = check_system("coverage", &system);
    let n_y = 2 * 2 + 2;
    assert_eq!(tally.compared, 2 * (2 * n_y + 2 * n_y + 2 * 2 * 2));
    // ∂ max(slide, 0 m)/∂slide at slide = 0: the derivative of one branch, which the central
    // difference averages with the other's.
    assert_eq!(tally.one_sided, 1, "the kink at the initial state");
}

/// Building without the Jacobian keeps every other function as it was.
#[test]
fn the_jacobian_is_built_only_when_asked_for() {
    let system = common::system(&example("crane.emtm"));
    let plain = CompiledModel::build(&system, Backend::Jit).expect("code generation");
    assert!(!plain.has_jacobian());
    assert_eq!(plain.jacobian_ops, None);
    assert_eq!(plain.jacobian_seconds, None);
    let full = with_jacobian(&system, Backend::Jit);
    assert!(full.has_jacobian());
    assert!(full.jacobian_ops.is_some_and(|ops| ops > full.dynamics_ops));
    assert!(full.jacobian_seconds.is_some_and(|s| s > 0.0));
    assert_eq!(plain.dynamics_ops, full.dynamics_ops);
    assert_eq!(plain.solved_ops, full.solved_ops);
    // The same values from both, whatever the prepared parameter vectors' lengths.
    let (p_plain, p_full) = (plain.default_prepared(), full.default_prepared());
    let n_y = plain.dims().n_y();
    let mut y = vec![0.0; n_y];
    plain.initial_state(&p_plain, &mut y);
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.01 * k as f64;
    }
    let a = dynamics(&plain, 0.5, &y, &p_plain);
    let b = dynamics(&full, 0.5, &y, &p_full);
    assert!(same_bits(&a, &b));
    let mut solved_a = vec![0.0; plain.dims().n_solved()];
    let mut solved_b = solved_a.clone();
    plain.eval_solved_dynamics(0.5, &y, &p_plain, &mut solved_a);
    full.eval_solved_dynamics(0.5, &y, &p_full, &mut solved_b);
    assert!(same_bits(&solved_a, &solved_b));
}
