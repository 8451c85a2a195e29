//! [`ScalarStats`]: everything kept about one per-sample summary value (a peak load, a
//! displacement) across all Monte-Carlo samples, in memory that does not grow with the number
//! of samples, and exactly mergeable.
//!
//! Kept: the number of finite values and of non-finite ones (NaN, ±inf: counted, not added),
//! exact sums of x and x² (the square added exactly, as rounded product plus FMA remainder),
//! the count of x > 0 with exact sums of ln x and (ln x)² over those (for the lognormal fit),
//! a [`QuantileSketch`] (which also holds the exact min and max), and for each threshold given
//! at construction the count of x > threshold. Each of these is a function of the multiset of
//! values, so adding in any order or merging in any grouping gives equal states (`==`, field
//! by field) and bit-identical results.
//!
//! Variance: `n·Σ(x - mean)² = n·S2 - S1²` is computed exactly in integer arithmetic from the
//! exact sums `S1 = Σx`, `S2 = Σx²` and rounded once, then divided by `n(n - 1)` (or `n²`).
//! So the variance is within a few roundings (relative error below 2^-50) of the variance of
//! the values as stored, whatever the cancellation: values 1e8 ± 1e-3 lose nothing, where a
//! one-pass floating-point formula loses everything. The only inexactness before that final
//! rounding: a square below 2^-970 carries its rounding error only to 2^-1074. A value with
//! |x| > 1.3e154 has an infinite square, and the variance is then NaN.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::exact_sum::{ExactSum, scaled_second_moment};
use super::sketch::{QuantileSketch, SketchConfig, SketchError};

/// Φ⁻¹(0.975): the normal quantile of a two-sided 95 % interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// What can go wrong with [`ScalarStats`].
#[derive(Clone, Debug, PartialEq)]
pub enum StatsError {
    /// A NaN threshold (it would never be exceeded or never not be).
    NanThreshold {
        /// Position in the threshold list.
        index: usize,
    },
    /// Merging accumulators built with different threshold lists.
    ThresholdsDiffer {
        /// Thresholds of the receiving accumulator.
        ours: Vec<f64>,
        /// Thresholds of the other one.
        theirs: Vec<f64>,
    },
    /// An exceedance index past the threshold list.
    NoSuchThreshold {
        /// The index asked for.
        index: usize,
        /// Number of thresholds.
        n_thresholds: usize,
    },
    /// An exceedance probability with no finite value to estimate it from.
    NoFiniteValues,
    /// From the quantile sketch (differing configurations, a bad probability, ...).
    Sketch(SketchError),
    /// A deserialized accumulator whose fields contradict each other.
    InvalidState(String),
}

impl fmt::Display for StatsError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StatsError::NanThreshold { index } => {
                write!(formatter, "threshold {index} is NaN")
            }
            StatsError::ThresholdsDiffer { ours, theirs } => write!(
                formatter,
                "cannot merge statistics with thresholds {ours:?} and {theirs:?}"
            ),
            StatsError::NoSuchThreshold {
                index,
                n_thresholds,
            } => write!(
                formatter,
                "no threshold {index}: there are {n_thresholds} thresholds"
            ),
            StatsError::NoFiniteValues => write!(
                formatter,
                "no finite values: the exceedance probability is undefined"
            ),
            StatsError::Sketch(error) => error.fmt(formatter),
            StatsError::InvalidState(reason) => {
                write!(formatter, "invalid statistics: {reason}")
            }
        }
    }
}

impl std::error::Error for StatsError {}

impl From<SketchError> for StatsError {
    fn from(error: SketchError) -> Self {
        StatsError::Sketch(error)
    }
}

/// How often one threshold was exceeded, with a 95 % Wilson score interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exceedance {
    /// The threshold.
    pub threshold: f64,
    /// Number of finite values strictly above it.
    pub count: u64,
    /// Number of finite values.
    pub n: u64,
    /// `count / n`.
    pub probability: f64,
    /// Lower end of the 95 % Wilson score interval (exactly 0 when `count = 0`).
    pub lower: f64,
    /// Upper end of the 95 % Wilson score interval (exactly 1 when `count = n`).
    pub upper: f64,
}

/// The Wilson (1927) score interval for `count` successes in `n` trials at normal quantile
/// `z`: `(p + z²/2n ± z √(p(1-p)/n + z²/4n²)) / (1 + z²/n)`. `n` must be positive.
pub fn wilson_interval(count: u64, n: u64, z: f64) -> (f64, f64) {
    let trials = n as f64;
    let proportion = count as f64 / trials;
    let z_squared = z * z;
    let denominator = 1.0 + z_squared / trials;
    let center = (proportion + z_squared / (2.0 * trials)) / denominator;
    let half_width = z / denominator
        * (proportion * (1.0 - proportion) / trials + z_squared / (4.0 * trials * trials)).sqrt();
    // At the ends the formula gives 0 and 1 only up to rounding; they are exact by algebra.
    let lower = if count == 0 {
        0.0
    } else {
        (center - half_width).max(0.0)
    };
    let upper = if count >= n {
        1.0
    } else {
        (center + half_width).min(1.0)
    };
    (lower, upper)
}

/// Per-summary accumulator: see the module documentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ScalarStatsRepr", into = "ScalarStatsRepr")]
pub struct ScalarStats {
    thresholds: Vec<f64>,
    n_non_finite: u64,
    sum: ExactSum,
    sum_of_squares: ExactSum,
    n_positive: u64,
    sum_of_logs: ExactSum,
    sum_of_log_squares: ExactSum,
    exceedance_counts: Vec<u64>,
    sketch: QuantileSketch,
}

impl ScalarStats {
    /// An empty accumulator counting exceedances of `thresholds` (in the given order; an error
    /// for a NaN threshold).
    pub fn new(thresholds: &[f64], sketch_config: SketchConfig) -> Result<Self, StatsError> {
        if let Some(index) = thresholds.iter().position(|threshold| threshold.is_nan()) {
            return Err(StatsError::NanThreshold { index });
        }
        Ok(ScalarStats {
            thresholds: thresholds.to_vec(),
            n_non_finite: 0,
            sum: ExactSum::new(),
            sum_of_squares: ExactSum::new(),
            n_positive: 0,
            sum_of_logs: ExactSum::new(),
            sum_of_log_squares: ExactSum::new(),
            exceedance_counts: vec![0; thresholds.len()],
            sketch: QuantileSketch::new(sketch_config),
        })
    }

    /// Adds one value. NaN and ±inf are only counted ([`ScalarStats::n_non_finite`]).
    pub fn add(&mut self, value: f64) {
        if !value.is_finite() {
            self.n_non_finite = self.n_non_finite.saturating_add(1);
            return;
        }
        if self.sketch.add(value).is_err() {
            // Unreachable: the sketch refuses only non-finite values, handled above.
            return;
        }
        self.sum.add(value);
        self.sum_of_squares.add_product(value, value);
        if value > 0.0 {
            let log = libm::log(value);
            self.n_positive = self.n_positive.saturating_add(1);
            self.sum_of_logs.add(log);
            self.sum_of_log_squares.add_product(log, log);
        }
        for (threshold, count) in self.thresholds.iter().zip(&mut self.exceedance_counts) {
            if value > *threshold {
                *count = count.saturating_add(1);
            }
        }
    }

    /// Adds everything `other` has seen. An error, and no change, if the thresholds (bit for
    /// bit) or the sketch configurations differ.
    pub fn merge(&mut self, other: &ScalarStats) -> Result<(), StatsError> {
        let same_thresholds = self.thresholds.len() == other.thresholds.len()
            && self
                .thresholds
                .iter()
                .zip(&other.thresholds)
                .all(|(ours, theirs)| ours.to_bits() == theirs.to_bits());
        if !same_thresholds {
            return Err(StatsError::ThresholdsDiffer {
                ours: self.thresholds.clone(),
                theirs: other.thresholds.clone(),
            });
        }
        self.sketch.merge(&other.sketch)?;
        self.n_non_finite = self.n_non_finite.saturating_add(other.n_non_finite);
        self.sum.merge(&other.sum);
        self.sum_of_squares.merge(&other.sum_of_squares);
        self.n_positive = self.n_positive.saturating_add(other.n_positive);
        self.sum_of_logs.merge(&other.sum_of_logs);
        self.sum_of_log_squares.merge(&other.sum_of_log_squares);
        for (count, other_count) in self
            .exceedance_counts
            .iter_mut()
            .zip(&other.exceedance_counts)
        {
            *count = count.saturating_add(*other_count);
        }
        Ok(())
    }

    /// Number of finite values added.
    pub fn n(&self) -> u64 {
        self.sketch.n()
    }

    /// Number of NaN or infinite values offered (not part of any other statistic).
    pub fn n_non_finite(&self) -> u64 {
        self.n_non_finite
    }

    /// Number of finite values > 0.
    pub fn n_positive(&self) -> u64 {
        self.n_positive
    }

    /// The thresholds, in construction order.
    pub fn thresholds(&self) -> &[f64] {
        &self.thresholds
    }

    /// Exact Σx over the finite values.
    pub fn sum(&self) -> &ExactSum {
        &self.sum
    }

    /// Exact Σx² over the finite values.
    pub fn sum_of_squares(&self) -> &ExactSum {
        &self.sum_of_squares
    }

    /// Exact Σ ln x over the positive values (each `ln x` rounded by `libm::log`).
    pub fn sum_of_logs(&self) -> &ExactSum {
        &self.sum_of_logs
    }

    /// Exact Σ (ln x)² over the positive values.
    pub fn sum_of_log_squares(&self) -> &ExactSum {
        &self.sum_of_log_squares
    }

    /// The quantile sketch of the finite values.
    pub fn sketch(&self) -> &QuantileSketch {
        &self.sketch
    }

    /// Exact minimum of the finite values.
    pub fn min(&self) -> Option<f64> {
        self.sketch.min()
    }

    /// Exact maximum of the finite values.
    pub fn max(&self) -> Option<f64> {
        self.sketch.max()
    }

    /// Mean of the finite values: `Σx / n` from the double-double sum, within one ulp of the
    /// exact mean. `None` without values.
    pub fn mean(&self) -> Option<f64> {
        mean_of(&self.sum, self.n())
    }

    /// Sample variance (denominator `n - 1`); `None` below 2 values. Exactly 0 when all values
    /// are equal; accuracy in the module documentation (NaN if a square overflowed).
    pub fn variance(&self) -> Option<f64> {
        let n = self.n();
        if n < 2 {
            return None;
        }
        Some(self.second_central_moment_over((n - 1) as f64))
    }

    /// Sample standard deviation (denominator `n - 1`); `None` below 2 values.
    pub fn sd(&self) -> Option<f64> {
        self.variance().map(f64::sqrt)
    }

    /// Standard deviation with denominator `n` (the maximum-likelihood estimate of a normal
    /// σ); `None` below 2 values.
    pub fn population_sd(&self) -> Option<f64> {
        let n = self.n();
        if n < 2 {
            return None;
        }
        Some(self.second_central_moment_over(n as f64).sqrt())
    }

    /// Mean of ln x, when all finite values are positive (`None` otherwise or without values).
    pub fn log_mean(&self) -> Option<f64> {
        if !self.all_positive() {
            return None;
        }
        mean_of(&self.sum_of_logs, self.n())
    }

    /// Standard deviation of ln x with denominator `n` (the maximum-likelihood lognormal σ),
    /// when all finite values are positive and there are at least 2.
    pub fn log_population_sd(&self) -> Option<f64> {
        let n = self.n();
        if !self.all_positive() || n < 2 {
            return None;
        }
        Some(moment_over(&self.sum_of_logs, &self.sum_of_log_squares, n, n as f64).sqrt())
    }

    /// Whether there are finite values and all are > 0.
    pub fn all_positive(&self) -> bool {
        self.n() > 0 && self.n_positive == self.n()
    }

    /// Type-7 quantile of the finite values (see [`QuantileSketch::quantile`]).
    pub fn quantile(&self, p: f64) -> Result<f64, StatsError> {
        Ok(self.sketch.quantile(p)?)
    }

    /// Exceedance of threshold `index`: count, probability and 95 % Wilson interval.
    pub fn exceedance(&self, index: usize) -> Result<Exceedance, StatsError> {
        let (Some(threshold), Some(count)) = (
            self.thresholds.get(index),
            self.exceedance_counts.get(index),
        ) else {
            return Err(StatsError::NoSuchThreshold {
                index,
                n_thresholds: self.thresholds.len(),
            });
        };
        let n = self.n();
        if n == 0 {
            return Err(StatsError::NoFiniteValues);
        }
        let (lower, upper) = wilson_interval(*count, n, Z_95);
        Ok(Exceedance {
            threshold: *threshold,
            count: *count,
            n,
            probability: *count as f64 / n as f64,
            lower,
            upper,
        })
    }

    /// `Σ (x - mean)² / divisor` over the finite values.
    fn second_central_moment_over(&self, divisor: f64) -> f64 {
        moment_over(&self.sum, &self.sum_of_squares, self.n(), divisor)
    }
}

/// `Σx / n` in double-double, rounded once.
fn mean_of(sum: &ExactSum, n: u64) -> Option<f64> {
    if n == 0 {
        return None;
    }
    let (high, low) = divide(sum.to_double_double(), n as f64);
    Some(high + low)
}

/// `Σ (x - mean)² / divisor` from the exact sums of `n ≥ 1` values: exact `n·S2 - S1²`,
/// rounded once, divided by `n · divisor` (see the module documentation). NaN when a sum saw a
/// non-finite value (an overflowing square).
fn moment_over(sum: &ExactSum, sum_of_squares: &ExactSum, n: u64, divisor: f64) -> f64 {
    if !sum.is_finite() || !sum_of_squares.is_finite() {
        return f64::NAN;
    }
    let (significand, exponent) = scaled_second_moment(sum, sum_of_squares, n);
    // The exponent lies in [-2148, 4400]: it fits i32.
    libm::ldexp(significand / (n as f64 * divisor), exponent as i32)
}

// Double-double division for the mean (Dekker 1971; Hida, Li & Bailey's QD library): a pair
// (high, low) with |low| ≤ ulp(high)/2 stands for high + low.

/// `a + b = s + e` exactly (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let sum = a + b;
    let b_virtual = sum - a;
    let a_virtual = sum - b_virtual;
    (sum, (a - a_virtual) + (b - b_virtual))
}

/// `a + b = s + e` exactly when `|a| ≥ |b|` (Dekker's FastTwoSum).
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let sum = a + b;
    (sum, b - (sum - a))
}

/// `a · b = p + e` exactly (barring overflow and underflow), by FMA.
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let product = a * b;
    (product, libm::fma(a, b, -product))
}

fn divide(a: (f64, f64), divisor: f64) -> (f64, f64) {
    let quotient = a.0 / divisor;
    let (product, product_error) = two_product(quotient, divisor);
    let (difference, difference_error) = two_sum(a.0, -product);
    let remainder = difference - product_error + difference_error + a.1;
    quick_two_sum(quotient, remainder / divisor)
}

/// The serialized form: the fields themselves, thresholds as exact strings.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScalarStatsRepr {
    #[serde(with = "super::exact_f64::vec")]
    thresholds: Vec<f64>,
    n_non_finite: u64,
    sum: ExactSum,
    sum_of_squares: ExactSum,
    n_positive: u64,
    sum_of_logs: ExactSum,
    sum_of_log_squares: ExactSum,
    exceedance_counts: Vec<u64>,
    sketch: QuantileSketch,
}

impl From<ScalarStats> for ScalarStatsRepr {
    fn from(stats: ScalarStats) -> Self {
        ScalarStatsRepr {
            thresholds: stats.thresholds,
            n_non_finite: stats.n_non_finite,
            sum: stats.sum,
            sum_of_squares: stats.sum_of_squares,
            n_positive: stats.n_positive,
            sum_of_logs: stats.sum_of_logs,
            sum_of_log_squares: stats.sum_of_log_squares,
            exceedance_counts: stats.exceedance_counts,
            sketch: stats.sketch,
        }
    }
}

impl TryFrom<ScalarStatsRepr> for ScalarStats {
    type Error = StatsError;

    fn try_from(repr: ScalarStatsRepr) -> Result<Self, Self::Error> {
        if let Some(index) = repr
            .thresholds
            .iter()
            .position(|threshold| threshold.is_nan())
        {
            return Err(StatsError::NanThreshold { index });
        }
        let n = repr.sketch.n();
        if repr.exceedance_counts.len() != repr.thresholds.len() {
            return Err(StatsError::InvalidState(format!(
                "{} exceedance counts for {} thresholds",
                repr.exceedance_counts.len(),
                repr.thresholds.len()
            )));
        }
        if let Some(count) = repr.exceedance_counts.iter().find(|count| **count > n) {
            return Err(StatsError::InvalidState(format!(
                "exceedance count {count} above the {n} values"
            )));
        }
        if repr.n_positive > n {
            return Err(StatsError::InvalidState(format!(
                "{} positive values out of {n}",
                repr.n_positive
            )));
        }
        Ok(ScalarStats {
            thresholds: repr.thresholds,
            n_non_finite: repr.n_non_finite,
            sum: repr.sum,
            sum_of_squares: repr.sum_of_squares,
            n_positive: repr.n_positive,
            sum_of_logs: repr.sum_of_logs,
            sum_of_log_squares: repr.sum_of_log_squares,
            exceedance_counts: repr.exceedance_counts,
            sketch: repr.sketch,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monte_carlo::stats::test_numbers::{below, uniform};

    fn stats_of(values: &[f64], thresholds: &[f64]) -> ScalarStats {
        let mut stats = ScalarStats::new(thresholds, SketchConfig::default()).expect("valid");
        for value in values {
            stats.add(*value);
        }
        stats
    }

    #[test]
    fn order_and_merging_give_equal_states() {
        let mut state = 21;
        let thresholds = [0.0, 1.0, 2.5, f64::INFINITY];
        for round in 0..20 {
            let n = 1 + below(&mut state, 30_000);
            let mut values: Vec<f64> = (0..n)
                .map(|_| match below(&mut state, 50) {
                    0 => f64::NAN,
                    1 => f64::NEG_INFINITY,
                    2 => -uniform(&mut state),
                    _ => (4.0 * uniform(&mut state) - 2.0).exp(),
                })
                .collect();
            let direct = stats_of(&values, &thresholds);
            for index in (1..values.len()).rev() {
                values.swap(index, below(&mut state, index + 1));
            }
            let mut parts: Vec<ScalarStats> = values
                .chunks(1 + below(&mut state, 5000))
                .map(|chunk| stats_of(chunk, &thresholds))
                .collect();
            while parts.len() > 1 {
                let first = parts.swap_remove(below(&mut state, parts.len()));
                let index = below(&mut state, parts.len());
                parts[index].merge(&first).expect("same thresholds");
            }
            let merged = &parts[0];
            assert_eq!(merged, &direct, "round {round}");
            let bits = |value: Option<f64>| value.map(f64::to_bits);
            assert_eq!(bits(merged.mean()), bits(direct.mean()));
            assert_eq!(bits(merged.sd()), bits(direct.sd()));
            assert_eq!(merged.quantile(0.37), direct.quantile(0.37));
        }
    }

    #[test]
    fn mean_and_variance_match_an_exact_integer_reference() {
        // Values (offset + k·2^-20)·scale with small integers k and power-of-two scales: with
        // the offset a multiple of 2^-20, n·Σk² - (Σk)² is an exact i128 integer and the
        // variance is that / (n (n - 1)) · (2^-20 · scale)², to one rounding in f64.
        let mut state = 22;
        let mut worst_relative_error = 0.0f64;
        let offsets = [0.0, 1.0, 1e3, 1e6, 1e8, -3e7];
        for (round, (offset, scale)) in offsets
            .into_iter()
            .flat_map(|offset| {
                [
                    (offset, 1.0),
                    (offset, 2f64.powi(300)),
                    (offset, 2f64.powi(-300)),
                ]
            })
            .enumerate()
        {
            let n = 10_000 + below(&mut state, 1000);
            let integers: Vec<i128> = (0..n)
                .map(|_| below(&mut state, 2001) as i128 - 1000)
                .collect();
            let unit = 2f64.powi(-20);
            let values: Vec<f64> = integers
                .iter()
                .map(|k| (offset + *k as f64 * unit) * scale)
                .collect();
            for (k, x) in integers.iter().zip(&values) {
                assert_eq!(
                    ((x / scale - offset) / unit) as i128,
                    *k,
                    "test data must be exact"
                );
            }
            let stats = stats_of(&values, &[]);
            let count = n as i128;
            let sum: i128 = integers.iter().sum();
            let sum_of_squares: i128 = integers.iter().map(|k| k * k).sum();
            let scaled = count * sum_of_squares - sum * sum;
            let expected_variance =
                scaled as f64 / (count * (count - 1)) as f64 * (unit * scale) * (unit * scale);
            let variance = stats.variance().expect("n >= 2");
            let relative_error = (variance - expected_variance).abs() / expected_variance;
            worst_relative_error = worst_relative_error.max(relative_error);
            let expected_mean = (offset + (sum as f64 / n as f64) * unit) * scale;
            let mean = stats.mean().expect("n >= 1");
            assert!(
                (mean - expected_mean).abs()
                    <= 2.0 * f64::EPSILON * expected_mean.abs().max(unit * scale),
                "round {round}: {mean} vs {expected_mean}"
            );
        }
        // A one-pass floating-point formula on the same data at offset 1e8 is off by orders of
        // magnitude; the exact sums are not.
        assert!(
            worst_relative_error < 4.0 * f64::EPSILON,
            "{worst_relative_error:e}"
        );
    }

    #[test]
    fn constant_values_have_zero_variance_and_few_values_none() {
        let stats = stats_of(&[0.1; 7], &[]);
        assert_eq!(stats.variance(), Some(0.0));
        assert_eq!(stats.mean(), Some(0.1));
        assert_eq!(stats_of(&[3.0], &[]).sd(), None);
        assert_eq!(stats_of(&[], &[]).mean(), None);
        // Two values: sd = |a - b| / √2.
        let pair = stats_of(&[1.0, 4.0], &[]);
        assert!((pair.sd().expect("n = 2") - 3.0 / 2f64.sqrt()).abs() < 1e-15);
        assert!((pair.population_sd().expect("n = 2") - 1.5).abs() < 1e-15);
    }

    #[test]
    fn non_finite_values_are_counted_not_added() {
        let stats = stats_of(
            &[1.0, f64::NAN, 3.0, f64::INFINITY, f64::NEG_INFINITY],
            &[2.0],
        );
        assert_eq!(stats.n(), 2);
        assert_eq!(stats.n_non_finite(), 3);
        assert_eq!(stats.mean(), Some(2.0));
        assert_eq!(stats.max(), Some(3.0));
        assert_eq!(stats.exceedance(0).expect("valid").count, 1);
        assert_eq!(stats.sum().value(), 4.0);
    }

    #[test]
    fn log_moments_need_all_values_positive() {
        let values = [1.0, std::f64::consts::E, std::f64::consts::E.powi(2)];
        let stats = stats_of(&values, &[]);
        assert!((stats.log_mean().expect("positive") - 1.0).abs() < 1e-15);
        // ln x = 0, 1, 2: population sd √(2/3).
        let expected = (2.0f64 / 3.0).sqrt();
        assert!((stats.log_population_sd().expect("positive") - expected).abs() < 1e-15);
        let with_zero = stats_of(&[1.0, 0.0], &[]);
        assert_eq!(with_zero.log_mean(), None);
        assert_eq!(with_zero.n_positive(), 1);
    }

    #[test]
    fn wilson_interval_matches_hand_computed_and_published_values() {
        // Closed forms: count 0 -> [0, z²/(n+z²)], count n -> [n/(n+z²), 1].
        let z_squared = Z_95 * Z_95;
        assert_eq!(
            wilson_interval(0, 10, Z_95),
            (0.0, z_squared / (10.0 + z_squared))
        );
        assert_eq!(wilson_interval(10, 10, Z_95).1, 1.0);
        assert!((wilson_interval(10, 10, Z_95).0 - 10.0 / (10.0 + z_squared)).abs() < 1e-15);
        // 5/10, by hand: center 0.5, half width z/(1+z²/10)·√(0.025 + z²/400).
        let half = Z_95 / (1.0 + z_squared / 10.0) * (0.025 + z_squared / 400.0).sqrt();
        let (lower, upper) = wilson_interval(5, 10, Z_95);
        assert!((lower - (0.5 - half)).abs() < 1e-15 && (upper - (0.5 + half)).abs() < 1e-15);
        assert!((lower - 0.236_593).abs() < 1e-6 && (upper - 0.763_407).abs() < 1e-6);
        // Newcombe (1998), Statistics in Medicine 17, 857-872, Table I, method 3 (score
        // interval without continuity correction), 4 decimals.
        for (count, n, published_lower, published_upper) in [
            (81, 263, 0.2553, 0.3662),
            (15, 148, 0.0624, 0.1605),
            (0, 20, 0.0, 0.1611),
            (1, 29, 0.0061, 0.1718),
        ] {
            let (lower, upper) = wilson_interval(count, n, Z_95);
            assert!(
                (lower - published_lower).abs() < 6e-5 && (upper - published_upper).abs() < 6e-5,
                "{count}/{n}: [{lower}, {upper}]"
            );
        }
    }

    #[test]
    fn exceedances_count_strictly_above() {
        let values: Vec<f64> = (1..=100).map(f64::from).collect();
        let stats = stats_of(&values, &[50.0, 0.0, 100.0]);
        let half = stats.exceedance(0).expect("valid");
        assert_eq!((half.count, half.n, half.probability), (50, 100, 0.5));
        assert!(half.lower < 0.5 && 0.5 < half.upper);
        let all = stats.exceedance(1).expect("valid");
        assert_eq!((all.count, all.upper), (100, 1.0));
        let none = stats.exceedance(2).expect("valid");
        assert_eq!((none.count, none.lower), (0, 0.0));
        assert_eq!(
            stats.exceedance(3),
            Err(StatsError::NoSuchThreshold {
                index: 3,
                n_thresholds: 3
            })
        );
        assert_eq!(
            stats_of(&[], &[1.0]).exceedance(0),
            Err(StatsError::NoFiniteValues)
        );
    }

    #[test]
    fn merging_differing_configurations_is_an_error() {
        let mut stats = stats_of(&[1.0], &[1.0, 2.0]);
        let other = stats_of(&[1.0], &[1.0, 2.5]);
        let error = stats.merge(&other).expect_err("thresholds differ");
        assert_eq!(
            error.to_string(),
            "cannot merge statistics with thresholds [1.0, 2.0] and [1.0, 2.5]"
        );
        let coarse =
            ScalarStats::new(&[1.0, 2.0], SketchConfig::new(16).expect("valid")).expect("valid");
        assert!(matches!(
            stats.merge(&coarse),
            Err(StatsError::Sketch(SketchError::ConfigMismatch { .. }))
        ));
        assert_eq!(stats.n(), 1, "a failed merge changes nothing");
        assert_eq!(
            ScalarStats::new(&[1.0, f64::NAN], SketchConfig::default()),
            Err(StatsError::NanThreshold { index: 1 })
        );
    }

    #[test]
    fn serialized_form_is_validated() {
        let stats = stats_of(&[1.0, 2.0, 3.0], &[1.5]);
        let back = ScalarStats::try_from(ScalarStatsRepr::from(stats.clone())).expect("valid");
        assert_eq!(back, stats);
        let mut broken = ScalarStatsRepr::from(stats.clone());
        broken.exceedance_counts = vec![4];
        assert!(ScalarStats::try_from(broken).is_err());
        let mut broken = ScalarStatsRepr::from(stats);
        broken.exceedance_counts.push(0);
        assert!(ScalarStats::try_from(broken).is_err());
    }
}
