//! Writing the trajectory while it is computed: an [`Observer`] that evaluates the model's
//! outputs at each sample and writes the CSV row at once, so an interrupted or failed run keeps
//! every row computed so far.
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
use emtm_runtime::events::EventRecord;
use emtm_runtime::model::Model;
use emtm_runtime::output::csv::{write_header, write_row};
use emtm_runtime::output::{Observer, Sample};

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

    /// Names of the columns after the outputs (and energies): `segment`, then the discrete
    /// variables.
    pub fn time_diagram_names(&self) -> Vec<String> {
        if !self.has_time_diagram() {
            return Vec::new();
        }
        let mut names = vec!["segment".to_string()];
        for var in self.model.discrete_vars() {
            names.push(match &var.kind {
                emtm_runtime::model::hybrid::DiscreteKind::Enum { variants, .. } => {
                    let coding: Vec<String> = variants
                        .iter()
                        .enumerate()
                        .map(|(index, name)| format!("{name}={index}"))
                        .collect();
                    format!("{} [{}]", var.name, coding.join(" "))
                }
                _ => var.name.clone(),
            });
        }
        names
    }
}

/// Counts the samples and, with a destination, writes each as a CSV row.
pub struct CsvStream<'m, 'w> {
    columns: Columns<'m>,
    out: Option<BufWriter<Box<dyn Write + 'w>>>,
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
    /// A stream to `out` (`None`: count only), after writing the header.
    pub fn new(
        columns: Columns<'m>,
        out: Option<Box<dyn Write + 'w>>,
        y_names: &[String],
        output_names: &[String],
    ) -> io::Result<Self> {
        let mut out = out.map(|w| BufWriter::with_capacity(BUFFER_BYTES, w));
        if let Some(w) = &mut out {
            write_header(w, y_names, output_names)?;
            w.flush()?;
        }
        Ok(CsvStream {
            columns,
            out,
            values: Vec::new(),
            row: Vec::new(),
            n_rows: 0,
            last_time: None,
            last_flush: Instant::now(),
            error: None,
            non_finite: Vec::new(),
            peaks: vec![0.0; y_names.len()],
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
        let rows = match &mut self.out {
            Some(w) => w.flush(),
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
        self.row.clear();
        write_row(&mut self.row, t, y, &self.values)?;
        // One `write_all` per whole row: the buffer passes on only complete rows.
        out.write_all(&self.row)?;
        if self.last_flush.elapsed() >= FLUSH_INTERVAL {
            out.flush()?;
            self.last_flush = Instant::now();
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
