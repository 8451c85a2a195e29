//! Events against closed-form time diagrams: bounce times and heights of a bouncing ball, the
//! switching time of a two-mode decay, bitwise landing of time and after events, guards,
//! hysteresis, simultaneous firing order, conditions true at the start, stops, and the
//! failures (chattering, endless iteration, invalid values) that must never be silent.

mod common;

use common::adaptive_config;
use emtm_runtime::error::{EventValueKind, InputError, SolveError};
use emtm_runtime::events::Cause;
use emtm_runtime::integrate::Stats;
use emtm_runtime::model::hybrid::{Action, Direction, DiscreteKind, Trigger};
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{
    ChatterWindow, Config, Dop853, Dopri5, OutputGrid, Radau5, Solver, Tsit5, Vern7,
};
use emtm_runtime::test_models::hybrid::{ping_pong, sliding_mode, two_mode_decay, when};
use emtm_runtime::test_models::{BouncingBall, ScriptedModel};

/// Every stepper: the event semantics belong to the driver, so they must not depend on it.
fn solvers() -> [Box<dyn Solver>; 5] {
    [
        Box::new(Dopri5::new()),
        Box::new(Tsit5::new()),
        Box::new(Vern7::new()),
        Box::new(Dop853::new()),
        Box::new(Radau5::new()),
    ]
}

fn tight(output: OutputGrid) -> Config {
    adaptive_config(1e-12, 1e-14, output)
}

/// Times of the records of event `name`.
fn firing_times(solution: &Solution, name: &str) -> Vec<f64> {
    solution
        .events
        .iter()
        .filter(|record| record.name == name)
        .map(|record| record.time)
        .collect()
}

#[test]
fn bouncing_ball_matches_the_closed_form_impact_times_and_apex_heights() {
    // g = 9.81 m/s², e = 0.8, dropped from 10 m: ten impacts in the first ~12 s.
    let params = [9.81, 0.8, 10.0];
    for mut solver in solvers() {
        let config = tight(OutputGrid::Interval(0.05));
        let solution = RunPlan::new(&BouncingBall::default(), 12.5, config)
            .with_params(&params)
            .simulate(solver.as_mut());
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let impacts = firing_times(&solution, "impact");
        assert!(impacts.len() >= 10, "{} impacts", impacts.len());
        for (k, time) in impacts.iter().take(10).enumerate() {
            let expected = BouncingBall::impact_time(&params, k as u32 + 1);
            // The location bracket is 1e-12 s; the rest is the integration error at
            // rtol 1e-12 accumulated over the bounces.
            assert!(
                (time - expected).abs() <= 1e-9,
                "{}: impact {} at {time}, expected {expected}",
                solver.name(),
                k + 1
            );
        }
        let apexes: Vec<f64> = solution
            .events
            .iter()
            .filter(|record| record.name == "apex")
            .map(|record| record.shown[0].value)
            .collect();
        assert!(apexes.len() >= 10, "{} apexes", apexes.len());
        for (k, height) in apexes.iter().take(10).enumerate() {
            let expected = BouncingBall::apex_height(&params, k as u32);
            // At an apex h is flat in t, so the height error is the integration error of h
            // (measured 2e-11 m at this tolerance).
            assert!(
                (height - expected).abs() <= 1e-9,
                "{}: apex {k} at {height} m, expected {expected} m",
                solver.name()
            );
        }
        // Every impact reverses the velocity with factor e, as computed before the impact.
        for record in solution
            .events
            .iter()
            .filter(|record| record.name == "impact")
        {
            let [change] = record.reinits[..] else {
                panic!("one reinit per impact");
            };
            assert_eq!(change.y_index, 1);
            assert_eq!(change.after, -0.8 * change.before);
            assert!(change.before < 0.0);
        }
    }
}

#[test]
fn every_instant_has_a_row_before_and_after_and_starts_a_segment() {
    let params = [9.81, 0.8, 10.0];
    let config = tight(OutputGrid::Interval(0.05));
    let solution = RunPlan::new(&BouncingBall::default(), 5.0, config)
        .with_params(&params)
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let impact = solution
        .events
        .iter()
        .find(|record| record.name == "impact")
        .expect("an impact before 5 s");
    let rows: Vec<usize> = (0..solution.n_samples())
        .filter(|&idx| solution.times[idx] == impact.time)
        .collect();
    let [before, after] = rows[..] else {
        panic!("rows at the impact: {rows:?}");
    };
    assert_eq!(after, before + 1);
    assert_eq!(solution.segments[after], solution.segments[before] + 1);
    let (y_before, y_after) = (
        solution.y(before).expect("row"),
        solution.y(after).expect("row"),
    );
    assert_eq!(y_before[0], y_after[0]);
    assert_eq!(y_after[1], -0.8 * y_before[1]);
    // Segments count the instants, and times never go back.
    assert_eq!(
        solution.segments.last().copied(),
        Some(solution.stats.n_event_instants)
    );
    assert!(solution.times.windows(2).all(|pair| pair[0] <= pair[1]));
    assert_eq!(
        solution.stats.n_output_points as usize,
        solution.n_samples()
    );
}

#[test]
fn two_mode_decay_switches_at_tau_ln_of_the_threshold() {
    let (tau, c, threshold): (f64, f64, f64) = (0.7, 0.25, 0.3);
    let t_switch = tau * (1.0 / threshold).ln();
    for mut solver in solvers() {
        let config = tight(OutputGrid::Interval(0.1));
        let solution = RunPlan::new(&two_mode_decay(), 2.0, config)
            .with_params(&[tau, c, threshold])
            .simulate(solver.as_mut());
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let [switch] = firing_times(&solution, "switch")[..] else {
            panic!("one switch: {:?}", solution.events);
        };
        assert!(
            (switch - t_switch).abs() <= 1e-10,
            "{}: switch at {switch}, expected {t_switch}",
            solver.name()
        );
        assert_eq!(solution.events[0].discrete_after, [1.0]);
        for idx in 0..solution.n_samples() {
            let t = solution.times[idx];
            let x = solution.y(idx).expect("row")[0];
            let (expected, segment) = if solution.segments[idx] == 0 {
                ((-t / tau).exp(), 0.0)
            } else {
                (threshold + c * (t - t_switch), 1.0)
            };
            assert!(
                (x - expected).abs() <= 1e-10,
                "{}: x({t}) = {x}, expected {expected}",
                solver.name()
            );
            assert_eq!(solution.discrete_at(idx), Some(&[segment][..]));
        }
    }
}

/// `x' = 1` from 0 with time events: `at_two` (`at p0`, reinit x to 0), `later` (`after at_two
/// + p1`), `tick` (`at t0`, logs) and `tock` (`after tick + p2`, and after itself: periodic),
/// plus `early` (before t0) and `late` (after t_end), which never fire.
fn timers() -> ScriptedModel {
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    fn values(_t: f64, _y: &[f64], p: &[f64], out: &mut [f64]) {
        out[..3].copy_from_slice(&p[..3]);
        out[3] = 0.0;
        out[4] = -1.0;
        out[5] = 100.0;
    }
    ScriptedModel::new(&["x"], &[0.0], 3, rates)
        .with_values(6, values)
        .with_event(
            "at_two",
            Trigger::At { time: 0 },
            vec![Action::Reinit {
                y_index: 0,
                value: 3,
            }],
        )
        .with_event("later", Trigger::After { event: 0, delay: 1 }, Vec::new())
        .with_event(
            "tick",
            Trigger::At { time: 3 },
            vec![Action::Log {
                text: "start".to_string(),
            }],
        )
        .with_event("tock", Trigger::After { event: 2, delay: 2 }, Vec::new())
        .with_event(
            "tock_again",
            Trigger::After { event: 3, delay: 2 },
            Vec::new(),
        )
        .with_event("early", Trigger::At { time: 4 }, Vec::new())
        .with_event("late", Trigger::At { time: 5 }, Vec::new())
}

#[test]
fn time_and_after_events_land_bitwise() {
    let params = [2.0, 0.1 + 0.2, 0.7];
    for mut solver in solvers() {
        let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.25));
        let solution = RunPlan::new(&timers(), 3.0, config)
            .with_params(&params)
            .simulate(solver.as_mut());
        assert!(solution.is_complete(), "{:?}", solution.failure);
        assert_eq!(firing_times(&solution, "at_two"), [2.0]);
        assert_eq!(firing_times(&solution, "later"), [2.0 + (0.1 + 0.2)]);
        assert_eq!(firing_times(&solution, "tick"), [0.0]);
        assert_eq!(firing_times(&solution, "tock"), [0.7]);
        assert_eq!(firing_times(&solution, "tock_again"), [0.7 + 0.7]);
        assert!(firing_times(&solution, "early").is_empty());
        assert!(firing_times(&solution, "late").is_empty());
        assert_eq!(solution.events[0].logs, ["start"]);
        // The rows at the instant: x = 2 (x' = 1 from 0, exact for any Runge–Kutta
        // method up to rounding) before the reinit, 0 after; afterwards x = t - 2.
        let at_two: Vec<usize> = (0..solution.n_samples())
            .filter(|&idx| solution.times[idx] == 2.0)
            .collect();
        assert_eq!(
            at_two.len(),
            2,
            "the grid time 2.0 is the instant's two rows"
        );
        assert!((solution.y(at_two[0]).expect("row")[0] - 2.0).abs() <= 1e-13);
        assert_eq!(solution.y(at_two[1]).expect("row")[0], 0.0);
        let x_end = solution.last_y().expect("row")[0];
        assert!((x_end - 1.0).abs() <= 1e-13, "x(3) = {x_end}");
        assert_eq!(solution.times.last(), Some(&3.0));
    }
}

#[test]
fn chained_after_events_accumulate_their_delays_as_computed() {
    // `start` at 0.1, then `a` after `start` + 0.1, `b` after `a` + 0.1, `c` after `b` + 0.1:
    // each time is the previous one plus 0.1 in f64 (0.30000000000000004, ...).
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 0.1;
        out[1] = 0.1;
    }
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    let model = ScriptedModel::new(&["x"], &[0.0], 0, rates)
        .with_values(2, values)
        .with_event("start", Trigger::At { time: 0 }, Vec::new())
        .with_event("a", Trigger::After { event: 0, delay: 1 }, Vec::new())
        .with_event("b", Trigger::After { event: 1, delay: 1 }, Vec::new())
        .with_event("c", Trigger::After { event: 2, delay: 1 }, Vec::new());
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Steps);
    let solution = RunPlan::new(&model, 1.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let times: Vec<f64> = solution.events.iter().map(|record| record.time).collect();
    assert_eq!(
        times,
        [0.1, 0.1 + 0.1, 0.1 + 0.1 + 0.1, 0.1 + 0.1 + 0.1 + 0.1]
    );
    let causes: Vec<Cause> = solution.events.iter().map(|record| record.cause).collect();
    assert_eq!(
        causes,
        [
            Cause::Time,
            Cause::After { after: 0 },
            Cause::After { after: 1 },
            Cause::After { after: 2 }
        ]
    );
    // Four instants, each with its two rows, on the step grid.
    assert_eq!(solution.stats.n_event_instants, 4);
    assert_eq!(solution.stats.n_restarts, 4);
}

#[test]
fn an_after_event_with_zero_delay_fires_in_the_next_round_of_the_same_instant() {
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 0.5;
        out[1] = 0.0;
    }
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    let model = ScriptedModel::new(&["x"], &[0.0], 0, rates)
        .with_values(2, values)
        .with_event("start", Trigger::At { time: 0 }, Vec::new())
        .with_event("echo", Trigger::After { event: 0, delay: 1 }, Vec::new());
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.5));
    let solution = RunPlan::new(&model, 1.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let fired: Vec<(&str, f64, u32)> = solution
        .events
        .iter()
        .map(|record| (record.name.as_str(), record.time, record.round))
        .collect();
    assert_eq!(fired, [("start", 0.5, 1), ("echo", 0.5, 2)]);
}

#[test]
fn events_at_one_instant_fire_time_events_first_then_state_events_in_rounds() {
    // At t = 1 (bitwise): `set` (at 1) assigns mode 1 and `note` (at 1) logs; `watch` (when
    // t - 1 + 1e-300 > 0, a crossing exactly at 1) fires in the same round after them and
    // sees mode 1; `reaction` (when mode == 1, as a root) fires in round 2.
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    fn roots(t: f64, _y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = t - 1.0 + 1e-300;
        out[1] = p[0] - 0.5;
    }
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    let model = ScriptedModel::new(&["x"], &[0.0], 0, rates)
        .with_discrete("mode", DiscreteKind::Int, 0.0)
        .with_roots(2, roots)
        .with_values(1, values)
        .with_event("watch", when(0, Direction::Rising), Vec::new())
        .with_event("reaction", when(1, Direction::Rising), Vec::new())
        .with_event(
            "set",
            Trigger::At { time: 0 },
            vec![Action::Assign { var: 0, value: 0 }],
        )
        .with_event(
            "note",
            Trigger::At { time: 0 },
            vec![Action::Log {
                text: "noted".to_string(),
            }],
        );
    for mut solver in solvers() {
        let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.5));
        let solution = RunPlan::new(&model, 2.0, config)
            .with_params(&[])
            .simulate(solver.as_mut());
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let order: Vec<(&str, f64, u32)> = solution
            .events
            .iter()
            .map(|record| (record.name.as_str(), record.time, record.round))
            .collect();
        assert_eq!(
            order,
            [
                ("set", 1.0, 1),
                ("note", 1.0, 1),
                ("watch", 1.0, 1),
                ("reaction", 1.0, 2)
            ]
        );
        assert_eq!(solution.events[2].discrete_before, [1.0]);
        assert_eq!(
            solution.events[2].cause,
            Cause::State {
                direction: Direction::Rising
            }
        );
        assert_eq!(solution.stats.n_event_instants, 1);
        assert_eq!(solution.stats.n_event_rounds, 2);
        let seqs: Vec<u64> = solution.events.iter().map(|record| record.seq).collect();
        assert_eq!(seqs, [0, 1, 2, 3]);
    }
}

#[test]
fn a_guard_blocks_a_crossing_and_fires_when_it_turns_true_while_the_comparison_holds() {
    // x' = 1 from 0. `watch`: when x > 1 and armed. `arm` at 2 sets armed; `reset` at 3 does
    // reinit(x, 0), so x crosses 1 again at 4.
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    fn roots(_t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0] - 1.0;
    }
    fn values(_t: f64, _y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = p[0];
        out[1] = 2.0;
        out[2] = 3.0;
        out[3] = 1.0;
        out[4] = 0.0;
    }
    let model = ScriptedModel::new(&["x"], &[0.0], 0, rates)
        .with_discrete("armed", DiscreteKind::Bool, 0.0)
        .with_roots(1, roots)
        .with_values(5, values)
        .with_event(
            "watch",
            Trigger::When {
                root: 0,
                direction: Direction::Rising,
                hysteresis: None,
                guard: Some(0),
            },
            Vec::new(),
        )
        .with_event(
            "arm",
            Trigger::At { time: 1 },
            vec![Action::Assign { var: 0, value: 3 }],
        )
        .with_event(
            "reset",
            Trigger::At { time: 2 },
            vec![Action::Reinit {
                y_index: 0,
                value: 4,
            }],
        );
    for mut solver in solvers() {
        let config = adaptive_config(1e-10, 1e-12, OutputGrid::Interval(0.5));
        let solution = RunPlan::new(&model, 5.0, config)
            .with_params(&[])
            .simulate(solver.as_mut());
        assert!(solution.is_complete(), "{:?}", solution.failure);
        let watch: Vec<_> = solution
            .events
            .iter()
            .filter(|record| record.name == "watch")
            .collect();
        assert_eq!(watch.len(), 2, "{:?}", solution.events);
        assert_eq!((watch[0].time, watch[0].cause), (2.0, Cause::Guard));
        assert_eq!(watch[0].round, 2);
        assert!((watch[1].time - 4.0).abs() <= 1e-10, "{}", watch[1].time);
        assert_eq!(
            watch[1].cause,
            Cause::State {
                direction: Direction::Rising
            }
        );
    }
}

#[test]
fn hysteresis_rearms_only_after_leaving_the_band() {
    // s = sin t, c = cos t. `narrow`: when s > 0.5 with hysteresis 0.6 (re-arms at s <= -0.1,
    // every period); `wide`: the same with hysteresis 1.6 (re-arms at s <= -1.1: never).
    fn rates(_t: f64, y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
    fn roots(_t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0] - 0.5;
    }
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 0.6;
        out[1] = 1.6;
    }
    let band = |hysteresis| Trigger::When {
        root: 0,
        direction: Direction::Rising,
        hysteresis: Some(hysteresis),
        guard: None,
    };
    let model = ScriptedModel::new(&["s", "c"], &[0.0, 1.0], 0, rates)
        .with_roots(1, roots)
        .with_values(2, values)
        .with_event("narrow", band(0), Vec::new())
        .with_event("wide", band(1), Vec::new());
    let config = tight(OutputGrid::Interval(0.5));
    let solution = RunPlan::new(&model, 15.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let narrow = firing_times(&solution, "narrow");
    let expected: Vec<f64> = (0..3)
        .map(|k| std::f64::consts::FRAC_PI_6 + 2.0 * std::f64::consts::PI * f64::from(k))
        .collect();
    assert_eq!(narrow.len(), expected.len(), "{narrow:?}");
    for (time, expected) in narrow.iter().zip(&expected) {
        assert!((time - expected).abs() <= 1e-10, "{time} vs {expected}");
    }
    assert_eq!(firing_times(&solution, "wide").len(), 1);
}

#[test]
fn a_condition_true_at_the_start_is_reported_and_does_not_fire() {
    // x' = -1 from 1: `positive` (when x > 0) holds at t0 and never becomes true again;
    // `half` (when x < 0.5) fires at 0.5.
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = -1.0;
    }
    fn roots(_t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0];
        out[1] = y[0] - 0.5;
    }
    let model = ScriptedModel::new(&["x"], &[1.0], 0, rates)
        .with_roots(2, roots)
        .with_event("positive", when(0, Direction::Rising), Vec::new())
        .with_event("half", when(1, Direction::Falling), Vec::new());
    let config = adaptive_config(1e-10, 1e-12, OutputGrid::Interval(0.5));
    let solution = RunPlan::new(&model, 2.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let summary = &solution.event_summary;
    let held: Vec<&str> = summary
        .held_at_start()
        .map(|count| count.name.as_str())
        .collect();
    assert_eq!(held, ["positive"]);
    let never: Vec<&str> = summary
        .never_fired_state_events()
        .map(|count| count.name.as_str())
        .collect();
    assert_eq!(never, ["positive"]);
    let half = &summary.events[1];
    assert_eq!(half.n_fired, 1);
    let first = half.first.expect("fired");
    assert!((first - 0.5).abs() <= 1e-10, "{first}");
    assert_eq!(half.first, half.last);
}

#[test]
fn stop_ends_the_run_at_its_instant_with_a_final_row() {
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 1.25;
    }
    let model = ScriptedModel::new(&["x"], &[0.0], 0, rates)
        .with_values(1, values)
        .with_event(
            "done",
            Trigger::At { time: 0 },
            vec![Action::Stop {
                reason: "cycle complete".to_string(),
            }],
        );
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.5));
    let solution = RunPlan::new(&model, 3.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete(), "{:?}", solution.failure);
    let stop = solution.event_summary.stop.as_ref().expect("stopped");
    assert_eq!(
        (stop.name.as_str(), stop.time, stop.reason.as_str()),
        ("done", 1.25, "cycle complete")
    );
    assert_eq!(solution.times, [0.0, 0.5, 1.0, 1.25, 1.25]);
    assert_eq!(solution.segments, [0, 0, 0, 0, 1]);
    assert_eq!(solution.events[0].stop.as_deref(), Some("cycle complete"));
}

#[test]
fn a_sliding_mode_fails_as_chattering_after_k_firings() {
    for mut solver in solvers() {
        let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.1));
        let solution = RunPlan::new(&sliding_mode(), 2.0, config)
            .with_params(&[])
            .simulate(solver.as_mut());
        let Some(SolveError::Chattering {
            event,
            time,
            count,
            window,
            span,
            ..
        }) = &solution.failure
        else {
            panic!("expected chattering, got {:?}", solution.failure);
        };
        assert_eq!(event, "up");
        assert_eq!(*count, 50);
        assert_eq!(*window, 2e-6);
        assert!(
            *span < *window && (time - 1.0).abs() < 1e-6,
            "{time}, {span}"
        );
        // Bounded work: the 99 firings before the error, not a creep to t_end.
        assert_eq!(solution.stats.n_events, 99);
        assert!(
            solution.stats.n_accepted_steps < 1_000,
            "{:?}",
            solution.stats
        );
        // Everything before the failure is kept: the grid up to t = 1 and the instants.
        assert!(solution.times.contains(&0.9));
        assert_eq!(solution.events.len(), 99);
        let message = solution
            .failure
            .as_ref()
            .expect("failed")
            .describe(&["x".to_string()]);
        assert!(message.contains("`up` is chattering"), "{message}");
        assert!(message.contains("x = "), "{message}");
    }
}

#[test]
fn a_chattering_window_in_seconds_and_the_firing_cap_are_honoured() {
    let mut config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.1));
    config.events.chatter_window = ChatterWindow::Seconds(0.0);
    config.events.max_firings = 500;
    let solution = RunPlan::new(&sliding_mode(), 2.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    let Some(SolveError::TooManyEvents {
        limit,
        event,
        count,
        ..
    }) = &solution.failure
    else {
        panic!("expected too many events, got {:?}", solution.failure);
    };
    assert_eq!((*limit, event.as_str(), *count), (500, "up", 251));
    assert_eq!(solution.stats.n_events, 501);
}

#[test]
fn events_that_retrigger_each_other_fail_with_the_iteration_limit_naming_both() {
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.5));
    let solution = RunPlan::new(&ping_pong(), 2.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new());
    let Some(SolveError::EventIteration {
        time,
        rounds,
        events,
        ..
    }) = &solution.failure
    else {
        panic!("expected EventIteration, got {:?}", solution.failure);
    };
    assert_eq!(*rounds, 100);
    assert_eq!(events, &["flip", "flop"]);
    assert!((time - 1.0).abs() <= 1e-10, "{time}");
    assert_eq!(solution.stats.n_events, 100);
    // The row before the instant is kept.
    assert_eq!(solution.times.last(), Some(time));
    let message = solution
        .failure
        .as_ref()
        .expect("failed")
        .describe(&["x".to_string()]);
    assert!(
        message.contains("after 100 rounds (`flip`, `flop`)"),
        "{message}"
    );
}

#[test]
fn runs_with_events_are_bit_for_bit_reproducible() {
    let params = [9.81, 0.8, 10.0];
    let run = || {
        let config = tight(OutputGrid::Interval(0.01));
        RunPlan::new(&BouncingBall::default(), 10.0, config)
            .with_params(&params)
            .simulate(&mut Dop853::new())
    };
    let (first, second) = (run(), run());
    let bits = |values: &[f64]| {
        values
            .iter()
            .map(|value| value.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&first.times), bits(&second.times));
    assert_eq!(bits(&first.values), bits(&second.values));
    let event_bits = |solution: &Solution| {
        solution
            .events
            .iter()
            .map(|record| {
                (
                    record.time.to_bits(),
                    record.shown[0].value.to_bits(),
                    record
                        .reinits
                        .iter()
                        .map(|change| change.after.to_bits())
                        .collect::<Vec<_>>(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(event_bits(&first), event_bits(&second));
    assert_eq!(first, second);
}

#[test]
fn event_free_models_keep_their_statistics() {
    // The same counts as `stats_snapshot.rs` through a model without events: no root
    // evaluations, restarts or event rows.
    use emtm_runtime::test_models::HarmonicOscillator;
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.5));
    let solution = RunPlan::new(&HarmonicOscillator, 3.0, config)
        .with_params(&[2.0, 8.0, 1.0, 0.0])
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete());
    let stats = solution.stats;
    assert_eq!(
        (
            stats.n_events,
            stats.n_root_evals,
            stats.n_restarts,
            stats.n_event_rounds
        ),
        (0, 0, 0, 0)
    );
    assert_eq!(stats.n_output_points, 7);
    assert!(solution.event_summary.events.is_empty());
    assert_eq!(solution.segments, [0; 7]);
    let _ = Stats::default();
}

/// A model whose single event has the given trigger and actions, with the event values
/// `[2.0, NaN, -1.0, 0.5, 7.0]` and an integer variable.
fn faulty(trigger: Trigger, actions: Vec<Action>) -> ScriptedModel {
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&[1.0, f64::NAN, -1.0, 0.5, 7.0]);
    }
    fn roots(_t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0] - 0.5;
    }
    ScriptedModel::new(&["x"], &[0.0], 0, rates)
        .with_discrete("gear", DiscreteKind::Int, 0.0)
        .with_values(5, values)
        .with_roots(1, roots)
        .with_event("trigger", Trigger::At { time: 0 }, Vec::new())
        .with_event("faulty", trigger, actions)
}

fn failure_of(model: &ScriptedModel) -> SolveError {
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.5));
    RunPlan::new(model, 2.0, config)
        .with_params(&[])
        .simulate(&mut Dopri5::new())
        .failure
        .expect("the run fails")
}

#[test]
fn unusable_event_values_fail_naming_the_event() {
    let error = failure_of(&faulty(Trigger::At { time: 1 }, Vec::new()));
    assert!(
        matches!(&error, SolveError::EventValue { event, what: EventValueKind::AtTime, time, .. }
            if event == "faulty" && *time == 0.0),
        "{error:?}"
    );
    let error = failure_of(&faulty(Trigger::After { event: 0, delay: 2 }, Vec::new()));
    assert!(
        matches!(&error, SolveError::EventValue { event, what: EventValueKind::Delay, value, time, .. }
            if event == "faulty" && *value == -1.0 && *time == 1.0),
        "{error:?}"
    );
    let error = failure_of(&faulty(
        Trigger::When {
            root: 0,
            direction: Direction::Rising,
            hysteresis: Some(2),
            guard: None,
        },
        Vec::new(),
    ));
    assert!(
        matches!(
            &error,
            SolveError::EventValue {
                what: EventValueKind::Hysteresis,
                ..
            }
        ),
        "{error:?}"
    );
    let message = error.describe(&["x".to_string()]);
    assert!(
        message.contains("event `faulty`: its hysteresis is -1 at t = 0 (must be finite and >= 0)"),
        "{message}"
    );
}

#[test]
fn invalid_assignments_and_reinits_fail_naming_event_variable_value_and_time() {
    let error = failure_of(&faulty(
        when(0, Direction::Rising),
        vec![Action::Assign { var: 0, value: 3 }],
    ));
    let SolveError::InvalidAssign {
        event,
        variable,
        value,
        time,
        ..
    } = &error
    else {
        panic!("{error:?}");
    };
    assert_eq!(
        (event.as_str(), variable.as_str(), *value),
        ("faulty", "gear", 0.5)
    );
    assert!((time - 0.5).abs() <= 1e-10);
    let message = error.describe(&["x".to_string()]);
    assert!(message.contains("assigns 0.5 to `gear`"), "{message}");

    let error = failure_of(&faulty(
        when(0, Direction::Rising),
        vec![Action::Reinit {
            y_index: 0,
            value: 1,
        }],
    ));
    assert!(
        matches!(&error, SolveError::NonFiniteReinit { event, y_index: 0, value, .. }
            if event == "faulty" && value.is_nan()),
        "{error:?}"
    );
    assert!(
        error
            .describe(&["x".to_string()])
            .contains("reinitializes x to NaN"),
        "{error}"
    );
}

#[test]
fn tables_that_do_not_fit_the_model_are_input_errors_not_panics() {
    let error = failure_of(&faulty(
        Trigger::When {
            root: 3,
            direction: Direction::Rising,
            hysteresis: None,
            guard: None,
        },
        Vec::new(),
    ));
    assert!(
        matches!(&error, SolveError::Input(InputError::Event { event, .. }) if event == "faulty"),
        "{error:?}"
    );
    let error = failure_of(&faulty(
        Trigger::At { time: 0 },
        vec![Action::Reinit {
            y_index: 5,
            value: 0,
        }],
    ));
    assert!(
        matches!(error, SolveError::Input(InputError::Event { .. })),
        "{error:?}"
    );
    let error = failure_of(&faulty(Trigger::After { event: 9, delay: 0 }, Vec::new()));
    assert!(
        matches!(error, SolveError::Input(InputError::Event { .. })),
        "{error:?}"
    );
}
