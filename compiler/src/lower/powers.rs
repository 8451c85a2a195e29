//! Powers and roots of quantities: the dimension of `x^e`, `sqrt(x)` and `cbrt(x)`.
//!
//! A dimensionless base takes any exponent. A base with a dimension needs a constant exponent
//! that is an exact fraction, because the exponent multiplies the dimension's exponents:
//! `(dp^4)^0.25` is a pressure, `sqrt(2 * dp / rho)` a velocity. An exponent written with
//! numbers, `+ - * /`, parentheses and integer powers is folded in exact fractions
//! ([`exact_fold`]: `0.1 + 0.2` is 3/10, though the doubles sum to 0.30000000000000004); any
//! other constant is read from its value ([`units::exact_exponent`]).

use crate::ast::{self, BinOp, ExprKind, UnOp};
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::Lowerer;
use crate::lower::value::Typed;
use crate::symbolic::expr::Func1;
use crate::units::{self, Dimension, ExponentError, MAX_EXPONENT_DENOMINATOR, Rational};

/// The largest integer power [`exact_fold`] raises a fraction to, as in `(1/2)^3`.
const MAX_FOLDED_POWER: i32 = 64;

impl Lowerer<'_> {
    /// `a^b`, where `b` was lowered from `exponent`.
    pub(super) fn power(
        &mut self,
        a: &Typed,
        a_span: Span,
        b: &Typed,
        exponent_expr: &ast::Expr,
    ) -> Option<Typed> {
        let b_span = exponent_expr.span;
        self.no_booleans(a, a_span, b, b_span)?;
        let (Some(base), Some(exponent)) = (a.as_scalar(), b.as_scalar()) else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "powers are defined for scalars only")
                    .primary(a_span.to(b_span), "here"),
            );
            return None;
        };
        if b.dim != Dimension::DIMENSIONLESS {
            self.error(
                Diagnostic::new(Code::UnitMismatch, "an exponent must be dimensionless")
                    .primary(b_span, format!("this has dimension {}", b.dim.describe())),
            );
            return None;
        }
        if a.dim == Dimension::DIMENSIONLESS {
            let id = self.arena.pow(base, exponent);
            return Some(Typed::scalar(id, a.dim));
        }
        let folded = exact_fold(exponent_expr);
        let Some(value) = folded
            .map(Rational::to_f64)
            .or(self.arena.as_const(exponent))
        else {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    "a quantity with a dimension needs a constant exponent",
                )
                .primary(a_span, format!("the base has dimension {}", a.dim.describe()))
                .secondary(b_span, "this exponent is not a constant")
                .note("the exponent multiplies the base's dimension, so it must be known when the model is checked; a parameter may change between runs")
                .help("make the base dimensionless first, e.g. `(p / 1 MPa)^n`"),
            );
            return None;
        };
        let power = match folded.map_or_else(|| units::exact_exponent(value), Ok) {
            Ok(power) => power,
            Err(ExponentError::TooLarge) => {
                self.out_of_range(a, a_span.to(b_span));
                return None;
            }
            Err(ExponentError::Inexact { suggestion }) => {
                self.inexact_exponent(a, a_span, value, b_span, suggestion);
                return None;
            }
        };
        let Some(dim) = a.dim.checked_pow(power) else {
            self.out_of_range(a, a_span.to(b_span));
            return None;
        };
        // The exponent's value is the fraction's nearest double, so that `x^(0.1 + 0.2)` is
        // computed with the 0.3 its dimension says.
        let exponent = self.arena.constant(power.to_f64());
        let id = self.arena.pow(base, exponent);
        Some(Typed::scalar(id, dim))
    }

    /// `sqrt(x)`: half of every exponent of `x`'s dimension.
    pub(super) fn square_root(&mut self, t: &Typed, span: Span) -> Option<Typed> {
        let x = t.as_scalar()?;
        let Some(dim) = t.dim.sqrt() else {
            self.out_of_range(t, span);
            return None;
        };
        let id = self.arena.func1(Func1::Sqrt, x);
        Some(Typed::scalar(id, dim))
    }

    /// `cbrt(x)`, the real cube root (negative for a negative `x`): a third of every exponent.
    pub(super) fn cube_root(&mut self, t: &Typed, span: Span) -> Option<Typed> {
        let x = t.as_scalar()?;
        let Some(dim) = t.dim.checked_root(3) else {
            self.out_of_range(t, span);
            return None;
        };
        let id = self.arena.func1(Func1::Cbrt, x);
        Some(Typed::scalar(id, dim))
    }

    fn out_of_range(&mut self, base: &Typed, span: Span) {
        self.error(
            Diagnostic::new(
                Code::InvalidUnit,
                "the dimension of this power is out of range",
            )
            .primary(
                span,
                format!("the base has dimension {}", base.dim.describe()),
            )
            .note(format!(
                "dimension exponents must stay within ±{}",
                Dimension::MAX_EXPONENT
            )),
        );
    }

    fn inexact_exponent(
        &mut self,
        base: &Typed,
        base_span: Span,
        value: f64,
        exponent_span: Span,
        suggestion: Option<Rational>,
    ) {
        let diagnostic = Diagnostic::new(
            Code::UnitMismatch,
            format!("the exponent {value} of a quantity with a dimension is not an exact fraction"),
        )
        .primary(
            exponent_span,
            "the result's dimension would need this exponent as a fraction",
        )
        .secondary(
            base_span,
            format!("the base has dimension {}", base.dim.describe()),
        );
        let diagnostic = match suggestion {
            Some(fraction) => diagnostic
                .note(format!(
                    "{value} is not exactly {fraction}, and a dimension's exponents are exact"
                ))
                .help(if fraction.is_integer() {
                    format!("write the integer: `^{fraction}`")
                } else {
                    format!("write the fraction: `^({fraction})`")
                }),
            None => diagnostic
                .note(format!(
                    "a constant exponent is read as a fraction with a denominator of at most {}",
                    MAX_EXPONENT_DENOMINATOR
                ))
                .help("make the base dimensionless first, e.g. `(p / 1 MPa)^0.7`"),
        };
        self.error(diagnostic);
    }
}

/// The exponent `expr` as an exact fraction, if it is written with plain numbers, `+`, `-`,
/// `*`, `/` and integer powers only, and every step is representable: `1/4`, `-(1/3)`,
/// `0.1 + 0.2`, `(1/2)^3`. A number is read as the fraction its double is nearest to
/// ([`Rational::from_f64_exact`]), so `0.1` is 1/10 and `0.3333` is no fraction at all; `None`
/// leaves the exponent to be read from its value.
pub(crate) fn exact_fold(expr: &ast::Expr) -> Option<Rational> {
    match &expr.kind {
        ExprKind::Number { value, unit: None } => {
            Rational::from_f64_exact(*value, MAX_EXPONENT_DENOMINATOR)
        }
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => exact_fold(operand)?.checked_neg(),
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (exact_fold(lhs)?, exact_fold(rhs)?);
            match op {
                BinOp::Add => a.checked_add(b),
                BinOp::Sub => a.checked_sub(b),
                BinOp::Mul => a.checked_mul(b),
                BinOp::Div => a.checked_div(b),
                BinOp::Pow => integer_power(a, b),
                _ => None,
            }
        }
        _ => None,
    }
}

/// `base^exponent` for a small integer `exponent`; `0^-1` is `None`.
fn integer_power(base: Rational, exponent: Rational) -> Option<Rational> {
    if !exponent.is_integer() || exponent.numerator().abs() > MAX_FOLDED_POWER {
        return None;
    }
    let mut result = Rational::ONE;
    for _ in 0..exponent.numerator().abs() {
        result = result.checked_mul(base)?;
    }
    if exponent.is_negative() {
        Rational::ONE.checked_div(result)
    } else {
        Some(result)
    }
}

#[cfg(test)]
mod tests;
