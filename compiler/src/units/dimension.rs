//! Physical dimensions: rational exponents of the seven SI base dimensions.
//!
//! The unit checker infers a [`Dimension`] for every expression and compares them; diagnostics
//! print them with [`Dimension::describe`] ("force (kg·m/s²)") so the user sees both a name and
//! the SI symbol. Exponents are exact fractions ([`Rational`]): an orifice law takes the square
//! root of a pressure (`Pa^(1/2)`), and a fourth power's fourth root (`(dp^4)^0.25`) is the
//! pressure again. Most dimensions have integer exponents and print as before.
//!
//! Angles are dimensionless, as in SI: `rad` and `deg` are pure numbers, so `sin(30 deg)` is
//! well-formed and `rad/s` has the dimension `1/s`. The price is that the checker cannot tell a
//! torque (N·m) from an energy (J), nor an angular velocity from a frequency; the names below say
//! "energy or torque" for that reason.

use std::fmt;
use std::ops::{Div, Mul};

use super::rational::Rational;

/// One of the seven SI base dimensions, in the order of [`Dimension`]'s exponents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseDimension {
    Length,
    Mass,
    Time,
    Current,
    Temperature,
    Amount,
    LuminousIntensity,
}

impl BaseDimension {
    pub const ALL: [BaseDimension; 7] = [
        BaseDimension::Length,
        BaseDimension::Mass,
        BaseDimension::Time,
        BaseDimension::Current,
        BaseDimension::Temperature,
        BaseDimension::Amount,
        BaseDimension::LuminousIntensity,
    ];

    /// The word used in descriptions: "length", "luminous intensity".
    pub fn name(self) -> &'static str {
        match self {
            BaseDimension::Length => "length",
            BaseDimension::Mass => "mass",
            BaseDimension::Time => "time",
            BaseDimension::Current => "current",
            BaseDimension::Temperature => "temperature",
            BaseDimension::Amount => "amount",
            BaseDimension::LuminousIntensity => "luminous intensity",
        }
    }

    /// The SI base unit symbol: "m", "kg", "cd".
    pub fn si_symbol(self) -> &'static str {
        match self {
            BaseDimension::Length => "m",
            BaseDimension::Mass => "kg",
            BaseDimension::Time => "s",
            BaseDimension::Current => "A",
            BaseDimension::Temperature => "K",
            BaseDimension::Amount => "mol",
            BaseDimension::LuminousIntensity => "cd",
        }
    }

    /// The order factors are printed in, mass first as in `kg·m/s²`.
    const DISPLAY_ORDER: [BaseDimension; 7] = [
        BaseDimension::Mass,
        BaseDimension::Length,
        BaseDimension::Time,
        BaseDimension::Current,
        BaseDimension::Temperature,
        BaseDimension::Amount,
        BaseDimension::LuminousIntensity,
    ];

    fn index(self) -> usize {
        self as usize
    }
}

/// Exponents of the SI base dimensions: force is `mass · length / time²`, i.e. `[1, 1, -2, 0,
/// 0, 0, 0]` in the order of [`BaseDimension::ALL`]; the square root of a pressure has the
/// exponents `[-1/2, 1/2, -1, 0, 0, 0, 0]`.
///
/// Every exponent stays within ±[`Dimension::MAX_EXPONENT`]. The `*` and `/` operators
/// saturate there rather than wrap or panic; no physical quantity comes near that, and where
/// user-written exponents enter (`x^n`, `m^200`, products in expressions) the checker uses the
/// `checked_` methods and reports an error instead.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Dimension {
    exponents: [Rational; 7],
}

impl Dimension {
    /// The largest magnitude of an exponent, as in `m^127`.
    pub const MAX_EXPONENT: i32 = 127;

    pub const DIMENSIONLESS: Dimension = Dimension::new(0, 0, 0, 0, 0, 0, 0);
    pub const LENGTH: Dimension = Dimension::new(1, 0, 0, 0, 0, 0, 0);
    pub const MASS: Dimension = Dimension::new(0, 1, 0, 0, 0, 0, 0);
    pub const TIME: Dimension = Dimension::new(0, 0, 1, 0, 0, 0, 0);
    pub const CURRENT: Dimension = Dimension::new(0, 0, 0, 1, 0, 0, 0);
    pub const TEMPERATURE: Dimension = Dimension::new(0, 0, 0, 0, 1, 0, 0);
    pub const AMOUNT: Dimension = Dimension::new(0, 0, 0, 0, 0, 1, 0);
    pub const LUMINOUS_INTENSITY: Dimension = Dimension::new(0, 0, 0, 0, 0, 0, 1);

    pub const AREA: Dimension = Dimension::new(2, 0, 0, 0, 0, 0, 0);
    pub const VOLUME: Dimension = Dimension::new(3, 0, 0, 0, 0, 0, 0);
    /// Also angular velocity, since angles are dimensionless (`rad/s` is `1/s`).
    pub const FREQUENCY: Dimension = Dimension::new(0, 0, -1, 0, 0, 0, 0);
    pub const ANGULAR_VELOCITY: Dimension = Dimension::FREQUENCY;
    pub const ANGULAR_ACCELERATION: Dimension = Dimension::new(0, 0, -2, 0, 0, 0, 0);
    pub const VELOCITY: Dimension = Dimension::new(1, 0, -1, 0, 0, 0, 0);
    pub const ACCELERATION: Dimension = Dimension::new(1, 0, -2, 0, 0, 0, 0);
    pub const FORCE: Dimension = Dimension::new(1, 1, -2, 0, 0, 0, 0);
    /// Torque and energy share a dimension because angles are dimensionless.
    pub const ENERGY: Dimension = Dimension::new(2, 1, -2, 0, 0, 0, 0);
    pub const TORQUE: Dimension = Dimension::ENERGY;
    pub const POWER: Dimension = Dimension::new(2, 1, -3, 0, 0, 0, 0);
    pub const PRESSURE: Dimension = Dimension::new(-1, 1, -2, 0, 0, 0, 0);
    pub const DENSITY: Dimension = Dimension::new(-3, 1, 0, 0, 0, 0, 0);
    pub const INERTIA: Dimension = Dimension::new(2, 1, 0, 0, 0, 0, 0);
    pub const MOMENTUM: Dimension = Dimension::new(1, 1, -1, 0, 0, 0, 0);
    pub const ANGULAR_MOMENTUM: Dimension = Dimension::new(2, 1, -1, 0, 0, 0, 0);
    /// Volume flow rate, `m³/s` (pump and valve flows in hydraulics).
    pub const FLOW: Dimension = Dimension::new(3, 0, -1, 0, 0, 0, 0);
    /// Translational spring stiffness, force per length (N/m).
    pub const STIFFNESS: Dimension = Dimension::new(0, 1, -2, 0, 0, 0, 0);
    /// Translational viscous damping, force·time per length (N·s/m); the same as mass flow.
    pub const DAMPING: Dimension = Dimension::new(0, 1, -1, 0, 0, 0, 0);
    pub const MASS_FLOW: Dimension = Dimension::DAMPING;
    pub const CHARGE: Dimension = Dimension::new(0, 0, 1, 1, 0, 0, 0);
    pub const VOLTAGE: Dimension = Dimension::new(2, 1, -3, -1, 0, 0, 0);

    /// A dimension from its integer exponents in the order length, mass, time, current,
    /// temperature, amount, luminous intensity.
    pub const fn new(
        length: i8,
        mass: i8,
        time: i8,
        current: i8,
        temperature: i8,
        amount: i8,
        luminous_intensity: i8,
    ) -> Dimension {
        // `as` widens here: `i32::from` is not a `const fn`.
        Dimension {
            exponents: [
                Rational::integer(length as i32),
                Rational::integer(mass as i32),
                Rational::integer(time as i32),
                Rational::integer(current as i32),
                Rational::integer(temperature as i32),
                Rational::integer(amount as i32),
                Rational::integer(luminous_intensity as i32),
            ],
        }
    }

    /// A dimension from exponents in the order of [`BaseDimension::ALL`], or `None` when one
    /// is beyond ±[`Dimension::MAX_EXPONENT`].
    pub fn from_exponents(exponents: [Rational; 7]) -> Option<Dimension> {
        exponents
            .iter()
            .all(|exponent| in_range(*exponent))
            .then_some(Dimension { exponents })
    }

    pub fn exponent(self, base: BaseDimension) -> Rational {
        self.exponents[base.index()]
    }

    pub fn is_dimensionless(self) -> bool {
        self == Dimension::DIMENSIONLESS
    }

    /// Whether every exponent is an integer, as for every unit of the catalogue.
    pub fn is_integral(self) -> bool {
        self.exponents.iter().all(|exponent| exponent.is_integer())
    }

    pub fn inverse(self) -> Dimension {
        self.saturating(|exponent| exponent.checked_neg(), |value| -value)
    }

    /// `self^power`, saturating; see [`Dimension::checked_powi`] for user-written powers.
    pub fn powi(self, power: i32) -> Dimension {
        let power = Rational::integer(power);
        self.saturating(
            |exponent| exponent.checked_mul(power),
            |value| value * power.to_f64(),
        )
    }

    /// The square root: half of every exponent (`sqrt` of a pressure is `kg^(1/2)/(m^(1/2)·s)`).
    /// `None` only where a halved exponent has no 32-bit fraction.
    pub fn sqrt(self) -> Option<Dimension> {
        self.checked_root(2)
    }

    /// The `degree`-th root, or `None` for the degree 0 or an exponent with no 32-bit fraction.
    pub fn checked_root(self, degree: i32) -> Option<Dimension> {
        self.checked_pow(Rational::ONE.checked_div(Rational::integer(degree))?)
    }

    pub fn checked_mul(self, rhs: Dimension) -> Option<Dimension> {
        self.zip_checked(rhs, Rational::checked_add)
    }

    pub fn checked_div(self, rhs: Dimension) -> Option<Dimension> {
        self.zip_checked(rhs, Rational::checked_sub)
    }

    /// `self^power`, or `None` when an exponent leaves ±[`Dimension::MAX_EXPONENT`].
    pub fn checked_powi(self, power: i32) -> Option<Dimension> {
        self.checked_pow(Rational::integer(power))
    }

    /// `self^power` for a fractional power (`area^(1/2)` is a length), or `None` when an
    /// exponent leaves ±[`Dimension::MAX_EXPONENT`] or has no 32-bit fraction.
    pub fn checked_pow(self, power: Rational) -> Option<Dimension> {
        let mut exponents = [Rational::ZERO; 7];
        for (result, exponent) in exponents.iter_mut().zip(self.exponents) {
            *result = exponent.checked_mul(power)?;
        }
        Dimension::from_exponents(exponents)
    }

    /// The words and SI symbol, as diagnostics print it: `force (kg·m/s²)`,
    /// `mass · length² / time³ (kg·m²/s³)`, `dimensionless`.
    pub fn describe(&self) -> String {
        if self.is_dimensionless() {
            return "dimensionless".to_owned();
        }
        format!("{} ({})", self.name(), self.symbol())
    }

    /// A recognizable name for common dimensions ("force", "stiffness (force / length)"), or
    /// else the product of base dimension names (`mass · length² / time³`).
    pub fn name(&self) -> String {
        match named_dimension(*self) {
            Some(name) => name.to_owned(),
            None => self.compose(" · ", " / ", BaseDimension::name),
        }
    }

    /// The SI symbol, numerator before denominator: `kg·m/s²`, `1/s`, `kg/(m·s²)`; `1` when
    /// dimensionless.
    pub fn symbol(&self) -> String {
        self.compose("·", "/", BaseDimension::si_symbol)
    }

    /// The symbol in the unit syntax of `.emtm` files and the command line, `kg*m/s^2`, so a
    /// help line can offer something the user can paste; [`super::parse_unit_str`] reads it
    /// back, fractional powers (`Pa^(1/2)`) included.
    pub fn unit_syntax(&self) -> String {
        let mut text = String::new();
        let mut n_numerator = 0;
        for base in BaseDimension::DISPLAY_ORDER {
            let exponent = self.exponent(base);
            if exponent.is_positive() {
                if n_numerator > 0 {
                    text.push('*');
                }
                push_ascii_factor(&mut text, base, exponent);
                n_numerator += 1;
            }
        }
        if n_numerator == 0 {
            text.push('1');
        }
        for base in BaseDimension::DISPLAY_ORDER {
            let exponent = self.exponent(base);
            if exponent.is_negative() {
                text.push('/');
                push_ascii_factor(&mut text, base, magnitude(exponent));
            }
        }
        text
    }

    /// Joins positive-exponent factors with `times`, then the negative ones after `over`,
    /// parenthesised when there are several. Integer powers are superscripts (`m²`),
    /// fractional ones are written out (`m^(1/2)`).
    fn compose(
        &self,
        times: &str,
        over: &str,
        base_text: fn(BaseDimension) -> &'static str,
    ) -> String {
        let factor = |base: BaseDimension, exponent: Rational| {
            if exponent.is_integer() {
                format!("{}{}", base_text(base), superscript(exponent.numerator()))
            } else {
                format!("{}^({exponent})", base_text(base))
            }
        };
        let numerator: Vec<String> = BaseDimension::DISPLAY_ORDER
            .into_iter()
            .filter(|base| self.exponent(*base).is_positive())
            .map(|base| factor(base, self.exponent(base)))
            .collect();
        let denominator: Vec<String> = BaseDimension::DISPLAY_ORDER
            .into_iter()
            .filter(|base| self.exponent(*base).is_negative())
            .map(|base| factor(base, magnitude(self.exponent(base))))
            .collect();
        let mut text = if numerator.is_empty() {
            "1".to_owned()
        } else {
            numerator.join(times)
        };
        match denominator.len() {
            0 => {}
            1 => {
                text.push_str(over);
                text.push_str(&denominator[0]);
            }
            _ => {
                text.push_str(over);
                text.push('(');
                text.push_str(&denominator.join(times));
                text.push(')');
            }
        }
        text
    }

    /// Each exponent through `exact`; one that fails or leaves the range becomes
    /// ±[`Dimension::MAX_EXPONENT`], on the side `approximate` (the same operation in floating
    /// point) says it went.
    fn saturating(
        self,
        exact: impl Fn(Rational) -> Option<Rational>,
        approximate: impl Fn(f64) -> f64,
    ) -> Dimension {
        Dimension {
            exponents: self.exponents.map(|exponent| {
                exact(exponent)
                    .filter(|result| in_range(*result))
                    .unwrap_or_else(|| saturated(approximate(exponent.to_f64())))
            }),
        }
    }

    fn zip_checked(
        self,
        rhs: Dimension,
        op: impl Fn(Rational, Rational) -> Option<Rational>,
    ) -> Option<Dimension> {
        let mut exponents = [Rational::ZERO; 7];
        for (slot, (lhs, rhs)) in exponents
            .iter_mut()
            .zip(self.exponents.into_iter().zip(rhs.exponents))
        {
            *slot = op(lhs, rhs)?;
        }
        Dimension::from_exponents(exponents)
    }

    fn zip_saturating(
        self,
        rhs: Dimension,
        exact: impl Fn(Rational, Rational) -> Option<Rational>,
        approximate: impl Fn(f64, f64) -> f64,
    ) -> Dimension {
        let mut exponents = self.exponents;
        for (slot, rhs) in exponents.iter_mut().zip(rhs.exponents) {
            *slot = exact(*slot, rhs)
                .filter(|result| in_range(*result))
                .unwrap_or_else(|| saturated(approximate(slot.to_f64(), rhs.to_f64())));
        }
        Dimension { exponents }
    }
}

impl Mul for Dimension {
    type Output = Dimension;

    fn mul(self, rhs: Dimension) -> Dimension {
        self.zip_saturating(rhs, Rational::checked_add, |a, b| a + b)
    }
}

impl Div for Dimension {
    type Output = Dimension;

    fn div(self, rhs: Dimension) -> Dimension {
        self.zip_saturating(rhs, Rational::checked_sub, |a, b| a - b)
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}

/// Names for the dimensions that come up in machine models. Where two quantities share a
/// dimension the name says both, because the checker cannot know which one the user meant.
pub(super) const NAMED_DIMENSIONS: [(Dimension, &str); 29] = [
    (Dimension::DIMENSIONLESS, "dimensionless"),
    (Dimension::LENGTH, "length"),
    (Dimension::MASS, "mass"),
    (Dimension::TIME, "time"),
    (Dimension::CURRENT, "current"),
    (Dimension::TEMPERATURE, "temperature"),
    (Dimension::AMOUNT, "amount of substance"),
    (Dimension::LUMINOUS_INTENSITY, "luminous intensity"),
    (Dimension::AREA, "area"),
    (Dimension::VOLUME, "volume"),
    (Dimension::FREQUENCY, "frequency or angular velocity"),
    (Dimension::ANGULAR_ACCELERATION, "angular acceleration"),
    (Dimension::VELOCITY, "velocity"),
    (Dimension::ACCELERATION, "acceleration"),
    (Dimension::FORCE, "force"),
    (Dimension::ENERGY, "energy or torque"),
    (Dimension::POWER, "power"),
    (Dimension::PRESSURE, "pressure"),
    (Dimension::DENSITY, "density"),
    (Dimension::INERTIA, "moment of inertia"),
    (Dimension::MOMENTUM, "momentum or impulse"),
    (Dimension::ANGULAR_MOMENTUM, "angular momentum"),
    (Dimension::FLOW, "volume flow"),
    (Dimension::STIFFNESS, "stiffness (force / length)"),
    (
        Dimension::DAMPING,
        "damping (force·time / length) or mass flow",
    ),
    (Dimension::CHARGE, "electric charge"),
    (Dimension::VOLTAGE, "voltage"),
    // Hydraulic stiffness of an oil volume: pressure per volume (Pa/m³).
    (Dimension::new(-4, 1, -2, 0, 0, 0, 0), "pressure / volume"),
    // Hydraulic resistance of an orifice or line: pressure per flow (Pa·s/m³).
    (
        Dimension::new(-4, 1, -1, 0, 0, 0, 0),
        "hydraulic resistance (pressure / volume flow)",
    ),
];

fn named_dimension(dimension: Dimension) -> Option<&'static str> {
    NAMED_DIMENSIONS
        .iter()
        .find(|(named, _)| *named == dimension)
        .map(|(_, name)| *name)
}

/// Unicode superscript digits for an integer exponent; the exponent 1 is left out.
fn superscript(exponent: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    if exponent == 1 {
        return String::new();
    }
    let mut text = String::new();
    if exponent < 0 {
        text.push('⁻');
    }
    for digit in exponent.unsigned_abs().to_string().bytes() {
        text.push(DIGITS[usize::from(digit - b'0')]);
    }
    text
}

/// `m`, `m^2`, `m^(1/2)`: the factor as the unit syntax writes it.
fn push_ascii_factor(text: &mut String, base: BaseDimension, exponent: Rational) {
    text.push_str(base.si_symbol());
    if exponent.is_integer() {
        if exponent != Rational::ONE {
            text.push('^');
            text.push_str(&exponent.to_string());
        }
    } else {
        text.push_str(&format!("^({exponent})"));
    }
}

fn in_range(exponent: Rational) -> bool {
    exponent
        .abs()
        .is_some_and(|magnitude| magnitude <= Rational::integer(Dimension::MAX_EXPONENT))
}

/// The exponent nearest `value` at or inside the range, as an integer.
fn saturated(value: f64) -> Rational {
    let limit = f64::from(Dimension::MAX_EXPONENT);
    // Clamped to ±127 first, so the conversion is exact.
    Rational::integer(value.clamp(-limit, limit).round() as i32)
}

/// The magnitude of an exponent that is in range (so its negation fits).
fn magnitude(exponent: Rational) -> Rational {
    exponent.abs().unwrap_or(exponent)
}
