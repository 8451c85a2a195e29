//! The spread of many trajectories of one column: median and 5 %–95 % band on a common time
//! grid.
//!
//! Trajectories of a Monte-Carlo run are sampled at their own times and may end at different
//! times (an event stops one earlier), so each is linearly interpolated onto one grid; at a
//! grid time past a trajectory's last sample (or before its first) that trajectory does not
//! count, and neither does a NaN value. Quantiles are Hyndman & Fan's type 7 (linear between
//! order statistics, numpy's and R's default): with the n values sorted, p falls at position
//! h = (n − 1)·p, between the values at floor(h) and floor(h) + 1.

/// Median and band per grid time.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// The common grid.
    pub times: Vec<f64>,
    /// Median across the trajectories covering each time; NaN where none does.
    pub median: Vec<f64>,
    /// Lower quantile (5 %).
    pub low: Vec<f64>,
    /// Upper quantile (95 %).
    pub high: Vec<f64>,
    /// How many trajectories counted at each time.
    pub counts: Vec<usize>,
}

/// Probability of the band's lower edge.
pub const BAND_LOW: f64 = 0.05;
/// Probability of the band's upper edge.
pub const BAND_HIGH: f64 = 0.95;

/// The value at time `t` of the samples `values` taken at `times` (non-decreasing), linear
/// between neighbours; `None` outside `[times[0], times[last]]`. At a time that appears twice
/// (an event instant, before and after), the later sample holds from that time on.
pub fn interpolate(times: &[f64], values: &[f64], t: f64) -> Option<f64> {
    let (&first, &last) = (times.first()?, times.last()?);
    if !(first..=last).contains(&t) {
        return None;
    }
    // The first sample later than t; the one before it is the last at or before t.
    let after = times.partition_point(|&sample_time| sample_time <= t);
    let before = after - 1;
    if after == times.len() {
        return values.get(before).copied();
    }
    let (t0, t1) = (times[before], times[after]);
    let (v0, v1) = (*values.get(before)?, *values.get(after)?);
    // t0 <= t < t1, so the division is safe.
    let fraction = (t - t0) / (t1 - t0);
    Some(v0 + fraction * (v1 - v0))
}

/// `n_points` evenly spaced times from the earliest start to the latest end of `spans`
/// (`(first time, last time)` of each trajectory); a single time when they all coincide.
pub fn common_grid(spans: &[(f64, f64)], n_points: usize) -> Vec<f64> {
    let start = spans
        .iter()
        .map(|span| span.0)
        .fold(f64::INFINITY, f64::min);
    let end = spans
        .iter()
        .map(|span| span.1)
        .fold(f64::NEG_INFINITY, f64::max);
    if !(start.is_finite() && end.is_finite()) {
        return Vec::new();
    }
    if end <= start || n_points < 2 {
        return vec![start];
    }
    let step = (end - start) / (n_points - 1) as f64;
    (0..n_points)
        .map(|index| {
            if index == n_points - 1 {
                end
            } else {
                start + index as f64 * step
            }
        })
        .collect()
}

/// The type-7 quantile of `sorted` (ascending, no NaN) at probability `p`; NaN when empty.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let position = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let below = position.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    let fraction = position - below as f64;
    sorted[below] + fraction * (sorted[above] - sorted[below])
}

/// Median and 5 %–95 % band of `trajectories` (each `(times, values)`) on `grid`.
pub fn band(trajectories: &[(&[f64], &[f64])], grid: &[f64]) -> Band {
    let mut result = Band {
        times: grid.to_vec(),
        median: Vec::with_capacity(grid.len()),
        low: Vec::with_capacity(grid.len()),
        high: Vec::with_capacity(grid.len()),
        counts: Vec::with_capacity(grid.len()),
    };
    let mut at_time = Vec::with_capacity(trajectories.len());
    for &t in grid {
        at_time.clear();
        at_time.extend(
            trajectories
                .iter()
                .filter_map(|(times, values)| interpolate(times, values, t))
                .filter(|value| !value.is_nan()),
        );
        at_time.sort_by(f64::total_cmp);
        result.median.push(quantile_sorted(&at_time, 0.5));
        result.low.push(quantile_sorted(&at_time, BAND_LOW));
        result.high.push(quantile_sorted(&at_time, BAND_HIGH));
        result.counts.push(at_time.len());
    }
    result
}

/// A grid time at which fewer trajectories count than at the one before: some ended (or
/// became NaN) in between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CountDrop {
    /// The first grid time with the lower count.
    pub time: f64,
    pub before: usize,
    pub after: usize,
}

/// Every drop of `spread`'s counts, in time order.
pub fn count_drops(spread: &Band) -> Vec<CountDrop> {
    spread
        .counts
        .windows(2)
        .zip(&spread.times[1..])
        .filter(|(pair, _)| pair[1] < pair[0])
        .map(|(pair, &time)| CountDrop {
            time,
            before: pair[0],
            after: pair[1],
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn interpolation_is_linear_and_stops_at_the_ends() {
        let times = [0.0, 1.0, 3.0];
        let values = [0.0, 10.0, 30.0];
        assert_eq!(interpolate(&times, &values, 0.0), Some(0.0));
        assert!(close(
            interpolate(&times, &values, 0.25).expect("inside"),
            2.5
        ));
        assert!(close(
            interpolate(&times, &values, 2.0).expect("inside"),
            20.0
        ));
        assert_eq!(interpolate(&times, &values, 3.0), Some(30.0));
        assert_eq!(interpolate(&times, &values, 3.0001), None);
        assert_eq!(interpolate(&times, &values, -0.1), None);
        assert_eq!(interpolate(&[], &[], 0.0), None);
    }

    /// An event instant: two rows at t = 1, before (1) and after (5) the jump.
    #[test]
    fn a_repeated_time_takes_the_value_after_the_event() {
        let times = [0.0, 1.0, 1.0, 2.0];
        let values = [0.0, 1.0, 5.0, 6.0];
        assert!(close(
            interpolate(&times, &values, 0.5).expect("before"),
            0.5
        ));
        assert_eq!(interpolate(&times, &values, 1.0), Some(5.0));
        assert!(close(
            interpolate(&times, &values, 1.5).expect("after"),
            5.5
        ));
    }

    #[test]
    fn the_grid_spans_all_trajectories() {
        let grid = common_grid(&[(0.0, 1.0), (0.0, 2.0)], 5);
        assert_eq!(grid, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(common_grid(&[(1.0, 1.0)], 5), vec![1.0]);
        assert!(common_grid(&[], 5).is_empty());
    }

    #[test]
    fn type_seven_quantiles_match_hand_values() {
        let sorted = [1.0, 2.0, 3.0, 4.0];
        // h = 3 p: p = 0.5 → 1.5 → 2.5; p = 0.05 → 0.15 → 1.15; p = 0.95 → 2.85 → 3.85.
        assert!(close(quantile_sorted(&sorted, 0.5), 2.5));
        assert!(close(quantile_sorted(&sorted, 0.05), 1.15));
        assert!(close(quantile_sorted(&sorted, 0.95), 3.85));
        assert_eq!(quantile_sorted(&sorted, 1.0), 4.0);
        assert_eq!(quantile_sorted(&[7.0], 0.05), 7.0);
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }

    /// Three straight lines y = a·t, a = 1, 2, 3, sampled at their own times; the middle one
    /// runs to t = 2, the others stop at t = 1. By hand (type 7 over n = 3: h = 2p):
    /// at t = 0.5 the values are 0.5, 1, 1.5 → median 1, 5 % at h = 0.1 → 0.55,
    /// 95 % at h = 1.9 → 1.45; at t = 1.5 only y = 2t counts → all three are 3.
    #[test]
    fn the_band_of_three_lines_matches_the_hand_computation() {
        let times_a = [0.0, 1.0];
        let values_a = [0.0, 1.0];
        let times_b = [0.0, 0.4, 2.0];
        let values_b = [0.0, 0.8, 4.0];
        let times_c = [0.0, 0.3, 0.7, 1.0];
        let values_c = [0.0, 0.9, 2.1, 3.0];
        let trajectories: [(&[f64], &[f64]); 3] = [
            (&times_a, &values_a),
            (&times_b, &values_b),
            (&times_c, &values_c),
        ];
        let grid = common_grid(&[(0.0, 1.0), (0.0, 2.0), (0.0, 1.0)], 5);
        let result = band(&trajectories, &grid);
        assert_eq!(result.times, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        assert_eq!(result.counts, vec![3, 3, 3, 1, 1]);
        assert_eq!(
            count_drops(&result),
            vec![CountDrop {
                time: 1.5,
                before: 3,
                after: 1
            }]
        );
        assert!(close(result.median[1], 1.0));
        assert!(close(result.low[1], 0.55));
        assert!(close(result.high[1], 1.45));
        // t = 1: values 1, 2, 3.
        assert!(close(result.median[2], 2.0));
        assert!(close(result.low[2], 1.1));
        assert!(close(result.high[2], 2.9));
        for index in 3..5 {
            let expected = 2.0 * result.times[index];
            assert!(close(result.median[index], expected));
            assert!(close(result.low[index], expected));
            assert!(close(result.high[index], expected));
        }
    }

    #[test]
    fn nan_values_and_gaps_do_not_count() {
        let times = [0.0, 1.0];
        let finite = [1.0, 1.0];
        let not_a_number = [f64::NAN, f64::NAN];
        let late_times = [5.0, 6.0];
        let trajectories: [(&[f64], &[f64]); 3] = [
            (&times, &finite),
            (&times, &not_a_number),
            (&late_times, &finite),
        ];
        let result = band(&trajectories, &[0.5, 3.0]);
        assert_eq!(result.counts, vec![1, 0]);
        assert_eq!(result.median[0], 1.0);
        assert!(result.median[1].is_nan() && result.low[1].is_nan() && result.high[1].is_nan());
    }
}
