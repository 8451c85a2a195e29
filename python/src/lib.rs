//! `emtm._emtm`, the native half of the Python package: compile a model (a file or text),
//! evaluate it at a state, run it into numpy arrays, and run Monte-Carlo studies through
//! the `emtm run --samples` code itself. The pure-Python half (`emtm/__init__.py`) wraps
//! the dictionaries returned here in classes.
//!
//! Runs release the GIL: the compiled model is shared, read-only, with the integrating
//! thread.

use std::path::{Path, PathBuf};

use emtm::cli::{Color, DerivationArg, ModelArgs, SolverArg};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::diag::{Diagnostics, Severity, SourceMap};
use emtm_compiler::emit;
use emtm_compiler::pipeline::{self, CompileOptions, System};
use emtm_runtime::model::Model as _;
use emtm_runtime::run::{RunPlan, RunSettings};
use emtm_runtime::solvers::{AbsoluteTolerance, MAX_OUTPUT_ROWS, MIN_RTOL};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _emtm,
    CompileError,
    PyException,
    "The model has errors: `rendered` is the report `emtm check` prints, `diagnostics` a list of dicts (code, severity, message, file, start, end, line, column, help, notes)."
);

/// Where a model's text came from: a file (imports relative to it) or a string (imports:
/// the standard library only).
#[derive(Clone)]
enum Source {
    File(PathBuf),
    Text(String),
}

/// A compiled model.
#[pyclass(module = "emtm._emtm", frozen)]
struct NativeModel {
    source: Source,
    model: Option<String>,
    /// `--set` arguments, `NAME=VALUE`.
    set: Vec<String>,
    system: System,
    code: CompiledModel,
}

fn value_error(error: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// The `CompileError` for `diags`, with each diagnostic as a dict.
fn compile_error(py: Python<'_>, sources: &SourceMap, diags: &Diagnostics) -> PyErr {
    let rendered = emtm_compiler::diag::render::render(&diags.items, sources, false);
    let error = CompileError::new_err(rendered.clone());
    let list = PyList::empty(py);
    for d in &diags.items {
        let item = PyDict::new(py);
        let _ = item.set_item("code", d.code.as_str());
        let _ = item.set_item(
            "severity",
            match d.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            },
        );
        let _ = item.set_item("message", &d.message);
        let primary = d.labels.iter().find(|l| l.primary).or(d.labels.first());
        if let Some(label) = primary {
            let (line, column) = sources.line_col(label.span.file, label.span.start);
            let _ = item.set_item("file", &sources.get(label.span.file).name);
            let _ = item.set_item("start", label.span.start);
            let _ = item.set_item("end", label.span.end);
            let _ = item.set_item("line", line);
            let _ = item.set_item("column", column);
            let _ = item.set_item("label", &label.message);
        }
        let _ = item.set_item("help", d.help.clone());
        let _ = item.set_item("notes", d.notes.clone());
        let _ = list.append(item);
    }
    let value = error.value(py);
    let _ = value.setattr("rendered", rendered);
    let _ = value.setattr("diagnostics", list);
    error
}

/// Compile `source` with the `--set` arguments `set`.
fn compile_source(
    py: Python<'_>,
    source: &Source,
    model: Option<String>,
    set: &[String],
) -> PyResult<(System, SourceMap)> {
    let (system, sources, diags) = match source {
        Source::File(path) => {
            let args = ModelArgs {
                file: path.clone(),
                model,
                set: set.to_vec(),
                color: Color::Never,
                no_simplify: false,
                derivation: DerivationArg::Auto,
            };
            let (compiled, sources, diags) = emtm::run::diagnose(&args).map_err(value_error)?;
            (compiled.map(|c| c.system), sources, diags)
        }
        Source::Text(text) => {
            let options = CompileOptions {
                model,
                overrides: emtm::load::overrides(set).map_err(value_error)?,
                ..CompileOptions::default()
            };
            let compilation = pipeline::compile_text("<string>.emtm", text, &options);
            (compilation.system, compilation.sources, compilation.diags)
        }
    };
    match system {
        Some(system) if !diags.has_errors() => Ok((system, sources)),
        _ => Err(compile_error(py, &sources, &diags)),
    }
}

/// `--set` arguments from `{name: value}`: a string is a quantity as on the command line
/// (`"450 kg"`), a number is in SI (given the unit of the parameter's dimension).
fn set_arguments(
    system: Option<&System>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (key, value) in set.iter() {
        let name: String = key.extract()?;
        if let Ok(text) = value.extract::<String>() {
            out.push(format!("{name}={text}"));
            continue;
        }
        let number: f64 = value.extract().map_err(|_| {
            value_error(format!(
                "set[{name:?}]: give a number (SI) or a string such as \"450 kg\""
            ))
        })?;
        let unit = system
            .and_then(|s| s.params.iter().find(|p| p.name == name))
            .map(|p| p.dim.unit_syntax())
            .filter(|u| u != "1");
        out.push(match unit {
            Some(unit) => format!("{name}={number:?} {unit}"),
            None => format!("{name}={number:?}"),
        });
    }
    Ok(out)
}

fn has_numbers(set: Option<&Bound<'_, PyDict>>) -> bool {
    set.is_some_and(|d| d.values().iter().any(|v| v.extract::<String>().is_err()))
}

fn build(
    py: Python<'_>,
    source: Source,
    model: Option<String>,
    set: Vec<String>,
) -> PyResult<NativeModel> {
    let (system, _) = compile_source(py, &source, model.clone(), &set)?;
    let code = CompiledModel::build(&system, Backend::Jit).map_err(value_error)?;
    Ok(NativeModel {
        source,
        model,
        set,
        system,
        code,
    })
}

/// `compile(path_or_text, model=None, set=None)`: a path to an existing file (imports
/// relative to it), or the text of a model (imports: the standard library).
#[pyfunction]
#[pyo3(signature = (path_or_text, model=None, set=None))]
fn compile(
    py: Python<'_>,
    path_or_text: &str,
    model: Option<String>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<NativeModel> {
    let is_file = !path_or_text.contains('\n') && Path::new(path_or_text).is_file();
    let source = if is_file {
        Source::File(PathBuf::from(path_or_text))
    } else {
        Source::Text(path_or_text.to_string())
    };
    // Numbers are SI: their units come from the parameters' dimensions, known after a
    // first compilation.
    let plain = if has_numbers(set) {
        Some(compile_source(py, &source, model.clone(), &[])?.0)
    } else {
        None
    };
    let set = set_arguments(plain.as_ref(), set)?;
    build(py, source, model, set)
}

fn names_units<'a>(items: impl Iterator<Item = (&'a str, String)>) -> Vec<(String, String)> {
    items.map(|(n, u)| (n.to_string(), u)).collect()
}

#[pymethods]
impl NativeModel {
    /// The model's name.
    #[getter]
    fn name(&self) -> String {
        self.system.name.clone()
    }

    /// `(name, SI unit)` of each coordinate, in order.
    #[getter]
    fn coordinates(&self) -> Vec<(String, String)> {
        names_units(
            self.system
                .coords
                .iter()
                .map(|c| (c.name.as_str(), c.dim.unit_syntax())),
        )
    }

    /// `(name, SI unit)` of each first-order state, in order.
    #[getter]
    fn states(&self) -> Vec<(String, String)> {
        names_units(
            self.system
                .states
                .iter()
                .map(|s| (s.name.as_str(), s.dim.unit_syntax())),
        )
    }

    /// The names of the solver state y: coordinates, their rates, states.
    #[getter]
    fn y_names(&self) -> Vec<String> {
        self.system.y_names()
    }

    /// `(name, value in SI, SI unit, declared unit or None, computed from others)` of each
    /// parameter.
    #[getter]
    fn parameters(&self) -> Vec<(String, f64, String, Option<String>, bool)> {
        self.system
            .params
            .iter()
            .map(|p| {
                (
                    p.name.clone(),
                    p.value,
                    p.dim.unit_syntax(),
                    p.unit_text.clone(),
                    p.derived,
                )
            })
            .collect()
    }

    /// `(name, unit)` of each output, in the unit its values are reported in.
    #[getter]
    fn outputs(&self) -> Vec<(String, String)> {
        self.system
            .outputs
            .iter()
            .map(|o| {
                (
                    o.name.clone(),
                    o.unit_text.clone().unwrap_or_else(|| o.dim.unit_syntax()),
                )
            })
            .collect()
    }

    /// The `--set` arguments the model was compiled with.
    #[getter]
    fn set_arguments(&self) -> Vec<String> {
        self.set.clone()
    }

    /// A copy compiled with more `--set` values (a dict as for `compile`).
    fn with_set(&self, py: Python<'_>, set: &Bound<'_, PyDict>) -> PyResult<NativeModel> {
        let mut all = self.set.clone();
        let added = set_arguments(Some(&self.system), Some(set))?;
        let names: Vec<&str> = added
            .iter()
            .filter_map(|a| a.split_once('=').map(|(n, _)| n))
            .collect();
        all.retain(|a| a.split_once('=').is_none_or(|(n, _)| !names.contains(&n)));
        all.extend(added);
        build(py, self.source.clone(), self.model.clone(), all)
    }

    /// M, f, q̈, g, energies and outputs at a state (SI), as `emtm eval` computes them.
    #[pyo3(signature = (q=None, qd=None, x=None, t=0.0))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        q: Option<Vec<f64>>,
        qd: Option<Vec<f64>>,
        x: Option<Vec<f64>>,
        t: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = self.code.default_prepared();
        let dims = self.code.dims();
        let (n, n_x) = (dims.n_coords, dims.n_states);
        let mut y = vec![0.0; dims.n_y()];
        self.code.initial_state(&p, &mut y);
        for (part, values, offset, len) in
            [("q", &q, 0, n), ("qd", &qd, n, n), ("x", &x, 2 * n, n_x)]
        {
            if let Some(values) = values {
                if values.len() != len {
                    return Err(value_error(format!(
                        "{part} has {} values; the model has {len}",
                        values.len()
                    )));
                }
                y[offset..offset + len].copy_from_slice(values);
            }
        }
        let e = emit::evaluate(&self.system, &self.code, t, &y, &p);
        let out = PyDict::new(py);
        out.set_item("t", e.t)?;
        out.set_item("coordinates", e.coordinate_names())?;
        out.set_item("states", e.state_names())?;
        out.set_item(
            "y_names",
            e.y.iter().map(|(k, _)| k.clone()).collect::<Vec<_>>(),
        )?;
        out.set_item(
            "y",
            PyArray1::from_vec(py, e.y.iter().map(|(_, v)| *v).collect()),
        )?;
        let m = PyArray1::from_vec(py, e.mass_matrix.clone()).reshape([n, n])?;
        out.set_item("M", m)?;
        out.set_item("f", PyArray1::from_vec(py, e.forcing.clone()))?;
        out.set_item("g", PyArray1::from_vec(py, e.state_rates.clone()))?;
        out.set_item(
            "qdd",
            e.accelerations.clone().map(|a| PyArray1::from_vec(py, a)),
        )?;
        out.set_item(
            "M_eigenvalues",
            e.eigenvalues.clone().map(|a| PyArray1::from_vec(py, a)),
        )?;
        out.set_item("M_condition", e.condition)?;
        out.set_item("T", e.kinetic)?;
        out.set_item("V", e.potential)?;
        let outputs = PyDict::new(py);
        for (name, value) in &e.outputs {
            outputs.set_item(name, value)?;
        }
        out.set_item("outputs_si", outputs)?;
        Ok(out)
    }

    /// Integrate from t = 0; the columns (name → numpy array), their units, the event log,
    /// the run's statistics and its failure, if any.
    #[pyo3(signature = (t_end=None, dt_out=None, rtol=None, atol=None, solver="dopri5"))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        t_end: Option<f64>,
        dt_out: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
        solver: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let solver = parse_solver(solver)?;
        let settings = RunSettings {
            t_end,
            dt_out,
            rtol,
            atol,
        }
        .or(self.system.run_settings());
        check_settings(&settings)?;
        let own = self.system.y_atol();
        let atol = if own.iter().all(Option::is_none) {
            AbsoluteTolerance::Scalar(settings.atol())
        } else {
            AbsoluteTolerance::PerComponent(
                own.into_iter()
                    .map(|a| a.unwrap_or(settings.atol()))
                    .collect(),
            )
        };
        let options: BuildOptions = emtm::run::build_options(solver);
        let with_jacobian;
        let code = if options.jacobian {
            with_jacobian = CompiledModel::build_with(&self.system, Backend::Jit, options)
                .map_err(value_error)?;
            &with_jacobian
        } else {
            &self.code
        };
        let (t_end, config) = (settings.t_end(), settings.config_with(atol));
        let start = std::time::Instant::now();
        // The plan is made on the integrating side: it holds the model as `&dyn Model`.
        let (solution, kind) = py.detach(move || {
            let plan = RunPlan::new(code, t_end, config);
            let kind = emtm::run::resolve_solver(solver, &plan);
            (plan.simulate(kind.make().as_mut()), kind)
        });
        let wall = start.elapsed().as_secs_f64();

        let columns = PyDict::new(py);
        let units = PyDict::new(py);
        let n_rows = solution.n_samples();
        columns.set_item("time", PyArray1::from_vec(py, solution.times.clone()))?;
        units.set_item("time", "s")?;
        let list = emtm::stream::all_columns(&self.system, false);
        let n_y = solution.n_y;
        let n_out = solution.n_outputs;
        for (index, column) in list.iter().enumerate() {
            let values: Vec<f64> = if index < n_y {
                (0..n_rows)
                    .map(|i| solution.values[i * n_y + index])
                    .collect()
            } else if index < n_y + n_out {
                let k = index - n_y;
                let scale = code.output_scales[k];
                (0..n_rows)
                    .map(|i| solution.outputs[i * n_out + k] / scale)
                    .collect()
            } else if column.name == "segment" && column.integer {
                (0..n_rows).map(|i| solution.segments[i] as f64).collect()
            } else {
                let k = index - n_y - n_out - 1;
                let n_d = solution.n_discrete;
                (0..n_rows)
                    .map(|i| solution.discrete[i * n_d + k])
                    .collect()
            };
            columns.set_item(&column.name, PyArray1::from_vec(py, values))?;
            units.set_item(&column.name, column.unit.clone().or(column.coding.clone()))?;
        }
        let events = PyList::empty(py);
        for record in &solution.events {
            let item = PyDict::new(py);
            item.set_item("seq", record.seq)?;
            item.set_item("time", record.time)?;
            item.set_item("round", record.round)?;
            item.set_item("event", &record.name)?;
            item.set_item("discrete_before", record.discrete_before.clone())?;
            item.set_item("discrete_after", record.discrete_after.clone())?;
            events.append(item)?;
        }
        let stats = PyDict::new(py);
        let s = &solution.stats;
        stats.set_item("solver", kind.name())?;
        stats.set_item("accepted_steps", s.n_accepted_steps)?;
        stats.set_item("rejected_steps", s.n_rejected_steps)?;
        stats.set_item("rhs_evaluations", s.n_rhs_evals)?;
        stats.set_item("jacobian_evaluations", s.n_jacobian_evals)?;
        stats.set_item("lu_decompositions", s.n_lu_decompositions)?;
        stats.set_item("events", s.n_events)?;
        stats.set_item("rows", n_rows)?;
        stats.set_item("wall_seconds", wall)?;
        let out = PyDict::new(py);
        out.set_item("columns", columns)?;
        out.set_item("units", units)?;
        out.set_item("events", events)?;
        out.set_item("stats", stats)?;
        let y_names = code.y_names();
        out.set_item(
            "failure",
            solution.failure.as_ref().map(|f| f.describe(&y_names)),
        )?;
        Ok(out)
    }

    /// `emtm run --samples N` into `results`: the same code, so the same bits; the path of
    /// `summary.json`. Extra arguments (`--seed`, `--threads`, …) in `args`.
    fn sample_into(
        &self,
        py: Python<'_>,
        results: PathBuf,
        args: Vec<String>,
        summary_name: String,
    ) -> PyResult<PathBuf> {
        let file = match &self.source {
            Source::File(path) => path.clone(),
            Source::Text(text) => {
                // Written under a name of this process and renamed into place, so that shards
                // sharing `results` never read a file another is writing.
                let path = results.join("model.emtm");
                std::fs::create_dir_all(&results).map_err(value_error)?;
                if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
                    let temporary = results.join(format!(".model.emtm.{}.tmp", std::process::id()));
                    std::fs::write(&temporary, text).map_err(value_error)?;
                    std::fs::rename(&temporary, &path).map_err(value_error)?;
                }
                path
            }
        };
        let mut argv: Vec<String> = vec!["emtm".into(), "run".into(), file.display().to_string()];
        if let Some(model) = &self.model {
            argv.extend(["--model".into(), model.clone()]);
        }
        for set in &self.set {
            argv.extend(["--set".into(), set.clone()]);
        }
        argv.extend([
            "--results".into(),
            results.display().to_string(),
            "--quiet".into(),
        ]);
        argv.extend(args);
        // A summary left by an earlier run in `results` is no result of this one.
        let summary = results.join(summary_name);
        match std::fs::remove_file(&summary) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(value_error(e)),
        }
        let code = py.detach(|| emtm::main_with_args(argv));
        if code != std::process::ExitCode::SUCCESS && !summary.is_file() {
            return Err(value_error(
                "the Monte-Carlo run failed before writing its summary (its message is on standard error)",
            ));
        }
        Ok(summary)
    }
}

fn parse_solver(name: &str) -> PyResult<SolverArg> {
    Ok(match name {
        "auto" => SolverArg::Auto,
        "explicit" => SolverArg::Explicit,
        "dopri5" => SolverArg::Dopri5,
        "tsit5" => SolverArg::Tsit5,
        "vern7" => SolverArg::Vern7,
        "dop853" => SolverArg::Dop853,
        "radau5" => SolverArg::Radau5,
        other => {
            return Err(value_error(format!(
                "solver {other:?}: one of \"auto\", \"explicit\", \"dopri5\", \"tsit5\", \"vern7\", \"dop853\", \"radau5\""
            )));
        }
    })
}

/// The bounds `emtm run` holds its settings to.
fn check_settings(settings: &RunSettings) -> PyResult<()> {
    let (t_end, dt_out) = (settings.t_end(), settings.dt_out());
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(value_error(format!(
            "t_end = {t_end}: must be a positive time"
        )));
    }
    if !(dt_out.is_finite() && dt_out > 0.0) {
        return Err(value_error(format!(
            "dt_out = {dt_out}: must be a positive time"
        )));
    }
    if (t_end / dt_out).ceil() + 1.0 > MAX_OUTPUT_ROWS {
        return Err(value_error("dt_out is too small for t_end: too many rows"));
    }
    let rtol = settings.rtol();
    if !(MIN_RTOL..1.0).contains(&rtol) {
        return Err(value_error(format!(
            "rtol = {rtol}: must be at least {MIN_RTOL:e} and less than 1"
        )));
    }
    let atol = settings.atol();
    if !(atol.is_finite() && atol > 0.0) {
        return Err(value_error(format!(
            "atol = {atol}: must be a finite positive number"
        )));
    }
    Ok(())
}

/// `merge(summaries, output)`: `emtm merge SUMMARY... -o OUTPUT`, the shards of one run
/// combined into the summary a single run writes; the exit code (2 when it refuses, with its
/// message on standard error).
#[pyfunction]
fn merge(py: Python<'_>, summaries: Vec<PathBuf>, output: PathBuf) -> i32 {
    let mut argv: Vec<String> = vec!["emtm".into(), "merge".into()];
    argv.extend(summaries.iter().map(|p| p.display().to_string()));
    argv.extend(["-o".into(), output.display().to_string()]);
    let code = py.detach(|| emtm::main_with_args(argv));
    if code == std::process::ExitCode::SUCCESS {
        0
    } else {
        2
    }
}

#[pymodule]
fn _emtm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_class::<NativeModel>()?;
    m.add("CompileError", m.py().get_type::<CompileError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
