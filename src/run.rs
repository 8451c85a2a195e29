//! The subcommands.

use std::io::{IsTerminal, Write};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use emtm_compiler::compiled::{Backend, CompiledModel};
use emtm_compiler::diag::render::render;
use emtm_compiler::diag::{Diagnostics, SourceMap};
use emtm_compiler::pipeline::{self, CompileOptions, System, Timings};
use emtm_runtime::model::Model;
use emtm_runtime::simulate::simulate_model;
use emtm_runtime::solvers::{
    AbsoluteTolerance, Config, Dop853, Dopri5, OutputGrid, Solver, StepSize,
};

use emtm_compiler::symbolic::lagrange::Form;

use crate::cli::{
    BackendArg, Color, CompileArgs, DerivationArg, Emit, EvalArgs, ModelArgs, RunArgs, SolverArg,
};
use crate::load;

/// Smallest relative tolerance `emtm run` accepts (about 100 ε).
const MIN_RTOL: f64 = 1e-14;

/// Largest trajectory `emtm run` records (rows × columns stay well below memory limits).
const MAX_OUTPUT_ROWS: f64 = 20_000_000.0;

struct Compiled {
    system: System,
    timings: Timings,
}

/// Compile and print diagnostics; `None` (after printing) on errors.
fn compile_model(args: &ModelArgs) -> Result<(Option<Compiled>, SourceMap, Diagnostics)> {
    let (mut sources, root) = load::read_root(&args.file)?;
    let options = CompileOptions {
        model: args.model.clone(),
        overrides: load::overrides(&args.set)?,
        simplify: !args.no_simplify,
        form: match args.derivation {
            DerivationArg::Auto => None,
            DerivationArg::Christoffel => Some(Form::Christoffel),
            DerivationArg::Momentum => Some(Form::Momentum),
        },
    };
    let mut diags = Diagnostics::default();
    let mut timings = Timings::default();
    let system = pipeline::compile(
        &mut sources,
        root,
        &load::FsLoader,
        &options,
        &mut diags,
        &mut timings,
    );
    if !diags.items.is_empty() {
        let color = match args.color {
            Color::Always => true,
            Color::Never => false,
            Color::Auto => std::io::stderr().is_terminal(),
        };
        eprint!("{}", render(&diags.items, &sources, color));
    }
    Ok((
        system.map(|system| Compiled { system, timings }),
        sources,
        diags,
    ))
}

pub fn check(args: &ModelArgs) -> Result<ExitCode> {
    let (compiled, _, diags) = compile_model(args)?;
    match compiled {
        Some(c) if !diags.has_errors() => {
            eprintln!(
                "ok: model `{}` ({} coordinates, {} states, {} parameters)",
                c.system.name,
                c.system.n_coords(),
                c.system.states.len(),
                c.system.params.len()
            );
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

fn backend(arg: BackendArg) -> Backend {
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
    let stdout = &mut std::io::stdout().lock();
    match args.emit {
        Emit::Summary => {
            let model = CompiledModel::build(&c.system, Backend::Jit)?;
            crate::emit::summary(stdout, &c.system, &c.timings, &model)?;
        }
        Emit::Equations => crate::emit::equations(stdout, &c.system)?,
        Emit::Latex => crate::emit::latex(stdout, &c.system)?,
        Emit::Json => crate::emit::json(stdout, &c.system)?,
    }
    Ok(ExitCode::SUCCESS)
}

pub fn eval(args: &EvalArgs) -> Result<ExitCode> {
    let (compiled, _, _) = compile_model(&args.model)?;
    let Some(c) = compiled else {
        return Ok(ExitCode::from(1));
    };
    let model = CompiledModel::build(&c.system, backend(args.backend))?;
    let p = model.default_params();
    let dims = model.dims();
    let mut y = vec![0.0; dims.n_y()];
    model.initial_state(&p, &mut y);
    let mut t = 0.0;
    if let Some(at) = &args.at {
        t = crate::emit::parse_state(at, &mut y, dims.n_coords, dims.n_states)?;
    }
    let stdout = &mut std::io::stdout().lock();
    crate::emit::eval_json(stdout, &c.system, &model, t, &y, &p)?;
    Ok(ExitCode::SUCCESS)
}

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    let (compiled, _, _) = compile_model(&args.model)?;
    let Some(c) = compiled else {
        return Ok(ExitCode::from(1));
    };
    let sim = &c.system.simulation;
    let t_end = match &args.t_end {
        Some(t) => load::time(t, "--t-end")?,
        None => sim.t_end.unwrap_or(10.0),
    };
    let dt_out = match &args.dt_out {
        Some(t) => load::time(t, "--dt-out")?,
        None => sim.dt_out.unwrap_or(t_end / 1000.0),
    };
    // Every row is kept in memory until the run ends, so an absurd grid is refused up front.
    let n_rows = (t_end / dt_out).ceil() + 1.0;
    if n_rows > MAX_OUTPUT_ROWS {
        bail!(
            "--dt-out {dt_out} s over {t_end} s would write {n_rows:.0} rows (at most {MAX_OUTPUT_ROWS:.0}); choose a larger --dt-out"
        );
    }
    let rtol = args.rtol.or(sim.rtol).unwrap_or(1e-6);
    let atol = args.atol.or(sim.atol).unwrap_or(rtol * 1e-3);
    // Below about 100 ε no step can meet the relative tolerance in f64 arithmetic.
    if !(rtol.is_finite() && (MIN_RTOL..1.0).contains(&rtol)) {
        bail!("--rtol {rtol:e}: must be between {MIN_RTOL:e} and 1");
    }
    if !(atol.is_finite() && atol > 0.0) {
        bail!("--atol {atol:e}: must be a positive number");
    }
    // The file is opened before the run, so that a bad path fails in a millisecond, not after
    // the whole integration.
    let mut file = match &args.output {
        Some(path) if path.as_os_str() != "-" => Some(std::io::BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        )),
        _ => None,
    };
    let model = CompiledModel::build(&c.system, backend(args.backend))?;
    let config = Config {
        rtol,
        atol: AbsoluteTolerance::Scalar(atol),
        step_size: StepSize::Adaptive {
            initial: None,
            max: f64::INFINITY,
        },
        max_steps: 50_000_000,
        output: OutputGrid::Interval(dt_out),
    };
    let p = model.param_values.clone();
    let prepared = model.default_params();
    let start = Instant::now();
    let mut solver: Box<dyn Solver> = match args.solver {
        SolverArg::Dopri5 => Box::new(Dopri5::new()),
        SolverArg::Dop853 => Box::new(Dop853::new()),
    };
    let mut solution = simulate_model(solver.as_mut(), &model, &p, 0.0, t_end, &config);
    let wall = start.elapsed().as_secs_f64();

    // Outputs are reported in their declared units.
    let n_out = solution.n_outputs;
    if n_out > 0 {
        for (i, v) in solution.outputs.iter_mut().enumerate() {
            *v /= model.output_scales[i % n_out];
        }
    }
    let y_names = model.y_names();
    let mut output_names: Vec<String> = c
        .system
        .outputs
        .iter()
        .map(|o| match &o.unit_text {
            Some(u) => format!("{} [{u}]", o.name),
            None => o.name.clone(),
        })
        .collect();
    if args.energy {
        output_names.push("kinetic_energy [J]".into());
        output_names.push("potential_energy [J]".into());
        let mut outputs = Vec::with_capacity(solution.n_samples() * (n_out + 2));
        for k in 0..solution.n_samples() {
            let y = solution.y(k).context("sample")?;
            let (kinetic, potential) = model.energy(solution.times[k], y, &prepared);
            outputs.extend_from_slice(solution.outputs_at(k).context("sample")?);
            outputs.push(kinetic);
            outputs.push(potential);
        }
        solution.outputs = outputs;
        solution.n_outputs = n_out + 2;
    }
    match &args.output {
        Some(path) if path.as_os_str() == "-" => {
            let stdout = &mut std::io::stdout().lock();
            emtm_runtime::output::csv::write_solution(stdout, &y_names, &output_names, &solution)?;
        }
        Some(path) => {
            let w = file.as_mut().context("output file opened above")?;
            emtm_runtime::output::csv::write_solution(w, &y_names, &output_names, &solution)
                .with_context(|| format!("cannot write {}", path.display()))?;
            w.flush()
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        None => {}
    }
    let s = solution.stats;
    let written = match &args.output {
        Some(p) if p.as_os_str() != "-" => {
            format!(", {} rows -> {}", solution.n_samples(), p.display())
        }
        _ => String::new(),
    };
    eprintln!(
        "{}: t = 0 .. {} s, {}, {} steps ({} rejected), {} evaluations, {:.3} ms{written}",
        c.system.name,
        solution.times.last().copied().unwrap_or(0.0),
        solver.name(),
        s.n_accepted_steps,
        s.n_rejected_steps,
        s.n_rhs_evals,
        wall * 1e3
    );
    if let Some(failure) = &solution.failure {
        eprintln!("error[run-failed]: {}", failure.describe(&y_names));
        if solution.n_samples() > 0 {
            eprintln!(
                "note: the {} samples computed before the failure were written",
                solution.n_samples()
            );
        }
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
