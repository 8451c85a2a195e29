//! [`ExactSum`]: the exact sum of any number of f64 values, rounded once at the end.
//!
//! Why: Monte-Carlo results are reduced on any number of threads and shards, and `emtm merge`
//! must give the bits of a single run. A floating-point running sum depends on the order of the
//! additions; an exact sum does not. The accumulator is a fixed-point integer counting
//! multiples of 2^-1074 (the smallest subnormal, of which every finite f64 is an integer
//! multiple), wide enough for 2^64 values of the largest magnitude. Its state is a function of
//! the multiset of values added (two's complement has one representation per integer), so two
//! accumulators that saw the same values in any order or grouping compare equal field by field,
//! and [`ExactSum::value`] is the exact sum rounded to nearest, ties to even, as IEEE 754 would
//! round a single addition (and as Python's `math.fsum` does).
//!
//! Non-finite inputs are counted, not added: +inf, -inf and NaN each have a counter, and
//! [`ExactSum::value`] returns what IEEE arithmetic would (NaN if any NaN or both infinities,
//! else the infinity). Cost: an addition touches two of the 34 limbs plus a carry chain; the
//! state is 296 bytes and never grows.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Number of 64-bit limbs. 2176 bits hold 2^64 values below 2^1024 in units of 2^-1074
/// (1024 + 1074 + 64 = 2162 bits) plus the sign.
const LIMB_COUNT: usize = 34;
/// Width of the accumulator in bits.
const TOTAL_BITS: usize = LIMB_COUNT * 64;
/// The accumulator counts multiples of 2^UNIT_EXPONENT.
const UNIT_EXPONENT: i64 = -1074;
/// The 52 explicit fraction bits of an f64.
const FRACTION_MASK: u64 = (1 << 52) - 1;
/// The implicit leading bit of a normal f64's significand.
const IMPLICIT_BIT: u64 = 1 << 52;

/// Exact accumulator of f64 values: see the module documentation.
///
/// `PartialEq` is equality of the exact sums (and of the non-finite counters), because the
/// representation is canonical.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "ExactSumRepr", into = "ExactSumRepr")]
pub struct ExactSum {
    /// Two's complement integer, least significant limb first, in units of 2^-1074.
    limbs: [u64; LIMB_COUNT],
    positive_infinities: u64,
    negative_infinities: u64,
    nans: u64,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self::new()
    }
}

impl ExactSum {
    /// The empty sum (value 0).
    pub fn new() -> Self {
        ExactSum {
            limbs: [0; LIMB_COUNT],
            positive_infinities: 0,
            negative_infinities: 0,
            nans: 0,
        }
    }

    /// Adds `value` exactly (non-finite values go to their counters).
    pub fn add(&mut self, value: f64) {
        let bits = value.to_bits();
        let negative = bits >> 63 == 1;
        let biased_exponent = (bits >> 52) & 0x7ff;
        let fraction = bits & FRACTION_MASK;
        if biased_exponent == 0x7ff {
            let counter = if fraction != 0 {
                &mut self.nans
            } else if negative {
                &mut self.negative_infinities
            } else {
                &mut self.positive_infinities
            };
            *counter = counter.saturating_add(1);
            return;
        }
        // A normal value is (2^52 + fraction) · 2^(biased_exponent - 1075), a subnormal one
        // fraction · 2^-1074: in units of 2^-1074 the mantissa is shifted left by
        // biased_exponent - 1 (normal) or 0 (subnormal).
        let (mantissa, shift) = if biased_exponent == 0 {
            (fraction, 0)
        } else {
            (fraction | IMPLICIT_BIT, biased_exponent - 1)
        };
        if mantissa == 0 {
            return;
        }
        add_shifted(&mut self.limbs, mantissa, shift as usize, negative);
    }

    /// Adds the exact product `a · b`: the rounded product and its rounding error (an FMA gives
    /// it exactly), so sums of squares are exact too. Exact unless the product overflows
    /// (then ±inf is added) or `|a · b| < 2^-969`, where the rounding error of the product is
    /// itself below the subnormal range and is rounded once more (an absolute error below
    /// 2^-1074 per product).
    pub fn add_product(&mut self, a: f64, b: f64) {
        let product = a * b;
        if !product.is_finite() {
            self.add(product);
            return;
        }
        self.add(product);
        self.add(libm::fma(a, b, -product));
    }

    /// Adds everything `other` has seen (exact).
    pub fn merge(&mut self, other: &ExactSum) {
        let mut carry = false;
        for (limb, other_limb) in self.limbs.iter_mut().zip(other.limbs.iter()) {
            let (sum, carry_a) = limb.overflowing_add(*other_limb);
            let (sum, carry_b) = sum.overflowing_add(u64::from(carry));
            *limb = sum;
            carry = carry_a || carry_b;
        }
        self.positive_infinities = self
            .positive_infinities
            .saturating_add(other.positive_infinities);
        self.negative_infinities = self
            .negative_infinities
            .saturating_add(other.negative_infinities);
        self.nans = self.nans.saturating_add(other.nans);
    }

    /// The exact sum rounded to the nearest f64, ties to even; ±inf when the exact finite sum
    /// rounds beyond `f64::MAX` (as IEEE addition would). NaN if a NaN was added or both
    /// infinities were, else ±inf if an infinity was. An exact zero is `+0.0` (as in
    /// Python's `math.fsum`), even when only `-0.0` was added.
    pub fn value(&self) -> f64 {
        if self.nans > 0 || (self.positive_infinities > 0 && self.negative_infinities > 0) {
            f64::NAN
        } else if self.positive_infinities > 0 {
            f64::INFINITY
        } else if self.negative_infinities > 0 {
            f64::NEG_INFINITY
        } else {
            round_to_f64(&self.limbs)
        }
    }

    /// The sum as a double-double `(high, low)`: `high` = [`ExactSum::value`], `low` = the
    /// exact remainder rounded to nearest, so `high + low` is within 2^-106 (relative) of the
    /// exact sum. `low` is 0 when `high` is not finite.
    pub fn to_double_double(&self) -> (f64, f64) {
        let high = self.value();
        if !high.is_finite() {
            return (high, 0.0);
        }
        let mut remainder = ExactSum {
            limbs: self.limbs,
            ..ExactSum::new()
        };
        remainder.add(-high);
        (high, remainder.value())
    }

    /// Whether only finite values were added (no infinity, no NaN).
    pub fn is_finite(&self) -> bool {
        self.positive_infinities == 0 && self.negative_infinities == 0 && self.nans == 0
    }

    /// Number of +inf values added.
    pub fn positive_infinities(&self) -> u64 {
        self.positive_infinities
    }

    /// Number of -inf values added.
    pub fn negative_infinities(&self) -> u64 {
        self.negative_infinities
    }

    /// Number of NaN values added.
    pub fn nans(&self) -> u64 {
        self.nans
    }

    /// The exact finite part as an odd hexadecimal integer times a power of two, e.g.
    /// `-0xdp-2` (= -3.25), the form the serialized accumulator uses. Python's `float.fromhex` and C's
    /// `strtod` read it (rounding it).
    pub fn finite_part_hex(&self) -> String {
        let negative = is_negative(&self.limbs);
        let magnitude = magnitude_of(&self.limbs);
        let (Some(top), Some(lowest)) = (highest_set_bit(&magnitude), lowest_set_bit(&magnitude))
        else {
            return "0x0p+0".to_string();
        };
        // Canonical: an odd integer times a power of two.
        let mut text = String::with_capacity((top - lowest) / 4 + 16);
        if negative {
            text.push('-');
        }
        text.push_str("0x");
        let mut position = lowest + 4 * ((top - lowest) / 4);
        loop {
            let nibble = extract_bits(&magnitude, position, 4);
            text.push(char::from_digit(nibble as u32, 16).expect("invariant: a nibble is < 16"));
            if position == lowest {
                break;
            }
            position -= 4;
        }
        let exponent = lowest as i64 + UNIT_EXPONENT;
        text.push_str(&format!("p{exponent:+}"));
        text
    }
}

impl Extend<f64> for ExactSum {
    fn extend<I: IntoIterator<Item = f64>>(&mut self, values: I) {
        for value in values {
            self.add(value);
        }
    }
}

impl FromIterator<f64> for ExactSum {
    fn from_iter<I: IntoIterator<Item = f64>>(values: I) -> Self {
        let mut sum = ExactSum::new();
        sum.extend(values);
        sum
    }
}

/// A serialized [`ExactSum`] that could not be read back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExactSumError {
    /// The offending text.
    pub text: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

impl fmt::Display for ExactSumError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            formatter,
            "invalid exact sum {:?}: {}",
            self.text, self.reason
        )
    }
}

impl std::error::Error for ExactSumError {}

/// The serialized form: the finite part exactly as [`ExactSum::finite_part_hex`] (integers
/// and a string, so no JSON reader can round it) and the three counters.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExactSumRepr {
    finite_part: String,
    positive_infinities: u64,
    negative_infinities: u64,
    nans: u64,
}

impl From<ExactSum> for ExactSumRepr {
    fn from(sum: ExactSum) -> Self {
        ExactSumRepr {
            finite_part: sum.finite_part_hex(),
            positive_infinities: sum.positive_infinities,
            negative_infinities: sum.negative_infinities,
            nans: sum.nans,
        }
    }
}

impl TryFrom<ExactSumRepr> for ExactSum {
    type Error = ExactSumError;

    fn try_from(repr: ExactSumRepr) -> Result<Self, Self::Error> {
        let limbs = parse_hex(&repr.finite_part).map_err(|reason| ExactSumError {
            text: repr.finite_part.clone(),
            reason,
        })?;
        Ok(ExactSum {
            limbs,
            positive_infinities: repr.positive_infinities,
            negative_infinities: repr.negative_infinities,
            nans: repr.nans,
        })
    }
}

/// Adds (or subtracts) `mantissa · 2^shift`, `mantissa < 2^53`, `shift <= 2045`.
fn add_shifted(limbs: &mut [u64; LIMB_COUNT], mantissa: u64, shift: usize, negative: bool) {
    let index = shift / 64;
    let wide = u128::from(mantissa) << (shift % 64);
    let low = wide as u64;
    let high = (wide >> 64) as u64;
    // index <= 31, so both index and index + 1 are limbs; a carry or borrow out of the top
    // limb is the two's complement wrap, correct as long as the true sum fits (2^64 values).
    if negative {
        let (difference, borrow_low) = limbs[index].overflowing_sub(low);
        limbs[index] = difference;
        let (difference, borrow_a) = limbs[index + 1].overflowing_sub(high);
        let (difference, borrow_b) = difference.overflowing_sub(u64::from(borrow_low));
        limbs[index + 1] = difference;
        let mut borrow = borrow_a || borrow_b;
        for limb in limbs.iter_mut().skip(index + 2) {
            if !borrow {
                break;
            }
            let (difference, next_borrow) = limb.overflowing_sub(1);
            *limb = difference;
            borrow = next_borrow;
        }
    } else {
        let (sum, carry_low) = limbs[index].overflowing_add(low);
        limbs[index] = sum;
        let (sum, carry_a) = limbs[index + 1].overflowing_add(high);
        let (sum, carry_b) = sum.overflowing_add(u64::from(carry_low));
        limbs[index + 1] = sum;
        let mut carry = carry_a || carry_b;
        for limb in limbs.iter_mut().skip(index + 2) {
            if !carry {
                break;
            }
            let (sum, next_carry) = limb.overflowing_add(1);
            *limb = sum;
            carry = next_carry;
        }
    }
}

fn is_negative(limbs: &[u64; LIMB_COUNT]) -> bool {
    limbs[LIMB_COUNT - 1] >> 63 == 1
}

/// Absolute value of the two's complement integer.
fn magnitude_of(limbs: &[u64; LIMB_COUNT]) -> [u64; LIMB_COUNT] {
    if is_negative(limbs) {
        negated(limbs)
    } else {
        *limbs
    }
}

fn negated(limbs: &[u64; LIMB_COUNT]) -> [u64; LIMB_COUNT] {
    let mut result = [0; LIMB_COUNT];
    let mut carry = true;
    for (out, limb) in result.iter_mut().zip(limbs.iter()) {
        let (sum, next_carry) = (!limb).overflowing_add(u64::from(carry));
        *out = sum;
        carry = next_carry;
    }
    result
}

fn highest_set_bit(magnitude: &[u64]) -> Option<usize> {
    magnitude
        .iter()
        .enumerate()
        .rev()
        .find(|(_, limb)| **limb != 0)
        .map(|(index, limb)| 64 * index + 63 - limb.leading_zeros() as usize)
}

fn lowest_set_bit(magnitude: &[u64]) -> Option<usize> {
    magnitude
        .iter()
        .enumerate()
        .find(|(_, limb)| **limb != 0)
        .map(|(index, limb)| 64 * index + limb.trailing_zeros() as usize)
}

/// Bits `start .. start + count` (`count <= 64`) as an integer.
fn extract_bits(magnitude: &[u64], start: usize, count: usize) -> u64 {
    let index = start / 64;
    let offset = start % 64;
    let low = magnitude[index] >> offset;
    let high = if offset > 0 && index + 1 < magnitude.len() {
        magnitude[index + 1] << (64 - offset)
    } else {
        0
    };
    let mask = if count >= 64 {
        u64::MAX
    } else {
        (1 << count) - 1
    };
    (low | high) & mask
}

fn bit_is_set(magnitude: &[u64], position: usize) -> bool {
    (magnitude[position / 64] >> (position % 64)) & 1 == 1
}

/// Whether any bit below `position` is set.
fn any_bit_below(magnitude: &[u64], position: usize) -> bool {
    let index = position / 64;
    let partial_mask = (1u64 << (position % 64)) - 1;
    magnitude[..index].iter().any(|limb| *limb != 0) || magnitude[index] & partial_mask != 0
}

/// A non-negative big integer rounded to 53 significant bits, ties to even: `(m, e)` with
/// `m < 2^53` and the integer ≈ `m · 2^e` (exact when it has at most 53 bits, then `e = 0`).
/// `None` for zero.
fn round_to_significand(magnitude: &[u64]) -> Option<(u64, usize)> {
    let top = highest_set_bit(magnitude)?;
    if top < 53 {
        return Some((magnitude[0], 0));
    }
    let lowest_kept = top - 52;
    let mut mantissa = extract_bits(magnitude, lowest_kept, 53);
    let mut lowest_kept = lowest_kept;
    let round_bit = bit_is_set(magnitude, lowest_kept - 1);
    let sticky = any_bit_below(magnitude, lowest_kept - 1);
    if round_bit && (sticky || mantissa & 1 == 1) {
        mantissa += 1;
        if mantissa == 1 << 53 {
            mantissa >>= 1;
            lowest_kept += 1;
        }
    }
    Some((mantissa, lowest_kept))
}

/// Rounds the integer (units of 2^-1074) to the nearest f64, ties to even.
fn round_to_f64(limbs: &[u64; LIMB_COUNT]) -> f64 {
    let negative = is_negative(limbs);
    let magnitude = magnitude_of(limbs);
    let Some((mantissa, lowest_kept)) = round_to_significand(&magnitude) else {
        return 0.0;
    };
    // With lowest_kept = 0, m · 2^-1074 (m < 2^53) has the bit pattern m itself: subnormal
    // for m < 2^52, biased exponent 1 and fraction m - 2^52 otherwise. With lowest_kept > 0,
    // m ∈ [2^52, 2^53) and its leading bit, at position lowest_kept + 52, weighs
    // 2^(lowest_kept + 52 - 1074): biased exponent lowest_kept + 1.
    let absolute = if lowest_kept == 0 {
        f64::from_bits(mantissa)
    } else if lowest_kept + 1 >= 0x7ff {
        f64::INFINITY
    } else {
        f64::from_bits(((lowest_kept as u64 + 1) << 52) | (mantissa & FRACTION_MASK))
    };
    if negative { -absolute } else { absolute }
}

/// `Σ (x - mean)² · n = n·S2 - S1²` computed exactly from the exact sums `S1 = sum`,
/// `S2 = sum_of_squares` of `n` values, then rounded once to 53 bits: returns `(m, e)` with the
/// result ≈ `m · 2^e` (`m` an integer below 2^53, as f64; `(0, 0)` when the exact difference
/// is ≤ 0, which only rounding of the squares' remainders below 2^-1074 can cause). The pair
/// avoids overflow and underflow of the intermediate, which spans up to 2^±4300. Both sums
/// must be finite (checked by the caller).
pub(crate) fn scaled_second_moment(
    sum: &ExactSum,
    sum_of_squares: &ExactSum,
    n: u64,
) -> (f64, i64) {
    const WIDE: usize = 2 * LIMB_COUNT;
    // S1² in units of 2^-2148 (|S1| < 2^2175, so the square fits 4352 bits).
    let first = magnitude_of(&sum.limbs);
    let mut square = [0u64; WIDE];
    for (i, a) in first.iter().enumerate() {
        if *a == 0 {
            continue;
        }
        let mut carry = 0u128;
        for (j, b) in first.iter().enumerate() {
            let accumulated = u128::from(*a) * u128::from(*b) + u128::from(square[i + j]) + carry;
            square[i + j] = accumulated as u64;
            carry = accumulated >> 64;
        }
        square[i + LIMB_COUNT] = carry as u64;
    }
    // n·S2 in units of 2^-2148: S2 · n shifted left by 1074 bits (S2 ≥ 0 as a sum of
    // squares; a negative S2 would be a corrupt state and is treated as 0).
    let mut scaled = [0u64; WIDE];
    if !is_negative(&sum_of_squares.limbs) {
        let limb_shift = 1074 / 64;
        let bit_shift = 1074 % 64;
        let mut carry = 0u128;
        for (index, limb) in sum_of_squares.limbs.iter().enumerate() {
            let accumulated = u128::from(*limb) * u128::from(n) + carry;
            let product = accumulated as u64;
            carry = accumulated >> 64;
            let position = index + limb_shift;
            scaled[position] |= product << bit_shift;
            scaled[position + 1] |= product >> (64 - bit_shift);
        }
        let top_position = LIMB_COUNT + limb_shift;
        scaled[top_position] |= (carry as u64) << bit_shift;
        scaled[top_position + 1] |= (carry as u64) >> (64 - bit_shift);
    }
    // difference = n·S2 - S1².
    let mut difference = [0u64; WIDE];
    let mut borrow = false;
    for ((out, a), b) in difference.iter_mut().zip(&scaled).zip(&square) {
        let (value, borrow_a) = a.overflowing_sub(*b);
        let (value, borrow_b) = value.overflowing_sub(u64::from(borrow));
        *out = value;
        borrow = borrow_a || borrow_b;
    }
    if borrow {
        return (0.0, 0);
    }
    match round_to_significand(&difference) {
        Some((mantissa, lowest_kept)) => (mantissa as f64, lowest_kept as i64 - 2148),
        None => (0.0, 0),
    }
}

/// Parses [`ExactSum::finite_part_hex`]'s form: `[-]0x<hex digits>p<signed decimal>`.
fn parse_hex(text: &str) -> Result<[u64; LIMB_COUNT], &'static str> {
    let (negative, unsigned) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let body = unsigned.strip_prefix("0x").ok_or("expected \"0x\"")?;
    let (digits, exponent) = body
        .split_once('p')
        .ok_or("expected a binary exponent \"p...\"")?;
    if digits.is_empty() || !digits.bytes().all(|byte| byte.is_ascii_hexdigit()) {
        return Err("expected hexadecimal digits after \"0x\"");
    }
    let exponent: i64 = exponent
        .parse()
        .map_err(|_| "the exponent after \"p\" is not an integer")?;
    let significant = digits.trim_start_matches('0');
    let mut limbs = [0u64; LIMB_COUNT];
    if significant.is_empty() {
        return Ok(limbs);
    }
    if significant.len() > TOTAL_BITS / 4 {
        return Err("too many digits for the accumulator");
    }
    let shift = exponent
        .checked_sub(UNIT_EXPONENT)
        .filter(|shift| *shift >= 0)
        .ok_or("not a multiple of 2^-1074")?;
    let leading_digit = significant
        .bytes()
        .next()
        .and_then(|byte| char::from(byte).to_digit(16))
        .ok_or("expected hexadecimal digits after \"0x\"")?;
    let bit_length = 4 * significant.len() - (leading_digit.leading_zeros() as usize - 28);
    if shift as u64 + bit_length as u64 > TOTAL_BITS as u64 - 1 {
        return Err("too large for the accumulator");
    }
    let shift = shift as usize;
    for (digit_index, byte) in significant.bytes().rev().enumerate() {
        let nibble = u64::from(
            char::from(byte)
                .to_digit(16)
                .ok_or("expected hexadecimal digits after \"0x\"")?,
        );
        let position = shift + 4 * digit_index;
        limbs[position / 64] |= nibble << (position % 64);
        if position % 64 > 60 {
            limbs[position / 64 + 1] |= nibble >> (64 - position % 64);
        }
    }
    Ok(if negative { negated(&limbs) } else { limbs })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monte_carlo::stats::test_numbers::{below, splitmix64};

    /// SplitMix64 (Steele, Lea, Flood 2014): deterministic test data.
    fn shuffle(values: &mut [f64], state: &mut u64) {
        for index in (1..values.len()).rev() {
            values.swap(index, below(state, index + 1));
        }
    }

    fn sum_of(values: &[f64]) -> f64 {
        values.iter().copied().collect::<ExactSum>().value()
    }

    /// Python's `math.fsum` (Shewchuk's non-overlapping partials, then the correction of the
    /// half-way case from CPython's mathmodule.c), ported as an independent reference. Valid
    /// while no partial overflows, which the test data ensure.
    fn fsum_reference(values: &[f64]) -> f64 {
        let mut partials: Vec<f64> = Vec::new();
        for &value in values {
            let mut x = value;
            let mut kept = 0;
            for index in 0..partials.len() {
                let mut y = partials[index];
                if x.abs() < y.abs() {
                    std::mem::swap(&mut x, &mut y);
                }
                let high = x + y;
                let low = y - (high - x);
                if low != 0.0 {
                    partials[kept] = low;
                    kept += 1;
                }
                x = high;
            }
            partials.truncate(kept);
            partials.push(x);
        }
        let mut n = partials.len();
        if n == 0 {
            return 0.0;
        }
        n -= 1;
        let mut high = partials[n];
        let mut low = 0.0;
        while n > 0 {
            let x = high;
            n -= 1;
            let y = partials[n];
            high = x + y;
            let y_rounded = high - x;
            low = y - y_rounded;
            if low != 0.0 {
                break;
            }
        }
        if n > 0 && ((low < 0.0 && partials[n - 1] < 0.0) || (low > 0.0 && partials[n - 1] > 0.0)) {
            let y = low * 2.0;
            let x = high + y;
            let y_rounded = x - high;
            if y == y_rounded {
                high = x;
            }
        }
        high
    }

    /// A random finite value with random sign, 53 random significand bits and a magnitude
    /// between about 1e-300 and 1e300.
    fn wide_value(state: &mut u64) -> f64 {
        let bits = splitmix64(state);
        let biased_exponent = 27 + splitmix64(state) % (2020 - 27);
        f64::from_bits((bits & (1 << 63)) | (biased_exponent << 52) | (bits & FRACTION_MASK))
    }

    /// Values with mixed magnitudes and deliberate cancellations (exact negatives, near
    /// negatives, halves and doubles of earlier values).
    fn hard_vector(state: &mut u64, length: usize) -> Vec<f64> {
        let mut values = Vec::with_capacity(length);
        while values.len() < length {
            let x = wide_value(state);
            values.push(x);
            match below(state, 6) {
                0 => values.push(-x),
                1 => values.push(-x * (1.0 + f64::EPSILON)),
                2 => values.push(-x * 0.5),
                3 => values.push(-f64::from_bits(x.to_bits() ^ 1)),
                _ => {}
            }
        }
        values.truncate(length);
        values
    }

    /// Sums `values` in random chunks on separate accumulators, merged in random order.
    fn split_and_merge(values: &[f64], state: &mut u64) -> ExactSum {
        let mut parts: Vec<ExactSum> = Vec::new();
        let mut start = 0;
        while start < values.len() {
            let end = (start + 1 + below(state, 40)).min(values.len());
            parts.push(values[start..end].iter().copied().collect());
            start = end;
        }
        while parts.len() > 1 {
            let first = parts.swap_remove(below(state, parts.len()));
            let second_index = below(state, parts.len());
            parts[second_index].merge(&first);
        }
        parts.pop().unwrap_or_default()
    }

    #[test]
    fn hand_built_hard_cases() {
        let two_53 = 9_007_199_254_740_992.0;
        let half_ulp_of_max = 2f64.powi(970);
        let below_min_positive = f64::from_bits(f64::MIN_POSITIVE.to_bits() - 1);
        let cases: &[(&[f64], f64)] = &[
            (&[1e16, 1.0, -1e16], 1.0),
            (&[1.0, 1e100, 1.0, -1e100], 2.0),
            (&[0.1; 10], 1.0),
            // Half-way cases round to even: 2^53 + 1 -> 2^53, 2^53 + 3 -> 2^53 + 4, and a
            // sticky bit far below decides against the tie.
            (&[two_53, 1.0], two_53),
            (&[two_53 + 2.0, 1.0], two_53 + 4.0),
            (&[two_53, 1.0, 1e-300], two_53 + 2.0),
            (&[two_53, 1.0, -1e-300], two_53),
            (&[-two_53, -1.0, -1e-300], -two_53 - 2.0),
            // Intermediate sums beyond f64::MAX are no problem for an exact sum.
            (&[f64::MAX, f64::MAX, -f64::MAX], f64::MAX),
            (&[f64::MAX, f64::MAX], f64::INFINITY),
            (&[-f64::MAX, -f64::MAX], f64::NEG_INFINITY),
            // MAX + ulp(MAX)/2 is the tie between MAX (odd significand) and 2^1024: inf.
            (&[f64::MAX, half_ulp_of_max], f64::INFINITY),
            (&[f64::MAX, half_ulp_of_max, -1e-300], f64::MAX),
            // Subnormals.
            (&[5e-324, 5e-324], 1e-323),
            (&[f64::MIN_POSITIVE, -5e-324], below_min_positive),
            (&[1e-320, -1e-320], 0.0),
            (&[-0.0], 0.0),
            (&[], 0.0),
            (&[1e300, 1e-300, -1e300], 1e-300),
        ];
        for (values, expected) in cases {
            let sum = sum_of(values);
            assert_eq!(sum.to_bits(), expected.to_bits(), "{values:?}: {sum:e}");
        }
        assert_eq!(f64::MAX, (2.0 - f64::EPSILON) * 2f64.powi(1023));
    }

    #[test]
    fn non_finite_values_behave_as_in_ieee_arithmetic() {
        assert_eq!(sum_of(&[f64::INFINITY, 1.0]), f64::INFINITY);
        assert_eq!(
            sum_of(&[f64::NEG_INFINITY, f64::NEG_INFINITY]),
            f64::NEG_INFINITY
        );
        assert!(sum_of(&[f64::INFINITY, f64::NEG_INFINITY]).is_nan());
        assert!(sum_of(&[f64::NAN, 1.0]).is_nan());
        let sum: ExactSum = [
            f64::INFINITY,
            2.0,
            f64::NAN,
            f64::NEG_INFINITY,
            f64::INFINITY,
        ]
        .into_iter()
        .collect();
        assert_eq!(
            (
                sum.positive_infinities(),
                sum.negative_infinities(),
                sum.nans()
            ),
            (2, 1, 1)
        );
        // The finite part is kept apart.
        assert_eq!(sum.finite_part_hex(), "0x1p+1");
    }

    #[test]
    fn order_and_grouping_never_change_the_state_and_value_matches_fsum() {
        let mut state = 2024;
        for round in 0..300 {
            let length = 1 + below(&mut state, 400);
            let mut values = hard_vector(&mut state, length);
            let reference = fsum_reference(&values);
            let direct: ExactSum = values.iter().copied().collect();
            assert_eq!(
                direct.value().to_bits(),
                reference.to_bits(),
                "round {round}: {:e} vs fsum {reference:e}",
                direct.value()
            );
            for _ in 0..3 {
                shuffle(&mut values, &mut state);
                let merged = split_and_merge(&values, &mut state);
                assert_eq!(merged, direct, "round {round}");
                assert_eq!(merged.value().to_bits(), direct.value().to_bits());
            }
        }
    }

    #[test]
    fn fixed_point_values_match_an_i128_reference() {
        // Values k · 2^-40 with |k| < 2^62 and 53 significant bits: their sum is exact in
        // i128, and Rust's i128 -> f64 cast rounds to nearest, ties to even.
        let scale = 2f64.powi(-40);
        let mut state = 99;
        for round in 0..500 {
            let length = 1 + below(&mut state, 300);
            let mut integers: Vec<i128> = Vec::with_capacity(length + 8);
            let random_term = |state: &mut u64| {
                let significand = (splitmix64(state) >> 11) as i128;
                let shifted = significand << below(state, 10);
                if splitmix64(state) & 1 == 0 {
                    shifted
                } else {
                    -shifted
                }
            };
            if round % 2 == 0 {
                // An exact tie M·2^s + 2^(s-1) (M of 53 bits), hidden among pairs that cancel
                // exactly, sometimes broken by a sticky ±1 unit.
                let mantissa = ((splitmix64(&mut state) >> 11) | (1 << 52)) as i128;
                let shift = 1 + below(&mut state, 9);
                integers.push(mantissa << shift);
                integers.push(1 << (shift - 1));
                match below(&mut state, 3) {
                    0 => integers.push(1),
                    1 => integers.push(-1),
                    _ => {}
                }
                while integers.len() < length {
                    let term = random_term(&mut state);
                    integers.push(term);
                    integers.push(-term);
                }
                let mut values_as_f64: Vec<f64> = integers.iter().map(|k| *k as f64).collect();
                shuffle(&mut values_as_f64, &mut state);
                integers = values_as_f64.iter().map(|x| *x as i128).collect();
            } else {
                for _ in 0..length {
                    integers.push(random_term(&mut state));
                }
            }
            let values: Vec<f64> = integers.iter().map(|k| *k as f64 * scale).collect();
            for (k, x) in integers.iter().zip(&values) {
                assert_eq!((x / scale) as i128, *k, "test data must be exact");
            }
            let expected = integers.iter().sum::<i128>() as f64 * scale;
            let sum = sum_of(&values);
            assert_eq!(sum.to_bits(), expected.to_bits(), "round {round}");
        }
    }

    #[test]
    fn products_are_added_exactly() {
        // (1 + 2^-30)^2 = 1 + 2^-29 + 2^-60: the last term is lost by a rounded product.
        let x = 1.0 + 2f64.powi(-30);
        let mut sum = ExactSum::new();
        sum.add_product(x, x);
        sum.add(-1.0);
        sum.add(-(2f64.powi(-29)));
        assert_eq!(sum.value(), 2f64.powi(-60));
        let mut overflow = ExactSum::new();
        overflow.add_product(1e200, 1e200);
        assert_eq!(overflow.value(), f64::INFINITY);
    }

    #[test]
    fn double_double_holds_the_remainder() {
        let sum: ExactSum = [1.0, 1e-20, 3e-40].into_iter().collect();
        let (high, low) = sum.to_double_double();
        assert_eq!(high, 1.0);
        assert_eq!(low, fsum_reference(&[1e-20, 3e-40]));
        let infinite: ExactSum = [f64::INFINITY].into_iter().collect();
        assert_eq!(infinite.to_double_double(), (f64::INFINITY, 0.0));
    }

    #[test]
    fn hex_text_round_trips_exactly() {
        let mut state = 5;
        for _ in 0..300 {
            let length = below(&mut state, 60);
            let values = hard_vector(&mut state, length);
            let mut sum: ExactSum = values.iter().copied().collect();
            sum.add(f64::INFINITY);
            let repr = ExactSumRepr::from(sum.clone());
            let back = ExactSum::try_from(repr).expect("own output parses");
            assert_eq!(back, sum);
        }
        assert_eq!(sum_of_hex(&[-3.25]), "-0xdp-2");
        assert_eq!(sum_of_hex(&[5e-324]), "0x1p-1074");
        assert_eq!(sum_of_hex(&[0.0]), "0x0p+0");
        assert_eq!(sum_of_hex(&[4096.0]), "0x1p+12");
        assert_eq!(sum_of_hex(&[1.0, 2f64.powi(-60)]), "0x1000000000000001p-60");
    }

    fn sum_of_hex(values: &[f64]) -> String {
        values
            .iter()
            .copied()
            .collect::<ExactSum>()
            .finite_part_hex()
    }

    #[test]
    fn bad_hex_text_is_an_error_naming_it() {
        for (text, reason_part) in [
            ("12", "0x"),
            ("0x12", "exponent"),
            ("0xg1p+0", "hexadecimal"),
            ("0x1p-1075", "2^-1074"),
            ("0x1p+2200", "too large"),
            ("0x1p+1.5", "integer"),
        ] {
            let error = ExactSum::try_from(ExactSumRepr {
                finite_part: text.to_string(),
                positive_infinities: 0,
                negative_infinities: 0,
                nans: 0,
            })
            .expect_err(text);
            let message = error.to_string();
            assert!(
                message.contains(text) && message.contains(reason_part),
                "{message}"
            );
        }
        // Non-canonical but valid spellings are accepted.
        let parsed = parse_hex("-0x0010p-1074").expect("valid");
        assert_eq!(round_to_f64(&parsed), -2f64.powi(-1070));
    }
}
