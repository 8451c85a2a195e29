//! Exact fractions for exponents: normalization, checked arithmetic, recognizing the fraction
//! a constant was written as, and dimensions with fractional exponents.
//!
//! The reference for arithmetic is the fraction computed by hand (`1/2 + 1/3 = 5/6`) or an
//! identity of the rationals (associativity, `a - b + b = a`); the reference for printing is
//! the text written out here.

use proptest::prelude::*;

use super::super::*;

fn q(numerator: i64, denominator: i64) -> Rational {
    Rational::new(numerator, denominator).expect("a representable fraction")
}

/// Greatest common divisor, written independently of the one the type uses.
fn gcd_reference(a: i64, b: i64) -> i64 {
    if b == 0 {
        a.abs()
    } else {
        gcd_reference(b, a % b)
    }
}

#[test]
fn fractions_are_kept_in_lowest_terms_with_a_positive_denominator() {
    assert_eq!(q(2, 4), q(1, 2));
    assert_eq!((q(2, 4).numerator(), q(2, 4).denominator()), (1, 2));
    assert_eq!((q(-2, -4).numerator(), q(-2, -4).denominator()), (1, 2));
    assert_eq!((q(3, -6).numerator(), q(3, -6).denominator()), (-1, 2));
    assert_eq!((q(0, -7).numerator(), q(0, -7).denominator()), (0, 1));
    assert_eq!(q(6, 3), Rational::integer(2));
    assert!(q(6, 3).is_integer());
    assert_eq!(Rational::new(1, 0), None);
    // 2^31 does not fit an i32, whichever way it arises.
    assert_eq!(Rational::new(i64::from(i32::MIN), -1), None);
    assert_eq!(Rational::new(1, i64::from(i32::MIN)), None);
    assert_eq!(
        Rational::new(i64::from(i32::MIN), 1).map(Rational::numerator),
        Some(i32::MIN)
    );
    // A large fraction that reduces into range is accepted.
    assert_eq!(Rational::new(1 << 40, 1 << 41), Some(q(1, 2)));
}

#[test]
fn arithmetic_is_exact() {
    assert_eq!(q(1, 2).checked_add(q(1, 3)), Some(q(5, 6)));
    assert_eq!(q(1, 2).checked_sub(q(1, 3)), Some(q(1, 6)));
    assert_eq!(q(2, 3).checked_mul(q(3, 4)), Some(q(1, 2)));
    assert_eq!(q(2, 3).checked_div(q(4, 9)), Some(q(3, 2)));
    assert_eq!(
        q(1, 4).checked_mul(Rational::integer(4)),
        Some(Rational::ONE)
    );
    assert_eq!(q(-1, 2).checked_neg(), Some(q(1, 2)));
    assert_eq!(q(-3, 4).abs(), Some(q(3, 4)));
    assert_eq!(q(1, 2).checked_div(Rational::ZERO), None);
}

#[test]
fn overflow_is_reported_not_wrapped() {
    let max = Rational::integer(i32::MAX);
    assert_eq!(max.checked_add(Rational::ONE), None);
    assert_eq!(Rational::integer(i32::MIN).checked_neg(), None);
    assert_eq!(max.checked_mul(Rational::integer(2)), None);
    // Coprime large denominators: the sum's denominator is their product.
    let a = q(1, i64::from(i32::MAX));
    let b = q(1, i64::from(i32::MAX) - 1);
    assert_eq!(a.checked_add(b), None);
    assert_eq!(a.checked_mul(b), None);
    // ... but the difference of a fraction and itself is zero, however large its parts.
    assert_eq!(a.checked_sub(a), Some(Rational::ZERO));
}

#[test]
fn fractions_compare_by_value_and_print_as_written() {
    assert!(q(1, 3) < q(1, 2));
    assert!(q(-1, 2) < Rational::ZERO);
    assert!(q(7, 3) > Rational::integer(2));
    assert_eq!(q(1, 2).to_string(), "1/2");
    assert_eq!(q(-3, 4).to_string(), "-3/4");
    assert_eq!(Rational::integer(5).to_string(), "5");
    assert_eq!(q(1, 4).to_f64(), 0.25);
}

#[test]
fn constants_are_read_as_the_fraction_they_were_written_as() {
    let exact = |value: f64| Rational::from_f64_exact(value, MAX_EXPONENT_DENOMINATOR);
    assert_eq!(exact(0.25), Some(q(1, 4)));
    assert_eq!(exact(0.1), Some(q(1, 10)));
    assert_eq!(exact(1.0 / 3.0), Some(q(1, 3)));
    assert_eq!(exact(2.0 / 3.0), Some(q(2, 3)));
    assert_eq!(exact(1.5), Some(q(3, 2)));
    assert_eq!(exact(-0.75), Some(q(-3, 4)));
    assert_eq!(exact(0.85), Some(q(17, 20)));
    assert_eq!(exact(4.0), Some(Rational::integer(4)));
    assert_eq!(exact(0.0), Some(Rational::ZERO));
    assert_eq!(exact(0.01), Some(q(1, 100)));
    // 0.3333 is 3333/10000, not a third; 0.001 needs a denominator of 1000.
    assert_eq!(exact(0.3333), None);
    assert_eq!(exact(0.001), None);
    assert_eq!(exact(std::f64::consts::PI), None);
    assert_eq!(exact(f64::NAN), None);
    assert_eq!(exact(1e12), None);
    // Sixteen threes are the same double as 1/3, so they are the same number.
    assert_eq!(exact(0.333_333_333_333_333_3), Some(q(1, 3)));
}

#[test]
fn inexact_decimals_get_the_simple_fraction_they_are_close_to() {
    assert_eq!(exact_exponent(0.25), Ok(q(1, 4)));
    assert_eq!(
        exact_exponent(0.3333),
        Err(ExponentError::Inexact {
            suggestion: Some(q(1, 3))
        })
    );
    assert_eq!(
        exact_exponent(0.6667),
        Err(ExponentError::Inexact {
            suggestion: Some(q(2, 3))
        })
    );
    assert_eq!(
        exact_exponent(0.142857),
        Err(ExponentError::Inexact {
            suggestion: Some(q(1, 7))
        })
    );
    // 1/√2 is near no simple fraction.
    assert_eq!(
        exact_exponent(std::f64::consts::FRAC_1_SQRT_2),
        Err(ExponentError::Inexact { suggestion: None })
    );
    assert_eq!(exact_exponent(1e12), Err(ExponentError::TooLarge));
    assert_eq!(exact_exponent(f64::INFINITY), Err(ExponentError::TooLarge));
}

#[test]
fn fractional_dimensions_print_their_fractions() {
    let root_pressure = Dimension::PRESSURE.sqrt().expect("in range");
    assert_eq!(root_pressure.symbol(), "kg^(1/2)/(m^(1/2)·s)");
    assert_eq!(root_pressure.unit_syntax(), "kg^(1/2)/m^(1/2)/s");
    assert_eq!(
        root_pressure.describe(),
        "mass^(1/2) / (length^(1/2) · time) (kg^(1/2)/(m^(1/2)·s))"
    );
    let root_length = Dimension::LENGTH.sqrt().expect("in range");
    assert_eq!(root_length.describe(), "length^(1/2) (m^(1/2))");
    assert!(!root_length.is_integral());
    assert!(Dimension::FORCE.is_integral());
    let inverse_cube_root = Dimension::TIME.checked_pow(q(-1, 3)).expect("in range");
    assert_eq!(inverse_cube_root.symbol(), "1/s^(1/3)");
    // The unit syntax reads back, scale and all: Pa^(1/2) is kg^(1/2)/m^(1/2)/s in SI.
    assert_eq!(
        parse_unit_str(&root_pressure.unit_syntax()),
        Ok(Unit::new(1.0, root_pressure))
    );
    let kilopascal_root = parse_unit_str("kPa^(1/2)").expect("a unit");
    assert_eq!(kilopascal_root.dim, root_pressure);
    assert!((kilopascal_root.scale - 1000_f64.sqrt()).abs() <= 1e-15 * 1000_f64.sqrt());
}

#[test]
fn powers_and_roots_of_dimensions_multiply_exponents() {
    let pressure_to_the_fourth = Dimension::PRESSURE.checked_powi(4).expect("in range");
    assert_eq!(
        pressure_to_the_fourth.checked_pow(q(1, 4)),
        Some(Dimension::PRESSURE)
    );
    assert_eq!(Dimension::VOLUME.checked_root(3), Some(Dimension::LENGTH));
    assert_eq!(
        Dimension::LENGTH
            .checked_root(3)
            .and_then(|d| d.checked_powi(3)),
        Some(Dimension::LENGTH)
    );
    assert_eq!(Dimension::LENGTH.checked_root(0), None);
    // 2·dp/ρ is a velocity squared: its root is a velocity.
    let speed_squared = Dimension::PRESSURE / Dimension::DENSITY;
    assert_eq!(speed_squared.sqrt(), Some(Dimension::VELOCITY));
    // Out of range by value, though every part fits.
    assert_eq!(Dimension::LENGTH.checked_pow(q(255, 2)), None);
    assert_eq!(
        Dimension::LENGTH.checked_pow(q(254, 2)),
        Some(Dimension::LENGTH.powi(127))
    );
    // The saturating operators stop at the limit instead of wrapping.
    assert_eq!(Dimension::LENGTH.powi(200), Dimension::LENGTH.powi(127));
    assert_eq!(
        Dimension::LENGTH.powi(100) * Dimension::LENGTH.powi(100),
        Dimension::LENGTH.powi(127)
    );
}

/// A fraction with a numerator in ±1000 and a denominator up to 100.
fn small_fraction() -> impl Strategy<Value = Rational> {
    (-1000_i64..=1000, 1_i64..=100).prop_map(|(numerator, denominator)| q(numerator, denominator))
}

/// Any fraction of 32-bit parts, overflow included.
fn any_fraction() -> impl Strategy<Value = Rational> {
    (any::<i32>(), 1_i32..=i32::MAX)
        .prop_map(|(numerator, denominator)| q(i64::from(numerator), i64::from(denominator)))
}

fn is_normalized(r: Rational) -> bool {
    r.denominator() > 0 && gcd_reference(i64::from(r.numerator()), i64::from(r.denominator())) == 1
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Whatever goes in, a fraction comes out in lowest terms, equal in value to the input.
    #[test]
    fn construction_normalizes(numerator in -100_000_i64..=100_000, denominator in -1000_i64..=1000) {
        prop_assume!(denominator != 0);
        let r = q(numerator, denominator);
        prop_assert!(is_normalized(r));
        prop_assert_eq!(
            i64::from(r.numerator()) * denominator,
            numerator * i64::from(r.denominator())
        );
    }

    /// Sums and products are associative and commutative where they are representable, and
    /// every result is normalized.
    #[test]
    fn arithmetic_is_associative_and_normalized(
        a in small_fraction(),
        b in small_fraction(),
        c in small_fraction(),
    ) {
        let sum_left = a.checked_add(b).and_then(|ab| ab.checked_add(c));
        let sum_right = b.checked_add(c).and_then(|bc| a.checked_add(bc));
        prop_assert_eq!(sum_left, sum_right);
        prop_assert_eq!(a.checked_add(b), b.checked_add(a));
        let product_left = a.checked_mul(b).and_then(|ab| ab.checked_mul(c));
        let product_right = b.checked_mul(c).and_then(|bc| a.checked_mul(bc));
        prop_assert_eq!(product_left, product_right);
        prop_assert_eq!(a.checked_mul(b), b.checked_mul(a));
        for r in [sum_left, product_left].into_iter().flatten() {
            prop_assert!(is_normalized(r));
        }
        // Distributivity, and subtraction undoing addition.
        let distributed = a.checked_mul(b).zip(a.checked_mul(c)).and_then(|(ab, ac)| ab.checked_add(ac));
        prop_assert_eq!(b.checked_add(c).and_then(|bc| a.checked_mul(bc)), distributed);
        prop_assert_eq!(a.checked_sub(b).and_then(|d| d.checked_add(b)), Some(a));
    }

    /// On arbitrary 32-bit fractions an operation is either exact (checked against 128-bit
    /// cross-multiplication) or `None`; it never wraps.
    #[test]
    fn overflow_is_none_never_a_wrong_value(a in any_fraction(), b in any_fraction()) {
        let wide = |r: Rational| (i128::from(r.numerator()), i128::from(r.denominator()));
        let ((an, ad), (bn, bd)) = (wide(a), wide(b));
        if let Some(sum) = a.checked_add(b) {
            let (sn, sd) = wide(sum);
            prop_assert_eq!(sn * ad * bd, (an * bd + bn * ad) * sd);
            prop_assert!(is_normalized(sum));
        }
        if let Some(product) = a.checked_mul(b) {
            let (pn, pd) = wide(product);
            prop_assert_eq!(pn * ad * bd, an * bn * pd);
            prop_assert!(is_normalized(product));
        }
        prop_assert_eq!(a.cmp(&b), (an * bd).cmp(&(bn * ad)));
    }

    /// A fraction with a denominator up to the limit is recognized from its double.
    #[test]
    fn small_fractions_are_recognized_from_their_double(r in small_fraction()) {
        prop_assert_eq!(Rational::from_f64_exact(r.to_f64(), MAX_EXPONENT_DENOMINATOR), Some(r));
    }

    /// A fractional power and its inverse return the dimension, and so do a root and its
    /// power; the unit syntax of any such dimension parses back to it.
    #[test]
    fn fractional_powers_of_dimensions_invert(
        exponents in prop::array::uniform7(-6_i8..=6),
        numerator in 1_i64..=6,
        denominator in 1_i64..=6,
    ) {
        let [length, mass, time, current, temperature, amount, luminous] = exponents;
        let dimension = Dimension::new(length, mass, time, current, temperature, amount, luminous);
        let power = q(numerator, denominator);
        let powered = dimension.checked_pow(power).expect("small exponents stay in range");
        let inverse_power = Rational::ONE.checked_div(power).expect("a non-zero power");
        prop_assert_eq!(powered.checked_pow(inverse_power), Some(dimension));
        let root = dimension.sqrt().expect("in range");
        prop_assert_eq!(root * root, dimension);
        prop_assert_eq!(parse_unit_str(&powered.unit_syntax()), Ok(Unit::new(1.0, powered)));
    }
}
