//! Running samples: draw the factors of sample `i` from its own stream, simulate its work
//! cycles one after the other (the end state of one is the start of the next), reduce what it
//! watched, and fold the results into statistics.
//!
//! Samples run in parallel in batches; a batch's results come back in index order, so the
//! caller can write one row per sample in order. The statistics themselves are functions of
//! the set of samples only ([`super::stats`]), so neither the thread count nor a split into
//! shards changes a bit of them.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::events::{EventRecord, EventSummary};
use crate::integrate::{Integrate, Stats};
use crate::model::Inputs;
use crate::output::{Observer, Sample};
use crate::run::RunPlan;
use crate::solvers::Solver;
use crate::system::MechanicalSystem;

use super::correlation::CorrelatedNormals;
use super::plan::Plan;
use super::random::SampleStream;
use super::stats::rainflow::Cycle;
use super::stats::{Histogram, RainflowMatrix, ScalarStats, SketchConfig};
use super::watch::SampleWatcher;

/// How many failed samples a summary lists (all are counted).
pub const MAX_FAILURES_LISTED: usize = 1000;

/// How many samples with a cycle that ran to `t_end` a summary lists (all are counted).
pub const MAX_SAMPLES_AT_T_END_LISTED: usize = 1000;

/// How samples are drawn and run, apart from the run of one cycle ([`RunPlan`]) and what is
/// drawn ([`Plan`]).
#[derive(Clone, Debug)]
pub struct Settings {
    pub seed: u64,
    /// Worker threads (at least 1).
    pub threads: usize,
    /// Samples run between two folds of the results (and rows handed out): bounds the
    /// results held at once.
    pub batch: u64,
}

/// One sample's result, as the caller writes it (one row of `samples.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleResult {
    pub index: u64,
    /// The drawn factors: per-sample ones, then each cycle's per-cycle ones.
    pub factors: Vec<f64>,
    /// The summaries' values (empty for a failed sample).
    pub values: Vec<f64>,
    pub failure: Option<FailedSample>,
    pub stats: Stats,
    /// Cycles that reached `t_end` rather than ending by a `stop` action.
    pub cycles_at_t_end: u32,
    /// The events with `warn` actions that fired in any cycle of the sample, each once.
    pub warned: Vec<String>,
}

/// A sample that could not be completed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedSample {
    pub index: u64,
    /// The work cycle (from 1) that failed.
    pub cycle: u32,
    pub reason: String,
    /// The factors drawn up to the failure (SI), as in [`SampleResult::factors`].
    pub factors: Vec<f64>,
}

/// A set of sample indices as sorted, disjoint half-open ranges.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IndexSet {
    pub ranges: Vec<(u64, u64)>,
}

impl IndexSet {
    /// The number of indices. Saturating, so that a set read from a damaged file (a
    /// reversed range) cannot overflow; such a set fails [`IndexSet::check_within`].
    pub fn len(&self) -> u64 {
        self.ranges
            .iter()
            .fold(0u64, |n, (a, b)| n.saturating_add(b.saturating_sub(*a)))
    }

    /// Whether `index` is in the set.
    pub fn contains(&self, index: u64) -> bool {
        let at = self.ranges.partition_point(|r| r.1 <= index);
        self.ranges.get(at).is_some_and(|r| r.0 <= index)
    }

    /// Check what [`IndexSet::insert`] guarantees of a set read back from a file: every range
    /// non-empty and inside `within`, the ranges sorted and disjoint.
    pub fn check_within(&self, within: std::ops::Range<u64>) -> Result<(), String> {
        let mut previous_end = within.start;
        for &(a, b) in &self.ranges {
            if a >= b {
                return Err(format!(
                    "the sample range {a}..{b} is {}",
                    if a > b { "reversed" } else { "empty" }
                ));
            }
            if a < within.start || b > within.end {
                return Err(format!(
                    "the sample range {a}..{b} lies outside {}..{}",
                    within.start, within.end
                ));
            }
            if a < previous_end {
                return Err(format!(
                    "the sample range {a}..{b} overlaps or precedes the one before it"
                ));
            }
            previous_end = b;
        }
        Ok(())
    }

    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Add `[a, b)`; `None` if it overlaps indices already in the set.
    pub fn insert(&mut self, a: u64, b: u64) -> Option<()> {
        if a >= b {
            return Some(());
        }
        let at = self.ranges.partition_point(|r| r.0 < a);
        if at > 0 && self.ranges[at - 1].1 > a {
            return None;
        }
        if at < self.ranges.len() && self.ranges[at].0 < b {
            return None;
        }
        self.ranges.insert(at, (a, b));
        // Coalesce neighbours so that equal sets have equal representations.
        let mut merged: Vec<(u64, u64)> = Vec::with_capacity(self.ranges.len());
        for &(a, b) in &self.ranges {
            match merged.last_mut() {
                Some(last) if last.1 == a => last.1 = b,
                _ => merged.push((a, b)),
            }
        }
        self.ranges = merged;
        Some(())
    }
}

/// The statistics of a set of samples: exactly mergeable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Accumulators {
    /// Every sample run, failed or not.
    pub indices: IndexSet,
    pub n_failed: u64,
    /// Per summary, over the completed samples.
    pub summaries: Vec<ScalarStats>,
    pub histograms: Vec<Option<Histogram>>,
    /// Per rainflow count, over the completed samples.
    pub rainflows: Vec<RainflowMatrix>,
    /// Per factor, every value drawn (a per-cycle factor once per cycle) in the completed
    /// samples.
    pub factors: Vec<ScalarStats>,
    /// The failed samples with the lowest indices.
    pub failures: Vec<FailedSample>,
    pub n_steps: u64,
    pub n_rejected_steps: u64,
    pub n_rhs_evals: u64,
    /// Jacobians and iteration-matrix decompositions of an implicit solver (0 for explicit
    /// ones; absent from results written before implicit solvers existed).
    #[serde(default)]
    pub n_jacobian_evals: u64,
    #[serde(default)]
    pub n_lu_decompositions: u64,
    pub n_events: u64,
    /// Cycles (of completed samples) that ran to `t_end` instead of ending by a `stop`.
    pub n_cycles_at_t_end: u64,
    /// Per event with `warn` actions, by name: the completed samples in which it fired. An
    /// event that never fired has no entry (absent from results written before warnings).
    #[serde(default)]
    pub warned_samples: BTreeMap<String, u64>,
    /// Completed samples with at least one cycle that ran to `t_end`, and the lowest of their
    /// indices (absent from results written before they were recorded).
    #[serde(default)]
    pub n_samples_at_t_end: u64,
    #[serde(default)]
    pub samples_at_t_end: Vec<u64>,
}

impl Accumulators {
    /// Empty statistics for `plan`; fails on thresholds or classes the statistics cannot
    /// hold (the compiler has checked them, so only a hand-made plan can).
    pub fn new(plan: &Plan) -> Result<Accumulators, String> {
        let stats = |thresholds: &[f64]| {
            ScalarStats::new(thresholds, SketchConfig::default()).map_err(|e| e.to_string())
        };
        let summaries = plan
            .summaries
            .iter()
            .map(|s| stats(&s.exceed))
            .collect::<Result<_, _>>()?;
        let histograms = plan
            .summaries
            .iter()
            .map(|s| {
                s.histogram
                    .map(|b| Histogram::new(b.lo, b.hi, b.count as usize))
                    .transpose()
                    .map_err(|e| e.to_string())
            })
            .collect::<Result<_, _>>()?;
        let rainflows = plan
            .rainflows
            .iter()
            .map(|r| {
                let (mean_lo, mean_hi, mean_count) = match r.mean {
                    Some(m) => (m.lo, m.hi, m.count as usize),
                    None => (f64::MIN, f64::MAX, 1),
                };
                RainflowMatrix::new(
                    r.range.hi,
                    r.range.count as usize,
                    mean_lo,
                    mean_hi,
                    mean_count,
                )
                .map_err(|e| e.to_string())
            })
            .collect::<Result<_, _>>()?;
        let factors = plan
            .factors
            .iter()
            .map(|_| stats(&[]))
            .collect::<Result<_, _>>()?;
        Ok(Accumulators {
            indices: IndexSet::default(),
            n_failed: 0,
            summaries,
            histograms,
            rainflows,
            factors,
            failures: Vec::new(),
            n_steps: 0,
            n_rejected_steps: 0,
            n_rhs_evals: 0,
            n_jacobian_evals: 0,
            n_lu_decompositions: 0,
            n_events: 0,
            n_cycles_at_t_end: 0,
            warned_samples: BTreeMap::new(),
            n_samples_at_t_end: 0,
            samples_at_t_end: Vec::new(),
        })
    }

    /// Fold in one sample. Samples may arrive in any order.
    pub fn add(&mut self, plan: &Plan, result: &SampleResult, cycles: &[Vec<Cycle>]) {
        let _ = self.indices.insert(result.index, result.index + 1);
        self.n_steps += result.stats.n_accepted_steps;
        self.n_rejected_steps += result.stats.n_rejected_steps;
        self.n_rhs_evals += result.stats.n_rhs_evals;
        self.n_jacobian_evals += result.stats.n_jacobian_evals;
        self.n_lu_decompositions += result.stats.n_lu_decompositions;
        self.n_events += result.stats.n_events;
        if let Some(failure) = &result.failure {
            self.n_failed += 1;
            self.failures.push(failure.clone());
            self.trim_failures();
            return;
        }
        self.n_cycles_at_t_end += u64::from(result.cycles_at_t_end);
        if result.cycles_at_t_end > 0 {
            self.n_samples_at_t_end += 1;
            self.samples_at_t_end.push(result.index);
            trim_indices(&mut self.samples_at_t_end);
        }
        for event in &result.warned {
            *self.warned_samples.entry(event.clone()).or_insert(0) += 1;
        }
        let per_cycle: Vec<usize> = (0..plan.factors.len())
            .filter(|&k| plan.factors[k].per_cycle)
            .collect();
        let mut values = result.factors.iter();
        for (k, factor) in plan.factors.iter().enumerate() {
            if !factor.per_cycle
                && let Some(&v) = values.next()
            {
                self.factors[k].add(v);
            }
        }
        for (j, &v) in values.enumerate() {
            if let Some(&k) = per_cycle.get(j % per_cycle.len().max(1)) {
                self.factors[k].add(v);
            }
        }
        for (k, &v) in result.values.iter().enumerate() {
            self.summaries[k].add(v);
            if let Some(h) = &mut self.histograms[k] {
                h.add(v);
            }
        }
        for (matrix, list) in self.rainflows.iter_mut().zip(cycles) {
            for cycle in list {
                matrix.add(cycle);
            }
        }
    }

    /// Combine with the statistics of another, disjoint set of samples.
    pub fn merge(&mut self, other: &Accumulators) -> Result<(), String> {
        if self.summaries.len() != other.summaries.len()
            || self.histograms.len() != other.histograms.len()
            || self.rainflows.len() != other.rainflows.len()
            || self.factors.len() != other.factors.len()
        {
            return Err("the results summarize different quantities".into());
        }
        for &(a, b) in &other.indices.ranges {
            if self.indices.insert(a, b).is_none() {
                return Err(format!("samples {a}..{b} are in both results"));
            }
        }
        let sum = |a: u64, b: u64| {
            a.checked_add(b)
                .ok_or_else(|| "the counts of the results overflow".to_string())
        };
        self.n_failed = sum(self.n_failed, other.n_failed)?;
        for (mine, theirs) in self.summaries.iter_mut().zip(&other.summaries) {
            mine.merge(theirs).map_err(|e| e.to_string())?;
        }
        for (mine, theirs) in self.histograms.iter_mut().zip(&other.histograms) {
            match (mine, theirs) {
                (Some(mine), Some(theirs)) => mine.merge(theirs).map_err(|e| e.to_string())?,
                (None, None) => {}
                _ => return Err("the histograms differ".into()),
            }
        }
        for (mine, theirs) in self.rainflows.iter_mut().zip(&other.rainflows) {
            mine.merge(theirs).map_err(|e| e.to_string())?;
        }
        for (mine, theirs) in self.factors.iter_mut().zip(&other.factors) {
            mine.merge(theirs).map_err(|e| e.to_string())?;
        }
        self.failures.extend(other.failures.iter().cloned());
        self.trim_failures();
        self.n_steps = sum(self.n_steps, other.n_steps)?;
        self.n_rejected_steps = sum(self.n_rejected_steps, other.n_rejected_steps)?;
        self.n_rhs_evals = sum(self.n_rhs_evals, other.n_rhs_evals)?;
        self.n_jacobian_evals = sum(self.n_jacobian_evals, other.n_jacobian_evals)?;
        self.n_lu_decompositions = sum(self.n_lu_decompositions, other.n_lu_decompositions)?;
        self.n_events = sum(self.n_events, other.n_events)?;
        self.n_cycles_at_t_end = sum(self.n_cycles_at_t_end, other.n_cycles_at_t_end)?;
        for (event, n) in &other.warned_samples {
            let mine = self.warned_samples.entry(event.clone()).or_insert(0);
            *mine = sum(*mine, *n)?;
        }
        self.n_samples_at_t_end = sum(self.n_samples_at_t_end, other.n_samples_at_t_end)?;
        self.samples_at_t_end
            .extend(other.samples_at_t_end.iter().copied());
        trim_indices(&mut self.samples_at_t_end);
        Ok(())
    }

    fn trim_failures(&mut self) {
        self.failures.sort_by_key(|f| f.index);
        self.failures.truncate(MAX_FAILURES_LISTED);
    }
}

/// Keep the lowest [`MAX_SAMPLES_AT_T_END_LISTED`] indices, in order.
fn trim_indices(indices: &mut Vec<u64>) {
    indices.sort_unstable();
    indices.dedup();
    indices.truncate(MAX_SAMPLES_AT_T_END_LISTED);
}

/// Runs samples of one model and plan.
pub struct Sampler<'m> {
    /// One work cycle: the model, the inputs the factors are written into, its `t_end`
    /// (a `stop` may end a cycle earlier) and the solver settings.
    run: RunPlan<'m>,
    plan: &'m Plan,
    correlation: Option<CorrelatedNormals>,
    settings: Settings,
    y_names: Vec<String>,
}

/// What one worker thread reuses from sample to sample.
struct Worker<'m> {
    solver: Box<dyn Solver>,
    watcher: SampleWatcher<'m>,
    /// The base inputs with the factors drawn last.
    inputs: Inputs,
    /// Independent standard normals of the Gaussian factors, and the same correlated.
    normals: Vec<f64>,
    correlated: Vec<f64>,
    values: Vec<f64>,
}

impl<'m> Sampler<'m> {
    /// Samples of the work cycle `run` with the factors of `plan` drawn into its inputs.
    /// Fails if the correlations do not form a positive definite matrix.
    pub fn new(
        run: RunPlan<'m>,
        plan: &'m Plan,
        settings: Settings,
    ) -> Result<Sampler<'m>, String> {
        let correlation = if plan.correlations.is_empty() {
            None
        } else {
            Some(
                CorrelatedNormals::new(plan.factors.len(), &plan.correlations)
                    .map_err(|e| e.to_string())?,
            )
        };
        Ok(Sampler {
            y_names: run.model.y_names(),
            run,
            plan,
            correlation,
            settings,
        })
    }

    /// Run the samples `indices` (in batches of [`Settings::batch`]) with solvers from `make_solver`,
    /// folding them into `acc` and handing each to `sink` in index order. Stops starting
    /// samples once `cancel` is set; returns whether every index ran.
    pub fn run(
        &self,
        indices: std::ops::Range<u64>,
        make_solver: &(dyn Fn() -> Box<dyn Solver> + Sync),
        cancel: &AtomicBool,
        acc: &mut Accumulators,
        sink: &mut dyn FnMut(&SampleResult),
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<bool, String> {
        // More threads than samples would only sit idle (and a huge count would take long to
        // start).
        let n_indices = indices.end.saturating_sub(indices.start).max(1);
        let threads = (self.settings.threads.max(1) as u64).min(n_indices) as usize;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| format!("cannot start {} threads: {e}", self.settings.threads))?;
        let mut start = indices.start;
        while start < indices.end {
            if cancel.load(Ordering::Relaxed) {
                return Ok(false);
            }
            let end = indices
                .end
                .min(start.saturating_add(self.settings.batch.max(1)));
            let results: Vec<Option<(SampleResult, Vec<Vec<Cycle>>)>> = pool.install(|| {
                (start..end)
                    .into_par_iter()
                    .map_init(
                        || self.worker(make_solver()),
                        |worker, index| {
                            if cancel.load(Ordering::Relaxed) {
                                return None;
                            }
                            let mut result = self.run_sample(worker, index, None);
                            let cycles = worker.watcher.finish(&mut worker.values).to_vec();
                            let bad_cycle = worker.watcher.first_non_finite_cycle();
                            self.take_values(&mut result, &worker.values, bad_cycle);
                            progress(1);
                            Some((result, cycles))
                        },
                    )
                    .collect()
            });
            let mut complete = true;
            for entry in &results {
                match entry {
                    Some((result, cycles)) => {
                        acc.add(self.plan, result, cycles);
                        sink(result);
                    }
                    None => complete = false,
                }
            }
            if !complete {
                return Ok(false);
            }
            start = end;
        }
        Ok(true)
    }

    /// Run sample `index` alone, also handing its rows to `observer` (times continue from
    /// cycle to cycle).
    pub fn replay(
        &self,
        index: u64,
        solver: Box<dyn Solver>,
        observer: &mut dyn Observer,
    ) -> SampleResult {
        let mut worker = self.worker(solver);
        let mut result = self.run_sample(&mut worker, index, Some(observer));
        let _ = worker.watcher.finish(&mut worker.values);
        let bad_cycle = worker.watcher.first_non_finite_cycle();
        self.take_values(&mut result, &worker.values, bad_cycle);
        result
    }

    /// A completed sample's summaries; one that is not a finite number fails the sample (a
    /// NaN or an infinity in what it watched), since no statistic can take it.
    fn take_values(&self, result: &mut SampleResult, values: &[f64], bad_cycle: Option<u32>) {
        if result.failure.is_some() {
            return;
        }
        let bad = self
            .plan
            .summaries
            .iter()
            .zip(values)
            .find(|(_, v)| !v.is_finite());
        match bad {
            Some((spec, value)) => {
                result.failure = Some(FailedSample {
                    index: result.index,
                    cycle: bad_cycle.unwrap_or(self.plan.cycles.max(1)),
                    reason: format!("summary `{}` is {value}, not a finite number", spec.name),
                    factors: result.factors.clone(),
                });
            }
            None => result.values = values.to_vec(),
        }
    }

    fn worker(&self, solver: Box<dyn Solver>) -> Worker<'m> {
        Worker {
            solver,
            watcher: SampleWatcher::new(self.run.model, self.plan),
            inputs: self.run.inputs.clone(),
            normals: vec![0.0; self.plan.factors.len()],
            correlated: vec![0.0; self.plan.factors.len()],
            values: Vec::new(),
        }
    }

    /// Draw the factors flagged `per_cycle == which` into the worker's parameters.
    fn draw(
        &self,
        worker: &mut Worker<'_>,
        stream: &mut SampleStream,
        which: bool,
        log: &mut Vec<f64>,
    ) {
        let factors = &self.plan.factors;
        for (k, factor) in factors.iter().enumerate() {
            if factor.per_cycle == which && factor.distribution.is_gaussian() {
                worker.normals[k] = stream.standard_normal();
            }
        }
        worker.correlated.clone_from(&worker.normals);
        if let Some(c) = &self.correlation {
            // The vectors have one entry per factor, as the factor was built for.
            let _ = c.apply(&mut worker.correlated);
        }
        for (k, factor) in factors.iter().enumerate() {
            if factor.per_cycle != which {
                continue;
            }
            let value = if factor.distribution.is_gaussian() {
                factor
                    .distribution
                    .from_standard_normal(worker.correlated[k])
                    .unwrap_or(f64::NAN)
            } else {
                stream.draw(&factor.distribution)
            };
            worker.inputs.params_mut()[factor.param] = value;
            log.push(value);
        }
    }

    fn run_sample(
        &self,
        worker: &mut Worker<'_>,
        index: u64,
        mut observer: Option<&mut dyn Observer>,
    ) -> SampleResult {
        let mut stream = SampleStream::new(self.settings.seed, index);
        let mut factors = Vec::new();
        worker.watcher.reset();
        self.draw(worker, &mut stream, false, &mut factors);
        let mut stats = Stats::default();
        let mut failure = None;
        let mut time_offset = 0.0;
        let mut cycles_at_t_end = 0;
        let mut warned = Vec::new();
        for cycle in 0..self.plan.cycles.max(1) {
            self.draw(worker, &mut stream, true, &mut factors);
            let mut system = match MechanicalSystem::new(self.run.model, &worker.inputs) {
                Ok(system) => system,
                Err(error) => {
                    failure = Some(FailedSample {
                        index,
                        cycle: cycle + 1,
                        reason: error.to_string(),
                        factors: Vec::new(),
                    });
                    break;
                }
            };
            let y0 = if cycle == 0 {
                system.initial_state()
            } else {
                worker.watcher.start_cycle();
                worker.watcher.last_state().to_vec()
            };
            let outcome = match observer.as_deref_mut() {
                Some(extra) => {
                    let mut tee = Tee {
                        watcher: &mut worker.watcher,
                        extra,
                        time_offset,
                        seq_offset: stats.n_events,
                    };
                    worker.solver.integrate(
                        &mut system,
                        0.0,
                        &y0,
                        self.run.t_end,
                        &self.run.config,
                        &mut tee,
                    )
                }
                None => worker.solver.integrate(
                    &mut system,
                    0.0,
                    &y0,
                    self.run.t_end,
                    &self.run.config,
                    &mut worker.watcher,
                ),
            };
            match outcome {
                Ok(outcome) => {
                    add_stats(&mut stats, &outcome.stats);
                    note_warnings(&mut warned, &outcome.events);
                    if outcome.events.stop.is_none() {
                        cycles_at_t_end += 1;
                    }
                }
                Err(f) => {
                    add_stats(&mut stats, &f.stats);
                    note_warnings(&mut warned, &f.events);
                    failure = Some(FailedSample {
                        index,
                        cycle: cycle + 1,
                        reason: f.error.describe(&self.y_names),
                        factors: Vec::new(),
                    });
                    break;
                }
            }
            time_offset += worker.watcher.cycle_time();
        }
        if let Some(failure) = &mut failure {
            failure.factors.clone_from(&factors);
        }
        SampleResult {
            index,
            factors,
            values: Vec::new(),
            failure,
            stats,
            cycles_at_t_end,
            warned,
        }
    }
}

/// Add the warning events that fired in one cycle to the sample's list (each once).
fn note_warnings(warned: &mut Vec<String>, events: &EventSummary) {
    for event in events.fired_warnings() {
        if !warned.contains(&event.name) {
            warned.push(event.name.clone());
        }
    }
}

fn add_stats(total: &mut Stats, more: &Stats) {
    total.add(more);
}

/// The watcher and a second observer, which sees times (and event numbers) run on across
/// cycles.
struct Tee<'a, 'm> {
    watcher: &'a mut SampleWatcher<'m>,
    extra: &'a mut dyn Observer,
    time_offset: f64,
    /// Events of the earlier cycles.
    seq_offset: u64,
}

impl Observer for Tee<'_, '_> {
    fn record(&mut self, sample: &Sample<'_>) {
        self.watcher.record(sample);
        let shifted = Sample {
            t: sample.t + self.time_offset,
            ..*sample
        };
        self.extra.record(&shifted);
    }

    fn event(&mut self, record: &EventRecord) {
        let mut shifted = record.clone();
        shifted.time += self.time_offset;
        shifted.seq += self.seq_offset;
        self.extra.event(&shifted);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(ranges: &[(u64, u64)]) -> IndexSet {
        IndexSet {
            ranges: ranges.to_vec(),
        }
    }

    #[test]
    fn an_index_set_read_back_is_checked_against_its_slice() {
        assert_eq!(set(&[(0, 3), (5, 9)]).check_within(0..10), Ok(()));
        let reversed = set(&[(300, 6)]);
        assert_eq!(
            reversed.check_within(0..500),
            Err("the sample range 300..6 is reversed".to_string())
        );
        // A reversed range cannot overflow the count either.
        assert_eq!(reversed.len(), 0);
        assert!(set(&[(4, 4)]).check_within(0..10).is_err());
        assert!(set(&[(0, 11)]).check_within(0..10).is_err());
        assert!(set(&[(0, 3)]).check_within(1..10).is_err());
        assert!(set(&[(0, 5), (4, 9)]).check_within(0..10).is_err());
        assert!(set(&[(5, 9), (0, 3)]).check_within(0..10).is_err());
        assert_eq!(
            set(&[(0, u64::MAX), (u64::MAX - 1, u64::MAX)]).len(),
            u64::MAX
        );
    }

    #[test]
    fn membership_follows_the_half_open_ranges() {
        let indices = set(&[(2, 4), (7, 8)]);
        let members: Vec<u64> = (0..10).filter(|&i| indices.contains(i)).collect();
        assert_eq!(members, [2, 3, 7]);
        assert!(!IndexSet::default().contains(0));
    }

    #[test]
    fn merging_counts_that_overflow_is_an_error() {
        let plan = Plan {
            factors: Vec::new(),
            correlations: Vec::new(),
            cycles: 1,
            summaries: Vec::new(),
            rainflows: Vec::new(),
            quantiles: Vec::new(),
        };
        let mut a = Accumulators::new(&plan).expect("empty plan");
        let mut b = a.clone();
        a.n_failed = u64::MAX;
        let _ = a.indices.insert(0, 1);
        b.n_failed = 1;
        let _ = b.indices.insert(1, 2);
        assert_eq!(
            a.merge(&b),
            Err("the counts of the results overflow".to_string())
        );
    }

    #[test]
    fn the_samples_at_t_end_merge_to_the_lowest_indices() {
        let plan = Plan {
            factors: Vec::new(),
            correlations: Vec::new(),
            cycles: 1,
            summaries: Vec::new(),
            rainflows: Vec::new(),
            quantiles: Vec::new(),
        };
        let mut a = Accumulators::new(&plan).expect("empty plan");
        let mut b = a.clone();
        a.n_samples_at_t_end = 2;
        a.samples_at_t_end = vec![5, 1200];
        b.n_samples_at_t_end = 1000;
        b.samples_at_t_end = (2000..3000).collect();
        a.merge(&b).expect("disjoint");
        assert_eq!(a.n_samples_at_t_end, 1002);
        assert_eq!(a.samples_at_t_end.len(), MAX_SAMPLES_AT_T_END_LISTED);
        assert_eq!(a.samples_at_t_end[..3], [5, 1200, 2000]);
        assert_eq!(a.samples_at_t_end.last(), Some(&2997));
    }
}
