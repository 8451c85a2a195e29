//! Command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Parser, Debug)]
#[command(
    name = "emtm",
    version,
    about = "Models of mobile machines: check, derive, compile and simulate"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Report diagnostics only; exit 1 on errors.
    Check(ModelArgs),
    /// Derive and compile; print a summary or the equations.
    Compile(CompileArgs),
    /// Evaluate M, f, energies and outputs at one state, as JSON or labelled tables.
    Eval(EvalArgs),
    /// Simulate and write the trajectory as CSV or Parquet, or run a Monte-Carlo study
    /// (`--samples`).
    Run(Box<RunArgs>),
    /// Format `.emtm` files in the canonical style (in place, or check with `--check`).
    Fmt(FmtArgs),
    /// Run the language server on standard input and output (for editors).
    Lsp,
    /// Combine the summaries of the shards of a Monte-Carlo run into one.
    Merge(MergeArgs),
    /// Draw SVG or PNG plots of Monte-Carlo results and trajectories.
    Plot(PlotArgs),
    /// Write an HTML page animating a run's trajectory in 3D (`emtm view FILE run.csv -o
    /// machine.html`).
    View(Box<ViewArgs>),
}

#[derive(Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The trajectory CSV that `emtm run -o` wrote for the same model (and `--set`s).
    pub trajectory: PathBuf,
    /// The HTML file to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The event log that `emtm run --events` wrote, shown as marks on the timeline.
    #[arg(long, value_name = "FILE")]
    pub events: Option<PathBuf>,
    /// Columns of the trajectory to plot beside the animation (full header names or names
    /// without unit), e.g. `--plot tip_height,lift_force`.
    #[arg(long, value_delimiter = ',')]
    pub plot: Vec<String>,
    /// The most frames the page holds: a longer run is thinned evenly in time, keeping its
    /// first and last row and every event instant.
    #[arg(long, value_name = "N", default_value_t = 5000, value_parser = clap::value_parser!(u32).range(2..))]
    pub max_frames: u32,
    /// Start with the camera following this body (the page's camera menu changes it).
    #[arg(long, value_name = "BODY")]
    pub follow: Option<String>,
}

#[derive(Args, Debug)]
pub struct FmtArgs {
    /// Files or directories (their `.emtm` files) to format; `-` formats standard input to
    /// standard output.
    pub files: Vec<PathBuf>,
    /// Change nothing: list the files that would change and exit 1 if there are any.
    #[arg(long)]
    pub check: bool,
}

#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// The `.emtm` file.
    pub file: PathBuf,
    /// The model to use when the file declares several.
    #[arg(long)]
    pub model: Option<String>,
    /// Override a parameter: `--set m_cargo=450kg` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Colour diagnostics.
    #[arg(long, value_enum, default_value_t = Color::Auto)]
    pub color: Color,
    /// Skip the simplifier (for comparing node counts and debugging it).
    #[arg(long)]
    pub no_simplify: bool,
    /// Form of the Lagrange velocity terms: `auto` derives both and keeps the smaller code.
    #[arg(long, value_enum, default_value_t = DerivationArg::Auto)]
    pub derivation: DerivationArg,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivationArg {
    Auto,
    /// Christoffel symbols from ∂M/∂q (smallest for a few coordinates).
    Christoffel,
    /// Generalized momenta from the body velocities (grows more slowly with chain length).
    Momentum,
    /// Momenta over composite inertias and link-by-link velocities (for long chains; the
    /// default past 12 coordinates).
    Composite,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Color {
    Auto,
    Always,
    Never,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Emit {
    /// The summary (default).
    Summary,
    /// The derived equations as text, with shared subexpressions named.
    Equations,
    /// The derived equations in LaTeX.
    Latex,
    /// The compiled system as JSON.
    Json,
}

#[derive(Args, Debug)]
pub struct CompileArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[arg(long, value_enum, default_value_t = Emit::Summary)]
    pub emit: Emit,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendArg {
    /// Machine code generated with cranelift (the default).
    Jit,
    /// The reference interpreter of the same tapes (slower; for comparing the two).
    Interpreter,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The state, in SI: `q=[0.1, 0.2], qd=[0, 0], x=[..], t=0`; missing parts are the initial
    /// state.
    #[arg(long)]
    pub at: Option<String>,
    /// Evaluate with the JIT-compiled code or the reference interpreter.
    #[arg(long, value_enum, default_value_t = BackendArg::Jit)]
    pub backend: BackendArg,
    /// JSON (with the arrays' labels) or labelled tables to read.
    #[arg(long, value_enum, default_value_t = EvalFormat::Json)]
    pub format: EvalFormat,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalFormat {
    /// A JSON document: M as rows, f, qdd, g as arrays, `labels` naming their entries.
    Json,
    /// M with its rows and columns named by coordinate, f and qdd beside it, g by state.
    Text,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverArg {
    /// Test the model for stiffness at its initial state and along a short trial from it:
    /// radau5 if stiff, else dopri5.
    Auto,
    /// The explicit pair for the tolerance: tsit5 for rtol >= 1e-7, dop853 below.
    Explicit,
    /// Dormand–Prince 5(4), explicit.
    Dopri5,
    /// Tsitouras 5(4), explicit: usually fewer steps than dopri5 for the same accuracy.
    Tsit5,
    /// Verner 7(6), explicit, for tolerances around 1e-8 to 1e-11.
    Vern7,
    /// Dormand–Prince 8(5,3), explicit, for tight tolerances.
    Dop853,
    /// Radau IIA of order 5, implicit, for stiff models.
    Radau5,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    // The numbers are kept as typed (and may start with `-`), so that messages quote them and
    // negative values reach emtm's own checks instead of being taken for options.
    /// End time, e.g. `10s` (default: the model's simulation block, else 10 s).
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: Option<String>,
    /// Output interval, e.g. `10ms` (default: the model's, else t_end / 1000).
    #[arg(long, allow_hyphen_values = true)]
    pub dt_out: Option<String>,
    /// Relative tolerance, at least 1e-14 and less than 1 (default: the model's, else 1e-6).
    #[arg(long, allow_hyphen_values = true, value_name = "NUMBER")]
    pub rtol: Option<String>,
    /// Absolute tolerance, positive: `NUMBER` for every state (default: the model's, else
    /// rtol / 1000), or `NAME=VALUE` for one state, coordinate (`der(q)` for its rate) or
    /// node, with or without its unit (`p_cap=10 Pa`); repeatable.
    #[arg(long, allow_hyphen_values = true, value_name = "NUMBER|NAME=VALUE")]
    pub atol: Vec<String>,
    /// Write the trajectory here: CSV, or Parquet for a name ending in `.parquet` (`-` for
    /// CSV on standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The columns the trajectory holds after `time` (default: all): names, CSV headers or
    /// glob patterns (`*`, `?`), comma-separated, e.g. `--columns 'theta,blade.*'`.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub columns: Vec<String>,
    /// Add kinetic and potential energy columns.
    #[arg(long)]
    pub energy: bool,
    /// Write the event log here as CSV, one row per event firing (`-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub events: Option<PathBuf>,
    /// Run the JIT-compiled code or the reference interpreter.
    #[arg(long, value_enum, default_value_t = BackendArg::Jit)]
    pub backend: BackendArg,
    /// The integrator: explicit Dormand–Prince 5(4) or 8(5,3), implicit Radau IIA for stiff
    /// models, or `auto` to choose by a stiffness test at and just after the initial state.
    #[arg(long, value_enum, default_value_t = SolverArg::Dopri5)]
    pub solver: SolverArg,

    /// Monte Carlo: run this many samples, drawing the random parameters for each, and write
    /// statistics to `--results` instead of a trajectory.
    #[arg(long, value_name = "N", help_heading = "Monte Carlo")]
    pub samples: Option<u64>,
    /// The seed of the random streams (default: the model's `seed`, else 0). Sample `i` draws
    /// from a stream derived from (seed, i) alone.
    #[arg(long, value_name = "S", help_heading = "Monte Carlo")]
    pub seed: Option<u64>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "K", help_heading = "Monte Carlo")]
    pub threads: Option<usize>,
    /// Work cycles per sample (default: the model's `cycles`, else 1).
    #[arg(long, value_name = "C", help_heading = "Monte Carlo")]
    pub cycles: Option<u32>,
    /// Also write the trajectories of the first K samples (`trajectories/sample-<i>.csv`).
    #[arg(
        long,
        value_name = "K",
        default_value_t = 0,
        help_heading = "Monte Carlo"
    )]
    pub keep_trajectories: u64,
    /// Run only slice k of n of the sample indices (k from 0), for batch systems; `emtm merge`
    /// combines the slices' summaries.
    #[arg(long, value_name = "k/n", help_heading = "Monte Carlo")]
    pub shard: Option<String>,
    /// Rerun sample i alone (same seed and sample count) and write its trajectory with `-o`.
    #[arg(long, value_name = "i", help_heading = "Monte Carlo")]
    pub replay_sample: Option<u64>,
    /// The directory for `summary.json` and `samples.csv` (default: `<model file>-samples`).
    #[arg(long, value_name = "DIR", help_heading = "Monte Carlo")]
    pub results: Option<PathBuf>,
    /// No progress bar, even on a terminal.
    #[arg(long, help_heading = "Monte Carlo")]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// `summary.json` files (histograms with fitted densities, rainflow matrices),
    /// trajectory CSV files or directories of them (time series; with several trajectories
    /// also the median and 5–95 % band across them), and `samples.csv` files (each summary
    /// scattered against each drawn factor).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The directory the plots are written to.
    #[arg(short, long, default_value = "plots")]
    pub output: PathBuf,
    /// Image format.
    #[arg(long, value_enum, default_value_t = PlotFormat::Svg)]
    pub format: PlotFormat,
    /// Trajectory columns to plot, one plot each (default: every output column).
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
    /// Signals in one figure: against time (one unit per panel, panels stacked), against
    /// `--x`, or, for `samples.csv`, summaries scattered against the factor `--x`.
    #[arg(long, value_delimiter = ',', conflicts_with = "columns")]
    pub y: Vec<String>,
    /// The x axis of an x–y plot (to scale when it and `--y` are lengths), or the factor a
    /// `samples.csv` scatter is drawn against.
    #[arg(long, requires = "y", conflicts_with = "columns")]
    pub x: Option<String>,
    /// The run's event log (`emtm run --events FILE`): its events marked on the time series.
    #[arg(long, value_name = "FILE")]
    pub events: Option<PathBuf>,
    /// Also plot each summary's exceedance probability P(X > x) on a log axis, with 95 %
    /// Wilson intervals.
    #[arg(long)]
    pub exceedance: bool,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    Svg,
    Png,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Summaries of the shards of one run (`--shard k/n`), in any order.
    #[arg(required = true)]
    pub summaries: Vec<PathBuf>,
    /// Where to write the merged summary.
    #[arg(short, long, default_value = "summary.json")]
    pub output: PathBuf,
}
