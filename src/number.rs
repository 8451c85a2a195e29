//! Numbers and counts in messages.

pub use emtm_runtime::error::{Compact, Number};

/// `1 step`, `2 steps`, `0 steps`.
pub fn count(n: u64, singular: &str, plural: &str) -> String {
    format!("{n} {}", if n == 1 { singular } else { plural })
}

/// The SI value `si` in a unit of `scale`: the shortest decimal that the unit converts back
/// to `si` exactly (`58` for the SI value of `58 deg`, where the quotient is
/// `58.00000000000001`), else the quotient itself.
pub fn in_unit(si: f64, scale: f64) -> f64 {
    let quotient = si / scale;
    (1..=17)
        .filter_map(|digits: usize| {
            format!("{quotient:.prec$e}", prec = digits - 1)
                .parse::<f64>()
                .ok()
        })
        .find(|&candidate| candidate * scale == si || candidate == quotient)
        .unwrap_or(quotient)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_round_trip() {
        for (x, text) in [
            (0.0, "0"),
            (5.0, "5"),
            (0.02, "0.02"),
            (1e-300, "1e-300"),
            (2.5e20, "2.5e20"),
            (-3e-7, "-3e-7"),
            (100000.0, "100000"),
        ] {
            assert_eq!(Number(x).to_string(), text);
            assert_eq!(text.parse::<f64>().ok(), Some(x));
        }
    }

    #[test]
    fn compact_numbers_switch_to_exponents_from_a_million() {
        for (x, text) in [
            (0.0, "0"),
            (10.0, "10"),
            (250000.0, "250000"),
            (1e6, "1e6"),
            (1350000.5, "1.3500005e6"),
            (1e11, "1e11"),
            (0.02, "0.02"),
            (4e-5, "4e-5"),
            (-2.5e7, "-2.5e7"),
        ] {
            assert_eq!(Compact(x).to_string(), text);
            assert_eq!(text.parse::<f64>().ok(), Some(x));
        }
    }

    /// Values written in a unit and converted to SI by one multiplication, as the compiler
    /// does, come back as written; a value with no short form keeps its quotient.
    #[test]
    fn values_in_a_unit_read_as_written() {
        let deg = std::f64::consts::PI / 180.0;
        assert_ne!(58.0 * deg / deg, 58.0, "the case this is for");
        for written in [58.0, 0.1, 12.5, 359.99, 1e-3, 7e12] {
            assert_eq!(in_unit(written * deg, deg), written);
        }
        assert_eq!(in_unit(120e-3, 1e-3), 120.0);
        assert_eq!(in_unit(0.3, 1.0), 0.3);
        let odd = 1.0 / 3.0;
        assert_eq!(in_unit(odd, 1.0), odd);
        assert!(in_unit(f64::NAN, deg).is_nan());
    }

    #[test]
    fn counts_use_the_singular_for_one() {
        assert_eq!(count(1, "step", "steps"), "1 step");
        assert_eq!(count(0, "step", "steps"), "0 steps");
        assert_eq!(count(2, "step", "steps"), "2 steps");
    }
}
