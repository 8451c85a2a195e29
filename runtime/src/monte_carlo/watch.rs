//! Watching one sample: an [`Observer`] that evaluates the model's monitored values at every
//! recorded instant (the output grid and both sides of each event instant) and reduces them on
//! the fly — extremes, time integrals, time above a level, rainflow reversals — so that a
//! sample costs no memory proportional to its length.
//!
//! Cycles of a sample are concatenated: time integrals add up cycle by cycle, and the load
//! history rainflow counts is the cycles' histories one after the other.

use crate::model::Model;
use crate::output::{Observer, Sample};

use super::plan::{Plan, Reducer};
use super::stats::rainflow::{Cycle, RainflowCounter, ReversalFilter};

/// A sample's running reductions.
pub struct SampleWatcher<'m> {
    model: &'m dyn Model,
    monitors: Vec<f64>,
    reducers: Vec<Running>,
    reversals: Vec<ReversalFilter>,
    counters: Vec<RainflowCounter>,
    /// Monitor index of each rainflow count.
    rainflow_monitors: Vec<usize>,
    /// Per rainflow count, the cycles closed so far in this sample.
    cycles: Vec<Vec<Cycle>>,
    /// The previous row of the current cycle: time and monitored values.
    previous_t: Option<f64>,
    previous: Vec<f64>,
    /// Simulated time of the cycles finished so far plus the current one's.
    duration: f64,
    cycle_start: f64,
    /// The state of the last row (the start of the next cycle).
    last_y: Vec<f64>,
    last_t: f64,
    /// The current cycle (from 1) and the first in which a summarized value was not finite.
    cycle: u32,
    first_non_finite_cycle: Option<u32>,
}

/// One summary's running value.
#[derive(Clone, Copy, Debug)]
struct Running {
    reducer: Reducer,
    monitor: Option<usize>,
    /// Max, min, final; or the integral (mean, rms, time above/below).
    value: f64,
}

impl<'m> SampleWatcher<'m> {
    pub fn new(model: &'m dyn Model, plan: &Plan) -> SampleWatcher<'m> {
        let reducers = plan
            .summaries
            .iter()
            .map(|s| Running {
                reducer: s.reducer,
                monitor: s.monitor,
                value: initial_value(s.reducer),
            })
            .collect();
        SampleWatcher {
            model,
            monitors: vec![0.0; model.n_monitors()],
            reducers,
            reversals: plan
                .rainflows
                .iter()
                .map(|_| ReversalFilter::new())
                .collect(),
            counters: plan
                .rainflows
                .iter()
                .map(|_| RainflowCounter::new())
                .collect(),
            rainflow_monitors: plan.rainflows.iter().map(|r| r.monitor).collect(),
            cycles: plan.rainflows.iter().map(|_| Vec::new()).collect(),
            previous_t: None,
            previous: vec![0.0; model.n_monitors()],
            duration: 0.0,
            cycle_start: 0.0,
            last_y: Vec::new(),
            last_t: 0.0,
            cycle: 1,
            first_non_finite_cycle: None,
        }
    }

    /// Start watching a new sample (buffers are kept).
    pub fn reset(&mut self) {
        for running in &mut self.reducers {
            running.value = initial_value(running.reducer);
        }
        for filter in &mut self.reversals {
            *filter = ReversalFilter::new();
        }
        for counter in &mut self.counters {
            *counter = RainflowCounter::new();
        }
        for cycles in &mut self.cycles {
            cycles.clear();
        }
        self.previous_t = None;
        self.duration = 0.0;
        self.last_y.clear();
        self.cycle = 1;
        self.first_non_finite_cycle = None;
    }

    /// A new cycle starts: time integrals do not bridge the gap between cycles.
    pub fn start_cycle(&mut self) {
        self.cycle += 1;
        self.duration += self.last_t - self.cycle_start;
        self.previous_t = None;
        self.cycle_start = 0.0;
        self.last_t = 0.0;
    }

    /// The state at the last recorded instant.
    pub fn last_state(&self) -> &[f64] {
        &self.last_y
    }

    /// The first cycle (from 1) in which a summarized value was NaN or infinite.
    pub fn first_non_finite_cycle(&self) -> Option<u32> {
        self.first_non_finite_cycle
    }

    /// Simulated time of the current cycle so far.
    pub fn cycle_time(&self) -> f64 {
        self.last_t - self.cycle_start
    }

    /// The summaries' values for the sample, in plan order, into `values`; and the rainflow
    /// cycles of each count, the residue's half cycles included.
    pub fn finish(&mut self, values: &mut Vec<f64>) -> &[Vec<Cycle>] {
        let total = self.duration + (self.last_t - self.cycle_start);
        values.clear();
        values.extend(self.reducers.iter().map(|running| {
            // A sample of zero length has one value: that is its mean and its rms.
            let only = running.monitor.map_or(f64::NAN, |m| self.previous[m]);
            match running.reducer {
                Reducer::Max | Reducer::Min | Reducer::Final => running.value,
                Reducer::Mean if total > 0.0 => running.value / total,
                Reducer::Rms if total > 0.0 => (running.value / total).sqrt(),
                Reducer::Mean => only,
                Reducer::Rms => only.abs(),
                Reducer::TimeAbove(_) | Reducer::TimeBelow(_) => running.value,
                Reducer::Duration => total,
            }
        }));
        for ((filter, counter), cycles) in self
            .reversals
            .iter_mut()
            .zip(&mut self.counters)
            .zip(&mut self.cycles)
        {
            if let Some(last) = filter.finish() {
                // Only finite values reach the filter, so its turning points are finite.
                let _ = counter.push(last, |c| cycles.push(c));
            }
            counter.finish(|c| cycles.push(c));
        }
        &self.cycles
    }
}

fn initial_value(reducer: Reducer) -> f64 {
    match reducer {
        Reducer::Max => f64::NEG_INFINITY,
        Reducer::Min => f64::INFINITY,
        Reducer::Final => f64::NAN,
        Reducer::Mean
        | Reducer::Rms
        | Reducer::TimeAbove(_)
        | Reducer::TimeBelow(_)
        | Reducer::Duration => 0.0,
    }
}

/// Time the straight line from `(0, a)` to `(dt, b)` spends above `level`.
fn time_above(a: f64, b: f64, level: f64, dt: f64) -> f64 {
    match (a > level, b > level) {
        (true, true) => dt,
        (false, false) => 0.0,
        (true, false) => dt * (a - level) / (a - b),
        (false, true) => dt * (b - level) / (b - a),
    }
}

impl Observer for SampleWatcher<'_> {
    fn record(&mut self, sample: &Sample<'_>) {
        self.model
            .eval_monitors(sample.t, sample.y, sample.params, &mut self.monitors);
        let dt = self.previous_t.map_or(0.0, |t0| sample.t - t0);
        let first = self.previous_t.is_none();
        for running in &mut self.reducers {
            let Some(m) = running.monitor else {
                continue;
            };
            let v = self.monitors[m];
            let v0 = self.previous[m];
            if !v.is_finite() && self.first_non_finite_cycle.is_none() {
                self.first_non_finite_cycle = Some(self.cycle);
            }
            match running.reducer {
                // `f64::max` would skip a NaN; a NaN value must reach the statistics.
                Reducer::Max if v.is_nan() || v > running.value => running.value = v,
                Reducer::Min if v.is_nan() || v < running.value => running.value = v,
                Reducer::Max | Reducer::Min => {}
                Reducer::Final => running.value = v,
                Reducer::Mean if !first => running.value += 0.5 * (v0 + v) * dt,
                Reducer::Rms if !first => running.value += 0.5 * (v0 * v0 + v * v) * dt,
                Reducer::TimeAbove(level) if !first => {
                    running.value += time_above(v0, v, level, dt);
                }
                Reducer::TimeBelow(level) if !first => {
                    running.value += time_above(-v0, -v, -level, dt);
                }
                Reducer::Mean
                | Reducer::Rms
                | Reducer::TimeAbove(_)
                | Reducer::TimeBelow(_)
                | Reducer::Duration => {}
            }
        }
        for (k, &m) in self.rainflow_monitors.iter().enumerate() {
            // A value that is not finite has no place in a load history; the summaries of the
            // sample show it.
            if let Ok(Some(reversal)) = self.reversals[k].push(self.monitors[m]) {
                let cycles = &mut self.cycles[k];
                let _ = self.counters[k].push(reversal, |c| cycles.push(c));
            }
        }
        if first {
            self.cycle_start = sample.t;
        }
        self.previous_t = Some(sample.t);
        self.previous.copy_from_slice(&self.monitors);
        self.last_t = sample.t;
        self.last_y.clear();
        self.last_y.extend_from_slice(sample.y);
    }
}
