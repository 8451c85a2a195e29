//! Reading `samples.csv` (`emtm run --samples`) for scatter plots: one row per sample with
//! `sample`, `status`, the drawn factors, the summaries' values and `failure` (see
//! `crate::sample`). Failed samples have no summary values and are left out.
//!
//! The header alone does not say which columns are factors and which summaries, so the pairs
//! drawn by default come from the summary written next to the table (`summary.json` beside
//! `samples.csv`, `summary-shard-K-of-N.json` beside `samples-shard-K-of-N.csv`): every
//! summary against every factor. `--x FACTOR --y SUMMARY,...` names them instead.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

use super::csv_records::records;
use super::names::strip_unit;
use super::summary_file::SummaryFile;
use super::trajectory::find_column;

/// The value columns of a samples table, over its completed samples.
#[derive(Clone, Debug, PartialEq)]
pub struct SamplesTable {
    pub source: PathBuf,
    /// Full header names of the kept columns.
    pub columns: Vec<String>,
    /// `values[column][sample]`, over the samples with status `ok`.
    pub values: Vec<Vec<f64>>,
    /// Samples left out because they failed.
    pub n_failed: usize,
}

/// Whether a header is a samples table's.
pub fn is_samples_header(fields: &[String]) -> bool {
    fields.len() >= 3 && fields[0].trim() == "sample" && fields[1].trim() == "status"
}

/// The header's value columns: between `status` and the last column, `failure`.
pub fn value_columns(text: &str, source: &Path) -> Result<Vec<String>> {
    let header = header_of(text, source)?;
    let end = header.len() - usize::from(header.last().is_some_and(|n| n == "failure"));
    Ok(header[2..end].to_vec())
}

fn header_of(text: &str, source: &Path) -> Result<Vec<String>> {
    let first_line = text.lines().next().unwrap_or("");
    let header = records(first_line)
        .ok()
        .and_then(|mut rows| (!rows.is_empty()).then(|| rows.swap_remove(0).fields))
        .unwrap_or_default();
    if header.is_empty() {
        bail!("{} is empty, not a samples table", source.display());
    }
    if !is_samples_header(&header) {
        bail!(
            "{}: the header starts `{}`, not `sample,status`: not an emtm samples table",
            source.display(),
            header.join(",")
        );
    }
    Ok(header)
}

/// Parse the samples table `text`, keeping the columns `wanted` (full header names).
pub fn parse_samples(text: &str, source: &Path, wanted: &[String]) -> Result<SamplesTable> {
    let header = header_of(text, source)?;
    let rows = records(text).map_err(|line| {
        anyhow::anyhow!("{}:{line}: a quoted field is not closed", source.display())
    })?;
    let mut indices = Vec::with_capacity(wanted.len());
    for name in wanted {
        let index = header[2..]
            .iter()
            .position(|column| column == name)
            .map(|index| index + 2);
        let Some(index) = index else {
            bail!("{} has no column `{name}`", source.display());
        };
        indices.push(index);
    }
    let mut values = vec![Vec::new(); wanted.len()];
    let mut n_failed = 0;
    for row in rows.iter().skip(1) {
        if row.fields.len() != header.len() {
            bail!(
                "{}:{}: {} fields, the header has {}",
                source.display(),
                row.line,
                row.fields.len(),
                header.len()
            );
        }
        match row.fields[1].trim() {
            "ok" => {}
            "failed" => {
                n_failed += 1;
                continue;
            }
            other => bail!(
                "{}:{}: status `{other}`, not `ok` or `failed`",
                source.display(),
                row.line
            ),
        }
        for (column, &index) in values.iter_mut().zip(&indices) {
            let field = row.fields[index].trim();
            let value: f64 = field.parse().map_err(|_| {
                anyhow::anyhow!(
                    "{}:{}: `{field}` in column `{}` is not a number",
                    source.display(),
                    row.line,
                    header[index]
                )
            })?;
            column.push(value);
        }
    }
    Ok(SamplesTable {
        source: source.to_path_buf(),
        columns: wanted.to_vec(),
        values,
        n_failed,
    })
}

/// The summary file written beside the samples table `path`, if it is there.
pub fn sibling_summary(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?.to_str()?;
    let summary_name = if name == "samples.csv" {
        "summary.json".to_string()
    } else {
        let shard = name.strip_prefix("samples-shard-")?.strip_suffix(".csv")?;
        format!("summary-shard-{shard}.json")
    };
    let summary = path.with_file_name(summary_name);
    summary.is_file().then_some(summary)
}

/// The (x, y) pairs of full column names to scatter: `x` against each of `ys` when given,
/// else every summary of `summary` against every factor column (per-cycle factors once per
/// cycle).
pub fn scatter_pairs(
    columns: &[String],
    x: Option<&str>,
    ys: &[String],
    summary: Option<&SummaryFile>,
    source: &Path,
) -> Result<Vec<(String, String)>> {
    if let Some(x) = x {
        if ys.is_empty() {
            bail!(
                "a scatter of {} needs --y SUMMARY with --x",
                source.display()
            );
        }
        let x = find_column(columns, x, source)?;
        return ys
            .iter()
            .map(|y| Ok((x.clone(), find_column(columns, y, source)?.clone())))
            .collect();
    }
    if !ys.is_empty() {
        bail!(
            "a scatter of {} needs --x FACTOR with --y",
            source.display()
        );
    }
    let Some(summary) = summary else {
        bail!(
            "{}: no summary.json beside it tells factors from summaries; name the columns with --x FACTOR --y SUMMARY",
            source.display()
        );
    };
    let is_factor = |column: &str| {
        summary.factors.iter().any(|factor| {
            strip_unit(column) == factor.name
                || column.starts_with(&format!("{} (cycle ", factor.name))
        })
    };
    let mut pairs = Vec::new();
    for quantity in &summary.summaries {
        let Some(y) = columns.iter().find(|c| strip_unit(c) == quantity.name) else {
            continue;
        };
        for x in columns.iter().filter(|c| is_factor(c)) {
            pairs.push((x.clone(), y.clone()));
        }
    }
    if pairs.is_empty() {
        bail!(
            "{}: no summary of its summary.json is plotted against a factor (its columns: {})",
            source.display(),
            columns.join(", ")
        );
    }
    Ok(pairs)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::plot::summary_file::tests::crane;

    /// In the producer's layout: a failed sample keeps its factors, not its summaries.
    pub(crate) const SAMPLES: &str = "sample,status,payload [t],peak_lift [kN],failure\n\
0,ok,1,2,\n\
1,ok,2,4,\n\
2,failed,2.5,,\"cycle 1: step size too small, t = 0.4\"\n\
3,ok,3,5,\n\
4,ok,4,4,\n";

    fn all(text: &str) -> SamplesTable {
        let columns = value_columns(text, Path::new("samples.csv")).expect("header");
        parse_samples(text, Path::new("samples.csv"), &columns).expect("parses")
    }

    #[test]
    fn completed_samples_are_read_and_failed_ones_counted() {
        let table = all(SAMPLES);
        assert_eq!(table.columns, vec!["payload [t]", "peak_lift [kN]"]);
        assert_eq!(table.values[0], vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(table.values[1], vec![2.0, 4.0, 5.0, 4.0]);
        assert_eq!(table.n_failed, 1);
    }

    #[test]
    fn bad_tables_name_the_file_line_and_column() {
        let cases = [
            ("", "s.csv is empty, not a samples table"),
            ("time,x\n0,1\n", "s.csv: the header starts `time,x`"),
            (
                "sample,status,a [m],failure\n0,ok,x1,\n",
                "s.csv:2: `x1` in column `a [m]` is not a number",
            ),
            (
                "sample,status,a [m],failure\n0,ok,,\n",
                "s.csv:2: `` in column `a [m]` is not a number",
            ),
            (
                "sample,status,a [m],failure\n0,ok\n",
                "s.csv:2: 2 fields, the header has 4",
            ),
            (
                "sample,status,a [m],failure\n0,done,1,\n",
                "s.csv:2: status `done`",
            ),
        ];
        for (text, expected) in cases {
            let result = value_columns(text, Path::new("s.csv"))
                .and_then(|columns| parse_samples(text, Path::new("s.csv"), &columns));
            let message = format!("{:#}", result.expect_err(text));
            assert!(message.contains(expected), "{text:?}: {message}");
        }
    }

    #[test]
    fn pairs_come_from_the_summary_or_the_options() {
        let columns: Vec<String> = ["payload [t]", "payload (cycle 2) [t]", "peak_lift [kN]"]
            .iter()
            .map(|c| c.to_string())
            .collect();
        let source = Path::new("samples.csv");
        let summary = crane();
        let pairs = scatter_pairs(&columns, None, &[], Some(&summary), source).expect("pairs");
        assert_eq!(
            pairs,
            vec![
                ("payload [t]".to_string(), "peak_lift [kN]".to_string()),
                (
                    "payload (cycle 2) [t]".to_string(),
                    "peak_lift [kN]".to_string()
                )
            ]
        );
        let pairs = scatter_pairs(
            &columns,
            Some("payload"),
            &["peak_lift".to_string()],
            None,
            source,
        )
        .expect("pairs");
        assert_eq!(
            pairs,
            vec![("payload [t]".to_string(), "peak_lift [kN]".to_string())]
        );
        let message = format!(
            "{:#}",
            scatter_pairs(
                &columns,
                Some("paylod"),
                &["peak_lift".to_string()],
                None,
                source
            )
            .expect_err("typo")
        );
        assert!(message.contains("did you mean `payload`?"), "{message}");
        let message = format!(
            "{:#}",
            scatter_pairs(&columns, None, &[], None, source).expect_err("no summary")
        );
        assert!(message.contains("--x FACTOR --y SUMMARY"), "{message}");
    }
}
