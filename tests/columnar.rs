//! Parquet results (`-o run.parquet`, `samples.parquet`) read back with the parquet crate
//! against the CSV files of the same runs, bit for bit; units and the model's fingerprint in
//! the schema; `--columns`.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use arrow_array::{Array, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::SchemaRef;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-columnar-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn run_ok(args: &[&str]) {
    assert_eq!(
        common::emtm_in_process(args),
        ExitCode::SUCCESS,
        "emtm {args:?} failed"
    );
}

/// The fields of one CSV line; quoted fields may hold commas.
fn fields(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                out.last_mut().expect("field").push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(String::new()),
            _ => out.last_mut().expect("field").push(c),
        }
    }
    out
}

/// The header and the rows of a CSV file.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).expect("csv written");
    let mut lines = text.lines();
    let header = fields(lines.next().expect("header"));
    (header, lines.map(fields).collect())
}

/// Every batch of a Parquet file, and its schema.
fn read_parquet(path: &Path) -> (SchemaRef, Vec<RecordBatch>) {
    let file = std::fs::File::open(path).expect("parquet written");
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).expect("a parquet file");
    let schema = builder.schema().clone();
    let batches = builder
        .build()
        .expect("reader")
        .collect::<Result<Vec<_>, _>>()
        .expect("batches");
    (schema, batches)
}

/// Column `index` of every batch as text cells the way the CSV writes them, `f64` values by
/// their bits so that the comparison is exact: `Some(bits)` for reals, `None` for a null.
enum Cell {
    Real(Option<u64>),
    Text(Option<String>),
}

fn column_cells(batches: &[RecordBatch], index: usize) -> Vec<Cell> {
    let mut cells = Vec::new();
    for batch in batches {
        let array = batch.column(index);
        let any = array.as_any();
        for row in 0..array.len() {
            let valid = array.is_valid(row);
            cells.push(if let Some(a) = any.downcast_ref::<Float64Array>() {
                Cell::Real(valid.then(|| a.value(row).to_bits()))
            } else if let Some(a) = any.downcast_ref::<Int64Array>() {
                Cell::Real(valid.then(|| (a.value(row) as f64).to_bits()))
            } else if let Some(a) = any.downcast_ref::<StringArray>() {
                Cell::Text(valid.then(|| a.value(row).to_string()))
            } else {
                panic!("column {index} has an unexpected type");
            });
        }
    }
    cells
}

/// The CSV's cells equal the Parquet file's: every number the same `f64` (the CSV's text
/// read back), every empty cell a null, every text the same text.
fn assert_same_table(csv: &Path, parquet: &Path) {
    let (header, rows) = read_csv(csv);
    let (schema, batches) = read_parquet(parquet);
    assert_eq!(schema.fields().len(), header.len(), "{}", csv.display());
    let n_rows: usize = batches.iter().map(RecordBatch::num_rows).sum();
    assert_eq!(n_rows, rows.len());
    assert!(n_rows > 0);
    for (j, name) in header.iter().enumerate() {
        for (i, cell) in column_cells(&batches, j).into_iter().enumerate() {
            let text = &rows[i][j];
            match cell {
                Cell::Real(Some(bits)) => {
                    let value: f64 = text.parse().unwrap_or_else(|_| panic!("{name}: {text}"));
                    assert_eq!(value.to_bits(), bits, "{name}, row {i}: {text}");
                }
                Cell::Real(None) | Cell::Text(None) => assert_eq!(text, "", "{name}, row {i}"),
                Cell::Text(Some(value)) => assert_eq!(&value, text, "{name}, row {i}"),
            }
        }
    }
}

fn metadata(schema: &SchemaRef, key: &str) -> String {
    schema
        .metadata()
        .get(key)
        .unwrap_or_else(|| panic!("no `{key}` in the schema's metadata"))
        .clone()
}

fn unit(schema: &SchemaRef, column: &str) -> Option<String> {
    let field = schema.field_with_name(column).expect("column");
    field.metadata().get("unit").cloned()
}

/// A work cycle with events: states, outputs in declared units, the segment and an enum
/// discrete variable, each value in Parquet the very `f64` the CSV holds.
#[test]
fn a_parquet_trajectory_holds_the_csv_values_bit_for_bit() {
    let dir = scratch("trajectory");
    let (csv, parquet) = (dir.join("cycle.csv"), dir.join("cycle.parquet"));
    for out in [&csv, &parquet] {
        let out = out.to_str().expect("path");
        run_ok(&["run", "examples/crane_cycle.emtm", "--energy", "-o", out]);
    }
    assert_same_table(&csv, &parquet);

    let (header, _) = read_csv(&csv);
    let (schema, _) = read_parquet(&parquet);
    // Names without the unit; the unit in the field's metadata.
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    let stripped: Vec<&str> = header
        .iter()
        .map(|h| h.split(" [").next().expect("name"))
        .collect();
    assert_eq!(names, stripped);
    assert_eq!(unit(&schema, "time").as_deref(), Some("s"));
    assert_eq!(unit(&schema, "kinetic_energy").as_deref(), Some("J"));
    assert!(schema.field_with_name("segment").is_ok());
    for (h, name) in header.iter().zip(&names) {
        if let Some(u) = h.strip_prefix(&format!("{name} [")) {
            let field = schema.field_with_name(name).expect("field");
            let written = field
                .metadata()
                .get("unit")
                .or(field.metadata().get("coding"))
                .expect("unit or coding");
            assert_eq!(format!("{written}]"), u, "{name}");
        }
    }
    assert_eq!(metadata(&schema, "emtm.model"), "CraneCycle");
    assert_eq!(metadata(&schema, "emtm.solver"), "dopri5");
    assert_eq!(metadata(&schema, "emtm.model_fingerprint").len(), 64);
}

/// `--columns` keeps `time` and the named columns, in the order given, with the values of the
/// full trajectory; Parquet and CSV agree again.
#[test]
fn columns_select_what_a_trajectory_holds() {
    let dir = scratch("columns");
    let (full, csv, parquet) = (
        dir.join("full.csv"),
        dir.join("some.csv"),
        dir.join("some.parquet"),
    );
    let pendulum = "examples/double_pendulum.emtm";
    run_ok(&[
        "run",
        pendulum,
        "--t-end",
        "1s",
        "-o",
        full.to_str().expect("path"),
    ]);
    let (full_header, full_rows) = read_csv(&full);
    let wanted = "der(*),tip_x";
    for out in [&csv, &parquet] {
        let out = out.to_str().expect("path");
        run_ok(&[
            "run",
            pendulum,
            "--t-end",
            "1s",
            "--columns",
            wanted,
            "-o",
            out,
        ]);
    }
    assert_same_table(&csv, &parquet);
    let (header, rows) = read_csv(&csv);
    let position = |name: &str| {
        full_header
            .iter()
            .position(|h| h == name || h.starts_with(&format!("{name} [")))
            .unwrap_or_else(|| panic!("no {name} in {full_header:?}"))
    };
    let rates: Vec<&String> = full_header
        .iter()
        .filter(|h| h.starts_with("der("))
        .collect();
    assert_eq!(rates.len(), 2);
    let mut expected = vec!["time".to_string()];
    expected.extend(rates.into_iter().cloned());
    expected.push(full_header[position("tip_x")].clone());
    assert_eq!(header, expected);
    for (row, full_row) in rows.iter().zip(&full_rows) {
        for (cell, name) in row.iter().zip(&header) {
            assert_eq!(cell, &full_row[position(name)], "{name}");
        }
    }
    assert_eq!(rows.len(), full_rows.len());
}

/// A name that is no column is a usage error naming it and its near matches, before any file
/// is created.
#[test]
fn an_unknown_column_is_named_with_its_near_matches() {
    let dir = scratch("unknown");
    let out_path = dir.join("never.parquet");
    let out = common::emtm(&[
        "run",
        "examples/double_pendulum.emtm",
        "--columns",
        "shoulder,elbw",
        "-o",
        out_path.to_str().expect("path"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the trajectory has no column `elbw`; near matches: `elbow`"),
        "{stderr}"
    );
    assert!(!out_path.exists());
}

/// `samples.parquet` beside `samples.csv`: the same rows, failed samples' summaries null and
/// their reasons as text, and the fingerprint `summary.json` has.
#[test]
fn samples_parquet_holds_the_rows_of_samples_csv() {
    for (name, model, samples) in [
        ("oscillator", "tests/monte_carlo/oscillator.emtm", "24"),
        ("fragile", "tests/monte_carlo/fragile.emtm", "16"),
    ] {
        let dir = scratch(name);
        let dir_text = dir.display().to_string();
        // Fragile's failed samples make the run exit 1.
        let _ = common::emtm_in_process(&[
            "run",
            model,
            "--samples",
            samples,
            "--results",
            &dir_text,
            "--quiet",
        ]);
        assert_same_table(&dir.join("samples.csv"), &dir.join("samples.parquet"));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("summary.json")).expect("summary"),
        )
        .expect("json");
        let (schema, _) = read_parquet(&dir.join("samples.parquet"));
        let header = &summary;
        assert_eq!(
            metadata(&schema, "emtm.model_fingerprint"),
            header["model_hash"].as_str().expect("hash"),
        );
        assert_eq!(metadata(&schema, "emtm.seed"), header["seed"].to_string());
        if name == "oscillator" {
            assert_eq!(unit(&schema, "k").as_deref(), Some("N/m"));
            assert_eq!(unit(&schema, "x_peak").as_deref(), Some("mm"));
        } else {
            let (_, rows) = read_csv(&dir.join("samples.csv"));
            assert!(rows.iter().any(|r| r[1] == "failed"), "some samples fail");
        }
    }
}

/// A single run's Parquet trajectory carries the fingerprint its Monte-Carlo run's summary
/// has (same files, same `--set`s, same model).
#[test]
fn a_trajectory_and_its_monte_carlo_run_share_the_fingerprint() {
    let dir = scratch("fingerprint");
    let (parquet, results) = (dir.join("run.parquet"), dir.join("mc"));
    let model = "tests/monte_carlo/oscillator.emtm";
    let set = "F=40 N";
    run_ok(&[
        "run",
        model,
        "--set",
        set,
        "-o",
        parquet.to_str().expect("path"),
    ]);
    run_ok(&[
        "run",
        model,
        "--set",
        set,
        "--samples",
        "2",
        "--results",
        results.to_str().expect("path"),
        "--quiet",
    ]);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(results.join("summary.json")).expect("summary"),
    )
    .expect("json");
    let (schema, _) = read_parquet(&parquet);
    assert_eq!(
        metadata(&schema, "emtm.model_fingerprint"),
        summary["model_hash"].as_str().expect("hash")
    );
    assert_eq!(metadata(&schema, "emtm.set"), set);
}
