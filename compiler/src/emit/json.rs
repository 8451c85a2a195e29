//! The compiled system as JSON: parameters, coordinates, states, every expression as text
//! (shared subexpressions listed once), and the time diagram.

use std::io::{self, Write};

use emtm_runtime::model::hybrid::DiscreteKind;
use serde_json::{Value, json};

use crate::pipeline::System;
use crate::symbolic::expr::{ExprId, Var};
use crate::symbolic::lagrange::Form;
use crate::symbolic::print::text_listing;

pub fn json(out: &mut dyn Write, system: &System) -> io::Result<()> {
    let names = super::namer(system);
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

fn discrete_json(discrete: &crate::lower::ir::Discrete) -> Value {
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
