//! The columns of a Monte-Carlo run's table of samples, and `samples.parquet`: the rows of
//! `samples.csv` with the same numbers (`f64`s, not their text), each column's unit in its
//! metadata, and the run's header (model, fingerprint, seed, settings) in the schema's.

use std::io::{self, Write};

use emtm_compiler::pipeline::System;
use emtm_runtime::monte_carlo::plan::Plan;
use emtm_runtime::monte_carlo::runner::SampleResult;

use crate::columnar::{ColumnSpec, Kind, TableWriter};
use crate::summary::{Header, Unit};

/// A drawn factor's column: `name` or `name (cycle 2)`, its unit, and the factor's index.
pub struct FactorColumn {
    pub name: String,
    pub unit: String,
    pub factor: usize,
}

/// The factor columns in table order: the per-sample factors, then each cycle's per-cycle
/// ones, as a sample's `factors` lists its values.
pub fn factor_columns(plan: &Plan, factor_units: &[Unit]) -> Vec<FactorColumn> {
    let mut list = Vec::new();
    for (k, f) in plan.factors.iter().enumerate() {
        if !f.per_cycle {
            list.push(FactorColumn {
                name: f.name.clone(),
                unit: factor_units[k].text.clone(),
                factor: k,
            });
        }
    }
    for cycle in 0..plan.cycles.max(1) {
        for (k, f) in plan.factors.iter().enumerate() {
            if f.per_cycle {
                list.push(FactorColumn {
                    name: format!("{} (cycle {})", f.name, cycle + 1),
                    unit: factor_units[k].text.clone(),
                    factor: k,
                });
            }
        }
    }
    list
}

/// `samples.parquet` being written, one row per sample in index order.
pub struct SamplesParquet<W: Write + Send> {
    table: TableWriter<W>,
    factor_scales: Vec<f64>,
    summary_scales: Vec<f64>,
    /// Per factor column, its factor.
    factor_of_value: Vec<usize>,
    error: Option<io::Error>,
}

impl<W: Write + Send> SamplesParquet<W> {
    pub fn new(out: W, system: &System, plan: &Plan, header: &Header) -> io::Result<Self> {
        let factors = factor_columns(plan, &header.factor_units);
        let mut specs = vec![
            ColumnSpec::new("sample", Kind::Integer, None),
            ColumnSpec::new("status", Kind::Text, None),
        ];
        specs.extend(
            factors
                .iter()
                .map(|f| ColumnSpec::new(&f.name, Kind::Real, Some(f.unit.clone())).nullable()),
        );
        specs.extend(
            system
                .sampling
                .summaries
                .iter()
                .zip(&header.summary_units)
                .map(|(s, unit)| {
                    ColumnSpec::new(&s.name, Kind::Real, Some(unit.text.clone())).nullable()
                }),
        );
        specs.push(ColumnSpec::new("failure", Kind::Text, None).nullable());
        let metadata: Vec<(String, String)> = [
            ("emtm.version", header.emtm_version.clone()),
            ("emtm.model", header.model.clone()),
            ("emtm.model_fingerprint", header.model_hash.clone()),
            ("emtm.seed", header.seed.to_string()),
            ("emtm.samples", header.samples.to_string()),
            ("emtm.cycles", header.cycles.to_string()),
            ("emtm.solver", header.solver.clone()),
            ("emtm.random_streams", header.random_streams.clone()),
        ]
        .into_iter()
        .map(|(key, value)| (key.to_string(), value))
        .collect();
        Ok(SamplesParquet {
            table: TableWriter::new(out, &specs, &metadata)?,
            factor_scales: header.factor_units.iter().map(|u| u.scale).collect(),
            summary_scales: header.summary_units.iter().map(|u| u.scale).collect(),
            factor_of_value: factors.iter().map(|f| f.factor).collect(),
            error: None,
        })
    }

    pub fn row(&mut self, result: &SampleResult) {
        if self.error.is_some() {
            return;
        }
        if let Err(error) = self.write(result) {
            self.error = Some(error);
        }
    }

    fn write(&mut self, result: &SampleResult) -> io::Result<()> {
        let table = &mut self.table;
        table.integer(0, result.index as i64);
        table.text(
            1,
            if result.failure.is_some() {
                "failed"
            } else {
                "ok"
            },
        );
        let mut column = 2;
        // A sample that failed in an early cycle has no factors for the later ones.
        for (j, &k) in self.factor_of_value.iter().enumerate() {
            match result.factors.get(j) {
                Some(v) => table.real(column, v / self.factor_scales[k]),
                None => table.null(column),
            }
            column += 1;
        }
        for (j, scale) in self.summary_scales.iter().enumerate() {
            match result.values.get(j) {
                Some(v) if result.failure.is_none() => table.real(column, v / scale),
                _ => table.null(column),
            }
            column += 1;
        }
        match &result.failure {
            Some(f) => table.text(column, &format!("cycle {}: {}", f.cycle, f.reason)),
            None => table.null(column),
        }
        table.end_row()
    }

    /// The footer written; the destination, flushed; the first write error if there was one.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(error) = self.error.take() {
            return Err(error);
        }
        self.table.finish()
    }
}
