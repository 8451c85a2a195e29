//! Numbers and labels as they appear on plots: short enough for a legend, exact enough to
//! recognise the value from the summary.

/// `x` with 4 significant digits and no trailing zeros (`12.3`, `0.0625`, `1.5e6`); exponent
/// form outside [1e-3, 1e5), where plain digits get long.
pub fn format_number(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs();
    if !(1e-3..1e5).contains(&magnitude) {
        let text = format!("{x:.3e}");
        return match text.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
            None => text,
        };
    }
    let digits_before_point = magnitude.log10().floor() as i32 + 1;
    let decimals = (4 - digits_before_point).max(0) as usize;
    trim_zeros(&format!("{x:.decimals$}")).to_string()
}

fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// `name [unit]`, or `name` alone for a dimensionless quantity.
pub fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    }
}

/// `value unit`, or the value alone without a unit.
pub fn with_unit(value: f64, unit: &str) -> String {
    if unit.is_empty() {
        format_number(value)
    } else {
        format!("{} {unit}", format_number(value))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(format_number(12.3), "12.3");
        assert_eq!(format_number(12.345_678), "12.35");
        assert_eq!(format_number(0.065), "0.065");
        assert_eq!(format_number(0.001_234_56), "0.001235");
        assert_eq!(format_number(-20.0), "-20");
        assert_eq!(format_number(1234.6), "1235");
        assert_eq!(format_number(99_999.0), "99999");
        assert_eq!(format_number(1.5e6), "1.5e6");
        assert_eq!(format_number(2.5e-7), "2.5e-7");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(f64::NAN), "NaN");
    }

    #[test]
    fn labels_show_units_when_there_are_some() {
        assert_eq!(axis_label("peak_lift", "kN"), "peak_lift [kN]");
        assert_eq!(axis_label("ratio", ""), "ratio");
        assert_eq!(with_unit(14.0, "kN"), "14 kN");
        assert_eq!(with_unit(0.5, ""), "0.5");
    }
}
