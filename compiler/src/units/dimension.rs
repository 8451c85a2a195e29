//! Physical dimensions: integer exponents of the seven SI base dimensions.
//!
//! The unit checker infers a [`Dimension`] for every expression and compares them; diagnostics
//! print them with [`Dimension::describe`] ("force (kg·m/s²)") so the user sees both a name and
//! the SI symbol. Exponents are small integers: models of machines never need fractional
//! dimensions, and `sqrt` of a dimension with an odd exponent is reported as an error rather
//! than modelled (see [`Dimension::sqrt`]).
//!
//! Angles are dimensionless, as in SI: `rad` and `deg` are pure numbers, so `sin(30 deg)` is
//! well-formed and `rad/s` has the dimension `1/s`. The price is that the checker cannot tell a
//! torque (N·m) from an energy (J), nor an angular velocity from a frequency; the names below say
//! "energy or torque" for that reason.

use std::fmt;
use std::ops::{Div, Mul};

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
/// 0, 0, 0]` in the order of [`BaseDimension::ALL`].
///
/// The `*` and `/` operators saturate at ±127 rather than wrap or panic; no physical quantity
/// comes near that, and where user-written exponents enter (`x^n`, `m^200`) the checker uses
/// the `checked_` methods and reports an error instead.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Dimension {
    exponents: [i8; 7],
}

impl Dimension {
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

    /// A dimension from its exponents in the order length, mass, time, current, temperature,
    /// amount, luminous intensity.
    pub const fn new(
        length: i8,
        mass: i8,
        time: i8,
        current: i8,
        temperature: i8,
        amount: i8,
        luminous_intensity: i8,
    ) -> Dimension {
        Dimension {
            exponents: [
                length,
                mass,
                time,
                current,
                temperature,
                amount,
                luminous_intensity,
            ],
        }
    }

    pub fn exponent(self, base: BaseDimension) -> i8 {
        self.exponents[base.index()]
    }

    pub fn is_dimensionless(self) -> bool {
        self == Dimension::DIMENSIONLESS
    }

    pub fn inverse(self) -> Dimension {
        self.map(|exponent| exponent.saturating_neg())
    }

    /// `self^power`, saturating; see [`Dimension::checked_powi`] for user-written powers.
    pub fn powi(self, power: i32) -> Dimension {
        let power = power.clamp(i32::from(i8::MIN), i32::from(i8::MAX)) as i8;
        self.map(|exponent| exponent.saturating_mul(power))
    }

    /// The square root, or `None` when an exponent is odd (`sqrt(m)` has no integer dimension).
    pub fn sqrt(self) -> Option<Dimension> {
        self.checked_root(2)
    }

    /// The `degree`-th root, or `None` when some exponent is not divisible by it.
    pub fn checked_root(self, degree: i8) -> Option<Dimension> {
        if degree == 0 || self.exponents.iter().any(|exponent| exponent % degree != 0) {
            return None;
        }
        Some(self.map(|exponent| exponent / degree))
    }

    pub fn checked_mul(self, rhs: Dimension) -> Option<Dimension> {
        self.zip_checked(rhs, i8::checked_add)
    }

    pub fn checked_div(self, rhs: Dimension) -> Option<Dimension> {
        self.zip_checked(rhs, i8::checked_sub)
    }

    /// `self^power`, or `None` when an exponent leaves the range of `i8`.
    pub fn checked_powi(self, power: i32) -> Option<Dimension> {
        let mut exponents = [0_i8; 7];
        for (result, exponent) in exponents.iter_mut().zip(self.exponents) {
            let product = i32::from(exponent).checked_mul(power)?;
            *result = i8::try_from(product).ok()?;
        }
        Some(Dimension { exponents })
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
    /// back.
    pub fn unit_syntax(&self) -> String {
        let mut text = String::new();
        let mut n_numerator = 0;
        for base in BaseDimension::DISPLAY_ORDER {
            let exponent = self.exponent(base);
            if exponent > 0 {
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
            if exponent < 0 {
                text.push('/');
                push_ascii_factor(&mut text, base, exponent.saturating_neg());
            }
        }
        text
    }

    /// Joins positive-exponent factors with `times`, then the negative ones after `over`,
    /// parenthesised when there are several.
    fn compose(
        &self,
        times: &str,
        over: &str,
        base_text: fn(BaseDimension) -> &'static str,
    ) -> String {
        let factor = |base: BaseDimension, exponent: i8| {
            format!("{}{}", base_text(base), superscript(exponent))
        };
        let numerator: Vec<String> = BaseDimension::DISPLAY_ORDER
            .into_iter()
            .filter(|base| self.exponent(*base) > 0)
            .map(|base| factor(base, self.exponent(base)))
            .collect();
        let denominator: Vec<String> = BaseDimension::DISPLAY_ORDER
            .into_iter()
            .filter(|base| self.exponent(*base) < 0)
            .map(|base| factor(base, self.exponent(base).saturating_neg()))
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

    fn map(self, op: impl Fn(i8) -> i8) -> Dimension {
        Dimension {
            exponents: self.exponents.map(op),
        }
    }

    fn zip_checked(self, rhs: Dimension, op: impl Fn(i8, i8) -> Option<i8>) -> Option<Dimension> {
        let mut exponents = [0_i8; 7];
        for (slot, (lhs, rhs)) in exponents
            .iter_mut()
            .zip(self.exponents.into_iter().zip(rhs.exponents))
        {
            *slot = op(lhs, rhs)?;
        }
        Some(Dimension { exponents })
    }
}

impl Mul for Dimension {
    type Output = Dimension;

    fn mul(self, rhs: Dimension) -> Dimension {
        let mut exponents = self.exponents;
        for (slot, rhs) in exponents.iter_mut().zip(rhs.exponents) {
            *slot = slot.saturating_add(rhs);
        }
        Dimension { exponents }
    }
}

impl Div for Dimension {
    type Output = Dimension;

    fn div(self, rhs: Dimension) -> Dimension {
        let mut exponents = self.exponents;
        for (slot, rhs) in exponents.iter_mut().zip(rhs.exponents) {
            *slot = slot.saturating_sub(rhs);
        }
        Dimension { exponents }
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

/// Unicode superscript digits for an exponent; the exponent 1 is left out.
fn superscript(exponent: i8) -> String {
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

fn push_ascii_factor(text: &mut String, base: BaseDimension, exponent: i8) {
    text.push_str(base.si_symbol());
    if exponent != 1 {
        text.push('^');
        text.push_str(&exponent.to_string());
    }
}
