//! Numbers and counts in messages.

pub use emtm_runtime::error::{Compact, Number};

/// `1 step`, `2 steps`, `0 steps`.
pub fn count(n: u64, singular: &str, plural: &str) -> String {
    format!("{n} {}", if n == 1 { singular } else { plural })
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

    #[test]
    fn counts_use_the_singular_for_one() {
        assert_eq!(count(1, "step", "steps"), "1 step");
        assert_eq!(count(0, "step", "steps"), "0 steps");
        assert_eq!(count(2, "step", "steps"), "2 steps");
    }
}
