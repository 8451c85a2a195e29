//! What a Monte-Carlo run draws and what it keeps of each sample: the compiler's `sampling`
//! declarations in SI, independent of the compiler.

use serde::{Deserialize, Serialize};

use super::distribution::Distribution;

/// A random load factor: a parameter of the model drawn from a distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    pub name: String,
    /// Index into the model's parameter vector.
    pub param: usize,
    pub distribution: Distribution,
    /// Drawn anew for every work cycle of a sample, else once per sample.
    pub per_cycle: bool,
}

/// How a summary reduces one sample's history of a value to one number.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Reducer {
    Max,
    Min,
    /// The time average (trapezoidal over the recorded instants).
    Mean,
    /// The root mean square over time (trapezoidal on the square).
    Rms,
    /// The value at the end of the last cycle.
    Final,
    /// Total time above the level (SI), with the history linear between recorded instants.
    TimeAbove(f64),
    /// Total time below the level (SI).
    TimeBelow(f64),
    /// The simulated time of all cycles.
    Duration,
}

/// Equal-width classes `[lo + k w, lo + (k + 1) w)`, `w = (hi - lo) / count`, in SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bins {
    pub lo: f64,
    pub hi: f64,
    pub count: u32,
}

/// A per-sample number, summarized over the samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummarySpec {
    pub name: String,
    pub reducer: Reducer,
    /// Index of the watched value ([`crate::model::Model::eval_monitors`]); `None` for
    /// [`Reducer::Duration`].
    pub monitor: Option<usize>,
    /// Thresholds (SI) whose exceedance probability is estimated.
    pub exceed: Vec<f64>,
    pub histogram: Option<Bins>,
}

/// Rainflow counting of a watched value's history into loading blocks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RainflowSpec {
    pub name: String,
    pub monitor: usize,
    pub range: Bins,
    /// `None`: one class for every mean.
    pub mean: Option<Bins>,
}

/// Everything a run needs besides the model and the solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub factors: Vec<Factor>,
    /// Correlations `(i, j, rho)` between normal or lognormal factors (indices into
    /// `factors`, both drawn equally often).
    pub correlations: Vec<(usize, usize, f64)>,
    /// Work cycles per sample: the state at the end of one is the start of the next.
    pub cycles: u32,
    pub summaries: Vec<SummarySpec>,
    pub rainflows: Vec<RainflowSpec>,
    /// Probabilities whose quantiles every summary reports.
    pub quantiles: Vec<f64>,
}

/// The quantiles reported when the model names none.
pub const DEFAULT_QUANTILES: [f64; 7] = [0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99];
