//! Monte-Carlo loading: random load factors drawn per sample (or per work cycle), each sample
//! simulated deterministically, and the per-sample results reduced into statistics that are
//! exactly mergeable, so that any thread count or any split into shards gives the same bits.
//!
//! - [`distribution`]: the distribution laws of random parameters (inverse-CDF sampling).
//! - [`random`]: one random stream per sample, derived from the seed and the sample index.
//! - [`correlation`]: correlated normal factors through the Cholesky factor of their
//!   correlation matrix.
//! - [`plan`]: what a run draws and summarizes (from the model's `sampling` declarations).
//! - [`watch`]: one sample's history reduced on the fly (extremes, time integrals, rainflow).
//! - [`runner`]: samples in parallel batches, folded into mergeable [`runner::Accumulators`].
//! - [`stats`]: exact sums, the quantile sketch, per-summary statistics, rainflow counting and
//!   loading blocks, distribution fits.

pub mod correlation;
pub mod distribution;
pub mod plan;
pub mod random;
pub mod runner;
pub mod stats;
pub mod watch;
