//! Parquet result files (`-o run.parquet`, `samples.parquet`): rows handed over one value at
//! a time, gathered into Arrow arrays and written as Snappy-compressed row groups.
//!
//! Values are stored as they are computed, so a file read back gives the very `f64`s of the
//! CSV beside it. Each column's unit is in its field's metadata (`unit`), and the file's
//! provenance — the model, its fingerprint (the SHA-256 `summary.json` has), emtm's version
//! — in the schema's (`emtm.model`, `emtm.model_fingerprint`, `emtm.version`, …), where
//! Arrow readers (pyarrow, polars, DuckDB) find them.

use std::collections::HashMap;
use std::io::{self, Write};
use std::sync::Arc;

use arrow_array::builder::{Float64Builder, Int64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

/// Rows gathered before they are handed to the writer as one batch.
const ROWS_PER_BATCH: usize = 8192;

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Text,
}

/// A column of the file: its name, kind, whether it may be empty in a row, and its unit.
#[derive(Clone, Debug)]
pub struct ColumnSpec {
    pub name: String,
    pub kind: Kind,
    pub nullable: bool,
    pub unit: Option<String>,
    /// More field metadata (an enum's coding).
    pub metadata: Vec<(String, String)>,
}

impl ColumnSpec {
    pub fn new(name: impl Into<String>, kind: Kind, unit: Option<String>) -> Self {
        ColumnSpec {
            name: name.into(),
            kind,
            nullable: false,
            unit,
            metadata: Vec::new(),
        }
    }

    pub fn nullable(mut self) -> Self {
        self.nullable = true;
        self
    }
}

enum Builder {
    Real(Float64Builder),
    Integer(Int64Builder),
    Text(StringBuilder),
}

impl Builder {
    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::Real(b) => Arc::new(b.finish()),
            Builder::Integer(b) => Arc::new(b.finish()),
            Builder::Text(b) => Arc::new(b.finish()),
        }
    }
}

/// A Parquet file being written row by row: `real`, `integer`, `text` or `null` for each
/// column in order, then [`end_row`](Self::end_row); [`finish`](Self::finish) writes the
/// footer, without which the file cannot be read.
pub struct TableWriter<W: Write + Send> {
    writer: ArrowWriter<W>,
    schema: SchemaRef,
    builders: Vec<Builder>,
    buffered: usize,
}

fn to_io(error: impl std::error::Error + Send + Sync + 'static) -> io::Error {
    io::Error::other(error)
}

impl<W: Write + Send> TableWriter<W> {
    /// A file with `columns` and the schema metadata `metadata` (key, value).
    pub fn new(out: W, columns: &[ColumnSpec], metadata: &[(String, String)]) -> io::Result<Self> {
        let fields: Vec<Field> = columns
            .iter()
            .map(|c| {
                let kind = match c.kind {
                    Kind::Real => DataType::Float64,
                    Kind::Integer => DataType::Int64,
                    Kind::Text => DataType::Utf8,
                };
                let mut meta: HashMap<String, String> = c.metadata.iter().cloned().collect();
                if let Some(unit) = &c.unit {
                    meta.insert("unit".into(), unit.clone());
                }
                Field::new(&c.name, kind, c.nullable).with_metadata(meta)
            })
            .collect();
        let schema = Arc::new(Schema::new_with_metadata(
            fields,
            metadata
                .iter()
                .cloned()
                .collect::<HashMap<String, String>>(),
        ));
        let properties = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("emtm {}", env!("CARGO_PKG_VERSION")))
            .build();
        let writer = ArrowWriter::try_new(out, schema.clone(), Some(properties)).map_err(to_io)?;
        let builders = columns
            .iter()
            .map(|c| match c.kind {
                Kind::Real => Builder::Real(Float64Builder::with_capacity(ROWS_PER_BATCH)),
                Kind::Integer => Builder::Integer(Int64Builder::with_capacity(ROWS_PER_BATCH)),
                Kind::Text => Builder::Text(StringBuilder::new()),
            })
            .collect();
        Ok(TableWriter {
            writer,
            schema,
            builders,
            buffered: 0,
        })
    }

    /// The value of column `column` in the current row: a real (an integer column takes it
    /// as a whole number, a text column as its shortest round-trip form).
    pub fn real(&mut self, column: usize, value: f64) {
        match &mut self.builders[column] {
            Builder::Real(b) => b.append_value(value),
            Builder::Integer(b) => b.append_value(value as i64),
            Builder::Text(b) => b.append_value(value.to_string()),
        }
    }

    pub fn integer(&mut self, column: usize, value: i64) {
        match &mut self.builders[column] {
            Builder::Real(b) => b.append_value(value as f64),
            Builder::Integer(b) => b.append_value(value),
            Builder::Text(b) => b.append_value(value.to_string()),
        }
    }

    pub fn text(&mut self, column: usize, value: &str) {
        match &mut self.builders[column] {
            Builder::Text(b) => b.append_value(value),
            // Not reached by emtm's tables, whose text columns are declared as such; a value
            // that does not parse is stored as missing rather than as a made-up number.
            Builder::Real(b) => b.append_option(value.parse::<f64>().ok()),
            Builder::Integer(b) => b.append_option(value.parse::<i64>().ok()),
        }
    }

    /// No value in column `column` of the current row (a failed sample's summaries).
    pub fn null(&mut self, column: usize) {
        match &mut self.builders[column] {
            Builder::Real(b) => b.append_null(),
            Builder::Integer(b) => b.append_null(),
            Builder::Text(b) => b.append_null(),
        }
    }

    /// Close the current row; a full batch goes to the writer.
    pub fn end_row(&mut self) -> io::Result<()> {
        self.buffered += 1;
        if self.buffered >= ROWS_PER_BATCH {
            self.write_batch()?;
        }
        Ok(())
    }

    fn write_batch(&mut self) -> io::Result<()> {
        if self.buffered == 0 {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self.builders.iter_mut().map(Builder::finish).collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(to_io)?;
        self.buffered = 0;
        self.writer.write(&batch).map_err(to_io)
    }

    /// Write the buffered rows and the footer; the destination, flushed.
    pub fn finish(mut self) -> io::Result<W> {
        self.write_batch()?;
        let mut out = self.writer.into_inner().map_err(to_io)?;
        out.flush()?;
        Ok(out)
    }
}

/// Whether `path` names a Parquet file (by its extension, in any case).
pub fn is_parquet(path: &std::path::Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}
