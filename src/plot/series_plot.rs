//! Time-series plots of trajectory columns: one trajectory as a line; several as thin lines
//! (at most [`MAX_THIN_LINES`]) under their median and 5 %–95 % band across trajectories.
//!
//! Lines break where a value is NaN or infinite rather than joining across the gap, so a
//! column that stops being defined shows where it did. The band at each time is over the
//! trajectories that reach it (see `band`); where trajectories end and fewer count, a strip
//! under the plot shows how many count at each time, so that a change of the band there
//! reads as what it is.
//! A run's events (`--events`) are drawn as dashed lines with their names.

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

use std::ops::Range;

use super::band::{BAND_HIGH, BAND_LOW, Band, CountDrop, band, common_grid, count_drops};
use super::event_marks::{EventMark, draw_event_marks, draw_event_names};
use super::figure::{
    BAR_BLUE, Figure, LABEL_SIZE, PALETTE, TICK_SIZE, TITLE_SIZE, draw_axes, draw_legend,
    drawing_error, finite_extent, padded_range,
};
use super::font::FONT_FAMILY;
use super::names::strip_unit;
use super::text::format_number;
use super::trajectory::Trajectory;

/// Trajectories drawn individually; more would only darken the plot.
pub const MAX_THIN_LINES: usize = 50;

/// Grid points of the band at most (the longest trajectory's row count, up to this).
pub const MAX_GRID_POINTS: usize = 1000;

/// Everything one time-series plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesFigure {
    /// What is plotted, and of how many trajectories.
    pub title: String,
    /// `time [s]`.
    pub x_label: String,
    /// The column's header name.
    pub y_label: String,
    /// Each drawn trajectory as runs of finite points.
    pub lines: Vec<Vec<Vec<(f64, f64)>>>,
    /// Median and band, with several trajectories.
    pub band: Option<Band>,
    /// Legend text of the thin lines, with several trajectories.
    pub lines_label: Option<String>,
    /// Where fewer trajectories count towards the band than before.
    pub count_drops: Vec<CountDrop>,
    /// Event firings of the run, drawn across the plot.
    pub events: Vec<EventMark>,
}

/// The runs of consecutive samples whose value is finite.
pub fn finite_runs(times: &[f64], values: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&time, &value) in times.iter().zip(values) {
        if value.is_finite() {
            run.push((time, value));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// The time axis label: the header's when it carries a unit, else seconds (emtm's time unit).
pub fn time_label(trajectory: &Trajectory) -> String {
    if strip_unit(&trajectory.time_label) == trajectory.time_label {
        "time [s]".to_string()
    } else {
        trajectory.time_label.clone()
    }
}

pub fn file_name(trajectory: &Trajectory) -> String {
    trajectory.source.file_name().map_or_else(
        || trajectory.source.display().to_string(),
        |name| name.to_string_lossy().into_owned(),
    )
}

/// The plot of column `column` (an index into `column_names`) of one trajectory.
pub fn single_series_figure(trajectory: &Trajectory, column: usize) -> Result<SeriesFigure> {
    let name = column_name(trajectory, column)?;
    let values = &trajectory.values[column];
    let lines = vec![finite_runs(&trajectory.times, values)];
    if lines[0].is_empty() {
        bail!(
            "{}: column `{name}` has no finite value to plot ({} rows)",
            trajectory.source.display(),
            trajectory.times.len()
        );
    }
    Ok(SeriesFigure {
        title: format!("{}: {}", file_name(trajectory), strip_unit(name)),
        x_label: time_label(trajectory),
        y_label: name.to_string(),
        lines,
        band: None,
        lines_label: None,
        count_drops: Vec::new(),
        events: Vec::new(),
    })
}

fn column_name(trajectory: &Trajectory, column: usize) -> Result<&str> {
    match (
        trajectory.column_names.get(column),
        trajectory.values.get(column),
    ) {
        (Some(name), Some(_)) => Ok(name),
        _ => bail!(
            "{} has no column number {column}",
            trajectory.source.display()
        ),
    }
}

/// The plot of column `column` across `trajectories` (all read with the same columns).
pub fn ensemble_series_figure(trajectories: &[Trajectory], column: usize) -> Result<SeriesFigure> {
    let Some(first) = trajectories.first() else {
        bail!("no trajectory to plot");
    };
    let name = column_name(first, column)?.to_string();
    let mut series: Vec<(&[f64], &[f64])> = Vec::with_capacity(trajectories.len());
    for trajectory in trajectories {
        column_name(trajectory, column)?;
        series.push((&trajectory.times, &trajectory.values[column]));
    }
    let spans: Vec<(f64, f64)> = trajectories
        .iter()
        .filter_map(|trajectory| Some((*trajectory.times.first()?, *trajectory.times.last()?)))
        .collect();
    if spans.is_empty() {
        bail!("none of the {} trajectories has a row", trajectories.len());
    }
    let longest = trajectories
        .iter()
        .map(|t| t.times.len())
        .max()
        .unwrap_or(0);
    let grid = common_grid(&spans, longest.clamp(2, MAX_GRID_POINTS));
    let spread = band(&series, &grid);
    if spread.median.iter().all(|value| value.is_nan()) {
        bail!(
            "column `{name}` has no finite value in any of the {} trajectories",
            trajectories.len()
        );
    }
    let lines: Vec<Vec<Vec<(f64, f64)>>> = trajectories
        .iter()
        .take(MAX_THIN_LINES)
        .map(|trajectory| finite_runs(&trajectory.times, &trajectory.values[column]))
        .collect();
    let n_drawn = lines.len();
    let lines_label = if n_drawn < trajectories.len() {
        format!("trajectories ({n_drawn} of {} drawn)", trajectories.len())
    } else {
        format!("trajectories ({n_drawn})")
    };
    Ok(SeriesFigure {
        title: format!(
            "{}: {} trajectories, median and {:.0} %–{:.0} % band",
            strip_unit(&name),
            trajectories.len(),
            BAND_LOW * 100.0,
            BAND_HIGH * 100.0
        ),
        x_label: time_label(first),
        y_label: name,
        lines,
        count_drops: count_drops(&spread),
        band: Some(spread),
        lines_label: Some(lines_label),
        events: Vec::new(),
    })
}

/// The runs of consecutive grid times where the band is defined, as polygons (the lower
/// edge forward, the upper edge back).
fn band_polygons(spread: &Band) -> Vec<Vec<(f64, f64)>> {
    let mut polygons = Vec::new();
    let mut lower: Vec<(f64, f64)> = Vec::new();
    let mut upper: Vec<(f64, f64)> = Vec::new();
    let mut close = |lower: &mut Vec<(f64, f64)>, upper: &mut Vec<(f64, f64)>| {
        if !lower.is_empty() {
            let mut polygon = std::mem::take(lower);
            polygon.extend(upper.drain(..).rev());
            polygons.push(polygon);
        }
    };
    for ((&time, &low), &high) in spread.times.iter().zip(&spread.low).zip(&spread.high) {
        if low.is_finite() && high.is_finite() {
            lower.push((time, low));
            upper.push((time, high));
        } else {
            close(&mut lower, &mut upper);
        }
    }
    close(&mut lower, &mut upper);
    polygons
}

impl SeriesFigure {
    /// The axis ranges: the times' extent, and the values' with 5 % of their width on each
    /// side (a constant column gets a range around its value).
    pub fn ranges(&self) -> (Range<f64>, Range<f64>) {
        let line_points = self.lines.iter().flatten().flatten();
        let band_values = self
            .band
            .iter()
            .flat_map(|spread| spread.low.iter().chain(&spread.high).chain(&spread.median))
            .copied();
        let (y_lo, y_hi) =
            finite_extent(line_points.clone().map(|point| point.1).chain(band_values))
                .unwrap_or((0.0, 1.0));
        let band_times = self
            .band
            .iter()
            .flat_map(|spread| spread.times.iter().copied());
        let (x_lo, x_hi) =
            finite_extent(line_points.map(|point| point.0).chain(band_times)).unwrap_or((0.0, 1.0));
        (
            padded_range(x_lo, x_hi, 0.0),
            padded_range(y_lo, y_hi, 0.05),
        )
    }
}

impl Figure for SeriesFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let (x_range, y_range) = self.ranges();
        let x_range_copy = x_range.clone();
        // With trajectories of unequal length, a strip underneath shows how many count.
        let (main, strip) = if self.count_drops.is_empty() {
            (root.clone(), None)
        } else {
            let (main, strip) = root.split_vertically(root.dim_in_pixel().1 - COUNT_STRIP_HEIGHT);
            (main, Some(strip))
        };

        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range, y_range.clone())
            .map_err(drawing_error)?;
        draw_axes(&mut chart, &self.x_label, &self.y_label)?;

        draw_event_marks(&mut chart, &self.events, &y_range)?;
        let Some(spread) = &self.band else {
            for run in self.lines.iter().flatten() {
                chart
                    .draw_series(LineSeries::new(
                        run.iter().copied(),
                        BAR_BLUE.stroke_width(2),
                    ))
                    .map_err(drawing_error)?;
                // A line through one point draws nothing: a lone sample is a dot.
                if let [point] = run.as_slice() {
                    chart
                        .draw_series(std::iter::once(Circle::new(*point, 3, BAR_BLUE.filled())))
                        .map_err(drawing_error)?;
                }
            }
            return draw_event_names(&mut chart, &self.events, &x_range_copy, &y_range);
        };

        let thin = BAR_BLUE.mix(0.4).stroke_width(1);
        for (index, run) in self.lines.iter().flatten().enumerate() {
            let annotation = chart
                .draw_series(LineSeries::new(run.iter().copied(), thin))
                .map_err(drawing_error)?;
            if index == 0
                && let Some(label) = &self.lines_label
            {
                annotation
                    .label(label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], thin));
            }
        }
        let band_colour = PALETTE[3];
        let band_fill = band_colour.mix(0.3).filled();
        for (index, polygon) in band_polygons(spread).into_iter().enumerate() {
            let annotation = chart
                .draw_series(std::iter::once(Polygon::new(polygon, band_fill)))
                .map_err(drawing_error)?;
            if index == 0 {
                annotation
                    .label(format!(
                        "{:.0} %–{:.0} % band",
                        BAND_LOW * 100.0,
                        BAND_HIGH * 100.0
                    ))
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], band_fill));
            }
        }
        let median_style = PALETTE[0].stroke_width(2);
        for (index, run) in finite_runs(&spread.times, &spread.median)
            .into_iter()
            .enumerate()
        {
            let annotation = chart
                .draw_series(LineSeries::new(run, median_style))
                .map_err(drawing_error)?;
            if index == 0 {
                annotation.label("median").legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], median_style)
                });
            }
        }
        draw_legend(&mut chart)?;
        if let Some(strip) = strip {
            draw_count_strip(&strip, spread, x_range_copy)?;
        }
        Ok(())
    }
}

/// Height of the strip under an ensemble plot that shows how many trajectories count.
const COUNT_STRIP_HEIGHT: u32 = 130;

/// The counts of `spread` as a step line: each count holds from its grid time to the next.
pub fn count_steps(spread: &Band) -> Vec<(f64, f64)> {
    let mut steps = Vec::with_capacity(2 * spread.counts.len());
    for (index, (&time, &count)) in spread.times.iter().zip(&spread.counts).enumerate() {
        if index > 0 {
            steps.push((time, spread.counts[index - 1] as f64));
        }
        steps.push((time, count as f64));
    }
    steps
}

fn draw_count_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spread: &Band,
    x_range: Range<f64>,
) -> Result<()> {
    let most = spread.counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let mut chart = ChartBuilder::on(area)
        .margin_left(16)
        .margin_right(16)
        .margin_bottom(8)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range, 0.0..1.15 * most)
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .y_desc("trajectories")
        .axis_desc_style((FONT_FAMILY, LABEL_SIZE))
        .label_style((FONT_FAMILY, TICK_SIZE))
        .x_label_formatter(&|x| format_number(*x))
        .y_label_formatter(&|y| format_number(*y))
        .y_labels(4)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_error)?;
    let style = RGBColor(70, 70, 70).stroke_width(2);
    chart
        .draw_series(LineSeries::new(count_steps(spread), style))
        .map_err(drawing_error)?
        .label("trajectories counted in the band")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT_FAMILY, TICK_SIZE))
        .draw()
        .map_err(drawing_error)
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn trajectory(name: &str, times: &[f64], values: &[f64]) -> Trajectory {
        Trajectory {
            source: PathBuf::from(format!("runs/{name}")),
            time_label: "time".to_string(),
            times: times.to_vec(),
            column_names: vec!["lift_force [kN]".to_string()],
            values: vec![values.to_vec()],
        }
    }

    #[test]
    fn lines_break_at_non_finite_values() {
        let runs = finite_runs(
            &[0.0, 1.0, 2.0, 3.0, 4.0],
            &[1.0, f64::NAN, 2.0, 3.0, f64::INFINITY],
        );
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
        assert!(finite_runs(&[0.0], &[f64::NAN]).is_empty());
    }

    #[test]
    fn one_trajectory_is_one_line() {
        let figure = single_series_figure(&trajectory("a.csv", &[0.0, 1.0], &[2.0, 3.0]), 0)
            .expect("figure");
        assert_eq!(figure.title, "a.csv: lift_force");
        assert_eq!(figure.x_label, "time [s]");
        assert_eq!(figure.y_label, "lift_force [kN]");
        assert_eq!(figure.lines, vec![vec![vec![(0.0, 2.0), (1.0, 3.0)]]]);
        assert!(figure.band.is_none());
        let empty = trajectory("b.csv", &[0.0], &[f64::NAN]);
        let message = format!(
            "{:#}",
            single_series_figure(&empty, 0).expect_err("nothing")
        );
        assert!(
            message.contains("runs/b.csv: column `lift_force [kN]` has no finite value"),
            "{message}"
        );
        assert!(single_series_figure(&empty, 1).is_err());
    }

    /// A constant column: the y axis is the value ± 5 % (2700 kN → 2565..2835), not empty.
    #[test]
    fn a_constant_column_gets_a_range_around_its_value() {
        let figure = single_series_figure(
            &trajectory("c.csv", &[0.0, 1.0, 2.0], &[2700.0, 2700.0, 2700.0]),
            0,
        )
        .expect("figure");
        let (x_range, y_range) = figure.ranges();
        assert_eq!(x_range, 0.0..2.0);
        assert!((y_range.start - 2565.0).abs() < 1e-9 && (y_range.end - 2835.0).abs() < 1e-9);
    }

    /// Three trajectories on 0..1, one of them on to 2 (11 rows each, so an 11-point grid
    /// 0, 0.2, ..., 2): 3 count up to t = 1, 1 from t = 1.2, and the drop is marked there.
    #[test]
    fn where_trajectories_end_the_count_drop_is_marked() {
        let trajectories: Vec<Trajectory> = (0..3)
            .map(|index| {
                let end = if index == 1 { 2.0 } else { 1.0 };
                let times: Vec<f64> = (0..=10).map(|step| end * f64::from(step) / 10.0).collect();
                let values: Vec<f64> = times.iter().map(|t| f64::from(index + 1) * t).collect();
                trajectory(&format!("sample-{index}.csv"), &times, &values)
            })
            .collect();
        let figure = ensemble_series_figure(&trajectories, 0).expect("figure");
        let spread = figure.band.as_ref().expect("band");
        assert_eq!(spread.counts, vec![3, 3, 3, 3, 3, 3, 1, 1, 1, 1, 1]);
        let drops: Vec<(usize, usize)> = figure
            .count_drops
            .iter()
            .map(|d| (d.before, d.after))
            .collect();
        assert_eq!(drops, vec![(3, 1)]);
        assert!((figure.count_drops[0].time - 1.2).abs() < 1e-12);
        // The strip's step line: 3 from 0 to 1.2, then 1.
        let steps = count_steps(spread);
        assert_eq!(steps.len(), 2 * 11 - 1);
        assert_eq!(
            (steps[10], steps[11].1, steps[12].1),
            ((1.0, 3.0), 3.0, 1.0)
        );
        assert!((steps[11].0 - 1.2).abs() < 1e-12);
        // Past the drop the band is y = 2t alone: median = low = high.
        assert!((spread.median[6] - 2.4).abs() < 1e-12 && (spread.low[6] - 2.4).abs() < 1e-12);
    }

    /// The band of the ensemble is the band module's, on a grid as long as the longest
    /// trajectory; the thin lines stop at [`MAX_THIN_LINES`].
    #[test]
    fn many_trajectories_get_a_band_and_at_most_fifty_lines() {
        let times = [0.0, 0.5, 1.0];
        let trajectories: Vec<Trajectory> = (0..60)
            .map(|index| {
                let slope = index as f64;
                trajectory(
                    &format!("sample-{index:05}.csv"),
                    &times,
                    &times.map(|t| slope * t),
                )
            })
            .collect();
        let figure = ensemble_series_figure(&trajectories, 0).expect("figure");
        assert_eq!(figure.lines.len(), MAX_THIN_LINES);
        assert_eq!(
            figure.lines_label.as_deref(),
            Some("trajectories (50 of 60 drawn)")
        );
        assert_eq!(
            figure.title,
            "lift_force: 60 trajectories, median and 5 %–95 % band"
        );
        let spread = figure.band.expect("band");
        assert_eq!(spread.times, vec![0.0, 0.5, 1.0]);
        // Slopes 0..59 at t = 1: median 29.5; 5 %: h = 59 · 0.05 = 2.95 → 2.95.
        assert!((spread.median[2] - 29.5).abs() < 1e-12);
        assert!((spread.low[2] - 2.95).abs() < 1e-12);
        assert!((spread.high[2] - 56.05).abs() < 1e-12);
    }

    #[test]
    fn band_polygons_split_at_gaps() {
        let spread = Band {
            times: vec![0.0, 1.0, 2.0, 3.0],
            median: vec![1.0, 1.0, f64::NAN, 1.0],
            low: vec![0.0, 0.0, f64::NAN, 0.0],
            high: vec![2.0, 3.0, f64::NAN, 2.0],
            counts: vec![2, 2, 0, 2],
        };
        let polygons = band_polygons(&spread);
        assert_eq!(
            polygons,
            vec![
                vec![(0.0, 0.0), (1.0, 0.0), (1.0, 3.0), (0.0, 2.0)],
                vec![(3.0, 0.0), (3.0, 2.0)]
            ]
        );
    }
}
