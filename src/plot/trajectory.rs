//! Reading trajectory CSV files as `emtm run -o` and the Monte-Carlo `trajectories/` folder
//! write them, and choosing which of their columns to plot.
//!
//! The layout (see `emtm_runtime::output::csv` and `src/stream.rs`): a header line
//! `time,<states>,<outputs>[,segment,<discrete variables>]`, names quoted per RFC 4180 only
//! when they hold a comma, a quote or a line break, then one row of numbers per sample
//! (`NaN` and `inf` spelled as Rust prints them). States are named plainly (`lift`,
//! `der(lift)`); an output with a unit is named `lift_force [kN]`; `segment` and the discrete
//! variables come last (an enum's column spells its coding in brackets, which is not a unit).
//!
//! Default columns, when `--columns` is not given: the columns before `segment` (all of them
//! when there is none) whose name ends in a bracketed unit, i.e. the outputs that declare a
//! unit. Only when no column has a unit (a model without declared units) is it every column
//! before `segment` except `time`. The header alone cannot tell a unitless output from a
//! state, so unitless outputs are left out by default; `--columns` names them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use emtm_compiler::diag::suggest::did_you_mean;

use super::names::strip_unit;

/// The selected columns of one trajectory file.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The file it was read from.
    pub source: PathBuf,
    /// The time column's header (`time` or `time [s]`).
    pub time_label: String,
    /// Sample times, non-decreasing (an event instant appears twice: before and after).
    pub times: Vec<f64>,
    /// The selected columns' full header names, in the order asked for.
    pub column_names: Vec<String>,
    /// `values[column][row]`, parallel to `column_names` and `times`.
    pub values: Vec<Vec<f64>>,
}

#[cfg(test)]
impl Trajectory {
    /// A trajectory of `runs/run.csv` with the named columns, for tests.
    pub fn of_columns(columns: &[&str], times: &[f64], values: &[Vec<f64>]) -> Trajectory {
        Trajectory {
            source: PathBuf::from("runs/run.csv"),
            time_label: "time".to_string(),
            times: times.to_vec(),
            column_names: columns.iter().map(|c| c.to_string()).collect(),
            values: values.to_vec(),
        }
    }
}

/// The fields of one CSV record (RFC 4180 quoting, within a single line).
pub(crate) fn split_record(line: &str) -> std::result::Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut at_field_start = true;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    field.push('"');
                    chars.next();
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
        } else {
            match c {
                '"' if at_field_start => {
                    quoted = true;
                    at_field_start = false;
                }
                ',' => {
                    fields.push(std::mem::take(&mut field));
                    at_field_start = true;
                }
                _ => {
                    field.push(c);
                    at_field_start = false;
                }
            }
        }
    }
    if quoted {
        return Err("a quoted name is not closed".to_string());
    }
    fields.push(field);
    Ok(fields)
}

/// The header's names, after checking that the first is the time.
pub fn parse_header(text: &str, source: &Path) -> Result<Vec<String>> {
    let Some(first_line) = text.lines().next() else {
        bail!("{} is empty, not a trajectory CSV", source.display());
    };
    let names = split_record(first_line.trim_end_matches('\r'))
        .map_err(|problem| anyhow::anyhow!("{}: header: {problem}", source.display()))?;
    if strip_unit(names[0].trim()) != "time" {
        bail!(
            "{}: the first column is `{}`, not `time`: not an emtm trajectory CSV",
            source.display(),
            names[0]
        );
    }
    Ok(names)
}

/// The columns to plot, as full header names: `requested` matched against `header` (a full
/// name like `lift_force [kN]`, or the name without its unit), or the default outputs (see
/// the module doc) when nothing is requested.
pub fn select_columns(
    header: &[String],
    requested: &[String],
    source: &Path,
) -> Result<Vec<String>> {
    let plottable = &header[1..];
    let mut selected: Vec<String> = Vec::new();
    if requested.is_empty() {
        let before_segment = plottable
            .iter()
            .position(|name| name == "segment")
            .map_or(plottable, |end| &plottable[..end]);
        selected = before_segment
            .iter()
            .filter(|name| strip_unit(name) != name.as_str())
            .cloned()
            .collect();
        if selected.is_empty() {
            selected = before_segment.to_vec();
        }
        if selected.is_empty() {
            bail!("{} has no column to plot besides `time`", source.display());
        }
        return Ok(selected);
    }
    for wanted in requested {
        let found = find_column(plottable, wanted, source)?;
        if !selected.contains(found) {
            selected.push(found.clone());
        }
    }
    Ok(selected)
}

/// The column of `columns` (full header names) that `wanted` names, in full or without its
/// unit; an error naming `source`, the columns, and the closest name when one is close.
pub fn find_column<'a>(columns: &'a [String], wanted: &str, source: &Path) -> Result<&'a String> {
    let wanted = wanted.trim();
    let found = columns
        .iter()
        .find(|name| name.as_str() == wanted)
        .or_else(|| columns.iter().find(|name| strip_unit(name) == wanted));
    if let Some(found) = found {
        return Ok(found);
    }
    let suggestion = did_you_mean(wanted, columns.iter().map(|name| strip_unit(name)))
        .or_else(|| did_you_mean(wanted, columns.iter().map(String::as_str)))
        .map(|name| format!("; did you mean `{name}`?"))
        .unwrap_or_default();
    bail!(
        "{} has no column `{wanted}` (its columns: {}){suggestion}",
        source.display(),
        columns.join(", ")
    )
}

/// Parse a trajectory CSV, keeping the time and the columns named in `wanted` (full header
/// names, see [`select_columns`]); `source` names the file in errors.
pub fn parse_trajectory(text: &str, source: &Path, wanted: &[String]) -> Result<Trajectory> {
    let header = parse_header(text, source)?;
    let mut indices = Vec::with_capacity(wanted.len());
    for name in wanted {
        let Some(index) = header.iter().skip(1).position(|column| column == name) else {
            bail!(
                "{} has no column `{name}` (its columns: {})",
                source.display(),
                header[1..].join(", ")
            );
        };
        indices.push(index + 1);
    }
    let mut times = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    let mut fields: Vec<&str> = Vec::with_capacity(header.len());
    for (line_index, line) in text.lines().enumerate().skip(1) {
        let line_number = line_index + 1;
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        fields.clear();
        fields.extend(line.split(','));
        if fields.len() != header.len() {
            bail!(
                "{}:{line_number}: {} fields, the header has {}",
                source.display(),
                fields.len(),
                header.len()
            );
        }
        let number = |index: usize| -> Result<f64> {
            let field = fields[index].trim();
            field.parse::<f64>().with_context(|| {
                format!(
                    "{}:{line_number}: `{field}` in column `{}` is not a number",
                    source.display(),
                    header[index]
                )
            })
        };
        let time = number(0)?;
        if !time.is_finite() {
            bail!("{}:{line_number}: the time is {time}", source.display());
        }
        if let Some(&previous) = times.last()
            && time < previous
        {
            bail!(
                "{}:{line_number}: the time goes back from {previous} to {time}",
                source.display()
            );
        }
        times.push(time);
        for (column, &index) in values.iter_mut().zip(&indices) {
            column.push(number(index)?);
        }
    }
    Ok(Trajectory {
        source: source.to_path_buf(),
        time_label: header[0].trim().to_string(),
        times,
        column_names: wanted.to_vec(),
        values,
    })
}

/// The whole file as text, with the file named in errors.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// The `*.csv` files directly in `directory`, sorted by name; a Monte-Carlo run's
/// `samples.csv` (one row per sample, not a trajectory) is left out, so that a results
/// directory can be given as it is.
pub fn csv_files_in(directory: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(directory)
        .with_context(|| format!("cannot read the directory {}", directory.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let entry =
            entry.with_context(|| format!("cannot read the directory {}", directory.display()))?;
        let path = entry.path();
        let is_csv = path
            .extension()
            .is_some_and(|extension| extension.eq_ignore_ascii_case("csv"));
        let is_samples_table = path
            .file_name()
            .and_then(|name| name.to_str())
            .is_some_and(|name| name == "samples.csv" || name.starts_with("samples-shard-"));
        if is_csv && path.is_file() && !is_samples_table {
            files.push(path);
        }
    }
    if files.is_empty() {
        bail!("the directory {} holds no *.csv file", directory.display());
    }
    files.sort();
    Ok(files)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The head of a real `emtm run examples/crane_cycle.emtm -o` file, two rows (the names
    /// and number forms are the producer's; the values are shortened).
    pub(crate) const CRANE_CSV: &str = "time,slew,lift,der(slew),der(lift),lift_target,\
p_lift,tip_height [m],lift_force [kN],segment,lift_spool [lock=0 extend=1 retract=2],returning\n\
0,0,-0.349,0,0,1.1277,2700000,1.871,21.195,0,0,0\n\
0.01,-9.29e-10,-0.349,-1.44e-7,-0.00316,1.1277,2700186.2,1.8711,21.196,0,0,0\n\
0.5,0.1,-0.3,0.2,0.1,1.2,NaN,1.9,inf,0,0,0\n\
0.5,0.1,-0.3,0.2,0.1,1.2,2700000,1.9,22,1,1,0\n";

    fn header_of(text: &str) -> Vec<String> {
        parse_header(text, Path::new("x.csv")).expect("header")
    }

    #[test]
    fn a_crane_trajectory_parses() {
        let wanted = vec!["lift_force [kN]".to_string(), "p_lift".to_string()];
        let trajectory =
            parse_trajectory(CRANE_CSV, Path::new("crane.csv"), &wanted).expect("parses");
        assert_eq!(trajectory.time_label, "time");
        assert_eq!(trajectory.times, vec![0.0, 0.01, 0.5, 0.5]);
        assert_eq!(trajectory.column_names, wanted);
        assert_eq!(trajectory.values[0][..2], [21.195, 21.196]);
        assert_eq!(trajectory.values[0][2], f64::INFINITY);
        assert!(trajectory.values[1][2].is_nan());
        assert_eq!(trajectory.values[1][1], 2_700_186.2);
    }

    #[test]
    fn default_columns_are_the_outputs_with_units() {
        let header = header_of(CRANE_CSV);
        let columns = select_columns(&header, &[], Path::new("x.csv")).expect("columns");
        // Not the enum column after `segment`, though its coding is in brackets.
        assert_eq!(columns, vec!["tip_height [m]", "lift_force [kN]"]);

        let no_units = header_of("time [s],x,v,energy\n0,1,2,3\n");
        let columns = select_columns(&no_units, &[], Path::new("x.csv")).expect("columns");
        assert_eq!(columns, vec!["x", "v", "energy"]);

        let only_time = header_of("time\n0\n");
        assert!(select_columns(&only_time, &[], Path::new("t.csv")).is_err());
    }

    #[test]
    fn requested_columns_match_with_or_without_unit() {
        let header = header_of(CRANE_CSV);
        let requested = [
            "lift_force".to_string(),
            "der(slew)".to_string(),
            "lift_force [kN]".to_string(),
        ];
        let columns = select_columns(&header, &requested, Path::new("x.csv")).expect("columns");
        assert_eq!(columns, vec!["lift_force [kN]", "der(slew)"]);
    }

    #[test]
    fn an_unknown_column_is_named_with_the_file() {
        let header = header_of(CRANE_CSV);
        let error = select_columns(
            &header,
            &["lift_forse".to_string()],
            Path::new("runs/a.csv"),
        )
        .expect_err("unknown");
        let message = format!("{error:#}");
        assert!(
            message.contains("runs/a.csv has no column `lift_forse`"),
            "{message}"
        );
        assert!(message.contains("lift_force [kN]"), "{message}");
        assert!(
            message.ends_with("; did you mean `lift_force`?"),
            "{message}"
        );
        let far = select_columns(&header, &["hook".to_string()], Path::new("a.csv"))
            .expect_err("unknown");
        assert!(!format!("{far:#}").contains("did you mean"), "{far:#}");

        let wanted = vec!["reach [m]".to_string()];
        let error = parse_trajectory(CRANE_CSV, Path::new("b.csv"), &wanted).expect_err("absent");
        assert!(format!("{error:#}").contains("b.csv has no column `reach [m]`"));
    }

    #[test]
    fn quoted_names_are_unquoted() {
        let header = header_of("time,\"a,b [m]\",\"say \"\"hi\"\"\"\n0,1,2\n");
        assert_eq!(header, vec!["time", "a,b [m]", "say \"hi\""]);
        assert_eq!(
            split_record("time,\"open"),
            Err("a quoted name is not closed".to_string())
        );
    }

    #[test]
    fn bad_files_are_refused_with_the_line() {
        let wanted: Vec<String> = vec!["x [m]".to_string()];
        let cases = [
            ("", "t.csv is empty"),
            ("slew,x [m]\n0,1\n", "the first column is `slew`"),
            (
                "time,x [m]\n0,1\n1\n",
                "t.csv:3: 1 fields, the header has 2",
            ),
            (
                "time,x [m]\n0,one\n",
                "t.csv:2: `one` in column `x [m]` is not a number",
            ),
            (
                "time,x [m]\n1,0\n0.5,0\n",
                "t.csv:3: the time goes back from 1 to 0.5",
            ),
            ("time,x [m]\nNaN,0\n", "t.csv:2: the time is NaN"),
        ];
        for (text, expected) in cases {
            let error = parse_trajectory(text, Path::new("t.csv"), &wanted).expect_err(text);
            let message = format!("{error:#}");
            assert!(message.contains(expected), "{text:?}: {message}");
        }
    }

    #[test]
    fn a_header_only_file_has_no_rows() {
        let wanted = vec!["x [m]".to_string()];
        let trajectory =
            parse_trajectory("time [s],x [m]\r\n", Path::new("t.csv"), &wanted).expect("parses");
        assert_eq!(trajectory.time_label, "time [s]");
        assert!(trajectory.times.is_empty());
        assert!(trajectory.values[0].is_empty());
    }

    #[test]
    fn directories_list_their_csv_files_sorted() {
        let directory = std::env::temp_dir().join(format!("emtm-plot-dir-{}", std::process::id()));
        std::fs::create_dir_all(&directory).expect("temp dir");
        for name in [
            "sample-00002.csv",
            "sample-00000.csv",
            "notes.txt",
            "sample-00001.CSV",
        ] {
            std::fs::write(directory.join(name), "time\n").expect("write");
        }
        let files = csv_files_in(&directory).expect("lists");
        let names: Vec<String> = files
            .iter()
            .map(|path| {
                path.file_name()
                    .expect("name")
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        assert_eq!(
            names,
            vec!["sample-00000.csv", "sample-00001.CSV", "sample-00002.csv"]
        );
        std::fs::remove_dir_all(&directory).expect("cleanup");

        let empty = std::env::temp_dir().join(format!("emtm-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&empty).expect("temp dir");
        let message = format!("{:#}", csv_files_in(&empty).expect_err("no csv"));
        assert!(message.contains("holds no *.csv file"), "{message}");
        std::fs::remove_dir_all(&empty).expect("cleanup");
    }
}
