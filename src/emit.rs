//! Printing compiled systems: the summary, equations as text or LaTeX, JSON.

use std::io::Write;

use anyhow::{Result, bail};
use emtm_compiler::compiled::CompiledModel;
use emtm_compiler::pipeline::{System, Timings};
use emtm_compiler::symbolic::expr::{ExprId, Var};
use emtm_compiler::symbolic::lagrange::Form;
use emtm_compiler::symbolic::print::{
    latex_name, text_listing, to_latex_with_shared, to_text, to_text_with_shared,
};
use emtm_compiler::units;
use emtm_runtime::linalg::spectrum::spectrum;
use emtm_runtime::linalg::{cholesky_in_place, cholesky_solve_in_place};
use emtm_runtime::model::Model;
use serde_json::{Value, json};

fn namer(system: &System) -> impl Fn(Var) -> String + '_ {
    move |var| match var {
        Var::Time => "time".to_string(),
        Var::Coord(k) => system.coords[k as usize].name.clone(),
        Var::Rate(k) => format!("der({})", system.coords[k as usize].name),
        Var::State(k) => system.states[k as usize].name.clone(),
        Var::Param(j) => system.input_name(j).to_string(),
    }
}

pub fn summary(
    out: &mut dyn Write,
    system: &System,
    timings: &Timings,
    model: &CompiledModel,
) -> Result<()> {
    let n = system.n_coords();
    writeln!(out, "model {}", system.name)?;
    let coords: Vec<&str> = system.coords.iter().map(|c| c.name.as_str()).collect();
    let states: Vec<&str> = system.states.iter().map(|s| s.name.as_str()).collect();
    writeln!(out, "  {}", name_list("coordinates", &coords))?;
    writeln!(out, "  {}", name_list("states", &states))?;
    let discretes: Vec<&str> = system.discretes.iter().map(|d| d.name.as_str()).collect();
    let events: Vec<&str> = system.events.iter().map(|e| e.name.as_str()).collect();
    if !discretes.is_empty() || !events.is_empty() {
        writeln!(out, "  {}", name_list("discrete variables", &discretes))?;
        writeln!(out, "  {}", name_list("events", &events))?;
    }
    if system.params.is_empty() {
        writeln!(out, "  parameters: none")?;
    } else {
        writeln!(out, "  parameters ({}):", system.params.len())?;
    }
    for p in &system.params {
        match &p.unit_text {
            Some(u) => {
                let unit = units::Unit {
                    scale: p.unit_scale,
                    dim: p.dim,
                };
                writeln!(
                    out,
                    "    {} = {}",
                    p.name,
                    units::format_value(p.value, &unit, u)
                )?
            }
            None => writeln!(out, "    {} = {}", p.name, p.value)?,
        }
    }
    if system.outputs.is_empty() {
        writeln!(out, "  outputs: none")?;
    } else {
        writeln!(out, "  outputs ({})", system.outputs.len())?;
    }
    writeln!(out, "  M: {n}x{n}, f: {n}, g: {}", system.states.len())?;
    writeln!(
        out,
        "  expression nodes: {} derived, {} after simplification",
        system.nodes.derived, system.nodes.simplified
    )?;
    let form = match system.form {
        Form::Christoffel => "Christoffel",
        Form::Momentum => "momentum",
        Form::Composite => "composite-inertia momentum",
    };
    writeln!(out, "  velocity terms: {form} form")?;
    writeln!(out, "  dynamics tape: {} instructions", model.dynamics_ops)?;
    match model.solved_ops {
        Some(ops) => writeln!(
            out,
            "  solved dynamics tape (M q̈ = f solved in the code): {ops} instructions"
        )?,
        // Without coordinates there is no M q̈ = f to solve.
        None if n == 0 => {}
        None => writeln!(out, "  M q̈ = f solved by the runtime")?,
    }
    let ms = |s: f64| s * 1e3;
    writeln!(
        out,
        "  compile time: parse {:.3} ms, lower {:.3} ms, derive {:.3} ms, simplify {:.3} ms, codegen {:.3} ms, total {:.3} ms",
        ms(timings.parse),
        ms(timings.lower),
        ms(timings.derive),
        ms(timings.simplify),
        ms(model.codegen_seconds),
        ms(timings.parse
            + timings.lower
            + timings.derive
            + timings.simplify
            + model.codegen_seconds)
    )?;
    Ok(())
}

/// `coordinates (2): a, b`, or `coordinates: none`.
fn name_list(what: &str, names: &[&str]) -> String {
    if names.is_empty() {
        format!("{what}: none")
    } else {
        format!("{what} ({}): {}", names.len(), names.join(", "))
    }
}

fn equation_roots(system: &System) -> Vec<(String, ExprId)> {
    let n = system.n_coords();
    let mut roots = Vec::new();
    for i in 0..n {
        for j in i..n {
            roots.push((
                format!("M[{}][{}]", i + 1, j + 1),
                system.mass_matrix[i * n + j],
            ));
        }
    }
    for (i, c) in system.coords.iter().enumerate() {
        roots.push((format!("f[{}] ({})", i + 1, c.name), system.forcing[i]));
    }
    for (s, &g) in system.states.iter().zip(&system.state_rates) {
        roots.push((format!("der({})", s.name), g));
    }
    roots
}

pub fn equations(out: &mut dyn Write, system: &System) -> Result<()> {
    let names = namer(system);
    writeln!(
        out,
        "// model {}: M(q) q'' = f(q, q', x, t), x' = g(q, q', x, t), SI units",
        system.name
    )?;
    let roots = equation_roots(system);
    write!(
        out,
        "{}",
        to_text_with_shared(&system.arena, &roots, &names)
    )?;
    writeln!(
        out,
        "T = {}",
        to_text(&system.arena, system.kinetic, &names)
    )?;
    writeln!(
        out,
        "V = {}",
        to_text(&system.arena, system.potential, &names)
    )?;
    time_diagram(out, system, &names)
}

/// The discrete variables and events, with every expression in SI as the code evaluates it.
fn time_diagram(out: &mut dyn Write, system: &System, names: &dyn Fn(Var) -> String) -> Result<()> {
    use emtm_compiler::lower::ir::{Action, StateRef, Trigger};
    use emtm_runtime::model::hybrid::{Direction, DiscreteKind};
    if system.discretes.is_empty() && system.events.is_empty() {
        return Ok(());
    }
    let text = |id: ExprId| to_text(&system.arena, id, names);
    for discrete in &system.discretes {
        let kind = match &discrete.kind {
            DiscreteKind::Enum {
                type_name,
                variants,
            } => {
                format!("{type_name} {{ {} }}", variants.join(", "))
            }
            DiscreteKind::Int => "int".to_string(),
            DiscreteKind::Bool => "bool".to_string(),
        };
        let var = emtm_runtime::model::hybrid::DiscreteVar {
            name: discrete.name.clone(),
            kind: discrete.kind.clone(),
            initial: discrete.initial,
        };
        writeln!(
            out,
            "discrete {}: {kind} = {}",
            discrete.name,
            var.format_value(discrete.initial)
        )?;
    }
    for event in &system.events {
        let trigger = match &event.trigger {
            Trigger::At(time) => format!("at t = {}", text(*time)),
            Trigger::After { event, delay } => {
                format!("after `{}` + {}", system.events[*event].name, text(*delay))
            }
            Trigger::When {
                root,
                direction,
                hysteresis,
                guard,
            } => {
                let direction = match direction {
                    Direction::Rising => "rises through 0",
                    Direction::Falling => "falls through 0",
                    Direction::Both => "crosses 0",
                };
                // A condition of discrete parts only is a guard on a constant root.
                if system.arena.as_const(*root) == Some(1.0)
                    && let Some(guard) = guard
                {
                    format!("when {} becomes true", text(*guard))
                } else {
                    let mut trigger = format!("when {} {direction}", text(*root));
                    if let Some(band) = hysteresis {
                        trigger += &format!(", hysteresis {}", text(*band));
                    }
                    if let Some(guard) = guard {
                        trigger += &format!(", if {}", text(*guard));
                    }
                    trigger
                }
            }
        };
        writeln!(out, "event {}: {trigger}", event.name)?;
        for action in &event.actions {
            let line = match action {
                Action::Assign { var, value } => {
                    let discrete = &system.discretes[*var];
                    // A constant variant reads better by name than by index.
                    let value = match (&discrete.kind, system.arena.as_const(*value)) {
                        (DiscreteKind::Enum { variants, .. }, Some(index))
                            if index >= 0.0 && (index as usize) < variants.len() =>
                        {
                            variants[index as usize].clone()
                        }
                        (DiscreteKind::Bool, Some(value)) => (value != 0.0).to_string(),
                        _ => text(*value),
                    };
                    format!("{} = {value}", discrete.name)
                }
                Action::Reinit { target, value } => {
                    let name = match *target {
                        StateRef::Coord(k) => system.coords[k as usize].name.clone(),
                        StateRef::Rate(k) => format!("der({})", system.coords[k as usize].name),
                        StateRef::State(k) => system.states[k as usize].name.clone(),
                    };
                    format!("reinit({name}, {})", text(*value))
                }
                Action::Stop { reason } => format!("stop {reason:?}"),
                Action::Log { text } => format!("log {text:?}"),
                Action::Warn { text } => format!("warn {text:?}"),
            };
            writeln!(out, "  {line}")?;
        }
    }
    Ok(())
}

pub fn latex(out: &mut dyn Write, system: &System) -> Result<()> {
    let coord = |k: u32| latex_name(&system.coords[k as usize].name);
    let names = |var: Var| match var {
        Var::Time => "t".to_string(),
        Var::Coord(k) => coord(k),
        Var::Rate(k) => format!("\\dot{{{}}}", coord(k)),
        Var::State(k) => latex_name(&system.states[k as usize].name),
        Var::Param(j) => latex_name(system.input_name(j)),
    };
    writeln!(
        out,
        "% model {}: M(q) \\ddot{{q}} = f(q, \\dot{{q}}, x, t), \\dot{{x}} = g(q, \\dot{{q}}, x, t), SI units",
        system.name
    )?;
    let n = system.n_coords();
    let mut roots = Vec::new();
    for i in 0..n {
        for j in i..n {
            roots.push((
                format!("M_{{{},{}}}", i + 1, j + 1),
                system.mass_matrix[i * n + j],
            ));
        }
    }
    for (i, c) in system.coords.iter().enumerate() {
        roots.push((
            format!("f_{{{}}} \\, ({})", i + 1, latex_name(&c.name)),
            system.forcing[i],
        ));
    }
    for (s, &g) in system.states.iter().zip(&system.state_rates) {
        roots.push((format!("\\dot{{{}}}", latex_name(&s.name)), g));
    }
    if roots.is_empty() {
        writeln!(out, "% no equations")?;
        return Ok(());
    }
    writeln!(out, "\\begin{{align}}")?;
    write!(
        out,
        "{}",
        to_latex_with_shared(&system.arena, &roots, &names)
    )?;
    writeln!(out, "\\end{{align}}")?;
    Ok(())
}

pub fn json(out: &mut dyn Write, system: &System) -> Result<()> {
    let names = namer(system);
    let n = system.n_coords();
    // Every expression printed in one listing, the shared subexpressions named `s1`, `s2`, ...
    // (`s_1`, ... if a name of the model already looks like that).
    let mut roots: Vec<ExprId> = system.outputs.iter().map(|o| o.value).collect();
    roots.extend(&system.mass_matrix);
    roots.extend(&system.forcing);
    roots.extend(&system.state_rates);
    roots.extend([system.kinetic, system.potential]);
    let model_names: Vec<String> = (0..system.coords.len() as u32)
        .flat_map(|k| [Var::Coord(k), Var::Rate(k)])
        .chain((0..system.states.len() as u32).map(Var::State))
        .chain((0..(system.params.len() + system.discretes.len()) as u32).map(Var::Param))
        .chain([Var::Time])
        .map(&names)
        .collect();
    let mut prefix = String::from("s");
    while model_names.iter().any(|name| {
        name.strip_prefix(prefix.as_str())
            .is_some_and(|rest| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
    }) {
        prefix.push('_');
    }
    let listing = text_listing(&system.arena, &roots, &names, &prefix);
    let mut texts = listing.roots.into_iter();
    let mut next = || texts.next().unwrap_or_default();
    let outputs: Vec<Value> = system
        .outputs
        .iter()
        .map(|o| json!({"name": o.name, "unit": o.unit_text, "value": next()}))
        .collect();
    let mass_matrix: Vec<Vec<String>> = (0..n).map(|_| (0..n).map(|_| next()).collect()).collect();
    let forcing: Vec<String> = system.forcing.iter().map(|_| next()).collect();
    let state_rates: Vec<String> = system.state_rates.iter().map(|_| next()).collect();
    let kinetic = next();
    let potential = next();
    let doc = json!({
        "model": system.name,
        "parameters": system.params.iter().map(|p| json!({"name": p.name, "value_si": p.value, "unit": p.unit_text})).collect::<Vec<_>>(),
        "coordinates": system.coords.iter().map(|c| json!({"name": c.name, "dimension": c.dim.describe()})).collect::<Vec<_>>(),
        "states": system.states.iter().map(|s| json!({"name": s.name, "dimension": s.dim.describe()})).collect::<Vec<_>>(),
        "shared": listing.shared.into_iter().map(|(name, value)| json!({"name": name, "value": value})).collect::<Vec<_>>(),
        "outputs": outputs,
        "mass_matrix": mass_matrix,
        "forcing": forcing,
        "state_rates": state_rates,
        "kinetic_energy": kinetic,
        "potential_energy": potential,
        "nodes": {"derived": system.nodes.derived, "simplified": system.nodes.simplified},
        "velocity_terms": match system.form { Form::Christoffel => "christoffel", Form::Momentum => "momentum", Form::Composite => "composite" },
        "discrete": system.discretes.iter().map(discrete_json).collect::<Vec<_>>(),
        "events": system.events.iter().map(|e| json!({"name": e.name, "trigger": e.trigger_text})).collect::<Vec<_>>(),
    });
    serde_json::to_writer_pretty(&mut *out, &doc)?;
    writeln!(out)?;
    Ok(())
}

fn discrete_json(discrete: &emtm_compiler::lower::ir::Discrete) -> Value {
    use emtm_runtime::model::hybrid::DiscreteKind;
    let (ty, variants) = match &discrete.kind {
        DiscreteKind::Enum {
            type_name,
            variants,
        } => (type_name.as_str(), Some(variants)),
        DiscreteKind::Int => ("int", None),
        DiscreteKind::Bool => ("bool", None),
    };
    json!({"name": discrete.name, "type": ty, "variants": variants, "initial": discrete.initial})
}

/// `q=[..], qd=[..], x=[..], t=..` into y (parts not given keep their values); returns t.
///
/// Parts are separated by commas, each given at most once; list entries are finite numbers
/// separated by single commas (`[]` is the empty list). A part's value may also be a single
/// number without brackets.
pub fn parse_state(text: &str, y: &mut [f64], n_coords: usize, n_states: usize) -> Result<f64> {
    let mut t = 0.0;
    let mut seen: Vec<&str> = Vec::new();
    let mut rest = text.trim_start();
    if rest.is_empty() {
        bail!("`--at`: no state given; expected e.g. `q=[0.1], qd=[0], t=0`");
    }
    loop {
        let key_len = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        let key = &rest[..key_len];
        if key.is_empty() {
            bail!("`--at`: expected a part (q, qd, x or t) at `{rest}`");
        }
        let (offset, len) = match key {
            "q" => (0, n_coords),
            "qd" => (n_coords, n_coords),
            "x" => (2 * n_coords, n_states),
            "t" => (0, 1),
            other => bail!("`--at`: unknown part `{other}` (expected q, qd, x or t)"),
        };
        if seen.contains(&key) {
            bail!("`--at`: `{key}` is given twice");
        }
        seen.push(key);
        rest = rest[key_len..].trim_start();
        let Some(after) = rest.strip_prefix('=') else {
            bail!("`--at`: expected `=` after `{key}`");
        };
        rest = after.trim_start();
        let values: Vec<f64> = if let Some(inner) = rest.strip_prefix('[') {
            if key == "t" {
                bail!("`--at`: `t` takes one number, not a list");
            }
            let Some(end) = inner.find(']') else {
                bail!("`--at`: missing `]` after `{key}=[`");
            };
            let list = &inner[..end];
            rest = &inner[end + 1..];
            if list.trim().is_empty() {
                Vec::new()
            } else {
                list.split(',')
                    .map(|entry| {
                        if entry.trim().is_empty() {
                            bail!("`--at`: empty entry in `{key}=[{list}]`");
                        }
                        at_number(entry.trim(), key)
                    })
                    .collect::<Result<_>>()?
            }
        } else {
            let end = rest
                .find(|c: char| c == ',' || c.is_whitespace())
                .unwrap_or(rest.len());
            if end == 0 {
                bail!("`--at`: expected a value after `{key}=`");
            }
            let value = at_number(&rest[..end], key)?;
            rest = &rest[end..];
            vec![value]
        };
        if key == "t" {
            t = values[0];
        } else {
            if values.len() != len {
                bail!("`--at`: `{key}` needs {len} values, got {}", values.len());
            }
            y[offset..offset + len].copy_from_slice(&values);
        }
        rest = rest.trim_start();
        if rest.is_empty() {
            return Ok(t);
        }
        let Some(after) = rest.strip_prefix(',') else {
            bail!("`--at`: expected `,` after the `{key}` part, found `{rest}`");
        };
        rest = after.trim_start();
        if rest.is_empty() {
            bail!("`--at`: nothing after the last `,`");
        }
    }
}

/// One number of `--at`: finite.
fn at_number(text: &str, key: &str) -> Result<f64> {
    let value: f64 = text
        .parse()
        .map_err(|_| anyhow::anyhow!("`--at`: `{text}` in `{key}` is not a number"))?;
    if !value.is_finite() {
        bail!("`--at`: `{text}` in `{key}` is not a finite number");
    }
    Ok(value)
}

pub fn eval_json(
    out: &mut dyn Write,
    system: &System,
    model: &CompiledModel,
    t: f64,
    y: &[f64],
    p: &[f64],
) -> Result<()> {
    let dims = model.dims();
    let n = dims.n_coords;
    let mut dyn_out = vec![0.0; dims.n_dynamics()];
    model.eval_dynamics(t, y, p, &mut dyn_out);
    let mut outputs = vec![0.0; dims.n_outputs];
    model.eval_outputs(t, y, p, &mut outputs);
    let (kinetic, potential) = model.energy(t, y, p);
    let num = |v: f64| {
        if v.is_finite() {
            json!(v)
        } else {
            json!(v.to_string())
        }
    };
    let m: Vec<Value> = (0..n)
        .map(|i| Value::Array((0..n).map(|j| num(dyn_out[i * n + j])).collect()))
        .collect();
    let f: Vec<Value> = dyn_out[n * n..n * n + n].iter().map(|&v| num(v)).collect();
    let g: Vec<Value> = dyn_out[n * n + n..].iter().map(|&v| num(v)).collect();
    // The accelerations and M's spectrum, so a derivation can be cross-checked (and a
    // near-singular M diagnosed) at any state.
    let mass = &dyn_out[..n * n];
    let mut factor = mass.to_vec();
    let qdd: Value = match cholesky_in_place(&mut factor, n) {
        Ok(()) => {
            let mut rhs = dyn_out[n * n..n * n + n].to_vec();
            cholesky_solve_in_place(&factor, n, &mut rhs);
            Value::Array(rhs.iter().map(|&v| num(v)).collect())
        }
        Err(_) => Value::Null,
    };
    let analysis = spectrum(mass, n);
    let eigenvalues: Value = analysis.as_ref().map_or(Value::Null, |a| {
        Value::Array(a.eigenvalues.iter().map(|&v| num(v)).collect())
    });
    let condition = analysis
        .as_ref()
        .map_or(Value::Null, |a| num(a.condition_number()));
    let mut outs = serde_json::Map::new();
    for (o, v) in system.outputs.iter().zip(&outputs) {
        outs.insert(o.name.clone(), num(*v));
    }
    let doc = json!({
        "t": t,
        "y": model.y_names().iter().zip(y).map(|(k, v)| (k.clone(), num(*v))).collect::<serde_json::Map<_, _>>(),
        "M": m,
        "f": f,
        "g": g,
        "qdd": qdd,
        "M_eigenvalues": eigenvalues,
        "M_condition": condition,
        "T": num(kinetic),
        "V": num(potential),
        "outputs_si": outs,
    });
    serde_json::to_writer_pretty(&mut *out, &doc)?;
    writeln!(out)?;
    Ok(())
}
