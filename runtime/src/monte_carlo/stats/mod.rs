//! Statistics of Monte-Carlo results that merge exactly: whatever the thread count or the
//! split into shards (`emtm run --shard k/n`, then `emtm merge`), the merged statistics are
//! bit-identical to those of a single run, because every accumulator here is a function of the
//! multiset of values it has seen, and its memory does not grow with the number of samples.
//!
//! What is exact:
//!
//! - Sums ([`ExactSum`]): Σx, Σx², Σ ln x, Σ (ln x)² are kept exactly (a 2176-bit fixed-point
//!   integer) and rounded once when read, to nearest, ties to even. Squares are added exactly
//!   (product plus its FMA remainder). NaN and infinities are counted apart.
//! - Counts: number of values, of non-finite values, of values above each threshold, bucket
//!   counts of the quantile sketch, histogram bins, rainflow half cycles. The minimum and
//!   maximum are exact.
//! - Mean: within one ulp of the exact mean. Variance and standard deviation: `n·Σx² - (Σx)²`
//!   is computed exactly, so they are within a few roundings of the exact value, however
//!   large the mean is against the spread.
//! - Rainflow counting follows ASTM E1049-85 §5.4.4 exactly, counts in whole half cycles.
//! - Serialized files (serde) read back to the same bits: sums as exact hexadecimal strings,
//!   f64 fields as shortest round-trip decimal strings (JSON numbers would not do: the JSON
//!   reader used here may round them off by an ulp).
//!
//! What is approximate:
//!
//! - Quantiles ([`QuantileSketch`], type-7 definition as in numpy): exact while the sketch
//!   holds at most `max_buckets` (default 4096) distinct values. Beyond that, neighbouring
//!   f64 values share buckets, and a quantile is off by at most the width of the buckets it is
//!   read from ([`QuantileSketch::quantile_error_bound`]). Bucket widths are relative to the
//!   value: with 2048 buckets, values spread over a factor of 10 get buckets 0.2 % wide, values
//!   1000 ± 0.1 buckets 1.2e-4 wide (1.2e-7 relative); typical errors are a fraction of that.
//!   Values spanning zero spread the buckets over many binades on both sides: coarser. Exact
//!   zeros are counted apart and read back as exactly 0.
//!   [`QuantileSketch::max_relative_width`] states it for a given sketch.
//! - [`Histogram::from_sketch`] spreads each sketch bucket uniformly over the histogram bins
//!   (exact while the sketch is exact). Histograms with bins fixed in advance are exact.
//! - Distribution fits ([`fit`]): the normal and lognormal parameters are maximum-likelihood
//!   estimates from the exact sums; the Weibull one is a binned maximum likelihood over the
//!   sketch buckets. The Kolmogorov–Smirnov distance is evaluated at the bucket edges (exact
//!   while the sketch is exact, a lower bound otherwise), and its p-value is the asymptotic
//!   one, which is too large (conservative) when the parameters are fitted to the same data:
//!   use it to rank laws, not as an exact test.
//!
//! The parts: [`exact_sum`], [`sketch`], [`summary`] (per-summary statistics with exceedance
//! probabilities and 95 % Wilson intervals), [`histogram`], [`rainflow`] (cycle counting and
//! loading-block matrices), [`fit`].

mod exact_f64;
pub mod exact_sum;
pub mod fit;
pub mod histogram;
pub mod rainflow;
pub mod sketch;
pub mod summary;
#[cfg(test)]
mod test_numbers;

pub use exact_sum::{ExactSum, ExactSumError};
pub use fit::{Fit, FitError, FitParameter, Law, fit_all};
pub use histogram::{Histogram, HistogramError};
pub use rainflow::{
    Cycle, RainflowCounter, RainflowError, RainflowMatrix, ReversalFilter, count_cycles,
};
pub use sketch::{QuantileSketch, SketchBucket, SketchConfig, SketchError};
pub use summary::{Exceedance, ScalarStats, StatsError};
