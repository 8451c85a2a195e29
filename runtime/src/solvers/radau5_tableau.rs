//! Constants of the 3-stage Radau IIA method of order 5, in the form RADAU5 uses them.
//!
//! The Runge–Kutta matrix `A` is not used directly: the simplified Newton iteration works in
//! the eigenbasis of `A⁻¹`, which has one real eigenvalue `1/γ` ([`U1`]) and a complex pair
//! `α ± iβ` ([`ALPHA`], [`BETA`]), with `T⁻¹ A⁻¹ T = [[1/γ, 0, 0], [0, α, -β], [0, β, α]]`.
//! So one `3n × 3n` system becomes a real `n × n` and a complex `n × n` one.
//!
//! Source: Hairer & Wanner, *Solving Ordinary Differential Equations II*, 2nd ed., §IV.8, and
//! their RADAU5 code (the digits of `T` and `T⁻¹` are RADAU5's). The tests below check every
//! constant against its closed form and `T` against `A`.

#![expect(
    clippy::excessive_precision,
    reason = "the published digits, so the constants can be checked against the literature"
)]

/// Nodes `c1 = (4 - √6)/10`, `c2 = (4 + √6)/10` (`c3 = 1`).
pub(super) const C1: f64 = 0.155_051_025_721_682_190_180_271_592_529;
pub(super) const C2: f64 = 0.644_948_974_278_317_809_819_728_407_471;
pub(super) const C1_MINUS_1: f64 = C1 - 1.0;
pub(super) const C2_MINUS_1: f64 = C2 - 1.0;
pub(super) const C1_MINUS_C2: f64 = C1 - C2;

/// Weights of the embedded error estimate: `err = (I - hγJ)⁻¹ [γ h f(y0) + Σ dd_i z_i / …]`
/// in RADAU5's scaling (`dd1 = -(13 + 7√6)/3`, `dd2 = (-13 + 7√6)/3`, `dd3 = -1/3`).
pub(super) const DD1: f64 = -10.048_809_399_827_415_562_460_329_507_6;
pub(super) const DD2: f64 = 1.382_142_733_160_748_895_793_662_840_98;
pub(super) const DD3: f64 = -1.0 / 3.0;

/// The real eigenvalue `1/γ` of `A⁻¹`: `30 / (6 + 81^(1/3) - 9^(1/3))`.
pub(super) const U1: f64 = 3.637_834_252_744_495_732_208_418_513_58;
/// The complex eigenvalues `α ± iβ` of `A⁻¹`.
pub(super) const ALPHA: f64 = 2.681_082_873_627_752_133_895_790_743_21;
pub(super) const BETA: f64 = 3.050_430_199_247_410_569_426_377_624_79;

/// `T` (row-major; `T32 = 1`, `T33 = 0`).
pub(super) const T11: f64 = 9.123_239_487_089_294_279_2e-2;
pub(super) const T12: f64 = -0.141_255_295_020_954_208_43;
pub(super) const T13: f64 = -3.002_919_410_514_742_449_2e-2;
pub(super) const T21: f64 = 0.241_717_932_707_107_018_96;
pub(super) const T22: f64 = 0.204_129_352_293_799_931_99;
pub(super) const T23: f64 = 0.382_942_112_757_261_937_79;
pub(super) const T31: f64 = 0.966_048_182_615_092_936_19;

/// `T⁻¹` (row-major).
pub(super) const TI11: f64 = 4.325_579_890_063_155_351;
pub(super) const TI12: f64 = 0.339_199_251_815_809_869_54;
pub(super) const TI13: f64 = 0.541_770_539_935_874_871_19;
pub(super) const TI21: f64 = -4.178_718_591_551_904_727_3;
pub(super) const TI22: f64 = -0.327_682_820_761_062_387_08;
pub(super) const TI23: f64 = 0.476_623_554_500_550_451_96;
pub(super) const TI31: f64 = -0.502_872_634_945_786_875_95;
pub(super) const TI32: f64 = 2.571_926_949_855_605_429_2;
pub(super) const TI33: f64 = -0.596_039_204_828_224_924_97;

#[cfg(test)]
mod tests {
    use super::*;

    const T: [[f64; 3]; 3] = [[T11, T12, T13], [T21, T22, T23], [T31, 1.0, 0.0]];
    const TI: [[f64; 3]; 3] = [[TI11, TI12, TI13], [TI21, TI22, TI23], [TI31, TI32, TI33]];

    fn product(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut out = [[0.0; 3]; 3];
        for (row, out_row) in out.iter_mut().enumerate() {
            for (col, entry) in out_row.iter_mut().enumerate() {
                *entry = (0..3).map(|k| a[row][k] * b[k][col]).sum();
            }
        }
        out
    }

    /// The Radau IIA matrix in closed form (Hairer & Wanner II, Table IV.5.6).
    fn radau_iia_matrix() -> [[f64; 3]; 3] {
        let s6 = 6.0_f64.sqrt();
        [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ]
    }

    #[test]
    fn constants_match_their_closed_forms() {
        let s6 = 6.0_f64.sqrt();
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0);
        assert!(close(C1, (4.0 - s6) / 10.0));
        assert!(close(C2, (4.0 + s6) / 10.0));
        assert!(close(DD1, -(13.0 + 7.0 * s6) / 3.0));
        assert!(close(DD2, (-13.0 + 7.0 * s6) / 3.0));
        let (cbrt81, cbrt9) = (81.0_f64.cbrt(), 9.0_f64.cbrt());
        assert!(close(U1, 30.0 / (6.0 + cbrt81 - cbrt9)));
        let alpha = (12.0 - cbrt81 + cbrt9) / 60.0;
        let beta = (cbrt81 + cbrt9) * 3.0_f64.sqrt() / 60.0;
        let norm = alpha * alpha + beta * beta;
        assert!(close(ALPHA, alpha / norm));
        assert!(close(BETA, beta / norm));
    }

    #[test]
    fn t_inverse_is_the_inverse_of_t() {
        let identity = product(&T, &TI);
        for (row, entries) in identity.iter().enumerate() {
            for (col, &value) in entries.iter().enumerate() {
                let expected = if row == col { 1.0 } else { 0.0 };
                assert!((value - expected).abs() < 1e-15, "({row}, {col}): {value}");
            }
        }
    }

    /// `A T = T Λ⁻¹` with `Λ = [[1/γ, 0, 0], [0, α, -β], [0, β, α]]` the block form of `A⁻¹`,
    /// i.e. `T⁻¹ A⁻¹ T = Λ`: checked as `T⁻¹ A T = Λ⁻¹` against `A` in closed form.
    #[test]
    fn t_block_diagonalises_the_inverse_of_a() {
        let a = radau_iia_matrix();
        let block = product(&TI, &product(&a, &T));
        let norm = ALPHA * ALPHA + BETA * BETA;
        let expected = [
            [1.0 / U1, 0.0, 0.0],
            [0.0, ALPHA / norm, BETA / norm],
            [0.0, -BETA / norm, ALPHA / norm],
        ];
        for row in 0..3 {
            for col in 0..3 {
                let difference = (block[row][col] - expected[row][col]).abs();
                assert!(difference < 1e-14, "({row}, {col}): {}", block[row][col]);
            }
        }
    }
}
