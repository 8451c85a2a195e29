//! Exceedance (tail) probabilities of a summary quantity from `summary.json`: P(X > x) with
//! its 95 % Wilson score interval, at every class edge of the quantity's histogram and at
//! the model's own thresholds.
//!
//! At an edge x the count is the values in the classes from x up plus those above the last
//! class: the values at or above x (a class holds its lower edge), which for a continuous
//! quantity is the count above x; at the last edge, exactly the values above it. The
//! declared histogram counts exactly; without one the quantile sketch's histogram is used,
//! whose counts are approximate within the sketch's resolution (the plot says so). The
//! model's thresholds (`exceed(...)`) are counted exactly, strictly above.
//!
//! The interval is the runtime's [`wilson_interval`], the one `summary.json` reports: for a
//! count of 0 it is [0, z²/(n + z²)], an upper bound the plot draws as one.

use anyhow::{Result, bail};
use emtm_runtime::monte_carlo::stats::summary::{Z_95, wilson_interval};

use super::density::point_class;
use super::quantity_plot::single_value;
use super::summary_file::{HistogramReport, QuantityReport};

/// One estimated exceedance probability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExceedancePoint {
    /// The level x, in the quantity's unit.
    pub level: f64,
    /// Values above it.
    pub count: u64,
    /// Values in all.
    pub n: u64,
    /// count / n.
    pub probability: f64,
    /// The 95 % Wilson score interval.
    pub lower: f64,
    pub upper: f64,
}

impl ExceedancePoint {
    pub fn new(level: f64, count: u64, n: u64) -> ExceedancePoint {
        let (lower, upper) = wilson_interval(count, n, Z_95);
        ExceedancePoint {
            level,
            count,
            n,
            probability: count as f64 / n as f64,
            lower,
            upper,
        }
    }
}

/// Which histogram the edge points come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeSource {
    /// The model's classes, counted exactly.
    Declared,
    /// The quantile sketch's 40 classes, approximate.
    Sketch,
}

/// A quantity's exceedance points.
#[derive(Clone, Debug, PartialEq)]
pub struct Exceedance {
    pub source: EdgeSource,
    /// At the class edges, ascending.
    pub edges: Vec<ExceedancePoint>,
    /// At the model's thresholds.
    pub thresholds: Vec<ExceedancePoint>,
}

fn edge_points(histogram: &HistogramReport, name: &str) -> Result<Vec<ExceedancePoint>> {
    let (Some(lo), Some(hi)) = (histogram.lo, histogram.hi) else {
        bail!("the histogram of `{name}` has no finite bounds");
    };
    let n_classes = histogram.counts.len();
    if !(lo.is_finite() && hi.is_finite() && lo < hi) || n_classes == 0 {
        bail!("the histogram of `{name}` runs from {lo} to {hi} in {n_classes} classes");
    }
    let total = [histogram.below, histogram.above]
        .iter()
        .chain(&histogram.counts)
        .try_fold(0_u64, |sum, &count| sum.checked_add(count));
    let Some(n) = total else {
        bail!("the histogram of `{name}` counts more values than fit a 64-bit count");
    };
    let inside = n - histogram.below - histogram.above;
    if n == 0 {
        bail!("`{name}` has no values");
    }
    let width = (hi - lo) / n_classes as f64;
    let mut at_or_above = inside + histogram.above;
    let mut points = Vec::with_capacity(n_classes + 1);
    for (index, &count) in histogram.counts.iter().enumerate() {
        points.push(ExceedancePoint::new(
            lo + index as f64 * width,
            at_or_above,
            n,
        ));
        at_or_above -= count;
    }
    points.push(ExceedancePoint::new(hi, histogram.above, n));
    Ok(points)
}

/// The exceedance points of `quantity`.
pub fn exceedance(quantity: &QuantityReport) -> Result<Exceedance> {
    let (edges, source) = match (&quantity.histogram, &quantity.sketch_histogram) {
        (Some(declared), _) => (edge_points(declared, &quantity.name)?, EdgeSource::Declared),
        (None, Some(sketch)) => (edge_points(sketch, &quantity.name)?, EdgeSource::Sketch),
        (None, None) => match single_value(quantity) {
            // Every value is this one: all lie above the class's lower edge, none above its
            // upper edge.
            Some(value) => {
                let (lo, hi) = point_class(value);
                let n = quantity.n;
                (
                    vec![
                        ExceedancePoint::new(lo, n, n),
                        ExceedancePoint::new(hi, 0, n),
                    ],
                    EdgeSource::Declared,
                )
            }
            None => bail!(
                "`{}` has no histogram to count exceedances from ({} finite values)",
                quantity.name,
                quantity.n
            ),
        },
    };
    let thresholds = if quantity.n == 0 {
        Vec::new()
    } else {
        quantity
            .exceedance
            .iter()
            .filter_map(|reported| {
                let level = reported.threshold.filter(|t| t.is_finite())?;
                Some(ExceedancePoint::new(level, reported.count, quantity.n))
            })
            .collect()
    };
    Ok(Exceedance {
        source,
        edges,
        thresholds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::summary_file::tests::crane;

    const Z: f64 = 1.959_963_984_540_054;

    /// The Wilson interval written out by hand for each (k, n), from
    /// (k + z²/2 ± z √(k(n − k)/n + z²/4)) / (n + z²):
    /// - k = 3, n = 10: z² = 3.841459; centre (3 + 1.920729)/13.841459 = 0.355507;
    ///   half width 1.959964 · √(2.1 + 0.960365)/13.841459 = 0.247715 → [0.107791, 0.603222];
    /// - k = 0, n = 20: [0, z²/(20 + z²)] = [0, 0.161125];
    /// - k = 20, n = 20: [20/(20 + z²), 1] = [0.838875, 1];
    /// - k = 1, n = 1000: centre 2.920729/1003.841459 = 0.0029096; half width
    ///   1.959964 · √(0.999 + 0.960365)/1003.841459 = 0.0027330 → [0.000177, 0.005643].
    #[test]
    fn wilson_intervals_match_hand_computed_values() {
        for (k, n, lower, upper) in [
            (3, 10, 0.107_791, 0.603_222),
            (0, 20, 0.0, 0.161_125),
            (20, 20, 0.838_875, 1.0),
            (1, 1000, 0.000_177, 0.005_643),
        ] {
            let point = ExceedancePoint::new(0.0, k, n);
            assert!(
                (point.lower - lower).abs() < 1e-6 && (point.upper - upper).abs() < 1e-6,
                "k = {k}, n = {n}: [{}, {}]",
                point.lower,
                point.upper
            );
            assert_eq!(point.probability, k as f64 / n as f64);
        }
        // The closed forms at the ends, to rounding.
        let z2 = Z * Z;
        assert!((ExceedancePoint::new(0.0, 0, 20).upper - z2 / (20.0 + z2)).abs() < 1e-15);
    }

    /// The crane's declared classes: 10..16 in 6 classes [50, 400, 450, 60, 30, 5], none
    /// below, 5 above, so n = 1000 and at x = 10, 11, ..., 16 the counts at or above are
    /// 1000, 950, 550, 100, 40, 10 and 5 (above 16).
    #[test]
    fn edge_counts_are_the_classes_from_the_edge_up() {
        let summary = crane();
        let result = exceedance(&summary.summaries[0]).expect("points");
        assert_eq!(result.source, EdgeSource::Declared);
        let counts: Vec<(f64, u64)> = result.edges.iter().map(|p| (p.level, p.count)).collect();
        assert_eq!(
            counts,
            vec![
                (10.0, 1000),
                (11.0, 950),
                (12.0, 550),
                (13.0, 100),
                (14.0, 40),
                (15.0, 10),
                (16.0, 5)
            ]
        );
        assert!(result.edges.iter().all(|p| p.n == 1000));
        assert!((result.edges[4].probability - 0.04).abs() < 1e-15);
        // The model's threshold 14 kN: 30 of n = 1000 above; by the formula above, centre
        // 31.920729/1003.841459 = 0.031799, half width 1.959964 · √(29.1 + 0.960365)
        // /1003.841459 = 0.010705 → [0.021094, 0.042503].
        let threshold = result.thresholds[0];
        assert_eq!(
            (threshold.level, threshold.count, threshold.n),
            (14.0, 30, 1000)
        );
        assert!((threshold.lower - 0.021_094).abs() < 1e-6);
        assert!((threshold.upper - 0.042_503).abs() < 1e-6);
    }

    #[test]
    fn the_sketch_is_the_fallback_and_no_histogram_is_an_error() {
        let summary = crane();
        let factor = exceedance(&summary.factors[0]).expect("points");
        assert_eq!(factor.source, EdgeSource::Sketch);
        // 1.7..2.3 in 4 classes [100, 300, 400, 200]: 1000, 900, 600, 200, 0.
        let counts: Vec<u64> = factor.edges.iter().map(|p| p.count).collect();
        assert_eq!(counts, vec![1000, 900, 600, 200, 0]);
        assert!((factor.edges[1].level - 1.85).abs() < 1e-12);
        assert_eq!(factor.edges[4].lower, 0.0);

        let mut none = summary.summaries[0].clone();
        none.histogram = None;
        none.sketch_histogram = None;
        none.n = 0;
        let message = format!("{:#}", exceedance(&none).expect_err("no histogram"));
        assert!(
            message.contains("`peak_lift` has no histogram"),
            "{message}"
        );
    }

    /// One sample of 3 kN: all of n = 1 at or above the class's lower edge 2.97, none above
    /// its upper edge 3.03 (upper bound z²/(1 + z²) = 0.793451).
    #[test]
    fn a_single_sample_is_one_step() {
        let mut single = crane().summaries[0].clone();
        single.histogram = None;
        single.sketch_histogram = None;
        single.exceedance.clear();
        (single.n, single.min, single.max) = (1, Some(3.0), Some(3.0));
        let result = exceedance(&single).expect("points");
        let read: Vec<(u64, u64)> = result.edges.iter().map(|p| (p.count, p.n)).collect();
        assert_eq!(read, vec![(1, 1), (0, 1)]);
        assert!((result.edges[0].level - 2.97).abs() < 1e-12);
        assert!((result.edges[1].upper - 0.793_451).abs() < 1e-6);
    }
}
