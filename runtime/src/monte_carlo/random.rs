//! One random stream per Monte-Carlo sample, derived from the run's seed and the sample's
//! index alone, so that sample `i` draws the same numbers whichever thread runs it and
//! whichever machine runs its shard.
//!
//! The derivation is part of the reproducibility contract (results files state it through
//! [`stream_description`]), so here it is exactly:
//!
//! 1. The key: four successive outputs of SplitMix64 (Steele, Lea and Flood 2014; Vigna's
//!    reference `splitmix64.c`) started from the state `seed`, each written as 8
//!    little-endian bytes, in order, giving the 32-byte ChaCha key. SplitMix64 spreads seeds
//!    that differ in a few bits (0, 1, 2, ...) over unrelated keys.
//! 2. The generator: ChaCha8 (Bernstein 2008, 8 rounds) in the original layout with a 64-bit
//!    block counter (state words 12 and 13) and a 64-bit stream id (words 14 and 15), as the
//!    `chacha20` crate's `ChaCha8Rng` implements it; the stream id is the sample index and
//!    the counter starts at 0.
//! 3. Each 64-bit output joins two consecutive 32-bit keystream words, the first one as the
//!    low half; a uniform is made from one 64-bit output by [`uniform_from_bits`].
//!
//! Why ChaCha with the sample index as the stream id: every block of the keystream is
//! ChaCha applied to (key, counter, stream id), so two samples' streams are outputs of the
//! same keyed permutation at distinct inputs. They cannot overlap (a stream would have to
//! run through 2^64 blocks, 2^70 bytes, to reach another's inputs, and it cannot even then:
//! the stream id is never incremented), and they are independent as far as any statistical
//! test can tell, because telling them apart would break ChaCha8 as a pseudo-random
//! function (the best known attacks reach 7 rounds; ChaCha8 also passes TestU01's BigCrush
//! and PractRand). No state is shared between samples, so the split of samples over threads
//! or shards cannot change any number drawn.

use chacha20::ChaCha8Rng;
use chacha20::rand_core::{Rng, SeedableRng};

use crate::monte_carlo::distribution::{Distribution, standard_normal_quantile};

/// The derivation of the per-sample streams, in one line for results files.
pub fn stream_description() -> &'static str {
    "ChaCha8 (64-bit counter from 0, 64-bit stream id = sample index), \
     key = 4 x SplitMix64(seed) little-endian; \
     u = (next_u64 >> 11) * 2^-53, 0 replaced by 2^-54; draws by inverse cdf"
}

/// The random stream of one sample: uniforms, standard normals and draws from laws, in the
/// order they are asked for.
///
/// Not `Clone`: a copy would repeat the sample's numbers, which is never wanted (make a new
/// stream with the same seed and index to replay a sample).
#[derive(Debug)]
pub struct SampleStream {
    generator: ChaCha8Rng,
    seed: u64,
    sample_index: u64,
}

impl SampleStream {
    /// The stream of sample `sample_index` of the run seeded with `seed` (derivation in the
    /// module documentation).
    pub fn new(seed: u64, sample_index: u64) -> Self {
        let mut generator = ChaCha8Rng::from_seed(key_from_seed(seed));
        generator.set_stream(sample_index);
        Self {
            generator,
            seed,
            sample_index,
        }
    }

    /// The run's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The sample's index, the stream id.
    pub fn sample_index(&self) -> u64 {
        self.sample_index
    }

    /// The next 64 random bits.
    pub fn next_bits(&mut self) -> u64 {
        self.generator.next_u64()
    }

    /// The next uniform, strictly inside (0, 1), from 53 random bits
    /// ([`uniform_from_bits`] of the next 64-bit output).
    pub fn uniform(&mut self) -> f64 {
        uniform_from_bits(self.next_bits())
    }

    /// The next standard normal: the normal quantile of one uniform.
    pub fn standard_normal(&mut self) -> f64 {
        standard_normal_quantile(self.uniform())
    }

    /// The next draw from `law`: its quantile at one uniform.
    pub fn draw(&mut self, law: &Distribution) -> f64 {
        law.sample(self.uniform())
    }
}

/// The uniform made from one 64-bit output: its top 53 bits `k` give `k 2^-53`, and `k = 0`
/// gives `2^-54` instead of 0.
///
/// The result is in `[2^-54, 1 - 2^-53]`, never 0 or 1 (so every quantile is finite), each
/// value a multiple of `2^-53` exactly representable; the replaced 0 moves a probability of
/// `2^-53` by half a grid step, a bias far below anything a Monte-Carlo run can resolve, and
/// keeps the stream layout fixed at one 64-bit output per uniform (no rejection).
pub fn uniform_from_bits(bits: u64) -> f64 {
    const GRID: f64 = 1.0 / 9_007_199_254_740_992.0; // 2^-53
    let k = bits >> 11;
    if k == 0 { 0.5 * GRID } else { k as f64 * GRID }
}

/// SplitMix64's output function, one step from `state` (which it advances).
fn split_mix_64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The 32-byte ChaCha key of a seed: four SplitMix64 outputs, little-endian, in order.
fn key_from_seed(seed: u64) -> [u8; 32] {
    let mut state = seed;
    let mut key = [0u8; 32];
    for chunk in key.chunks_exact_mut(8) {
        chunk.copy_from_slice(&split_mix_64(&mut state).to_le_bytes());
    }
    key
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_mix_64_matches_the_reference_outputs() {
        // Vigna's splitmix64.c from state 0, and from 1234567.
        let mut state = 0;
        let from_zero: Vec<u64> = (0..4).map(|_| split_mix_64(&mut state)).collect();
        assert_eq!(
            from_zero,
            [
                0xE220_A839_7B1D_CDAF,
                0x6E78_9E6A_A1B9_65F4,
                0x06C4_5D18_8009_454F,
                0xF88B_B8A8_724C_81EC
            ]
        );
        let mut state = 1_234_567;
        let from_other: Vec<u64> = (0..3).map(|_| split_mix_64(&mut state)).collect();
        assert_eq!(
            from_other,
            [
                6_457_827_717_110_365_317,
                3_203_168_211_198_807_973,
                9_817_491_932_198_370_423
            ]
        );
    }

    #[test]
    fn key_is_the_split_mix_outputs_little_endian() {
        let key = key_from_seed(0);
        assert_eq!(&key[..8], &0xE220_A839_7B1D_CDAF_u64.to_le_bytes());
        assert_eq!(&key[24..], &0xF88B_B8A8_724C_81EC_u64.to_le_bytes());
    }
}
