//! Writing the trajectory while it is computed: an [`Observer`] that evaluates the model's
//! outputs at each sample and writes the row at once — to CSV, so an interrupted or failed
//! run keeps every row computed so far, or to Parquet ([`crate::columnar`]), whose row
//! groups are written as they fill and whose footer is written when the run ends (also when
//! it fails), or only the columns `--columns` chose.
//!
//! The format is `emtm_runtime::output::csv`'s (its `write_header` and `write_row`), so for a
//! model without discrete variables or events the file is byte for byte what `write_solution`
//! writes for the recorded solution. A model with a time diagram gets two more kinds of
//! columns after the outputs: `segment` (the number of event instants passed; each instant
//! has two rows of the same time, before and after) and one per discrete variable (an enum's
//! variant index, an integer, or 0/1; the header spells out an enum's coding).

use std::io::{self, BufWriter, Write};
use std::time::{Duration, Instant};

use emtm_compiler::compiled::CompiledModel;
use emtm_compiler::pipeline::System;
use emtm_runtime::events::EventRecord;
use emtm_runtime::model::Model;
use emtm_runtime::output::csv::{write_header, write_row};
use emtm_runtime::output::{Observer, Sample};

use crate::columnar::{ColumnSpec, Kind, TableWriter};
use crate::columns::Column;
use crate::event_log::EventLog;

/// Rows reach the destination at least this often while a run lasts.
const FLUSH_INTERVAL: Duration = Duration::from_millis(500);

/// Large enough for any row, so the buffer only ever hands whole rows to the destination.
const BUFFER_BYTES: usize = 1 << 16;

/// The columns besides `time` and `y`, computed with each sample's prepared parameters
/// (they change with the model's modes).
pub struct Columns<'m> {
    pub model: &'m CompiledModel,
    /// Append kinetic and potential energy.
    pub energy: bool,
}

impl Columns<'_> {
    /// Whether rows carry the segment and discrete columns.
    pub fn has_time_diagram(&self) -> bool {
        !self.model.discrete_vars().is_empty() || !self.model.events().is_empty()
    }
}

/// Every column after `time` of a trajectory of `system` (with the energies if `energy`), in
/// the order of a full row: the entries of y (in SI), the outputs (in their declared units),
/// the energies, then, for a model with a time diagram, `segment` and the discrete variables.
pub fn all_columns(system: &System, energy: bool) -> Vec<Column> {
    let mut list: Vec<Column> = system
        .y_names()
        .iter()
        .zip(system.y_dims())
        .map(|(name, dim)| Column::real(name, name, Some(dim.unit_syntax())))
        .collect();
    for o in &system.outputs {
        let header = match &o.unit_text {
            Some(u) => format!("{} [{u}]", o.name),
            None => o.name.clone(),
        };
        let unit = o.unit_text.clone().unwrap_or_else(|| o.dim.unit_syntax());
        list.push(Column::real(&o.name, &header, Some(unit)));
    }
    if energy {
        for name in ["kinetic_energy", "potential_energy"] {
            list.push(Column::real(name, &format!("{name} [J]"), Some("J".into())));
        }
    }
    list.extend(time_diagram_columns(system));
    list
}

/// The columns after the outputs (and energies): `segment`, then the discrete variables.
fn time_diagram_columns(system: &System) -> Vec<Column> {
    // As [`Columns::has_time_diagram`] says of the model compiled from `system`.
    if system.discretes.is_empty() && system.events.is_empty() {
        return Vec::new();
    }
    let mut list = vec![Column {
        integer: true,
        ..Column::real("segment", "segment", None)
    }];
    for var in &system.discretes {
        list.push(match &var.kind {
            emtm_runtime::model::hybrid::DiscreteKind::Enum { variants, .. } => {
                let coding: Vec<String> = variants
                    .iter()
                    .enumerate()
                    .map(|(index, name)| format!("{name}={index}"))
                    .collect();
                let coding = coding.join(" ");
                Column {
                    coding: Some(coding.clone()),
                    ..Column::real(&var.name, &format!("{} [{coding}]", var.name), None)
                }
            }
            _ => Column::real(&var.name, &var.name, None),
        });
    }
    list
}

/// Where a trajectory's rows go.
pub enum Sink<'w> {
    /// Nowhere: the rows are counted.
    None,
    Csv(Box<dyn Write + 'w>),
    /// A Parquet file, with the schema metadata to give it.
    Parquet(std::fs::File, Vec<(String, String)>),
}

enum Out<'w> {
    Csv(BufWriter<Box<dyn Write + 'w>>),
    Parquet(Box<TableWriter<std::fs::File>>),
}

/// Counts the samples and, with a destination, writes each as a CSV row.
pub struct CsvStream<'m, 'w> {
    columns: Columns<'m>,
    out: Option<Out<'w>>,
    /// The columns written (indices into a full row after `time`), when not all are.
    selection: Option<Vec<usize>>,
    /// The full row after `time`, when only some of it is written.
    full: Vec<f64>,
    /// The model's outputs (and energies) at the current sample.
    values: Vec<f64>,
    /// The current row, formatted before it enters the buffer.
    row: Vec<u8>,
    n_rows: u64,
    last_time: Option<f64>,
    last_flush: Instant,
    /// The first write error; nothing is written after it.
    error: Option<io::Error>,
    /// Per output column: how many rows held NaN or an infinity, and the first such time.
    non_finite: Vec<(u64, f64)>,
    /// Per state: the largest magnitude in any row (NaN rows aside).
    peaks: Vec<f64>,
    /// `--events FILE`, written as events fire.
    events: Option<EventLog<'w>>,
    events_error: Option<io::Error>,
}

/// An output column that was not always a finite number.
pub struct NonFiniteOutput {
    pub column: usize,
    pub n_rows: u64,
    pub first_time: f64,
}

impl<'m, 'w> CsvStream<'m, 'w> {
    /// A stream to `sink` of the columns `list` (all of [`Columns::all`]), or those of them
    /// `selection` names, after writing the header.
    pub fn new(
        columns: Columns<'m>,
        sink: Sink<'w>,
        list: &[Column],
        selection: Option<Vec<usize>>,
    ) -> io::Result<Self> {
        let written: Vec<&Column> = match &selection {
            Some(indices) => indices.iter().map(|&i| &list[i]).collect(),
            None => list.iter().collect(),
        };
        let out = match sink {
            Sink::None => None,
            Sink::Csv(w) => {
                let mut w = BufWriter::with_capacity(BUFFER_BYTES, w);
                let headers: Vec<String> = written.iter().map(|c| c.header.clone()).collect();
                write_header(&mut w, &[], &headers)?;
                w.flush()?;
                Some(Out::Csv(w))
            }
            Sink::Parquet(file, metadata) => {
                let mut specs = vec![ColumnSpec::new("time", Kind::Real, Some("s".into()))];
                specs.extend(written.iter().map(|c| {
                    let kind = if c.integer { Kind::Integer } else { Kind::Real };
                    let mut spec = ColumnSpec::new(&c.name, kind, c.unit.clone());
                    if let Some(coding) = &c.coding {
                        spec.metadata.push(("coding".into(), coding.clone()));
                    }
                    spec
                }));
                Some(Out::Parquet(Box::new(TableWriter::new(
                    file, &specs, &metadata,
                )?)))
            }
        };
        let n_y = columns.model.dims().n_y();
        Ok(CsvStream {
            columns,
            out,
            selection,
            full: Vec::new(),
            values: Vec::new(),
            row: Vec::new(),
            n_rows: 0,
            last_time: None,
            last_flush: Instant::now(),
            error: None,
            non_finite: Vec::new(),
            peaks: vec![0.0; n_y],
            events: None,
            events_error: None,
        })
    }

    /// Also write every event firing to `log`.
    pub fn with_event_log(mut self, log: EventLog<'w>) -> Self {
        self.events = Some(log);
        self
    }

    /// Samples seen (written, unless a write failed).
    pub fn n_rows(&self) -> u64 {
        self.n_rows
    }

    /// The time of the last sample.
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    /// The largest magnitude of each state over the rows.
    pub fn state_peaks(&self) -> &[f64] {
        &self.peaks
    }

    /// The output columns that were NaN or infinite in some row, in column order.
    pub fn non_finite_outputs(&self) -> impl Iterator<Item = NonFiniteOutput> + '_ {
        self.non_finite
            .iter()
            .enumerate()
            .filter(|(_, (n_rows, _))| *n_rows > 0)
            .map(|(column, &(n_rows, first_time))| NonFiniteOutput {
                column,
                n_rows,
                first_time,
            })
    }

    /// Flush what is buffered; the first write error of the trajectory, if any, and the
    /// first of the event log.
    pub fn finish(mut self) -> (io::Result<()>, io::Result<()>) {
        let events = match (self.events_error.take(), self.events.take()) {
            (Some(error), _) => Err(error),
            (None, Some(log)) => log.finish(),
            (None, None) => Ok(()),
        };
        if let Some(error) = self.error.take() {
            return (Err(error), events);
        }
        let rows = match self.out.take() {
            Some(Out::Csv(mut w)) => w.flush(),
            Some(Out::Parquet(table)) => table.finish().map(drop),
            None => Ok(()),
        };
        (rows, events)
    }

    fn watch_peaks(&mut self, y: &[f64]) {
        for (peak, value) in self.peaks.iter_mut().zip(y) {
            // `max` keeps the peak where the value is NaN.
            *peak = peak.max(value.abs());
        }
    }

    fn write(&mut self, sample: &Sample<'_>) -> io::Result<()> {
        let Some(out) = &mut self.out else {
            return Ok(());
        };
        let Columns { model, energy } = self.columns;
        let (t, y, params) = (sample.t, sample.y, sample.params);
        self.values.clear();
        self.values.resize(model.dims().n_outputs, 0.0);
        model.eval_outputs(t, y, params, &mut self.values);
        // Outputs are reported in their declared units.
        for (value, scale) in self.values.iter_mut().zip(&model.output_scales) {
            *value /= scale;
        }
        if energy {
            let (kinetic, potential) = model.energy(t, y, params);
            self.values.push(kinetic);
            self.values.push(potential);
        }
        let n_checked = self.values.len();
        if self.columns.has_time_diagram() {
            self.values.push(sample.segment as f64);
            self.values.extend_from_slice(sample.discrete);
        }
        self.non_finite.resize(n_checked, (0, f64::NAN));
        for (value, (n_rows, first_time)) in self.values.iter().zip(&mut self.non_finite) {
            if !value.is_finite() {
                if *n_rows == 0 {
                    *first_time = t;
                }
                *n_rows += 1;
            }
        }
        let (y, values): (&[f64], &[f64]) = match &self.selection {
            None => (y, &self.values),
            Some(indices) => {
                let n_y = y.len();
                let values = &self.values;
                self.full.clear();
                self.full.extend(indices.iter().map(
                    |&i| {
                        if i < n_y { y[i] } else { values[i - n_y] }
                    },
                ));
                (&[], &self.full)
            }
        };
        match out {
            Out::Csv(out) => {
                self.row.clear();
                write_row(&mut self.row, t, y, values)?;
                // One `write_all` per whole row: the buffer passes on only complete rows.
                out.write_all(&self.row)?;
                if self.last_flush.elapsed() >= FLUSH_INTERVAL {
                    out.flush()?;
                    self.last_flush = Instant::now();
                }
            }
            Out::Parquet(table) => {
                table.real(0, t);
                for (column, &value) in y.iter().chain(values).enumerate() {
                    table.real(column + 1, value);
                }
                table.end_row()?;
            }
        }
        Ok(())
    }
}

impl Observer for CsvStream<'_, '_> {
    fn event(&mut self, record: &EventRecord) {
        if self.events_error.is_some() {
            return;
        }
        if let Some(log) = &mut self.events
            && let Err(error) = log.write(record)
        {
            self.events_error = Some(error);
        }
    }

    fn step_end(&mut self, _t: f64, y: &[f64]) {
        self.watch_peaks(y);
    }

    fn record(&mut self, sample: &Sample<'_>) {
        self.n_rows += 1;
        self.last_time = Some(sample.t);
        self.watch_peaks(sample.y);
        if self.error.is_some() {
            return;
        }
        if let Err(error) = self.write(sample) {
            self.error = Some(error);
        }
    }
}
