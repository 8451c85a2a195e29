//! The unit catalogue: every unit symbol emtm accepts, with its SI scale and dimension.
//!
//! A unit is a pure scale: `value_si = value × scale`. There are no affine units, so
//! temperatures are written in kelvin only (`degC` is rejected with a help pointing at `K`);
//! an offset unit would make `2 × 10 °C` ambiguous and break the rule that unit conversion is a
//! multiplication the checker can fold into constants.
//!
//! Lookup is exact first, then "SI prefix + prefixable symbol". Each prefixable symbol lists
//! the prefixes that make sense for it, which keeps the catalogue free of ambiguous parses:
//! `min` is the minute (there is no inch), `Pa` is the pascal (there is no annum), `cd` is the
//! candela (`d` is not a unit), `h` is the hour and `t` the tonne, neither prefixable, and
//! seconds take only sub-multiple prefixes (`ms`, `us`), so `Ms` is not a unit. The tests check
//! that every accepted name has exactly one reading.

use std::f64::consts::{PI, TAU};

use super::dimension::Dimension;
use super::rational::Rational;

/// A unit as a scale factor to SI and a dimension: `kN` is `{ scale: 1000, dim: FORCE }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub scale: f64,
    pub dim: Dimension,
}

/// One row of the catalogue. The scale is kept as `coefficient × 10^decimal_exponent` so a
/// prefixed power-of-ten unit gets its scale from one correctly rounded power of ten (`mg` is
/// exactly `1e-6`, not `1e-3 × 1e-3`).
#[derive(Clone, Copy, Debug)]
pub struct CatalogueEntry {
    pub symbol: &'static str,
    /// What the symbol stands for, for the documentation table and hover text.
    pub name: &'static str,
    pub coefficient: f64,
    pub decimal_exponent: i32,
    pub dim: Dimension,
    pub prefixes: &'static [Prefix],
}

impl CatalogueEntry {
    /// The unit of the bare symbol.
    pub fn unit(&self) -> Unit {
        self.unit_with_decimal_exponent(0)
    }

    /// The unit of the symbol with `prefix` in front (the caller checks the prefix is allowed).
    pub fn prefixed_unit(&self, prefix: &Prefix) -> Unit {
        self.unit_with_decimal_exponent(prefix.decimal_exponent)
    }

    fn unit_with_decimal_exponent(&self, extra_decimal_exponent: i32) -> Unit {
        Unit {
            scale: self.coefficient * power_of_ten(self.decimal_exponent + extra_decimal_exponent),
            dim: self.dim,
        }
    }
}

/// An SI prefix such as `k` (10³) or `µ` (10⁻⁶).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prefix {
    pub symbol: &'static str,
    pub name: &'static str,
    pub decimal_exponent: i32,
}

const YOCTO: Prefix = prefix("y", "yocto", -24);
const ZEPTO: Prefix = prefix("z", "zepto", -21);
const ATTO: Prefix = prefix("a", "atto", -18);
const FEMTO: Prefix = prefix("f", "femto", -15);
const PICO: Prefix = prefix("p", "pico", -12);
const NANO: Prefix = prefix("n", "nano", -9);
const MICRO_ASCII: Prefix = prefix("u", "micro", -6);
const MICRO_SIGN: Prefix = prefix("µ", "micro", -6);
const MICRO_GREEK: Prefix = prefix("μ", "micro", -6);
const MILLI: Prefix = prefix("m", "milli", -3);
const CENTI: Prefix = prefix("c", "centi", -2);
const DECI: Prefix = prefix("d", "deci", -1);
const DECA: Prefix = prefix("da", "deca", 1);
const HECTO: Prefix = prefix("h", "hecto", 2);
const KILO: Prefix = prefix("k", "kilo", 3);
const MEGA: Prefix = prefix("M", "mega", 6);
const GIGA: Prefix = prefix("G", "giga", 9);
const TERA: Prefix = prefix("T", "tera", 12);
const PETA: Prefix = prefix("P", "peta", 15);
const EXA: Prefix = prefix("E", "exa", 18);

/// Every SI prefix emtm knows. `u` is the ASCII spelling of micro; both the micro sign `µ`
/// (U+00B5) and the Greek letter `μ` (U+03BC) are accepted because they look identical.
#[rustfmt::skip]
pub const PREFIXES: [Prefix; 20] = [
    YOCTO, ZEPTO, ATTO, FEMTO, PICO, NANO, MICRO_ASCII, MICRO_SIGN, MICRO_GREEK, MILLI,
    CENTI, DECI, DECA, HECTO, KILO, MEGA, GIGA, TERA, PETA, EXA,
];

const ALL_PREFIXES: &[Prefix] = &PREFIXES;
/// Sub-multiples only, for units whose multiples have their own names (the second has minutes
/// and hours; nobody writes kK).
#[rustfmt::skip]
const SUBMULTIPLES: &[Prefix] = &[
    YOCTO, ZEPTO, ATTO, FEMTO, PICO, NANO, MICRO_ASCII, MICRO_SIGN, MICRO_GREEK, MILLI,
];
const MILLI_MICRO: &[Prefix] = &[MICRO_ASCII, MICRO_SIGN, MICRO_GREEK, MILLI];
const MILLI_ONLY: &[Prefix] = &[MILLI];
const MOLE_PREFIXES: &[Prefix] = &[MICRO_ASCII, MICRO_SIGN, MICRO_GREEK, MILLI, KILO];
#[rustfmt::skip]
const LITRE_PREFIXES: &[Prefix] = &[
    MICRO_ASCII, MICRO_SIGN, MICRO_GREEK, MILLI, CENTI, DECI, HECTO,
];
const WATT_HOUR_PREFIXES: &[Prefix] = &[KILO, MEGA, GIGA, TERA];
const NO_PREFIXES: &[Prefix] = &[];

/// The catalogue, in the order of the table in `spec/units.md`. Columns: symbol, name,
/// coefficient, decimal exponent (the unit is `coefficient × 10^exponent` SI units), dimension,
/// allowed prefixes.
#[rustfmt::skip]
pub const CATALOGUE: [CatalogueEntry; 24] = [
    // SI base units. The kilogram is the gram with the `k` prefix.
    entry("m",   "metre",                       1.0,           0,  Dimension::LENGTH,             ALL_PREFIXES),
    entry("g",   "gram",                        1.0,           -3, Dimension::MASS,               ALL_PREFIXES),
    entry("s",   "second",                      1.0,           0,  Dimension::TIME,               SUBMULTIPLES),
    entry("A",   "ampere",                      1.0,           0,  Dimension::CURRENT,            ALL_PREFIXES),
    entry("K",   "kelvin",                      1.0,           0,  Dimension::TEMPERATURE,        SUBMULTIPLES),
    entry("mol", "mole",                        1.0,           0,  Dimension::AMOUNT,             MOLE_PREFIXES),
    entry("cd",  "candela",                     1.0,           0,  Dimension::LUMINOUS_INTENSITY, MILLI_ONLY),
    // Mass and time outside SI but in daily use.
    entry("t",   "tonne",                       1.0,           3,  Dimension::MASS,               NO_PREFIXES),
    entry("min", "minute",                      60.0,          0,  Dimension::TIME,               NO_PREFIXES),
    entry("h",   "hour",                        3600.0,        0,  Dimension::TIME,               NO_PREFIXES),
    // Angles are dimensionless (SI), so these are pure numbers.
    entry("rad", "radian",                      1.0,           0,  Dimension::DIMENSIONLESS,      MILLI_MICRO),
    entry("deg", "degree",                      PI / 180.0,    0,  Dimension::DIMENSIONLESS,      NO_PREFIXES),
    entry("rev", "revolution",                  TAU,           0,  Dimension::DIMENSIONLESS,      NO_PREFIXES),
    // Rates of rotation: with dimensionless angles these are `1/s`.
    entry("Hz",  "hertz",                       1.0,           0,  Dimension::FREQUENCY,          ALL_PREFIXES),
    entry("rpm", "revolution per minute",       TAU / 60.0,    0,  Dimension::FREQUENCY,          NO_PREFIXES),
    // Volume: only `L`, never `l`, which reads like the digit one and like a length name.
    entry("L",   "litre",                       1.0,           -3, Dimension::VOLUME,             LITRE_PREFIXES),
    // Mechanics.
    entry("N",   "newton",                      1.0,           0,  Dimension::FORCE,              ALL_PREFIXES),
    entry("J",   "joule",                       1.0,           0,  Dimension::ENERGY,             ALL_PREFIXES),
    entry("Wh",  "watt-hour",                   3600.0,        0,  Dimension::ENERGY,             WATT_HOUR_PREFIXES),
    entry("W",   "watt",                        1.0,           0,  Dimension::POWER,              ALL_PREFIXES),
    // Pressure, as hydraulics quotes it.
    entry("Pa",  "pascal",                      1.0,           0,  Dimension::PRESSURE,           ALL_PREFIXES),
    entry("bar", "bar",                         1.0,           5,  Dimension::PRESSURE,           MILLI_ONLY),
    entry("atm", "standard atmosphere",         101_325.0,     0,  Dimension::PRESSURE,           NO_PREFIXES),
    entry("psi", "pound-force per square inch", PSI_IN_PASCAL, 0,  Dimension::PRESSURE,           NO_PREFIXES),
];

/// Pound-force per square inch, 0.45359237 kg × 9.80665 m/s² / (0.0254 m)², correctly rounded:
/// the one imperial unit, because hydraulic data sheets still quote it.
const PSI_IN_PASCAL: f64 = 6_894.757_293_168_362;

/// Prefixed forms common enough to offer as suggestions (`did you mean `kN`?`). The general
/// prefix rule accepts more; suggesting every prefixed form would turn typos into `Em`.
pub const COMMON_PREFIXED: [&str; 34] = [
    "km", "cm", "mm", "um", "µm", "nm", "kg", "mg", "ms", "us", "µs", "ns", "mA", "kA", "mK", "kN",
    "MN", "mN", "hPa", "kPa", "MPa", "GPa", "mbar", "mJ", "kJ", "MJ", "kWh", "MWh", "mW", "kW",
    "MW", "kHz", "mL", "mrad",
];

impl Unit {
    pub const DIMENSIONLESS: Unit = Unit {
        scale: 1.0,
        dim: Dimension::DIMENSIONLESS,
    };

    pub const fn new(scale: f64, dim: Dimension) -> Unit {
        Unit { scale, dim }
    }

    /// A value written in this unit, in SI: `to_si(2.0)` of `kN` is 2000.
    pub fn to_si(&self, value: f64) -> f64 {
        value * self.scale
    }

    /// An SI value expressed in this unit: `from_si(2000.0)` of `kN` is 2.
    pub fn from_si(&self, value_si: f64) -> f64 {
        value_si / self.scale
    }

    /// The product, or `None` if the dimension exponents or the scale overflow.
    pub fn checked_mul(self, rhs: Unit) -> Option<Unit> {
        Unit::finite(self.scale * rhs.scale, self.dim.checked_mul(rhs.dim)?)
    }

    /// The quotient, or `None` if the dimension exponents or the scale overflow.
    pub fn checked_div(self, rhs: Unit) -> Option<Unit> {
        Unit::finite(self.scale / rhs.scale, self.dim.checked_div(rhs.dim)?)
    }

    /// `self^power`, or `None` if the dimension exponents or the scale overflow.
    pub fn checked_powi(self, power: i32) -> Option<Unit> {
        Unit::finite(self.scale.powi(power), self.dim.checked_powi(power)?)
    }

    /// `self^power` for a fractional power (`Pa^(1/2)`), or `None` if the dimension exponents
    /// or the scale overflow. An integer power goes through [`Unit::checked_powi`], so `m^2`
    /// has the same scale either way.
    pub fn checked_pow(self, power: Rational) -> Option<Unit> {
        if power.is_integer() {
            return self.checked_powi(power.numerator());
        }
        // `libm`, as for the functions of compiled models: the same bits on every platform.
        Unit::finite(
            libm::pow(self.scale, power.to_f64()),
            self.dim.checked_pow(power)?,
        )
    }

    fn finite(scale: f64, dim: Dimension) -> Option<Unit> {
        (scale.is_finite() && scale != 0.0).then_some(Unit { scale, dim })
    }
}

impl std::fmt::Display for Unit {
    /// The SI equivalent: `1000 kg·m²/s²` for `kN*m`, just the number for dimensionless units.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.dim.is_dimensionless() {
            write!(f, "{}", self.scale)
        } else {
            write!(f, "{} {}", self.scale, self.dim.symbol())
        }
    }
}

/// The unit a single symbol names (`kN`, `rpm`, `µm`), or `None` if it is not in the
/// catalogue. `1` is the dimensionless unit, so `1/s` can be written.
pub fn lookup_symbol(symbol: &str) -> Option<Unit> {
    if symbol == "1" {
        return Some(Unit::DIMENSIONLESS);
    }
    if let Some(entry) = CATALOGUE.iter().find(|entry| entry.symbol == symbol) {
        return Some(entry.unit());
    }
    for prefix in &PREFIXES {
        let Some(rest) = symbol.strip_prefix(prefix.symbol) else {
            continue;
        };
        let is_allowed =
            |entry: &&CatalogueEntry| entry.symbol == rest && entry.prefixes.contains(prefix);
        if let Some(entry) = CATALOGUE.iter().find(is_allowed) {
            return Some(entry.prefixed_unit(prefix));
        }
    }
    None
}

/// Every symbol the catalogue accepts, bare and prefixed, each with its unit; used to check the
/// catalogue for ambiguity and by tools that list units.
pub fn all_symbols() -> Vec<(String, Unit)> {
    let mut symbols = Vec::new();
    for entry in &CATALOGUE {
        symbols.push((entry.symbol.to_owned(), entry.unit()));
        for prefix in entry.prefixes {
            let symbol = format!("{}{}", prefix.symbol, entry.symbol);
            symbols.push((symbol, entry.prefixed_unit(prefix)));
        }
    }
    symbols
}

/// Symbols worth suggesting for a misspelling: every bare symbol and the common prefixed
/// forms.
pub fn suggestion_candidates() -> impl Iterator<Item = &'static str> {
    CATALOGUE
        .iter()
        .map(|entry| entry.symbol)
        .chain(COMMON_PREFIXED)
}

/// `10^exponent` from a correctly rounded literal; `powi` would round at every step.
fn power_of_ten(exponent: i32) -> f64 {
    const POWERS: [f64; 61] = [
        1e-30, 1e-29, 1e-28, 1e-27, 1e-26, 1e-25, 1e-24, 1e-23, 1e-22, 1e-21, 1e-20, 1e-19, 1e-18,
        1e-17, 1e-16, 1e-15, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4,
        1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13,
        1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22, 1e23, 1e24, 1e25, 1e26, 1e27, 1e28,
        1e29, 1e30,
    ];
    let index = usize::try_from(exponent + 30).expect("invariant: prefixes stay within 1e±30");
    POWERS[index]
}

const fn prefix(symbol: &'static str, name: &'static str, decimal_exponent: i32) -> Prefix {
    Prefix {
        symbol,
        name,
        decimal_exponent,
    }
}

const fn entry(
    symbol: &'static str,
    name: &'static str,
    coefficient: f64,
    decimal_exponent: i32,
    dim: Dimension,
    prefixes: &'static [Prefix],
) -> CatalogueEntry {
    CatalogueEntry {
        symbol,
        name,
        coefficient,
        decimal_exponent,
        dim,
        prefixes,
    }
}
