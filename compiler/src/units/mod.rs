//! Physical units and dimensions: what `kN*m` means and how diagnostics talk about it.
//!
//! A [`Dimension`] is the vector of exponents ([`Rational`]s) over the SI base dimensions; a [`Unit`] is a scale to
//! SI plus a dimension (`value_si = value × scale`). [`resolve_unit`] turns a unit as written
//! in a `.emtm` file into a [`Unit`], reporting unknown names with a suggestion;
//! [`parse_unit_str`] and [`parse_quantity`] do the same for command-line text. The checker
//! (`lower/`) does the dimension inference itself and only uses these types.
//!
//! Two modelling choices, documented for users in `spec/units.md`:
//! - Angles are dimensionless, as in SI, so `sin(30 deg)` is fine and `rad/s` is `1/s`.
//! - There are no affine units: temperatures are in kelvin only, and `degC` is rejected with a
//!   help suggesting `K`.

mod catalog;
mod dimension;
mod mistakes;
mod parse;
mod power;
mod rational;

pub use catalog::{
    CATALOGUE, COMMON_PREFIXED, CatalogueEntry, PREFIXES, Prefix, Unit, all_symbols, lookup_symbol,
    suggestion_candidates,
};
pub use dimension::{BaseDimension, Dimension};
pub use mistakes::{UnitSuggestion, suggest_unit};
pub use parse::{parse_quantity, parse_unit_str};
pub use power::{ExponentError, MAX_EXPONENT_DENOMINATOR, exact_exponent};
pub use rational::Rational;

use crate::ast;
use crate::diag::{Code, Diagnostic};

/// The unit a written unit expression denotes: the product of its factors, each raised to its
/// exponent. An empty expression is dimensionless.
///
/// Unknown names are reported as `unknown-unit` on the name, with a "did you mean" help when
/// something is close; exponents or scales that leave the representable range (`Em^99`) are
/// reported as `invalid-unit` on the whole expression.
pub fn resolve_unit(unit: &ast::UnitExpr) -> Result<Unit, Diagnostic> {
    let mut product = Unit::DIMENSIONLESS;
    for factor in &unit.factors {
        let name = &factor.name.name;
        let Some(factor_unit) = lookup_symbol(name) else {
            return Err(unknown_unit(&factor.name));
        };
        product = factor_unit
            .checked_powi(factor.exponent)
            .and_then(|powered| product.checked_mul(powered))
            .ok_or_else(|| {
                Diagnostic::new(Code::InvalidUnit, "unit is out of range")
                    .primary(unit.span, "this unit's exponents or scale are too large")
                    .note("dimension exponents must stay within ±127")
            })?;
    }
    Ok(product)
}

/// An SI value written in `unit`, with `unit_text` as the user wrote the unit: `2.5 kN`.
/// The number is rounded to 12 significant digits so conversions print as `2.5`, not
/// `2.4999999999999996`.
pub fn format_value(value_si: f64, unit: &Unit, unit_text: &str) -> String {
    let value = round_to_significant_digits(unit.from_si(value_si));
    if unit_text.is_empty() || unit_text == "1" {
        format!("{value}")
    } else {
        format!("{value} {unit_text}")
    }
}

fn round_to_significant_digits(value: f64) -> f64 {
    if !value.is_finite() {
        return value;
    }
    // Going through the decimal text rounds correctly, which scaling by powers of ten does not.
    format!("{value:.11e}").parse().unwrap_or(value)
}

fn unknown_unit(name: &ast::Ident) -> Diagnostic {
    let diagnostic = Diagnostic::new(Code::UnknownUnit, format!("unknown unit `{}`", name.name))
        .primary(name.span, "not a known unit");
    match suggest_unit(&name.name) {
        Some(suggestion) => {
            let diagnostic = diagnostic.help(format!("did you mean `{}`?", suggestion.replacement));
            match suggestion.note {
                Some(note) => diagnostic.note(note),
                None => diagnostic,
            }
        }
        None => diagnostic.note("the units emtm knows are listed in spec/units.md"),
    }
}

#[cfg(test)]
mod tests;
