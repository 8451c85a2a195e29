//! What solvers hand their results to: the [`Observer`] hook, the ready-made [`Recorder`], the
//! finished [`Solution`], and writers for it ([`csv`]).
//!
//! Solvers only know `Observer`, so a caller can stream samples elsewhere (a plot, a running
//! statistic) without the solver storing them.

pub mod csv;

use crate::error::SolveError;
use crate::model::Model;
use crate::solvers::{Failure, Stats};

/// Receives the solution at each output-grid time, in increasing time order.
pub trait Observer {
    fn record(&mut self, t: f64, y: &[f64]);
}

/// An [`Observer`] that stores every sample and, if given a model, its outputs
/// ([`Model::eval_outputs`]) at the same time.
pub struct Recorder<'m> {
    n_y: usize,
    times: Vec<f64>,
    values: Vec<f64>,
    outputs: Option<ModelOutputs<'m>>,
}

struct ModelOutputs<'m> {
    model: &'m dyn Model,
    /// The prepared parameter vector ([`Model::prepare_params`]).
    params: Vec<f64>,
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
            outputs: None,
        }
    }

    /// Stores `y` and the model's outputs for parameters `params`.
    pub fn with_model_outputs(model: &'m dyn Model, params: &'m [f64]) -> Self {
        let dims = model.dims();
        Recorder {
            n_y: dims.n_y(),
            times: Vec::new(),
            values: Vec::new(),
            outputs: Some(ModelOutputs {
                model,
                // A parameter vector of the wrong length is reported by the system that
                // integrates; the recorder just must not prepare it.
                params: if params.len() == dims.n_params {
                    model.prepare_params(params)
                } else {
                    params.to_vec()
                },
                n_outputs: dims.n_outputs,
                values: Vec::new(),
            }),
        }
    }

    /// Recorded samples so far.
    pub fn n_samples(&self) -> usize {
        self.times.len()
    }

    /// Combine the samples with a solver's result. A failed integration keeps the samples it
    /// produced before failing.
    pub fn finish(self, result: Result<Stats, Box<Failure>>) -> Solution {
        let (stats, failure) = match result {
            Ok(stats) => (stats, None),
            Err(failure) => {
                let Failure { error, stats } = *failure;
                (stats, Some(error))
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
            stats,
            failure,
        }
    }
}

impl Observer for Recorder<'_> {
    fn record(&mut self, t: f64, y: &[f64]) {
        debug_assert_eq!(y.len(), self.n_y);
        self.times.push(t);
        self.values.extend_from_slice(y);
        if let Some(outputs) = &mut self.outputs {
            let start = outputs.values.len();
            outputs.values.resize(start + outputs.n_outputs, 0.0);
            outputs
                .model
                .eval_outputs(t, y, &outputs.params, &mut outputs.values[start..]);
        }
    }
}

/// A trajectory on the output grid: for sample `i`, `times[i]`, `y(i)` and `outputs_at(i)`.
/// If `failure` is set, the samples end where the integration stopped.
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

    /// The last sample's state, if any.
    pub fn last_y(&self) -> Option<&[f64]> {
        self.y(self.n_samples().checked_sub(1)?)
    }

    /// True if the integration reached `t_end`.
    pub fn is_complete(&self) -> bool {
        self.failure.is_none()
    }
}
