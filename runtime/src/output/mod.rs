//! What runs hand their results to: the [`Observer`] hook (the driver's, re-exported here),
//! the ready-made [`Recorder`], the finished [`Solution`], and writers for it ([`csv`]).
//!
//! The driver only knows `Observer`, so a caller can stream samples elsewhere (a plot, a
//! running statistic) without the solver storing them.

pub mod csv;

pub use crate::integrate::{Observer, Sample};

use crate::error::SolveError;
use crate::events::{EventRecord, EventSummary};
use crate::integrate::{Failure, Outcome, RunResult, Stats};
use crate::model::Model;

/// An [`Observer`] that stores every sample and event record and, if given a model, its
/// outputs ([`Model::eval_outputs`]) at each sample.
pub struct Recorder<'m> {
    n_y: usize,
    times: Vec<f64>,
    values: Vec<f64>,
    segments: Vec<u64>,
    n_discrete: usize,
    discrete: Vec<f64>,
    events: Vec<EventRecord>,
    outputs: Option<ModelOutputs<'m>>,
}

struct ModelOutputs<'m> {
    model: &'m dyn Model,
    n_outputs: usize,
    values: Vec<f64>,
}

impl<'m> Recorder<'m> {
    /// Stores `y` only.
    pub fn new(n_y: usize) -> Self {
        Recorder {
            n_y,
            times: Vec::new(),
            values: Vec::new(),
            segments: Vec::new(),
            n_discrete: 0,
            discrete: Vec::new(),
            events: Vec::new(),
            outputs: None,
        }
    }

    /// Stores `y`, the discrete values and the model's outputs, computed with each sample's
    /// parameters ([`Sample::params`]).
    pub fn with_model_outputs(model: &'m dyn Model) -> Self {
        let dims = model.dims();
        Recorder {
            n_discrete: model.discrete_vars().len(),
            outputs: Some(ModelOutputs {
                model,
                n_outputs: dims.n_outputs,
                values: Vec::new(),
            }),
            ..Recorder::new(dims.n_y())
        }
    }

    /// Recorded samples so far.
    pub fn n_samples(&self) -> usize {
        self.times.len()
    }

    /// Combine the samples with a solver's result. A failed integration keeps the samples it
    /// produced before failing.
    pub fn finish(self, result: RunResult) -> Solution {
        let (stats, event_summary, failure) = match result {
            Ok(Outcome { stats, events }) => (stats, events, None),
            Err(failure) => {
                let Failure {
                    error,
                    stats,
                    events,
                } = *failure;
                (stats, events, Some(error))
            }
        };
        let (n_outputs, outputs) = match self.outputs {
            Some(model_outputs) => (model_outputs.n_outputs, model_outputs.values),
            None => (0, Vec::new()),
        };
        Solution {
            times: self.times,
            values: self.values,
            n_y: self.n_y,
            outputs,
            n_outputs,
            segments: self.segments,
            discrete: self.discrete,
            n_discrete: self.n_discrete,
            events: self.events,
            event_summary,
            stats,
            failure,
        }
    }
}

impl Observer for Recorder<'_> {
    fn record(&mut self, sample: &Sample<'_>) {
        debug_assert_eq!(sample.y.len(), self.n_y);
        self.times.push(sample.t);
        self.values.extend_from_slice(sample.y);
        self.segments.push(sample.segment);
        // A fixed width per sample, whatever the system reports.
        let start = self.discrete.len();
        self.discrete.resize(start + self.n_discrete, 0.0);
        for (slot, value) in self.discrete[start..].iter_mut().zip(sample.discrete) {
            *slot = *value;
        }
        if let Some(outputs) = &mut self.outputs {
            let start = outputs.values.len();
            outputs.values.resize(start + outputs.n_outputs, 0.0);
            outputs.model.eval_outputs(
                sample.t,
                sample.y,
                sample.params,
                &mut outputs.values[start..],
            );
        }
    }

    fn event(&mut self, record: &EventRecord) {
        self.events.push(record.clone());
    }
}

/// A trajectory on the output grid (and at both sides of every event instant): for sample
/// `i`, `times[i]`, `y(i)`, `outputs_at(i)`, `segments[i]` and `discrete_at(i)`. If `failure`
/// is set, the samples end where the integration stopped.
#[must_use]
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub times: Vec<f64>,
    /// Row-major, `n_y` values per sample.
    pub values: Vec<f64>,
    pub n_y: usize,
    /// Row-major, `n_outputs` values per sample (empty without a model).
    pub outputs: Vec<f64>,
    pub n_outputs: usize,
    /// The segment of each sample ([`Sample::segment`]).
    pub segments: Vec<u64>,
    /// Row-major, `n_discrete` discrete values per sample.
    pub discrete: Vec<f64>,
    pub n_discrete: usize,
    /// Every event firing, in order.
    pub events: Vec<EventRecord>,
    /// Counts per event and the stop, if an event ended the run.
    pub event_summary: EventSummary,
    pub stats: Stats,
    pub failure: Option<SolveError>,
}

impl Solution {
    pub fn n_samples(&self) -> usize {
        self.times.len()
    }

    /// The state at sample `sample_idx`, if there is such a sample.
    pub fn y(&self, sample_idx: usize) -> Option<&[f64]> {
        if sample_idx >= self.n_samples() {
            return None;
        }
        self.values
            .get(sample_idx * self.n_y..(sample_idx + 1) * self.n_y)
    }

    /// The outputs at sample `sample_idx` (empty if none were recorded), if there is such a
    /// sample.
    pub fn outputs_at(&self, sample_idx: usize) -> Option<&[f64]> {
        if sample_idx >= self.n_samples() {
            return None;
        }
        self.outputs
            .get(sample_idx * self.n_outputs..(sample_idx + 1) * self.n_outputs)
    }

    /// The discrete values at sample `sample_idx`, if there is such a sample.
    pub fn discrete_at(&self, sample_idx: usize) -> Option<&[f64]> {
        if sample_idx >= self.n_samples() {
            return None;
        }
        self.discrete
            .get(sample_idx * self.n_discrete..(sample_idx + 1) * self.n_discrete)
    }

    /// The last sample's state, if any.
    pub fn last_y(&self) -> Option<&[f64]> {
        self.y(self.n_samples().checked_sub(1)?)
    }

    /// True if the integration reached `t_end` or was stopped by an event.
    pub fn is_complete(&self) -> bool {
        self.failure.is_none()
    }
}
