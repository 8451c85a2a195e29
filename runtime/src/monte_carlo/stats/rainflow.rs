//! Rainflow cycle counting (ASTM E1049-85 (2017), §5.4.4) of load histories, streamed one
//! value at a time, and the loading-block matrix ([`RainflowMatrix`]) the cycles go into.
//!
//! Why streaming: a sample's load history can be long, and the count must not need it in
//! memory. [`ReversalFilter`] turns the history into its turning points (peaks and valleys);
//! [`RainflowCounter`] keeps only the stack of points not yet counted (the residue, short in
//! practice) and emits each full cycle when it closes; [`RainflowCounter::finish`] counts what
//! is left as half cycles.
//!
//! The procedure, as in the standard (X: the range under consideration, the last two points;
//! Y: the range before it; S: the starting point, at first the first point of the history):
//!
//! 1. Read the next peak or valley; at the end of the data go to 6.
//! 2. With fewer than three points, go to 1. Form X and Y from the three most recent points
//!    not discarded.
//! 3. If X < Y, go to 1.
//! 4. If Y contains S, go to 5; else count Y as one cycle, discard both its points, go to 2.
//! 5. Count Y as one half cycle, discard its first point (S), move S to its second point, go
//!    to 2.
//! 6. Count each range not yet counted as one half cycle.
//!
//! Since everything before S is discarded, S is always the oldest point kept, and Y contains S
//! exactly when three points are kept. Cycle counts are integers of half cycles, so totals are
//! exact and independent of how samples are grouped.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::histogram::{bin_edge, bin_index};

/// Upper limit on the number of matrix cells (16 Mi), so that a bad configuration fails with
/// an error instead of exhausting memory.
pub const MAX_CELLS: usize = 1 << 24;

/// What can go wrong in rainflow counting.
#[derive(Clone, Debug, PartialEq)]
pub enum RainflowError {
    /// A NaN or infinite load value.
    NonFiniteLoad(f64),
    /// Matrix bins that are not usable.
    InvalidBins {
        /// Largest range of the matrix.
        range_max: f64,
        /// Number of range bins.
        n_range_bins: usize,
        /// Smallest mean.
        mean_min: f64,
        /// Largest mean.
        mean_max: f64,
        /// Number of mean bins.
        n_mean_bins: usize,
    },
    /// Merging matrices with different bins.
    BinsDiffer {
        /// Description of the receiving matrix's bins.
        ours: String,
        /// Description of the other matrix's bins.
        theirs: String,
    },
    /// A deserialized matrix whose fields contradict each other.
    InvalidState(String),
}

impl fmt::Display for RainflowError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RainflowError::NonFiniteLoad(value) => {
                write!(formatter, "load history holds a non-finite value {value}")
            }
            RainflowError::InvalidBins {
                range_max,
                n_range_bins,
                mean_min,
                mean_max,
                n_mean_bins,
            } => write!(
                formatter,
                "invalid rainflow matrix: {n_range_bins} range bins over [0, {range_max}] and \
                 {n_mean_bins} mean bins over [{mean_min}, {mean_max}] (need finite bounds, \
                 range_max > 0, mean_min < mean_max, at least one bin each and at most \
                 {MAX_CELLS} cells)"
            ),
            RainflowError::BinsDiffer { ours, theirs } => write!(
                formatter,
                "cannot merge rainflow matrices with bins {ours} and {theirs}"
            ),
            RainflowError::InvalidState(reason) => {
                write!(formatter, "invalid rainflow matrix: {reason}")
            }
        }
    }
}

impl std::error::Error for RainflowError {}

/// A counted cycle: range `|b - a|` and mean `(a + b)/2` of the two turning points, and
/// whether it is a full cycle (2 half cycles) or a half cycle (1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    /// Range (peak to valley), ≥ 0.
    pub range: f64,
    /// Mean of peak and valley.
    pub mean: f64,
    /// 2 for a full cycle, 1 for a half cycle (a count in half cycles, as the matrix keeps
    /// them).
    pub half_cycles: u64,
}

impl Cycle {
    /// The cycle between turning points `a` and `b`.
    fn between(a: f64, b: f64, half_cycles: u64) -> Cycle {
        let sum = a + b;
        let mean = if sum.is_finite() {
            sum * 0.5
        } else {
            a * 0.5 + b * 0.5
        };
        Cycle {
            range: (b - a).abs(),
            mean,
            half_cycles,
        }
    }

    /// The count as the standard states it: 1.0 or 0.5.
    pub fn count(&self) -> f64 {
        self.half_cycles as f64 * 0.5
    }
}

/// Streams a load history into its turning points: the first value, every value where the
/// direction changes, and the last value. Repeated equal values (plateaus) and values that
/// continue the current direction are dropped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReversalFilter {
    state: FilterState,
}

#[derive(Clone, Debug, Default, PartialEq)]
enum FilterState {
    /// Nothing seen yet.
    #[default]
    Empty,
    /// Only values equal to the first (already emitted) one seen.
    Started { first: f64 },
    /// `candidate` is the extreme of the current run, rising or falling.
    Moving { candidate: f64, rising: bool },
}

impl ReversalFilter {
    /// A filter at the start of a history.
    pub fn new() -> Self {
        ReversalFilter::default()
    }

    /// Takes the next load value; returns the turning point it confirms, if any (the first
    /// value is returned at once). An error, and no change, for a non-finite value.
    pub fn push(&mut self, value: f64) -> Result<Option<f64>, RainflowError> {
        if !value.is_finite() {
            return Err(RainflowError::NonFiniteLoad(value));
        }
        let (next, emitted) = match self.state {
            FilterState::Empty => (FilterState::Started { first: value }, Some(value)),
            FilterState::Started { first } if value == first => {
                (FilterState::Started { first }, None)
            }
            FilterState::Started { first } => (
                FilterState::Moving {
                    candidate: value,
                    rising: value > first,
                },
                None,
            ),
            FilterState::Moving { candidate, rising } => {
                if value == candidate || (value > candidate) == rising {
                    // A plateau or a continuation: the run's extreme moves on (or stays).
                    let candidate = if value == candidate { candidate } else { value };
                    (FilterState::Moving { candidate, rising }, None)
                } else {
                    (
                        FilterState::Moving {
                            candidate: value,
                            rising: !rising,
                        },
                        Some(candidate),
                    )
                }
            }
        };
        self.state = next;
        Ok(emitted)
    }

    /// Ends the history: returns its last turning point (the last value) unless it was already
    /// emitted, and resets the filter for a new history.
    pub fn finish(&mut self) -> Option<f64> {
        match std::mem::take(&mut self.state) {
            FilterState::Moving { candidate, .. } => Some(candidate),
            FilterState::Empty | FilterState::Started { .. } => None,
        }
    }
}

/// The three-point rainflow count of ASTM E1049-85 §5.4.4 (see the module documentation),
/// one turning point at a time. Input that is not strictly alternating is tolerated: a value
/// equal to the last point is dropped and one continuing the last direction replaces the last
/// point, which gives the count of the history's turning points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RainflowCounter {
    /// Points not yet discarded; the first is the starting point S.
    points: Vec<f64>,
}

impl RainflowCounter {
    /// A counter at the start of a history.
    pub fn new() -> Self {
        RainflowCounter::default()
    }

    /// Takes the next turning point; `emit` receives the cycles it closes (full cycles, and
    /// half cycles where Y contains the starting point). An error, and no change, for a
    /// non-finite value.
    pub fn push(
        &mut self,
        reversal: f64,
        mut emit: impl FnMut(Cycle),
    ) -> Result<(), RainflowError> {
        if !reversal.is_finite() {
            return Err(RainflowError::NonFiniteLoad(reversal));
        }
        if let [.., previous, last] = self.points[..] {
            if reversal == last {
                return Ok(());
            }
            if (last > previous) == (reversal > last) {
                self.points.pop();
            }
        } else if self.points.last() == Some(&reversal) {
            return Ok(());
        }
        self.points.push(reversal);
        while let [.., oldest, middle, newest] = self.points[..] {
            let range_x = (newest - middle).abs();
            let range_y = (middle - oldest).abs();
            if range_x < range_y {
                break;
            }
            let length = self.points.len();
            if length == 3 {
                emit(Cycle::between(oldest, middle, 1));
                self.points.remove(0);
            } else {
                emit(Cycle::between(oldest, middle, 2));
                self.points.drain(length - 3..length - 1);
            }
        }
        Ok(())
    }

    /// Ends the history: `emit` receives each remaining range as a half cycle (oldest first);
    /// the counter is reset for a new history.
    pub fn finish(&mut self, mut emit: impl FnMut(Cycle)) {
        for pair in self.points.windows(2) {
            emit(Cycle::between(pair[0], pair[1], 1));
        }
        self.points.clear();
    }

    /// The points not yet counted (the residue so far), oldest first.
    pub fn residue(&self) -> &[f64] {
        &self.points
    }
}

/// Counts a whole load history: [`ReversalFilter`] into [`RainflowCounter`], in the order the
/// standard counts them.
pub fn count_cycles(history: &[f64]) -> Result<Vec<Cycle>, RainflowError> {
    let mut filter = ReversalFilter::new();
    let mut counter = RainflowCounter::new();
    let mut cycles = Vec::new();
    for value in history {
        if let Some(reversal) = filter.push(*value)? {
            counter.push(reversal, |cycle| cycles.push(cycle))?;
        }
    }
    if let Some(reversal) = filter.finish() {
        counter.push(reversal, |cycle| cycles.push(cycle))?;
    }
    counter.finish(|cycle| cycles.push(cycle));
    Ok(cycles)
}

/// Loading blocks: half-cycle counts on a fixed grid of range bins over `[0, range_max]` and
/// mean bins over `[mean_min, mean_max]` (equal widths; a value on the upper bound goes to the
/// last bin). Cycles with a range above `range_max` are counted apart (whatever their mean),
/// then cycles with a mean outside the mean bounds. All counts are integer half cycles, so
/// matrices of shards merge exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RainflowMatrixRepr", into = "RainflowMatrixRepr")]
pub struct RainflowMatrix {
    range_max: f64,
    n_range_bins: usize,
    mean_min: f64,
    mean_max: f64,
    n_mean_bins: usize,
    /// Row-major: `range_bin * n_mean_bins + mean_bin`.
    half_cycles: Vec<u64>,
    range_overflow_half_cycles: u64,
    mean_outside_half_cycles: u64,
}

impl RainflowMatrix {
    /// An empty matrix.
    pub fn new(
        range_max: f64,
        n_range_bins: usize,
        mean_min: f64,
        mean_max: f64,
        n_mean_bins: usize,
    ) -> Result<Self, RainflowError> {
        let n_cells = n_range_bins.checked_mul(n_mean_bins);
        let valid = range_max.is_finite()
            && range_max > 0.0
            && mean_min.is_finite()
            && mean_max.is_finite()
            && mean_min < mean_max
            && n_range_bins > 0
            && n_mean_bins > 0
            && n_cells.is_some_and(|cells| cells <= MAX_CELLS);
        let Some(n_cells) = n_cells.filter(|_| valid) else {
            return Err(RainflowError::InvalidBins {
                range_max,
                n_range_bins,
                mean_min,
                mean_max,
                n_mean_bins,
            });
        };
        Ok(RainflowMatrix {
            range_max,
            n_range_bins,
            mean_min,
            mean_max,
            n_mean_bins,
            half_cycles: vec![0; n_cells],
            range_overflow_half_cycles: 0,
            mean_outside_half_cycles: 0,
        })
    }

    /// Counts one cycle. A NaN range counts as range overflow, a NaN mean as mean outside.
    pub fn add(&mut self, cycle: &Cycle) {
        let half_cycles = cycle.half_cycles;
        let slot = if cycle.range.is_nan() || cycle.range > self.range_max {
            &mut self.range_overflow_half_cycles
        } else if cycle.mean.is_nan() || cycle.mean < self.mean_min || cycle.mean > self.mean_max {
            &mut self.mean_outside_half_cycles
        } else {
            let range_bin = bin_index(cycle.range.max(0.0), 0.0, self.range_max, self.n_range_bins);
            let mean_bin = bin_index(cycle.mean, self.mean_min, self.mean_max, self.n_mean_bins);
            &mut self.half_cycles[range_bin * self.n_mean_bins + mean_bin]
        };
        *slot = slot.saturating_add(half_cycles);
    }

    /// Adds the counts of `other`. An error, and no change, unless the bins are equal (bounds
    /// bit for bit).
    pub fn merge(&mut self, other: &RainflowMatrix) -> Result<(), RainflowError> {
        let same = self.range_max.to_bits() == other.range_max.to_bits()
            && self.n_range_bins == other.n_range_bins
            && self.mean_min.to_bits() == other.mean_min.to_bits()
            && self.mean_max.to_bits() == other.mean_max.to_bits()
            && self.n_mean_bins == other.n_mean_bins;
        if !same {
            return Err(RainflowError::BinsDiffer {
                ours: self.describe_bins(),
                theirs: other.describe_bins(),
            });
        }
        for (count, other_count) in self.half_cycles.iter_mut().zip(&other.half_cycles) {
            *count = count.saturating_add(*other_count);
        }
        self.range_overflow_half_cycles = self
            .range_overflow_half_cycles
            .saturating_add(other.range_overflow_half_cycles);
        self.mean_outside_half_cycles = self
            .mean_outside_half_cycles
            .saturating_add(other.mean_outside_half_cycles);
        Ok(())
    }

    /// Half cycles in cell (`range_bin`, `mean_bin`); `None` outside the grid.
    pub fn half_cycles(&self, range_bin: usize, mean_bin: usize) -> Option<u64> {
        if range_bin >= self.n_range_bins || mean_bin >= self.n_mean_bins {
            return None;
        }
        self.half_cycles
            .get(range_bin * self.n_mean_bins + mean_bin)
            .copied()
    }

    /// Cycles (half cycles / 2) in cell (`range_bin`, `mean_bin`); `None` outside the grid.
    pub fn cycles(&self, range_bin: usize, mean_bin: usize) -> Option<f64> {
        self.half_cycles(range_bin, mean_bin)
            .map(|half_cycles| half_cycles as f64 * 0.5)
    }

    /// All cells, row-major (`range_bin * n_mean_bins + mean_bin`).
    pub fn cells(&self) -> &[u64] {
        &self.half_cycles
    }

    /// Half cycles with a range above `range_max`.
    pub fn range_overflow_half_cycles(&self) -> u64 {
        self.range_overflow_half_cycles
    }

    /// Half cycles within the range bins but with a mean outside `[mean_min, mean_max]`.
    pub fn mean_outside_half_cycles(&self) -> u64 {
        self.mean_outside_half_cycles
    }

    /// Half cycles outside the grid: range overflow plus mean outside.
    pub fn outside_half_cycles(&self) -> u64 {
        self.range_overflow_half_cycles
            .saturating_add(self.mean_outside_half_cycles)
    }

    /// All half cycles counted, in cells or apart.
    pub fn total_half_cycles(&self) -> u64 {
        self.half_cycles.iter().fold(
            self.range_overflow_half_cycles
                .saturating_add(self.mean_outside_half_cycles),
            |total, count| total.saturating_add(*count),
        )
    }

    /// Number of range bins.
    pub fn n_range_bins(&self) -> usize {
        self.n_range_bins
    }

    /// Number of mean bins.
    pub fn n_mean_bins(&self) -> usize {
        self.n_mean_bins
    }

    /// `(lower, upper)` range of range bin `index` (`None` past the last bin).
    pub fn range_bin_edges(&self, index: usize) -> Option<(f64, f64)> {
        bin_edges(index, 0.0, self.range_max, self.n_range_bins)
    }

    /// `(lower, upper)` mean of mean bin `index` (`None` past the last bin).
    pub fn mean_bin_edges(&self, index: usize) -> Option<(f64, f64)> {
        bin_edges(index, self.mean_min, self.mean_max, self.n_mean_bins)
    }

    fn describe_bins(&self) -> String {
        format!(
            "{} ranges over [0, {}] × {} means over [{}, {}]",
            self.n_range_bins, self.range_max, self.n_mean_bins, self.mean_min, self.mean_max
        )
    }
}

fn bin_edges(index: usize, lo: f64, hi: f64, n_bins: usize) -> Option<(f64, f64)> {
    if index >= n_bins {
        return None;
    }
    Some((
        bin_edge(index, lo, hi, n_bins),
        bin_edge(index + 1, lo, hi, n_bins),
    ))
}

/// The serialized form, bounds as exact strings.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RainflowMatrixRepr {
    #[serde(with = "super::exact_f64")]
    range_max: f64,
    n_range_bins: usize,
    #[serde(with = "super::exact_f64")]
    mean_min: f64,
    #[serde(with = "super::exact_f64")]
    mean_max: f64,
    n_mean_bins: usize,
    half_cycles: Vec<u64>,
    range_overflow_half_cycles: u64,
    mean_outside_half_cycles: u64,
}

impl From<RainflowMatrix> for RainflowMatrixRepr {
    fn from(matrix: RainflowMatrix) -> Self {
        RainflowMatrixRepr {
            range_max: matrix.range_max,
            n_range_bins: matrix.n_range_bins,
            mean_min: matrix.mean_min,
            mean_max: matrix.mean_max,
            n_mean_bins: matrix.n_mean_bins,
            half_cycles: matrix.half_cycles,
            range_overflow_half_cycles: matrix.range_overflow_half_cycles,
            mean_outside_half_cycles: matrix.mean_outside_half_cycles,
        }
    }
}

impl TryFrom<RainflowMatrixRepr> for RainflowMatrix {
    type Error = RainflowError;

    fn try_from(repr: RainflowMatrixRepr) -> Result<Self, Self::Error> {
        let mut matrix = RainflowMatrix::new(
            repr.range_max,
            repr.n_range_bins,
            repr.mean_min,
            repr.mean_max,
            repr.n_mean_bins,
        )?;
        if repr.half_cycles.len() != matrix.half_cycles.len() {
            return Err(RainflowError::InvalidState(format!(
                "{} cells for {} × {} bins",
                repr.half_cycles.len(),
                repr.n_range_bins,
                repr.n_mean_bins
            )));
        }
        matrix.half_cycles = repr.half_cycles;
        matrix.range_overflow_half_cycles = repr.range_overflow_half_cycles;
        matrix.mean_outside_half_cycles = repr.mean_outside_half_cycles;
        Ok(matrix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monte_carlo::stats::test_numbers::below;

    /// (range, total count) pairs, ranges ascending.
    fn histogram_of(cycles: &[Cycle]) -> Vec<(f64, f64)> {
        let mut totals: Vec<(f64, f64)> = Vec::new();
        let mut sorted = cycles.to_vec();
        sorted.sort_by(|a, b| a.range.total_cmp(&b.range));
        for cycle in sorted {
            match totals.last_mut() {
                Some((range, count)) if *range == cycle.range => *count += cycle.count(),
                _ => totals.push((cycle.range, cycle.count())),
            }
        }
        totals
    }

    /// Batch reference, written from the standard's text with an explicit starting-point index
    /// and a separately computed list of turning points (independent of the streaming code).
    fn reference_count(history: &[f64]) -> Vec<Cycle> {
        let mut deduplicated: Vec<f64> = Vec::new();
        for value in history {
            if deduplicated.last() != Some(value) {
                deduplicated.push(*value);
            }
        }
        let mut reversals: Vec<f64> = Vec::new();
        for (index, value) in deduplicated.iter().enumerate() {
            let is_end = index == 0 || index + 1 == deduplicated.len();
            let is_turn = !is_end && {
                let before = deduplicated[index - 1];
                let after = deduplicated[index + 1];
                (value - before) * (after - value) < 0.0
            };
            if is_end || is_turn {
                reversals.push(*value);
            }
        }
        let mut cycles = Vec::new();
        let mut kept: Vec<f64> = Vec::new();
        let mut start = 0; // index in `kept` of the starting point S
        for point in reversals {
            kept.push(point);
            loop {
                let n = kept.len();
                if n < 3 {
                    break;
                }
                let x = (kept[n - 1] - kept[n - 2]).abs();
                let y = (kept[n - 2] - kept[n - 3]).abs();
                if x < y {
                    break;
                }
                let y_contains_start = n - 3 == start || n - 2 == start;
                if y_contains_start {
                    cycles.push(Cycle::between(kept[n - 3], kept[n - 2], 1));
                    kept.remove(n - 3);
                    start = n - 3;
                } else {
                    cycles.push(Cycle::between(kept[n - 3], kept[n - 2], 2));
                    kept.drain(n - 3..n - 1);
                }
            }
        }
        for pair in kept.windows(2) {
            cycles.push(Cycle::between(pair[0], pair[1], 1));
        }
        cycles
    }

    #[test]
    fn astm_example_gives_the_published_counts() {
        // ASTM E1049-85, Fig. 6 / Table 4: A..I = -2, 1, -3, 5, -1, 3, -4, 4, -2. By hand:
        // A-B (3) half, B-C (4) half, E-F (4) full, C-D (8) half; residue D-G (9), G-H (8),
        // H-I (6) halves.
        let history = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let cycles = count_cycles(&history).expect("finite");
        assert_eq!(
            histogram_of(&cycles),
            vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
        );
        let expected = [
            Cycle::between(-2.0, 1.0, 1),
            Cycle::between(1.0, -3.0, 1),
            Cycle::between(-1.0, 3.0, 2),
            Cycle::between(-3.0, 5.0, 1),
            Cycle::between(5.0, -4.0, 1),
            Cycle::between(-4.0, 4.0, 1),
            Cycle::between(4.0, -2.0, 1),
        ];
        assert_eq!(cycles, expected);
        assert_eq!(cycles[2].mean, 1.0);
        assert_eq!(reference_count(&history), expected);
    }

    #[test]
    fn dense_cosine_gives_one_cycle_per_period() {
        // A cos(2π t) starting at a peak, 10 periods, 1000 samples per period: 20 half cycles
        // of range 2A (within the sampling of the peaks) and nothing else.
        let amplitude = 3.0;
        let history: Vec<f64> = (0..=10_000)
            .map(|index| amplitude * (2.0 * std::f64::consts::PI * f64::from(index) / 1000.0).cos())
            .collect();
        let cycles = count_cycles(&history).expect("finite");
        let total: f64 = cycles.iter().map(Cycle::count).sum();
        assert_eq!(total, 10.0);
        for cycle in &cycles {
            assert!((cycle.range - 2.0 * amplitude).abs() < 1e-12, "{cycle:?}");
            assert!(cycle.mean.abs() < 1e-12, "{cycle:?}");
        }
    }

    #[test]
    fn reversal_filter_removes_plateaus_and_non_reversals() {
        let history = [1.0, 1.0, 2.0, 3.0, 3.0, 3.0, 0.0, -1.0, -1.0, 2.0, 2.0];
        let mut filter = ReversalFilter::new();
        let mut reversals: Vec<f64> = history
            .iter()
            .filter_map(|value| filter.push(*value).expect("finite"))
            .collect();
        reversals.extend(filter.finish());
        assert_eq!(reversals, vec![1.0, 3.0, -1.0, 2.0]);
        // A constant history has one turning point, a monotone one two.
        let mut filter = ReversalFilter::new();
        assert_eq!(filter.push(5.0), Ok(Some(5.0)));
        assert_eq!(filter.push(5.0), Ok(None));
        assert_eq!(filter.finish(), None);
        assert_eq!(count_cycles(&[5.0, 5.0]).expect("finite"), vec![]);
        assert_eq!(
            count_cycles(&[0.0, 1.0, 2.0]).expect("finite"),
            vec![Cycle::between(0.0, 2.0, 1)]
        );
        assert_eq!(
            filter.push(f64::NAN).map_err(|error| error.to_string()),
            Err("load history holds a non-finite value NaN".to_string())
        );
    }

    #[test]
    fn streaming_in_chunks_equals_the_batch_reference() {
        let mut state = 41;
        for round in 0..200 {
            let length = below(&mut state, 400);
            // Small integer levels, so that plateaus and equal ranges (X = Y) are frequent.
            let history: Vec<f64> = (0..length)
                .map(|_| below(&mut state, 9) as f64 - 4.0)
                .collect();
            let expected = reference_count(&history);
            assert_eq!(
                count_cycles(&history).expect("finite"),
                expected,
                "round {round}"
            );
            // Chunked: the filter and counter persist across arbitrary chunk boundaries.
            let mut filter = ReversalFilter::new();
            let mut counter = RainflowCounter::new();
            let mut cycles = Vec::new();
            let mut start = 0;
            while start < history.len() {
                let end = (start + 1 + below(&mut state, 30)).min(history.len());
                for value in &history[start..end] {
                    if let Some(reversal) = filter.push(*value).expect("finite") {
                        counter
                            .push(reversal, |cycle| cycles.push(cycle))
                            .expect("finite");
                    }
                }
                start = end;
            }
            if let Some(reversal) = filter.finish() {
                counter
                    .push(reversal, |cycle| cycles.push(cycle))
                    .expect("finite");
            }
            counter.finish(|cycle| cycles.push(cycle));
            assert_eq!(cycles, expected, "round {round}");
            // The counter fed the raw history (no filter) counts the same.
            let mut raw_counter = RainflowCounter::new();
            let mut raw_cycles = Vec::new();
            for value in &history {
                raw_counter
                    .push(*value, |cycle| raw_cycles.push(cycle))
                    .expect("finite");
            }
            raw_counter.finish(|cycle| raw_cycles.push(cycle));
            assert_eq!(raw_cycles, expected, "round {round}");
            // Total half cycles = turning points - 1, whatever the history.
            let half_cycles: u64 = expected.iter().map(|cycle| cycle.half_cycles).sum();
            let mut filter = ReversalFilter::new();
            let mut n_reversals = history
                .iter()
                .filter(|value| filter.push(**value).expect("finite").is_some())
                .count() as u64;
            n_reversals += u64::from(filter.finish().is_some());
            assert_eq!(half_cycles, n_reversals.saturating_sub(1), "round {round}");
        }
    }

    #[test]
    fn matrix_bins_counts_and_merges() {
        let mut matrix = RainflowMatrix::new(10.0, 5, -4.0, 4.0, 4).expect("valid");
        let cycles =
            count_cycles(&[-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]).expect("finite");
        for cycle in &cycles {
            matrix.add(cycle);
        }
        // Range 3 mean -0.5 -> (1, 1); 4 / -1 -> (2, 1); 4 / 1 full -> (2, 2); 8 / 1 -> (4, 2);
        // 9 / 0.5 -> (4, 2); 8 / 0 -> (4, 2); 6 / 1 -> (3, 2).
        assert_eq!(matrix.half_cycles(1, 1), Some(1));
        assert_eq!(matrix.half_cycles(2, 1), Some(1));
        assert_eq!(matrix.half_cycles(2, 2), Some(2));
        assert_eq!(matrix.half_cycles(4, 2), Some(3));
        assert_eq!(matrix.half_cycles(3, 2), Some(1));
        assert_eq!(matrix.total_half_cycles(), 8);
        assert_eq!(matrix.cycles(4, 2), Some(1.5));
        assert_eq!(matrix.half_cycles(5, 0), None);
        matrix.add(&Cycle::between(0.0, 11.0, 2));
        matrix.add(&Cycle::between(5.0, 6.0, 1));
        matrix.add(&Cycle {
            range: f64::NAN,
            mean: 0.0,
            half_cycles: 1,
        });
        assert_eq!(matrix.range_overflow_half_cycles(), 3);
        assert_eq!(matrix.mean_outside_half_cycles(), 1);
        assert_eq!(matrix.range_bin_edges(4), Some((8.0, 10.0)));
        assert_eq!(matrix.mean_bin_edges(0), Some((-4.0, -2.0)));
        let copy = matrix.clone();
        matrix.merge(&copy).expect("same bins");
        assert_eq!(matrix.total_half_cycles(), 2 * copy.total_half_cycles());
        let other = RainflowMatrix::new(10.0, 5, -4.0, 4.5, 4).expect("valid");
        let error = matrix.merge(&other).expect_err("bins differ");
        assert_eq!(
            error.to_string(),
            "cannot merge rainflow matrices with bins 5 ranges over [0, 10] × 4 means over \
             [-4, 4] and 5 ranges over [0, 10] × 4 means over [-4, 4.5]"
        );
        assert_eq!(matrix.outside_half_cycles(), 8);
        let mut unbounded_means =
            RainflowMatrix::new(10.0, 2, -f64::MAX, f64::MAX, 1).expect("valid");
        unbounded_means.add(&Cycle::between(1e300, 1e300 + 1.0, 2));
        unbounded_means.add(&Cycle::between(-7.0, -1.0, 1));
        assert_eq!(unbounded_means.half_cycles(0, 0), Some(2));
        assert_eq!(unbounded_means.half_cycles(1, 0), Some(1));
        assert!(RainflowMatrix::new(0.0, 5, -1.0, 1.0, 4).is_err());
        assert!(RainflowMatrix::new(1.0, 5, 1.0, 1.0, 4).is_err());
        assert!(RainflowMatrix::new(1.0, 1 << 20, -1.0, 1.0, 1 << 20).is_err());
        let back = RainflowMatrix::try_from(RainflowMatrixRepr::from(matrix.clone()));
        assert_eq!(back, Ok(matrix));
    }
}
