//! Units as CSV headers spell them (`lift_force [kN]`), for grouping signals onto axes and
//! for telling lengths apart, so that an x–y trajectory can be drawn to scale.
//!
//! A header names the unit only for outputs that declare one; a state (`lift`) or an output
//! without a unit has none here, and two such columns are never assumed to share one.

use super::names::strip_unit;

/// The unit in brackets at the end of a column name, `None` without one. `[]` and `[1]`
/// (a dimensionless quantity, as `samples.csv` spells it) are `Some("")`.
pub fn unit_of(column: &str) -> Option<&str> {
    let name = strip_unit(column);
    if name.len() == column.len() {
        return None;
    }
    let unit = column[name.len()..]
        .trim_start()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .trim();
    Some(if unit == "1" { "" } else { unit })
}

/// Metres per `unit` when it is a length unit emtm's catalogue spells this way, else `None`.
pub fn metres_per(unit: &str) -> Option<f64> {
    let metres = match unit {
        "m" => 1.0,
        "km" => 1e3,
        "dm" => 0.1,
        "cm" => 1e-2,
        "mm" => 1e-3,
        "um" | "µm" | "μm" => 1e-6,
        "nm" => 1e-9,
        "in" => 0.0254,
        "ft" => 0.3048,
        _ => return None,
    };
    Some(metres)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_the_trailing_brackets() {
        assert_eq!(unit_of("lift_force [kN]"), Some("kN"));
        assert_eq!(unit_of("payload (cycle 2) [t]"), Some("t"));
        assert_eq!(unit_of("ratio []"), Some(""));
        assert_eq!(unit_of("ratio [1]"), Some(""));
        assert_eq!(unit_of("lift"), None);
        assert_eq!(unit_of("der(lift)"), None);
    }

    #[test]
    fn lengths_are_known_in_metres() {
        assert_eq!(metres_per("m"), Some(1.0));
        assert_eq!(metres_per("mm"), Some(1e-3));
        assert_eq!(metres_per("ft"), Some(0.3048));
        assert_eq!(metres_per("kN"), None);
        assert_eq!(metres_per(""), None);
    }
}
