//! Exact fractions for the exponents of dimensions: `sqrt(dp)` is `Pa^(1/2)`, `(dp^4)^0.25`
//! is a pressure again.
//!
//! A [`Rational`] is kept normalized — the denominator positive, numerator and denominator
//! without a common factor, zero as `0/1` — so the derived `Eq` and `Hash` compare values.
//! Every operation is checked: it computes exactly in 128-bit integers and returns `None` when
//! the reduced result does not fit 32 bits, never a wrapped or rounded value.

use std::cmp::Ordering;
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rational {
    numerator: i32,
    denominator: i32,
}

impl Rational {
    pub const ZERO: Rational = Rational::integer(0);
    pub const ONE: Rational = Rational::integer(1);

    pub const fn integer(value: i32) -> Rational {
        Rational {
            numerator: value,
            denominator: 1,
        }
    }

    /// `numerator / denominator` in lowest terms, or `None` for a zero denominator or a value
    /// whose reduced form does not fit `i32`.
    pub fn new(numerator: i64, denominator: i64) -> Option<Rational> {
        Rational::reduce(i128::from(numerator), i128::from(denominator))
    }

    fn reduce(numerator: i128, denominator: i128) -> Option<Rational> {
        if denominator == 0 {
            return None;
        }
        let divisor = gcd(numerator.unsigned_abs(), denominator.unsigned_abs());
        // `divisor` divides a 128-bit magnitude, and is at least 1 since the denominator is
        // not zero; the quotients are no larger than the operands.
        let divisor = i128::try_from(divisor).ok()?;
        let sign = if denominator < 0 { -1 } else { 1 };
        let numerator = numerator.checked_div(divisor)?.checked_mul(sign)?;
        let denominator = denominator.checked_div(divisor)?.checked_mul(sign)?;
        Some(Rational {
            numerator: i32::try_from(numerator).ok()?,
            denominator: i32::try_from(denominator).ok()?,
        })
    }

    pub fn numerator(self) -> i32 {
        self.numerator
    }

    /// Always positive.
    pub fn denominator(self) -> i32 {
        self.denominator
    }

    pub fn is_integer(self) -> bool {
        self.denominator == 1
    }

    pub fn is_zero(self) -> bool {
        self.numerator == 0
    }

    pub fn is_positive(self) -> bool {
        self.numerator > 0
    }

    pub fn is_negative(self) -> bool {
        self.numerator < 0
    }

    pub fn to_f64(self) -> f64 {
        f64::from(self.numerator) / f64::from(self.denominator)
    }

    pub fn checked_neg(self) -> Option<Rational> {
        Rational::reduce(-i128::from(self.numerator), i128::from(self.denominator))
    }

    pub fn abs(self) -> Option<Rational> {
        if self.is_negative() {
            self.checked_neg()
        } else {
            Some(self)
        }
    }

    pub fn checked_add(self, rhs: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.widened(rhs);
        Rational::reduce(a * d + c * b, b * d)
    }

    pub fn checked_sub(self, rhs: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.widened(rhs);
        Rational::reduce(a * d - c * b, b * d)
    }

    pub fn checked_mul(self, rhs: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.widened(rhs);
        Rational::reduce(a * c, b * d)
    }

    /// `None` also for a division by zero.
    pub fn checked_div(self, rhs: Rational) -> Option<Rational> {
        let (a, b, c, d) = self.widened(rhs);
        Rational::reduce(a * d, b * c)
    }

    /// Both fractions' parts as 128-bit integers: products of two 32-bit values and their sums
    /// cannot overflow there.
    fn widened(self, rhs: Rational) -> (i128, i128, i128, i128) {
        (
            i128::from(self.numerator),
            i128::from(self.denominator),
            i128::from(rhs.numerator),
            i128::from(rhs.denominator),
        )
    }

    /// The fraction with the smallest denominator up to `max_denominator` whose nearest double
    /// is `value` — the fraction a constant such as `0.25`, `1/3` or `0.1` was written as —
    /// or `None` when there is none.
    ///
    /// Dividing two integers rounds correctly, so `1/3` written in a model evaluates to exactly
    /// the double `p as f64 / q as f64` tested here; a decimal such as `0.3333` is a different
    /// double and is not taken for a third.
    pub fn from_f64_exact(value: f64, max_denominator: i32) -> Option<Rational> {
        if !value.is_finite() {
            return None;
        }
        for denominator in 1..=max_denominator.max(1) {
            let numerator = (value * f64::from(denominator)).round();
            if numerator.abs() > f64::from(i32::MAX) {
                return None;
            }
            // In range and integral, so the conversion is exact.
            let numerator = numerator as i32;
            if f64::from(numerator) / f64::from(denominator) == value {
                return Rational::new(i64::from(numerator), i64::from(denominator));
            }
        }
        None
    }

    /// The fraction with a denominator up to `max_denominator` closest to `value` (the smaller
    /// denominator on a tie), for suggesting what an inexact decimal probably meant.
    pub fn nearest(value: f64, max_denominator: i32) -> Option<Rational> {
        if !value.is_finite() || value.abs() > f64::from(i32::MAX / max_denominator.max(1)) {
            return None;
        }
        let mut best: Option<(f64, Rational)> = None;
        for denominator in 1..=max_denominator.max(1) {
            let numerator = (value * f64::from(denominator)).round() as i32;
            let candidate = Rational::new(i64::from(numerator), i64::from(denominator))?;
            let error = (candidate.to_f64() - value).abs();
            if best.is_none_or(|(best_error, _)| error < best_error) {
                best = Some((error, candidate));
            }
        }
        best.map(|(_, fraction)| fraction)
    }
}

impl From<i32> for Rational {
    fn from(value: i32) -> Rational {
        Rational::integer(value)
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Rational) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    /// By value: `a/b < c/d` exactly when `a·d < c·b`, the denominators being positive.
    fn cmp(&self, other: &Rational) -> Ordering {
        let (a, b, c, d) = self.widened(*other);
        (a * d).cmp(&(c * b))
    }
}

/// `3`, `-2`, `1/2`, `-3/4`.
impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_integer() {
            write!(f, "{}", self.numerator)
        } else {
            write!(f, "{}/{}", self.numerator, self.denominator)
        }
    }
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}
