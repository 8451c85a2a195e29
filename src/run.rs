//! The subcommands.

use std::io::{IsTerminal, Write};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::diag::render::render;
use emtm_compiler::diag::{Diagnostics, SourceMap};
use emtm_compiler::emit;
use emtm_compiler::pipeline::{self, CompileOptions, System, Timings};
use emtm_runtime::model::Model;
use emtm_runtime::run::{RunPlan, RunSettings};
use emtm_runtime::solvers::{
    AbsoluteTolerance, Config, MAX_OUTPUT_ROWS, MIN_RTOL, SolverKind, select,
};

use emtm_compiler::symbolic::lagrange::Form;

use crate::cli::{
    BackendArg, Color, CompileArgs, DerivationArg, Emit, EvalArgs, EvalFormat, ModelArgs, RunArgs,
    SolverArg,
};
use crate::load;
use crate::number::{Compact, Number, count};

pub struct Compiled {
    pub system: System,
    pub timings: Timings,
}

/// Compile and print diagnostics; `None` (after printing) on errors.
pub(crate) fn compile_model(
    args: &ModelArgs,
) -> Result<(Option<Compiled>, SourceMap, Diagnostics)> {
    let (compiled, sources, diags) = diagnose(args)?;
    if !diags.items.is_empty() {
        let color = match args.color {
            Color::Always => true,
            Color::Never => false,
            Color::Auto => std::io::stderr().is_terminal(),
        };
        eprint!("{}", render(&diags.items, &sources, color));
    }
    Ok((compiled, sources, diags))
}

/// Compile without printing: the system if it compiled, the sources and the diagnostics in
/// source order, from the function editors check with too.
pub fn diagnose(args: &ModelArgs) -> Result<(Option<Compiled>, SourceMap, Diagnostics)> {
    let (mut sources, root) = load::read_root(&args.file)?;
    let options = CompileOptions {
        model: args.model.clone(),
        overrides: load::overrides(&args.set)?,
        simplify: !args.no_simplify,
        form: match args.derivation {
            DerivationArg::Auto => None,
            DerivationArg::Christoffel => Some(Form::Christoffel),
            DerivationArg::Momentum => Some(Form::Momentum),
            DerivationArg::Composite => Some(Form::Composite),
        },
    };
    let mut timings = Timings::default();
    let checked = pipeline::check(&mut sources, root, &load::FsLoader, &options, &mut timings);
    let compiled = checked.system.map(|system| Compiled { system, timings });
    Ok((compiled, sources, checked.diagnostics))
}

pub fn check(args: &ModelArgs) -> Result<ExitCode> {
    let (compiled, _, diags) = compile_model(args)?;
    match compiled {
        Some(c) if !diags.has_errors() => {
            let mut parts = vec![
                count(c.system.n_coords() as u64, "coordinate", "coordinates"),
                count(c.system.states.len() as u64, "state", "states"),
                count(c.system.params.len() as u64, "parameter", "parameters"),
            ];
            if !c.system.discretes.is_empty() {
                let n = c.system.discretes.len() as u64;
                parts.push(count(n, "discrete variable", "discrete variables"));
            }
            if !c.system.events.is_empty() {
                parts.push(count(c.system.events.len() as u64, "event", "events"));
            }
            eprintln!("ok: model `{}` ({})", c.system.name, parts.join(", "));
            Ok(ExitCode::SUCCESS)
        }
        _ => {
            eprintln!(
                "{} error{} found",
                diags.error_count(),
                if diags.error_count() == 1 { "" } else { "s" }
            );
            Ok(ExitCode::from(1))
        }
    }
}

pub(crate) fn backend(arg: BackendArg) -> Backend {
    match arg {
        BackendArg::Jit => Backend::Jit,
        BackendArg::Interpreter => Backend::Interpreter,
    }
}

pub fn compile(args: &CompileArgs) -> Result<ExitCode> {
    let (compiled, _, _) = compile_model(&args.model)?;
    let Some(c) = compiled else {
        return Ok(ExitCode::from(1));
    };
    // Formatted in memory, so that only writing it out is an output error.
    let mut text = Vec::new();
    match args.emit {
        Emit::Summary => {
            let model = CompiledModel::build(&c.system, Backend::Jit)?;
            emit::summary(&mut text, &c.system, &c.timings, &model)?;
        }
        Emit::Equations => emit::equations(&mut text, &c.system)?,
        Emit::Latex => emit::latex(&mut text, &c.system)?,
        Emit::Json => emit::json(&mut text, &c.system)?,
    }
    write_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}

pub fn eval(args: &EvalArgs) -> Result<ExitCode> {
    let (compiled, _, _) = compile_model(&args.model)?;
    let Some(c) = compiled else {
        return Ok(ExitCode::from(1));
    };
    let model = CompiledModel::build(&c.system, backend(args.backend))?;
    let p = model.default_prepared();
    let dims = model.dims();
    let mut y = vec![0.0; dims.n_y()];
    model.initial_state(&p, &mut y);
    let mut t = 0.0;
    if let Some(at) = &args.at {
        t = crate::at_state::parse_state(at, &mut y, dims.n_coords, dims.n_states)?;
    }
    let evaluation = emit::evaluate(&c.system, &model, t, &y, &p);
    let mut text = Vec::new();
    match args.format {
        EvalFormat::Json => evaluation.write_json(&mut text)?,
        EvalFormat::Text => {
            text = crate::eval_text::render(&c.system.name, &evaluation).into_bytes();
        }
    }
    write_stdout(&text)?;
    Ok(ExitCode::SUCCESS)
}

/// A failure to write a result (a full disk, a closed terminal): exit 1, not a usage error.
#[derive(Debug)]
pub struct OutputError {
    target: String,
    source: anyhow::Error,
}

impl OutputError {
    pub fn wrap(target: impl Into<String>, source: impl Into<anyhow::Error>) -> anyhow::Error {
        anyhow::Error::new(OutputError {
            target: target.into(),
            source: source.into(),
        })
    }
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write {}", self.target)
    }
}

impl std::error::Error for OutputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.source)
    }
}

fn write_stdout(bytes: &[u8]) -> Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(bytes)
        .and_then(|()| stdout.flush())
        .map_err(|e| OutputError::wrap("standard output", e))
}

/// Where `-o` sends the trajectory.
enum Destination {
    None,
    Stdout,
    File(std::path::PathBuf, std::fs::File),
}

impl Destination {
    fn name(&self) -> String {
        match self {
            Destination::None => String::new(),
            Destination::Stdout => "standard output".into(),
            Destination::File(path, _) => path.display().to_string(),
        }
    }
}

/// The tolerances the command line gives, checked, and the model's where it gives none, also
/// checked (`--rtol` and the model-wide `--atol`; the per-state ones are [`state_tolerances`]).
fn tolerances(args: &RunArgs, model: &RunSettings) -> Result<RunSettings> {
    let rtol = match &args.rtol {
        Some(text) => {
            let rtol = load::number(text, "--rtol")?;
            check_rtol(rtol).map_err(|e| anyhow::anyhow!("`--rtol {text}`: {e}"))?;
            Some(rtol)
        }
        None => {
            if let Some(rtol) = model.rtol {
                check_rtol(rtol)
                    .map_err(|e| anyhow::anyhow!("the model's `rtol = {}`: {e}", Number(rtol)))?;
            }
            None
        }
    };
    let scalars: Vec<&String> = args
        .atol
        .iter()
        .filter(|text| !text.contains('='))
        .collect();
    if scalars.len() > 1 {
        bail!("`--atol` gives the model-wide tolerance more than once");
    }
    let atol = match scalars.first() {
        Some(text) => {
            let atol = load::number(text, "--atol")?;
            check_atol(atol).map_err(|e| anyhow::anyhow!("`--atol {text}`: {e}"))?;
            Some(atol)
        }
        None => {
            if let Some(atol) = model.atol {
                check_atol(atol)
                    .map_err(|e| anyhow::anyhow!("the model's `atol = {}`: {e}", Number(atol)))?;
            }
            None
        }
    };
    Ok(RunSettings {
        rtol,
        atol,
        ..RunSettings::default()
    })
}

/// Each state's absolute tolerance: a state's own `atol` (in the model, or `--atol
/// NAME=VALUE`) takes the place of the model-wide `atol`.
fn state_tolerances(args: &RunArgs, system: &System, atol: f64) -> Result<AbsoluteTolerance> {
    let per_state = args.atol.iter().filter(|text| text.contains('='));
    let mut own = system.y_atol();
    let (names, dims) = (system.y_names(), system.y_dims());
    for text in per_state {
        let (name, value) = text.split_once('=').unwrap_or((text, ""));
        let name = name.trim();
        let Some(index) = names.iter().position(|n| n == name) else {
            bail!(
                "`--atol {text}`: the model has no state `{name}` (its states: {})",
                names.join(", ")
            );
        };
        own[index] = Some(
            state_tolerance(value, dims[index])
                .map_err(|e| anyhow::anyhow!("`--atol {text}`: {e}"))?,
        );
    }
    if own.iter().all(Option::is_none) {
        return Ok(AbsoluteTolerance::Scalar(atol));
    }
    Ok(AbsoluteTolerance::PerComponent(
        own.into_iter().map(|a| a.unwrap_or(atol)).collect(),
    ))
}

/// A warning for each state whose peak over the run (at step ends and rows) stays more than ten times below
/// `atol / rtol`: its error is weighed by the absolute tolerance alone, so even at its peak
/// it has a digit or more fewer than `rtol` asks for (Robertson's `y2`, about 4e-5 at most,
/// against the default 1e-11). States that are zero throughout are no concern.
fn tolerance_warnings(config: &Config, peaks: &[f64], y_names: &[String]) -> Vec<String> {
    let atol = |index: usize| match &config.atol {
        AbsoluteTolerance::Scalar(atol) => *atol,
        AbsoluteTolerance::PerComponent(atol) => atol[index],
    };
    let rtol = config.rtol;
    peaks
        .iter()
        .enumerate()
        .filter(|&(index, &peak)| peak > 0.0 && peak * rtol < 0.1 * atol(index))
        .map(|(index, &peak)| {
            let name = y_names.get(index).map_or("?", String::as_str);
            let digits = (peak / atol(index)).log10().max(0.0);
            format!(
                "warning: state `{name}` stays far below its absolute tolerance's reach: at most {} \
                 in magnitude against atol {} (rtol {}), so it has about {digits:.1} correct digits \
                 at its peak, not {:.0}; give it its own, e.g. `--atol {name}={}`, or \
                 `atol = ...` on its declaration",
                Number(peak),
                Number(atol(index)),
                Number(rtol),
                -rtol.log10(),
                Number(suggested_atol(peak * rtol * 1e-3))
            )
        })
        .collect()
}

/// `value` rounded down to one significant digit, for a suggestion.
fn suggested_atol(value: f64) -> f64 {
    let scale = 10_f64.powf(value.log10().floor());
    (value / scale).floor() * scale
}

/// `VALUE` of `--atol NAME=VALUE` in SI: a number in the state's SI unit, or a quantity of
/// its dimension.
fn state_tolerance(value: &str, dim: emtm_compiler::units::Dimension) -> Result<f64, String> {
    let (number, unit) =
        emtm_compiler::units::parse_quantity(value.trim()).map_err(|e| e.to_string())?;
    if unit.dim != dim && unit.dim != emtm_compiler::units::Dimension::DIMENSIONLESS {
        return Err(format!(
            "expected {}, got {}",
            dim.describe(),
            unit.dim.describe()
        ));
    }
    let atol = number * unit.scale;
    check_atol(atol)?;
    Ok(atol)
}

fn check_rtol(rtol: f64) -> Result<(), String> {
    // Below about 100 ε no step can meet the relative tolerance in f64 arithmetic.
    if (MIN_RTOL..1.0).contains(&rtol) {
        Ok(())
    } else {
        Err(format!(
            "must be at least {} and less than 1",
            Number(MIN_RTOL)
        ))
    }
}

fn check_atol(atol: f64) -> Result<(), String> {
    if atol.is_finite() && atol > 0.0 {
        Ok(())
    } else {
        Err("must be a finite positive number".into())
    }
}

/// The time span and solver settings of a run: the command line's, else the model's
/// `simulation` block's, else `emtm run`'s defaults ([`RunSettings`]).
pub(crate) struct Setup {
    pub t_end: f64,
    pub dt_out: f64,
    pub config: Config,
}

pub(crate) fn setup(args: &RunArgs, system: &System) -> Result<Setup> {
    let model = system.run_settings();
    let parse_time = |text: &Option<String>, option: &str| {
        text.as_ref().map(|t| load::time(t, option)).transpose()
    };
    let span = RunSettings {
        t_end: parse_time(&args.t_end, "--t-end")?,
        dt_out: parse_time(&args.dt_out, "--dt-out")?,
        ..RunSettings::default()
    }
    .or(model);
    let (t_end, dt_out) = (span.t_end(), span.dt_out());
    // Rows are streamed to the output, but an absurd grid would still fill the disk (and the
    // solver's grid), so it is refused up front.
    let n_rows = (t_end / dt_out).ceil() + 1.0;
    if n_rows > MAX_OUTPUT_ROWS {
        bail!(
            "--dt-out {} s over {} s would write {n_rows:.0} rows (at most {MAX_OUTPUT_ROWS:.0}); choose a larger --dt-out",
            Number(dt_out),
            Number(t_end)
        );
    }
    let settings = tolerances(args, &model)?.or(span);
    let atol = state_tolerances(args, system, settings.atol())?;
    Ok(Setup {
        t_end,
        dt_out,
        config: settings.config_with(atol),
    })
}

/// What a run with the solver `arg` needs compiled: the symbolic Jacobian when the solver is
/// implicit, or may be (`auto`, whose stiffness test also uses it), since it is exact and
/// costs one evaluation where differencing costs `n`.
pub fn build_options(arg: SolverArg) -> BuildOptions {
    BuildOptions {
        jacobian: matches!(arg, SolverArg::Radau5 | SolverArg::Auto),
    }
}

/// The solver `arg` names. `explicit` is the explicit pair for the run's tolerance
/// ([`select::explicit_for`]). `auto` runs the stiffness test ([`select::auto`]) on the run
/// `plan` (its model from the initial state with its inputs, over `[0, t_end]` with its
/// tolerances), and says on standard error what it chose and why. A model that cannot be
/// evaluated there gets dopri5; the run then reports the evaluation's error itself.
pub fn resolve_solver(arg: SolverArg, plan: &RunPlan<'_>) -> SolverKind {
    match arg {
        SolverArg::Explicit => select::explicit_for(plan.config.rtol),
        SolverArg::Dopri5 => SolverKind::Dopri5,
        SolverArg::Tsit5 => SolverKind::Tsit5,
        SolverArg::Vern7 => SolverKind::Vern7,
        SolverArg::Dop853 => SolverKind::Dop853,
        SolverArg::Radau5 => SolverKind::Radau5,
        SolverArg::Auto => {
            let y_names = plan.model.y_names();
            let choice = plan
                .system()
                .map_err(|error| error.to_string())
                .and_then(|mut system| {
                    let y0 = system.initial_state();
                    select::auto(&mut system, 0.0, &y0, plan.t_end, &plan.config)
                        .map_err(|error| error.describe(&y_names))
                });
            match choice {
                Ok(choice) => {
                    eprintln!("solver auto: {}", choice.describe());
                    choice.kind
                }
                Err(reason) => {
                    eprintln!("solver auto: dopri5 (the stiffness test failed: {reason})");
                    SolverKind::Dopri5
                }
            }
        }
    }
}

/// The work of an implicit solver for the run summary: `, 12 Jacobians, 40 LU
/// decompositions` (nothing for explicit solvers, whose counters are 0).
pub(crate) fn implicit_work(kind: SolverKind, stats: &emtm_runtime::integrate::Stats) -> String {
    if !kind.is_implicit() {
        return String::new();
    }
    format!(
        ", {}, {}",
        count(stats.n_jacobian_evals, "Jacobian", "Jacobians"),
        count(
            stats.n_lu_decompositions,
            "LU decomposition",
            "LU decompositions"
        )
    )
}

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    // Any Monte-Carlo option makes the run a Monte-Carlo one (and then needs a sample count).
    if args.samples.is_some()
        || args.replay_sample.is_some()
        || args.shard.is_some()
        || args.results.is_some()
        || args.seed.is_some()
        || args.cycles.is_some()
        || args.threads.is_some()
        || args.keep_trajectories > 0
    {
        return crate::sample::run(args);
    }
    let (compiled, sources, _) = compile_model(&args.model)?;
    let Some(c) = compiled else {
        return Ok(ExitCode::from(1));
    };
    let Setup {
        t_end,
        dt_out: _,
        config,
    } = setup(args, &c.system)?;
    if !c.system.sampling.random.is_empty() {
        eprintln!(
            "note: the random parameters take their nominal values; `--samples N` runs a Monte-Carlo study"
        );
    }

    let list = crate::stream::all_columns(&c.system, args.energy);
    let selection = if args.columns.is_empty() {
        None
    } else {
        Some(crate::columns::select(&list, &args.columns)?)
    };
    // The file is opened before the run, so that a bad path fails in a millisecond, not after
    // the whole integration.
    if let Some(path) = &args.output
        && let Some(source) = sources
            .files()
            .find(|(_, file)| same_file(path, &file.name))
    {
        bail!(
            "`-o {}` would overwrite the model file {}",
            path.display(),
            source.1.name
        );
    }
    // The event log's destination is checked before anything is written anywhere.
    if let Some(path) = &args.events {
        if path.as_os_str() == "-" && args.output.as_ref().is_some_and(|o| o.as_os_str() == "-") {
            bail!("`--events -` and `-o -` cannot both write to standard output");
        }
        if sources.files().any(|(_, file)| same_file(path, &file.name))
            || args
                .output
                .as_ref()
                .is_some_and(|o| o == path || same_file(path, &o.display().to_string()))
        {
            bail!(
                "`--events {}` would overwrite an input or the trajectory",
                path.display()
            );
        }
    }
    let destination = match &args.output {
        None => Destination::None,
        Some(path) if path.as_os_str() == "-" => Destination::Stdout,
        Some(path) => Destination::File(
            path.clone(),
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        ),
    };
    let target = destination.name();
    let model =
        CompiledModel::build_with(&c.system, backend(args.backend), build_options(args.solver))?;
    let plan = RunPlan::new(&model, t_end, config);
    let y_names = model.y_names();
    let columns = crate::stream::Columns {
        model: &model,
        energy: args.energy,
    };
    // Every column after `time` and `y`, for the warnings about NaN outputs.
    let output_names: Vec<String> = list[y_names.len()..]
        .iter()
        .map(|c| c.header.clone())
        .collect();
    let kind = resolve_solver(args.solver, &plan);
    let sink = match destination {
        Destination::None => crate::stream::Sink::None,
        Destination::Stdout => crate::stream::Sink::Csv(Box::new(std::io::stdout().lock())),
        Destination::File(path, file) if crate::columnar::is_parquet(&path) => {
            let provenance = provenance(&c.system, &sources, args, kind, &plan);
            crate::stream::Sink::Parquet(file, provenance)
        }
        Destination::File(_, file) => crate::stream::Sink::Csv(Box::new(file)),
    };
    let mut stream = crate::stream::CsvStream::new(columns, sink, &list, selection)
        .map_err(|e| OutputError::wrap(&target, e))?;
    let events_target = match &args.events {
        Some(path) if path.as_os_str() == "-" => "standard output".to_string(),
        Some(path) => path.display().to_string(),
        None => String::new(),
    };
    if let Some(path) = &args.events {
        let out: Box<dyn Write> = if path.as_os_str() == "-" {
            Box::new(std::io::stdout())
        } else {
            Box::new(
                std::fs::File::create(path)
                    .with_context(|| format!("cannot create {}", path.display()))?,
            )
        };
        let log = crate::event_log::EventLog::new(out, &model)
            .map_err(|e| OutputError::wrap(&events_target, e))?;
        stream = stream.with_event_log(log);
    }

    let mut solver = kind.make();
    let start = Instant::now();
    // The rows are streamed instead of recorded.
    let result = plan.run(solver.as_mut(), &mut stream);
    let wall = start.elapsed().as_secs_f64();
    let (stats, events, failure) = match result {
        Ok(outcome) => (outcome.stats, outcome.events, None),
        Err(failure) => {
            let failure = *failure;
            (failure.stats, failure.events, Some(failure.error))
        }
    };
    let n_rows = stream.n_rows();
    // The time the integration reached: a failure's own time, since the last row may lie far
    // behind it on a coarse output grid.
    let t_reached = failure
        .as_ref()
        .map(|f| f.time())
        .filter(|t| t.is_finite())
        .or(stream.last_time())
        .unwrap_or(0.0);
    let tolerance_warnings = tolerance_warnings(&plan.config, stream.state_peaks(), &y_names);
    // A NaN output is written like any value; say so (after the summary), since nothing else
    // would.
    let warnings: Vec<String> = stream
        .non_finite_outputs()
        .map(|bad| {
            format!(
                "warning: output `{}` was not a finite number in {} of {} (first at t = {} s)",
                output_names.get(bad.column).map_or("?", String::as_str),
                bad.n_rows,
                count(n_rows, "row", "rows"),
                Number(bad.first_time)
            )
        })
        .collect();
    let (written, events_written) = stream.finish();
    let written = written.map_err(|e| OutputError::wrap(&target, e));
    let events_written = events_written.map_err(|e| OutputError::wrap(&events_target, e));

    let file_note = match &args.output {
        Some(path) if path.as_os_str() != "-" && written.is_ok() => {
            format!(", {} -> {}", count(n_rows, "row", "rows"), path.display())
        }
        _ => String::new(),
    };
    let planned = if t_reached < t_end {
        format!(" (planned {} s)", Compact(t_end))
    } else {
        String::new()
    };
    eprintln!(
        "{}: t = 0 .. {} s{planned}, {}, {} ({} rejected), {}{}, {:.3} ms{file_note}",
        c.system.name,
        Compact(t_reached),
        solver.name(),
        count(stats.n_accepted_steps, "step", "steps"),
        stats.n_rejected_steps,
        count(stats.n_rhs_evals, "evaluation", "evaluations"),
        implicit_work(kind, &stats),
        wall * 1e3
    );
    for line in crate::event_log::summary_lines(&events) {
        eprintln!("{line}");
    }
    for line in crate::event_log::warning_lines(&events) {
        eprintln!("{line}");
    }
    for warning in warnings.iter().chain(&tolerance_warnings) {
        eprintln!("{warning}");
    }
    if let Some(failure) = &failure {
        eprintln!("error[run-failed]: {}", failure.describe(&y_names));
        if n_rows > 0 && args.output.is_some() && written.is_ok() {
            eprintln!(
                "note: the {} computed before the failure {} written",
                count(n_rows, "output row", "output rows"),
                if n_rows == 1 { "was" } else { "were" }
            );
        }
    }
    written?;
    events_written?;
    Ok(if failure.is_some() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// What a Parquet trajectory's schema metadata says of its run: the model, its fingerprint
/// (as `summary.json` has it), the `--set` values, emtm's version and the solver settings.
fn provenance(
    system: &System,
    sources: &emtm_compiler::diag::SourceMap,
    args: &RunArgs,
    kind: SolverKind,
    plan: &RunPlan<'_>,
) -> Vec<(String, String)> {
    let atol = match &plan.config.atol {
        AbsoluteTolerance::Scalar(atol) => Number(*atol).to_string(),
        AbsoluteTolerance::PerComponent(atol) => atol
            .iter()
            .map(|a| Number(*a).to_string())
            .collect::<Vec<_>>()
            .join(" "),
    };
    [
        ("emtm.version", env!("CARGO_PKG_VERSION").to_string()),
        ("emtm.model", system.name.clone()),
        (
            "emtm.model_fingerprint",
            crate::sample::model_hash(sources, &args.model.set, &system.name),
        ),
        ("emtm.set", args.model.set.join("; ")),
        ("emtm.solver", kind.name().to_string()),
        ("emtm.t_end", Number(plan.t_end).to_string()),
        ("emtm.rtol", Number(plan.config.rtol).to_string()),
        ("emtm.atol", atol),
    ]
    .into_iter()
    .map(|(key, value)| (key.to_string(), value))
    .collect()
}

/// Whether `output` names the existing file `source` (through any spelling or link).
pub(crate) fn same_file(output: &std::path::Path, source: &str) -> bool {
    match (std::fs::canonicalize(output), std::fs::canonicalize(source)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
