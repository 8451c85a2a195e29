//! Which constant exponents a quantity with a dimension may be raised to.
//!
//! The exponent of `x^e` multiplies the exponents of `x`'s dimension, so it has to be an exact
//! fraction: `0.25`, `(1/4)`, `1.5` and `0.85` are (1/4, 1/4, 3/2, 17/20), while `0.3333` is
//! the fraction 3333/10000 and not the third it probably stands for. Fractions are recognized
//! up to the denominator [`MAX_EXPONENT_DENOMINATOR`] — enough for every decimal with two
//! places and every root a physical law takes — and a decimal with a nearby simple fraction
//! (`0.333` near 1/3) is refused with that fraction as a suggestion, because a dimension of
//! `m^(333/1000)` is never what was meant.

use super::rational::Rational;

/// The largest denominator a constant exponent is recognized with: `0.01` (1/100) is, `0.001`
/// is not.
pub const MAX_EXPONENT_DENOMINATOR: i32 = 100;

/// The largest denominator offered as a suggestion for an inexact decimal: the roots and
/// powers of physical laws (1/3, 2/3, 1/7, 5/12 ...), not arbitrary fractions.
const MAX_SUGGESTED_DENOMINATOR: i32 = 12;

/// How close a decimal must be to a simple fraction for it to be suggested.
const SUGGESTION_TOLERANCE: f64 = 1e-3;

/// Why a constant cannot be the exponent of a quantity with a dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExponentError {
    /// The exponent is so large that no dimension could hold the result (`x^1e12`).
    TooLarge,
    /// No fraction with a small denominator has this value; `suggestion` is the simple fraction
    /// it is close to, if any (`0.3333` → 1/3).
    Inexact { suggestion: Option<Rational> },
}

/// The exact fraction the constant `value` was written as (`0.25` → 1/4, `1/3` → 1/3).
pub fn exact_exponent(value: f64) -> Result<Rational, ExponentError> {
    if let Some(fraction) = Rational::from_f64_exact(value, MAX_EXPONENT_DENOMINATOR) {
        return Ok(fraction);
    }
    if !value.is_finite() || value.abs() >= f64::from(i32::MAX) {
        return Err(ExponentError::TooLarge);
    }
    let suggestion = Rational::nearest(value, MAX_SUGGESTED_DENOMINATOR)
        .filter(|fraction| (fraction.to_f64() - value).abs() <= SUGGESTION_TOLERANCE);
    Err(ExponentError::Inexact { suggestion })
}
