//! The `sampling` block: how many work cycles make a sample, the default seed and sample
//! count, correlations between random parameters, and what each sample is reduced to
//! (`summary`) or counted into (`rainflow`).

use emtm_runtime::monte_carlo::correlation::{CorrelatedNormals, CorrelationError};

use crate::ast;
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::Lowerer;
use crate::lower::ir;
use crate::lower::items::unit_text;
use crate::lower::scope::{DeclId, ROOT_SCOPE};
use crate::symbolic::expr::{Node, Var};
use crate::units::Dimension;

/// The reducers of a `summary`, with their arguments, for messages.
const REDUCERS: &[(&str, &str)] = &[
    ("max", "max(value)"),
    ("min", "min(value)"),
    ("mean", "mean(value)"),
    ("rms", "rms(value)"),
    ("final", "final(value)"),
    ("time_above", "time_above(value, level)"),
    ("time_below", "time_below(value, level)"),
    ("duration", "duration()"),
];

const SETTINGS: &[&str] = &["cycles", "samples", "seed", "quantiles"];

/// Columns of `samples.csv` besides the factors and the summaries.
const RESERVED_COLUMNS: &[&str] = &["sample", "status", "failure"];

/// Integers a setting may hold exactly (f64 literals are exact below 2^53).
const MAX_EXACT_INTEGER: f64 = 9_007_199_254_740_992.0;

/// `max(o)` and `min(o)` of every output, for a model without summaries of its own.
fn default_summaries(outputs: &[ir::Output]) -> Vec<ir::Summary> {
    let mut summaries = Vec::new();
    for output in outputs {
        for (prefix, reducer) in [("max", ir::Reducer::Max), ("min", ir::Reducer::Min)] {
            summaries.push(ir::Summary {
                name: format!("{prefix}_{}", output.name),
                reducer,
                value: Some(output.value),
                dim: output.dim,
                unit_scale: output.unit_scale,
                unit_text: output.unit_text.clone(),
                exceed: Vec::new(),
                histogram: None,
                text: format!("{prefix}({})", output.name),
                text_span: output.span,
                span: output.span,
            });
        }
    }
    summaries
}

impl<'a> Lowerer<'a> {
    /// The sampling declarations; a model that summarizes nothing gets the extremes of each
    /// output.
    pub(super) fn sampling(&mut self, decls: &[DeclId], outputs: &[ir::Output]) -> ir::Sampling {
        // Kept on the lowerer too: `first_random` still has to see them in this block.
        let mut random = self.values.random_params.clone();
        random.sort_by_key(|r| r.param);
        let mut sampling = ir::Sampling {
            random,
            ..ir::Sampling::default()
        };
        let mut seen: Option<Span> = None;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Sampling(block) = decl.item else {
                continue;
            };
            if let Some(first) = seen {
                self.error(
                    Diagnostic::new(
                        Code::DuplicateDefinition,
                        "the sampling block is given twice",
                    )
                    .primary(block.span, "second block")
                    .secondary(first, "first block"),
                );
                continue;
            }
            seen = Some(block.span);
            if decl.scope != ROOT_SCOPE {
                self.error(
                    Diagnostic::new(
                        Code::MisplacedItem,
                        "the sampling block belongs to the model, not to a component",
                    )
                    .primary(block.span, "declared inside a component"),
                );
                continue;
            }
            let mut names: Vec<(&str, Span)> = Vec::new();
            for entry in &block.entries {
                if let ast::SamplingEntry::Summary(s) | ast::SamplingEntry::Rainflow(s) = entry {
                    if let Some((_, first)) = names.iter().find(|(n, _)| *n == s.name.name) {
                        self.error(
                            Diagnostic::new(
                                Code::DuplicateDefinition,
                                format!("`{}` is summarized twice", s.name.name),
                            )
                            .primary(s.name.span, "second definition")
                            .secondary(*first, "first definition"),
                        );
                        continue;
                    }
                    names.push((&s.name.name, s.name.span));
                    let clashes_with_factor = sampling.random.iter().any(|r| r.name == s.name.name);
                    if clashes_with_factor || RESERVED_COLUMNS.contains(&s.name.name.as_str()) {
                        self.error(
                            Diagnostic::new(
                                Code::DuplicateDefinition,
                                format!("`{}` names a column of samples.csv already", s.name.name),
                            )
                            .primary(s.name.span, "choose another name")
                            .note("samples.csv has the columns sample, status, failure and one per random parameter"),
                        );
                        continue;
                    }
                }
                match entry {
                    ast::SamplingEntry::Setting(property) => self.setting(property, &mut sampling),
                    ast::SamplingEntry::Correlation {
                        first,
                        second,
                        value,
                        span,
                    } => {
                        if let Some(c) = self.correlation(first, second, value, *span, &sampling) {
                            sampling.correlations.push(c);
                        }
                    }
                    ast::SamplingEntry::Summary(s) => {
                        if let Some(summary) = self.summary(s) {
                            sampling.summaries.push(summary);
                        }
                    }
                    ast::SamplingEntry::Rainflow(s) => {
                        if let Some(rainflow) = self.rainflow(s) {
                            sampling.rainflows.push(rainflow);
                        }
                    }
                }
            }
            self.check_correlation_matrix(&sampling, block.span);
        }
        if sampling.summaries.is_empty() && sampling.rainflows.is_empty() {
            sampling.summaries = default_summaries(outputs);
        }
        sampling
    }

    fn setting(&mut self, property: &ast::Property, sampling: &mut ir::Sampling) {
        let name = property.name.name.as_str();
        if !SETTINGS.contains(&name) {
            self.unknown_property(&property.name, name, SETTINGS, "the sampling block");
            return;
        }
        if name == "quantiles" {
            let Some((values, dim)) = self.constant_list(
                ROOT_SCOPE,
                &property.value,
                super::builtins::ConstantList::SETTING,
            ) else {
                return;
            };
            if dim != Dimension::DIMENSIONLESS {
                self.wrong_dimension(
                    property.value.span,
                    dim,
                    Dimension::DIMENSIONLESS,
                    "`quantiles`",
                );
                return;
            }
            if let Some(bad) = values.iter().find(|p| !(0.0..=1.0).contains(*p)) {
                self.error(
                    Diagnostic::new(Code::InvalidSetting, "quantiles are probabilities")
                        .primary(property.value.span, format!("{bad} is not between 0 and 1")),
                );
                return;
            }
            sampling.quantiles = Some(values);
            return;
        }
        let what = format!("`{name}`");
        let Some(e) = self.scalar_of(ROOT_SCOPE, &property.value, Dimension::DIMENSIONLESS, &what)
        else {
            return;
        };
        let smallest = if name == "seed" { 0.0 } else { 1.0 };
        let known = self
            .folded_value(e, property.value.span, ir::FoldSlot::Fixed)
            .filter(|_| !self.has_random(e));
        let value = known.filter(|v| v.fract() == 0.0 && *v >= smallest && *v < MAX_EXACT_INTEGER);
        let Some(value) = value else {
            let kind = if name == "seed" {
                "a non-negative integer"
            } else {
                "a positive integer"
            };
            let label = match known {
                Some(v) => format!("this is {v}"),
                None => "not a number known before the run".to_string(),
            };
            self.error(
                Diagnostic::new(Code::InvalidSetting, format!("{what} must be {kind}"))
                    .primary(property.value.span, label),
            );
            return;
        };
        let value = value as u64;
        match name {
            "cycles" => sampling.cycles = Some(value),
            "samples" => sampling.samples = Some(value),
            _ => sampling.seed = Some(value),
        }
    }

    fn has_random(&self, e: crate::symbolic::expr::ExprId) -> bool {
        self.first_random(e).is_some()
    }

    fn correlation(
        &mut self,
        first: &ast::Path,
        second: &ast::Path,
        value: &ast::Expr,
        span: Span,
        sampling: &ir::Sampling,
    ) -> Option<ir::Correlation> {
        let a = self.correlated(first, sampling);
        let b = self.correlated(second, sampling);
        let (a, b) = (a?, b?);
        if a == b {
            self.error(
                Diagnostic::new(
                    Code::InvalidCorrelation,
                    "a parameter is correlated with itself",
                )
                .primary(span, "name two different parameters"),
            );
            return None;
        }
        if sampling.random[a].per_cycle != sampling.random[b].per_cycle {
            self.error(
                Diagnostic::new(
                    Code::InvalidCorrelation,
                    "a per-cycle parameter is correlated with a per-sample one",
                )
                .primary(span, "both must be drawn as often")
                .note("a per-sample value is drawn once, a per-cycle one for every work cycle"),
            );
            return None;
        }
        let e = self.scalar_of(ROOT_SCOPE, value, Dimension::DIMENSIONLESS, "a correlation")?;
        let rho = self
            .folded_value(e, value.span, ir::FoldSlot::Fixed)
            .filter(|_| !self.has_random(e));
        match rho {
            Some(rho) if rho > -1.0 && rho < 1.0 => {}
            _ => {
                self.error(
                    Diagnostic::new(
                        Code::InvalidCorrelation,
                        "a correlation is a number strictly between -1 and 1",
                    )
                    .primary(value.span, "not between -1 and 1"),
                );
                return None;
            }
        }
        if let Some(previous) = sampling
            .correlations
            .iter()
            .find(|c| (c.first, c.second) == (a, b) || (c.first, c.second) == (b, a))
        {
            self.error(
                Diagnostic::new(Code::DuplicateDefinition, "this pair is correlated twice")
                    .primary(span, "second correlation")
                    .secondary(previous.span, "first correlation"),
            );
            return None;
        }
        Some(ir::Correlation {
            first: a,
            second: b,
            value: rho.unwrap_or(0.0),
            span,
        })
    }

    /// The random parameter a correlation names: normal or lognormal.
    fn correlated(&mut self, path: &ast::Path, sampling: &ir::Sampling) -> Option<usize> {
        let expr = ast::Expr {
            kind: ast::ExprKind::Path(path.clone()),
            span: path.span,
        };
        let typed = self.expr(ROOT_SCOPE, &expr)?;
        let param = typed.as_scalar().and_then(|id| match self.arena.node(id) {
            Node::Var(Var::Param(j)) => Some(j),
            _ => None,
        });
        let Some(index) = param.and_then(|j| sampling.random.iter().position(|r| r.param == j))
        else {
            self.error(
                Diagnostic::new(
                    Code::InvalidCorrelation,
                    format!("`{}` is not a random parameter", path.dotted()),
                )
                .primary(path.span, "correlations are between random parameters"),
            );
            return None;
        };
        if !sampling.random[index].distribution.is_gaussian() {
            self.error(
                Diagnostic::new(
                    Code::InvalidCorrelation,
                    format!("`{}` is neither normal nor lognormal", path.dotted()),
                )
                .primary(
                    path.span,
                    "only normal and lognormal parameters can be correlated",
                )
                .secondary(sampling.random[index].span, "its distribution"),
            );
            return None;
        }
        Some(index)
    }

    /// The correlations together must form a valid (positive definite) correlation matrix.
    fn check_correlation_matrix(&mut self, sampling: &ir::Sampling, block: Span) {
        if sampling.correlations.is_empty() {
            return;
        }
        let pairs: Vec<(usize, usize, f64)> = sampling
            .correlations
            .iter()
            .map(|c| (c.first, c.second, c.value))
            .collect();
        if let Err(problem) = CorrelatedNormals::new(sampling.random.len(), &pairs) {
            let label = match &problem {
                CorrelationError::NotPositiveDefinite { factors, .. } => {
                    let names: Vec<String> = factors
                        .iter()
                        .filter_map(|&k| sampling.random.get(k))
                        .map(|r| format!("`{}`", r.name))
                        .collect();
                    format!(
                        "the correlations among {} contradict each other",
                        names.join(", ")
                    )
                }
                other => other.to_string(),
            };
            let mut d = Diagnostic::new(
                Code::InvalidCorrelation,
                "the correlations do not form a valid correlation matrix",
            )
            .primary(block, label);
            for c in &sampling.correlations {
                d = d.secondary(c.span, "one of the correlations");
            }
            self.error(
                d.note("a correlation matrix must be positive definite: weaken some of them"),
            );
        }
    }

    fn summary(&mut self, s: &ast::Summarized) -> Option<ir::Summary> {
        let ast::ExprKind::Call { func, args } = &s.value.kind else {
            return self.not_a_reducer(&s.value);
        };
        let Some((_, usage)) = REDUCERS.iter().find(|(name, _)| *name == func.name) else {
            return self.not_a_reducer(&s.value);
        };
        let n_args = match func.name.as_str() {
            "duration" => 0,
            "time_above" | "time_below" => 2,
            _ => 1,
        };
        if args.len() != n_args {
            self.error(
                Diagnostic::new(
                    Code::WrongArgumentCount,
                    format!(
                        "`{}` takes {n_args} argument{}, {} given",
                        func.name,
                        if n_args == 1 { "" } else { "s" },
                        args.len()
                    ),
                )
                .primary(s.value.span, format!("write `{usage}`")),
            );
            return None;
        }
        let (value, value_dim) = match args.first() {
            Some(arg) => {
                let typed = self.expr(ROOT_SCOPE, arg)?;
                let Some(id) = typed.as_scalar() else {
                    self.error(
                        Diagnostic::new(Code::TypeMismatch, "a summary reduces a scalar")
                            .primary(arg.span, format!("this is {}", typed.shape_name()))
                            .help("summarize one component, e.g. `max(pos(jib.tip).z)`"),
                    );
                    return None;
                };
                (Some(id), typed.dim)
            }
            None => (None, Dimension::TIME),
        };
        let reducer = match func.name.as_str() {
            "max" => ir::Reducer::Max,
            "min" => ir::Reducer::Min,
            "mean" => ir::Reducer::Mean,
            "rms" => ir::Reducer::Rms,
            "final" => ir::Reducer::Final,
            "duration" => ir::Reducer::Duration,
            name => {
                let level = self.sampling_constant(&args[1], value_dim, "the level")?;
                if name == "time_above" {
                    ir::Reducer::TimeAbove(level)
                } else {
                    ir::Reducer::TimeBelow(level)
                }
            }
        };
        let dim = match reducer {
            ir::Reducer::TimeAbove(_) | ir::Reducer::TimeBelow(_) => Dimension::TIME,
            _ => value_dim,
        };
        let (unit_scale, unit_text) = self.summary_unit(s, dim)?;
        let mut exceed = Vec::new();
        let mut histogram = None;
        for prop in &s.props {
            match prop.name.name.as_str() {
                "exceed" => {
                    let (values, list_dim) = self.constant_list(
                        ROOT_SCOPE,
                        &prop.value,
                        super::builtins::ConstantList::SETTING,
                    )?;
                    let all_zero = values.iter().all(|&v| v == 0.0);
                    if list_dim != dim && !all_zero {
                        self.wrong_dimension(prop.value.span, list_dim, dim, "a threshold");
                        return None;
                    }
                    exceed = values;
                }
                "histogram" => histogram = Some(self.bins(&prop.value, dim)?),
                other => {
                    self.unknown_property(&prop.name, other, &["exceed", "histogram"], "a summary");
                    return None;
                }
            }
        }
        Some(ir::Summary {
            name: s.name.name.clone(),
            reducer,
            value,
            dim,
            unit_scale,
            unit_text,
            exceed,
            histogram,
            text: String::new(),
            text_span: s.value.span,
            span: s.name.span,
        })
    }

    fn not_a_reducer(&mut self, value: &ast::Expr) -> Option<ir::Summary> {
        let usages: Vec<&str> = REDUCERS.iter().map(|(_, usage)| *usage).collect();
        self.error(
            Diagnostic::new(
                Code::InvalidSummary,
                "a summary reduces each sample to one number",
            )
            .primary(value.span, "not one of the reductions")
            .note(format!("write one of: {}", usages.join(", "))),
        );
        None
    }

    /// The declared unit of a summary or rainflow entry, checked against `dim`.
    fn summary_unit(
        &mut self,
        s: &ast::Summarized,
        dim: Dimension,
    ) -> Option<(f64, Option<String>)> {
        let Some(unit) = &s.unit else {
            return Some((1.0, None));
        };
        let (scale, declared) = self.unit(unit)?;
        if declared != dim {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("`{}` does not have its declared unit", s.name.name),
                )
                .primary(
                    s.value.span,
                    format!("this has dimension {}", dim.describe()),
                )
                .secondary(unit.span, format!("declared as {}", declared.describe())),
            );
            return None;
        }
        Some((scale, Some(unit_text(unit))))
    }

    fn rainflow(&mut self, s: &ast::Summarized) -> Option<ir::Rainflow> {
        let typed = self.expr(ROOT_SCOPE, &s.value)?;
        let Some(value) = typed.as_scalar() else {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    "rainflow counting needs a scalar history",
                )
                .primary(s.value.span, format!("this is {}", typed.shape_name())),
            );
            return None;
        };
        let (unit_scale, unit_text) = self.summary_unit(s, typed.dim)?;
        let mut range = None;
        let mut mean = None;
        for prop in &s.props {
            match prop.name.name.as_str() {
                "range" => range = Some(self.bins(&prop.value, typed.dim)?),
                "mean" => mean = Some(self.bins(&prop.value, typed.dim)?),
                other => {
                    self.unknown_property(
                        &prop.name,
                        other,
                        &["range", "mean"],
                        "a rainflow count",
                    );
                    return None;
                }
            }
        }
        let Some(range) = range else {
            self.error(
                Diagnostic::new(
                    Code::MissingProperty,
                    format!("rainflow count `{}` has no `range` classes", s.name.name),
                )
                .primary(s.name.span, "add `range = bins(0, max, count);`")
                .note(
                    "the classes are fixed before the run so that results of shards merge exactly",
                ),
            );
            return None;
        };
        if range.lo != 0.0 {
            self.error(
                Diagnostic::new(Code::InvalidBins, "range classes start at zero").primary(
                    s.span,
                    "a cycle's range is never negative: write `bins(0, max, count)`",
                ),
            );
            return None;
        }
        Some(ir::Rainflow {
            name: s.name.name.clone(),
            value,
            dim: typed.dim,
            unit_scale,
            unit_text,
            range,
            mean,
            text: String::new(),
            text_span: s.value.span,
            span: s.name.span,
        })
    }

    /// `bins(lo, hi, count)`: equal-width classes.
    fn bins(&mut self, expr: &ast::Expr, dim: Dimension) -> Option<ir::Bins> {
        let ast::ExprKind::Call { func, args } = &expr.kind else {
            return self.bad_bins(expr.span);
        };
        if func.name != "bins" || args.len() != 3 {
            return self.bad_bins(expr.span);
        }
        let lo = self.sampling_constant(&args[0], dim, "the lower bound")?;
        let hi = self.sampling_constant(&args[1], dim, "the upper bound")?;
        let count = self.sampling_constant(&args[2], Dimension::DIMENSIONLESS, "the count")?;
        if hi <= lo || hi.is_nan() || lo.is_nan() {
            self.error(
                Diagnostic::new(
                    Code::InvalidBins,
                    "the upper bound must exceed the lower one",
                )
                .primary(expr.span, format!("from {lo} to {hi} (SI)")),
            );
            return None;
        }
        if count.fract() != 0.0 || !(1.0..=100_000.0).contains(&count) {
            self.error(
                Diagnostic::new(
                    Code::InvalidBins,
                    "the count of classes is an integer from 1 to 100000",
                )
                .primary(args[2].span, format!("this is {count}")),
            );
            return None;
        }
        Some(ir::Bins {
            lo,
            hi,
            count: count as u32,
        })
    }

    fn bad_bins(&mut self, span: Span) -> Option<ir::Bins> {
        self.error(
            Diagnostic::new(
                Code::InvalidBins,
                "classes are written `bins(lo, hi, count)`",
            )
            .primary(span, "not `bins(..)`"),
        );
        None
    }

    /// A number of the `sampling` block known before the run.
    fn sampling_constant(&mut self, expr: &ast::Expr, dim: Dimension, what: &str) -> Option<f64> {
        let e = self.scalar_of(ROOT_SCOPE, expr, dim, what)?;
        if self.frozen_random(e, expr.span, what) {
            return None;
        }
        match self.folded_value(e, expr.span, ir::FoldSlot::Fixed) {
            Some(v) if v.is_finite() => Some(v),
            _ => {
                self.error(
                    Diagnostic::new(
                        Code::InvalidSetting,
                        format!("{what} must be a number known before the run"),
                    )
                    .primary(expr.span, "depends on a coordinate, state or time"),
                );
                None
            }
        }
    }
}
