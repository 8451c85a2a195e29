//! `emtm run --samples N`: compile once, run the samples in parallel, stream one row per
//! sample to `samples.csv`, and write the statistics to `summary.json`; `--replay-sample i`
//! reruns one sample with its trajectory.
//!
//! Ctrl-C stops starting samples; the samples already done are written, flagged partial. Both
//! result files appear atomically (written aside, then renamed).

use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use emtm_compiler::compiled::CompiledModel;
use emtm_compiler::diag::SourceMap;
use emtm_compiler::pipeline::System;
use emtm_runtime::model::Model;
use emtm_runtime::monte_carlo::plan::{Factor, Plan};
use emtm_runtime::monte_carlo::random::stream_description;
use emtm_runtime::monte_carlo::runner::{Accumulators, SampleResult, Sampler, Settings};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::SolverKind;
use sha2::{Digest, Sha256};

use crate::cli::RunArgs;
use crate::number::{Number, count};
use crate::result_files;
use crate::run::{OutputError, Setup};
use crate::samples_table::{SamplesParquet, factor_columns};
use crate::summary::{self, Header, Shard, Summary, Unit, WarningEvent};

/// Set by Ctrl-C: no new sample starts.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Whether Monte-Carlo runs take over Ctrl-C and SIGTERM: the `emtm` process's choice
/// ([`catch_interrupts`]), not that of a program calling the library, whose signals stay its
/// own.
static CATCH_INTERRUPTS: AtomicBool = AtomicBool::new(false);

/// Let Monte-Carlo runs catch Ctrl-C and SIGTERM (the binary does, before running a command).
pub fn catch_interrupts() {
    CATCH_INTERRUPTS.store(true, Ordering::Relaxed);
}

/// The samples files being written (CSV and Parquet), removed if a second Ctrl-C ends the
/// process.
static TEMPORARY: std::sync::OnceLock<[PathBuf; 2]> = std::sync::OnceLock::new();

/// Samples per batch and thread: results are folded and written batch by batch.
const BATCH_PER_THREAD: u64 = 64;

pub fn run(args: &RunArgs) -> Result<ExitCode> {
    if args.energy {
        bail!("`--energy` belongs to a single run, not to a Monte-Carlo one");
    }
    if args.replay_sample.is_none() {
        let single_run_only = [
            (args.output.is_some(), "-o"),
            (args.events.is_some(), "--events"),
        ];
        if let Some((_, option)) = single_run_only.iter().find(|(given, _)| *given) {
            bail!(
                "`{option}` belongs to a single run: a Monte-Carlo run writes its results to --results; use --keep-trajectories K or --replay-sample i for trajectories"
            );
        }
    }
    let (compiled, sources, _) = crate::run::compile_model(&args.model)?;
    let Some(c) = compiled else {
        return Ok(ExitCode::from(1));
    };
    let system = &c.system;
    let setup = crate::run::setup(args, system)?;
    let sampling = &system.sampling;
    let n_samples = match (args.samples, sampling.samples) {
        (Some(n), _) | (None, Some(n)) => n,
        (None, None) => bail!(
            "a Monte-Carlo run needs a sample count: give --samples N (or `samples = N;` in the model's sampling block)"
        ),
    };
    if n_samples == 0 {
        bail!("--samples must be at least 1");
    }
    if args.cycles == Some(0) {
        bail!("--cycles must be at least 1");
    }
    let seed = args.seed.or(sampling.seed).unwrap_or(0);
    let plan = system.sampling_plan(args.cycles);
    let model = CompiledModel::build_with(
        system,
        crate::run::backend(args.backend),
        crate::run::build_options(args.solver),
    )?;
    let threads = match args.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(k) => k,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    // More threads than samples would sit idle; the count reported is the one used.
    let threads = (threads as u64).min(n_samples.max(1)) as usize;
    let settings = Settings {
        seed,
        threads,
        batch: BATCH_PER_THREAD * threads as u64,
    };
    // One work cycle at the nominal inputs; the samples draw their factors into them.
    let run = RunPlan::new(&model, setup.t_end, setup.config.clone());
    let sampler = Sampler::new(run.clone(), &plan, settings).map_err(|e| anyhow::anyhow!("{e}"))?;
    if plan.factors.is_empty() {
        eprintln!(
            "warning: model `{}` has no random parameters: every sample is the same (declare one with `param m: kg ~ normal(300 kg, 30 kg);`)",
            system.name
        );
    }
    // One solver for every sample, chosen at the nominal parameters, so that `auto` cannot
    // make the results depend on which samples a shard holds.
    let solver = crate::run::resolve_solver(args.solver, &run);
    if let Some(index) = args.replay_sample {
        return replay(
            (args, solver),
            &sources,
            system,
            &model,
            &sampler,
            index,
            n_samples,
        );
    }
    let header = header(
        (args, solver),
        system,
        &sources,
        &plan,
        &setup,
        seed,
        n_samples,
    );
    let (shard, range) = match &args.shard {
        Some(text) => {
            let (k, n) = parse_shard(text)?;
            let first = slice_start(n_samples, k, n);
            let end = slice_start(n_samples, k + 1, n);
            (
                Some(Shard {
                    index: k,
                    count: n,
                    first,
                    end,
                }),
                first..end,
            )
        }
        None => (None, 0..n_samples),
    };
    let dir = match &args.results {
        Some(dir) => dir.clone(),
        None => default_results_dir(&args.model.file),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let (summary_path, samples_path) = match &shard {
        Some(s) => (
            dir.join(format!("summary-shard-{}-of-{}.json", s.index, s.count)),
            dir.join(format!("samples-shard-{}-of-{}.csv", s.index, s.count)),
        ),
        None => (dir.join("summary.json"), dir.join("samples.csv")),
    };
    let columnar_path = samples_path.with_extension("parquet");
    // Checked before the run, not after it; the temporaries of earlier runs that were killed
    // before renaming theirs go now.
    for path in [&summary_path, &samples_path, &columnar_path] {
        result_files::check_destination(path)?;
        result_files::remove_stale_temporaries(path);
    }
    let samples_temp = result_files::temporary_path(&samples_path);
    let samples_file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&samples_temp)
        .with_context(|| format!("cannot create {}", samples_temp.display()))?;
    let columnar_temp = result_files::temporary_path(&columnar_path);
    // Until the samples run, a failure leaves neither temporary behind.
    let discard = || {
        let _ = std::fs::remove_file(&samples_temp);
        let _ = std::fs::remove_file(&columnar_temp);
    };
    let mut rows = SamplesCsv::new(
        BufWriter::new(samples_file),
        system,
        &plan,
        &header.factor_units,
        &header.summary_units,
    )
    .map_err(|e| OutputError::wrap(samples_path.display().to_string(), e))
    .inspect_err(|_| discard())?;
    let columnar_file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&columnar_temp)
        .with_context(|| format!("cannot create {}", columnar_temp.display()))
        .inspect_err(|_| discard())?;
    let mut columnar = SamplesParquet::new(columnar_file, system, &plan, &header)
        .map_err(|e| OutputError::wrap(columnar_path.display().to_string(), e))
        .inspect_err(|_| discard())?;

    // Ctrl-C, or SIGTERM from a batch system's time limit: stop starting samples and write
    // what is done. A second one ends the process at once.
    if CATCH_INTERRUPTS.load(Ordering::Relaxed) {
        let _ = TEMPORARY.set([samples_temp.clone(), columnar_temp.clone()]);
        let _ = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::Relaxed) {
                for temp in TEMPORARY.get().into_iter().flatten() {
                    let _ = std::fs::remove_file(temp);
                }
                std::process::exit(130);
            }
        });
    }
    let progress = progress_bar(range.end - range.start, args.quiet);
    let bar = progress.clone();
    let make_solver = move || solver.make();
    let mut acc = Accumulators::new(&plan).map_err(|e| anyhow::anyhow!("{e}"))?;
    let start = Instant::now();
    let finished = sampler
        .run(
            range.clone(),
            &make_solver,
            &INTERRUPTED,
            &mut acc,
            &mut |result| {
                rows.row(result);
                columnar.row(result);
            },
            &move |n| {
                if let Some(bar) = &bar {
                    bar.inc(n);
                }
            },
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let wall = start.elapsed().as_secs_f64();
    if let Some(bar) = &progress {
        bar.finish_and_clear();
    }
    // Flushed and synced before the rename, so that the renamed file is complete on disk.
    let rows_written = rows.finish().and_then(|out| {
        out.into_inner()
            .map_err(std::io::IntoInnerError::into_error)?
            .sync_all()
    });
    let columnar_written = columnar.finish().and_then(|file| file.sync_all());
    let summary = Summary::derive(header, shard, acc);
    let written = summary::to_json(&summary)
        .and_then(|json| result_files::write_atomically(&summary_path, &json))
        .and_then(|()| {
            rows_written
                .and_then(|()| std::fs::rename(&samples_temp, &samples_path))
                .map_err(|e| OutputError::wrap(samples_path.display().to_string(), e))
        })
        .and_then(|()| {
            columnar_written
                .and_then(|()| std::fs::rename(&columnar_temp, &columnar_path))
                .and_then(|()| result_files::sync_directory(&dir))
                .map_err(|e| OutputError::wrap(columnar_path.display().to_string(), e))
        });
    if written.is_err() {
        let _ = std::fs::remove_file(&samples_temp);
        let _ = std::fs::remove_file(&columnar_temp);
    }
    written?;

    // Trajectories are reruns: after an interruption there is no time for them.
    let kept = if finished {
        keep_trajectories(
            (args, solver),
            system,
            &model,
            &sampler,
            &dir,
            range.clone(),
            n_samples,
        )?
    } else {
        if args.keep_trajectories > 0 {
            eprintln!(
                "note: no trajectories written: they are reruns after the statistics, and the run was interrupted"
            );
        }
        0
    };
    let has_stop = model.events().iter().any(|e| {
        e.actions
            .iter()
            .any(|a| matches!(a, emtm_runtime::model::hybrid::Action::Stop { .. }))
    });
    print_summary(
        &summary,
        has_stop,
        wall,
        threads,
        &summary_path,
        &[&samples_path, &columnar_path],
        kept,
        !finished,
    );
    Ok(if summary.failed > 0 || !finished {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

fn header(
    (args, solver): (&RunArgs, SolverKind),
    system: &System,
    sources: &SourceMap,
    plan: &Plan,
    setup: &Setup,
    seed: u64,
    n_samples: u64,
) -> Header {
    let param_unit = |param: usize| {
        let p = &system.params[param];
        Unit {
            text: p.unit_text.clone().unwrap_or_else(|| si_text(p.dim)),
            scale: p.unit_scale,
        }
    };
    let atol = match &setup.config.atol {
        emtm_runtime::solvers::AbsoluteTolerance::Scalar(a) => *a,
        emtm_runtime::solvers::AbsoluteTolerance::PerComponent(a) => {
            a.iter().copied().fold(f64::NAN, f64::min)
        }
    };
    Header {
        format: summary::FORMAT.to_string(),
        emtm_version: env!("CARGO_PKG_VERSION").to_string(),
        model: system.name.clone(),
        model_hash: model_hash(sources, &args.model.set, &system.name),
        seed,
        samples: n_samples,
        cycles: plan.cycles,
        t_end: setup.t_end,
        dt_out: setup.dt_out,
        solver: solver.name().to_string(),
        rtol: setup.config.rtol,
        atol,
        random_streams: stream_description().to_string(),
        plan: plan.clone(),
        factor_units: plan.factors.iter().map(|f| param_unit(f.param)).collect(),
        summary_units: system
            .sampling
            .summaries
            .iter()
            .map(|s| Unit {
                text: s.unit_text.clone().unwrap_or_else(|| si_text(s.dim)),
                scale: s.unit_scale,
            })
            .collect(),
        rainflow_units: system
            .sampling
            .rainflows
            .iter()
            .map(|r| Unit {
                text: r.unit_text.clone().unwrap_or_else(|| si_text(r.dim)),
                scale: r.unit_scale,
            })
            .collect(),
        summary_texts: system
            .sampling
            .summaries
            .iter()
            .map(|s| s.text.clone())
            .collect(),
        warning_events: warning_events(system),
    }
}

/// The events with `warn` actions and their texts, in declaration order.
fn warning_events(system: &System) -> Vec<WarningEvent> {
    system
        .events
        .iter()
        .filter_map(|event| {
            let texts: Vec<String> = event
                .actions
                .iter()
                .filter_map(|action| match action {
                    emtm_compiler::lower::ir::Action::Warn { text } => Some(text.clone()),
                    _ => None,
                })
                .collect();
            (!texts.is_empty()).then(|| WarningEvent {
                event: event.name.clone(),
                texts,
            })
        })
        .collect()
}

fn si_text(dim: emtm_compiler::units::Dimension) -> String {
    dim.unit_syntax()
}

/// SHA-256 over the text of every source file (in the order they were loaded: the model file,
/// then its imports), the `--set` values in SI and the model name. Shards of one run must
/// agree on it wherever their files lie and however their `--set` values are spelled, so
/// paths and the spelling of values do not enter it.
pub(crate) fn model_hash(sources: &SourceMap, overrides: &[String], model: &str) -> String {
    let mut hasher = Sha256::new();
    for (_, file) in sources.files() {
        hasher.update((file.text.len() as u64).to_le_bytes());
        hasher.update(file.text.as_bytes());
    }
    let mut values: Vec<(String, u64)> = crate::load::overrides(overrides)
        .map(|list| {
            list.into_iter()
                .map(|o| (o.name, o.value.to_bits()))
                .collect()
        })
        .unwrap_or_default();
    values.sort();
    for (name, bits) in values {
        hasher.update(b"--set ");
        hasher.update(name.as_bytes());
        hasher.update(bits.to_le_bytes());
    }
    hasher.update(model.as_bytes());
    hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `k/n` with `0 <= k < n`.
fn parse_shard(text: &str) -> Result<(u64, u64)> {
    let parsed = text
        .split_once('/')
        .and_then(|(k, n)| Some((k.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)));
    match parsed {
        Some((k, n)) if n > 0 && k < n => Ok((k, n)),
        _ => bail!("--shard {text}: write k/n with 0 <= k < n, e.g. --shard 0/4"),
    }
}

/// The first index of slice `k` of `n` over `0..total`: slices differ in size by at most one.
pub(crate) fn slice_start(total: u64, k: u64, n: u64) -> u64 {
    ((total as u128 * k as u128) / n as u128) as u64
}

fn default_results_dir(model_file: &Path) -> PathBuf {
    let stem = model_file
        .file_stem()
        .map_or("model".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}-samples"))
}

fn progress_bar(n: u64, quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(n);
    let style = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} samples  {per_sec}  ETA {eta}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    Some(bar)
}

/// One row per sample: index, status, the drawn factors, the summaries' values.
struct SamplesCsv<W: Write> {
    out: W,
    error: Option<std::io::Error>,
    factor_scales: Vec<f64>,
    summary_scales: Vec<f64>,
    /// For each logged factor value, its index into `factor_scales`.
    factor_of_value: Vec<usize>,
}

impl<W: Write> SamplesCsv<W> {
    fn new(
        mut out: W,
        system: &System,
        plan: &Plan,
        factor_units: &[Unit],
        summary_units: &[Unit],
    ) -> std::io::Result<Self> {
        let mut names = vec!["sample".to_string(), "status".to_string()];
        let factors = factor_columns(plan, factor_units);
        names.extend(factors.iter().map(|f| format!("{} [{}]", f.name, f.unit)));
        let factor_of_value = factors.iter().map(|f| f.factor).collect();
        for (s, unit) in system.sampling.summaries.iter().zip(summary_units) {
            names.push(format!("{} [{}]", s.name, unit.text));
        }
        names.push("failure".to_string());
        let quoted: Vec<String> = names.iter().map(|n| csv_field(n)).collect();
        writeln!(out, "{}", quoted.join(","))?;
        Ok(SamplesCsv {
            out,
            error: None,
            factor_scales: factor_units.iter().map(|u| u.scale).collect(),
            summary_scales: summary_units.iter().map(|u| u.scale).collect(),
            factor_of_value,
        })
    }

    fn row(&mut self, result: &SampleResult) {
        if self.error.is_some() {
            return;
        }
        let mut fields = vec![result.index.to_string()];
        fields.push(
            if result.failure.is_some() {
                "failed"
            } else {
                "ok"
            }
            .to_string(),
        );
        for (j, v) in result.factors.iter().enumerate() {
            let scale = self
                .factor_of_value
                .get(j)
                .map_or(1.0, |&k| self.factor_scales[k]);
            fields.push(format!("{}", v / scale));
        }
        // A sample that failed in an early cycle has no factors for the later ones.
        let n_factor_columns = self.factor_of_value.len();
        fields.extend(std::iter::repeat_n(
            String::new(),
            n_factor_columns.saturating_sub(result.factors.len()),
        ));
        if result.failure.is_some() {
            fields.extend(std::iter::repeat_n(
                String::new(),
                self.summary_scales.len(),
            ));
        } else {
            for (v, scale) in result.values.iter().zip(&self.summary_scales) {
                fields.push(format!("{}", v / scale));
            }
        }
        fields.push(result.failure.as_ref().map_or(String::new(), |f| {
            csv_field(&format!("cycle {}: {}", f.cycle, f.reason))
        }));
        if let Err(e) = writeln!(self.out, "{}", fields.join(",")) {
            self.error = Some(e);
        }
    }

    /// The writer, flushed; the first write error if there was one.
    fn finish(mut self) -> std::io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!(
            "\"{}\"",
            text.replace('"', "\"\"").replace(['\n', '\r'], " ")
        )
    } else {
        text.to_string()
    }
}

/// `--keep-trajectories K`: the first K samples of the range, rerun with their trajectories.
fn keep_trajectories(
    (args, solver): (&RunArgs, SolverKind),
    system: &System,
    model: &CompiledModel,
    sampler: &Sampler<'_>,
    dir: &Path,
    range: std::ops::Range<u64>,
    n_samples: u64,
) -> Result<u64> {
    let n = args.keep_trajectories.min(range.end - range.start);
    if n == 0 {
        return Ok(0);
    }
    let trajectories = dir.join("trajectories");
    std::fs::create_dir_all(&trajectories)
        .with_context(|| format!("cannot create {}", trajectories.display()))?;
    // Padded for the whole run's indices, so that shards name a sample as a single run does.
    let width = (n_samples.max(1) - 1).to_string().len().max(5);
    for index in range.start..range.start + n {
        let path = trajectories.join(format!("sample-{index:0width$}.csv"));
        let mut bytes = Vec::new();
        trajectory(
            system,
            model,
            sampler,
            (index, solver),
            Box::new(&mut bytes),
            None,
            &args.columns,
        )?;
        result_files::write_atomically(&path, &bytes)?;
    }
    Ok(n)
}

/// Rerun sample `index`, writing its trajectory (times running on across cycles) to `out`.
fn trajectory<'w>(
    system: &System,
    model: &CompiledModel,
    sampler: &Sampler<'_>,
    (index, solver): (u64, SolverKind),
    out: Box<dyn Write + 'w>,
    events: Option<Box<dyn Write + 'w>>,
    columns_wanted: &[String],
) -> Result<SampleResult> {
    let columns = crate::stream::Columns {
        model,
        energy: false,
    };
    let list = crate::stream::all_columns(system, false);
    let selection = if columns_wanted.is_empty() {
        None
    } else {
        Some(crate::columns::select(&list, columns_wanted)?)
    };
    let mut stream =
        crate::stream::CsvStream::new(columns, crate::stream::Sink::Csv(out), &list, selection)?;
    if let Some(events) = events {
        stream = stream.with_event_log(crate::event_log::EventLog::new(events, model)?);
    }
    let result = sampler.replay(index, solver.make(), &mut stream);
    let (written, events_written) = stream.finish();
    written?;
    events_written?;
    Ok(result)
}

fn replay(
    (args, solver): (&RunArgs, SolverKind),
    sources: &SourceMap,
    system: &System,
    model: &CompiledModel,
    sampler: &Sampler<'_>,
    index: u64,
    n_samples: u64,
) -> Result<ExitCode> {
    if index >= n_samples {
        bail!(
            "--replay-sample {index}: the run has samples 0 to {}",
            n_samples - 1
        );
    }
    for path in args.output.iter().chain(&args.events) {
        if path.as_os_str() != "-"
            && let Some((_, file)) = sources
                .files()
                .find(|(_, file)| crate::run::same_file(path, &file.name))
        {
            bail!(
                "`{}` would overwrite the model file {}",
                path.display(),
                file.name
            );
        }
    }
    let out: Box<dyn Write> = match &args.output {
        Some(path) if path.as_os_str() == "-" => Box::new(std::io::stdout().lock()),
        Some(path) => Box::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        ),
        None => Box::new(std::io::sink()),
    };
    let events: Option<Box<dyn Write>> = match &args.events {
        Some(path) if path.as_os_str() == "-" => Some(Box::new(std::io::stdout())),
        Some(path) => Some(Box::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        )),
        None => None,
    };
    let result = trajectory(
        system,
        model,
        sampler,
        (index, solver),
        out,
        events,
        &args.columns,
    )?;
    let plan = system.sampling_plan(args.cycles);
    eprintln!(
        "sample {index} of {n_samples} (seed {}):",
        args.seed.or(system.sampling.seed).unwrap_or(0)
    );
    // The log holds the per-sample factors, then each cycle's per-cycle ones.
    let mut order: Vec<(&Factor, Option<u32>)> = plan
        .factors
        .iter()
        .filter(|f| !f.per_cycle)
        .map(|f| (f, None))
        .collect();
    for cycle in 1..=plan.cycles.max(1) {
        order.extend(
            plan.factors
                .iter()
                .filter(|f| f.per_cycle)
                .map(|f| (f, Some(cycle))),
        );
    }
    for ((f, cycle), v) in order.iter().zip(&result.factors) {
        let p = &system.params[f.param];
        let suffix = cycle.map_or(String::new(), |c| format!(" (cycle {c})"));
        eprintln!(
            "  {}{suffix} = {} {}",
            f.name,
            Number(v / p.unit_scale),
            p.unit_text.as_deref().unwrap_or("")
        );
    }
    for (s, v) in system.sampling.summaries.iter().zip(&result.values) {
        eprintln!(
            "  {} = {} {}",
            s.name,
            Number(v / s.unit_scale),
            s.unit_text.as_deref().unwrap_or("")
        );
    }
    for warning in warning_events(system) {
        if result.warned.contains(&warning.event) {
            for text in &warning.texts {
                eprintln!("warning: {text} (event {})", warning.event);
            }
        }
    }
    match &result.failure {
        Some(f) => {
            eprintln!("error[sample-failed]: cycle {}: {}", f.cycle, f.reason);
            Ok(ExitCode::from(1))
        }
        None => Ok(ExitCode::SUCCESS),
    }
}

#[expect(clippy::too_many_arguments, reason = "one line of output per argument")]
fn print_summary(
    summary: &Summary,
    has_stop: bool,
    wall: f64,
    threads: usize,
    summary_path: &Path,
    samples_paths: &[&Path],
    kept: u64,
    interrupted: bool,
) {
    let h = &summary.header;
    let samples_path = samples_paths.first().copied().unwrap_or(summary_path);
    let rate = summary.completed as f64 / wall.max(1e-9);
    eprintln!(
        "{}: {} of {} ({} per sample, seed {}), {} failed, {:.2} s on {} ({:.0} samples/s)",
        h.model,
        count(summary.completed, "sample", "samples"),
        summary
            .shard
            .as_ref()
            .map_or(h.samples, |s| s.end - s.first),
        count(h.cycles as u64, "cycle", "cycles"),
        h.seed,
        summary.failed,
        wall,
        count(threads as u64, "thread", "threads"),
        rate
    );
    for q in &summary.summaries {
        let median = q.quantiles.iter().find(|x| x.p == 0.5).map(|x| x.value);
        let unit = if q.unit == "1" {
            String::new()
        } else {
            format!(" {}", q.unit)
        };
        eprintln!(
            "  {}{} ({}): mean {} ± {} (sd {}), median {}, min {}, max {}",
            q.name,
            if unit.is_empty() {
                String::new()
            } else {
                format!(" [{}]", q.unit)
            },
            q.kind,
            opt(q.mean),
            opt(q.mean_error),
            opt(q.sd),
            opt(median),
            opt(q.min),
            opt(q.max)
        );
        for e in &q.exceedance {
            eprintln!(
                "    P(> {}{unit}) = {} (95 % CI {} .. {})",
                Number(e.threshold),
                short(e.probability),
                short(e.lower),
                short(e.upper)
            );
        }
        if let Some(line) = fit_line(&q.fits) {
            eprintln!("    {line}");
        }
    }
    for f in summary.failures.iter().take(5) {
        eprintln!(
            "  sample {} failed in cycle {}: {}",
            f.index, f.cycle, f.reason
        );
    }
    if summary.failed > 5 {
        eprintln!(
            "  ... {} more failures in {}",
            summary.failed - 5,
            samples_path.display()
        );
    }
    let n_ok = summary.completed - summary.failed;
    for warning in summary.warnings.iter().filter(|w| w.samples > 0) {
        for text in &warning.texts {
            eprintln!(
                "warning: {text} (event {}: fired in {} of {})",
                warning.event,
                warning.samples,
                count(n_ok, "completed sample", "completed samples")
            );
        }
    }
    let n_cycles = summary.header.plan.cycles as u64 * n_ok;
    if summary.work.cycles_at_t_end > 0 && has_stop {
        eprintln!(
            "warning: {} of {} cycles ran to t_end = {} s instead of ending by a `stop` (a condition that already held at a cycle's start does not fire){}",
            summary.work.cycles_at_t_end,
            n_cycles,
            Number(summary.header.t_end),
            samples_note(&summary.work)
        );
    }
    if interrupted {
        eprintln!(
            "interrupted: the statistics cover the {} completed (flagged partial)",
            count(summary.completed, "sample", "samples")
        );
    }
    let kept_note = if kept > 0 {
        format!(", {} trajectories", kept)
    } else {
        String::new()
    };
    let samples: Vec<String> = samples_paths
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    eprintln!(
        "-> {}, {}{kept_note}",
        summary_path.display(),
        samples.join(", ")
    );
}

/// A fit is accepted when its Kolmogorov–Smirnov p-value is at least this.
const FIT_ACCEPTED_AT: f64 = 0.05;

/// `best fit: LAW (…)` when the best of the fits is accepted; else that none is, with the
/// best one's numbers (KS p below 0.05 rejects every law).
fn fit_line(fits: &[summary::FitReport]) -> Option<String> {
    let best = fits.first()?;
    let numbers = format!("KS D = {:.4}, p = {:.3}", best.ks_distance, best.p_value);
    Some(if best.p_value >= FIT_ACCEPTED_AT {
        format!("best fit: {} ({numbers})", best.law)
    } else {
        let laws: Vec<&str> = fits.iter().map(|f| f.law.as_str()).collect();
        format!(
            "no fit accepted: {} rejected at the 5 % level (closest: {}, {numbers})",
            laws.join(", "),
            best.law
        )
    })
}

/// How many samples shown in messages that list them.
const SAMPLES_LISTED: usize = 10;

/// `; in 2 samples: 3, 17 (`--replay-sample i` reruns one)` for the samples whose cycles ran
/// to `t_end`, the first ten of them; nothing for summaries that do not record them.
fn samples_note(work: &summary::Work) -> String {
    if work.first_samples_at_t_end.is_empty() {
        return String::new();
    }
    let listed: Vec<String> = work
        .first_samples_at_t_end
        .iter()
        .take(SAMPLES_LISTED)
        .map(u64::to_string)
        .collect();
    let more = work.samples_at_t_end.saturating_sub(listed.len() as u64);
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!(
        "; in {}: {}{more} (`--replay-sample i` reruns one)",
        count(work.samples_at_t_end, "sample", "samples"),
        listed.join(", ")
    )
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), short)
}

/// Four significant digits: the terminal summary is for reading, `summary.json` has every
/// digit.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return Number(v).to_string();
    }
    let magnitude = v.abs().log10().floor();
    if (-3.0..6.0).contains(&magnitude) {
        let decimals = (3.0 - magnitude).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}
