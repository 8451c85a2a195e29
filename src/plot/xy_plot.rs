//! x–y plots of a trajectory (`--x cargo_x --y cargo_z`): one signal against another, the
//! path the machine's point travels. When both are lengths the plot is drawn to scale — a
//! metre as long across as up — so that a crane's hook path has its true shape.
//!
//! Several `--y` columns share the y axis, so they must be in one unit. Events of the run
//! (`--events`) are marked on the path where the trajectory was at their times.

use std::ops::Range;

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::band::interpolate;
use super::event_marks::EventMark;
use super::figure::{
    Figure, PALETTE, TICK_SIZE, TITLE_SIZE, draw_axes, draw_legend, drawing_error, finite_extent,
    padded_range,
};
use super::font::FONT_FAMILY;
use super::names::strip_unit;
use super::series_plot::{MAX_THIN_LINES, file_name};
use super::signals_plot::{Signal, draw_signals};
use super::text::axis_label;
use super::trajectory::Trajectory;
use super::units::{metres_per, unit_of};

/// Margin around the data, a fraction of its width, on each side.
const MARGIN: f64 = 0.05;

/// Everything an x–y plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct XyFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// One per `--y` column, each with its lines `(x, y)` per trajectory.
    pub curves: Vec<Signal>,
    /// Smallest and largest finite x and y over all curves.
    pub x_extent: (f64, f64),
    pub y_extent: (f64, f64),
    /// Metres per x unit and per y unit when both are lengths: the plot is then to scale.
    pub to_scale: Option<(f64, f64)>,
    /// The events (of a single trajectory) at the point of the first curve they fired at.
    pub event_points: Vec<((f64, f64), EventMark)>,
}

/// The runs of consecutive samples where both `xs` and `ys` are finite, as points.
pub fn finite_pairs(xs: &[f64], ys: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&x, &y) in xs.iter().zip(ys) {
        if x.is_finite() && y.is_finite() {
            run.push((x, y));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// The figure of columns 1.. against column 0 of `trajectories` (all read with the same
/// columns), with `events` marked on the path of a single trajectory.
pub fn xy_figure(trajectories: &[Trajectory], events: &[EventMark]) -> Result<XyFigure> {
    let Some(first) = trajectories.first() else {
        bail!("no trajectory to plot");
    };
    let columns = &first.column_names;
    let Some((x_column, y_columns)) = columns.split_first() else {
        bail!("an x–y plot needs --x and --y columns");
    };
    if y_columns.is_empty() {
        bail!("an x–y plot needs a --y column besides --x `{x_column}`");
    }
    let y_unit = unit_of(&y_columns[0]);
    if y_columns.len() > 1 {
        let differs = y_columns[1..]
            .iter()
            .find(|column| y_unit.is_none() || unit_of(column) != y_unit);
        if let Some(other) = differs {
            let spell = |column: &str| match unit_of(column) {
                Some(unit) => format!("`{}` is in [{unit}]", strip_unit(column)),
                None => format!("`{column}` has no unit"),
            };
            bail!(
                "the --y columns of an x–y plot share one axis, so they need one unit: {}, {}",
                spell(&y_columns[0]),
                spell(other)
            );
        }
    }
    let drawn = &trajectories[..trajectories.len().min(MAX_THIN_LINES)];
    let mut curves = Vec::with_capacity(y_columns.len());
    for (offset, y_column) in y_columns.iter().enumerate() {
        let lines: Vec<Vec<Vec<(f64, f64)>>> = drawn
            .iter()
            .map(|trajectory| finite_pairs(&trajectory.values[0], &trajectory.values[offset + 1]))
            .collect();
        if lines.iter().all(Vec::is_empty) {
            bail!(
                "{}: no row has finite `{x_column}` and `{y_column}` to plot",
                first.source.display()
            );
        }
        curves.push(Signal {
            name: strip_unit(y_column).to_string(),
            colour: offset % PALETTE.len(),
            lines,
        });
    }
    let points = || {
        curves
            .iter()
            .flat_map(|c| c.lines.iter().flatten().flatten())
    };
    let x_extent = finite_extent(points().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let y_extent = finite_extent(points().map(|p| p.1)).unwrap_or((0.0, 1.0));
    let x_unit = unit_of(x_column).unwrap_or("");
    let y_unit = y_unit.unwrap_or("");
    let to_scale = metres_per(x_unit).zip(metres_per(y_unit));
    let event_points = match trajectories {
        [single] => events
            .iter()
            .filter_map(|mark| {
                let x = interpolate(&single.times, &single.values[0], mark.time)?;
                let y = interpolate(&single.times, &single.values[1], mark.time)?;
                (x.is_finite() && y.is_finite()).then(|| ((x, y), mark.clone()))
            })
            .collect(),
        _ => Vec::new(),
    };
    let y_names: Vec<&str> = y_columns.iter().map(|c| strip_unit(c)).collect();
    let what = format!("{} against {}", y_names.join(", "), strip_unit(x_column));
    let mut title = match trajectories {
        [single] => format!("{}: {what}", file_name(single)),
        several => format!("{what}: {} trajectories", several.len()),
    };
    if to_scale.is_some() {
        title.push_str(", to scale");
    }
    let y_label = match y_columns {
        [single] => single.clone(),
        _ => axis_label(&y_names.join(", "), y_unit),
    };
    Ok(XyFigure {
        title,
        x_label: x_column.clone(),
        y_label,
        curves,
        x_extent,
        y_extent,
        to_scale,
        event_points,
    })
}

/// Axis ranges holding `x` and `y` (extents, with the margin) such that one metre is as many
/// pixels across as up on a plotting area of `pixels` (width, height): the direction with
/// more metres per pixel decides, the other is widened about its centre. `scales` are metres
/// per unit of x and of y.
pub fn to_scale_ranges(
    x: (f64, f64),
    y: (f64, f64),
    scales: (f64, f64),
    pixels: (u32, u32),
) -> (Range<f64>, Range<f64>) {
    let x_range = padded_range(x.0, x.1, MARGIN);
    let y_range = padded_range(y.0, y.1, MARGIN);
    let (width, height) = (f64::from(pixels.0.max(1)), f64::from(pixels.1.max(1)));
    let x_metres = (x_range.end - x_range.start) * scales.0;
    let y_metres = (y_range.end - y_range.start) * scales.1;
    let metres_per_pixel = (x_metres / width).max(y_metres / height);
    if !(metres_per_pixel.is_finite() && metres_per_pixel > 0.0) {
        return (x_range, y_range);
    }
    let widen = |range: Range<f64>, units: f64| {
        let centre = 0.5 * range.start + 0.5 * range.end;
        (centre - 0.5 * units)..(centre + 0.5 * units)
    };
    (
        widen(x_range, metres_per_pixel * width / scales.0),
        widen(y_range, metres_per_pixel * height / scales.1),
    )
}

const X_LABEL_AREA: u32 = 48;
const Y_LABEL_AREA: u32 = 80;
const CHART_MARGIN: u32 = 16;

impl XyFigure {
    /// The axis ranges on a plotting area of `pixels`.
    pub fn ranges(&self, pixels: (u32, u32)) -> (Range<f64>, Range<f64>) {
        match self.to_scale {
            Some(scales) => to_scale_ranges(self.x_extent, self.y_extent, scales, pixels),
            None => (
                padded_range(self.x_extent.0, self.x_extent.1, MARGIN),
                padded_range(self.y_extent.0, self.y_extent.1, MARGIN),
            ),
        }
    }
}

impl Figure for XyFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let body = root
            .titled(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .map_err(drawing_error)?;
        let builder = || {
            let mut builder = ChartBuilder::on(&body);
            builder
                .margin(CHART_MARGIN)
                .x_label_area_size(X_LABEL_AREA)
                .y_label_area_size(Y_LABEL_AREA);
            builder
        };
        // Built once to learn the plotting area's size (building draws nothing), then with
        // the ranges that size asks for.
        let pixels = builder()
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(drawing_error)?
            .plotting_area()
            .dim_in_pixel();
        let (x_range, y_range) = self.ranges(pixels);
        let mut chart = builder()
            .build_cartesian_2d(x_range, y_range)
            .map_err(drawing_error)?;
        draw_axes(&mut chart, &self.x_label, &self.y_label)?;
        draw_signals(&mut chart, &self.curves)?;
        // Events at one place (a stop right after the event that ended the motion) would
        // write their names over each other; names step down in three rows.
        for (index, ((x, y), mark)) in self.event_points.iter().enumerate() {
            let row = (index % 3) as i32;
            let colour = PALETTE[mark.colour % PALETTE.len()];
            let style = TextStyle::from((FONT_FAMILY, TICK_SIZE).into_font()).color(&colour);
            let marker = EmptyElement::at((*x, *y))
                + Circle::new((0, 0), 4, colour.filled())
                + Text::new(
                    if mark.labelled {
                        mark.name.clone()
                    } else {
                        String::new()
                    },
                    (6, -6 + 14 * row),
                    style,
                );
            chart
                .draw_series(std::iter::once(marker))
                .map_err(drawing_error)?;
        }
        draw_legend(&mut chart)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trajectory(columns: &[&str], times: &[f64], values: &[Vec<f64>]) -> Trajectory {
        Trajectory::of_columns(columns, times, values)
    }

    /// x 0..10 m, y 0..1 m on 800 × 400 px. With the 5 % margins x spans −0.5..10.5 (11 m,
    /// 0.01375 m/px) and y −0.05..1.05 (1.1 m, 0.00275 m/px); x decides, so y is widened
    /// about 0.5 to 400 · 0.01375 = 5.5 m: −2.25..3.25.
    #[test]
    fn to_scale_ranges_match_the_hand_values() {
        let (x, y) = to_scale_ranges((0.0, 10.0), (0.0, 1.0), (1.0, 1.0), (800, 400));
        assert!((x.start + 0.5).abs() < 1e-12 && (x.end - 10.5).abs() < 1e-12);
        assert!((y.start + 2.25).abs() < 1e-12 && (y.end - 3.25).abs() < 1e-12);
        // The same path with y in mm: the y range is the same length in mm.
        let (_, y_mm) = to_scale_ranges((0.0, 10.0), (0.0, 1000.0), (1.0, 1e-3), (800, 400));
        assert!((y_mm.start + 2250.0).abs() < 1e-9 && (y_mm.end - 3250.0).abs() < 1e-9);
        // A tall path: y decides. y 0..10 m → −0.5..10.5 on 400 px = 0.0275 m/px; x 0..1 m
        // is widened about 0.5 to 800 · 0.0275 = 22 m: −10.5..11.5.
        let (x, _) = to_scale_ranges((0.0, 1.0), (0.0, 10.0), (1.0, 1.0), (800, 400));
        assert!((x.start + 10.5).abs() < 1e-12 && (x.end - 11.5).abs() < 1e-12);
    }

    #[test]
    fn lengths_are_drawn_to_scale_and_events_sit_on_the_path() {
        let run = trajectory(
            &["cargo_x [m]", "cargo_z [m]"],
            &[0.0, 1.0, 2.0],
            &[vec![0.0, 2.0, 4.0], vec![1.0, 3.0, f64::NAN]],
        );
        let event = EventMark {
            time: 0.5,
            name: "release".to_string(),
            colour: 0,
            labelled: true,
        };
        let figure = xy_figure(&[run], &[event]).expect("figure");
        assert_eq!(figure.title, "run.csv: cargo_z against cargo_x, to scale");
        assert_eq!(figure.to_scale, Some((1.0, 1.0)));
        assert_eq!(
            figure.curves[0].lines,
            vec![vec![vec![(0.0, 1.0), (2.0, 3.0)]]]
        );
        assert_eq!((figure.x_extent, figure.y_extent), ((0.0, 2.0), (1.0, 3.0)));
        // At t = 0.5, halfway between the first two rows: (1, 2).
        assert_eq!(figure.event_points.len(), 1);
        assert_eq!(figure.event_points[0].0, (1.0, 2.0));
    }

    #[test]
    fn a_force_against_a_length_is_not_to_scale_and_mixed_units_are_refused() {
        let run = trajectory(
            &["stroke [mm]", "force [kN]", "p [bar]"],
            &[0.0, 1.0],
            &[vec![0.0, 1.0], vec![5.0, 6.0], vec![1.0, 2.0]],
        );
        let mut single = run.clone();
        single.column_names.truncate(2);
        single.values.truncate(2);
        let figure = xy_figure(&[single], &[]).expect("figure");
        assert_eq!(figure.to_scale, None);
        assert_eq!(figure.y_label, "force [kN]");
        let message = format!("{:#}", xy_figure(&[run], &[]).expect_err("two units"));
        assert!(
            message.contains("need one unit: `force` is in [kN], `p` is in [bar]"),
            "{message}"
        );
    }
}
