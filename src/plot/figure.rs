//! Turning a figure into an SVG or PNG file: one drawing routine per kind of plot, written
//! once against plotters' `DrawingBackend` and run on either backend.
//!
//! Also the pieces every figure shares: the image size, the colours, and a checked axis range
//! (plotters' axes misbehave on empty or non-finite ranges, and bad input must not reach
//! them).

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::cli::PlotFormat;

/// Image width in pixels (SVG user units).
pub const WIDTH: u32 = 1024;
/// Image height in pixels (SVG user units).
pub const HEIGHT: u32 = 640;

/// Caption font size, px.
pub const TITLE_SIZE: u32 = 22;
/// Axis description font size, px.
pub const LABEL_SIZE: u32 = 17;
/// Tick label and legend font size, px.
pub const TICK_SIZE: u32 = 14;

/// Line colours in order: distinguishable, and readable on white.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
];

/// Fill of histogram bars and of single-trajectory lines.
pub const BAR_BLUE: RGBColor = RGBColor(31, 119, 180);

/// Something that can draw itself onto any plotters backend.
pub trait Figure {
    /// Draw onto `root`, the whole image.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// A plotters drawing error as an `anyhow` error (its own type depends on the backend).
pub fn drawing_error<E: std::error::Error + Send + Sync>(
    error: DrawingAreaErrorKind<E>,
) -> anyhow::Error {
    anyhow!("cannot draw: {error}")
}

/// The axes of a figure, the same on every plot: described, numbers as
/// [`super::text::format_number`] writes them, a light grid.
pub fn draw_axes<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    x_label: &str,
    y_label: &str,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style((super::font::FONT_FAMILY, LABEL_SIZE))
        .label_style((super::font::FONT_FAMILY, TICK_SIZE))
        .x_label_formatter(&|x| super::text::format_number(*x))
        .y_label_formatter(&|y| super::text::format_number(*y))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_error)
}

/// Draw the legend of `chart`'s labelled series, in the upper right corner, as every plot
/// does.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((super::font::FONT_FAMILY, TICK_SIZE))
        .draw()
        .map_err(drawing_error)
}

/// Render `figure` into `path` in `format`.
pub fn write_figure<F: Figure>(figure: &F, path: &Path, format: PlotFormat) -> Result<()> {
    match format {
        PlotFormat::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
                root.fill(&WHITE).map_err(drawing_error)?;
                figure.draw(&root)?;
                root.present().map_err(drawing_error)?;
            }
            // A failed write is an output error (exit 1), not a usage error.
            std::fs::write(path, svg)
                .map_err(|e| crate::run::OutputError::wrap(path.display().to_string(), e))
        }
        PlotFormat::Png => {
            let drawn = (|| -> Result<()> {
                // The encoder picks the format by the file name's extension, `.png` here.
                let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
                root.fill(&WHITE).map_err(drawing_error)?;
                figure.draw(&root)?;
                root.present().map_err(drawing_error)
            })();
            if drawn.is_err() {
                // The backend saves what it has when dropped; a half-drawn plot is no plot.
                let _ = std::fs::remove_file(path);
            }
            drawn.map_err(|e| crate::run::OutputError::wrap(path.display().to_string(), e))
        }
    }
}

/// A finite, non-empty axis range holding `lo..hi` plus a margin of `margin` times its width
/// on both sides; a point or a non-finite pair gets a width that shows it.
pub fn padded_range(lo: f64, hi: f64, margin: f64) -> Range<f64> {
    let (lo, hi) = match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo.min(hi), lo.max(hi)),
        (true, false) => (lo, lo),
        (false, true) => (hi, hi),
        (false, false) => (0.0, 1.0),
    };
    // Halved first so that the width of values near ±f64::MAX stays finite (an infinite axis
    // range would never finish drawing).
    let half_width = 0.5 * hi - 0.5 * lo;
    if half_width > 0.5 * f64::EPSILON * lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE) {
        let pad = (2.0 * margin * half_width).min(f64::MAX);
        let padded = ((lo - pad).max(f64::MIN))..((hi + pad).min(f64::MAX));
        if (padded.end - padded.start).is_finite() {
            return padded;
        }
        // Values near ±f64::MAX: an axis whose width is not finite would never finish
        // drawing, so the plot shows what fits (the rest is clipped).
        let limit = f64::MAX / 4.0;
        return lo.max(-limit)..hi.min(limit);
    }
    let half = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
    ((lo - half).max(f64::MIN))..((hi + half).min(f64::MAX))
}

/// Smallest and largest finite values of `values` (`None` when there is none).
pub fn finite_extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|value| value.is_finite())
        .fold(None, |extent, value| match extent {
            None => Some((value, value)),
            Some((lo, hi)) => Some((lo.min(value), hi.max(value))),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_finite_and_non_empty() {
        assert_eq!(padded_range(0.0, 10.0, 0.1), -1.0..11.0);
        assert_eq!(padded_range(10.0, 0.0, 0.0), 0.0..10.0);
        assert_eq!(padded_range(5.0, 5.0, 0.1), 4.75..5.25);
        assert_eq!(padded_range(0.0, 0.0, 0.1), -1.0..1.0);
        assert_eq!(padded_range(f64::NAN, f64::INFINITY, 0.0), 0.0..1.0);
        assert_eq!(padded_range(2.0, f64::NAN, 0.1), 1.9..2.1);
    }

    #[test]
    fn extents_skip_non_finite_values() {
        assert_eq!(
            finite_extent([3.0, f64::NAN, -1.0, f64::INFINITY, 2.0]),
            Some((-1.0, 3.0))
        );
        assert_eq!(finite_extent([f64::NAN]), None);
    }
}
