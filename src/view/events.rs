//! The event log `emtm run --events FILE` writes, read back for the timeline: each firing's
//! time, event name and what it logged, warned or stopped with.

use std::path::Path;

use anyhow::{Result, bail};
use serde::Serialize;

use crate::plot::trajectory::split_record;

/// One firing, as the page shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mark {
    pub time: f64,
    pub event: String,
    /// The log, warning or stop text, if any.
    pub text: String,
}

/// The firings in `text` (the file `source`), checked against the log's header.
pub fn parse(text: &str, source: &Path) -> Result<Vec<Mark>> {
    let shown = source.display();
    let mut lines = text.lines().enumerate();
    let Some((_, first)) = lines.next() else {
        bail!("{shown} is empty, not an event log (`emtm run --events FILE` writes one)");
    };
    let header = split_record(first.trim_end_matches('\r'))
        .map_err(|problem| anyhow::anyhow!("{shown}: header: {problem}"))?;
    let column = |name: &str| header.iter().position(|h| h == name);
    let (Some(time), Some(event)) = (column("time"), column("event")) else {
        bail!(
            "{shown} is not an event log of `emtm run --events`: its header lacks `time` or `event` (it is `{}`)",
            first.trim_end()
        );
    };
    let texts: Vec<usize> = ["log", "warning", "stop"]
        .iter()
        .filter_map(|name| column(name))
        .collect();
    let mut marks = Vec::new();
    for (index, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        let line_number = index + 1;
        let fields = split_record(line)
            .map_err(|problem| anyhow::anyhow!("{shown}:{line_number}: {problem}"))?;
        if fields.len() != header.len() {
            bail!(
                "{shown}:{line_number}: {} fields, the header has {}",
                fields.len(),
                header.len()
            );
        }
        let value: f64 = fields[time].trim().parse().map_err(|_| {
            anyhow::anyhow!(
                "{shown}:{line_number}: the time `{}` is not a number",
                fields[time]
            )
        })?;
        let text: Vec<&str> = texts
            .iter()
            .map(|&i| fields[i].as_str())
            .filter(|t| !t.is_empty())
            .collect();
        marks.push(Mark {
            time: value,
            event: fields[event].clone(),
            text: text.join("; "),
        });
    }
    Ok(marks)
}
