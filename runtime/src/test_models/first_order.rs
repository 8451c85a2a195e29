//! First-order test systems given directly as `y' = F(t, y)`.

use crate::error::RhsError;
use crate::system::OdeSystem;

/// `y' = -rate · y`, solution `y0 · exp(-rate · t)`.
pub struct ExponentialDecay {
    pub rate: f64,
}

impl ExponentialDecay {
    pub fn exact(&self, y0: f64, t: f64) -> f64 {
        y0 * (-self.rate * t).exp()
    }
}

impl OdeSystem for ExponentialDecay {
    fn n(&self) -> usize {
        1
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = -self.rate * y[0];
        Ok(())
    }
}

/// The Arenstorf orbit: a periodic solution of the planar restricted three-body problem
/// (earth, moon, satellite in the rotating frame), the classic non-stiff test with sharp
/// swing-bys (Hairer, Nørsett & Wanner I, §II.0). `y = [x, y, x', y']`.
pub struct Arenstorf;

impl Arenstorf {
    /// Moon mass over total mass.
    pub const MU: f64 = 0.012277471;
    /// The orbit's period (the published digits, so the constant can be checked against the
    /// literature).
    pub const PERIOD: f64 = 17.065_216_560_157_962_558_891_720_624_9;

    /// The start of the periodic orbit; the solution returns here after [`Arenstorf::PERIOD`].
    #[expect(clippy::excessive_precision, reason = "published digits")]
    pub fn initial_state() -> [f64; 4] {
        [0.994, 0.0, 0.0, -2.001_585_106_379_082_522_405_378_622_24]
    }
}

impl OdeSystem for Arenstorf {
    fn n(&self) -> usize {
        4
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let mu = Self::MU;
        let mu_earth = 1.0 - mu;
        let (x, y_pos, vx, vy) = (y[0], y[1], y[2], y[3]);
        let earth_distance_cubed = ((x + mu).powi(2) + y_pos * y_pos).powf(1.5);
        let moon_distance_cubed = ((x - mu_earth).powi(2) + y_pos * y_pos).powf(1.5);
        dy[0] = vx;
        dy[1] = vy;
        dy[2] = x + 2.0 * vy
            - mu_earth * (x + mu) / earth_distance_cubed
            - mu * (x - mu_earth) / moon_distance_cubed;
        dy[3] = y_pos
            - 2.0 * vx
            - mu_earth * y_pos / earth_distance_cubed
            - mu * y_pos / moon_distance_cubed;
        Ok(())
    }
}
