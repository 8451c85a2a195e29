//! Time diagrams end to end: models with discrete variables and timelines (`tests/events/`,
//! `examples/crane_cycle.emtm`) compiled and run on both back ends, against closed-form event
//! times and states.

use crate::common;

use common::{config, model, system};
use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_runtime::error::SolveError;
use emtm_runtime::events::EventRecord;
use emtm_runtime::model::Model;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid};

fn source(name: &str) -> String {
    let path = format!("{}/tests/events/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

fn run(compiled: &CompiledModel, t_end: f64, rtol: f64, atol: f64) -> Solution {
    let config = config(rtol, atol, OutputGrid::Interval(0.1));
    RunPlan::new(compiled, t_end, config).simulate(&mut Dopri5::new())
}

fn firings<'s>(solution: &'s Solution, name: &str) -> Vec<&'s EventRecord> {
    solution.events.iter().filter(|r| r.name == name).collect()
}

/// The state just before an event instant: the first recorded sample at that time.
fn state_at(solution: &Solution, time: f64) -> &[f64] {
    let index = solution
        .times
        .iter()
        .position(|&t| t == time)
        .unwrap_or_else(|| panic!("no sample at t = {time}"));
    solution.y(index).expect("sample")
}

const BACKENDS: [Backend; 2] = [Backend::Jit, Backend::Interpreter];

#[test]
fn bouncing_ball_meets_the_closed_form_impacts_and_apexes() {
    let sys = system(&source("bouncing_ball.emtm"));
    let (g, e, h0) = (9.81_f64, 0.8_f64, 1.0_f64);
    let v1 = (2.0 * g * h0).sqrt();
    for backend in BACKENDS {
        let compiled = model(&sys, backend);
        // Before the Zeno time (see the next test) the run completes.
        let solution = run(&compiled, 3.9, 1e-10, 1e-12);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let impacts = firings(&solution, "impact");
        let apexes = firings(&solution, "apex");
        assert!(impacts.len() >= 10, "{} impacts", impacts.len());
        // Impact k (from 0) at t_0 = sqrt(2 h0 / g), then after flights of 2 e^k v1 / g.
        let mut expected_impact = (2.0 * h0 / g).sqrt();
        for (k, impact) in impacts.iter().take(10).enumerate() {
            let error = (impact.time - expected_impact).abs();
            assert!(
                error <= 1e-9,
                "{backend:?}: impact {k} at {} instead of {expected_impact} ({error:e} s)",
                impact.time
            );
            // The speed just before impact k is e^k v1, and the reinit reverses it with e.
            let reinit = impact.reinits.first().expect("reinit of v");
            let speed = e.powi(k as i32) * v1;
            assert!(
                (reinit.before + speed).abs() <= 1e-8,
                "{reinit:?} vs {speed}"
            );
            assert!((reinit.after - e * speed).abs() <= 1e-8, "{reinit:?}");
            assert_eq!(impact.discrete_after[0], (k + 1) as f64);
            expected_impact += 2.0 * e.powi(k as i32 + 1) * v1 / g;
        }
        // The ball starts at rest, so `v < 0` becomes true at once: apex 0 is the
        // release at h0. Apex k >= 1 follows impact k - 1 by e^k v1 / g, at e^(2k) h0.
        assert!(apexes[0].time < 1e-9, "{}", apexes[0].time);
        for (k, apex) in apexes.iter().enumerate().skip(1).take(9) {
            let expected_time = impacts[k - 1].time + e.powi(k as i32) * v1 / g;
            assert!(
                (apex.time - expected_time).abs() <= 1e-9,
                "{backend:?}: apex {k} at {} instead of {expected_time}",
                apex.time
            );
            let height = state_at(&solution, apex.time)[0];
            let expected_height = e.powi(2 * k as i32) * h0;
            assert!(
                (height - expected_height).abs() <= 1e-9,
                "{backend:?}: apex {k} at {height} m instead of {expected_height} m"
            );
        }
    }
}

#[test]
fn bouncing_ball_is_stopped_at_its_zeno_time() {
    // Infinitely many impacts accumulate at t_1 (1 + e) / (1 - e): the flights form a
    // geometric series. The run must end there with an error naming the event: chattering
    // (50 firings within 1e-6 of the span, 10 µs here), or, once a flight is too short for
    // the step's dense output to resolve, the re-armed impact that cannot be located.
    let sys = system(&source("bouncing_ball.emtm"));
    let (g, e, h0) = (9.81_f64, 0.8_f64, 1.0_f64);
    let t_zeno = (2.0 * h0 / g).sqrt() * (1.0 + e) / (1.0 - e);
    let solution = run(&model(&sys, Backend::Jit), 10.0, 1e-10, 1e-12);
    let (event, time) = match &solution.failure {
        Some(SolveError::Chattering { event, time, .. }) => (event, *time),
        Some(SolveError::UnresolvedCrossing {
            event, rearmed_at, ..
        }) => (event, *rearmed_at),
        other => panic!("expected chattering or an unresolved crossing, got {other:?}"),
    };
    assert!(event == "impact" || event == "apex", "{event}");
    assert!((time - t_zeno).abs() < 1e-4, "{time} vs {t_zeno}");
    // Nothing after the failure is recorded: the ball never sinks below the floor.
    for row in 0..solution.n_samples() {
        let h = solution.y(row).expect("row")[0];
        assert!(h > -1e-9, "h = {h} at {}", solution.times[row]);
    }
    assert!(solution.stats.n_events < 500, "{:?}", solution.stats);
}

#[test]
fn two_mode_switch_happens_at_the_closed_form_crossing() {
    let sys = system(&source("two_mode.emtm"));
    let (tau, x0, x_low, c) = (2.0_f64, 1.0_f64, 0.3_f64, 0.05_f64);
    let t_switch = tau * (x0 / x_low).ln();
    for backend in BACKENDS {
        let compiled = model(&sys, backend);
        let solution = run(&compiled, 5.0, 1e-10, 1e-12);
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let low = firings(&solution, "low");
        assert_eq!(low.len(), 1);
        let error = (low[0].time - t_switch).abs();
        assert!(error <= 1e-9, "{backend:?}: switch {error:e} s off");
        assert_eq!(low[0].discrete_before, [0.0]);
        assert_eq!(low[0].discrete_after, [1.0]);
        // After the switch the pump fills at c: x(5) = x_low + c (5 - t*).
        let x_end = solution.last_y().expect("samples")[0];
        let expected = x_low + c * (5.0 - t_switch);
        assert!((x_end - expected).abs() <= 1e-8, "{x_end} vs {expected}");
        // Two rows at the instant, before and after, in consecutive segments.
        let at_switch: Vec<usize> = (0..solution.n_samples())
            .filter(|&i| solution.times[i] == low[0].time)
            .collect();
        assert_eq!(at_switch.len(), 2);
        assert_eq!(solution.segments[at_switch[0]], 0);
        assert_eq!(solution.segments[at_switch[1]], 1);
    }
}

#[test]
fn time_events_land_exactly_on_their_times() {
    let sys = system(&source("time_events.emtm"));
    let compiled = model(&sys, Backend::Jit);
    let solution = run(&compiled, 10.0, 1e-10, 1e-12);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let start = firings(&solution, "start");
    let cut = firings(&solution, "cut");
    let mark = firings(&solution, "mark");
    assert_eq!(start.len(), 1);
    assert_eq!(start[0].time.to_bits(), 2.0_f64.to_bits());
    assert_eq!(cut[0].time.to_bits(), (2.0_f64 + 0.7).to_bits());
    assert_eq!(mark[0].time.to_bits(), cut[0].time.to_bits());
    assert_eq!(mark[0].logs, ["coasting"]);
    // `after cut` fires at the same instant, after `cut`.
    assert!(mark[0].seq > cut[0].seq);
    let stop = solution.event_summary.stop.as_ref().expect("stopped");
    assert_eq!(stop.reason, "done");
    assert_eq!(stop.time.to_bits(), 4.25_f64.to_bits());
    assert_eq!(*solution.times.last().expect("rows"), 4.25);
    // Thrust 1 m/s² for 0.7 s, then coasting: v = 0.7 m/s, x = 0.245 m + 0.7 m/s × 1.55 s.
    let y = solution.last_y().expect("rows");
    assert!((y[1] - 0.7).abs() <= 1e-9, "v = {}", y[1]);
    assert!((y[0] - 1.33).abs() <= 1e-9, "x = {}", y[0]);
}

#[test]
fn a_chattering_relay_is_reported_quickly() {
    let sys = system(&source("chattering.emtm"));
    let compiled = model(&sys, Backend::Jit);
    let solution = run(&compiled, 3.0, 1e-6, 1e-9);
    let Some(SolveError::Chattering { event, time, .. }) = &solution.failure else {
        panic!("expected chattering, got {:?}", solution.failure);
    };
    assert!(event == "below" || event == "above", "{event}");
    // The relay reaches zero at t = 1 s; the chattering starts there.
    assert!((time - 1.0).abs() < 1e-6, "{time}");
    // Bounded work: the detector stops the run after a few dozen switches.
    assert!(solution.stats.n_events < 200, "{:?}", solution.stats);
    assert!(solution.stats.n_rhs_evals < 20_000, "{:?}", solution.stats);
    // The samples before the failure are kept.
    assert!(solution.n_samples() > 10);
    let message = solution
        .failure
        .as_ref()
        .expect("failure")
        .describe(&compiled.y_names());
    assert!(message.contains(event.as_str()), "{message}");
}

#[test]
fn event_logs_are_bit_identical_across_runs_and_back_ends() {
    for file in ["bouncing_ball.emtm", "two_mode.emtm", "time_events.emtm"] {
        let sys = system(&source(file));
        let jit = model(&sys, Backend::Jit);
        let interpreter = model(&sys, Backend::Interpreter);
        let first = run(&jit, 3.9, 1e-10, 1e-12);
        let second = run(&jit, 3.9, 1e-10, 1e-12);
        let reference = run(&interpreter, 3.9, 1e-10, 1e-12);
        for other in [&second, &reference] {
            assert_eq!(first.events, other.events, "{file}");
            let bits = |s: &Solution| s.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&first), bits(other), "{file}");
            assert_eq!(first.times, other.times, "{file}");
        }
    }
}

#[test]
fn crane_cycle_runs_its_time_diagram_in_order() {
    let sys = system(&common::example("crane_cycle.emtm"));
    let compiled = model(&sys, Backend::Jit);
    let solution = run(&compiled, 30.0, 1e-8, 1e-10);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let mut names: Vec<&str> = solution.events.iter().map(|r| r.name.as_str()).collect();
    // In the joint movement either cylinder may reach its start first.
    names[5..7].sort_unstable();
    assert_eq!(
        names,
        [
            "boom_lift",
            "boom_up",
            "jib_out",
            "jib_up",
            "both_back",
            "boom_down",
            "jib_down",
            "cycle_done"
        ],
        "{names:?}"
    );
    let stop = solution.event_summary.stop.as_ref().expect("stopped");
    assert_eq!(stop.reason, "cycle complete");
    // At each end-of-stroke event both sides of its comparison agree to the location
    // tolerance: the cylinder length equals the threshold written in the model.
    for record in &solution.events {
        if let [lhs, rhs] = record.shown.as_slice() {
            assert!(
                (lhs.value - rhs.value).abs() <= 1e-9,
                "{}: {} vs {}",
                record.name,
                lhs.value,
                rhs.value
            );
        }
    }
    // While the lift distributor is locked before the jib moves, the boom holds still; the
    // jib's stroke starts half a second after the boom's ends.
    let boom_up = firings(&solution, "boom_up")[0].time;
    let jib_out = firings(&solution, "jib_out")[0].time;
    assert_eq!(jib_out.to_bits(), (boom_up + 0.5).to_bits());
    // The distributors read as the model's variants in the log.
    let var = &compiled.discrete_vars()[0];
    assert_eq!(
        var.format_value(firings(&solution, "boom_lift")[0].discrete_after[0]),
        "extend"
    );
}

#[test]
fn a_crossing_before_a_root_becomes_undefined_is_found() {
    let sys = system(&source("undefined_root.emtm"));
    let solution = run(&model(&sys, Backend::Jit), 2.0, 1e-8, 1e-10);
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let stop = solution.event_summary.stop.as_ref().expect("stopped");
    // sqrt(1 - t) = 0.5 at t = 0.75.
    assert!((stop.time - 0.75).abs() < 1e-9, "{}", stop.time);

    let sys = system(&source("undefined_root_only.emtm"));
    let solution = run(&model(&sys, Backend::Jit), 2.0, 1e-8, 1e-10);
    let Some(SolveError::EventValue { event, time, .. }) = &solution.failure else {
        panic!("expected an undefined root, got {:?}", solution.failure);
    };
    assert_eq!(event, "never");
    // x < 0 from t = 1 on: the bisection pins the start of the NaN down to rounding.
    assert!((time - 1.0).abs() < 1e-9, "{time}");
}
