//! `summary.json`: a Monte-Carlo run's statistics (combined by `emtm merge`, [`crate::merge`]).
//!
//! A summary holds a header (what was run: model fingerprint, seed, sample count, solver
//! settings, the plan, the units of each quantity), the mergeable accumulator state, and the
//! statistics derived from them. The derived part is a pure function of header and state, so
//! merging the shards' states and deriving again gives the very bytes a single run writes.

use std::path::Path;

use anyhow::{Context, Result, bail};
use emtm_runtime::monte_carlo::plan::Plan;
use emtm_runtime::monte_carlo::runner::{Accumulators, FailedSample};
use emtm_runtime::monte_carlo::stats::{Histogram, RainflowMatrix, ScalarStats, fit};
use serde::{Deserialize, Serialize};

/// Identifies the layout of `summary.json`; bumped on incompatible changes.
pub const FORMAT: &str = "emtm-summary-1";

/// A reported quantity's unit: values are divided by `scale` to be read in `text`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    pub text: String,
    pub scale: f64,
}

/// What was run; equal in every shard of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    pub emtm_version: String,
    pub model: String,
    /// SHA-256 of the model's source files, the `--set` overrides and the model name.
    pub model_hash: String,
    pub seed: u64,
    /// Samples of the whole run (all shards).
    pub samples: u64,
    pub cycles: u32,
    /// Simulated time of one cycle, s.
    pub t_end: f64,
    pub dt_out: f64,
    pub solver: String,
    pub rtol: f64,
    pub atol: f64,
    /// How sample `i`'s random stream is derived from the seed.
    pub random_streams: String,
    pub plan: Plan,
    pub factor_units: Vec<Unit>,
    pub summary_units: Vec<Unit>,
    pub rainflow_units: Vec<Unit>,
    /// Each summary's reduction as written in the model (`max(abs(force))`).
    pub summary_texts: Vec<String>,
    /// The events with `warn` actions, in declaration order (absent from summaries written
    /// before warnings).
    #[serde(default)]
    pub warning_events: Vec<WarningEvent>,
}

/// An event with `warn` actions: its name and their texts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WarningEvent {
    pub event: String,
    pub texts: Vec<String>,
}

/// How many completed samples fired a warning event: an exact count, summed over shards.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WarningReport {
    pub event: String,
    pub texts: Vec<String>,
    /// Completed samples in which the event fired at least once.
    pub samples: u64,
}

/// The slice of sample indices one shard ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
    pub first: u64,
    pub end: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    #[serde(flatten)]
    pub header: Header,
    pub shard: Option<Shard>,
    /// Not every sample of the run (or of the shard) ran: interrupted, or shards missing.
    pub partial: bool,
    /// Samples run, the failed ones included; the statistics are over `completed - failed`.
    pub completed: u64,
    pub failed: u64,
    pub factors: Vec<QuantityReport>,
    pub summaries: Vec<QuantityReport>,
    pub rainflows: Vec<RainflowReport>,
    pub failures: Vec<FailedSample>,
    /// Every warning event, with the number of completed samples that fired it.
    #[serde(default)]
    pub warnings: Vec<WarningReport>,
    pub work: Work,
    /// The mergeable statistics (SI).
    pub state: Accumulators,
}

/// Solver work over all samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Work {
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    /// Jacobians and iteration-matrix decompositions of an implicit solver (0 otherwise).
    #[serde(default)]
    pub jacobian_evaluations: u64,
    #[serde(default)]
    pub lu_decompositions: u64,
    pub events: u64,
    /// Cycles of the completed samples that reached `t_end` instead of a `stop` action.
    pub cycles_at_t_end: u64,
    /// Completed samples with such a cycle, and the first 1000 of them by index.
    #[serde(default)]
    pub samples_at_t_end: u64,
    #[serde(default)]
    pub first_samples_at_t_end: Vec<u64>,
}

/// Statistics of one quantity over the samples, in its unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuantityReport {
    pub name: String,
    pub unit: String,
    /// How the quantity was obtained: the summary's reduction as written
    /// (`time_above(lift_force, 40 kN)`), or a factor's law.
    pub kind: String,
    /// Samples with a finite value, and with a NaN.
    pub n: u64,
    pub n_nan: u64,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    /// Standard error of the mean, sd / sqrt(n).
    pub mean_error: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub quantiles: Vec<QuantileReport>,
    /// The widest relative bucket of the quantile sketch: quantiles are exact to about this
    /// fraction of their value.
    pub quantile_resolution: f64,
    pub exceedance: Vec<ExceedanceReport>,
    /// The classes the model declared (`histogram = bins(..)`), counted exactly.
    pub histogram: Option<HistogramReport>,
    /// Always present when there are values: 40 classes from min to max, spread from the
    /// quantile sketch (approximate within `quantile_resolution`).
    pub sketch_histogram: Option<HistogramReport>,
    /// Distribution laws fitted to the values, best (smallest KS distance) first.
    pub fits: Vec<FitReport>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuantileReport {
    pub p: f64,
    pub value: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExceedanceReport {
    /// In the quantity's unit, as written in the model (see [`crate::number::in_unit`]).
    pub threshold: f64,
    pub count: u64,
    pub probability: f64,
    /// 95 % Wilson score interval.
    pub lower: f64,
    pub upper: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistogramReport {
    pub lo: f64,
    pub hi: f64,
    pub counts: Vec<u64>,
    pub below: u64,
    pub above: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    pub law: String,
    /// Parameters in the quantity's unit (shape parameters dimensionless).
    pub parameters: Vec<(String, f64)>,
    pub ks_distance: f64,
    pub p_value: f64,
}

/// Loading blocks: half-cycle counts by range (rows) and mean (columns) class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RainflowReport {
    pub name: String,
    pub unit: String,
    pub range_max: f64,
    pub mean_lo: Option<f64>,
    pub mean_hi: Option<f64>,
    /// `cycles[range class][mean class]`, in cycles (half cycles count 0.5).
    pub cycles: Vec<Vec<f64>>,
    pub total_cycles: f64,
    /// Cycles whose range or mean fell outside the classes.
    pub outside: f64,
}

impl Summary {
    /// The summary of `state` (a whole run, a shard, or merged shards).
    pub fn derive(header: Header, shard: Option<Shard>, state: Accumulators) -> Summary {
        let expected = match &shard {
            Some(s) => s.end - s.first,
            None => header.samples,
        };
        let completed = state.indices.len();
        let plan = &header.plan;
        let factors = plan
            .factors
            .iter()
            .zip(&state.factors)
            .zip(&header.factor_units)
            .map(|((factor, stats), unit)| {
                let kind = format!(
                    "{} ({})",
                    factor.distribution.name(),
                    if factor.per_cycle {
                        "per cycle"
                    } else {
                        "per sample"
                    }
                );
                quantity(&factor.name, unit, kind, stats, None, &plan.quantiles)
            })
            .collect();
        let summaries = plan
            .summaries
            .iter()
            .zip(&state.summaries)
            .zip(&state.histograms)
            .zip(&header.summary_units)
            .zip(&header.summary_texts)
            .map(|((((spec, stats), histogram), unit), text)| {
                quantity(
                    &spec.name,
                    unit,
                    text.clone(),
                    stats,
                    histogram.as_ref(),
                    &plan.quantiles,
                )
            })
            .collect();
        let rainflows = plan
            .rainflows
            .iter()
            .zip(&state.rainflows)
            .zip(&header.rainflow_units)
            .map(|((spec, matrix), unit)| {
                let cycles = cycle_table(matrix);
                RainflowReport {
                    name: spec.name.clone(),
                    unit: unit.text.clone(),
                    range_max: spec.range.hi / unit.scale,
                    mean_lo: spec.mean.map(|m| m.lo / unit.scale),
                    mean_hi: spec.mean.map(|m| m.hi / unit.scale),
                    total_cycles: matrix.total_half_cycles() as f64 / 2.0,
                    outside: matrix.outside_half_cycles() as f64 / 2.0,
                    cycles,
                }
            })
            .collect();
        let warnings = header
            .warning_events
            .iter()
            .map(|w| WarningReport {
                event: w.event.clone(),
                texts: w.texts.clone(),
                samples: state.warned_samples.get(&w.event).copied().unwrap_or(0),
            })
            .collect();
        Summary {
            partial: completed < expected,
            completed,
            failed: state.n_failed,
            factors,
            summaries,
            rainflows,
            failures: state.failures.clone(),
            warnings,
            work: Work {
                steps: state.n_steps,
                rejected_steps: state.n_rejected_steps,
                rhs_evaluations: state.n_rhs_evals,
                jacobian_evaluations: state.n_jacobian_evals,
                lu_decompositions: state.n_lu_decompositions,
                events: state.n_events,
                cycles_at_t_end: state.n_cycles_at_t_end,
                samples_at_t_end: state.n_samples_at_t_end,
                first_samples_at_t_end: state.samples_at_t_end.clone(),
            },
            header,
            shard,
            state,
        }
    }
}

/// `cycles[range class][mean class]`, in cycles.
fn cycle_table(matrix: &RainflowMatrix) -> Vec<Vec<f64>> {
    (0..matrix.n_range_bins())
        .map(|r| {
            (0..matrix.n_mean_bins())
                .map(|m| matrix.cycles(r, m).unwrap_or(0.0))
                .collect()
        })
        .collect()
}

fn quantity(
    name: &str,
    unit: &Unit,
    kind: String,
    stats: &ScalarStats,
    histogram: Option<&Histogram>,
    quantiles: &[f64],
) -> QuantityReport {
    let s = unit.scale;
    let n = stats.n();
    let scaled = |v: Option<f64>| v.filter(|v| v.is_finite()).map(|v| v / s);
    let sd = scaled(stats.sd());
    let sketch_histogram = match (stats.min(), stats.max()) {
        (Some(lo), Some(hi)) if hi > lo => Histogram::from_sketch(stats.sketch(), lo, hi, 40)
            .ok()
            .map(|h| histogram_report(&h, s)),
        _ => None,
    };
    QuantityReport {
        name: name.to_string(),
        unit: unit.text.clone(),
        kind,
        n,
        n_nan: stats.n_non_finite(),
        mean: scaled(stats.mean()),
        mean_error: sd.map(|sd| sd / (n as f64).sqrt()),
        sd,
        min: scaled(stats.min()),
        max: scaled(stats.max()),
        quantiles: quantiles
            .iter()
            .filter_map(|&p| {
                let value = stats.quantile(p).ok()?;
                Some(QuantileReport {
                    p,
                    value: value / s,
                })
            })
            .collect(),
        quantile_resolution: stats.sketch().max_relative_width(),
        exceedance: (0..stats.thresholds().len())
            .filter_map(|i| stats.exceedance(i).ok())
            .map(|e| ExceedanceReport {
                threshold: crate::number::in_unit(e.threshold, s),
                count: e.count,
                probability: e.probability,
                lower: e.lower,
                upper: e.upper,
            })
            .collect(),
        histogram: histogram.map(|h| histogram_report(h, s)),
        sketch_histogram,
        fits: fit::fit_all(stats)
            .into_iter()
            .map(|f| {
                let f = f.rescaled(s);
                FitReport {
                    law: f.law.to_string(),
                    parameters: f
                        .parameters
                        .iter()
                        .map(|p| (p.name.clone(), p.value))
                        .collect(),
                    ks_distance: f.ks_d,
                    p_value: f.p_value,
                }
            })
            .collect(),
    }
}

fn histogram_report(h: &Histogram, scale: f64) -> HistogramReport {
    HistogramReport {
        lo: h.lo() / scale,
        hi: h.hi() / scale,
        counts: h.counts().to_vec(),
        below: h.underflow(),
        above: h.overflow(),
    }
}

pub fn to_json(summary: &Summary) -> Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec_pretty(summary).context("cannot encode the summary")?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// The summary in the file `path`: a regular file of at most
/// [`crate::result_files::MAX_SUMMARY_BYTES`], in this emtm's format.
pub fn read(path: &Path) -> Result<Summary> {
    let bytes = crate::result_files::read_capped(path, crate::result_files::MAX_SUMMARY_BYTES)?;
    let summary: Summary = serde_json::from_slice(&bytes)
        .with_context(|| format!("{} is not an emtm summary", path.display()))?;
    if summary.header.format != FORMAT {
        bail!(
            "{} has format `{}`; this emtm reads `{FORMAT}`",
            path.display(),
            summary.header.format
        );
    }
    Ok(summary)
}
