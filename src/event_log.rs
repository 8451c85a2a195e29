//! The event log of a run: one CSV row per event firing, written as the events happen (so a
//! failed run keeps the log up to the failure), and the per-event summary for the terminal.

use std::io::{self, BufWriter, Write};

use emtm_runtime::error::Number;
use emtm_runtime::events::{Cause, EventRecord, EventSummary};
use emtm_runtime::model::Model;
use emtm_runtime::model::hybrid::{Direction, DiscreteVar};

use crate::number::count;

/// The header of `--events FILE`.
/// `warning` comes last, so that the columns before it keep their places.
const HEADER: &str = "seq,time,round,event,cause,values,before,after,reinit,log,stop,warning\n";

/// Writes the rows of `--events FILE`.
pub struct EventLog<'w> {
    out: BufWriter<Box<dyn Write + 'w>>,
    /// Names of the entries of `y`, for `reinit` columns.
    y_names: Vec<String>,
    discrete: Vec<DiscreteVar>,
    /// Event names by index, for `after` causes.
    event_names: Vec<String>,
}

impl<'w> EventLog<'w> {
    pub fn new(out: Box<dyn Write + 'w>, model: &dyn Model) -> io::Result<Self> {
        let mut out = BufWriter::new(out);
        out.write_all(HEADER.as_bytes())?;
        Ok(EventLog {
            out,
            y_names: model.y_names(),
            discrete: model.discrete_vars().to_vec(),
            event_names: model.events().iter().map(|e| e.name.clone()).collect(),
        })
    }

    pub fn write(&mut self, record: &EventRecord) -> io::Result<()> {
        let cause = match record.cause {
            Cause::Time => "time".to_string(),
            Cause::After { after } => format!(
                "after {}",
                self.event_names.get(after).map_or("?", String::as_str)
            ),
            Cause::State { direction } => match direction {
                Direction::Rising => "rising".to_string(),
                Direction::Falling => "falling".to_string(),
                Direction::Both => "crossing".to_string(),
            },
            Cause::Guard => "condition".to_string(),
        };
        let values: Vec<String> = record
            .shown
            .iter()
            .map(|shown| {
                let unit = if shown.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", shown.unit)
                };
                format!("{} = {}{unit}", shown.label, Number(shown.value))
            })
            .collect();
        let modes = |values: &[f64]| -> String {
            let parts: Vec<String> = self
                .discrete
                .iter()
                .zip(values)
                .map(|(var, &value)| format!("{}={}", var.name, var.format_value(value)))
                .collect();
            parts.join(" ")
        };
        let reinits: Vec<String> = record
            .reinits
            .iter()
            .map(|change| {
                let name = self
                    .y_names
                    .get(change.y_index)
                    .cloned()
                    .unwrap_or_else(|| format!("y[{}]", change.y_index));
                format!(
                    "{name}: {} -> {}",
                    Number(change.before),
                    Number(change.after)
                )
            })
            .collect();
        let fields = [
            record.seq.to_string(),
            format!("{}", record.time),
            record.round.to_string(),
            record.name.clone(),
            cause,
            values.join("; "),
            modes(&record.discrete_before),
            modes(&record.discrete_after),
            reinits.join("; "),
            record.logs.join("; "),
            record.stop.clone().unwrap_or_default(),
            record.warnings.join("; "),
        ];
        let quoted: Vec<String> = fields.iter().map(|field| csv_field(field)).collect();
        writeln!(self.out, "{}", quoted.join(","))
    }

    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// RFC 4180 quoting, only where needed.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// One `warning:` line per `warn` action of an event that fired: its text, the event, how
/// often and when it fired. Printed whatever else the summary shows, since a violated limit
/// (a power balance, a load) must not go unseen.
pub fn warning_lines(summary: &EventSummary) -> Vec<String> {
    let mut lines = Vec::new();
    for event in summary.fired_warnings() {
        let (Some(first), Some(last)) = (event.first, event.last) else {
            continue;
        };
        let times = if event.n_fired == 1 {
            format!("at {} s", Number(first))
        } else {
            format!("first at {} s, last at {} s", Number(first), Number(last))
        };
        for text in &event.warnings {
            lines.push(format!(
                "warning: {text} (event {}: {}, {times})",
                event.name,
                count(event.n_fired, "time", "times")
            ));
        }
    }
    lines
}

/// The terminal's account of the events: a line per event that fired, in the order of their
/// first firings (events first firing at one instant in declaration order), the `when`
/// events that never fired, conditions that already held at the start, and the stop.
pub fn summary_lines(summary: &EventSummary) -> Vec<String> {
    let mut lines = Vec::new();
    let mut fired: Vec<_> = summary
        .events
        .iter()
        .filter(|e| e.first.is_some())
        .collect();
    // Stable: ties keep the declaration order.
    fired.sort_by(|a, b| {
        let (a, b) = (a.first.unwrap_or(f64::NAN), b.first.unwrap_or(f64::NAN));
        a.total_cmp(&b)
    });
    for event in fired {
        if let (Some(first), Some(last)) = (event.first, event.last) {
            let times = if event.n_fired == 1 {
                format!("at t = {} s", Number(first))
            } else {
                format!(
                    "first at t = {} s, last at {} s",
                    Number(first),
                    Number(last)
                )
            };
            lines.push(format!(
                "  event {}: {}, {times}",
                event.name,
                count(event.n_fired, "firing", "firings")
            ));
        }
    }
    for event in summary.held_at_start() {
        lines.push(format!(
            "info: the condition of event `{}` already held at the start; it fires only after \
             becoming false and true again",
            event.name
        ));
    }
    for event in summary.never_fired_state_events() {
        lines.push(format!("info: `when` event `{}` never fired", event.name));
    }
    if let Some(stop) = &summary.stop {
        let reason = if stop.reason.is_empty() {
            String::new()
        } else {
            format!(": {}", stop.reason)
        };
        lines.push(format!(
            "stopped by event `{}` at t = {} s{reason}",
            stop.name,
            Number(stop.time)
        ));
    }
    lines
}
