//! Tests for the unit catalogue, dimension algebra, unit resolution and quantity parsing.
//!
//! Conversion factors are checked against their legal definitions (1 bar = 1e5 Pa exactly,
//! 1 psi = 0.45359237 kg × 9.80665 m/s² / (0.0254 m)²), computed here independently of the
//! catalogue. Where a factor is a product of rounded doubles the tolerance is a relative 4e-16
//! (two ulps); everything else must match exactly.

use std::f64::consts::PI;

use proptest::prelude::*;

use super::dimension::NAMED_DIMENSIONS;
use super::mistakes::KNOWN_MISTAKES;
use super::*;
use crate::ast;
use crate::diag::{Code, FileId, Span};

mod rational;

const TWO_ULPS: f64 = 4.5e-16;

fn unit(text: &str) -> Unit {
    match parse_unit_str(text) {
        Ok(unit) => unit,
        Err(message) => panic!("`{text}` should parse: {message}"),
    }
}

fn assert_relative_eq(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let relative_error = ((actual - expected) / expected).abs();
    assert!(
        relative_error <= tolerance,
        "{what}: {actual} vs {expected} (relative error {relative_error:e} > {tolerance:e})"
    );
}

/// A unit expression as the parser would build it, with each name's span laid out as if the
/// factors were written one after another.
fn unit_expr(factors: &[(&str, i32)]) -> ast::UnitExpr {
    let mut offset = 10;
    let factors = factors
        .iter()
        .map(|(name, exponent)| {
            let span = Span::new(FileId(0), offset, offset + name.len());
            offset += name.len() + 1;
            ast::UnitFactor {
                name: ast::Ident {
                    name: (*name).to_owned(),
                    span,
                },
                exponent: *exponent,
            }
        })
        .collect();
    ast::UnitExpr {
        factors,
        span: Span::new(FileId(0), 10, offset),
    }
}

#[test]
fn conversions_match_their_definitions() {
    assert_eq!(unit("bar"), Unit::new(1e5, Dimension::PRESSURE));
    assert_eq!(unit("mbar"), Unit::new(100.0, Dimension::PRESSURE));
    assert_eq!(unit("kWh"), Unit::new(3.6e6, Dimension::ENERGY));
    assert_eq!(unit("t"), Unit::new(1000.0, Dimension::MASS));
    assert_eq!(unit("kg"), Unit::new(1.0, Dimension::MASS));
    assert_eq!(unit("mg"), Unit::new(1e-6, Dimension::MASS));
    assert_eq!(unit("MPa"), Unit::new(1e6, Dimension::PRESSURE));
    assert_eq!(unit("GPa"), Unit::new(1e9, Dimension::PRESSURE));
    assert_eq!(unit("mL"), Unit::new(1e-6, Dimension::VOLUME));
    assert_eq!(unit("atm"), Unit::new(101_325.0, Dimension::PRESSURE));
    assert_eq!(unit("h"), Unit::new(3600.0, Dimension::TIME));
    assert_eq!(unit("us"), Unit::new(1e-6, Dimension::TIME));
    assert_eq!(unit("µs"), unit("us"));
    assert_eq!(unit("μm"), unit("um"));

    // 1 kN·m = 1000 kg·m²·s⁻², and it is the same as 1 kJ.
    assert_eq!(
        unit("kN*m"),
        Unit::new(1000.0, Dimension::new(2, 1, -2, 0, 0, 0, 0))
    );
    assert_eq!(unit("kN*m"), unit("kJ"));

    let rpm = unit("rpm");
    assert_eq!(rpm.dim, Dimension::new(0, 0, -1, 0, 0, 0, 0));
    assert_relative_eq(rpm.scale, 2.0 * PI / 60.0, TWO_ULPS, "rpm");
    assert_relative_eq(unit("rev/min").scale, rpm.scale, TWO_ULPS, "rev/min");

    let litres_per_minute = unit("L/min");
    assert_eq!(litres_per_minute.dim, Dimension::FLOW);
    assert_relative_eq(litres_per_minute.scale, 1e-3 / 60.0, TWO_ULPS, "L/min");

    let cubic_centimetre = unit("cm^3");
    assert_eq!(cubic_centimetre.dim, Dimension::VOLUME);
    assert_relative_eq(cubic_centimetre.scale, 1e-6, TWO_ULPS, "cm^3");
    assert_relative_eq(unit("dm^3").scale, unit("L").scale, TWO_ULPS, "dm^3");

    let degree = unit("deg");
    assert_eq!(degree.dim, Dimension::DIMENSIONLESS);
    assert_relative_eq(degree.scale, PI / 180.0, TWO_ULPS, "deg");
    assert_relative_eq(unit("rev").scale, 360.0 * degree.scale, TWO_ULPS, "rev");

    let kilometres_per_hour = unit("km/h");
    assert_eq!(kilometres_per_hour.dim, Dimension::VELOCITY);
    assert_relative_eq(kilometres_per_hour.scale, 1.0 / 3.6, TWO_ULPS, "km/h");

    let pound_force = 0.453_592_37 * 9.806_65;
    let square_inch = 0.0254 * 0.0254;
    assert_relative_eq(
        unit("psi").scale,
        pound_force / square_inch,
        TWO_ULPS,
        "psi",
    );
}

#[test]
fn derived_units_have_the_dimensions_of_their_definitions() {
    assert_eq!(unit("N/m^2").dim, unit("Pa").dim);
    assert_eq!(unit("N/m^2").dim, Dimension::PRESSURE);
    assert_eq!(unit("J/s").dim, unit("W").dim);
    assert_eq!(unit("N*m").dim, Dimension::TORQUE);
    assert_eq!(unit("kg*m^2").dim, Dimension::INERTIA);
    assert_eq!(unit("N/m").dim, Dimension::STIFFNESS);
    assert_eq!(unit("N*s/m").dim, Dimension::DAMPING);
    assert_eq!(unit("kg/m^3").dim, Dimension::DENSITY);
    assert_eq!(unit("m^3/s").dim, Dimension::FLOW);
    assert_eq!(unit("rad/s").dim, unit("1/s").dim);
    assert_eq!(unit("rad/s").dim, Dimension::ANGULAR_VELOCITY);
    assert_eq!(unit("Hz").dim, unit("rpm").dim);
    assert_eq!(unit("W*h").dim, unit("J").dim);
    assert_eq!(unit("N").dim, Dimension::MASS * Dimension::ACCELERATION);
    assert_eq!(Dimension::POWER, Dimension::FORCE * Dimension::VELOCITY);
    assert_eq!(Dimension::PRESSURE * Dimension::FLOW, Dimension::POWER);
    assert_eq!(Dimension::ENERGY / Dimension::TIME, Dimension::POWER);
}

#[test]
fn dimension_algebra_is_exponent_arithmetic() {
    let area = Dimension::LENGTH * Dimension::LENGTH;
    assert_eq!(area, Dimension::AREA);
    assert_eq!(area.sqrt(), Some(Dimension::LENGTH));
    let half = Rational::new(1, 2).expect("a fraction");
    assert_eq!(
        Dimension::LENGTH
            .sqrt()
            .map(|root| root.exponent(BaseDimension::Length)),
        Some(half)
    );
    assert_eq!(
        Dimension::PRESSURE
            .sqrt()
            .and_then(|root| root.checked_powi(2)),
        Some(Dimension::PRESSURE)
    );
    assert_eq!(
        Dimension::DIMENSIONLESS.sqrt(),
        Some(Dimension::DIMENSIONLESS)
    );
    assert_eq!(Dimension::VOLUME.checked_root(3), Some(Dimension::LENGTH));
    assert_eq!(Dimension::TIME.inverse(), Dimension::FREQUENCY);
    assert_eq!(
        Dimension::VELOCITY.powi(2),
        Dimension::ENERGY / Dimension::MASS
    );
    assert_eq!(Dimension::FORCE.powi(0), Dimension::DIMENSIONLESS);
    assert_eq!(Dimension::LENGTH.powi(-3), Dimension::VOLUME.inverse());
    assert_eq!(
        Dimension::LENGTH.checked_powi(127),
        Some(Dimension::LENGTH.powi(127))
    );
    assert_eq!(Dimension::LENGTH.checked_powi(128), None);
    assert_eq!(Dimension::AREA.checked_powi(64), None);
    assert_eq!(
        Dimension::FORCE.checked_div(Dimension::LENGTH),
        Some(Dimension::STIFFNESS)
    );
    assert_eq!(
        Dimension::LENGTH.exponent(BaseDimension::Length),
        Rational::integer(1)
    );
    assert_eq!(
        Dimension::FORCE.exponent(BaseDimension::Time),
        Rational::integer(-2)
    );
}

#[test]
fn each_named_dimension_has_one_name() {
    for (idx, (dimension, name)) in NAMED_DIMENSIONS.iter().enumerate() {
        let duplicate = NAMED_DIMENSIONS[idx + 1..]
            .iter()
            .find(|(other, _)| other == dimension);
        assert_eq!(
            duplicate.map(|(_, other)| *other),
            None,
            "`{name}` is named twice"
        );
    }
}

#[test]
fn dimensions_are_described_in_words_and_symbols() {
    assert_eq!(Dimension::FORCE.describe(), "force (kg·m/s²)");
    assert_eq!(Dimension::LENGTH.describe(), "length (m)");
    assert_eq!(Dimension::ACCELERATION.describe(), "acceleration (m/s²)");
    assert_eq!(Dimension::PRESSURE.describe(), "pressure (kg/(m·s²))");
    assert_eq!(Dimension::TORQUE.describe(), "energy or torque (kg·m²/s²)");
    assert_eq!(Dimension::FLOW.describe(), "volume flow (m³/s)");
    assert_eq!(Dimension::INERTIA.describe(), "moment of inertia (kg·m²)");
    assert_eq!(
        Dimension::STIFFNESS.describe(),
        "stiffness (force / length) (kg/s²)"
    );
    assert_eq!(
        Dimension::DAMPING.describe(),
        "damping (force·time / length) or mass flow (kg/s)"
    );
    assert_eq!(Dimension::DIMENSIONLESS.describe(), "dimensionless");
    assert_eq!(Dimension::DIMENSIONLESS.symbol(), "1");
    assert_eq!(Dimension::FREQUENCY.symbol(), "1/s");
    assert_eq!(Dimension::FORCE.to_string(), Dimension::FORCE.describe());

    let length_times_time = Dimension::LENGTH * Dimension::TIME;
    assert_eq!(length_times_time.describe(), "length · time (m·s)");
    let odd = Dimension::new(1, 0, -2, -1, 0, 0, 0);
    assert_eq!(odd.describe(), "length / (time² · current) (m/(s²·A))");
    let jerk_power = Dimension::new(2, 1, -4, 0, 0, 0, 0);
    assert_eq!(jerk_power.describe(), "mass · length² / time⁴ (kg·m²/s⁴)");
    assert_eq!(Dimension::LENGTH.powi(12).symbol(), "m¹²");
    assert_eq!(Dimension::FORCE.unit_syntax(), "kg*m/s^2");
    assert_eq!(Dimension::FREQUENCY.unit_syntax(), "1/s");
}

#[test]
fn prefixes_do_not_shadow_other_units() {
    assert_eq!(unit("min"), Unit::new(60.0, Dimension::TIME));
    assert_eq!(unit("mm"), Unit::new(1e-3, Dimension::LENGTH));
    assert_eq!(unit("Pa"), Unit::new(1.0, Dimension::PRESSURE));
    assert_eq!(unit("cd"), Unit::new(1.0, Dimension::LUMINOUS_INTENSITY));
    assert_eq!(unit("h"), Unit::new(3600.0, Dimension::TIME));
    assert_eq!(unit("t"), Unit::new(1000.0, Dimension::MASS));
    assert_eq!(unit("ms"), Unit::new(1e-3, Dimension::TIME));
    assert_eq!(unit("dam"), Unit::new(10.0, Dimension::LENGTH));
    assert_eq!(unit("Mg"), unit("t"));
    for not_a_unit in [
        "T", "Ms", "ks", "kt", "kh", "kmin", "kK", "l", "kbar", "mWh", "g0", "%",
    ] {
        assert_eq!(
            lookup_symbol(not_a_unit),
            None,
            "`{not_a_unit}` should not be a unit"
        );
    }
}

#[test]
fn every_catalogue_name_has_exactly_one_reading() {
    let symbols = all_symbols();
    for (symbol, generated_unit) in &symbols {
        let n_readings = symbols.iter().filter(|(other, _)| other == symbol).count();
        assert_eq!(n_readings, 1, "`{symbol}` can be read {n_readings} ways");
        assert_eq!(lookup_symbol(symbol), Some(*generated_unit), "`{symbol}`");
    }
    // The count pins the catalogue: changing it means updating spec/units.md too.
    assert_eq!(symbols.len(), 226);
    for common in suggestion_candidates() {
        assert!(
            lookup_symbol(common).is_some(),
            "suggested `{common}` is not a unit"
        );
    }
}

#[test]
fn resolve_unit_multiplies_factors_with_exponents() {
    let acceleration = resolve_unit(&unit_expr(&[("m", 1), ("s", -2)]));
    assert_eq!(acceleration, Ok(Unit::new(1.0, Dimension::ACCELERATION)));
    let litres_per_minute = resolve_unit(&unit_expr(&[("L", 1), ("min", -1)]));
    assert_eq!(litres_per_minute.map(|unit| unit.dim), Ok(Dimension::FLOW));
    let kilonewton_metre = resolve_unit(&unit_expr(&[("kN", 1), ("m", 1)]));
    assert_eq!(kilonewton_metre, Ok(Unit::new(1000.0, Dimension::ENERGY)));
    assert_eq!(resolve_unit(&unit_expr(&[])), Ok(Unit::DIMENSIONLESS));
    assert_eq!(
        resolve_unit(&unit_expr(&[("1", 1), ("s", -1)])),
        Ok(Unit::new(1.0, Dimension::FREQUENCY))
    );
    let square_centimetres = resolve_unit(&unit_expr(&[("cm", 2)]));
    let square_centimetres = square_centimetres
        .map(|unit| unit.scale)
        .unwrap_or(f64::NAN);
    assert_relative_eq(square_centimetres, 1e-4, TWO_ULPS, "cm^2");
}

#[test]
fn resolve_unit_reports_unknown_names_with_suggestions() {
    let cases = [
        ("Nm", "N*m"),
        ("kmh", "km/h"),
        ("kph", "km/h"),
        ("lpm", "L/min"),
        ("degC", "K"),
        ("sec", "s"),
        ("kgf", "N"),
        ("KN", "kN"),
        ("Mpa", "MPa"),
        ("m2", "m^2"),
        ("cm3", "cm^3"),
        ("kPA", "kPa"),
        ("mbr", "mbar"),
    ];
    for (wrong, suggestion) in cases {
        let expr = unit_expr(&[("kg", 1), (wrong, -1)]);
        let Err(diagnostic) = resolve_unit(&expr) else {
            panic!("`{wrong}` should be rejected");
        };
        assert_eq!(diagnostic.code, Code::UnknownUnit);
        assert_eq!(diagnostic.message, format!("unknown unit `{wrong}`"));
        assert_eq!(diagnostic.labels.len(), 1);
        assert!(diagnostic.labels[0].primary);
        assert_eq!(diagnostic.labels[0].span, expr.factors[1].name.span);
        let expected_help = format!("did you mean `{suggestion}`?");
        assert_eq!(
            diagnostic.help.as_deref(),
            Some(expected_help.as_str()),
            "{wrong}"
        );
    }

    let Err(temperature) = resolve_unit(&unit_expr(&[("degC", 1)])) else {
        panic!("`degC` should be rejected");
    };
    assert!(
        temperature
            .notes
            .iter()
            .any(|note| note.contains("273.15 K"))
    );

    let Err(nonsense) = resolve_unit(&unit_expr(&[("xyzzy", 1)])) else {
        panic!("`xyzzy` should be rejected");
    };
    assert_eq!(nonsense.help, None);
    assert!(
        nonsense
            .notes
            .iter()
            .any(|note| note.contains("spec/units.md"))
    );
}

#[test]
fn resolve_unit_reports_units_out_of_range() {
    for factors in [[("m", 200)], [("Em", 99)], [("m", i32::MAX)]] {
        let Err(diagnostic) = resolve_unit(&unit_expr(&factors)) else {
            panic!("{factors:?} should be out of range");
        };
        assert_eq!(diagnostic.code, Code::InvalidUnit);
    }
}

#[test]
fn known_mistakes_are_not_units_and_their_fixes_are() {
    for (wrong, replacement, _) in KNOWN_MISTAKES {
        assert!(
            parse_unit_str(wrong).is_err(),
            "`{wrong}` is a unit, not a mistake"
        );
        assert!(
            parse_unit_str(replacement).is_ok(),
            "fix `{replacement}` does not parse"
        );
    }
}

#[test]
fn parse_quantity_accepts_command_line_forms() {
    let kilogram = unit("kg");
    assert_eq!(parse_quantity("450kg"), Ok((450.0, kilogram)));
    assert_eq!(parse_quantity("450 kg"), Ok((450.0, kilogram)));
    assert_eq!(parse_quantity("  450 kg "), Ok((450.0, kilogram)));
    assert_eq!(parse_quantity("1.5e3 N*m"), Ok((1500.0, unit("N*m"))));
    assert_eq!(parse_quantity("0.3"), Ok((0.3, Unit::DIMENSIONLESS)));
    assert_eq!(parse_quantity("-2.5E-1 bar"), Ok((-0.25, unit("bar"))));
    assert_eq!(parse_quantity(".5 m"), Ok((0.5, unit("m"))));
    assert_eq!(parse_quantity("2e2m"), Ok((200.0, unit("m"))));

    let (value, milliseconds) = parse_quantity("10 ms").unwrap_or((f64::NAN, kilogram));
    assert_eq!(milliseconds.to_si(value), 0.01);
    let (value, per_square_metre) = parse_quantity("3 m^(-2)").unwrap_or((f64::NAN, kilogram));
    assert_eq!(
        (value, per_square_metre.dim),
        (3.0, Dimension::AREA.inverse())
    );
    assert_eq!(
        parse_quantity("1 s^-1").map(|(_, unit)| unit.dim),
        Ok(Dimension::FREQUENCY)
    );
    assert_eq!(parse_quantity("1 kN·m"), Ok((1.0, unit("kN*m"))));
}

#[test]
fn parse_quantity_explains_bad_input() {
    let error = |text: &str| match parse_quantity(text) {
        Ok(parsed) => panic!("`{text}` should be rejected, got {parsed:?}"),
        Err(message) => message,
    };
    assert_eq!(error(""), "expected a number at the start of ``");
    assert_eq!(error("kg"), "expected a number at the start of `kg`");
    assert_eq!(
        error("5 Nm"),
        "unknown unit `Nm`: did you mean `N*m`? (a product of units is written with `*`)"
    );
    assert_eq!(
        error("3 N m"),
        "units are joined with `*` or `/`: write `N*m`"
    );
    assert!(error("1 W/m*K").starts_with("`*` after `/` is ambiguous"));
    assert!(error("2 m^").starts_with("expected an integer power"));
    assert!(error("2 m^(2").starts_with("expected `)`"));
    assert!(error("2 m*").starts_with("expected a unit symbol"));
    assert!(error("2 m+s").starts_with("unexpected `+`"));
    assert!(error("2 Em^99").ends_with("is out of range"));
    assert!(parse_unit_str("   ").is_err());
}

#[test]
fn format_value_expresses_si_values_in_a_unit() {
    assert_eq!(format_value(2500.0, &unit("kN"), "kN"), "2.5 kN");
    assert_eq!(format_value(0.1, &unit("mm"), "mm"), "100 mm");
    assert_eq!(format_value(PI / 6.0, &unit("deg"), "deg"), "30 deg");
    assert_eq!(format_value(0.25, &Unit::DIMENSIONLESS, ""), "0.25");
    assert_eq!(unit("kN").from_si(2500.0), 2.5);
    assert_eq!(unit("kN").to_si(2.5), 2500.0);
    assert_eq!(unit("kN*m").to_string(), "1000 kg·m²/s²");
}

/// The catalogue table in `spec/units.md` must list every unit with its true value, dimension
/// and prefixes, so the document cannot drift from the code.
#[test]
fn spec_table_matches_the_catalogue() {
    let spec = include_str!("../../../spec/units.md");
    let rows: Vec<Vec<&str>> = spec
        .lines()
        .filter(|line| line.starts_with("| `"))
        .map(|line| line.split('|').map(str::trim).collect())
        .collect();
    for entry in &CATALOGUE {
        let symbol_cell = format!("`{}`", entry.symbol);
        let Some(row) = rows
            .iter()
            .find(|row| row.len() == 7 && row[1] == symbol_cell)
        else {
            panic!("spec/units.md has no catalogue row for `{}`", entry.symbol);
        };
        assert_eq!(row[2], entry.name, "name of `{}`", entry.symbol);
        let documented_value: f64 = row[3].parse().unwrap_or(f64::NAN);
        assert_eq!(
            documented_value,
            entry.unit().scale,
            "value of `{}`",
            entry.symbol
        );
        assert_eq!(row[4], entry.dim.symbol(), "SI unit of `{}`", entry.symbol);
        let prefix_symbols: Vec<&str> = entry.prefixes.iter().map(|prefix| prefix.symbol).collect();
        let expected_prefixes = match prefix_symbols.len() {
            0 => "none".to_owned(),
            20 => "all".to_owned(),
            _ => prefix_symbols.join(", "),
        };
        assert_eq!(row[5], expected_prefixes, "prefixes of `{}`", entry.symbol);
    }
    let n_catalogue_rows = rows.iter().filter(|row| row.len() == 7).count();
    assert_eq!(
        n_catalogue_rows,
        CATALOGUE.len(),
        "spec/units.md lists extra units"
    );
    for prefix in &PREFIXES {
        let cell = format!("| `{}` ", prefix.symbol);
        let documented = spec.contains(&cell) || prefix.name == "micro";
        assert!(
            documented,
            "spec/units.md does not list the prefix `{}`",
            prefix.symbol
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The paste-able unit text of any dimension parses back to that dimension in SI units.
    #[test]
    fn unit_syntax_round_trips_through_the_parser(exponents in prop::array::uniform7(-4_i8..=4)) {
        let [length, mass, time, current, temperature, amount, luminous] = exponents;
        let dimension = Dimension::new(length, mass, time, current, temperature, amount, luminous);
        let parsed = parse_unit_str(&dimension.unit_syntax());
        prop_assert_eq!(parsed, Ok(Unit::new(1.0, dimension)));
    }

    /// Multiplying and dividing dimensions is adding and subtracting exponents, so `a*b/b = a`.
    #[test]
    fn dimension_division_undoes_multiplication(
        lhs in prop::array::uniform7(-20_i8..=20),
        rhs in prop::array::uniform7(-20_i8..=20),
    ) {
        let lhs = Dimension::new(lhs[0], lhs[1], lhs[2], lhs[3], lhs[4], lhs[5], lhs[6]);
        let rhs = Dimension::new(rhs[0], rhs[1], rhs[2], rhs[3], rhs[4], rhs[5], rhs[6]);
        prop_assert_eq!((lhs * rhs) / rhs, lhs);
        prop_assert_eq!((lhs * lhs).sqrt(), Some(lhs));
        prop_assert_eq!(lhs.checked_mul(rhs), Some(lhs * rhs));
    }
}
