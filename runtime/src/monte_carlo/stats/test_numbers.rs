//! Deterministic pseudo-random numbers for the statistics' tests: SplitMix64 (Vigna), so
//! every test draws the same values on every run and machine.

/// The next output of SplitMix64 with state `state`.
pub(crate) fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Uniform in [0, 1) with 53 random bits.
pub(crate) fn uniform(state: &mut u64) -> f64 {
    (splitmix64(state) >> 11) as f64 * 2f64.powi(-53)
}

/// Uniform in `0..bound` (`bound > 0`; the modulo bias is immaterial for tests).
pub(crate) fn below(state: &mut u64, bound: usize) -> usize {
    (splitmix64(state) % bound as u64) as usize
}
