//! `--set` binds parameter values after lowering: a model compiled with `--set NAME=VALUE`
//! gives bit for bit what the model with its declaration edited to that value gives — the
//! parameters, the initial state, the solver settings and tolerances, the sampling plan and
//! the trajectory — and a binding that the compiled model cannot take is reported.

use crate::common;

use emtm_compiler::compiled::Backend;
use emtm_compiler::emit;
use emtm_compiler::pipeline::{Override, System};
use emtm_compiler::units;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::Dopri5;

/// `NAME=VALUE` with a unit, as `--set` reads it.
fn set(setting: &str) -> Override {
    let (name, value) = setting.split_once('=').expect("NAME=VALUE");
    let (number, unit) = units::parse_quantity(value.trim()).expect("a quantity");
    Override {
        name: name.trim().to_owned(),
        value: number * unit.scale,
        dim: unit.dim,
    }
}

fn compile(source: &str, overrides: Vec<Override>) -> common::Compilation {
    common::compile_source_with("bind.emtm", source, None, None, overrides)
}

fn system(source: &str, overrides: Vec<Override>) -> System {
    let compilation = compile(source, overrides);
    let rendered = compilation.rendered();
    compilation
        .system
        .unwrap_or_else(|| panic!("does not compile:\n{rendered}"))
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Everything a run depends on, compared bit for bit: parameters, initial state, settings,
/// tolerances, the sampling plan, the equations as printed and the trajectory run with the
/// model's own settings.
fn assert_same_runs(bound: &System, edited: &System) {
    assert_eq!(bits(&bound.param_values()), bits(&edited.param_values()));
    let p = bound.param_values();
    assert_eq!(
        bits(&bound.initial_state(&p)),
        bits(&edited.initial_state(&edited.param_values()))
    );
    assert_eq!(
        format!("{:?}", bound.run_settings()),
        format!("{:?}", edited.run_settings())
    );
    assert_eq!(
        format!("{:?}", bound.y_atol()),
        format!("{:?}", edited.y_atol())
    );
    assert_eq!(bound.sampling_plan(None), edited.sampling_plan(None));
    let mut equations = [Vec::new(), Vec::new()];
    emit::equations(&mut equations[0], bound).expect("equations");
    emit::equations(&mut equations[1], edited).expect("equations");
    assert_eq!(
        String::from_utf8_lossy(&equations[0]),
        String::from_utf8_lossy(&equations[1])
    );
    let trajectory = |system: &System| {
        let model = common::model(system, Backend::Jit);
        let settings = system.run_settings();
        let atol: Vec<f64> = system
            .y_atol()
            .into_iter()
            .map(|a| a.unwrap_or(settings.atol()))
            .collect();
        let plan = RunPlan::new(&model, settings.t_end(), settings.config_with(atol.into()));
        let solution = plan.simulate(&mut Dopri5::new());
        assert!(solution.failure.is_none(), "{:?}", solution.failure);
        assert!(solution.n_samples() > 10, "a trajectory of a few rows");
        [solution.times, solution.values, solution.outputs].map(|v| bits(&v))
    };
    assert_eq!(trajectory(bound), trajectory(edited));
}

const OSCILLATOR: &str = "model Oscillator {
    param m: kg = 2 kg;
    param k: N/m = 80 N/m;
    param k_eff: N/m = 1.5 * k + (m / 1 kg) * 1 N/m;
    param x0: m = 0.1 m;
    state x: m = x0 + m * 0.01 m/kg;
    state v: m/s = 0 m/s;
    der(x) = v;
    der(v) = -k_eff * x / m;
    output energy: J = 0.5 * m * v^2 + 0.5 * k_eff * x^2;
}
";

/// A parameter other parameters, an initial value and the equations read.
#[test]
fn a_bound_parameter_is_the_edited_declaration() {
    let bound = system(OSCILLATOR, vec![set("m=3.5kg"), set("x0=25cm")]);
    let edited = OSCILLATOR
        .replace("param m: kg = 2 kg;", "param m: kg = 3.5 kg;")
        .replace("param x0: m = 0.1 m;", "param x0: m = 0.25 m;");
    assert_same_runs(&bound, &system(&edited, Vec::new()));
    // The binding took: the computed parameter and the initial state follow it.
    let unbound = system(OSCILLATOR, Vec::new());
    let k_eff = |s: &System| {
        s.params
            .iter()
            .find(|p| p.name == "k_eff")
            .expect("k_eff")
            .value
    };
    assert_eq!(k_eff(&unbound), 1.5 * 80.0 + 2.0);
    assert_eq!(k_eff(&bound), 1.5 * 80.0 + 3.5);
}

const SETTINGS: &str = "model Settings {
    param duration: s = 2 s;
    param tolerance = 1e-6;
    param small: m = 1e-9 m;
    param k: N/m = 50 N/m;
    state x: m = 0.1 m { atol = small; }
    state v: m/s = 0 m/s { atol = small / 1 s; }
    der(x) = v;
    der(v) = -k * x / 1 kg;
    simulation {
        t_end = duration;
        dt_out = duration / 40;
        rtol = tolerance;
        atol = tolerance * 1e-2;
    }
}
";

/// The `simulation` settings and the states' absolute tolerances written with parameters.
#[test]
fn settings_and_tolerances_follow_a_bound_parameter() {
    let bound = system(
        SETTINGS,
        vec![
            set("duration=3s"),
            set("tolerance=1e-8"),
            set("small=1e-12m"),
        ],
    );
    let edited = SETTINGS
        .replace("duration: s = 2 s;", "duration: s = 3 s;")
        .replace("tolerance = 1e-6;", "tolerance = 1e-8;")
        .replace("small: m = 1e-9 m;", "small: m = 1e-12 m;");
    let edited = system(&edited, Vec::new());
    assert_same_runs(&bound, &edited);
    assert_eq!(bound.run_settings().t_end, Some(3.0));
    assert_eq!(bound.run_settings().rtol, Some(1e-8));
    assert_eq!(bound.y_atol()[0], Some(1e-12));
}

/// A bound setting that is not valid is reported as the same declared value is.
#[test]
fn a_bound_setting_out_of_range_is_reported_like_a_declared_one() {
    let message = |compilation: &common::Compilation| {
        compilation
            .diags
            .items
            .iter()
            .map(|d| {
                format!(
                    "{}: {} / {:?}",
                    d.code.as_str(),
                    d.message,
                    d.labels.iter().map(|l| &l.message).collect::<Vec<_>>()
                )
            })
            .collect::<Vec<_>>()
    };
    for (setting, edit) in [
        ("tolerance=2", ("tolerance = 1e-6;", "tolerance = 2;")),
        ("duration=0s", ("duration: s = 2 s;", "duration: s = 0 s;")),
        ("small=0m", ("small: m = 1e-9 m;", "small: m = 0 m;")),
    ] {
        let bound = compile(SETTINGS, vec![set(setting)]);
        let edited = compile(&SETTINGS.replace(edit.0, edit.1), Vec::new());
        assert!(bound.system.is_none(), "{setting}");
        assert_eq!(message(&bound), message(&edited), "{setting}");
    }
}

const RANDOM: &str = "model Crane {
    param m_cargo: kg ~ normal(300 kg, 30 kg);
    param wind: m/s ~ normal(6 m/s, 1 m/s);
    param gust: m/s ~ normal(1 m/s, 0.2 m/s);
    state x: m = 0 m;
    der(x) = wind + gust;
    output load = m_cargo * 9.81 m/s^2;
    sampling {
        correlation m_cargo, wind = 0.3;
        correlation m_cargo, gust = 0.2;
    }
}
";

/// A bound random parameter is fixed: it leaves the sampling plan with its correlations, as if
/// it were declared with that value and no law.
#[test]
fn a_bound_random_parameter_is_a_fixed_one() {
    let compilation = compile(RANDOM, vec![set("wind=7m/s")]);
    let warnings: Vec<&str> = compilation
        .diags
        .items
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(warnings, ["correlation-ignored"]);
    let bound = compilation.system.expect("compiles");
    let edited = RANDOM
        .replace(
            "param wind: m/s ~ normal(6 m/s, 1 m/s);",
            "param wind: m/s = 7 m/s;",
        )
        .replace("        correlation m_cargo, wind = 0.3;\n", "");
    let edited = system(&edited, Vec::new());
    assert_same_runs(&bound, &edited);
    let plan = bound.sampling_plan(None);
    let factors: Vec<&str> = plan.factors.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(factors, ["m_cargo", "gust"]);
    // The remaining correlation names `m_cargo` and `gust`, now factors 0 and 1.
    assert_eq!(plan.correlations, [(0, 1, 0.2)]);
}

fn codes(compilation: &common::Compilation) -> Vec<&'static str> {
    compilation
        .diags
        .items
        .iter()
        .map(|d| d.code.as_str())
        .collect()
}

/// The equations use a computed parameter's expression, and the compiled model fixes the
/// `sampling` block: a `--set` that would change them is refused, one that leaves them as
/// they are is not.
#[test]
fn bindings_the_compiled_model_cannot_take_are_refused() {
    let computed = compile(OSCILLATOR, vec![set("k_eff=100N/m")]);
    assert_eq!(codes(&computed), ["parameter-not-settable"]);
    assert!(
        computed.rendered().contains("computed from `m` and `k`"),
        "{}",
        computed.rendered()
    );

    let fixed = "model Fixed {
    param n = 20;
    param level: m = 0.05 m;
    state x: m = 0.1 m;
    der(x) = -x / 1 s;
    sampling {
        samples = n;
        summary above = time_above(x, level);
    }
}
";
    for setting in ["n=30", "level=1cm"] {
        let refused = compile(fixed, vec![set(setting)]);
        assert_eq!(codes(&refused), ["parameter-not-settable"], "{setting}");
    }
    // The same values, and a parameter nothing fixes, bind.
    let same = compile(fixed, vec![set("n=20"), set("level=5cm")]);
    assert!(same.system.is_some(), "{}", same.rendered());
}

/// A bound mass is checked as a declared one is.
#[test]
fn a_bound_mass_is_checked_like_a_declared_one() {
    let pendulum = common::example("pendulum.emtm");
    let labels = |compilation: &common::Compilation| -> Vec<String> {
        compilation
            .diags
            .items
            .iter()
            .map(|d| {
                let labels: Vec<&str> = d.labels.iter().map(|l| l.message.as_str()).collect();
                format!("{}: {} {labels:?}", d.code.as_str(), d.message)
            })
            .collect()
    };
    for (setting, value) in [("m=-1kg", "-1 kg"), ("m=1e-20kg", "1e-20 kg")] {
        let bound = compile(&pendulum, vec![set(setting)]);
        let edited = pendulum.replace("param m: kg = 1 kg;", &format!("param m: kg = {value};"));
        let edited = compile(&edited, Vec::new());
        assert_eq!(codes(&bound), ["non-positive-mass"], "{setting}");
        assert_eq!(labels(&bound), labels(&edited), "{setting}");
    }
}

/// A bound node volume or bulk modulus is checked as a declared one is: a negative volume
/// would otherwise turn the pressure's equation around without a word.
#[test]
fn a_bound_node_volume_is_checked_like_a_declared_one() {
    const TANK: &str = "model Tank {
    param v0: m^3 = 20 L;
    param beta: Pa = 1.4 GPa;
    node tank { pressure = 0 bar; }
    node cap { volume = v0; bulk_modulus = beta; init = 10 bar; }
    flow drain(cap -> tank) = cap / 1e11 Pa*s/m^3;
    simulation { t_end = 1 s; dt_out = 0.1 s; }
}
";
    let messages = |compilation: &common::Compilation| -> Vec<String> {
        compilation
            .diags
            .items
            .iter()
            .map(|d| {
                let labels: Vec<String> = d
                    .labels
                    .iter()
                    .map(|l| format!("{}..{} {}", l.span.start, l.span.end, l.message))
                    .collect();
                format!("{}: {} {labels:?}", d.code.as_str(), d.message)
            })
            .collect()
    };
    assert!(compile(TANK, Vec::new()).system.is_some());
    for (setting, declaration, edited) in [
        // Edited to values of the same length, so that the labels' byte ranges agree.
        ("v0=-1L", "param v0: m^3 = 20 L;", "param v0: m^3 = -1 L;"),
        (
            "beta=0Pa",
            "param beta: Pa = 1.4 GPa;",
            "param beta: Pa = 0.0 GPa;",
        ),
    ] {
        let bound = compile(TANK, vec![set(setting)]);
        let edited = compile(&TANK.replace(declaration, edited), Vec::new());
        assert_eq!(codes(&bound), ["invalid-node"], "{setting}");
        assert_eq!(messages(&bound), messages(&edited), "{setting}");
        assert!(
            bound.system.is_none(),
            "{setting}: a system despite the error"
        );
    }
    // A positive value binds.
    assert!(compile(TANK, vec![set("v0=3L")]).system.is_some());
}
