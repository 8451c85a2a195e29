//! The exceedance plot of a summary quantity (`--exceedance`): P(X > x) against x on a
//! logarithmic probability axis, each point with its 95 % Wilson interval as an error bar;
//! the model's thresholds as crosses; where no value lies above a level, the interval's
//! upper end as a downward triangle with its bar down to the axis (the probability is below
//! it, and 0 has no place on a log axis).

use std::ops::Range;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::exceedance::{EdgeSource, Exceedance, ExceedancePoint, exceedance};
use super::figure::{
    BAR_BLUE, Figure, PALETTE, TITLE_SIZE, draw_axes, draw_legend, drawing_error, finite_extent,
    padded_range,
};
use super::font::FONT_FAMILY;
use super::summary_file::{QuantityReport, SummaryFile};
use super::text::axis_label;

/// Everything an exceedance plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct ExceedanceFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Legend text of the class-edge points.
    pub edges_label: String,
    pub points: Exceedance,
    pub x_range: Range<f64>,
    /// Probabilities, from a power of ten below the smallest drawn value up to 1.
    pub y_range: Range<f64>,
}

/// The lowest probability the plot must show: each point's lower interval end, or its
/// estimate when that is 0 … and the upper end of a point with no value above.
fn smallest_shown(points: &[ExceedancePoint]) -> Option<f64> {
    points
        .iter()
        .map(|point| {
            if point.count == 0 {
                point.upper
            } else if point.lower > 0.0 {
                point.lower
            } else {
                point.probability
            }
        })
        .filter(|value| *value > 0.0 && value.is_finite())
        .reduce(f64::min)
}

/// The probability axis: from the power of ten at or below half the smallest value shown,
/// up to 1.
pub fn probability_range(points: &[ExceedancePoint]) -> Range<f64> {
    let smallest = smallest_shown(points).unwrap_or(0.1);
    let floor = 10_f64.powf((smallest / 2.0).log10().floor());
    floor.max(1e-300)..1.0
}

/// The exceedance figure of `quantity`.
pub fn exceedance_figure(
    summary: &SummaryFile,
    quantity: &QuantityReport,
) -> Result<ExceedanceFigure> {
    let points = exceedance(quantity)?;
    let all: Vec<ExceedancePoint> = points
        .edges
        .iter()
        .chain(&points.thresholds)
        .copied()
        .collect();
    let (lo, hi) = finite_extent(all.iter().map(|point| point.level)).unwrap_or((0.0, 1.0));
    let n = points.edges.first().map_or(quantity.n, |point| point.n);
    let mut title = String::new();
    if !summary.model.is_empty() {
        title.push_str(&format!("{}: ", summary.model));
    }
    title.push_str(&format!("P({} > x), n = {n}", quantity.name));
    if summary.partial {
        title.push_str(", partial");
    }
    let edges_label = match points.source {
        EdgeSource::Declared => "at the class edges, 95 % Wilson interval",
        EdgeSource::Sketch => {
            "at the quantile sketch's class edges (approximate), 95 % Wilson interval"
        }
    };
    Ok(ExceedanceFigure {
        title,
        x_label: axis_label(&quantity.name, &quantity.unit),
        y_label: format!("P({} > x)", quantity.name),
        edges_label: edges_label.to_string(),
        x_range: padded_range(lo, hi, 0.03),
        y_range: probability_range(&all),
        points,
    })
}

impl Figure for ExceedanceFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(self.x_range.clone(), self.y_range.clone().log_scale())
            .map_err(drawing_error)?;
        draw_axes(&mut chart, &self.x_label, &self.y_label)?;

        let bottom = self.y_range.start;
        let groups = [
            (
                &self.points.edges,
                BAR_BLUE,
                self.edges_label.as_str(),
                false,
            ),
            (
                &self.points.thresholds,
                PALETTE[0],
                "model thresholds (exact counts), 95 % Wilson interval",
                true,
            ),
        ];
        let mut upper_bound_labelled = false;
        for (points, colour, label, crosses) in groups {
            let style = colour.stroke_width(2);
            // Error bars, with caps.
            for point in points.iter() {
                let lower = point.lower.max(bottom);
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(point.level, lower), (point.level, point.upper)],
                        colour.stroke_width(1),
                    )))
                    .map_err(drawing_error)?;
                chart
                    .draw_series([point.upper, lower].into_iter().map(|y| {
                        EmptyElement::at((point.level, y))
                            + PathElement::new(vec![(-4, 0), (4, 0)], colour.stroke_width(1))
                    }))
                    .map_err(drawing_error)?;
            }
            let estimates = points.iter().filter(|point| point.count > 0);
            let annotation = if crosses {
                chart
                    .draw_series(estimates.map(|point| {
                        EmptyElement::at((point.level, point.probability))
                            + Cross::new((0, 0), 5, style)
                    }))
                    .map_err(drawing_error)?
            } else {
                chart
                    .draw_series(estimates.map(|point| {
                        Circle::new((point.level, point.probability), 4, colour.filled())
                    }))
                    .map_err(drawing_error)?
            };
            if !points.is_empty() && crosses {
                annotation.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x + 9, y)) + Cross::new((0, 0), 5, style)
                });
            } else if !points.is_empty() {
                annotation.label(label).legend(move |(x, y)| {
                    EmptyElement::at((x + 9, y)) + Circle::new((0, 0), 4, colour.filled())
                });
            }
            let bounds: Vec<&ExceedancePoint> =
                points.iter().filter(|point| point.count == 0).collect();
            let annotation = chart
                .draw_series(bounds.iter().map(|point| {
                    EmptyElement::at((point.level, point.upper))
                        + Polygon::new(vec![(-5, -6), (5, -6), (0, 3)], colour.filled())
                }))
                .map_err(drawing_error)?;
            if !bounds.is_empty() && !upper_bound_labelled {
                upper_bound_labelled = true;
                annotation
                    .label("no value above: 95 % upper bound")
                    .legend(move |(x, y)| {
                        EmptyElement::at((x + 9, y))
                            + Polygon::new(vec![(-5, -6), (5, -6), (0, 3)], colour.filled())
                    });
            }
        }
        draw_legend(&mut chart)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::summary_file::tests::crane;

    /// The crane's smallest shown value is the lower end at x = 16 (k = 5 of 1000):
    /// centre (5 + 1.920729)/1003.841459 = 0.0068943, half width 1.959964 · √(4.975 +
    /// 0.960365)/1003.841459 = 0.0047568 → 0.0021375; half of it, 0.00107, lies in the decade
    /// from 1e-3, the axis' start.
    #[test]
    fn the_probability_axis_starts_a_decade_below_the_smallest_value() {
        let summary = crane();
        let figure = exceedance_figure(&summary, &summary.summaries[0]).expect("figure");
        assert_eq!(figure.title, "CraneLoading: P(peak_lift > x), n = 1000");
        assert_eq!(figure.x_label, "peak_lift [kN]");
        assert_eq!(figure.y_label, "P(peak_lift > x)");
        let smallest = smallest_shown(&figure.points.edges).expect("smallest");
        assert!((smallest - 0.002_137_5).abs() < 1e-7, "{smallest}");
        assert!((figure.y_range.start - 1e-3).abs() < 1e-18);
        assert_eq!(figure.y_range.end, 1.0);
        // x: the edges 10..16 and the threshold 14, with 3 % of 6 on each side.
        assert!((figure.x_range.start - 9.82).abs() < 1e-12);
        assert!((figure.x_range.end - 16.18).abs() < 1e-12);
    }

    /// A point with no value above (k = 0 of n = 20) shows its upper end z²/(20 + z²) =
    /// 0.161125; half of it is in the decade from 0.01.
    #[test]
    fn a_zero_count_shows_its_upper_bound() {
        let points = [ExceedancePoint::new(3.0, 0, 20)];
        assert!((smallest_shown(&points).expect("bound") - 0.161_125).abs() < 1e-6);
        assert!((probability_range(&points).start - 0.01).abs() < 1e-15);
    }
}
