//! The equations as text: M, f, g with shared subexpressions named, T, V, and the time
//! diagram, every expression in SI as the generated code evaluates it.

use std::io::{self, Write};

use emtm_runtime::model::hybrid::{Direction, DiscreteKind, DiscreteVar};

use crate::lower::ir::{Action, StateRef, Trigger};
use crate::pipeline::System;
use crate::symbolic::expr::{ExprId, Var};
use crate::symbolic::print::{to_text, to_text_with_shared};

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

pub fn equations(out: &mut dyn Write, system: &System) -> io::Result<()> {
    let names = super::namer(system);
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
fn time_diagram(
    out: &mut dyn Write,
    system: &System,
    names: &dyn Fn(Var) -> String,
) -> io::Result<()> {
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
        let var = DiscreteVar {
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
