//! Stiff first-order systems with exact Jacobians, for the implicit solver's tests and benches.
//!
//! Robertson, HIRES and Van der Pol are the problems of the Bari test set for IVP solvers
//! (Mazzia, Magherini et al., "Test Set for IVP Solvers", University of Bari, release 2.4,
//! 2008: `rober.f`, `hires.f`, `vdpol.f`), with their initial values, end times and the
//! reference solutions published there (computed with RADAU5 at tolerances near 1e-18).
//! [`StiffLinear`] and [`ProtheroRobinson`] have closed-form solutions.

use crate::error::RhsError;
use crate::system::OdeSystem;

/// Robertson's chemical kinetics (three species, rate constants 0.04, 1e4, 3e7), on
/// `[0, 1e11]` from `y0 = (1, 0, 0)`.
pub struct Robertson;

impl Robertson {
    pub const Y0: [f64; 3] = [1.0, 0.0, 0.0];
    pub const T_END: f64 = 1e11;
    /// The test set's reference solution at `t = 1e11`.
    pub const REFERENCE: [f64; 3] = [
        0.208_334_014_970_125_5e-7,
        0.833_336_077_033_471_3e-13,
        0.999_999_979_166_505,
    ];
}

impl OdeSystem for Robertson {
    fn n(&self) -> usize {
        3
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let (fast, slow) = (3e7 * y[1] * y[1], 1e4 * y[1] * y[2]);
        dy[0] = -0.04 * y[0] + slow;
        dy[1] = 0.04 * y[0] - slow - fast;
        dy[2] = fast;
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        jac.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        Ok(())
    }
}

/// HIRES: the "high irradiance response" of plant morphogenesis (Schäfer 1975), eight
/// reactions, on `[0, 321.8122]`.
pub struct Hires;

impl Hires {
    pub const Y0: [f64; 8] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057];
    pub const T_END: f64 = 321.8122;
    /// The test set's reference solution at `t = 321.8122`.
    pub const REFERENCE: [f64; 8] = [
        0.737_131_257_332_566_8e-3,
        0.144_248_572_631_618_5e-3,
        0.588_872_974_096_757_5e-4,
        0.117_565_134_328_314_9e-2,
        0.238_635_619_883_133_1e-2,
        0.623_896_825_274_279_6e-2,
        0.284_999_839_518_576_9e-2,
        0.285_000_160_481_423_1e-2,
    ];
}

impl OdeSystem for Hires {
    fn n(&self) -> usize {
        8
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
        dy[1] = 1.71 * y[0] - 8.75 * y[1];
        dy[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
        dy[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
        dy[4] = -1.745 * y[4] + 0.43 * (y[5] + y[6]);
        dy[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
        dy[6] = 280.0 * y[5] * y[7] - 1.81 * y[6];
        dy[7] = -dy[6];
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        jac.fill(0.0);
        let mut set = |row: usize, col: usize, value: f64| jac[row * 8 + col] = value;
        set(0, 0, -1.71);
        set(0, 1, 0.43);
        set(0, 2, 8.32);
        set(1, 0, 1.71);
        set(1, 1, -8.75);
        set(2, 2, -10.03);
        set(2, 3, 0.43);
        set(2, 4, 0.035);
        set(3, 1, 8.32);
        set(3, 2, 1.71);
        set(3, 3, -1.12);
        set(4, 4, -1.745);
        set(4, 5, 0.43);
        set(4, 6, 0.43);
        set(5, 3, 0.69);
        set(5, 4, 1.71);
        set(5, 5, -280.0 * y[7] - 0.43);
        set(5, 6, 0.69);
        set(5, 7, -280.0 * y[5]);
        set(6, 5, 280.0 * y[7]);
        set(6, 6, -1.81);
        set(6, 7, 280.0 * y[5]);
        set(7, 5, -280.0 * y[7]);
        set(7, 6, 1.81);
        set(7, 7, -280.0 * y[5]);
        Ok(())
    }
}

/// Van der Pol's oscillator in the test set's scaled form
/// `y1' = y2, y2' = ((1 - y1²) y2 - y1) / ε`, from `(2, 0)` on `[0, 2]`; `ε = 1e-6` is the
/// test set's (very stiff) case.
pub struct VanDerPol {
    pub epsilon: f64,
}

impl VanDerPol {
    pub const Y0: [f64; 2] = [2.0, 0.0];
    pub const T_END: f64 = 2.0;
    /// The test set's reference solution at `t = 2` for `ε = 1e-6`.
    pub const REFERENCE: [f64; 2] = [0.170_616_773_217_048_3e1, -0.892_809_701_024_797_5];
}

impl OdeSystem for VanDerPol {
    fn n(&self) -> usize {
        2
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.epsilon;
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, _t: f64, y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        jac.copy_from_slice(&[
            0.0,
            1.0,
            (-2.0 * y[0] * y[1] - 1.0) / self.epsilon,
            (1.0 - y[0] * y[0]) / self.epsilon,
        ]);
        Ok(())
    }
}

/// `y' = A y` with `A = P diag(-slow, -fast) P`, `P = [[1, 1], [1, -1]] / √2` (orthogonal and
/// symmetric): two decoupled modes, stiff when `fast ≫ slow`, solution
/// `P diag(e^{-slow t}, e^{-fast t}) P y0`.
pub struct StiffLinear {
    pub slow: f64,
    pub fast: f64,
}

impl StiffLinear {
    fn matrix(&self) -> [f64; 4] {
        let (sum, difference) = (self.slow + self.fast, self.fast - self.slow);
        [-0.5 * sum, 0.5 * difference, 0.5 * difference, -0.5 * sum]
    }

    /// The solution at `t` from `y0`.
    pub fn exact(&self, y0: [f64; 2], t: f64) -> [f64; 2] {
        let modes = [
            (y0[0] + y0[1]) * 0.5 * (-self.slow * t).exp(),
            (y0[0] - y0[1]) * 0.5 * (-self.fast * t).exp(),
        ];
        [modes[0] + modes[1], modes[0] - modes[1]]
    }
}

impl OdeSystem for StiffLinear {
    fn n(&self) -> usize {
        2
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let a = self.matrix();
        dy[0] = a[0] * y[0] + a[1] * y[1];
        dy[1] = a[2] * y[0] + a[3] * y[1];
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, _t: f64, _y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        jac.copy_from_slice(&self.matrix());
        Ok(())
    }
}

/// Prothero–Robinson's problem `y' = λ (y - sin t) + cos t`, solution `sin t` from
/// `y(0) = 0` for every `λ` (stiff for `λ ≪ 0`): non-autonomous, with the exact solution at
/// every time, for stage times and dense output.
pub struct ProtheroRobinson {
    pub lambda: f64,
}

impl OdeSystem for ProtheroRobinson {
    fn n(&self) -> usize {
        1
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = self.lambda * (y[0] - t.sin()) + t.cos();
        Ok(())
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(&mut self, _t: f64, _y: &[f64], jac: &mut [f64]) -> Result<(), RhsError> {
        jac[0] = self.lambda;
        Ok(())
    }
}
