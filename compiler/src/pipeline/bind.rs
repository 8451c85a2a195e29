//! Binding parameter values given from outside the model (`--set NAME=VALUE`) to a compiled
//! system. Parameters are inputs of the equations, so binding sets values and leaves the
//! equations alone: the parameters computed from the bound ones, the initial state and the
//! mass-matrix check follow by evaluation. What lowering computed from parameters (the
//! `simulation` settings, absolute tolerances, [`ir::Fold`]) is computed again, and masses
//! known before the run are checked again; a value fixed
//! in the compiled model (a `sampling` setting, a table, a distribution's argument) that a
//! binding would change is refused, as is a binding of a parameter computed from others, which
//! the equations do not read.

use crate::diag::{Code, Diagnostic, Diagnostics, Span};
use crate::lower::ir;
use crate::symbolic::eval::{Env, eval_one};
use crate::symbolic::expr::{ExprId, Node, Var};
use crate::units::Dimension;
use emtm_runtime::solvers::{MAX_OUTPUT_ROWS, MIN_RTOL};

use super::System;

/// A parameter value given from outside the model (`--set m_cargo=450kg`), already in SI.
#[derive(Clone, Debug)]
pub struct Override {
    pub name: String,
    pub value: f64,
    pub dim: Dimension,
}

impl System {
    /// Bind `overrides` to the parameters of the same names. The diagnostics say what could
    /// not be bound; with errors among them the system is left partly bound.
    pub fn bind(&mut self, overrides: &[Override]) -> Diagnostics {
        let mut diags = Diagnostics::default();
        let bound = self.match_overrides(overrides, &mut diags);
        if bound.is_empty() || diags.has_errors() {
            return diags;
        }
        for &(index, value) in &bound {
            self.params[index].value = value;
        }
        self.fix_random(&bound, &mut diags);
        self.recompute_derived(&mut diags);
        self.recompute_folds(&bound, &mut diags);
        self.check_initial_values(&mut diags);
        diags
    }

    /// Each override's parameter index and value, in declaration order; the ones that name no
    /// parameter, have the wrong dimension or name a computed parameter are reported.
    fn match_overrides(
        &self,
        overrides: &[Override],
        diags: &mut Diagnostics,
    ) -> Vec<(usize, f64)> {
        let mut bound = Vec::new();
        for (index, param) in self.params.iter().enumerate() {
            let Some(given) = overrides.iter().find(|o| o.name == param.name) else {
                continue;
            };
            let name = &param.name;
            if given.dim != param.dim {
                diags.push(
                    Diagnostic::new(
                        Code::UnitMismatch,
                        format!("`--set {name}` has the wrong dimension"),
                    )
                    .primary(
                        param.name_span,
                        format!("`{name}` has dimension {}", param.dim.describe()),
                    )
                    .note(format!(
                        "the value given has dimension {}",
                        given.dim.describe()
                    )),
                );
                continue;
            }
            if param.derived {
                let inputs = self.inputs_of(param.expr);
                diags.push(
                    Diagnostic::new(
                        Code::ParameterNotSettable,
                        format!("`--set {name}`: parameter `{name}` is computed from other parameters"),
                    )
                    .primary(param.name_span, format!("computed from {}", quoted_list(&inputs)))
                    .note("the compiled equations use its value's expression, not an input of its own")
                    .help(format!(
                        "set {} instead, or give `{name}` a value of its own in the model",
                        quoted_list(&inputs)
                    )),
                );
                continue;
            }
            bound.push((index, given.value));
        }
        let mut unknown: Vec<&str> = overrides
            .iter()
            .filter(|o| !self.params.iter().any(|p| p.name == o.name))
            .map(|o| o.name.as_str())
            .collect();
        unknown.sort_unstable();
        for name in unknown {
            let mut d = Diagnostic::new(
                Code::UnknownParameter,
                format!(
                    "`--set {name}`: model `{}` has no parameter `{name}`",
                    self.name
                ),
            );
            let known = self.params.iter().map(|p| p.name.as_str());
            if let Some(s) = crate::diag::suggest::did_you_mean(name, known) {
                d = d.help(format!("did you mean `{s}`?"));
            }
            diags.push(d);
        }
        bound
    }

    /// The names of the input parameters `expr` reads, in declaration order.
    fn inputs_of(&self, expr: ExprId) -> Vec<String> {
        let mut indices: Vec<u32> = self
            .arena
            .reachable(&[expr])
            .into_iter()
            .filter_map(|id| match self.arena.node(id) {
                Node::Var(Var::Param(j)) if (j as usize) < self.params.len() => Some(j),
                _ => None,
            })
            .collect();
        indices.sort_unstable();
        indices.dedup();
        indices
            .into_iter()
            .map(|j| self.params[j as usize].name.clone())
            .collect()
    }

    /// A bound random parameter is no longer drawn: it leaves the sampling plan, and so do
    /// the correlations that name it (`correlation-ignored`).
    fn fix_random(&mut self, bound: &[(usize, f64)], diags: &mut Diagnostics) {
        let is_bound = |param: u32| bound.iter().any(|&(index, _)| index == param as usize);
        let random = &self.sampling.random;
        let mut kept = Vec::new();
        for c in &self.sampling.correlations {
            let fixed = [c.first, c.second]
                .into_iter()
                .find(|&k| is_bound(random[k].param));
            match fixed {
                Some(k) => diags.push(
                    Diagnostic::new(
                        Code::CorrelationIgnored,
                        format!(
                            "`{}` is fixed by `--set`, so this correlation is ignored",
                            random[k].name
                        ),
                    )
                    .primary(c.span, "ignored in this run"),
                ),
                None => kept.push(c.clone()),
            }
        }
        // Correlations name random parameters by position: renumber past the removed ones.
        let new_position: Vec<Option<usize>> = random
            .iter()
            .scan(0, |next, r| {
                Some((!is_bound(r.param)).then(|| {
                    *next += 1;
                    *next - 1
                }))
            })
            .collect();
        for c in &mut kept {
            c.first = new_position[c.first].unwrap_or(c.first);
            c.second = new_position[c.second].unwrap_or(c.second);
        }
        self.sampling.correlations = kept;
        self.sampling.random.retain(|r| !is_bound(r.param));
    }

    /// The inputs of the generated code with the current parameter values.
    fn bound_inputs(&self) -> Vec<f64> {
        self.input_values().as_slice().to_vec()
    }

    fn env<'e>(inputs: &'e [f64]) -> Env<'e> {
        Env {
            time: 0.0,
            coords: &[],
            rates: &[],
            states: &[],
            params: inputs,
        }
    }

    /// The values of the parameters computed from others, for reports and checks.
    fn recompute_derived(&mut self, diags: &mut Diagnostics) {
        let inputs = self.bound_inputs();
        for param in self.params.iter_mut().filter(|p| p.derived) {
            let value = eval_one(&self.arena, param.expr, &Self::env(&inputs));
            if !value.is_finite() {
                diags.push(
                    Diagnostic::new(
                        Code::NonFiniteValue,
                        format!("parameter `{}` evaluates to {value}", param.name),
                    )
                    .primary(
                        param.span,
                        "this is not a finite number with the values of `--set`",
                    ),
                );
            }
            param.value = value;
        }
    }

    /// The values lowering computed from the bound parameters, computed again.
    fn recompute_folds(&mut self, bound: &[(usize, f64)], diags: &mut Diagnostics) {
        let inputs = self.bound_inputs();
        let mut row_check: Option<Span> = None;
        let folds = std::mem::take(&mut self.folds);
        for fold in &folds {
            let Some(cause) = self.first_bound_input(fold.expr, bound) else {
                continue;
            };
            let value = eval_one(&self.arena, fold.expr, &Self::env(&inputs));
            if value.to_bits() == fold.value.to_bits() {
                continue;
            }
            match &fold.slot {
                &ir::FoldSlot::Simulation(setting) => {
                    let (what, slot) = match setting {
                        ir::Setting::TEnd => ("`t_end`", &mut self.simulation.t_end),
                        ir::Setting::DtOut => ("`dt_out`", &mut self.simulation.dt_out),
                        ir::Setting::Rtol => ("`rtol`", &mut self.simulation.rtol),
                        ir::Setting::Atol => ("`atol`", &mut self.simulation.atol),
                    };
                    if setting == ir::Setting::Rtol
                        && value.is_finite()
                        && !(MIN_RTOL..1.0).contains(&value)
                    {
                        diags.push(
                            Diagnostic::new(
                                Code::InvalidSetting,
                                format!("`rtol` must be at least {MIN_RTOL:e} and less than 1"),
                            )
                            .primary(fold.span, format!("this is {value}")),
                        );
                    } else if value.is_finite() && value > 0.0 {
                        *slot = Some(value);
                        if matches!(setting, ir::Setting::TEnd | ir::Setting::DtOut) {
                            row_check = row_check.or(Some(fold.span));
                        }
                    } else {
                        not_a_positive_setting(diags, fold.span, what);
                    }
                }
                &ir::FoldSlot::StateAtol(k) => {
                    let state = &mut self.states[k as usize];
                    let what = format!("the absolute tolerance `atol` of state `{}`", state.name);
                    set_tolerance(&mut state.atol, value, fold.span, &what, diags);
                }
                &(ir::FoldSlot::CoordAtol(k) | ir::FoldSlot::CoordRateAtol(k)) => {
                    let coord = &mut self.coords[k as usize];
                    let (name, slot) = match fold.slot {
                        ir::FoldSlot::CoordAtol(_) => ("atol", &mut coord.atol),
                        _ => ("rate_atol", &mut coord.rate_atol),
                    };
                    let what = format!(
                        "the absolute tolerance `{name}` of coordinate `{}`",
                        coord.name
                    );
                    set_tolerance(slot, value, fold.span, &what, diags);
                }
                ir::FoldSlot::Mass(name) => {
                    if let Some(problem) = crate::lower::mass_problem(name, value, false, fold.span)
                    {
                        diags.push(problem);
                    }
                }
                ir::FoldSlot::NodePositive(what) => {
                    if let Some(problem) = crate::lower::node_value_problem(what, value, fold.span)
                    {
                        diags.push(problem);
                    }
                }
                ir::FoldSlot::Fixed => {
                    let name = &self.params[cause].name;
                    diags.push(
                        Diagnostic::new(
                            Code::ParameterNotSettable,
                            format!("`--set {name}` changes a value fixed when the model is compiled"),
                        )
                        .primary(fold.span, format!("computed from `{name}` when the model is compiled"))
                        .note("sampling settings, class bounds, table entries and distribution arguments are part of the compiled model")
                        .help(format!("give `{name}` this value in the model instead")),
                    );
                }
            }
        }
        self.folds = folds;
        if let (Some(span), Some(t_end), Some(dt_out)) =
            (row_check, self.simulation.t_end, self.simulation.dt_out)
        {
            let n_rows = (t_end / dt_out).floor() + 1.0;
            if n_rows > MAX_OUTPUT_ROWS {
                diags.push(
                    Diagnostic::new(
                        Code::InvalidSetting,
                        format!(
                            "`dt_out` would write {n_rows:.0} rows over `t_end` (at most {MAX_OUTPUT_ROWS:.0})"
                        ),
                    )
                    .primary(span, "choose a larger output interval"),
                );
                self.simulation.dt_out = None;
            }
        }
    }

    /// The first bound parameter (by declaration) that `expr` reads.
    fn first_bound_input(&self, expr: ExprId, bound: &[(usize, f64)]) -> Option<usize> {
        let read = self.arena.reachable(&[expr]);
        bound.iter().map(|&(index, _)| index).find(|&index| {
            read.iter()
                .any(|&id| self.arena.node(id) == Node::Var(Var::Param(index as u32)))
        })
    }

    /// Initial values stay finite with the bound parameters.
    fn check_initial_values(&self, diags: &mut Diagnostics) {
        let inputs = self.bound_inputs();
        let initial = self.initial_state(&inputs);
        let n = self.coords.len();
        for (i, value) in initial.into_iter().enumerate() {
            if value.is_finite() {
                continue;
            }
            let (name, span) = if i < 2 * n {
                let coord = &self.coords[i % n];
                let name = if i < n {
                    coord.name.clone()
                } else {
                    format!("der({})", coord.name)
                };
                (name, coord.span)
            } else {
                let state = &self.states[i - 2 * n];
                (state.name.clone(), state.span)
            };
            diags.push(
                Diagnostic::new(
                    Code::NonFiniteValue,
                    format!("the initial value of `{name}` evaluates to {value}"),
                )
                .primary(span, "not a finite number with the values of `--set`"),
            );
        }
    }
}

/// `atol` values are positive constants; a bound one that is not is reported as lowering
/// reports a declared one.
fn set_tolerance(
    slot: &mut Option<f64>,
    value: f64,
    span: Span,
    what: &str,
    diags: &mut Diagnostics,
) {
    if value.is_finite() && value > 0.0 {
        *slot = Some(value);
    } else {
        not_a_positive_setting(diags, span, what);
    }
}

/// `invalid-setting`, worded as lowering words it.
fn not_a_positive_setting(diags: &mut Diagnostics, span: Span, what: &str) {
    diags.push(
        Diagnostic::new(
            Code::InvalidSetting,
            format!("{what} must be a positive constant"),
        )
        .primary(span, "not a positive number known before the run"),
    );
}

/// `a`, `a` and `b`, `a`, `b` and `c`.
fn quoted_list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [] => "no parameter".to_string(),
        [only] => only.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}
