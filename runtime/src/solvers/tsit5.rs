//! Tsitouras 5(4): a 7-stage FSAL pair of order 5 with an embedded 4th-order estimate, whose
//! coefficients satisfy only the first column simplifying assumption and so leave room to
//! make the principal error smaller than Dormand–Prince 5(4)'s; with the same cost per step
//! (six evaluations) it usually takes fewer steps for the same accuracy. Its dense output is
//! Tsitouras's 4th-order continuous extension over the seven stages.
//!
//! Coefficients: Ch. Tsitouras, "Runge–Kutta pairs of order 5(4) satisfying only the first
//! column simplifying assumption", *Computers & Mathematics with Applications* 62 (2011)
//! 770–775, Table 1 and the interpolant of §3, at the 16 significant digits published. The
//! first column is `a_i1 = c_i - Σ_{j>1} a_ij` (the assumption the pair is built on); the
//! tests check the order conditions of these numbers rather than trusting the transcription.
#![expect(
    clippy::excessive_precision,
    reason = "published digits, kept verbatim for proof-reading"
)]

use super::control::Gains;
use super::explicit_rk::{Pair, explicit_pair};

const C2: f64 = 0.161;
const C3: f64 = 0.327;
const C4: f64 = 0.9;
const C5: f64 = 0.9800255409045097;

const A32: f64 = 0.3354806554923570;
const A42: f64 = -6.359448489975075;
const A43: f64 = 4.362295432869581;
const A52: f64 = -11.74888356406283;
const A53: f64 = 7.495539342889836;
const A54: f64 = -0.09249506636175525;
const A62: f64 = -12.92096931784711;
const A63: f64 = 8.159367898576159;
const A64: f64 = -0.07158497328140100;
const A65: f64 = -0.02826905039406838;

const B1: f64 = 0.09646076681806523;
const B2: f64 = 0.01;
const B3: f64 = 0.4798896504144996;
const B4: f64 = 1.379008574103742;
const B5: f64 = -3.290069515436081;
const B6: f64 = 2.324710524099774;

/// The pair's tableau.
pub(crate) struct Tsitouras54;

impl Pair for Tsitouras54 {
    const NAME: &'static str = "tsit5";
    const ORDER: u32 = 5;
    /// DOPRI5's PI controller: both estimates are of order 4.
    const GAINS: Gains = Gains {
        safety: 0.9,
        exponent: 1.0 / 5.0 - 0.75 * 0.04,
        beta: 0.04,
        max_growth: 10.0,
        min_factor: 0.2,
    };
    const N_STAGES: usize = 6;
    const NODES: &'static [f64] = &[0.0, C2, C3, C4, C5, 1.0, 1.0];
    const COUPLING: &'static [&'static [f64]] = &[
        &[],
        &[C2],
        &[C3 - A32, A32],
        &[C4 - (A42 + A43), A42, A43],
        &[C5 - (A52 + A53 + A54), A52, A53, A54],
        &[1.0 - (A62 + A63 + A64 + A65), A62, A63, A64, A65],
        &[B1, B2, B3, B4, B5, B6],
    ];
    const WEIGHTS: &'static [f64] = &[B1, B2, B3, B4, B5, B6];
    const ERROR_WEIGHTS: &'static [f64] = &[
        -0.001780011052225777,
        -0.0008164344596567469,
        0.007880878010261995,
        -0.1447110071732629,
        0.5823571654525552,
        -0.45808210592918697,
        1.0 / 66.0,
    ];

    fn dense_weights(theta: f64, weights: &mut [f64]) {
        let t = theta;
        let t2 = t * t;
        weights[0] = -1.0530884977290216
            * t
            * (t - 1.3299890189751412)
            * (t2 - 1.4364028541716351 * t + 0.7139816917074209);
        weights[1] = 0.1017 * t2 * (t2 - 2.1966568338249754 * t + 1.2949852507374631);
        weights[2] =
            2.490627285651252793 * t2 * (t2 - 2.38535645472061657 * t + 1.57803468208092486);
        weights[3] =
            -16.54810288924490272 * (t - 1.21712927295533244) * (t - 0.61620406037800089) * t2;
        weights[4] =
            47.37952196281928122 * (t - 1.203071208372362603) * (t - 0.658047292653547382) * t2;
        weights[5] = -34.87065786149660974 * (t - 1.2) * (t - 0.666666666666666667) * t2;
        weights[6] = 2.5 * (t - 1.0) * (t - 0.6) * t2;
    }
}

explicit_pair!(
    /// The Tsitouras 5(4) stepper (see the module doc). Keeps its buffers between
    /// integrations; steps do not allocate.
    Tsit5,
    Tsitouras54
);
