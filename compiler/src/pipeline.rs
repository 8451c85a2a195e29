//! The whole compiler, stage by stage: load and parse files, lower a model, derive its
//! equations, simplify them, and build the tapes the back ends run.
//!
//! Each stage's time is recorded, because compile speed is a feature (`emtm compile` prints it).

mod bind;
mod mass_check;

pub use bind::Override;

use std::time::Instant;

use emtm_runtime::model::Inputs;
use emtm_runtime::monte_carlo::plan::{DEFAULT_QUANTILES, Factor, Plan, RainflowSpec, SummarySpec};
use emtm_runtime::run::RunSettings;

use crate::diag::{Code, Diagnostic, Diagnostics, FileId, SourceMap};
use crate::lower::inferred::InferredDimension;
use crate::lower::ir;
use crate::resolve::{FileLoader, Files};
use crate::symbolic::eval::{Env, eval};
use crate::symbolic::expr::{Arena, CmpOp, ExprId, Node, Var};
use crate::symbolic::lagrange::composite::{self, Placement};
use crate::symbolic::lagrange::{self, Form, MassElement};
use crate::symbolic::simplify::simplify_smallest;

/// What to compile and how.
#[derive(Clone, Debug)]
pub struct CompileOptions {
    /// The model to compile when the file declares several.
    pub model: Option<String>,
    /// Parameter values given from outside the model, bound after lowering
    /// ([`System::bind`]).
    pub overrides: Vec<Override>,
    /// Run the simplifier over the derived equations.
    pub simplify: bool,
    /// The form of the velocity terms; `None` derives both and keeps the smaller.
    pub form: Option<Form>,
}

impl Default for CompileOptions {
    /// What `emtm check FILE` uses and what editors check with: the only model, no overrides,
    /// simplified, the velocity terms in the smaller form.
    fn default() -> CompileOptions {
        CompileOptions {
            model: None,
            overrides: Vec::new(),
            simplify: true,
            form: None,
        }
    }
}

/// Wall time of each stage, in seconds.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    pub parse: f64,
    pub lower: f64,
    pub derive: f64,
    pub simplify: f64,
    pub codegen: f64,
}

/// Node counts of the derived equations before and after simplification.
#[derive(Clone, Copy, Debug, Default)]
pub struct NodeCounts {
    pub derived: usize,
    pub simplified: usize,
}

/// The derived system: everything the back ends and the reports need, as SI expressions.
#[derive(Clone, Debug)]
pub struct System {
    pub name: String,
    pub arena: Arena,
    pub params: Vec<ir::Param>,
    pub coords: Vec<ir::Coord>,
    pub states: Vec<ir::StateVar>,
    pub outputs: Vec<ir::Output>,
    /// Discrete variables: inputs after the parameters.
    pub discretes: Vec<ir::Discrete>,
    /// The time diagram.
    pub events: Vec<ir::Event>,
    /// n × n row-major, symmetric.
    pub mass_matrix: Vec<ExprId>,
    pub forcing: Vec<ExprId>,
    /// Right-hand sides of the first-order states.
    pub state_rates: Vec<ExprId>,
    pub kinetic: ExprId,
    /// Gravity plus linear springs.
    pub potential: ExprId,
    /// Initial y: coordinates, rates, states (parameter-only expressions).
    pub initial: Vec<ExprId>,
    pub simulation: ir::Simulation,
    /// Random parameters and what Monte-Carlo runs summarize.
    pub sampling: ir::Sampling,
    /// Quantities that must be positive (the masses), checked at the initial state before each
    /// run because drawn or `--set` parameters may break them. Expressions of parameters,
    /// discrete variables and first-order states.
    pub positive: Vec<(String, ExprId)>,
    pub nodes: NodeCounts,
    /// The form of the Lagrange velocity terms that was kept.
    pub form: Form,
    /// Values lowering computed from parameters, computed again by [`System::bind`].
    pub folds: Vec<ir::Fold>,
    /// What `emtm view` draws: the bodies' poses and points as expressions of the coordinates.
    pub figure: ir::Figure,
}

impl System {
    pub fn n_coords(&self) -> usize {
        self.coords.len()
    }

    pub fn param_values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.value).collect()
    }

    /// The inputs of the generated code at the start of a run: the default parameter values
    /// followed by the initial discrete values.
    pub fn input_values(&self) -> Inputs {
        Inputs::new(
            &self.param_values(),
            self.discretes.iter().map(|d| d.initial),
        )
    }

    /// The settings of the model's `simulation` block; `emtm run`'s defaults fill in what it
    /// leaves out ([`RunSettings`]).
    pub fn run_settings(&self) -> RunSettings {
        let simulation = &self.simulation;
        RunSettings {
            t_end: simulation.t_end,
            dt_out: simulation.dt_out,
            rtol: simulation.rtol,
            atol: simulation.atol,
        }
    }

    /// The name of input `j` (`Var::Param(j)`): a parameter or a discrete variable.
    pub fn input_name(&self, j: u32) -> &str {
        let j = j as usize;
        match self.params.get(j) {
            Some(param) => &param.name,
            None => self
                .discretes
                .get(j - self.params.len())
                .map_or("?", |d| d.name.as_str()),
        }
    }

    /// The expressions Monte-Carlo runs watch at every recorded instant: each summary's
    /// (except `duration()`), then each rainflow count's, in declaration order.
    pub fn monitors(&self) -> Vec<ExprId> {
        let summaries = self.sampling.summaries.iter().filter_map(|s| s.value);
        let rainflows = self.sampling.rainflows.iter().map(|r| r.value);
        summaries.chain(rainflows).collect()
    }

    /// What a Monte-Carlo run of this model draws and summarizes, for `cycles` work cycles
    /// per sample (the model's `cycles` unless the caller overrides it). Monitor indices
    /// follow [`System::monitors`].
    pub fn sampling_plan(&self, cycles: Option<u32>) -> Plan {
        let mut next_monitor = 0;
        let mut monitor = || {
            next_monitor += 1;
            next_monitor - 1
        };
        let summaries = self
            .sampling
            .summaries
            .iter()
            .map(|s| SummarySpec {
                name: s.name.clone(),
                reducer: s.reducer,
                monitor: s.value.map(|_| monitor()),
                exceed: s.exceed.clone(),
                histogram: s.histogram,
            })
            .collect();
        let rainflows = self
            .sampling
            .rainflows
            .iter()
            .map(|r| RainflowSpec {
                name: r.name.clone(),
                monitor: monitor(),
                range: r.range,
                mean: r.mean,
            })
            .collect();
        Plan {
            factors: self
                .sampling
                .random
                .iter()
                .map(|r| Factor {
                    name: r.name.clone(),
                    param: r.param as usize,
                    distribution: r.distribution.clone(),
                    per_cycle: r.per_cycle,
                })
                .collect(),
            correlations: self
                .sampling
                .correlations
                .iter()
                .map(|c| (c.first, c.second, c.value))
                .collect(),
            cycles: cycles
                .or(self.sampling.cycles.map(|c| c.min(u32::MAX as u64) as u32))
                .unwrap_or(1),
            summaries,
            rainflows,
            quantiles: self
                .sampling
                .quantiles
                .clone()
                .unwrap_or_else(|| DEFAULT_QUANTILES.to_vec()),
        }
    }

    /// Names of the entries of y.
    pub fn y_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.coords.iter().map(|c| c.name.clone()).collect();
        names.extend(self.coords.iter().map(|c| format!("der({})", c.name)));
        names.extend(self.states.iter().map(|s| s.name.clone()));
        names
    }

    /// The dimension of each entry of y.
    pub fn y_dims(&self) -> Vec<crate::units::Dimension> {
        let mut dims: Vec<_> = self.coords.iter().map(|c| c.dim).collect();
        dims.extend(
            self.coords
                .iter()
                .map(|c| c.dim / crate::units::Dimension::TIME),
        );
        dims.extend(self.states.iter().map(|s| s.dim));
        dims
    }

    /// The absolute tolerance the model gives each entry of y (`atol` of a state, a node or a
    /// joint, `rate_atol` of a joint's rate), SI; `None` where it gives none.
    pub fn y_atol(&self) -> Vec<Option<f64>> {
        let mut atol: Vec<Option<f64>> = self.coords.iter().map(|c| c.atol).collect();
        atol.extend(self.coords.iter().map(|c| c.rate_atol));
        atol.extend(self.states.iter().map(|s| s.atol));
        atol
    }

    /// The initial state for parameter values `p`.
    pub fn initial_state(&self, p: &[f64]) -> Vec<f64> {
        let env = Env {
            time: 0.0,
            coords: &[],
            rates: &[],
            states: &[],
            params: p,
        };
        eval(&self.arena, &self.initial, &env)
    }
}

/// What [`check`] found: the system when the file compiled, and every diagnostic.
#[derive(Debug)]
pub struct Checked {
    pub system: Option<System>,
    /// In the order a reader wants them, each once ([`crate::diag::in_source_order`]).
    pub diagnostics: Diagnostics,
    /// The dimensions lowering found for declarations written without a unit, by file and
    /// position (kept when the model has errors).
    pub inferred: Vec<InferredDimension>,
}

/// Compile file `root` and report its diagnostics in source order: the one function behind
/// `emtm check` (and `compile`, `run`) and behind the diagnostics an editor shows, so that
/// the two cannot disagree.
pub fn check(
    sources: &mut SourceMap,
    root: FileId,
    loader: &dyn FileLoader,
    options: &CompileOptions,
    timings: &mut Timings,
) -> Checked {
    let mut diags = Diagnostics::default();
    let mut inferred = Vec::new();
    let system = compile_inferring(
        sources,
        root,
        loader,
        options,
        &mut diags,
        timings,
        &mut inferred,
    );
    let n_files = sources.files().count();
    let line_of = |span: crate::diag::Span| {
        if (span.file.0 as usize) < n_files {
            sources.line_col(span.file, span.start).0
        } else {
            0
        }
    };
    let items = crate::diag::in_source_order(&diags.items, line_of)
        .into_iter()
        .cloned()
        .collect();
    Checked {
        system,
        diagnostics: Diagnostics { items },
        inferred,
    }
}

/// An in-memory file compiled ([`compile_text`]): the system if it compiled, every
/// diagnostic, and the sources the diagnostics point into.
pub struct Compilation {
    pub system: Option<System>,
    pub diags: Diagnostics,
    pub sources: SourceMap,
}

impl Compilation {
    /// The diagnostics rendered without colour, as `emtm check --color never` prints them.
    pub fn rendered(&self) -> String {
        crate::diag::render::render(&self.diags.items, &self.sources, false)
    }
}

/// Compile the text `source` as the root file `name`, whose imports can only be the standard
/// library: what tests and fuzz targets compile.
pub fn compile_text(name: &str, source: &str, options: &CompileOptions) -> Compilation {
    let mut sources = SourceMap::default();
    let root = sources.add(name, source);
    let mut diags = Diagnostics::default();
    let system = compile(
        &mut sources,
        root,
        &crate::resolve::NoFiles,
        options,
        &mut diags,
        &mut Timings::default(),
    );
    Compilation {
        system,
        diags,
        sources,
    }
}

/// Load, parse and lower; report every problem. `None` when there were errors.
pub fn compile(
    sources: &mut SourceMap,
    root: FileId,
    loader: &dyn FileLoader,
    options: &CompileOptions,
    diags: &mut Diagnostics,
    timings: &mut Timings,
) -> Option<System> {
    let mut inferred = Vec::new();
    compile_inferring(
        sources,
        root,
        loader,
        options,
        diags,
        timings,
        &mut inferred,
    )
}

/// [`compile`], keeping in `inferred` the dimensions lowering found for declarations written
/// without a unit, also when the model has errors (what the editor shows inline).
pub fn compile_inferring(
    sources: &mut SourceMap,
    root: FileId,
    loader: &dyn FileLoader,
    options: &CompileOptions,
    diags: &mut Diagnostics,
    timings: &mut Timings,
    inferred: &mut Vec<InferredDimension>,
) -> Option<System> {
    let start = Instant::now();
    let files = Files::load(sources, root, loader, diags);
    timings.parse = start.elapsed().as_secs_f64();
    // An item skipped at a syntax error may declare what the others use: checking them would
    // report its names as unknown. The syntax errors, all of them, are the report.
    if files.has_syntax_errors() {
        return None;
    }

    let start = Instant::now();
    let components = files.components(sources, diags);
    let enums = files.enums(diags);
    let checked = crate::check::check(&files, &components);
    let models = files.models();
    // Two models of one name would make `--model NAME` pick one silently.
    let mut is_duplicate = false;
    for (index, model) in models.iter().enumerate() {
        if let Some(first) = models[..index]
            .iter()
            .find(|other| other.name.name == model.name.name)
        {
            diags.push(Diagnostic::duplicate(
                &format!("model `{}`", model.name.name),
                model.name.span,
                first.name.span,
            ));
            is_duplicate = true;
        }
    }
    if is_duplicate {
        return None;
    }
    let model = match (&options.model, models.as_slice()) {
        (_, []) => {
            if !diags.has_errors() {
                diags.push(
                    Diagnostic::new(Code::NoModel, "this file declares no model")
                        .note("write `model Name { ... }`"),
                );
            }
            return None;
        }
        (None, [only]) => *only,
        (None, several) => {
            let names: Vec<&str> = several.iter().map(|m| m.name.name.as_str()).collect();
            diags.push(
                Diagnostic::new(Code::AmbiguousModel, "this file declares several models")
                    .primary(several[1].name.span, "second model")
                    .help(format!(
                        "choose one with `--model NAME`: {}",
                        names.join(", ")
                    )),
            );
            return None;
        }
        (Some(name), all) => match all.iter().find(|m| &m.name.name == name) {
            Some(m) => *m,
            None => {
                let names: Vec<&str> = all.iter().map(|m| m.name.name.as_str()).collect();
                diags.push(
                    Diagnostic::new(
                        Code::UnknownModel,
                        format!("no model `{name}` in this file"),
                    )
                    .note(format!("models: {}", names.join(", "))),
                );
                return None;
            }
        },
    };
    // Names that bind to nothing, in the model and the components it instantiates.
    if let Some(decl) = checked.model(model.name.span) {
        for diagnostic in checked.unbound_in(decl) {
            diags.push(diagnostic.clone());
        }
    }
    let context = crate::lower::Context {
        components: &components,
        enums: &enums,
        checked: &checked,
        sources,
    };
    let lowering = crate::lower::lower_model(model, &context, diags);
    timings.lower = start.elapsed().as_secs_f64();
    *inferred = lowering.inferred;
    let lowered = lowering.lowered?;
    if diags.has_errors() {
        return None;
    }
    if let Some(too_large) = size_check(model, &lowered) {
        diags.push(too_large);
        return None;
    }
    let mut system = derive(lowered, options, timings);
    diags.extend(system.bind(&options.overrides));
    if diags.has_errors() {
        return None;
    }
    mass_check::check_mass_matrix(&system, diags);
    if diags.has_errors() {
        None
    } else {
        Some(system)
    }
}

/// Coordinates past which the composite form is derived unless the options fix the form.
const COMPOSITE_FROM: usize = 12;

/// Derived nodes past which the composite form's equations skip the simplifier.
const COMPOSITE_SIMPLIFY_LIMIT: usize = 50_000;

/// Most entries of the mass matrix a model may couple (pairs of a joint and a joint on its
/// path to the world; a chain of n joints couples n (n + 1) / 2). The equations, their code and
/// the work of each step grow with it: a 400-link chain (80 200 pairs) takes 7.5 s and
/// 580 MiB to check (`benches/scale.sh`); past the bound a model is refused with a diagnostic
/// rather than left to run out of time or memory.
pub const MAX_COUPLED_PAIRS: usize = 100_000;

/// The world-frame joint axes of the composite form.
fn joint_axes(lowered: &ir::Lowered) -> Vec<composite::Axis> {
    lowered
        .axes
        .iter()
        .map(|a| composite::Axis {
            revolute: a.revolute,
            axis: a.axis,
            point: a.point,
            parent: a.parent,
        })
        .collect()
}

/// A model whose mechanism couples more than [`MAX_COUPLED_PAIRS`] entries of the mass matrix,
/// reported at its deepest joint.
fn size_check(model: &crate::ast::Model, lowered: &ir::Lowered) -> Option<Diagnostic> {
    let axes = joint_axes(lowered);
    let pairs = composite::coupled_pairs(&axes);
    if pairs <= MAX_COUPLED_PAIRS {
        return None;
    }
    let depth = |j: usize| {
        std::iter::successors(Some(j), |&k| axes[k].parent.map(|p| p as usize))
            .take(axes.len())
            .count()
    };
    let deepest = (0..axes.len()).max_by_key(|&j| depth(j))?;
    Some(
        Diagnostic::new(
            Code::ModelTooLarge,
            format!(
                "the mechanism of model `{}` is too large to derive: its mass matrix couples {pairs} pairs of joints",
                model.name.name
            ),
        )
        .primary(
            lowered.axes[deepest].span,
            format!(
                "joint `{}` is {} joints away from the world",
                lowered.coords[deepest].name,
                depth(deepest)
            ),
        )
        .secondary(model.name.span, "in this model")
        .note(format!(
            "at most {MAX_COUPLED_PAIRS} pairs are derived (a chain of about 450 joints): the equations grow with the square of a chain's length"
        ))
        .help("model fewer joints, e.g. merge links that move together into one body"),
    )
}

/// The derived and simplified equations of one form of the derivation.
struct Derived {
    form: Form,
    mass_matrix: Vec<ExprId>,
    forcing: Vec<ExprId>,
    state_rates: Vec<ExprId>,
    kinetic: ExprId,
    potential: ExprId,
    nodes: NodeCounts,
}

/// Lagrange derivation and simplification of a lowered model. Unless the options fix the form,
/// both forms of the velocity terms are derived and the smaller result is kept: the
/// Christoffel form wins for a few coordinates, the momentum form for long chains.
pub fn derive(mut lowered: ir::Lowered, options: &CompileOptions, timings: &mut Timings) -> System {
    let forms: &[Form] = match options.form {
        Some(Form::Christoffel) => &[Form::Christoffel],
        Some(Form::Momentum) => &[Form::Momentum],
        Some(Form::Composite) => &[Form::Composite],
        // The direct forms build n³ nodes on a chain of n links, the composite form n²; below
        // this the direct forms' code is small anyway, and their output is what the goldens
        // and the equation listings of the examples show.
        None if lowered.coords.len() > COMPOSITE_FROM => &[Form::Composite],
        // The Christoffel form's lead shrinks with chain length: on spatial chains of 3 to 7
        // links its dynamics tape is 0.66, 0.87, 1.06, 1.25 and 1.45 times the momentum
        // form's. Past six coordinates it is not worth deriving.
        None if lowered.coords.len() > 6 => &[Form::Momentum],
        None => &[Form::Christoffel, Form::Momentum],
    };
    // Each form is derived in its own copy of the arena, so that the one kept is bit for bit
    // what `--derivation` of that form alone would give (the simplifier's canonical order
    // depends on node ids).
    let mut best: Option<(Derived, Arena)> = None;
    for &form in forms {
        let mut arena = lowered.arena.clone();
        let derived = derive_form(&mut arena, &lowered, form, options.simplify, timings);
        if best
            .as_ref()
            .is_none_or(|(b, _)| derived.nodes.simplified < b.nodes.simplified)
        {
            best = Some((derived, arena));
        }
    }
    let (best, arena) = best.expect("invariant: at least one form is derived");
    lowered.arena = arena;
    if options.simplify {
        // Root functions run at every step: they get the same simplification as the dynamics.
        let start = Instant::now();
        simplify_events(&mut lowered.arena, &mut lowered.events);
        timings.simplify += start.elapsed().as_secs_f64();
    }

    let positive = positive_masses(&mut lowered.arena, &lowered.inertials);
    let mut initial: Vec<ExprId> = lowered.coords.iter().map(|c| c.initial).collect();
    initial.extend(lowered.coords.iter().map(|c| c.initial_rate));
    initial.extend(lowered.states.iter().map(|s| s.initial));
    System {
        name: lowered.name,
        arena: lowered.arena,
        params: lowered.params,
        coords: lowered.coords,
        states: lowered.states,
        outputs: lowered.outputs,
        discretes: lowered.discretes,
        events: lowered.events,
        mass_matrix: best.mass_matrix,
        forcing: best.forcing,
        state_rates: best.state_rates,
        kinetic: best.kinetic,
        potential: best.potential,
        initial,
        simulation: lowered.simulation,
        sampling: lowered.sampling,
        positive,
        nodes: best.nodes,
        form: best.form,
        folds: lowered.folds,
        figure: lowered.figure,
    }
}

/// What must be positive before a run: each mass; for one that depends on states, which may
/// start at zero (an empty bucket), `if m >= 0 then 1 else m`, so that zero passes and a
/// negative (or NaN) initial mass is reported with its value.
fn positive_masses(arena: &mut Arena, inertials: &[ir::Inertial]) -> Vec<(String, ExprId)> {
    inertials
        .iter()
        .map(|inertial| {
            let mass = inertial.mass;
            let may_start_empty = arena
                .reachable(&[mass])
                .into_iter()
                .any(|id| matches!(arena.node(id), Node::Var(Var::State(_))));
            let checked = if may_start_empty {
                let zero = arena.zero();
                let one = arena.one();
                let not_negative = arena.cmp(CmpOp::Ge, mass, zero);
                arena.select(not_negative, one, mass)
            } else {
                mass
            };
            (format!("the mass of `{}`", inertial.name), checked)
        })
        .collect()
}

/// Every expression of the time diagram, simplified together (they share subexpressions).
fn simplify_events(arena: &mut Arena, events: &mut [ir::Event]) {
    fn slots(event: &mut ir::Event) -> Vec<&mut ExprId> {
        let mut slots: Vec<&mut ExprId> = Vec::new();
        match &mut event.trigger {
            ir::Trigger::At(time) => slots.push(time),
            ir::Trigger::After { delay, .. } => slots.push(delay),
            ir::Trigger::When {
                root,
                hysteresis,
                guard,
                ..
            } => {
                slots.push(root);
                slots.extend(hysteresis.as_mut());
                slots.extend(guard.as_mut());
            }
        }
        for action in &mut event.actions {
            match action {
                ir::Action::Assign { value, .. } | ir::Action::Reinit { value, .. } => {
                    slots.push(value);
                }
                ir::Action::Stop { .. } | ir::Action::Log { .. } | ir::Action::Warn { .. } => {}
            }
        }
        slots.extend(event.shown.iter_mut().map(|shown| &mut shown.value));
        slots
    }
    let roots: Vec<ExprId> = events
        .iter_mut()
        .flat_map(|event| slots(event).into_iter().map(|id| *id))
        .collect();
    if roots.is_empty() {
        return;
    }
    let simplified = simplify_smallest(arena, &roots);
    let mut next = simplified.into_iter();
    for event in events.iter_mut() {
        for slot in slots(event) {
            if let Some(id) = next.next() {
                *slot = id;
            }
        }
    }
}

fn derive_form(
    arena: &mut Arena,
    lowered: &ir::Lowered,
    form: Form,
    run_simplifier: bool,
    timings: &mut Timings,
) -> Derived {
    let start = Instant::now();
    let n = lowered.coords.len();
    let elements: Vec<MassElement<'_>> = lowered
        .inertials
        .iter()
        .map(|e| MassElement {
            mass: e.mass,
            com: e.com_world,
            inertia: e.inertia_body,
            omega_jacobian: &e.omega_jacobian,
        })
        .collect();
    let state_rates: Vec<ExprId> = lowered.states.iter().map(|s| s.rate).collect();
    let equations = if form == Form::Composite {
        let placements: Vec<Placement> = lowered
            .inertials
            .iter()
            .map(|e| Placement {
                rotation: e.rotation,
                coord: e.coord,
            })
            .collect();
        composite::derive(
            arena,
            &elements,
            &placements,
            &joint_axes(lowered),
            lowered.gravity,
            &lowered.generalized_forces,
            &state_rates,
        )
    } else {
        lagrange::derive(
            arena,
            n,
            &elements,
            lowered.gravity,
            &lowered.generalized_forces,
            &state_rates,
            form,
        )
    };
    let potential = arena.add(equations.gravity_potential, lowered.elastic_potential);
    timings.derive += start.elapsed().as_secs_f64();

    let start = Instant::now();
    // The mass matrix goes in as its upper triangle; the symmetric copy is restored after.
    let mut roots: Vec<ExprId> = Vec::new();
    for i in 0..n {
        for j in i..n {
            roots.push(equations.mass_matrix[i * n + j]);
        }
    }
    roots.extend(&equations.forcing);
    roots.extend(&state_rates);
    let derived = arena.count(&roots);
    // The energies ride along so that they are simplified with the same sharing.
    roots.push(equations.kinetic);
    roots.push(potential);
    // On long chains the composite form's equations are already as small as the simplifier
    // makes them (a 100-link chain: 187 657 nodes before and after, in 2 s of the 3.9 s
    // compile), so past this size they are left as derived.
    let worth_simplifying = form != Form::Composite || derived <= COMPOSITE_SIMPLIFY_LIMIT;
    let mut roots = if run_simplifier && worth_simplifying {
        simplify_smallest(arena, &roots)
    } else {
        roots
    };
    let potential = roots.pop().expect("invariant: potential root pushed above");
    let kinetic = roots.pop().expect("invariant: kinetic root pushed above");
    let simplified = arena.count(&roots);
    let mut mass_matrix = vec![ExprId(0); n * n];
    let mut next = roots.iter().copied();
    for i in 0..n {
        for j in i..n {
            let m = next
                .next()
                .expect("invariant: one root per upper-triangle entry");
            mass_matrix[i * n + j] = m;
            mass_matrix[j * n + i] = m;
        }
    }
    let forcing: Vec<ExprId> = next.by_ref().take(n).collect();
    let state_rates: Vec<ExprId> = next.collect();
    timings.simplify += start.elapsed().as_secs_f64();
    Derived {
        form,
        mass_matrix,
        forcing,
        state_rates,
        kinetic,
        potential,
        nodes: NodeCounts {
            derived,
            simplified,
        },
    }
}
