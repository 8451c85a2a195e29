//! Several signals of a trajectory in one figure (`--y a,b,c`): signals in one unit share a
//! panel and a y axis, each in its colour with a legend; signals in different units go into
//! panels stacked over one time axis, as on an oscilloscope, rather than onto one axis whose
//! numbers would mean different things. A column whose header names no unit (a state) is
//! never assumed to share one, so it gets a panel of its own.
//!
//! With several trajectories every signal is drawn for each of them (at most
//! [`MAX_THIN_LINES`]) in the signal's colour.

use std::ops::Range;

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::event_marks::{EventMark, draw_event_marks, draw_event_names};
use super::figure::{
    Figure, LABEL_SIZE, PALETTE, TICK_SIZE, TITLE_SIZE, draw_legend, drawing_error, finite_extent,
    padded_range,
};
use super::font::FONT_FAMILY;
use super::names::strip_unit;
use super::series_plot::{MAX_THIN_LINES, file_name, finite_runs, time_label};
use super::text::{axis_label, format_number};
use super::trajectory::Trajectory;
use super::units::unit_of;

/// Panels one figure holds at most: more would leave each too flat to read.
pub const MAX_PANELS: usize = 4;

/// One signal as drawn: its lines for each trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// The column's name without its unit, for the legend.
    pub name: String,
    /// Index into [`PALETTE`].
    pub colour: usize,
    /// Per drawn trajectory, its runs of finite points `(x, y)`.
    pub lines: Vec<Vec<Vec<(f64, f64)>>>,
}

/// One y axis and the signals on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// `a, b [kN]`, or the column's header name.
    pub y_label: String,
    /// The values' extent with a margin (a constant signal gets a range around its value).
    pub y_range: Range<f64>,
    pub signals: Vec<Signal>,
}

/// Everything a several-signal plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalsFigure {
    pub title: String,
    pub x_label: String,
    /// The time axis, shared by all panels.
    pub x_range: Range<f64>,
    pub panels: Vec<Panel>,
    /// Event firings drawn across every panel.
    pub events: Vec<EventMark>,
}

/// The columns (indices into `columns`, full header names) by panel: those with the same
/// unit together, in the order their unit first appears; a column without a unit alone.
pub fn unit_groups(columns: &[String]) -> Vec<Vec<usize>> {
    let mut groups: Vec<(Option<&str>, Vec<usize>)> = Vec::new();
    for (index, column) in columns.iter().enumerate() {
        let unit = unit_of(column);
        match groups
            .iter_mut()
            .find(|(group_unit, _)| unit.is_some() && *group_unit == unit)
        {
            Some((_, members)) => members.push(index),
            None => groups.push((unit, vec![index])),
        }
    }
    groups.into_iter().map(|(_, members)| members).collect()
}

/// The y label of a panel of `members` (indices into `columns`).
fn panel_label(columns: &[String], members: &[usize]) -> String {
    match members {
        [single] => columns[*single].clone(),
        several => {
            let names: Vec<&str> = several
                .iter()
                .map(|&index| strip_unit(&columns[index]))
                .collect();
            axis_label(
                &names.join(", "),
                unit_of(&columns[several[0]]).unwrap_or(""),
            )
        }
    }
}

/// The figure of every column of `trajectories` (all read with the same columns), with
/// `events` drawn across it.
pub fn signals_figure(trajectories: &[Trajectory], events: &[EventMark]) -> Result<SignalsFigure> {
    let Some(first) = trajectories.first() else {
        bail!("no trajectory to plot");
    };
    let columns = &first.column_names;
    let groups = unit_groups(columns);
    if groups.len() > MAX_PANELS {
        let units: Vec<String> = columns
            .iter()
            .map(|column| match unit_of(column) {
                Some(unit) => format!("`{}` in [{unit}]", strip_unit(column)),
                None => format!("`{column}` without a unit"),
            })
            .collect();
        bail!(
            "--y asks for {} panels, one per unit ({}); at most {MAX_PANELS} fit one figure",
            groups.len(),
            units.join(", ")
        );
    }
    let drawn = &trajectories[..trajectories.len().min(MAX_THIN_LINES)];
    let mut panels = Vec::with_capacity(groups.len());
    let mut colour = 0;
    for members in &groups {
        let mut signals = Vec::with_capacity(members.len());
        for &column in members {
            let lines: Vec<Vec<Vec<(f64, f64)>>> = drawn
                .iter()
                .map(|trajectory| finite_runs(&trajectory.times, &trajectory.values[column]))
                .collect();
            if lines.iter().all(Vec::is_empty) {
                bail!(
                    "{}: column `{}` has no finite value to plot",
                    first.source.display(),
                    columns[column]
                );
            }
            signals.push(Signal {
                name: strip_unit(&columns[column]).to_string(),
                colour: colour % PALETTE.len(),
                lines,
            });
            colour += 1;
        }
        let (lo, hi) = finite_extent(
            signals
                .iter()
                .flat_map(|signal| signal.lines.iter().flatten().flatten())
                .map(|point| point.1),
        )
        .unwrap_or((0.0, 1.0));
        panels.push(Panel {
            y_label: panel_label(columns, members),
            y_range: padded_range(lo, hi, 0.05),
            signals,
        });
    }
    let (t_lo, t_hi) =
        finite_extent(drawn.iter().flat_map(|t| t.times.iter().copied())).unwrap_or((0.0, 1.0));
    let names: Vec<&str> = columns.iter().map(|column| strip_unit(column)).collect();
    let title = match trajectories {
        [single] => format!("{}: {}", file_name(single), names.join(", ")),
        several if several.len() > drawn.len() => format!(
            "{}: {} trajectories ({} drawn)",
            names.join(", "),
            several.len(),
            drawn.len()
        ),
        several => format!("{}: {} trajectories", names.join(", "), several.len()),
    };
    Ok(SignalsFigure {
        title,
        x_label: time_label(first),
        x_range: padded_range(t_lo, t_hi, 0.0),
        panels,
        events: events.to_vec(),
    })
}

/// Draw `signals` onto `chart`, each with a legend entry; `thin` for many trajectories.
pub fn draw_signals<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    signals: &[Signal],
) -> Result<()> {
    for signal in signals {
        let colour = PALETTE[signal.colour % PALETTE.len()];
        let style = if signal.lines.len() > 1 {
            colour.mix(0.6).stroke_width(1)
        } else {
            colour.stroke_width(2)
        };
        let legend_style = colour.stroke_width(2);
        for (index, run) in signal.lines.iter().flatten().enumerate() {
            // A line through one point draws nothing: a lone sample is a dot.
            if let [point] = run.as_slice() {
                chart
                    .draw_series(std::iter::once(Circle::new(*point, 3, colour.filled())))
                    .map_err(drawing_error)?;
            }
            let annotation = chart
                .draw_series(LineSeries::new(run.iter().copied(), style))
                .map_err(drawing_error)?;
            if index == 0 {
                annotation
                    .label(signal.name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], legend_style)
                    });
            }
        }
    }
    Ok(())
}

impl Figure for SignalsFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let body = root
            .titled(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .map_err(drawing_error)?;
        let areas = body.split_evenly((self.panels.len().max(1), 1));
        let last = self.panels.len().saturating_sub(1);
        for (index, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(if index == last { 48 } else { 24 })
                .y_label_area_size(80)
                .build_cartesian_2d(self.x_range.clone(), panel.y_range.clone())
                .map_err(drawing_error)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.y_label.as_str())
                .axis_desc_style((FONT_FAMILY, LABEL_SIZE))
                .label_style((FONT_FAMILY, TICK_SIZE))
                .x_label_formatter(&|x| format_number(*x))
                .y_label_formatter(&|y| format_number(*y))
                .y_labels(if self.panels.len() > 2 { 5 } else { 10 })
                .light_line_style(RGBColor(235, 235, 235));
            if index == last {
                mesh.x_desc(self.x_label.as_str());
            }
            mesh.draw().map_err(drawing_error)?;
            draw_event_marks(&mut chart, &self.events, &panel.y_range)?;
            draw_signals(&mut chart, &panel.signals)?;
            draw_legend(&mut chart)?;
            draw_event_names(&mut chart, &self.events, &self.x_range, &panel.y_range)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trajectory(columns: &[&str], times: &[f64], values: &[Vec<f64>]) -> Trajectory {
        Trajectory::of_columns(columns, times, values)
    }

    fn names(columns: &[&str]) -> Vec<String> {
        columns.iter().map(|c| c.to_string()).collect()
    }

    #[test]
    fn signals_of_one_unit_share_a_panel_and_unitless_ones_do_not() {
        let columns = names(&["a [kN]", "x [m]", "b [kN]", "lift", "der(lift)", "y [m]"]);
        assert_eq!(
            unit_groups(&columns),
            vec![vec![0, 2], vec![1, 5], vec![3], vec![4]]
        );
        assert_eq!(panel_label(&columns, &[0, 2]), "a, b [kN]");
        assert_eq!(panel_label(&columns, &[3]), "lift");
    }

    /// Two forces in kN and a height in m: two panels; the ranges are the values' extents
    /// with 5 % of their width on each side (forces −1..3 → −1.2..3.2), the time axis the
    /// times' extent (0..2); a constant height (4 m) gets ±5 % of its value, 3.8..4.2.
    #[test]
    fn panels_and_ranges_match_the_hand_values() {
        let run = trajectory(
            &["a [kN]", "h [m]", "b [kN]"],
            &[0.0, 1.0, 2.0],
            &[
                vec![0.0, 1.0, 3.0],
                vec![4.0, 4.0, 4.0],
                vec![-1.0, f64::NAN, 2.0],
            ],
        );
        let figure = signals_figure(&[run], &[]).expect("figure");
        assert_eq!(figure.title, "run.csv: a, h, b");
        assert_eq!(figure.x_range, 0.0..2.0);
        assert_eq!(figure.panels.len(), 2);
        let forces = &figure.panels[0];
        assert_eq!(forces.y_label, "a, b [kN]");
        assert!((forces.y_range.start + 1.2).abs() < 1e-12);
        assert!((forces.y_range.end - 3.2).abs() < 1e-12);
        let legend: Vec<(&str, usize)> = forces
            .signals
            .iter()
            .map(|s| (s.name.as_str(), s.colour))
            .collect();
        assert_eq!(legend, vec![("a", 0), ("b", 1)]);
        // The NaN breaks b's line in two.
        assert_eq!(
            forces.signals[1].lines,
            vec![vec![vec![(0.0, -1.0)], vec![(2.0, 2.0)]]]
        );
        let height = &figure.panels[1];
        assert_eq!(height.y_label, "h [m]");
        assert!((height.y_range.start - 3.8).abs() < 1e-12);
        assert!((height.y_range.end - 4.2).abs() < 1e-12);
        assert_eq!(height.signals[0].colour, 2);
    }

    #[test]
    fn too_many_units_and_empty_signals_are_refused() {
        let columns = ["a [kN]", "b [m]", "c [s]", "d [Pa]", "e"];
        let values = vec![vec![1.0]; 5];
        let run = trajectory(&columns, &[0.0], &values);
        let message = format!("{:#}", signals_figure(&[run], &[]).expect_err("5 panels"));
        assert!(
            message.contains("--y asks for 5 panels")
                && message.contains("`a` in [kN]")
                && message.contains("`e` without a unit"),
            "{message}"
        );
        let run = trajectory(&["a [kN]"], &[0.0, 1.0], &[vec![f64::NAN, f64::NAN]]);
        let message = format!("{:#}", signals_figure(&[run], &[]).expect_err("NaN"));
        assert!(
            message.contains("runs/run.csv: column `a [kN]` has no finite value"),
            "{message}"
        );
    }
}
