//! Serde helpers that write f64 values as decimal strings (`"0.1"`, `"1e-300"`, `"inf"`), so
//! that a statistics file read back gives the very same bits.
//!
//! Why not JSON numbers: serde_json (without its `float_roundtrip` feature, which this workspace
//! does not enable) parses a decimal number by scaling its digits with a power of ten in f64
//! arithmetic, which is off by one ulp for a sizeable share of values (measured: 30 % of random
//! f64 bit patterns did not survive `to_string` + `from_str`). A shard result that came back one
//! ulp off would break the promise that `emtm merge` gives the bits of a single run. Rust's own
//! `Debug` formatting prints the shortest string that parses back to the same value and
//! `str::parse::<f64>` rounds correctly, so strings are exact whatever the JSON library does.
//! JSON has no NaN or infinity either; strings carry them.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serializer};

/// The shortest decimal string that parses back to exactly `value` (`"NaN"`, `"inf"` and
/// `"-inf"` for the non-finite values).
pub(crate) fn format_exact(value: f64) -> String {
    format!("{value:?}")
}

/// Parses what [`format_exact`] writes (any decimal Rust accepts), correctly rounded.
pub(crate) fn parse_exact(text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .map_err(|_| format!("expected a number written as a string, found {text:?}"))
}

/// `#[serde(with = "...::exact_f64")]` for an `f64` field.
pub(crate) fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(&format_exact(*value))
}

/// See [`serialize`].
pub(crate) fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    let text = String::deserialize(deserializer)?;
    parse_exact(&text).map_err(D::Error::custom)
}

/// `#[serde(with = "...::exact_f64::option")]` for an `Option<f64>` field (`null` for `None`).
pub(crate) mod option {
    use super::{format_exact, parse_exact};
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `None` as `null`, `Some(x)` as the exact string of `x`.
    pub(crate) fn serialize<S: Serializer>(
        value: &Option<f64>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        match value {
            Some(number) => serializer.serialize_some(&format_exact(*number)),
            None => serializer.serialize_none(),
        }
    }

    /// Reads what [`serialize`] writes.
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Option<f64>, D::Error> {
        let text = Option::<String>::deserialize(deserializer)?;
        text.map(|text| parse_exact(&text).map_err(D::Error::custom))
            .transpose()
    }
}

/// `#[serde(with = "...::exact_f64::vec")]` for a `Vec<f64>` field.
pub(crate) mod vec {
    use super::{format_exact, parse_exact};
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes the values as a sequence of exact strings.
    pub(crate) fn serialize<S: Serializer>(
        values: &[f64],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(values.iter().map(|value| format_exact(*value)))
    }

    /// Reads what [`serialize`] writes.
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Vec<f64>, D::Error> {
        let texts = Vec::<String>::deserialize(deserializer)?;
        texts
            .iter()
            .map(|text| parse_exact(text).map_err(D::Error::custom))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monte_carlo::stats::test_numbers::splitmix64;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error as ValueError, StrDeserializer};

    /// SplitMix64 (Steele, Lea, Flood 2014): deterministic test bit patterns.
    #[test]
    fn every_bit_pattern_round_trips_through_the_string() {
        let mut state = 7;
        let mut specials = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            0.1,
            1.0 / 3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for _ in 0..200_000 {
            specials.push(f64::from_bits(splitmix64(&mut state)));
        }
        for value in specials {
            let text = format_exact(value);
            let back = parse_exact(&text).expect("own output parses");
            if value.is_nan() {
                assert!(back.is_nan(), "{text}");
            } else {
                assert_eq!(back.to_bits(), value.to_bits(), "{text}");
            }
        }
    }

    #[test]
    fn deserializer_reads_strings_and_names_bad_text() {
        let deserializer: StrDeserializer<'_, ValueError> = "1e-300".into_deserializer();
        assert_eq!(deserialize(deserializer).expect("valid"), 1e-300);
        let deserializer: StrDeserializer<'_, ValueError> = "twelve".into_deserializer();
        let message = deserialize(deserializer).expect_err("invalid").to_string();
        assert!(message.contains("\"twelve\""), "{message}");
    }
}
