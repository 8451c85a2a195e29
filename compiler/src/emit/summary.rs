//! The summary `emtm compile` prints: names, sizes, the form of the equations, timings.

use std::io::{self, Write};

use crate::compiled::CompiledModel;
use crate::pipeline::{System, Timings};
use crate::symbolic::lagrange::Form;
use crate::units;

pub fn summary(
    out: &mut dyn Write,
    system: &System,
    timings: &Timings,
    model: &CompiledModel,
) -> io::Result<()> {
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
