//! The mass matrix at the initial state, checked before any code is generated.
//!
//! A singular `M` means some motion carries no inertia (a revolute joint about a point mass's
//! own line, two joints turning the same body about one axis); a badly conditioned one means
//! accelerations along some direction keep few significant digits. Both are reported at the
//! coordinates involved, with the direction from the eigen-analysis, because the failing
//! Cholesky pivot alone names only the last coordinate of a dependent set.

use emtm_runtime::linalg::cholesky_in_place;
use emtm_runtime::linalg::spectrum::{Spectrum, spectrum};

use super::System;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::symbolic::eval::{Env, eval};

/// Above this condition number `M q̈ = f` loses more than 12 of the 16 significant digits.
pub const ILL_CONDITIONED: f64 = 1e12;

pub fn check_mass_matrix(system: &System, diags: &mut Diagnostics) {
    let n = system.n_coords();
    if n == 0 {
        return;
    }
    let inputs = system.input_values();
    let p = inputs.as_slice();
    let y0 = system.initial_state(p);
    let env = Env {
        time: 0.0,
        coords: &y0[..n],
        rates: &y0[n..2 * n],
        states: &y0[2 * n..],
        params: p,
    };
    let mass = eval(&system.arena, &system.mass_matrix, &env);
    let analysis = spectrum(&mass, n);
    // The same factorization, and so the same verdict, as every evaluation during the run.
    let mut factor = mass.clone();
    match cholesky_in_place(&mut factor, n) {
        Err(failure) => diags.push(singular(system, failure.pivot_index, analysis.as_ref())),
        Ok(()) => {
            if let Some(analysis) = analysis.filter(|a| a.condition_number() > ILL_CONDITIONED) {
                diags.push(ill_conditioned(system, &analysis));
            }
        }
    }
}

fn singular(system: &System, pivot_index: usize, analysis: Option<&Spectrum>) -> Diagnostic {
    let weakest = analysis
        .map(Spectrum::weakest_components)
        .unwrap_or_default();
    let involved: Vec<(usize, f64)> = weakest.iter().collect();
    if involved.len() < 2 {
        let index = involved.first().map_or(pivot_index, |&(index, _)| index);
        let c = &system.coords[index];
        return Diagnostic::new(
            Code::SingularMassMatrix,
            format!(
                "the mass matrix is singular at the initial state: coordinate `{}` moves no inertia",
                c.name
            ),
        )
        .primary(c.span, "this coordinate")
        .note("every moving joint must carry mass or rotational inertia, directly or through the bodies after it")
        .help("give the bodies after this joint a mass and an inertia tensor");
    }
    let names: Vec<String> = involved
        .iter()
        .map(|&(index, _)| format!("`{}`", system.coords[index].name))
        .collect();
    let mut diagnostic = Diagnostic::new(
        Code::SingularMassMatrix,
        format!(
            "the mass matrix is singular at the initial state: coordinates {} together move no inertia",
            join_names(&names)
        ),
    )
    .primary(system.coords[involved[0].0].span, "this coordinate");
    for &(index, _) in &involved[1..] {
        diagnostic = diagnostic.secondary(system.coords[index].span, "moves against this one");
    }
    diagnostic
        .note(format!(
            "moving along {} changes no body's position or orientation",
            direction(system, analysis)
        ))
        .help("two joints probably produce the same motion (the same axis through the same point): remove one, or put inertia on the body between them")
}

fn ill_conditioned(system: &System, analysis: &Spectrum) -> Diagnostic {
    let weakest = analysis.weakest_components();
    let involved: Vec<(usize, f64)> = weakest.iter().collect();
    let index = involved.first().map_or(0, |&(index, _)| index);
    let condition = analysis.condition_number();
    let mut diagnostic = Diagnostic::new(
        Code::IllConditionedMassMatrix,
        format!(
            "the mass matrix is badly conditioned at the initial state (condition number {condition:.1e})"
        ),
    )
    .primary(system.coords[index].span, "the motion with the least inertia involves this coordinate");
    for &(other, _) in involved.iter().skip(1) {
        diagnostic = diagnostic.secondary(system.coords[other].span, "and this one");
    }
    diagnostic.note(format!(
        "along {} the inertia is {:.1e} of the largest, so accelerations there keep only about {} significant digits",
        direction(system, Some(analysis)),
        1.0 / condition,
        (16.0 - condition.log10()).floor().max(0.0)
    ))
    .help("check for a body with a tiny mass or inertia next to heavy ones; if it is meant, give it a realistic value or fix the joint")
}

/// `0.71·a − 0.71·b` in coordinate names.
fn direction(system: &System, analysis: Option<&Spectrum>) -> String {
    let weakest = analysis
        .map(Spectrum::weakest_components)
        .unwrap_or_default();
    weakest.describe(|index| system.coords[index].name.clone())
}

fn join_names(names: &[String]) -> String {
    match names {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}
