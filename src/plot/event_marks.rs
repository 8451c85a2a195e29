//! Event markers on time series: the event log of a run (`emtm run --events FILE`) read back,
//! and drawn as a dashed vertical line per firing with the event's name at its top.
//!
//! The log's columns are `seq,time,round,event,...` (see `crate::event_log`); only the time
//! and the name are used. Each distinct event keeps one colour in every plot. Past
//! [`MAX_LABELLED_FIRINGS`] firings only the first firing of each event is labelled, so that
//! names stay readable; every firing still gets its line.

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::csv_records::records;
use super::figure::{PALETTE, TICK_SIZE, drawing_error};
use super::font::FONT_FAMILY;

/// The columns an event log starts with.
const EVENT_LOG_COLUMNS: [&str; 4] = ["seq", "time", "round", "event"];

/// Firings labelled by name at most; beyond, each event's first firing only.
pub const MAX_LABELLED_FIRINGS: usize = 24;

/// One event firing.
#[derive(Clone, Debug, PartialEq)]
pub struct EventMark {
    /// When it fired, s.
    pub time: f64,
    /// The event's name.
    pub name: String,
    /// Its colour, an index into [`PALETTE`] (the order in which the events first fired).
    pub colour: usize,
    /// Whether its name is written at the line.
    pub labelled: bool,
}

/// Whether a header line is an event log's.
pub fn is_event_log_header(fields: &[String]) -> bool {
    fields.len() >= EVENT_LOG_COLUMNS.len()
        && fields
            .iter()
            .zip(EVENT_LOG_COLUMNS)
            .all(|(field, expected)| field.trim() == expected)
}

/// The firings of the event log `text`; `source` names the file in errors.
pub fn parse_event_log(text: &str, source: &Path) -> Result<Vec<EventMark>> {
    let rows = records(text).map_err(|line| {
        anyhow::anyhow!("{}:{line}: a quoted field is not closed", source.display())
    })?;
    let Some((header, rows)) = rows.split_first() else {
        bail!("{} is empty, not an event log", source.display());
    };
    if !is_event_log_header(&header.fields) {
        bail!(
            "{}: the header starts `{}`, not `{}`: not an emtm event log (`emtm run --events`)",
            source.display(),
            header.fields.join(","),
            EVENT_LOG_COLUMNS.join(",")
        );
    }
    let mut marks: Vec<EventMark> = Vec::with_capacity(rows.len());
    let mut names: Vec<&str> = Vec::new();
    for row in rows {
        let (Some(time), Some(name)) = (row.fields.get(1), row.fields.get(3)) else {
            bail!(
                "{}:{}: {} fields, an event row has at least {}",
                source.display(),
                row.line,
                row.fields.len(),
                EVENT_LOG_COLUMNS.len()
            );
        };
        let time: f64 = time.trim().parse().map_err(|_| {
            anyhow::anyhow!(
                "{}:{}: `{}` in column `time` is not a number",
                source.display(),
                row.line,
                time.trim()
            )
        })?;
        if !time.is_finite() {
            bail!("{}:{}: the time is {time}", source.display(), row.line);
        }
        let colour = match names.iter().position(|known| *known == name.as_str()) {
            Some(index) => index,
            None => {
                names.push(name);
                names.len() - 1
            }
        };
        marks.push(EventMark {
            time,
            name: name.clone(),
            colour: colour % PALETTE.len(),
            labelled: true,
        });
    }
    Ok(marks)
}

/// The firings inside `span` (the plotted times), labelled as the module doc says, and how
/// many fell outside it.
pub fn marks_in_span(marks: &[EventMark], span: (f64, f64)) -> (Vec<EventMark>, usize) {
    let mut inside: Vec<EventMark> = marks
        .iter()
        .filter(|mark| (span.0..=span.1).contains(&mark.time))
        .cloned()
        .collect();
    let n_outside = marks.len() - inside.len();
    if inside.len() > MAX_LABELLED_FIRINGS {
        let mut seen: Vec<String> = Vec::new();
        for mark in &mut inside {
            mark.labelled = !seen.contains(&mark.name);
            if mark.labelled {
                seen.push(mark.name.clone());
            }
        }
    }
    (inside, n_outside)
}

/// Draw `marks` as dashed lines over the whole height `y_range` of `chart`, under the data.
pub fn draw_event_marks<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    marks: &[EventMark],
    y_range: &Range<f64>,
) -> Result<()> {
    for mark in marks {
        let colour = PALETTE[mark.colour % PALETTE.len()];
        chart
            .draw_series(DashedLineSeries::new(
                [(mark.time, y_range.start), (mark.time, y_range.end)],
                6,
                4,
                colour.mix(0.8).stroke_width(1),
            ))
            .map_err(drawing_error)?;
    }
    Ok(())
}

/// Write the names of the labelled `marks` near the top of `chart`, stepped down in three
/// rows so that neighbours do not overwrite each other; drawn last, over the legend, since
/// an event's name matters more than the legend box it may fall on.
pub fn draw_event_names<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    marks: &[EventMark],
    x_range: &Range<f64>,
    y_range: &Range<f64>,
) -> Result<()> {
    let height = y_range.end - y_range.start;
    // Names of events in the last fifth of the axis go left of their line, so they stay in.
    let right_side = x_range.start + 0.8 * (x_range.end - x_range.start);
    for (index, mark) in marks.iter().enumerate().filter(|(_, mark)| mark.labelled) {
        let colour = PALETTE[mark.colour % PALETTE.len()];
        let row = (index % 3) as f64;
        let y = y_range.end - height * (0.02 + 0.05 * row);
        let mut style = TextStyle::from((FONT_FAMILY, TICK_SIZE).into_font()).color(&colour);
        let mut offset = (4, 0);
        if mark.time > right_side {
            style = style.pos(Pos::new(HPos::Right, VPos::Top));
            offset = (-4, 0);
        }
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((mark.time, y)) + Text::new(mark.name.clone(), offset, style),
            ))
            .map_err(drawing_error)?;
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The layout `emtm run --events` writes (header and the quoting of its fields).
    pub(crate) const LOG: &str = "seq,time,round,event,cause,values,before,after,reinit,log,stop,warning\n\
0,0.5,1,lift_up,time,,spool=lock,spool=extend,,,,\n\
1,2.407945608654677,1,low,falling,\"x = 0.3 m; x_low = 0.3 m\",pump=idle,pump=filling,,\"a, b\",,\n\
2,3,1,lift_up,time,,,,,,,\n";

    #[test]
    fn an_event_log_reads_as_times_and_names() {
        let marks = parse_event_log(LOG, Path::new("events.csv")).expect("parses");
        let read: Vec<(f64, &str, usize)> = marks
            .iter()
            .map(|mark| (mark.time, mark.name.as_str(), mark.colour))
            .collect();
        assert_eq!(
            read,
            vec![
                (0.5, "lift_up", 0),
                (2.407945608654677, "low", 1),
                (3.0, "lift_up", 0)
            ]
        );
    }

    #[test]
    fn bad_event_logs_name_the_file_and_line() {
        let cases = [
            ("", "ev.csv is empty, not an event log"),
            (
                "time,x [m]\n0,1\n",
                "ev.csv: the header starts `time,x [m]`",
            ),
            (
                "seq,time,round,event\n0,soon,1,a\n",
                "ev.csv:2: `soon` in column `time`",
            ),
            ("seq,time,round,event\n0,1\n", "ev.csv:2: 2 fields"),
            (
                "seq,time,round,event\n0,inf,1,a\n",
                "ev.csv:2: the time is inf",
            ),
            (
                "seq,time,round,event\n0,1,1,\"a\n",
                "ev.csv:2: a quoted field is not closed",
            ),
        ];
        for (text, expected) in cases {
            let message = format!(
                "{:#}",
                parse_event_log(text, Path::new("ev.csv")).expect_err(text)
            );
            assert!(message.contains(expected), "{text:?}: {message}");
        }
        assert!(
            parse_event_log("seq,time,round,event\n", Path::new("ev.csv"))
                .expect("header only")
                .is_empty()
        );
    }

    #[test]
    fn only_firings_in_the_span_are_kept_and_crowds_label_first_firings() {
        let marks = parse_event_log(LOG, Path::new("events.csv")).expect("parses");
        let (inside, n_outside) = marks_in_span(&marks, (0.0, 2.5));
        assert_eq!(n_outside, 1);
        assert_eq!(inside.len(), 2);
        assert!(inside.iter().all(|mark| mark.labelled));

        let crowd: Vec<EventMark> = (0..30)
            .map(|index| EventMark {
                time: f64::from(index),
                name: if index % 2 == 0 { "a" } else { "b" }.to_string(),
                colour: (index % 2) as usize,
                labelled: true,
            })
            .collect();
        let (inside, _) = marks_in_span(&crowd, (0.0, 100.0));
        let labelled: Vec<f64> = inside
            .iter()
            .filter(|mark| mark.labelled)
            .map(|mark| mark.time)
            .collect();
        assert_eq!(labelled, vec![0.0, 1.0]);
    }
}
