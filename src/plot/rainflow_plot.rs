//! The plot of one rainflow matrix: cycle counts by range and mean class as a heat map with a
//! logarithmic colour scale, or, when there is a single mean class, as bars of cycles per
//! range class on a logarithmic axis.
//!
//! Counts of load cycles spread over decades (many small cycles, a few large ones), which a
//! linear scale would show as one bright cell; empty cells stay white.

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{BAR_BLUE, Figure, LABEL_SIZE, TICK_SIZE, TITLE_SIZE, drawing_error};
use super::font::FONT_FAMILY;
use super::summary_file::{RainflowReport, SummaryFile};
use super::text::{axis_label, format_number};

/// Viridis (van der Walt & Smith, matplotlib 2015) at 0, 1/8, ..., 1: perceptually uniform
/// and readable in grey; colours between are linear in RGB.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (0x44, 0x01, 0x54),
    (0x47, 0x2d, 0x7b),
    (0x3b, 0x52, 0x8b),
    (0x2c, 0x72, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x28, 0xae, 0x80),
    (0x5e, 0xc9, 0x62),
    (0xad, 0xdc, 0x30),
    (0xfd, 0xe7, 0x25),
];

/// Slices of the colour bar.
const COLOUR_BAR_STEPS: usize = 120;

/// Width of the colour bar's area, px.
const COLOUR_BAR_WIDTH: u32 = 140;

/// The colour at `fraction` (clamped to 0..1) of the scale.
pub fn viridis(fraction: f64) -> RGBColor {
    let fraction = if fraction.is_nan() {
        0.0
    } else {
        fraction.clamp(0.0, 1.0)
    };
    let position = fraction * (VIRIDIS.len() - 1) as f64;
    let below = (position.floor() as usize).min(VIRIDIS.len() - 2);
    let weight = position - below as f64;
    let (a, b) = (VIRIDIS[below], VIRIDIS[below + 1]);
    let mix = |x: u8, y: u8| (f64::from(x) + weight * (f64::from(y) - f64::from(x))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A logarithmic colour scale between the smallest and the largest positive count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogScale {
    /// Count at the bottom of the scale (> 0).
    pub lo: f64,
    /// Count at the top (> lo).
    pub hi: f64,
}

impl LogScale {
    /// The scale for `counts`; `None` when no count is positive. A single distinct count
    /// gets a decade around it, so the scale is never empty.
    pub fn of(counts: impl IntoIterator<Item = f64>) -> Option<LogScale> {
        let (lo, hi) =
            super::figure::finite_extent(counts.into_iter().filter(|count| *count > 0.0))?;
        if hi > lo {
            Some(LogScale { lo, hi })
        } else {
            Some(LogScale {
                lo: lo / 10_f64.sqrt(),
                hi: hi * 10_f64.sqrt(),
            })
        }
    }

    /// Where `count` falls on the scale, 0 at `lo` and 1 at `hi`.
    pub fn fraction(&self, count: f64) -> f64 {
        (count / self.lo).ln() / (self.hi / self.lo).ln()
    }
}

/// How the matrix is drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum RainflowLayout {
    /// Several mean classes from `mean_lo` to `mean_hi`.
    HeatMap {
        /// Lower edge of the first mean class.
        mean_lo: f64,
        /// Upper edge of the last.
        mean_hi: f64,
    },
    /// One mean class: cycles per range class.
    Bars,
}

/// Everything one rainflow plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct RainflowFigure {
    /// Model, matrix, total cycles, partial.
    pub title: String,
    /// `<name> range [unit]`.
    pub range_label: String,
    /// `<name> mean [unit]`.
    pub mean_label: String,
    /// Upper edge of the last range class.
    pub range_max: f64,
    /// `cycles[range class][mean class]`.
    pub cycles: Vec<Vec<f64>>,
    /// Heat map or bars.
    pub layout: RainflowLayout,
}

/// The figure of `rainflow`, after checking that its matrix is one.
pub fn rainflow_figure(summary: &SummaryFile, rainflow: &RainflowReport) -> Result<RainflowFigure> {
    let name = &rainflow.name;
    let range_max = match rainflow.range_max {
        Some(range_max) if range_max.is_finite() && range_max > 0.0 => range_max,
        other => bail!(
            "rainflow `{name}` has range_max {}, not a positive number",
            other.map_or("null".to_string(), |value| value.to_string())
        ),
    };
    let Some(first_row) = rainflow.cycles.first() else {
        bail!("rainflow `{name}` has no range classes");
    };
    let n_mean_classes = first_row.len();
    if n_mean_classes == 0 {
        bail!("rainflow `{name}` has no mean classes");
    }
    for (range_class, row) in rainflow.cycles.iter().enumerate() {
        if row.len() != n_mean_classes {
            bail!(
                "rainflow `{name}`: range class {range_class} has {} mean classes, class 0 has {n_mean_classes}",
                row.len()
            );
        }
        if let Some((mean_class, count)) = row
            .iter()
            .enumerate()
            .find(|(_, count)| !(count.is_finite() && **count >= 0.0))
        {
            bail!("rainflow `{name}`: cycles[{range_class}][{mean_class}] is {count}, not a count");
        }
    }
    let layout = match (rainflow.mean_lo, rainflow.mean_hi) {
        _ if n_mean_classes == 1 => RainflowLayout::Bars,
        (Some(mean_lo), Some(mean_hi))
            if mean_lo.is_finite() && mean_hi.is_finite() && mean_lo < mean_hi =>
        {
            RainflowLayout::HeatMap { mean_lo, mean_hi }
        }
        (mean_lo, mean_hi) => bail!(
            "rainflow `{name}` has {n_mean_classes} mean classes but mean_lo {mean_lo:?} and mean_hi {mean_hi:?} do not bound them"
        ),
    };

    let mut title = String::new();
    if !summary.model.is_empty() {
        title.push_str(&format!("{}: ", summary.model));
    }
    title.push_str(&format!(
        "rainflow {name}, {} cycles",
        format_number(rainflow.total_cycles)
    ));
    if rainflow.outside > 0.0 {
        title.push_str(&format!(
            ", {} outside the classes",
            format_number(rainflow.outside)
        ));
    }
    if summary.partial {
        title.push_str(", partial");
    }
    Ok(RainflowFigure {
        title,
        range_label: axis_label(&format!("{name} range"), &rainflow.unit),
        mean_label: axis_label(&format!("{name} mean"), &rainflow.unit),
        range_max,
        cycles: rainflow.cycles.clone(),
        layout,
    })
}

impl RainflowFigure {
    fn range_width(&self) -> f64 {
        self.range_max / self.cycles.len() as f64
    }

    fn draw_heat_map<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        mean_lo: f64,
        mean_hi: f64,
    ) -> Result<()> {
        let (map_area, bar_area) =
            area.split_horizontally(area.dim_in_pixel().0.saturating_sub(COLOUR_BAR_WIDTH));
        let scale = LogScale::of(self.cycles.iter().flatten().copied());
        let n_mean_classes = self.cycles.first().map_or(1, Vec::len);
        let mean_width = (mean_hi - mean_lo) / n_mean_classes as f64;
        let range_width = self.range_width();

        let mut chart = ChartBuilder::on(&map_area)
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(mean_lo..mean_hi, 0.0..self.range_max)
            .map_err(drawing_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.mean_label.as_str())
            .y_desc(self.range_label.as_str())
            .axis_desc_style((FONT_FAMILY, LABEL_SIZE))
            .label_style((FONT_FAMILY, TICK_SIZE))
            .x_label_formatter(&|x| format_number(*x))
            .y_label_formatter(&|y| format_number(*y))
            .draw()
            .map_err(drawing_error)?;
        if let Some(scale) = scale {
            let cells = self
                .cycles
                .iter()
                .enumerate()
                .flat_map(|(range_class, row)| {
                    row.iter()
                        .enumerate()
                        .filter(|(_, count)| **count > 0.0)
                        .map(move |(mean_class, count)| {
                            let x0 = mean_lo + mean_class as f64 * mean_width;
                            let y0 = range_class as f64 * range_width;
                            Rectangle::new(
                                [(x0, y0), (x0 + mean_width, y0 + range_width)],
                                viridis(scale.fraction(*count)).filled(),
                            )
                        })
                });
            chart.draw_series(cells).map_err(drawing_error)?;
        }
        // The outline of the class grid, drawn over the cells.
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(mean_lo, 0.0), (mean_hi, self.range_max)],
                BLACK.stroke_width(1),
            )))
            .map_err(drawing_error)?;

        let scale = scale.unwrap_or(LogScale { lo: 1.0, hi: 10.0 });
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(16)
            .margin_bottom(64)
            .margin_left(8)
            .margin_right(8)
            .set_label_area_size(LabelAreaPosition::Right, 60)
            .build_cartesian_2d(0.0..1.0, (scale.lo..scale.hi).log_scale())
            .map_err(drawing_error)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(6)
            .y_desc("cycles")
            .axis_desc_style((FONT_FAMILY, LABEL_SIZE))
            .label_style((FONT_FAMILY, TICK_SIZE))
            .y_label_formatter(&|y| format_number(*y))
            .draw()
            .map_err(drawing_error)?;
        let ratio = scale.hi / scale.lo;
        bar.draw_series((0..COLOUR_BAR_STEPS).map(|step| {
            let at = |s: f64| scale.lo * ratio.powf(s / COLOUR_BAR_STEPS as f64);
            let (y0, y1) = (at(step as f64), at(step as f64 + 1.0));
            let colour = viridis((step as f64 + 0.5) / COLOUR_BAR_STEPS as f64);
            Rectangle::new([(0.0, y0), (1.0, y1)], colour.filled())
        }))
        .map_err(drawing_error)?;
        Ok(())
    }

    fn draw_bars<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let per_range: Vec<f64> = self.cycles.iter().map(|row| row.iter().sum()).collect();
        let range_width = self.range_width();
        let builder = |area| {
            let mut builder = ChartBuilder::on(area);
            builder
                .margin(16)
                .x_label_area_size(48)
                .y_label_area_size(80);
            builder
        };
        let x_range = 0.0..self.range_max;
        match LogScale::of(per_range.iter().copied()) {
            Some(scale) => {
                // Bars start a little below the smallest count so that it still shows.
                let floor = scale.lo / 2.0;
                let mut chart = builder(area)
                    .build_cartesian_2d(x_range, (floor..scale.hi * 2.0).log_scale())
                    .map_err(drawing_error)?;
                chart
                    .configure_mesh()
                    .x_desc(self.range_label.as_str())
                    .y_desc("cycles")
                    .axis_desc_style((FONT_FAMILY, LABEL_SIZE))
                    .label_style((FONT_FAMILY, TICK_SIZE))
                    .x_label_formatter(&|x| format_number(*x))
                    .y_label_formatter(&|y| format_number(*y))
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .map_err(drawing_error)?;
                let bars = per_range
                    .iter()
                    .enumerate()
                    .filter(|(_, count)| **count > 0.0)
                    .map(|(class, count)| {
                        let x0 = class as f64 * range_width;
                        [(x0, floor), (x0 + range_width, *count)]
                    });
                chart
                    .draw_series(
                        bars.clone()
                            .map(|corners| Rectangle::new(corners, BAR_BLUE.mix(0.5).filled())),
                    )
                    .map_err(drawing_error)?;
                chart
                    .draw_series(
                        bars.map(|corners| Rectangle::new(corners, BAR_BLUE.stroke_width(1))),
                    )
                    .map_err(drawing_error)?;
            }
            None => {
                let mut chart = builder(area)
                    .build_cartesian_2d(x_range, 0.0..1.0)
                    .map_err(drawing_error)?;
                chart
                    .configure_mesh()
                    .x_desc(self.range_label.as_str())
                    .y_desc("cycles")
                    .axis_desc_style((FONT_FAMILY, LABEL_SIZE))
                    .label_style((FONT_FAMILY, TICK_SIZE))
                    .x_label_formatter(&|x| format_number(*x))
                    .y_label_formatter(&|y| format_number(*y))
                    .draw()
                    .map_err(drawing_error)?;
            }
        }
        Ok(())
    }
}

impl Figure for RainflowFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let area = root
            .titled(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .map_err(drawing_error)?;
        match self.layout {
            RainflowLayout::HeatMap { mean_lo, mean_hi } => {
                self.draw_heat_map(&area, mean_lo, mean_hi)
            }
            RainflowLayout::Bars => self.draw_bars(&area),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::summary_file::tests::crane;

    #[test]
    fn viridis_hits_its_anchors_and_interpolates() {
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(0.5), RGBColor(0x21, 0x91, 0x8c));
        // Halfway between the anchors at 0 and 1/8.
        assert_eq!(viridis(1.0 / 16.0), RGBColor(0x46, 0x17, 0x68));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    #[test]
    fn the_colour_scale_is_logarithmic() {
        let scale = LogScale::of([0.0, 1.0, 10.0, 100.0]).expect("positive counts");
        assert_eq!((scale.lo, scale.hi), (1.0, 100.0));
        assert!((scale.fraction(10.0) - 0.5).abs() < 1e-12);
        assert_eq!(LogScale::of([0.0, 0.0]), None);
        let single = LogScale::of([4.0]).expect("one count");
        assert!((single.fraction(4.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn matrices_choose_their_layout() {
        let summary = crane();
        let heat = rainflow_figure(&summary, &summary.rainflows[0]).expect("heat map");
        assert_eq!(
            heat.layout,
            RainflowLayout::HeatMap {
                mean_lo: -20.0,
                mean_hi: 20.0
            }
        );
        assert_eq!(heat.title, "CraneLoading: rainflow lift_blocks, 14 cycles");
        assert_eq!(heat.range_label, "lift_blocks range [kN]");
        assert_eq!(heat.mean_label, "lift_blocks mean [kN]");
        let bars = rainflow_figure(&summary, &summary.rainflows[1]).expect("bars");
        assert_eq!(bars.layout, RainflowLayout::Bars);
        assert_eq!(
            bars.title,
            "CraneLoading: rainflow fold_blocks, 5 cycles, 0.5 outside the classes"
        );
    }

    #[test]
    fn broken_matrices_are_refused_by_name() {
        let summary = crane();
        let mut rainflow = summary.rainflows[0].clone();
        rainflow.cycles[1].pop();
        let message = format!(
            "{:#}",
            rainflow_figure(&summary, &rainflow).expect_err("ragged")
        );
        assert_eq!(
            message,
            "rainflow `lift_blocks`: range class 1 has 1 mean classes, class 0 has 2"
        );

        let mut rainflow = summary.rainflows[0].clone();
        rainflow.cycles[2][0] = -1.0;
        let message = format!(
            "{:#}",
            rainflow_figure(&summary, &rainflow).expect_err("negative")
        );
        assert_eq!(
            message,
            "rainflow `lift_blocks`: cycles[2][0] is -1, not a count"
        );

        let mut rainflow = summary.rainflows[0].clone();
        rainflow.mean_lo = None;
        assert!(rainflow_figure(&summary, &rainflow).is_err());

        let mut rainflow = summary.rainflows[0].clone();
        rainflow.range_max = Some(0.0);
        let message = format!(
            "{:#}",
            rainflow_figure(&summary, &rainflow).expect_err("no range")
        );
        assert_eq!(
            message,
            "rainflow `lift_blocks` has range_max 0, not a positive number"
        );

        let mut rainflow = summary.rainflows[0].clone();
        rainflow.cycles.clear();
        assert!(rainflow_figure(&summary, &rainflow).is_err());
    }
}
