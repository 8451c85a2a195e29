//! Random parameters: `param m: kg = 300 kg ~ normal(300 kg, 30 kg) per cycle;`.
//!
//! A distribution is written as a call; its arguments are checked for units against the
//! parameter and evaluated before the run (they may use numbers and other, non-random
//! parameters), and the law itself is validated (a negative standard deviation, `lo > hi`),
//! each problem a diagnostic at the argument. The runtime gets the law in SI.

use emtm_runtime::monte_carlo::distribution::Distribution;

use crate::ast::{self, ExprKind};
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::Lowerer;
use crate::lower::builtins::ConstantList;
use crate::lower::ir;
use crate::lower::scope::ScopeId;
use crate::symbolic::expr::{ExprId, Node, Var};
use crate::units::Dimension;

/// The laws a random parameter may follow, with their arguments, for messages.
const LAWS: &[(&str, &str)] = &[
    ("normal", "normal(mean, sd)"),
    ("lognormal", "lognormal(median, sigma)"),
    ("uniform", "uniform(lo, hi)"),
    ("triangular", "triangular(lo, mode, hi)"),
    ("weibull", "weibull(scale, shape)"),
    ("discrete", "discrete([values], [weights])"),
    ("empirical", "empirical([observations])"),
    ("truncated", "truncated(law, lo, hi)"),
];

/// One argument of a law: a quantity of the parameter's dimension, or a plain number.
#[derive(Clone, Copy, PartialEq)]
enum Arg {
    Quantity,
    Number,
}

impl<'a> Lowerer<'a> {
    /// The law of `expr` in SI and the dimension of the values it draws (`None` after a
    /// diagnostic). `dim` is the parameter's dimension when it is known already.
    pub(super) fn distribution(
        &mut self,
        scope: ScopeId,
        expr: &ast::Expr,
        dim: Option<Dimension>,
    ) -> Option<(Distribution, Dimension)> {
        let ExprKind::Call { func, args } = &expr.kind else {
            self.error(
                Diagnostic::new(
                    Code::UnknownDistribution,
                    "a distribution is written as a call",
                )
                .primary(expr.span, "not a distribution")
                .note(law_list()),
            );
            return None;
        };
        let signature: &[Arg] = match func.name.as_str() {
            "normal" | "uniform" => &[Arg::Quantity, Arg::Quantity],
            "lognormal" | "weibull" => &[Arg::Quantity, Arg::Number],
            "triangular" => &[Arg::Quantity, Arg::Quantity, Arg::Quantity],
            "discrete" => &[Arg::Quantity, Arg::Number],
            "empirical" => &[Arg::Quantity],
            "truncated" => &[Arg::Quantity, Arg::Quantity, Arg::Quantity],
            other => {
                let mut d = Diagnostic::new(
                    Code::UnknownDistribution,
                    format!("there is no distribution `{other}`"),
                )
                .primary(func.span, "unknown distribution")
                .note(law_list());
                if let Some(s) =
                    crate::diag::suggest::did_you_mean(other, LAWS.iter().map(|(name, _)| *name))
                {
                    d = d.help(format!("did you mean `{s}`?"));
                }
                self.error(d);
                return None;
            }
        };
        let usage = LAWS
            .iter()
            .find(|(name, _)| *name == func.name)
            .map_or("", |(_, usage)| usage);
        if args.len() != signature.len() {
            self.error(
                Diagnostic::new(
                    Code::WrongArgumentCount,
                    format!(
                        "`{}` takes {} arguments, {} given",
                        func.name,
                        signature.len(),
                        args.len()
                    ),
                )
                .primary(expr.span, format!("write `{usage}`")),
            );
            return None;
        }
        // The first argument of every law but `truncated` fixes the dimension of the values.
        let (law, dim) = match func.name.as_str() {
            "truncated" => {
                let (base, dim) = self.distribution(scope, &args[0], dim)?;
                let lo = self.law_constant(scope, &args[1], dim)?;
                let hi = self.law_constant(scope, &args[2], dim)?;
                (
                    Distribution::Truncated {
                        base: Box::new(base),
                        lo,
                        hi,
                    },
                    dim,
                )
            }
            "discrete" => {
                let (values, dim) = self.law_list(scope, &args[0], dim)?;
                let (weights, _) =
                    self.law_list(scope, &args[1], Some(Dimension::DIMENSIONLESS))?;
                if weights.len() != values.len() {
                    self.error(
                        Diagnostic::new(
                            Code::InvalidDistribution,
                            format!("{} values but {} weights", values.len(), weights.len()),
                        )
                        .primary(args[1].span, "give one weight per value"),
                    );
                    return None;
                }
                (Distribution::Discrete { values, weights }, dim)
            }
            "empirical" => {
                let (values, dim) = self.law_list(scope, &args[0], dim)?;
                (Distribution::Empirical { values }, dim)
            }
            name => {
                let first = self.law_value(scope, &args[0], dim)?;
                let dim = first.1;
                let mut values = vec![first.0];
                for (arg, kind) in args.iter().zip(signature).skip(1) {
                    let expected = match kind {
                        Arg::Quantity => dim,
                        Arg::Number => Dimension::DIMENSIONLESS,
                    };
                    values.push(self.law_constant(scope, arg, expected)?);
                }
                let law = match name {
                    "normal" => Distribution::Normal {
                        mean: values[0],
                        sd: values[1],
                    },
                    "uniform" => Distribution::Uniform {
                        lo: values[0],
                        hi: values[1],
                    },
                    "lognormal" => Distribution::LogNormal {
                        median: values[0],
                        sigma: values[1],
                    },
                    "weibull" => Distribution::Weibull {
                        scale: values[0],
                        shape: values[1],
                    },
                    _ => Distribution::Triangular {
                        lo: values[0],
                        mode: values[1],
                        hi: values[2],
                    },
                };
                (law, dim)
            }
        };
        // Lists are sorted once here, not at every draw.
        let law = law.sorted();
        if let Err(problem) = law.validate() {
            self.error(
                Diagnostic::new(
                    Code::InvalidDistribution,
                    format!("invalid `{}` distribution", func.name),
                )
                .primary(expr.span, problem.to_string())
                .note(format!("values are in SI units here: write `{usage}`")),
            );
            return None;
        }
        Some((law, dim))
    }

    /// An argument that fixes the law's dimension (or must have `dim` when it is known).
    fn law_value(
        &mut self,
        scope: ScopeId,
        arg: &ast::Expr,
        dim: Option<Dimension>,
    ) -> Option<(f64, Dimension)> {
        let typed = self.expr(scope, arg)?;
        let Some(id) = typed.as_scalar() else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "a distribution's arguments are scalars")
                    .primary(arg.span, format!("this is {}", typed.shape_name())),
            );
            return None;
        };
        if let Some(dim) = dim
            && dim != typed.dim
        {
            self.wrong_dimension(arg.span, typed.dim, dim, "this argument");
            return None;
        }
        Some((self.law_number(id, arg.span)?, typed.dim))
    }

    fn law_constant(&mut self, scope: ScopeId, arg: &ast::Expr, dim: Dimension) -> Option<f64> {
        self.law_value(scope, arg, Some(dim)).map(|(v, _)| v)
    }

    /// A list argument (`[100, 200] kg` or `[100 kg, 200 kg]`) of constants.
    fn law_list(
        &mut self,
        scope: ScopeId,
        arg: &ast::Expr,
        dim: Option<Dimension>,
    ) -> Option<(Vec<f64>, Dimension)> {
        let (values, found) = self.constant_list(scope, arg, ConstantList::DISTRIBUTION)?;
        let found = if values.iter().all(|&v| v == 0.0) {
            dim.unwrap_or(found)
        } else {
            found
        };
        if let Some(dim) = dim
            && dim != found
        {
            self.wrong_dimension(arg.span, found, dim, "this list");
            return None;
        }
        Some((values, found))
    }

    /// The value of a law's argument: a number or parameter expression known before the run
    /// that no random parameter feeds (it is evaluated once, at its nominal value).
    fn law_number(&mut self, id: ExprId, span: Span) -> Option<f64> {
        if let Some(random) = self.first_random(id) {
            self.error(
                Diagnostic::new(
                    Code::RandomNotAllowed,
                    format!("a distribution's argument depends on {random}"),
                )
                .primary(span, "evaluated once, before sampling")
                .help("correlate the two parameters with `correlation` in the `sampling` block"),
            );
            return None;
        }
        let Some(value) = self.folded_value(id, span, ir::FoldSlot::Fixed) else {
            self.error(
                Diagnostic::new(
                    Code::ParamNotConstant,
                    "a distribution's arguments must be known before the run",
                )
                .primary(span, "depends on a coordinate, state or time"),
            );
            return None;
        };
        if !value.is_finite() {
            self.error(
                Diagnostic::new(
                    Code::NonFiniteValue,
                    format!("this argument evaluates to {value}"),
                )
                .primary(span, "not a finite number"),
            );
            return None;
        }
        Some(value)
    }

    /// The first random parameter `expr` depends on, described in words.
    pub(super) fn first_random(&self, expr: ExprId) -> Option<String> {
        self.arena.reachable(&[expr]).into_iter().find_map(|node| {
            let Node::Var(Var::Param(j)) = self.arena.node(node) else {
                return None;
            };
            self.values
                .random_params
                .iter()
                .find(|r| r.param == j)
                .map(|r| format!("random parameter `{}`", r.name))
        })
    }

    /// Report a compile-time value that a random parameter feeds: it would be frozen at the
    /// parameter's nominal value. Returns whether it was reported.
    pub(super) fn frozen_random(&mut self, expr: ExprId, span: Span, what: &str) -> bool {
        let Some(random) = self.first_random(expr) else {
            return false;
        };
        self.error(
            Diagnostic::new(
                Code::RandomNotAllowed,
                format!("{what} depends on {random}"),
            )
            .primary(span, "evaluated once, before the run")
            .note("only values used during the run may be random: a random parameter would be frozen here at its nominal value"),
        );
        true
    }
}

fn law_list() -> String {
    let usages: Vec<&str> = LAWS.iter().map(|(_, usage)| *usage).collect();
    format!("distributions: {}", usages.join(", "))
}
