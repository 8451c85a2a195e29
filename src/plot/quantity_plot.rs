//! The plot of one Monte-Carlo quantity (a summary or a factor): its histogram as a density,
//! the fitted laws' densities over it (best fit first in the legend, each with its KS
//! distance), the mean, and the exceedance thresholds with their probabilities.

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::density::{
    DensityBar, FittedLaw, drawable_fits, histogram_density, point_axis, point_class,
};
use super::figure::{
    BAR_BLUE, Figure, PALETTE, TITLE_SIZE, draw_axes, draw_legend, drawing_error, padded_range,
};
use super::font::FONT_FAMILY;
use super::summary_file::{QuantityReport, SummaryFile};
use super::text::{axis_label, format_number, with_unit};

/// Points per fitted curve: smooth at the image's width.
const CURVE_POINTS: usize = 400;

/// A fitted curve may rise this many times above the tallest bar before it is cut at the
/// top, so that a spike (a Weibull with shape < 1 at 0) does not flatten the histogram.
const CURVE_HEADROOM: f64 = 2.0;

/// Everything one quantity's plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct QuantityFigure {
    /// Model, quantity, n, and whether the run was partial.
    pub title: String,
    /// `name [unit]`.
    pub x_label: String,
    /// `density [1/unit]`.
    pub y_label: String,
    /// The histogram as densities.
    pub bars: Vec<DensityBar>,
    /// What the bars are, for the legend.
    pub bars_label: String,
    /// Drawable fits, best first, with their legend text.
    pub fits: Vec<(FittedLaw, String)>,
    /// The mean and its legend text.
    pub mean: Option<(f64, String)>,
    /// Exceedance thresholds and their legend texts.
    pub thresholds: Vec<(f64, String)>,
    /// Fitted laws that are not drawn (unknown or invalid), for a note.
    pub skipped_fits: Vec<String>,
    /// The smallest and largest value, so that values outside declared classes stay in view.
    pub extent: Option<(f64, f64)>,
    /// The one value of a quantity whose values are all equal: the axis is around it.
    pub point: Option<f64>,
}

/// What a quantity is in the summary: decides the file name prefix and the title.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuantityRole {
    /// A reduced output (`max`, `rms`, ...).
    Summary,
    /// A random input.
    Factor,
}

/// The value of a quantity whose finite values are all equal (one sample, or a constant),
/// for which the summary has no histogram; `None` otherwise.
pub fn single_value(quantity: &QuantityReport) -> Option<f64> {
    if quantity.histogram.is_some() || quantity.sketch_histogram.is_some() || quantity.n == 0 {
        return None;
    }
    match (quantity.min, quantity.max) {
        (Some(min), Some(max)) if min == max && min.is_finite() => Some(min),
        _ => None,
    }
}

/// Why `quantity` has no histogram to draw (no finite values), or `None` when it has one or
/// all its values are one (drawn as a single class around it).
pub fn missing_histogram(quantity: &QuantityReport) -> Option<String> {
    if quantity.histogram.is_some()
        || quantity.sketch_histogram.is_some()
        || single_value(quantity).is_some()
    {
        return None;
    }
    Some(format!(
        "`{}` has no histogram ({} finite values)",
        quantity.name, quantity.n
    ))
}

/// The figure of `quantity`; an error when it has no histogram to draw (see
/// [`missing_histogram`]) or its histogram is not one.
pub fn quantity_figure(
    summary: &SummaryFile,
    quantity: &QuantityReport,
    role: QuantityRole,
) -> Result<QuantityFigure> {
    let unit = quantity.unit.as_str();
    let point = single_value(quantity);
    let (bars, bars_label) = match (&quantity.histogram, &quantity.sketch_histogram, point) {
        (Some(declared), _, _) => declared_bars(quantity, declared, "declared classes")?,
        (None, Some(sketch), _) => declared_bars(quantity, sketch, "from the quantile sketch")?,
        (None, None, Some(value)) => {
            let (lo, hi) = point_class(value);
            let label = if quantity.n == 1 {
                format!("the single value, {}", with_unit(value, unit))
            } else {
                format!("all {} values {}", quantity.n, with_unit(value, unit))
            };
            (
                vec![DensityBar {
                    lo,
                    hi,
                    density: 1.0 / (hi - lo),
                }],
                label,
            )
        }
        (None, None, None) => bail!(
            "{}",
            missing_histogram(quantity).unwrap_or_else(|| "no histogram".to_string())
        ),
    };
    let (drawable, skipped_fits) = drawable_fits(&quantity.fits);
    let fits = drawable
        .into_iter()
        .map(|(law, ks_distance)| {
            let distance = match ks_distance {
                Some(distance) => format!("KS {}", format_number(distance)),
                None => "KS n/a".to_string(),
            };
            (law, format!("{}, {distance}", law.describe(unit)))
        })
        .collect();
    let mean = quantity
        .mean
        .filter(|mean| mean.is_finite())
        .map(|mean| (mean, format!("mean {}", with_unit(mean, unit))));
    let thresholds = quantity
        .exceedance
        .iter()
        .filter_map(|exceedance| {
            let threshold = exceedance.threshold.filter(|t| t.is_finite())?;
            let mut text = format!("P(> {})", with_unit(threshold, unit));
            if let Some(probability) = exceedance.probability {
                text.push_str(&format!(" = {}", format_number(probability)));
            }
            if let (Some(lower), Some(upper)) = (exceedance.lower, exceedance.upper) {
                text.push_str(&format!(
                    " [{}, {}]",
                    format_number(lower),
                    format_number(upper)
                ));
            }
            Some((threshold, text))
        })
        .collect();

    let role_text = match role {
        QuantityRole::Summary => "",
        QuantityRole::Factor => "factor ",
    };
    let mut title = String::new();
    if !summary.model.is_empty() {
        title.push_str(&format!("{}: ", summary.model));
    }
    title.push_str(&format!("{role_text}{}", quantity.name));
    if !quantity.kind.is_empty() {
        title.push_str(&format!(" ({})", quantity.kind));
    }
    title.push_str(&format!(", n = {}", quantity.n));
    if quantity.n_nan > 0 {
        title.push_str(&format!(", {} NaN", quantity.n_nan));
    }
    if summary.partial {
        title.push_str(", partial");
    }
    let y_label = if unit.is_empty() {
        "density".to_string()
    } else {
        format!("density [1/{unit}]")
    };
    Ok(QuantityFigure {
        title,
        x_label: axis_label(&quantity.name, unit),
        y_label,
        bars,
        bars_label,
        fits,
        mean,
        thresholds,
        skipped_fits,
        extent: quantity.min.zip(quantity.max),
        point,
    })
}

/// The bars of `histogram` and their legend text.
fn declared_bars(
    quantity: &QuantityReport,
    histogram: &super::summary_file::HistogramReport,
    kind: &str,
) -> Result<(Vec<DensityBar>, String)> {
    let bars = histogram_density(histogram, quantity.n, &quantity.name)?;
    // Saturating: the counts come from a file, and must not overflow into a panic.
    let inside = histogram
        .counts
        .iter()
        .fold(0_u64, |sum, &count| sum.saturating_add(count));
    let mut label = format!("histogram, {kind}");
    if histogram.below.saturating_add(histogram.above) > 0 {
        label.push_str(&format!(
            " ({} below, {} above)",
            histogram.below, histogram.above
        ));
    } else if inside < quantity.n {
        label.push_str(&format!(" ({inside} of {})", quantity.n));
    }
    Ok((bars, label))
}

impl QuantityFigure {
    /// The x range: the classes, the values' extent, the mean and the thresholds, with a
    /// small margin.
    pub fn x_range(&self) -> std::ops::Range<f64> {
        if let Some(value) = self.point {
            return point_axis(value);
        }
        let edges = self.bars.iter().flat_map(|bar| [bar.lo, bar.hi]);
        let extent = self.extent.iter().flat_map(|(lo, hi)| [*lo, *hi]);
        let marks = self.mean.iter().map(|(mean, _)| *mean);
        let thresholds = self.thresholds.iter().map(|(threshold, _)| *threshold);
        let (lo, hi) =
            super::figure::finite_extent(edges.chain(extent).chain(marks).chain(thresholds))
                .unwrap_or((0.0, 1.0));
        padded_range(lo, hi, 0.03)
    }
}

impl Figure for QuantityFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let x_range = self.x_range();
        let tallest_bar = self.bars.iter().map(|bar| bar.density).fold(0.0, f64::max);
        let curve_x = |index: usize| {
            x_range.start + (x_range.end - x_range.start) * index as f64 / (CURVE_POINTS - 1) as f64
        };
        let curve_cap = if tallest_bar > 0.0 {
            CURVE_HEADROOM * tallest_bar
        } else {
            f64::INFINITY
        };
        let tallest_curve = self
            .fits
            .iter()
            .flat_map(|(law, _)| (0..CURVE_POINTS).map(move |index| law.density(curve_x(index))))
            .filter(|density| density.is_finite())
            .fold(0.0, f64::max)
            .min(curve_cap);
        // Room above the data for the legend.
        let y_top = match tallest_bar.max(tallest_curve) {
            top if top > 0.0 && top.is_finite() => 1.35 * top,
            _ => 1.0,
        };

        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.clone(), 0.0..y_top)
            .map_err(drawing_error)?;
        draw_axes(&mut chart, &self.x_label, &self.y_label)?;

        let bar_fill = BAR_BLUE.mix(0.35).filled();
        chart
            .draw_series(self.bars.iter().map(|bar| {
                Rectangle::new([(bar.lo, 0.0), (bar.hi, bar.density.min(y_top))], bar_fill)
            }))
            .map_err(drawing_error)?
            .label(self.bars_label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], bar_fill));
        chart
            .draw_series(self.bars.iter().map(|bar| {
                Rectangle::new(
                    [(bar.lo, 0.0), (bar.hi, bar.density.min(y_top))],
                    BAR_BLUE.mix(0.8).stroke_width(1),
                )
            }))
            .map_err(drawing_error)?;

        for (index, (law, text)) in self.fits.iter().enumerate() {
            let colour = PALETTE[index % PALETTE.len()];
            let points = (0..CURVE_POINTS).filter_map(|point| {
                let x = curve_x(point);
                let density = law.density(x);
                density.is_finite().then(|| (x, density.min(y_top)))
            });
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(drawing_error)?
                .label(text.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }

        if let Some((mean, text)) = &self.mean {
            chart
                .draw_series(LineSeries::new(
                    [(*mean, 0.0), (*mean, y_top)],
                    BLACK.stroke_width(2),
                ))
                .map_err(drawing_error)?
                .label(text.as_str())
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2))
                });
        }

        let threshold_colour = RGBColor(90, 90, 90);
        for (threshold, text) in &self.thresholds {
            chart
                .draw_series(DashedLineSeries::new(
                    [(*threshold, 0.0), (*threshold, y_top)],
                    8,
                    5,
                    threshold_colour.stroke_width(2),
                ))
                .map_err(drawing_error)?
                .label(text.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 7, y)], threshold_colour.stroke_width(2))
                });
        }

        draw_legend(&mut chart)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::summary_file::tests::crane;

    #[test]
    fn the_declared_histogram_is_preferred_and_fits_are_ordered() {
        let summary = crane();
        let figure = quantity_figure(&summary, &summary.summaries[0], QuantityRole::Summary)
            .expect("figure");
        assert_eq!(
            figure.title,
            "CraneLoading: peak_lift (max), n = 1000, 2 NaN"
        );
        assert_eq!(figure.x_label, "peak_lift [kN]");
        assert_eq!(figure.y_label, "density [1/kN]");
        // The declared classes (6 over 10..16), not the sketch's 2.
        assert_eq!(figure.bars.len(), 6);
        assert_eq!(
            figure.bars_label,
            "histogram, declared classes (0 below, 5 above)"
        );
        let legends: Vec<&str> = figure.fits.iter().map(|(_, text)| text.as_str()).collect();
        assert_eq!(
            legends,
            vec![
                "normal (mean 12.3 kN, sd 0.8 kN), KS 0.02",
                "lognormal (median 12.2 kN, sigma 0.065), KS 0.03",
                "Weibull (scale 12.7 kN, shape 17), KS n/a",
            ]
        );
        assert_eq!(figure.mean, Some((12.3, "mean 12.3 kN".to_string())));
        assert_eq!(
            figure.thresholds,
            vec![(14.0, "P(> 14 kN) = 0.03 [0.021, 0.043]".to_string())]
        );
    }

    #[test]
    fn a_factor_falls_back_to_the_sketch_and_partial_runs_say_so() {
        let mut summary = crane();
        summary.partial = true;
        let figure =
            quantity_figure(&summary, &summary.factors[0], QuantityRole::Factor).expect("figure");
        assert_eq!(
            figure.title,
            "CraneLoading: factor payload (normal (per sample)), n = 1000, partial"
        );
        assert_eq!(figure.bars.len(), 4);
        assert_eq!(figure.bars_label, "histogram, from the quantile sketch");
    }

    #[test]
    fn a_quantity_without_values_is_an_error() {
        let mut summary = crane();
        let mut quantity = summary.summaries[0].clone();
        quantity.histogram = None;
        quantity.sketch_histogram = None;
        quantity.n = 0;
        quantity.min = None;
        quantity.max = None;
        summary.summaries = vec![quantity.clone()];
        let message = format!(
            "{:#}",
            quantity_figure(&summary, &quantity, QuantityRole::Summary).expect_err("none")
        );
        assert_eq!(message, "`peak_lift` has no histogram (0 finite values)");
        assert_eq!(missing_histogram(&quantity), Some(message));
        assert_eq!(missing_histogram(&crane().summaries[0]), None);
    }

    /// All 1000 values 3 kN (the summary then has no histogram): the axis is 3 ± 5 %,
    /// 2.85..3.15, and one class a fifth of it wide, 2.97..3.03, holds them all: density
    /// 1/0.06 = 16.67 per kN, area 1.
    #[test]
    fn a_constant_quantity_is_one_class_around_its_value() {
        let summary = crane();
        let mut quantity = summary.summaries[0].clone();
        quantity.histogram = None;
        quantity.sketch_histogram = None;
        quantity.min = Some(3.0);
        quantity.max = Some(3.0);
        quantity.mean = Some(3.0);
        assert_eq!(missing_histogram(&quantity), None);
        let figure = quantity_figure(&summary, &quantity, QuantityRole::Summary).expect("figure");
        let range = figure.x_range();
        assert!((range.start - 2.85).abs() < 1e-12 && (range.end - 3.15).abs() < 1e-12);
        assert_eq!(figure.bars.len(), 1);
        let bar = figure.bars[0];
        assert!((bar.lo - 2.97).abs() < 1e-12 && (bar.hi - 3.03).abs() < 1e-12);
        assert!((bar.density - 1.0 / 0.06).abs() < 1e-9);
        assert_eq!(figure.bars_label, "all 1000 values 3 kN");

        quantity.n = 1;
        let figure = quantity_figure(&summary, &quantity, QuantityRole::Summary).expect("figure");
        assert_eq!(figure.bars_label, "the single value, 3 kN");
        assert!(figure.title.ends_with("n = 1, 2 NaN"), "{}", figure.title);
    }
}
