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
//!   unit (see `trajectory`); `--columns` does not apply to summaries.
//!
//! Every input is read and checked before anything is written, so a bad input (missing file,
//! JSON that is not a summary, unknown column) is an error naming the file, and leaves no
//! half set of plots. A single plot that cannot be drawn from valid input (a quantity with no
//! finite values, a column that is NaN throughout) is skipped with a `note:` on stderr. Each
//! file written is named on stderr; nothing goes to stdout. Text is laid out and rasterised
//! with a font compiled into the binary (see `font`), so no system font is needed.

mod band;
mod density;
mod figure;
mod font;
pub(crate) mod names;
mod quantity_plot;
mod rainflow_plot;
mod series_plot;
mod summary_file;
mod text;
pub(crate) mod trajectory;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};

use crate::cli::{PlotArgs, PlotFormat};
use figure::{Figure, write_figure};
use names::{FileNames, strip_unit};
use quantity_plot::{QuantityRole, missing_histogram, quantity_figure};
use rainflow_plot::rainflow_figure;
use series_plot::{ensemble_series_figure, single_series_figure};
use summary_file::{SummaryFile, looks_like_json, read_summary};
use trajectory::{
    Trajectory, csv_files_in, parse_header, parse_trajectory, read_text, select_columns,
};

/// The inputs, sorted by kind.
struct Inputs {
    /// Each summary with the file it came from.
    summaries: Vec<(PathBuf, SummaryFile)>,
    /// Trajectory files, in the order given (a directory's sorted by name).
    trajectory_files: Vec<PathBuf>,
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
    };
    for path in paths {
        let metadata =
            std::fs::metadata(path).with_context(|| format!("cannot read {}", path.display()))?;
        if metadata.is_dir() {
            inputs.trajectory_files.extend(csv_files_in(path)?);
        } else if has_extension(path, "json") {
            inputs.summaries.push((path.clone(), read_summary(path)?));
        } else if has_extension(path, "csv") {
            inputs.trajectory_files.push(path.clone());
        } else {
            let bytes =
                std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
            if looks_like_json(&bytes) {
                inputs
                    .summaries
                    .push((path.clone(), summary_file::parse_summary(&bytes, path)?));
            } else {
                inputs.trajectory_files.push(path.clone());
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

fn plot_summary(writer: &mut Writer<'_>, path: &Path, summary: &SummaryFile) -> Result<()> {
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
    }
    for rainflow in &summary.rainflows {
        match rainflow_figure(summary, rainflow) {
            Ok(figure) => writer.write(&figure, "rainflow-", &rainflow.name)?,
            Err(error) => eprintln!("note: {}: {error:#}; not plotted", path.display()),
        }
    }
    Ok(())
}

fn plot_trajectories(
    writer: &mut Writer<'_>,
    trajectories: &[Trajectory],
    columns: &[String],
) -> Result<()> {
    for (column, name) in columns.iter().enumerate() {
        let figure = match trajectories {
            [single] => single_series_figure(single, column),
            several => ensemble_series_figure(several, column),
        };
        match figure {
            Ok(figure) => writer.write(&figure, "series-", strip_unit(name))?,
            Err(error) => eprintln!("note: {error:#}; not plotted"),
        }
    }
    Ok(())
}

/// `emtm plot`: write the plots of `args.inputs` into `args.output` (see the module doc).
pub fn plot(args: &PlotArgs) -> Result<ExitCode> {
    font::register_embedded_font()?;
    let inputs = classify_inputs(&args.inputs)?;
    let (trajectories, columns) = read_trajectories(&inputs.trajectory_files, &args.columns)?;
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("cannot create the directory {}", args.output.display()))?;
    let mut writer = Writer {
        directory: &args.output,
        format: args.format,
        names: FileNames::default(),
        n_written: 0,
    };
    for (path, summary) in &inputs.summaries {
        plot_summary(&mut writer, path, summary)?;
    }
    plot_trajectories(&mut writer, &trajectories, &columns)?;
    if writer.n_written == 0 {
        bail!("nothing to plot in the inputs");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests;
