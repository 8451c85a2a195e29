//! [`QuantileSketch`]: quantiles of any number of f64 values in bounded memory, with a state
//! that depends only on the multiset of values, so it merges exactly across threads and shards.
//!
//! Design. Each finite value maps to an order-preserving 64-bit key (the IEEE bit pattern with
//! the sign bit flipped for positives and all bits flipped for negatives, so that integer order
//! is numeric order; -0.0 is first made +0.0). A bucket is `key >> shift` with a count. The
//! sketch starts at `shift = 0` (one bucket per distinct value, quantiles exact) and, whenever
//! more than `max_buckets` buckets are occupied, increments `shift`, merging neighbour buckets
//! in pairs, until they fit. Within one binade a bucket spans `2^shift` consecutive f64 values,
//! i.e. a relative width of `2^(shift - 52)`: the resolution is relative, as for loads that
//! span decades it should be.
//!
//! Why the state is a function of the multiset alone: the number of occupied buckets can only
//! fall as `shift` grows, and can only grow as values are added. So after any sequence of adds
//! and merges, `shift` is the least shift at which the values seen occupy at most
//! `max_buckets` buckets (an add or a merge never needs a smaller shift than either input had,
//! and the loop stops at the first that fits), and each bucket's count is the exact number of
//! values in it. The exact minimum and maximum are kept as well.
//!
//! Quantiles follow the type-7 definition (Hyndman & Fan 1996; the default of numpy and R):
//! `x(h)` with `h = p (n - 1)`, interpolated linearly between the order statistics `x(⌊h⌋)`
//! and `x(⌊h⌋ + 1)`. An order statistic is estimated from its bucket: the values of a bucket
//! with `c` values are taken as evenly spread over the bucket's value range (clamped to the
//! exact minimum and maximum), the `j`-th at fraction `(j + 1/2)/c`; rank 0 and rank `n - 1`
//! are the exact minimum and maximum. While `shift = 0` a bucket is one value, so the result is
//! the exact type-7 quantile; after coarsening the error is at most the width of the buckets
//! holding the two order statistics ([`QuantileSketch::quantile_error_bound`]).

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

/// Default bucket limit: 4096 buckets of two u64 each, 64 KiB.
pub const DEFAULT_MAX_BUCKETS: usize = 4096;

/// The sign bit of an f64 / the top bit of a key.
const SIGN_BIT: u64 = 1 << 63;

/// Configuration of a [`QuantileSketch`]. Sketches merge only with equal configurations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "SketchConfigRepr", into = "SketchConfigRepr")]
pub struct SketchConfig {
    max_buckets: usize,
}

impl Default for SketchConfig {
    fn default() -> Self {
        SketchConfig {
            max_buckets: DEFAULT_MAX_BUCKETS,
        }
    }
}

impl SketchConfig {
    /// A sketch keeping at most `max_buckets` buckets (at least 2, so that the shift stays
    /// below 64: at shift 63 there are only two possible buckets).
    pub fn new(max_buckets: usize) -> Result<Self, SketchError> {
        if max_buckets < 2 {
            return Err(SketchError::InvalidMaxBuckets(max_buckets));
        }
        Ok(SketchConfig { max_buckets })
    }

    /// The bucket limit.
    pub fn max_buckets(&self) -> usize {
        self.max_buckets
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SketchConfigRepr {
    max_buckets: usize,
}

impl From<SketchConfig> for SketchConfigRepr {
    fn from(config: SketchConfig) -> Self {
        SketchConfigRepr {
            max_buckets: config.max_buckets,
        }
    }
}

impl TryFrom<SketchConfigRepr> for SketchConfig {
    type Error = SketchError;

    fn try_from(repr: SketchConfigRepr) -> Result<Self, Self::Error> {
        SketchConfig::new(repr.max_buckets)
    }
}

/// What can go wrong with a sketch.
#[derive(Clone, Debug, PartialEq)]
pub enum SketchError {
    /// `max_buckets` below 2.
    InvalidMaxBuckets(usize),
    /// NaN or ±inf offered to [`QuantileSketch::add`].
    NonFiniteValue(f64),
    /// A probability outside `[0, 1]` (or NaN).
    ProbabilityOutOfRange(f64),
    /// A quantile of a sketch that has seen no value.
    Empty,
    /// Merging sketches of different configurations.
    ConfigMismatch {
        /// `max_buckets` of the receiving sketch.
        ours: usize,
        /// `max_buckets` of the other sketch.
        theirs: usize,
    },
    /// A deserialized sketch whose fields contradict each other.
    InvalidState(String),
}

impl fmt::Display for SketchError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SketchError::InvalidMaxBuckets(max_buckets) => write!(
                formatter,
                "a quantile sketch needs at least 2 buckets, got max_buckets = {max_buckets}"
            ),
            SketchError::NonFiniteValue(value) => write!(
                formatter,
                "a quantile sketch takes finite values only, got {value}"
            ),
            SketchError::ProbabilityOutOfRange(probability) => write!(
                formatter,
                "quantile probability must be in [0, 1], got {probability}"
            ),
            SketchError::Empty => write!(formatter, "no values: the quantile is undefined"),
            SketchError::ConfigMismatch { ours, theirs } => write!(
                formatter,
                "cannot merge quantile sketches with max_buckets {ours} and {theirs}"
            ),
            SketchError::InvalidState(reason) => {
                write!(formatter, "invalid quantile sketch: {reason}")
            }
        }
    }
}

impl std::error::Error for SketchError {}

/// One occupied bucket: the values it may hold, `lower ..= upper` (clamped to the exact
/// minimum and maximum of the sketch), and how many it holds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SketchBucket {
    /// Smallest value the bucket can hold (≥ the sketch minimum).
    pub lower: f64,
    /// Largest value the bucket can hold (≤ the sketch maximum).
    pub upper: f64,
    /// Exact number of values in `lower ..= upper`.
    pub count: u64,
}

/// Deterministic, exactly mergeable quantile sketch: see the module documentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SketchRepr", into = "SketchRepr")]
pub struct QuantileSketch {
    config: SketchConfig,
    shift: u32,
    n: u64,
    /// Keys of the exact minimum and maximum (when `n > 0`).
    extreme_keys: Option<(u64, u64)>,
    /// `key >> shift` → number of values.
    buckets: BTreeMap<u64, u64>,
    /// How many of the values are exactly zero. Zeros are common (a time above a level that
    /// is never reached) and zero's key is the first of its bucket, so quantiles that fall on
    /// them come out exactly 0 however coarse the bucket.
    zeros: u64,
}

impl Default for QuantileSketch {
    fn default() -> Self {
        QuantileSketch::new(SketchConfig::default())
    }
}

impl QuantileSketch {
    /// An empty sketch.
    pub fn new(config: SketchConfig) -> Self {
        QuantileSketch {
            config,
            shift: 0,
            n: 0,
            extreme_keys: None,
            buckets: BTreeMap::new(),
            zeros: 0,
        }
    }

    /// Adds a finite value (an error, and no change, for NaN or ±inf).
    pub fn add(&mut self, value: f64) -> Result<(), SketchError> {
        if !value.is_finite() {
            return Err(SketchError::NonFiniteValue(value));
        }
        let key = key_of(value);
        let count = self.buckets.entry(key >> self.shift).or_insert(0);
        *count = count.saturating_add(1);
        self.n = self.n.saturating_add(1);
        if value == 0.0 {
            self.zeros = self.zeros.saturating_add(1);
        }
        self.extreme_keys = Some(match self.extreme_keys {
            Some((min_key, max_key)) => (min_key.min(key), max_key.max(key)),
            None => (key, key),
        });
        self.fit_to_max_buckets();
        Ok(())
    }

    /// Adds everything `other` has seen; the result is the sketch of the union of the two
    /// multisets. An error (and no change) if the configurations differ.
    pub fn merge(&mut self, other: &QuantileSketch) -> Result<(), SketchError> {
        if self.config != other.config {
            return Err(SketchError::ConfigMismatch {
                ours: self.config.max_buckets,
                theirs: other.config.max_buckets,
            });
        }
        let Some((other_min, other_max)) = other.extreme_keys else {
            return Ok(());
        };
        let shift = self.shift.max(other.shift);
        self.coarsen_to(shift);
        let other_extra_shift = shift - other.shift;
        for (index, count) in &other.buckets {
            let bucket = self.buckets.entry(index >> other_extra_shift).or_insert(0);
            *bucket = bucket.saturating_add(*count);
        }
        self.n = self.n.saturating_add(other.n);
        self.zeros = self.zeros.saturating_add(other.zeros);
        self.extreme_keys = Some(match self.extreme_keys {
            Some((min_key, max_key)) => (min_key.min(other_min), max_key.max(other_max)),
            None => (other_min, other_max),
        });
        self.fit_to_max_buckets();
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> SketchConfig {
        self.config
    }

    /// Number of values seen.
    pub fn n(&self) -> u64 {
        self.n
    }

    /// Current shift: a bucket spans `2^shift` consecutive f64 values (0: exact).
    pub fn shift(&self) -> u32 {
        self.shift
    }

    /// Whether every bucket holds a single distinct value, so quantiles, bucket bounds and the
    /// empirical CDF are exact.
    pub fn is_exact(&self) -> bool {
        self.shift == 0
    }

    /// Number of occupied buckets (at most `max_buckets`).
    pub fn n_buckets(&self) -> usize {
        self.buckets.len()
    }

    /// The exact minimum (`None` when empty).
    pub fn min(&self) -> Option<f64> {
        self.extreme_keys.map(|(min_key, _)| value_of(min_key))
    }

    /// The exact maximum (`None` when empty).
    pub fn max(&self) -> Option<f64> {
        self.extreme_keys.map(|(_, max_key)| value_of(max_key))
    }

    /// The occupied buckets in increasing order of value; the zeros are a bucket of their own.
    pub fn buckets(&self) -> impl Iterator<Item = SketchBucket> + '_ {
        self.buckets.iter().flat_map(|(index, count)| {
            let (lower, upper) = self.bucket_bounds(*index);
            let zeros = self.zeros_in(*index);
            let zero_part = (zeros > 0).then_some(SketchBucket {
                lower: 0.0,
                upper: 0.0,
                count: zeros,
            });
            let rest = (*count > zeros).then(|| SketchBucket {
                lower: if zeros > 0 {
                    f64::from_bits(1).max(lower)
                } else {
                    lower
                },
                upper,
                count: *count - zeros,
            });
            zero_part.into_iter().chain(rest)
        })
    }

    /// The zeros in bucket `index`: all of them in zero's bucket, none elsewhere.
    fn zeros_in(&self, index: u64) -> u64 {
        if index == key_of(0.0) >> self.shift {
            self.zeros
        } else {
            0
        }
    }

    /// The largest `(upper - lower) / max(|lower|, |upper|)` over the occupied buckets: how
    /// far, relatively, a value may be from its bucket's other values (0 while exact; 1 or
    /// more for a bucket spanning zero or many binades).
    pub fn max_relative_width(&self) -> f64 {
        self.buckets()
            .map(|bucket| {
                let scale = bucket.lower.abs().max(bucket.upper.abs());
                if scale == 0.0 {
                    0.0
                } else {
                    width(bucket.lower, bucket.upper) / scale
                }
            })
            .fold(0.0, f64::max)
    }

    /// The largest `upper - lower` over the occupied buckets (0 while exact).
    pub fn max_absolute_width(&self) -> f64 {
        self.buckets()
            .map(|bucket| width(bucket.lower, bucket.upper))
            .fold(0.0, f64::max)
    }

    /// The type-7 quantile for probability `p` in `[0, 1]` (see the module documentation):
    /// exact while [`QuantileSketch::is_exact`], else within
    /// [`QuantileSketch::quantile_error_bound`] of it.
    pub fn quantile(&self, p: f64) -> Result<f64, SketchError> {
        let (rank, fraction) = self.rank_of(p)?;
        let lower = self.order_statistic(rank);
        if fraction == 0.0 {
            return Ok(lower.estimate);
        }
        let upper = self.order_statistic(rank + 1);
        Ok(lerp(lower.estimate, upper.estimate, fraction))
    }

    /// A bound on `|quantile(p) - exact type-7 quantile|`: the larger width of the buckets
    /// holding the two order statistics it interpolates (up to rounding, a few ulps). Both the
    /// estimate and the exact quantile lie between the interpolations of those buckets' lower
    /// and upper bounds. 0 while [`QuantileSketch::is_exact`].
    pub fn quantile_error_bound(&self, p: f64) -> Result<f64, SketchError> {
        let (rank, fraction) = self.rank_of(p)?;
        let lower = self.order_statistic(rank);
        let mut bound = width(lower.lower, lower.upper);
        if fraction > 0.0 {
            let upper = self.order_statistic(rank + 1);
            bound = bound.max(width(upper.lower, upper.upper));
        }
        Ok(bound)
    }

    /// `(⌊h⌋, h - ⌊h⌋)` for `h = p (n - 1)`.
    fn rank_of(&self, p: f64) -> Result<(u64, f64), SketchError> {
        if !(0.0..=1.0).contains(&p) {
            return Err(SketchError::ProbabilityOutOfRange(p));
        }
        if self.n == 0 {
            return Err(SketchError::Empty);
        }
        let last_rank = self.n - 1;
        let position = p * last_rank as f64;
        let rank = (position.floor() as u64).min(last_rank);
        let fraction = if rank == last_rank {
            0.0
        } else {
            position - rank as f64
        };
        Ok((rank, fraction))
    }

    /// Estimate and bounds of the order statistic of 0-based `rank` (`rank < n`).
    fn order_statistic(&self, rank: u64) -> OrderStatistic {
        let (min, max) = (
            self.min().unwrap_or(f64::NAN),
            self.max().unwrap_or(f64::NAN),
        );
        if rank == 0 {
            return OrderStatistic::exact(min);
        }
        if rank + 1 >= self.n {
            return OrderStatistic::exact(max);
        }
        let mut before = 0u64;
        for bucket in self.buckets() {
            if rank < before + bucket.count {
                let position_in_bucket = (rank - before) as f64 + 0.5;
                let estimate = lerp(
                    bucket.lower,
                    bucket.upper,
                    position_in_bucket / bucket.count as f64,
                );
                return OrderStatistic {
                    estimate,
                    lower: bucket.lower,
                    upper: bucket.upper,
                };
            }
            before += bucket.count;
        }
        // Only reachable if the counts did not add up to n, which the constructors exclude.
        OrderStatistic::exact(max)
    }

    /// Value bounds of bucket `index`, clamped to the exact minimum and maximum.
    fn bucket_bounds(&self, index: u64) -> (f64, f64) {
        let first_key = index << self.shift;
        let last_key = first_key | low_mask(self.shift);
        let (min_key, max_key) = self.extreme_keys.unwrap_or((first_key, last_key));
        (
            value_of(first_key.max(min_key)),
            value_of(last_key.min(max_key)),
        )
    }

    /// Coarsens until at most `max_buckets` buckets are occupied.
    fn fit_to_max_buckets(&mut self) {
        while self.buckets.len() > self.config.max_buckets {
            self.coarsen_to(self.shift + 1);
        }
    }

    /// Re-buckets at `shift` (≥ the current shift).
    fn coarsen_to(&mut self, shift: u32) {
        if shift <= self.shift {
            return;
        }
        let extra = shift - self.shift;
        let mut coarser = BTreeMap::new();
        for (index, count) in std::mem::take(&mut self.buckets) {
            let bucket = coarser.entry(index >> extra).or_insert(0u64);
            *bucket = bucket.saturating_add(count);
        }
        self.buckets = coarser;
        self.shift = shift;
    }
}

struct OrderStatistic {
    estimate: f64,
    lower: f64,
    upper: f64,
}

impl OrderStatistic {
    fn exact(value: f64) -> Self {
        OrderStatistic {
            estimate: value,
            lower: value,
            upper: value,
        }
    }
}

/// The order-preserving key of a finite value (-0.0 as +0.0).
pub(crate) fn key_of(value: f64) -> u64 {
    let bits = (value + 0.0).to_bits();
    if bits & SIGN_BIT != 0 {
        !bits
    } else {
        bits | SIGN_BIT
    }
}

/// The value of a key (inverse of [`key_of`]; -0.0 comes back as +0.0).
pub(crate) fn value_of(key: u64) -> f64 {
    let bits = if key & SIGN_BIT != 0 {
        key & !SIGN_BIT
    } else {
        !key
    };
    f64::from_bits(bits) + 0.0
}

fn low_mask(shift: u32) -> u64 {
    if shift >= 64 {
        u64::MAX
    } else {
        (1u64 << shift) - 1
    }
}

/// `upper - lower` without overflow to inf for buckets spanning (almost) all of f64.
fn width(lower: f64, upper: f64) -> f64 {
    let difference = upper - lower;
    if difference.is_finite() {
        difference
    } else {
        f64::MAX
    }
}

/// `a + (b - a) t` for `a <= b`, `t` in `[0, 1]`, kept within `[a, b]` and free of overflow.
pub(crate) fn lerp(a: f64, b: f64, t: f64) -> f64 {
    let difference = b - a;
    let value = if difference.is_finite() {
        a + difference * t
    } else {
        a * (1.0 - t) + b * t
    };
    value.max(a).min(b)
}

/// The serialized form: configuration, shift, count, exact extremes (as exact strings) and the
/// buckets as `[index, count]` pairs in increasing order.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SketchRepr {
    config: SketchConfig,
    shift: u32,
    n: u64,
    #[serde(with = "super::exact_f64::option")]
    min: Option<f64>,
    #[serde(with = "super::exact_f64::option")]
    max: Option<f64>,
    buckets: Vec<(u64, u64)>,
    #[serde(default)]
    zeros: u64,
}

impl From<QuantileSketch> for SketchRepr {
    fn from(sketch: QuantileSketch) -> Self {
        SketchRepr {
            config: sketch.config,
            shift: sketch.shift,
            n: sketch.n,
            min: sketch.min(),
            max: sketch.max(),
            buckets: sketch.buckets.into_iter().collect(),
            zeros: sketch.zeros,
        }
    }
}

impl TryFrom<SketchRepr> for QuantileSketch {
    type Error = SketchError;

    fn try_from(repr: SketchRepr) -> Result<Self, Self::Error> {
        let invalid = |reason: String| Err(SketchError::InvalidState(reason));
        if repr.shift > 63 {
            return invalid(format!("shift {} is above 63", repr.shift));
        }
        if repr.buckets.len() > repr.config.max_buckets {
            return invalid(format!(
                "{} buckets exceed max_buckets = {}",
                repr.buckets.len(),
                repr.config.max_buckets
            ));
        }
        let mut total = 0u64;
        let mut previous: Option<u64> = None;
        for (index, count) in &repr.buckets {
            if previous.is_some_and(|previous| previous >= *index) {
                return invalid(format!("bucket {index} is out of order"));
            }
            if repr.shift > 0 && index >> (64 - repr.shift) != 0 {
                return invalid(format!(
                    "bucket {index} is too large for shift {}",
                    repr.shift
                ));
            }
            if *count == 0 {
                return invalid(format!("bucket {index} has count 0"));
            }
            total = total
                .checked_add(*count)
                .ok_or_else(|| SketchError::InvalidState("counts overflow".to_string()))?;
            previous = Some(*index);
        }
        if total != repr.n {
            return invalid(format!(
                "bucket counts add up to {total}, not n = {}",
                repr.n
            ));
        }
        let extreme_keys = match (
            repr.min,
            repr.max,
            repr.buckets.first(),
            repr.buckets.last(),
        ) {
            (None, None, None, None) => {
                if repr.shift != 0 {
                    return invalid(format!("an empty sketch has shift {}", repr.shift));
                }
                None
            }
            (Some(min), Some(max), Some((first, _)), Some((last, _))) => {
                if !min.is_finite() || !max.is_finite() || min > max {
                    return invalid(format!("minimum {min} and maximum {max} are not ordered"));
                }
                let (min_key, max_key) = (key_of(min), key_of(max));
                if min_key >> repr.shift != *first || max_key >> repr.shift != *last {
                    return invalid(format!(
                        "minimum {min} or maximum {max} is not in the first or last bucket"
                    ));
                }
                Some((min_key, max_key))
            }
            _ => return invalid("minimum, maximum and buckets disagree on emptiness".to_string()),
        };
        let zero_bucket = key_of(0.0) >> repr.shift;
        let in_zero_bucket = repr
            .buckets
            .iter()
            .find(|(index, _)| *index == zero_bucket)
            .map_or(0, |(_, count)| *count);
        if repr.zeros > in_zero_bucket {
            return invalid(format!(
                "{} zeros but {in_zero_bucket} values in zero's bucket",
                repr.zeros
            ));
        }
        Ok(QuantileSketch {
            config: repr.config,
            shift: repr.shift,
            n: repr.n,
            extreme_keys,
            buckets: repr.buckets.into_iter().collect(),
            zeros: repr.zeros,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monte_carlo::stats::test_numbers::{below, splitmix64, uniform};

    fn shuffle(values: &mut [f64], state: &mut u64) {
        for index in (1..values.len()).rev() {
            values.swap(index, below(state, index + 1));
        }
    }

    fn sketch_of(values: &[f64], max_buckets: usize) -> QuantileSketch {
        let mut sketch = QuantileSketch::new(SketchConfig::new(max_buckets).expect("valid"));
        for value in values {
            sketch.add(*value).expect("finite");
        }
        sketch
    }

    /// Type-7 quantile of sorted values, textbook form (the same interpolation formula).
    fn type7(sorted: &[f64], p: f64) -> f64 {
        let position = p * (sorted.len() - 1) as f64;
        let rank = position.floor() as usize;
        if rank + 1 >= sorted.len() {
            return sorted[sorted.len() - 1];
        }
        let fraction = position - rank as f64;
        if fraction == 0.0 {
            return sorted[rank];
        }
        lerp(sorted[rank], sorted[rank + 1], fraction)
    }

    fn sorted(values: &[f64]) -> Vec<f64> {
        let mut sorted: Vec<f64> = values.iter().map(|value| value + 0.0).collect();
        sorted.sort_by(f64::total_cmp);
        sorted
    }

    const PROBABILITIES: [f64; 12] = [
        0.0, 0.001, 0.01, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999, 1.0,
    ];

    #[test]
    fn keys_preserve_order_and_invert() {
        let values = [
            f64::MIN,
            -1e300,
            -1.0,
            -5e-324,
            0.0,
            5e-324,
            f64::MIN_POSITIVE,
            1.0,
            1.0 + f64::EPSILON,
            f64::MAX,
        ];
        for pair in values.windows(2) {
            assert!(key_of(pair[0]) < key_of(pair[1]), "{pair:?}");
        }
        for value in values {
            assert_eq!(value_of(key_of(value)).to_bits(), value.to_bits());
        }
        assert_eq!(key_of(-0.0), key_of(0.0));
    }

    #[test]
    fn quantiles_on_zeros_are_exactly_zero_in_a_coarse_sketch() {
        // Three quarters zeros, the rest spread over many binades: the sketch coarsens until
        // zero shares its bucket with tiny positive values, and still reads zeros as zeros.
        let mut values = vec![0.0; 3000];
        let mut state = 11;
        values.extend((0..1000).map(|_| 10f64.powf(uniform(&mut state) * 40.0 - 20.0)));
        let sketch = sketch_of(&values, 16);
        assert!(sketch.shift() > 50, "coarse enough to share zero's bucket");
        for p in [0.0, 0.3, 0.5, 0.74] {
            assert_eq!(sketch.quantile(p).expect("quantile"), 0.0, "p = {p}");
        }
        assert!(sketch.quantile(0.9).expect("quantile") > 0.0);
        let zero_bucket = sketch
            .buckets()
            .find(|b| b.upper == 0.0)
            .expect("a zero bucket");
        assert_eq!(zero_bucket.count, 3000);
        let total: u64 = sketch.buckets().map(|b| b.count).sum();
        assert_eq!(total, 4000);
    }

    #[test]
    fn hand_computed_type7_quantiles() {
        // numpy.quantile([1, 2, 3, 4, 10], p): h = 4p; p = 0.3 -> 2 + 0.2·1, p = 0.9 -> 4 + 0.6·6.
        let sketch = sketch_of(&[10.0, 3.0, 1.0, 4.0, 2.0], 2048);
        let expected = [(0.0, 1.0), (0.3, 2.2), (0.5, 3.0), (0.9, 7.6), (1.0, 10.0)];
        for (p, value) in expected {
            let quantile = sketch.quantile(p).expect("valid");
            assert!((quantile - value).abs() < 1e-15, "p = {p}: {quantile}");
        }
        assert_eq!(
            sketch.quantile(0.3),
            Ok(type7(&[1.0, 2.0, 3.0, 4.0, 10.0], 0.3))
        );
    }

    #[test]
    fn quantiles_are_exact_before_coarsening() {
        let mut state = 11;
        for round in 0..50 {
            let n = 1 + below(&mut state, 1500);
            let values: Vec<f64> = (0..n)
                .map(|_| {
                    let magnitude = (uniform(&mut state) * 20.0 - 10.0).exp();
                    // Ties and signs on purpose.
                    match below(&mut state, 5) {
                        0 => 0.0,
                        1 => -magnitude,
                        2 => (magnitude * 4.0).round(),
                        _ => magnitude,
                    }
                })
                .collect();
            let sketch = sketch_of(&values, 2048);
            assert!(sketch.is_exact(), "round {round}");
            let reference = sorted(&values);
            let mut probabilities = PROBABILITIES.to_vec();
            probabilities.extend((0..20).map(|_| uniform(&mut state)));
            for p in probabilities {
                let quantile = sketch.quantile(p).expect("valid");
                assert_eq!(
                    quantile.to_bits(),
                    type7(&reference, p).to_bits(),
                    "round {round}, p = {p}"
                );
                assert_eq!(sketch.quantile_error_bound(p), Ok(0.0));
            }
            assert_eq!(sketch.min(), reference.first().copied());
            assert_eq!(sketch.max(), reference.last().copied());
        }
    }

    #[test]
    fn coarsened_quantiles_stay_within_the_bucket_width() {
        let mut state = 12;
        // Lognormal-like over 6 decades, plus negatives and zeros.
        let values: Vec<f64> = (0..100_000)
            .map(|index| {
                let magnitude = (uniform(&mut state) * 14.0 - 7.0).exp();
                match index % 10 {
                    0 => -magnitude,
                    1 => 0.0,
                    _ => magnitude,
                }
            })
            .collect();
        let reference = sorted(&values);
        for max_buckets in [16, 256, 2048] {
            let sketch = sketch_of(&values, max_buckets);
            assert!(!sketch.is_exact());
            assert!(sketch.n_buckets() <= max_buckets);
            let mut probabilities = PROBABILITIES.to_vec();
            probabilities.extend((0..200).map(|_| uniform(&mut state)));
            for p in probabilities {
                let quantile = sketch.quantile(p).expect("valid");
                let exact = type7(&reference, p);
                let bound = sketch.quantile_error_bound(p).expect("valid");
                let slack = 4.0 * f64::EPSILON * exact.abs();
                assert!(
                    (quantile - exact).abs() <= bound + slack,
                    "max_buckets {max_buckets}, p = {p}: {quantile} vs {exact}, bound {bound}"
                );
                assert!(bound <= sketch.max_absolute_width());
            }
        }
    }

    #[test]
    fn narrow_distribution_is_resolved() {
        // 1000 ± 0.1, 10^5 values, 2048 buckets: quantile error below 1e-3 of the spread.
        let mut state = 13;
        let values: Vec<f64> = (0..100_000)
            .map(|_| 1000.0 + 0.2 * (uniform(&mut state) - 0.5))
            .collect();
        let reference = sorted(&values);
        let sketch = sketch_of(&values, 2048);
        let spread = reference[reference.len() - 1] - reference[0];
        let mut worst = 0.0f64;
        for step in 0..=1000 {
            let p = f64::from(step) / 1000.0;
            let error = (sketch.quantile(p).expect("valid") - type7(&reference, p)).abs();
            worst = worst.max(error);
        }
        assert!(
            worst < 1e-3 * spread,
            "worst error {worst}, spread {spread}"
        );
        assert!(sketch.max_absolute_width() < 1e-3 * spread);
        assert!(sketch.max_relative_width() < 1e-6);
    }

    #[test]
    fn state_depends_only_on_the_multiset() {
        let mut state = 14;
        for round in 0..30 {
            let n = 1 + below(&mut state, 20_000);
            let mut values: Vec<f64> = (0..n)
                .map(|_| {
                    let value = (uniform(&mut state) * 30.0 - 15.0).exp();
                    if splitmix64(&mut state) & 3 == 0 {
                        -value
                    } else {
                        value
                    }
                })
                .collect();
            let max_buckets = 2 + below(&mut state, 500);
            let direct = sketch_of(&values, max_buckets);
            // Reference straight from the multiset: the least shift at which the distinct
            // `key >> shift` fit, and the counts at that shift.
            let keys: Vec<u64> = values.iter().map(|value| key_of(*value)).collect();
            let mut shift = 0;
            let occupied = |shift: u32| {
                let mut buckets: Vec<u64> = keys.iter().map(|key| key >> shift).collect();
                buckets.sort_unstable();
                buckets.dedup();
                buckets.len()
            };
            while occupied(shift) > max_buckets {
                shift += 1;
            }
            let mut expected: BTreeMap<u64, u64> = BTreeMap::new();
            for key in &keys {
                *expected.entry(key >> shift).or_insert(0) += 1;
            }
            assert_eq!(direct.shift(), shift, "round {round}");
            assert_eq!(direct.buckets, expected, "round {round}");
            // Any order and grouping gives the same state.
            shuffle(&mut values, &mut state);
            let mut parts: Vec<QuantileSketch> = values
                .chunks(1 + below(&mut state, 3000))
                .map(|chunk| sketch_of(chunk, max_buckets))
                .collect();
            while parts.len() > 1 {
                let first = parts.swap_remove(below(&mut state, parts.len()));
                let index = below(&mut state, parts.len());
                parts[index].merge(&first).expect("same config");
            }
            assert_eq!(parts[0], direct, "round {round}");
        }
    }

    #[test]
    fn negative_zero_and_positive_values() {
        let values = [-3.0, -0.0, 0.0, 2.0, -1.5, 0.0, 7.0];
        let sketch = sketch_of(&values, 2048);
        let plus_zero = sketch_of(&[-3.0, 0.0, 0.0, 2.0, -1.5, 0.0, 7.0], 2048);
        assert_eq!(sketch, plus_zero);
        assert_eq!(sketch.min(), Some(-3.0));
        assert_eq!(sketch.max(), Some(7.0));
        assert_eq!(sketch.quantile(0.5), Ok(0.0));
        assert_eq!(
            sketch.quantile(0.25).expect("valid").to_bits(),
            (-0.75f64).to_bits()
        );
        // Coarsened to two buckets: negatives and non-negatives.
        let coarse = sketch_of(&values, 2);
        assert_eq!(coarse.shift(), 63);
        let buckets: Vec<SketchBucket> = coarse.buckets().collect();
        assert_eq!(
            buckets,
            vec![
                SketchBucket {
                    lower: -3.0,
                    upper: 0.0,
                    count: 2
                },
                // The zeros are a bucket of their own.
                SketchBucket {
                    lower: 0.0,
                    upper: 0.0,
                    count: 3
                },
                SketchBucket {
                    lower: f64::from_bits(1),
                    upper: 7.0,
                    count: 2
                },
            ]
        );
        assert_eq!(coarse.quantile(0.5), Ok(0.0));
        assert_eq!(coarse.quantile(0.0), Ok(-3.0));
        assert_eq!(coarse.quantile(1.0), Ok(7.0));
    }

    #[test]
    fn extreme_values_do_not_overflow() {
        let sketch = sketch_of(&[f64::MIN, f64::MAX, 0.0, 1.0], 2);
        for p in PROBABILITIES {
            let quantile = sketch.quantile(p).expect("valid");
            assert!(quantile.is_finite(), "p = {p}");
            assert!(sketch.quantile_error_bound(p).expect("valid").is_finite());
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut sketch = QuantileSketch::default();
        assert_eq!(sketch.quantile(0.5), Err(SketchError::Empty));
        assert!(matches!(
            sketch.add(f64::NAN),
            Err(SketchError::NonFiniteValue(_))
        ));
        assert_eq!(
            sketch.add(f64::INFINITY),
            Err(SketchError::NonFiniteValue(f64::INFINITY))
        );
        sketch.add(1.0).expect("finite");
        assert_eq!(sketch.n(), 1);
        assert_eq!(
            sketch.quantile(1.5),
            Err(SketchError::ProbabilityOutOfRange(1.5))
        );
        assert!(sketch.quantile(f64::NAN).is_err());
        assert_eq!(SketchConfig::new(1), Err(SketchError::InvalidMaxBuckets(1)));
        let other = QuantileSketch::new(SketchConfig::new(10).expect("valid"));
        let error = sketch.merge(&other).expect_err("configs differ");
        assert_eq!(
            error.to_string(),
            "cannot merge quantile sketches with max_buckets 4096 and 10"
        );
    }

    #[test]
    fn serialized_form_round_trips_and_is_validated() {
        let mut state = 15;
        let values: Vec<f64> = (0..5000).map(|_| uniform(&mut state) * 1e-3).collect();
        let sketch = sketch_of(&values, 64);
        let back = QuantileSketch::try_from(SketchRepr::from(sketch.clone())).expect("valid");
        assert_eq!(back, sketch);
        let empty = QuantileSketch::default();
        assert_eq!(
            QuantileSketch::try_from(SketchRepr::from(empty.clone())),
            Ok(empty)
        );
        let mut broken = SketchRepr::from(sketch.clone());
        broken.n += 1;
        assert!(QuantileSketch::try_from(broken).is_err());
        let mut broken = SketchRepr::from(sketch.clone());
        broken.min = Some(-1.0);
        assert!(QuantileSketch::try_from(broken).is_err());
        let mut broken = SketchRepr::from(sketch);
        broken.buckets.swap(0, 1);
        assert!(QuantileSketch::try_from(broken).is_err());
    }
}
