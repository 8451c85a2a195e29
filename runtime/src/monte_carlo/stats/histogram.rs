//! [`Histogram`]: counts in fixed, equal-width bins, for plots and tables of per-sample values.
//!
//! Fixed bins (chosen before the run) make the counts a function of the multiset of values,
//! so histograms of shards merge exactly. [`Histogram::from_sketch`] builds one after the run
//! from a [`QuantileSketch`] instead, when the range was not known in advance: exact when the
//! sketch is exact, otherwise an approximation that spreads each sketch bucket over the bins
//! in proportion to overlap (see there).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::sketch::QuantileSketch;

/// Upper limit on the number of bins (16 Mi), so that a bad configuration fails with an error
/// instead of exhausting memory.
pub const MAX_BINS: usize = 1 << 24;

/// What can go wrong with a histogram.
#[derive(Clone, Debug, PartialEq)]
pub enum HistogramError {
    /// Bounds not finite or not increasing, or a bin count of 0 or above [`MAX_BINS`].
    InvalidBins {
        /// Lower bound asked for.
        lo: f64,
        /// Upper bound asked for.
        hi: f64,
        /// Number of bins asked for.
        n_bins: usize,
    },
    /// Merging histograms with different bins.
    BinsDiffer {
        /// `(lo, hi, n_bins)` of the receiving histogram.
        ours: (f64, f64, usize),
        /// `(lo, hi, n_bins)` of the other one.
        theirs: (f64, f64, usize),
    },
    /// A deserialized histogram whose fields contradict each other.
    InvalidState(String),
}

impl fmt::Display for HistogramError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HistogramError::InvalidBins { lo, hi, n_bins } => write!(
                formatter,
                "invalid histogram bins: {n_bins} bins over [{lo}, {hi}] (need finite lo < hi \
                 and 1 to {MAX_BINS} bins)"
            ),
            HistogramError::BinsDiffer { ours, theirs } => write!(
                formatter,
                "cannot merge histograms with bins {} over [{}, {}] and {} over [{}, {}]",
                ours.2, ours.0, ours.1, theirs.2, theirs.0, theirs.1
            ),
            HistogramError::InvalidState(reason) => {
                write!(formatter, "invalid histogram: {reason}")
            }
        }
    }
}

impl std::error::Error for HistogramError {}

/// Fixed-bin histogram. Bin `i` of `n_bins` over `[lo, hi]` holds the values with
/// `⌊(x - lo)/(hi - lo) · n_bins⌋ = i`; `x = hi` goes to the last bin (the last bin is closed,
/// as in numpy). Values below `lo` (and -inf) count as underflow, above `hi` (and +inf) as
/// overflow; NaN is ignored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "HistogramRepr", into = "HistogramRepr")]
pub struct Histogram {
    lo: f64,
    hi: f64,
    counts: Vec<u64>,
    underflow: u64,
    overflow: u64,
}

impl Histogram {
    /// An empty histogram of `n_bins` equal bins over `[lo, hi]`.
    pub fn new(lo: f64, hi: f64, n_bins: usize) -> Result<Self, HistogramError> {
        let valid = lo.is_finite() && hi.is_finite() && lo < hi && (1..=MAX_BINS).contains(&n_bins);
        if !valid {
            return Err(HistogramError::InvalidBins { lo, hi, n_bins });
        }
        Ok(Histogram {
            lo,
            hi,
            counts: vec![0; n_bins],
            underflow: 0,
            overflow: 0,
        })
    }

    /// Counts one value.
    pub fn add(&mut self, value: f64) {
        self.add_count(value, 1);
    }

    /// Counts `count` copies of `value`.
    pub fn add_count(&mut self, value: f64, count: u64) {
        let slot = match self.target_of(value) {
            Some(Target::Underflow) => &mut self.underflow,
            Some(Target::Overflow) => &mut self.overflow,
            Some(Target::Bin(index)) => &mut self.counts[index],
            None => return,
        };
        *slot = slot.saturating_add(count);
    }

    /// Adds the counts of `other`. An error, and no change, unless both have the same bins
    /// (bounds equal bit for bit).
    pub fn merge(&mut self, other: &Histogram) -> Result<(), HistogramError> {
        if self.lo.to_bits() != other.lo.to_bits()
            || self.hi.to_bits() != other.hi.to_bits()
            || self.counts.len() != other.counts.len()
        {
            return Err(HistogramError::BinsDiffer {
                ours: (self.lo, self.hi, self.counts.len()),
                theirs: (other.lo, other.hi, other.counts.len()),
            });
        }
        for (count, other_count) in self.counts.iter_mut().zip(&other.counts) {
            *count = count.saturating_add(*other_count);
        }
        self.underflow = self.underflow.saturating_add(other.underflow);
        self.overflow = self.overflow.saturating_add(other.overflow);
        Ok(())
    }

    /// A histogram of the values a sketch has seen. Each sketch bucket `lower ..= upper` with
    /// `c` values is spread over the bins (and underflow, overflow) in proportion to the
    /// length of overlap, as if its values were uniform over the bucket; the shares are
    /// rounded so that their running total is `round(c · overlap so far / width)`, which
    /// keeps every count an integer and the bucket's total exactly `c`. A bucket holding a
    /// single value (`lower = upper`; every bucket of an exact sketch) goes whole to that
    /// value's bin, so the histogram of an exact sketch equals the histogram of the values.
    /// Otherwise approximate: a bucket's values need not be uniform over it, and the bucket
    /// (of relative width [`QuantileSketch::max_relative_width`] at most) can be much wider
    /// than a bin.
    pub fn from_sketch(
        sketch: &QuantileSketch,
        lo: f64,
        hi: f64,
        n_bins: usize,
    ) -> Result<Histogram, HistogramError> {
        let mut histogram = Histogram::new(lo, hi, n_bins)?;
        let mut targets: Vec<(Target, f64)> = Vec::new();
        for bucket in sketch.buckets() {
            // Halves, so that a bucket spanning most of f64 has a finite width.
            let half_width = bucket.upper * 0.5 - bucket.lower * 0.5;
            if bucket.lower == bucket.upper || half_width <= 0.0 {
                // One value (or a width lost to subnormal halving).
                histogram.add_count(bucket.lower, bucket.count);
                continue;
            }
            // The targets the bucket overlaps, each with its upper edge.
            targets.clear();
            if bucket.lower < lo {
                targets.push((Target::Underflow, lo));
            }
            if bucket.upper >= lo && bucket.lower <= hi {
                let first = histogram.bin_of(bucket.lower.max(lo));
                let last = histogram.bin_of(bucket.upper.min(hi));
                targets.extend(
                    (first..=last).map(|index| (Target::Bin(index), histogram.bin_edge(index + 1))),
                );
            }
            if bucket.upper > hi {
                targets.push((Target::Overflow, f64::INFINITY));
            }
            let mut allotted = 0u64;
            for (position, (target, edge)) in targets.iter().enumerate() {
                let total = if position + 1 == targets.len() {
                    // The last target takes the rest, so the bucket's total is kept exactly.
                    bucket.count
                } else {
                    let covered = (edge.clamp(bucket.lower, bucket.upper) * 0.5
                        - bucket.lower * 0.5)
                        / half_width;
                    let total = (bucket.count as f64 * covered.clamp(0.0, 1.0)).round() as u64;
                    total.clamp(allotted, bucket.count)
                };
                let slot = match target {
                    Target::Underflow => &mut histogram.underflow,
                    Target::Overflow => &mut histogram.overflow,
                    Target::Bin(index) => &mut histogram.counts[*index],
                };
                *slot = slot.saturating_add(total - allotted);
                allotted = total;
            }
        }
        Ok(histogram)
    }

    /// Lower bound.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper bound.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// Number of bins.
    pub fn n_bins(&self) -> usize {
        self.counts.len()
    }

    /// Count per bin.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }

    /// Values below `lo` (including -inf).
    pub fn underflow(&self) -> u64 {
        self.underflow
    }

    /// Values above `hi` (including +inf).
    pub fn overflow(&self) -> u64 {
        self.overflow
    }

    /// All counted values: bins, underflow and overflow.
    pub fn total(&self) -> u64 {
        self.counts.iter().fold(
            self.underflow.saturating_add(self.overflow),
            |total, count| total.saturating_add(*count),
        )
    }

    /// Edge `i` of `0 ..= n_bins`: `lo + (hi - lo) · i / n_bins` (the bin assignment of values
    /// within an ulp or so of an inner edge follows the formula of the type documentation).
    pub fn bin_edge(&self, index: usize) -> f64 {
        bin_edge(index, self.lo, self.hi, self.counts.len())
    }

    fn target_of(&self, value: f64) -> Option<Target> {
        if value.is_nan() {
            None
        } else if value < self.lo {
            Some(Target::Underflow)
        } else if value > self.hi {
            Some(Target::Overflow)
        } else {
            Some(Target::Bin(self.bin_of(value)))
        }
    }

    /// Bin of a value in `[lo, hi]`.
    fn bin_of(&self, value: f64) -> usize {
        bin_index(value, self.lo, self.hi, self.counts.len())
    }
}

/// `⌊(x - lo)/(hi - lo) · n⌋` for `x` in `[lo, hi]`, the last bin closed. Evaluated on halves,
/// which gives the same bits while nothing overflows and keeps bounds like `±f64::MAX`
/// usable.
pub(crate) fn bin_index(value: f64, lo: f64, hi: f64, n_bins: usize) -> usize {
    let position = (value * 0.5 - lo * 0.5) / (hi * 0.5 - lo * 0.5) * n_bins as f64;
    (position as usize).min(n_bins.saturating_sub(1))
}

/// `lo + (hi - lo) · index / n_bins` (`hi` from `index = n_bins` on), on halves like
/// [`bin_index`].
pub(crate) fn bin_edge(index: usize, lo: f64, hi: f64, n_bins: usize) -> f64 {
    if index >= n_bins {
        return hi;
    }
    let fraction = index as f64 / n_bins as f64;
    (lo * 0.5 + (hi * 0.5 - lo * 0.5) * fraction) * 2.0
}

#[derive(Clone, Copy)]
enum Target {
    Underflow,
    Bin(usize),
    Overflow,
}

/// The serialized form, bounds as exact strings.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct HistogramRepr {
    #[serde(with = "super::exact_f64")]
    lo: f64,
    #[serde(with = "super::exact_f64")]
    hi: f64,
    counts: Vec<u64>,
    underflow: u64,
    overflow: u64,
}

impl From<Histogram> for HistogramRepr {
    fn from(histogram: Histogram) -> Self {
        HistogramRepr {
            lo: histogram.lo,
            hi: histogram.hi,
            counts: histogram.counts,
            underflow: histogram.underflow,
            overflow: histogram.overflow,
        }
    }
}

impl TryFrom<HistogramRepr> for Histogram {
    type Error = HistogramError;

    fn try_from(repr: HistogramRepr) -> Result<Self, Self::Error> {
        let mut histogram = Histogram::new(repr.lo, repr.hi, repr.counts.len())?;
        histogram.counts = repr.counts;
        histogram.underflow = repr.underflow;
        histogram.overflow = repr.overflow;
        Ok(histogram)
    }
}

#[cfg(test)]
mod tests {
    use super::super::sketch::SketchConfig;
    use super::*;
    use crate::monte_carlo::stats::test_numbers::uniform;

    #[test]
    fn values_land_in_their_bins() {
        let mut histogram = Histogram::new(0.0, 10.0, 5).expect("valid");
        for value in [
            -1.0,
            0.0,
            1.999,
            2.0,
            5.5,
            9.999,
            10.0,
            10.001,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            histogram.add(value);
        }
        assert_eq!(histogram.counts(), &[2, 1, 1, 0, 2]);
        assert_eq!((histogram.underflow(), histogram.overflow()), (2, 2));
        assert_eq!(histogram.total(), 10, "NaN is ignored");
        assert_eq!(histogram.bin_edge(2), 4.0);
        assert_eq!(histogram.bin_edge(5), 10.0);
    }

    #[test]
    fn the_widest_bounds_work() {
        let mut histogram = Histogram::new(-f64::MAX, f64::MAX, 4).expect("valid");
        for value in [-f64::MAX, -1e300, 0.0, 1.0, f64::MAX, f64::INFINITY] {
            histogram.add(value);
        }
        // Bins [-MAX, -MAX/2), [-MAX/2, 0), [0, MAX/2), [MAX/2, MAX].
        assert_eq!(histogram.counts(), &[1, 1, 2, 1]);
        assert_eq!(histogram.overflow(), 1);
        assert_eq!(histogram.bin_edge(2), 0.0);
        assert_eq!(histogram.bin_edge(1), -f64::MAX * 0.5);
    }

    #[test]
    fn merge_adds_counts_and_checks_bins() {
        let mut first = Histogram::new(-1.0, 1.0, 4).expect("valid");
        let mut second = first.clone();
        first.add(-0.9);
        second.add(0.9);
        second.add(5.0);
        first.merge(&second).expect("same bins");
        assert_eq!(first.counts(), &[1, 0, 0, 1]);
        assert_eq!(first.overflow(), 1);
        let other = Histogram::new(-1.0, 1.0, 5).expect("valid");
        let error = first.merge(&other).expect_err("bins differ");
        assert_eq!(
            error.to_string(),
            "cannot merge histograms with bins 4 over [-1, 1] and 5 over [-1, 1]"
        );
    }

    #[test]
    fn invalid_bins_are_an_error() {
        for (lo, hi, n_bins) in [
            (1.0, 1.0, 3),
            (2.0, 1.0, 3),
            (f64::NAN, 1.0, 3),
            (0.0, f64::INFINITY, 3),
            (0.0, 1.0, 0),
            (0.0, 1.0, MAX_BINS + 1),
        ] {
            assert!(
                Histogram::new(lo, hi, n_bins).is_err(),
                "{lo} {hi} {n_bins}"
            );
        }
    }

    #[test]
    fn from_exact_sketch_equals_direct_histogram() {
        let mut state = 31;
        let mut sketch = QuantileSketch::default();
        let mut direct = Histogram::new(-2.0, 3.0, 37).expect("valid");
        for _ in 0..1500 {
            let value = (uniform(&mut state) * 7.0 - 3.0).round_ties_even() * 0.75;
            sketch.add(value).expect("finite");
            direct.add(value);
        }
        assert!(sketch.is_exact());
        let from_sketch = Histogram::from_sketch(&sketch, -2.0, 3.0, 37).expect("valid");
        assert_eq!(from_sketch, direct);
    }

    #[test]
    fn from_coarse_sketch_keeps_totals_and_is_close() {
        // 10^5 uniform values on [0, 10), sketch of 64 buckets: buckets are wider than the
        // bins near 10 (relative width ~1/16), so the shares are approximate.
        let mut state = 32;
        let mut sketch = QuantileSketch::new(SketchConfig::new(64).expect("valid"));
        let mut direct = Histogram::new(1.0, 9.0, 16).expect("valid");
        for _ in 0..100_000 {
            let value = uniform(&mut state) * 10.0;
            sketch.add(value).expect("finite");
            direct.add(value);
        }
        assert!(!sketch.is_exact());
        let from_sketch = Histogram::from_sketch(&sketch, 1.0, 9.0, 16).expect("valid");
        assert_eq!(from_sketch.total(), 100_000);
        let largest_difference = from_sketch
            .counts()
            .iter()
            .zip(direct.counts())
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0);
        // Each bin holds about 5000 values; uniform data fit the uniform spreading well.
        assert!(
            largest_difference < 250,
            "largest difference {largest_difference}"
        );
        assert!(from_sketch.underflow().abs_diff(direct.underflow()) < 250);
        assert!(from_sketch.overflow().abs_diff(direct.overflow()) < 250);
    }

    #[test]
    fn tiny_and_wide_buckets_keep_their_counts() {
        // A bucket [0, 5e-324] has no width in halves; a bucket spanning all of f64 has no
        // finite width: both must keep their counts.
        let mut sketch = QuantileSketch::new(SketchConfig::new(2).expect("valid"));
        for value in [0.0, 5e-324, 5e-324, 1e-300, -f64::MAX, f64::MAX] {
            sketch.add(value).expect("finite");
        }
        let histogram = Histogram::from_sketch(&sketch, -1.0, 1.0, 4).expect("valid");
        assert_eq!(histogram.total(), 6);
        let mut tiny = QuantileSketch::new(SketchConfig::new(2).expect("valid"));
        for value in [0.0, 5e-324, 1e-323] {
            tiny.add(value).expect("finite");
        }
        let histogram = Histogram::from_sketch(&tiny, -1.0, 1.0, 4).expect("valid");
        assert_eq!(histogram.total(), 3);
        assert_eq!(histogram.counts()[2], 3);
    }

    #[test]
    fn serialized_form_is_validated() {
        let histogram = Histogram::new(0.0, 1.0, 3).expect("valid");
        let back = Histogram::try_from(HistogramRepr::from(histogram.clone())).expect("valid");
        assert_eq!(back, histogram);
        let mut broken = HistogramRepr::from(histogram);
        broken.counts.clear();
        assert!(Histogram::try_from(broken).is_err());
    }
}
