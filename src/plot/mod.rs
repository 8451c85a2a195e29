//! `emtm plot`: SVG or PNG plots of Monte-Carlo summaries and of trajectories, so that a run's
//! results can be looked at without another tool.
//!
//! Inputs, each recognised by what it is:
//! - a `summary.json` (`"format": "emtm-summary-1"`; a `.json` file, or any file that is not
//!   `.csv` and starts with `{`): per summary quantity `<name>.<ext>` and per factor
//!   `factor-<name>.<ext>`, the histogram as a density with the fitted laws, the mean and the
//!   exceedance thresholds; per rainflow matrix `rainflow-<name>.<ext>`;
//! - trajectory CSV files and directories of them (their `*.csv`, sorted by name): all taken
//!   together, per selected column `series-<column>.<ext>` (the column's name without unit),
//!   one line for one trajectory, else thin lines with median and 5 %–95 % band. Columns are
//!   `--columns` (full header names or names without unit) or by default the outputs with a
//!   unit (see `trajectory`); `--columns` does not apply to summaries. `--y a,b` puts several
//!   columns into one figure `series-a-b.<ext>` (`signals_plot`: a panel per unit), and
//!   `--x c --y a` draws a against c, `xy-a-vs-c.<ext>` (`xy_plot`: to scale for lengths);
//!   `--events FILE` marks the run's events (`event_marks`) on the plots of one trajectory;
//! - `samples.csv` tables (`samples_file`; recognised by their `sample,status` header): per
//!   pair, `scatter-<summary>-vs-<factor>.<ext>` with the Pearson correlation
//!   (`scatter_plot`), the pairs from `--x`/`--y` or from the summary beside the table;
//! - with `--exceedance`, per summary quantity also `exceedance-<name>.<ext>`
//!   (`exceedance_plot`).
//!
//! Every input is read and checked before anything is written, so a bad input (missing file,
//! JSON that is not a summary, unknown column) is an error naming the file, and leaves no
//! half set of plots. A single plot that cannot be drawn from valid input (a quantity with no
//! finite values, a column that is NaN throughout) is skipped with a `note:` on stderr. Each
//! file written is named on stderr; nothing goes to stdout. Text is laid out and rasterised
//! with a font compiled into the binary (see `font`), so no system font is needed.

mod band;
mod csv_records;
mod density;
mod event_marks;
mod exceedance;
mod exceedance_plot;
mod figure;
mod font;
pub(crate) mod names;
mod quantity_plot;
mod rainflow_plot;
mod samples_file;
mod scatter_plot;
mod series_plot;
mod signals_plot;
mod summary_file;
mod text;
pub(crate) mod trajectory;
mod units;
mod xy_plot;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};

use crate::cli::{PlotArgs, PlotFormat};
use csv_records::records;
use event_marks::{EventMark, is_event_log_header, marks_in_span, parse_event_log};
use exceedance_plot::exceedance_figure;
use figure::{Figure, write_figure};
use names::{FileNames, strip_unit};
use quantity_plot::{QuantityRole, missing_histogram, quantity_figure};
use rainflow_plot::rainflow_figure;
use samples_file::{
    SamplesTable, is_samples_header, parse_samples, scatter_pairs, sibling_summary, value_columns,
};
use scatter_plot::scatter_figure;
use series_plot::{ensemble_series_figure, single_series_figure};
use signals_plot::signals_figure;
use summary_file::{SummaryFile, looks_like_json, read_summary};
use trajectory::{
    Trajectory, csv_files_in, parse_header, parse_trajectory, read_text, select_columns,
};
use xy_plot::xy_figure;

/// The inputs, sorted by kind.
struct Inputs {
    /// Each summary with the file it came from.
    summaries: Vec<(PathBuf, SummaryFile)>,
    /// Trajectory files, in the order given (a directory's sorted by name).
    trajectory_files: Vec<PathBuf>,
    /// `samples.csv` tables, in the order given.
    samples_tables: Vec<PathBuf>,
}

/// The first line of `path`'s text, to tell its kind of table.
fn first_line(path: &Path) -> Result<String> {
    use std::io::BufRead;
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut line = String::new();
    std::io::BufReader::new(file)
        .read_line(&mut line)
        .with_context(|| format!("cannot read {}", path.display()))?;
    Ok(line)
}

/// A CSV input as a trajectory or a samples table, by its header; an event log given as an
/// input is refused with the option it belongs to.
fn classify_csv(path: &Path, inputs: &mut Inputs) -> Result<()> {
    let line = first_line(path)?;
    let header = records(line.trim_end())
        .ok()
        .and_then(|mut rows| (!rows.is_empty()).then(|| rows.swap_remove(0).fields))
        .unwrap_or_default();
    if is_samples_header(&header) {
        inputs.samples_tables.push(path.to_path_buf());
    } else if is_event_log_header(&header) {
        bail!(
            "{} is an event log: give it with --events to mark its events on the trajectory",
            path.display()
        );
    } else {
        inputs.trajectory_files.push(path.to_path_buf());
    }
    Ok(())
}

fn has_extension(path: &Path, extension: &str) -> bool {
    path.extension()
        .is_some_and(|found| found.eq_ignore_ascii_case(extension))
}

/// Sort `paths` into summaries (read and checked here) and trajectory files.
fn classify_inputs(paths: &[PathBuf]) -> Result<Inputs> {
    let mut inputs = Inputs {
        summaries: Vec::new(),
        trajectory_files: Vec::new(),
        samples_tables: Vec::new(),
    };
    for path in paths {
        let metadata =
            std::fs::metadata(path).with_context(|| format!("cannot read {}", path.display()))?;
        if metadata.is_dir() {
            inputs.trajectory_files.extend(csv_files_in(path)?);
        } else if has_extension(path, "json") {
            inputs.summaries.push((path.clone(), read_summary(path)?));
        } else if has_extension(path, "csv") {
            classify_csv(path, &mut inputs)?;
        } else {
            let bytes =
                std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
            if looks_like_json(&bytes) {
                inputs
                    .summaries
                    .push((path.clone(), summary_file::parse_summary(&bytes, path)?));
            } else {
                classify_csv(path, &mut inputs)?;
            }
        }
    }
    Ok(inputs)
}

/// Read every trajectory file, keeping the columns to plot: chosen on the first file, then
/// required of every other one.
fn read_trajectories(
    files: &[PathBuf],
    requested: &[String],
) -> Result<(Vec<Trajectory>, Vec<String>)> {
    let Some(first) = files.first() else {
        return Ok((Vec::new(), Vec::new()));
    };
    let first_text = read_text(first)?;
    let header = parse_header(&first_text, first)?;
    let columns = select_columns(&header, requested, first)?;
    let mut trajectories = Vec::with_capacity(files.len());
    trajectories.push(parse_trajectory(&first_text, first, &columns)?);
    drop(first_text);
    for file in &files[1..] {
        let text = read_text(file)?;
        trajectories.push(parse_trajectory(&text, file, &columns)?);
    }
    Ok((trajectories, columns))
}

/// Writes figures into the output directory, each under a name not used before in this run.
struct Writer<'a> {
    directory: &'a Path,
    format: PlotFormat,
    names: FileNames,
    n_written: usize,
}

impl Writer<'_> {
    fn extension(&self) -> &'static str {
        match self.format {
            PlotFormat::Svg => "svg",
            PlotFormat::Png => "png",
        }
    }

    fn write<F: Figure>(&mut self, figure: &F, prefix: &str, name: &str) -> Result<()> {
        let file_name = self.names.claim(prefix, name, self.extension());
        let path = self.directory.join(file_name);
        write_figure(figure, &path, self.format)?;
        eprintln!("{}", path.display());
        self.n_written += 1;
        Ok(())
    }
}

fn plot_summary(
    writer: &mut Writer<'_>,
    path: &Path,
    summary: &SummaryFile,
    with_exceedance: bool,
) -> Result<()> {
    let quantities = summary
        .summaries
        .iter()
        .map(|quantity| (quantity, QuantityRole::Summary, ""))
        .chain(
            summary
                .factors
                .iter()
                .map(|quantity| (quantity, QuantityRole::Factor, "factor-")),
        );
    for (quantity, role, prefix) in quantities {
        if let Some(reason) = missing_histogram(quantity) {
            eprintln!("note: {}: {reason}; not plotted", path.display());
            continue;
        }
        match quantity_figure(summary, quantity, role) {
            Ok(figure) => {
                for law in &figure.skipped_fits {
                    eprintln!(
                        "note: {}: `{}`: the fitted law `{law}` is not drawn (unknown law or parameters)",
                        path.display(),
                        quantity.name
                    );
                }
                writer.write(&figure, prefix, &quantity.name)?;
            }
            Err(error) => eprintln!("note: {}: {error:#}; not plotted", path.display()),
        }
        if with_exceedance && role == QuantityRole::Summary {
            match exceedance_figure(summary, quantity) {
                Ok(figure) => writer.write(&figure, "exceedance-", &quantity.name)?,
                Err(error) => eprintln!("note: {}: {error:#}; not plotted", path.display()),
            }
        }
    }
    for rainflow in &summary.rainflows {
        match rainflow_figure(summary, rainflow) {
            Ok(figure) => writer.write(&figure, "rainflow-", &rainflow.name)?,
            Err(error) => eprintln!("note: {}: {error:#}; not plotted", path.display()),
        }
    }
    Ok(())
}

/// How the trajectory columns are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SeriesLayout {
    /// One plot per column (`--columns`, or the default outputs).
    PerColumn,
    /// All columns in one figure against time (`--y`).
    Together,
    /// Columns 1.. against column 0 (`--x`, `--y`).
    AgainstX,
}

/// The firings of `events` inside the times of `trajectory`, with a note for the others.
fn events_on(trajectory: &Trajectory, events: &[EventMark], events_path: &Path) -> Vec<EventMark> {
    let (Some(&start), Some(&end)) = (trajectory.times.first(), trajectory.times.last()) else {
        return Vec::new();
    };
    let (inside, n_outside) = marks_in_span(events, (start, end));
    if n_outside > 0 {
        eprintln!(
            "note: {}: {n_outside} of {} event firings lie outside the times of {} and are not marked",
            events_path.display(),
            events.len(),
            trajectory.source.display()
        );
    }
    inside
}

fn plot_trajectories(
    writer: &mut Writer<'_>,
    trajectories: &[Trajectory],
    columns: &[String],
    layout: SeriesLayout,
    events: &[EventMark],
) -> Result<()> {
    let names: Vec<&str> = columns.iter().map(|column| strip_unit(column)).collect();
    match layout {
        SeriesLayout::Together => {
            match signals_figure(trajectories, events) {
                Ok(figure) => writer.write(&figure, "series-", &names.join("-"))?,
                Err(error) => eprintln!("note: {error:#}; not plotted"),
            }
            return Ok(());
        }
        SeriesLayout::AgainstX => {
            let name = format!("{}-vs-{}", names[1..].join("-"), names[0]);
            match xy_figure(trajectories, events) {
                Ok(figure) => writer.write(&figure, "xy-", &name)?,
                Err(error) => eprintln!("note: {error:#}; not plotted"),
            }
            return Ok(());
        }
        SeriesLayout::PerColumn => {}
    }
    for (column, name) in names.iter().enumerate() {
        let figure = match trajectories {
            [single] => single_series_figure(single, column).map(|mut figure| {
                figure.events = events.to_vec();
                figure
            }),
            several => ensemble_series_figure(several, column),
        };
        match figure {
            Ok(figure) => writer.write(&figure, "series-", name)?,
            Err(error) => eprintln!("note: {error:#}; not plotted"),
        }
    }
    Ok(())
}

/// A samples table read for its scatter plots, with the pairs to draw.
struct Scatters {
    table: SamplesTable,
    pairs: Vec<(String, String)>,
}

/// Read `path` and decide its pairs (see `samples_file`).
fn read_scatters(path: &Path, x: Option<&str>, ys: &[String]) -> Result<Scatters> {
    let text = read_text(path)?;
    let columns = value_columns(&text, path)?;
    let summary = match (x, sibling_summary(path)) {
        (None, Some(summary_path)) => Some(read_summary(&summary_path)?),
        _ => None,
    };
    let pairs = scatter_pairs(&columns, x, ys, summary.as_ref(), path)?;
    let mut wanted: Vec<String> = Vec::new();
    for (x, y) in &pairs {
        for name in [x, y] {
            if !wanted.contains(name) {
                wanted.push(name.clone());
            }
        }
    }
    let table = parse_samples(&text, path, &wanted)?;
    Ok(Scatters { table, pairs })
}

fn plot_scatters(writer: &mut Writer<'_>, scatters: &Scatters) -> Result<()> {
    for (x, y) in &scatters.pairs {
        match scatter_figure(&scatters.table, x, y) {
            Ok(figure) => writer.write(
                &figure,
                "scatter-",
                &format!("{}-vs-{}", strip_unit(y), strip_unit(x)),
            )?,
            Err(error) => eprintln!("note: {error:#}; not plotted"),
        }
    }
    Ok(())
}

/// Options that ask for an input kind that is not there, refused before anything is read.
fn check_options(args: &PlotArgs, inputs: &Inputs) -> Result<()> {
    if args.exceedance && inputs.summaries.is_empty() {
        bail!("--exceedance plots the summaries of summary.json files, and none is given");
    }
    if (args.x.is_some() || !args.y.is_empty())
        && inputs.trajectory_files.is_empty()
        && inputs.samples_tables.is_empty()
    {
        bail!("--x and --y name columns of trajectory CSV files or samples.csv, and none is given");
    }
    if let Some(events) = &args.events {
        match inputs.trajectory_files.len() {
            1 => {}
            0 => bail!(
                "--events {} marks events on a trajectory, and no trajectory CSV is given",
                events.display()
            ),
            n => bail!(
                "--events {} is the log of one run, and {n} trajectories are given",
                events.display()
            ),
        }
    }
    Ok(())
}

/// `emtm plot`: write the plots of `args.inputs` into `args.output` (see the module doc).
pub fn plot(args: &PlotArgs) -> Result<ExitCode> {
    font::register_embedded_font()?;
    let inputs = classify_inputs(&args.inputs)?;
    check_options(args, &inputs)?;
    let layout = match (&args.x, args.y.is_empty()) {
        (Some(_), _) => SeriesLayout::AgainstX,
        (None, false) => SeriesLayout::Together,
        (None, true) => SeriesLayout::PerColumn,
    };
    let requested: Vec<String> = match layout {
        SeriesLayout::PerColumn => args.columns.clone(),
        _ => args.x.iter().chain(&args.y).cloned().collect(),
    };
    let (trajectories, columns) = read_trajectories(&inputs.trajectory_files, &requested)?;
    if layout == SeriesLayout::AgainstX && !trajectories.is_empty() && columns.len() < 2 {
        bail!(
            "--x `{}` is also the only --y column: an x–y plot needs another",
            args.x.as_deref().unwrap_or_default()
        );
    }
    let events = match (&args.events, trajectories.first()) {
        (Some(path), Some(trajectory)) => {
            let all = parse_event_log(&read_text(path)?, path)?;
            events_on(trajectory, &all, path)
        }
        _ => Vec::new(),
    };
    let scatters = inputs
        .samples_tables
        .iter()
        .map(|path| read_scatters(path, args.x.as_deref(), &args.y))
        .collect::<Result<Vec<_>>>()?;
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("cannot create the directory {}", args.output.display()))?;
    let mut writer = Writer {
        directory: &args.output,
        format: args.format,
        names: FileNames::default(),
        n_written: 0,
    };
    for (path, summary) in &inputs.summaries {
        plot_summary(&mut writer, path, summary, args.exceedance)?;
    }
    if !trajectories.is_empty() {
        plot_trajectories(&mut writer, &trajectories, &columns, layout, &events)?;
    }
    for table in &scatters {
        plot_scatters(&mut writer, table)?;
    }
    if writer.n_written == 0 {
        bail!("nothing to plot in the inputs");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests;
