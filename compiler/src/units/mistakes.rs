//! Help for unit names that are not in the catalogue.
//!
//! Plain edit distance gives poor advice for the mistakes people actually make with units:
//! `Nm` is one edit from `nm` (nanometre) but means `N*m`, and `degC` is far from everything
//! while its fix (`K`) needs an explanation. So known mistakes come first, then `m2`-style
//! missing carets, then the nearest catalogue symbol.

use super::catalog::{lookup_symbol, suggestion_candidates};
use crate::diag::suggest::did_you_mean;

/// What to tell the user about an unknown unit name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnitSuggestion {
    /// Unit text to write instead, e.g. `N*m`.
    pub replacement: String,
    /// Why, when the replacement alone would puzzle (temperature, imperial units).
    pub note: Option<&'static str>,
}

/// A suggestion for the unknown unit `name`, or `None` if nothing is close.
pub fn suggest_unit(name: &str) -> Option<UnitSuggestion> {
    if let Some((_, replacement, note)) = KNOWN_MISTAKES.iter().find(|(wrong, _, _)| *wrong == name)
    {
        return Some(UnitSuggestion {
            replacement: (*replacement).to_owned(),
            note: *note,
        });
    }
    if let Some(replacement) = missing_caret(name) {
        return Some(UnitSuggestion {
            replacement,
            note: None,
        });
    }
    did_you_mean(name, suggestion_candidates()).map(|candidate| UnitSuggestion {
        replacement: candidate.to_owned(),
        // A case slip is the likeliest typo, but in a prefix it is also the costliest: `mWh`
        // and `MWh` differ by 10⁹.
        note: candidate
            .to_lowercase()
            .eq(&name.to_lowercase())
            .then_some(CASE_NOTE),
    })
}

const CASE_NOTE: &str = "unit names are case-sensitive, and the case of a prefix changes its size by orders of \
     magnitude (`m` milli, `M` mega; `p` pico, `P` peta): check that this is the unit you mean";

const TEMPERATURE_NOTE: &str = "temperatures are absolute, in kelvin: offset units such as °C are not supported \
     (0 °C = 273.15 K)";
const PRODUCT_NOTE: &str = "a product of units is written with `*`";
const LITRE_NOTE: &str = "the litre is written `L`, never `l`, which looks like the digit 1";
const KGF_NOTE: &str = "kilogram-force is not a unit here; 1 kgf = 9.80665 N";
const IMPERIAL_NOTE: &str = "imperial units other than psi are not supported";

/// Misspellings with a known fix: `(wrong, replacement, note)`.
pub(super) const KNOWN_MISTAKES: [(&str, &str, Option<&str>); 42] = [
    ("Nm", "N*m", Some(PRODUCT_NOTE)),
    ("kNm", "kN*m", Some(PRODUCT_NOTE)),
    ("MNm", "MN*m", Some(PRODUCT_NOTE)),
    ("Ns", "N*s", Some(PRODUCT_NOTE)),
    ("kgm2", "kg*m^2", Some(PRODUCT_NOTE)),
    ("kgm^2", "kg*m^2", Some(PRODUCT_NOTE)),
    ("kmh", "km/h", None),
    ("kph", "km/h", None),
    ("kmph", "km/h", None),
    ("mps", "m/s", None),
    ("rps", "rev/s", None),
    ("RPM", "rpm", None),
    ("lpm", "L/min", Some(LITRE_NOTE)),
    ("Lpm", "L/min", None),
    ("LPM", "L/min", None),
    ("l", "L", Some(LITRE_NOTE)),
    ("ml", "mL", Some(LITRE_NOTE)),
    ("dl", "dL", Some(LITRE_NOTE)),
    ("cc", "cm^3", None),
    ("ccm", "cm^3", None),
    ("degC", "K", Some(TEMPERATURE_NOTE)),
    ("°C", "K", Some(TEMPERATURE_NOTE)),
    ("C", "K", Some(TEMPERATURE_NOTE)),
    ("celsius", "K", Some(TEMPERATURE_NOTE)),
    ("degF", "K", Some(TEMPERATURE_NOTE)),
    ("sec", "s", None),
    ("secs", "s", None),
    ("msec", "ms", None),
    ("mins", "min", None),
    ("hr", "h", None),
    ("hrs", "h", None),
    ("degree", "deg", None),
    ("degrees", "deg", None),
    ("°", "deg", None),
    ("radian", "rad", None),
    ("radians", "rad", None),
    ("kgf", "N", Some(KGF_NOTE)),
    ("tonne", "t", None),
    ("ton", "t", None),
    ("mph", "km/h", Some(IMPERIAL_NOTE)),
    ("lbf", "N", Some(IMPERIAL_NOTE)),
    ("bars", "bar", None),
];

/// `m2` → `m^2`, `cm3` → `cm^3`, `s-1` → `s^-1`: a known symbol followed by an exponent
/// without the caret.
fn missing_caret(name: &str) -> Option<String> {
    let exponent_start = name
        .char_indices()
        .find(|(_, character)| character.is_ascii_digit() || *character == '-')
        .map(|(index, _)| index)?;
    let (symbol, exponent) = name.split_at(exponent_start);
    let exponent_is_integer = exponent
        .strip_prefix('-')
        .unwrap_or(exponent)
        .chars()
        .all(|character| character.is_ascii_digit());
    let is_plausible = !symbol.is_empty()
        && exponent_is_integer
        && exponent.parse::<i32>().is_ok()
        && lookup_symbol(symbol).is_some();
    is_plausible.then(|| format!("{symbol}^{exponent}"))
}
