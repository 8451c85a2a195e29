//! Distribution laws fitted to a per-sample summary known only through its [`ScalarStats`]
//! (the raw values are gone: memory does not grow with the number of samples), ranked by the
//! Kolmogorov–Smirnov distance to the empirical distribution.
//!
//! - Normal: maximum likelihood from the exact sums, mean and sd with denominator `n` (the
//!   MLE; [`ScalarStats::sd`] uses `n - 1`).
//! - Lognormal: maximum likelihood from the exact sums of ln x and (ln x)² (μ, σ of ln x,
//!   denominator `n`); only if every value is > 0.
//! - Weibull: a binned maximum likelihood, each sketch bucket represented by its midpoint with
//!   its count as weight (exact while the sketch is exact, a close approximation once bucket
//!   widths are small against the spread); only if every value is > 0. The shape `k` solves
//!   the profile equation `Σ w x^k ln x / Σ w x^k - 1/k - Σ w ln x / Σ w = 0`, whose left side
//!   increases with `k`, by bisection on ln k (robust, no starting guess), and the scale is
//!   `λ = (Σ w x^k / Σ w)^(1/k)`.
//!
//! KS statistic: `D = sup |F_n - F|` evaluated at the sketch's bucket edges, where the
//! empirical CDF is known exactly (`F_n` at a bucket's upper bound and just below its lower
//! bound). Between buckets both sides are monotone with `F_n` constant, so that covers every
//! gap; only the inside of coarsened buckets is unseen, hence `D` is exact while the sketch
//! is exact and a lower bound of the true `D` otherwise. p-value: the asymptotic Kolmogorov
//! distribution at `(√n + 0.12 + 0.11/√n)·D` (Stephens 1970). With parameters estimated from
//! the same data this p-value is conservative (too large, as Lilliefors showed for the
//! normal): use it to rank and screen laws, not as an exact test.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::sketch::QuantileSketch;
use super::summary::ScalarStats;

/// The laws [`fit_all`] tries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Law {
    /// Parameters `mean`, `sd`.
    Normal,
    /// Parameters `mu`, `sigma` (mean and sd of ln x).
    Lognormal,
    /// Parameters `shape` (k), `scale` (λ): CDF `1 - exp(-(x/λ)^k)`.
    Weibull,
}

impl Law {
    /// Lower-case name, as in reports.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Normal => "normal",
            Law::Lognormal => "lognormal",
            Law::Weibull => "weibull",
        }
    }
}

impl fmt::Display for Law {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(self.name())
    }
}

/// One named parameter of a fitted law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitParameter {
    /// `mean`, `sd`, `mu`, `sigma`, `shape` or `scale`.
    pub name: String,
    /// Its estimate.
    pub value: f64,
}

/// A fitted law and how well it matches the empirical distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// Which law.
    pub law: Law,
    /// Its parameters, in the order listed on [`Law`].
    pub parameters: Vec<FitParameter>,
    /// Kolmogorov–Smirnov distance at the sketch's bucket edges (see the module
    /// documentation).
    pub ks_d: f64,
    /// Asymptotic p-value of `ks_d` (conservative, see the module documentation).
    pub p_value: f64,
}

impl Fit {
    /// The value of parameter `name`, if the law has it.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|parameter| parameter.name == name)
            .map(|parameter| parameter.value)
    }

    /// The same fit for the values expressed in another unit, `x' = x / unit_scale`
    /// (`unit_scale > 0`, e.g. 1000 to report newtons as kilonewtons): location and scale
    /// parameters are divided (normal mean and sd, Weibull scale), the lognormal `mu` is
    /// shifted by `-ln unit_scale`, shapes (`sigma`, Weibull `shape`) stay. The KS distance and
    /// p-value do not change.
    pub fn rescaled(&self, unit_scale: f64) -> Fit {
        let mut fit = self.clone();
        for parameter in &mut fit.parameters {
            match (self.law, parameter.name.as_str()) {
                (Law::Normal, "mean" | "sd") | (Law::Weibull, "scale") => {
                    parameter.value /= unit_scale;
                }
                (Law::Lognormal, "mu") => parameter.value -= libm::log(unit_scale),
                _ => {}
            }
        }
        fit
    }

    /// The fitted CDF at `x` (NaN if the parameters are missing).
    pub fn cdf(&self, x: f64) -> f64 {
        let [first, second] = match self.parameters.as_slice() {
            [first, second] => [first.value, second.value],
            _ => return f64::NAN,
        };
        match self.law {
            Law::Normal => normal_cdf(x, first, second),
            Law::Lognormal => lognormal_cdf(x, first, second),
            Law::Weibull => weibull_cdf(x, first, second),
        }
    }
}

/// Why a law could not be fitted.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    /// Fewer than 2 finite values.
    TooFewValues {
        /// Number of finite values.
        n: u64,
    },
    /// All values equal (or, for the binned Weibull fit, all in one bucket).
    ZeroSpread,
    /// The law needs every value > 0.
    NotAllPositive {
        /// Values > 0.
        n_positive: u64,
        /// All finite values.
        n: u64,
    },
    /// The estimates came out non-finite (e.g. a sum of squares overflowed).
    NonFiniteEstimate {
        /// Which law.
        law: Law,
    },
    /// The Weibull shape equation has no root in `[1e-6, 1e6]`.
    NoConvergence,
}

impl fmt::Display for FitError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitError::TooFewValues { n } => {
                write!(formatter, "a fit needs at least 2 finite values, got {n}")
            }
            FitError::ZeroSpread => write!(formatter, "all values are equal: nothing to fit"),
            FitError::NotAllPositive { n_positive, n } => write!(
                formatter,
                "the law needs positive values, but only {n_positive} of {n} are > 0"
            ),
            FitError::NonFiniteEstimate { law } => {
                write!(formatter, "the {} estimates are not finite", law.name())
            }
            FitError::NoConvergence => write!(
                formatter,
                "no Weibull shape in [1e-6, 1e6] solves the likelihood equation"
            ),
        }
    }
}

impl std::error::Error for FitError {}

/// Every law that applies, best (smallest `ks_d`) first; laws that cannot be fitted are left
/// out (see the individual `fit_*` functions for why).
pub fn fit_all(stats: &ScalarStats) -> Vec<Fit> {
    let mut fits: Vec<Fit> = [fit_normal(stats), fit_lognormal(stats), fit_weibull(stats)]
        .into_iter()
        .filter_map(Result::ok)
        .collect();
    // Stable, so equal distances keep the order normal, lognormal, Weibull.
    fits.sort_by(|a, b| a.ks_d.total_cmp(&b.ks_d));
    fits
}

/// Normal law by maximum likelihood: mean and the standard deviation with denominator `n`.
pub fn fit_normal(stats: &ScalarStats) -> Result<Fit, FitError> {
    let n = stats.n();
    let (Some(mean), Some(sd)) = (stats.mean(), stats.population_sd()) else {
        return Err(FitError::TooFewValues { n });
    };
    if sd == 0.0 {
        return Err(FitError::ZeroSpread);
    }
    if !mean.is_finite() || !sd.is_finite() {
        return Err(FitError::NonFiniteEstimate { law: Law::Normal });
    }
    Ok(finish_fit(
        stats.sketch(),
        Law::Normal,
        [("mean", mean), ("sd", sd)],
    ))
}

/// The number of values, checked to be enough (two) and all positive, as the lognormal and
/// Weibull laws need.
fn positive_values(stats: &ScalarStats) -> Result<u64, FitError> {
    let n = stats.n();
    if n < 2 {
        return Err(FitError::TooFewValues { n });
    }
    if !stats.all_positive() {
        return Err(FitError::NotAllPositive {
            n_positive: stats.n_positive(),
            n,
        });
    }
    Ok(n)
}

/// Lognormal law by maximum likelihood: mean and standard deviation (denominator `n`) of ln x,
/// from the exact log sums. Needs every value > 0.
pub fn fit_lognormal(stats: &ScalarStats) -> Result<Fit, FitError> {
    let n = positive_values(stats)?;
    let (Some(mu), Some(sigma)) = (stats.log_mean(), stats.log_population_sd()) else {
        return Err(FitError::TooFewValues { n });
    };
    if sigma == 0.0 {
        return Err(FitError::ZeroSpread);
    }
    if !mu.is_finite() || !sigma.is_finite() {
        return Err(FitError::NonFiniteEstimate {
            law: Law::Lognormal,
        });
    }
    Ok(finish_fit(
        stats.sketch(),
        Law::Lognormal,
        [("mu", mu), ("sigma", sigma)],
    ))
}

/// Weibull law by binned maximum likelihood over the sketch buckets (see the module
/// documentation). Needs every value > 0.
pub fn fit_weibull(stats: &ScalarStats) -> Result<Fit, FitError> {
    positive_values(stats)?;
    let sketch = stats.sketch();
    // (ln midpoint, weight) per bucket.
    let points: Vec<(f64, f64)> = sketch
        .buckets()
        .map(|bucket| {
            let midpoint = bucket.lower + (bucket.upper - bucket.lower) * 0.5;
            (libm::log(midpoint), bucket.count as f64)
        })
        .collect();
    let total_weight: f64 = points.iter().map(|(_, weight)| weight).sum();
    let mean_log = points.iter().map(|(log, weight)| log * weight).sum::<f64>() / total_weight;
    let max_log = points
        .iter()
        .map(|(log, _)| *log)
        .fold(f64::NEG_INFINITY, f64::max);
    let min_log = points
        .iter()
        .map(|(log, _)| *log)
        .fold(f64::INFINITY, f64::min);
    if max_log.is_nan() || max_log <= min_log {
        return Err(FitError::ZeroSpread);
    }
    // Σ w x^k scaled by x_max^-k, to keep the powers in range.
    let scaled_power_sum = |shape: f64| -> f64 {
        points
            .iter()
            .map(|(log, weight)| weight * libm::exp(shape * (log - max_log)))
            .sum()
    };
    // The profile equation; increasing in the shape.
    let profile = |shape: f64| -> f64 {
        let mut power_sum = 0.0;
        let mut weighted_log_sum = 0.0;
        for (log, weight) in &points {
            let power = weight * libm::exp(shape * (log - max_log));
            power_sum += power;
            weighted_log_sum += power * (log - mean_log);
        }
        weighted_log_sum / power_sum - 1.0 / shape
    };
    let (mut low, mut high) = (1.0f64, 1.0f64);
    while profile(low) > 0.0 {
        low *= 0.5;
        if low < 1e-6 {
            return Err(FitError::NoConvergence);
        }
    }
    while profile(high) < 0.0 {
        high *= 2.0;
        if high > 1e6 {
            return Err(FitError::NoConvergence);
        }
    }
    // Bisection on ln k: from a factor of at most 2^21 to a relative width of ~1e-15 takes
    // about 55 halvings.
    for _ in 0..200 {
        if high / low - 1.0 <= 4.0 * f64::EPSILON {
            break;
        }
        let middle = (low * high).sqrt();
        if middle <= low || middle >= high {
            break;
        }
        if profile(middle) < 0.0 {
            low = middle;
        } else {
            high = middle;
        }
    }
    let shape = (low * high).sqrt();
    let scale = libm::exp(max_log + libm::log(scaled_power_sum(shape) / total_weight) / shape);
    if !shape.is_finite() || !scale.is_finite() {
        return Err(FitError::NonFiniteEstimate { law: Law::Weibull });
    }
    Ok(finish_fit(
        sketch,
        Law::Weibull,
        [("shape", shape), ("scale", scale)],
    ))
}

fn finish_fit(sketch: &QuantileSketch, law: Law, parameters: [(&str, f64); 2]) -> Fit {
    let mut fit = Fit {
        law,
        parameters: parameters
            .iter()
            .map(|(name, value)| FitParameter {
                name: (*name).to_string(),
                value: *value,
            })
            .collect(),
        ks_d: f64::NAN,
        p_value: f64::NAN,
    };
    let ks_d = ks_statistic(sketch, |x| fit.cdf(x));
    fit.ks_d = ks_d;
    fit.p_value = ks_p_value(ks_d, sketch.n());
    fit
}

/// `sup |F_n - F|` over the sketch's bucket edges (see the module documentation); NaN for an
/// empty sketch.
pub fn ks_statistic(sketch: &QuantileSketch, cdf: impl Fn(f64) -> f64) -> f64 {
    let n = sketch.n();
    if n == 0 {
        return f64::NAN;
    }
    let total = n as f64;
    let mut before = 0u64;
    let mut distance = 0.0f64;
    for bucket in sketch.buckets() {
        let after = before + bucket.count;
        let below_lower = before as f64 / total;
        let at_upper = after as f64 / total;
        distance = distance
            .max((cdf(bucket.lower) - below_lower).abs())
            .max((at_upper - cdf(bucket.upper)).abs());
        before = after;
    }
    distance
}

/// Asymptotic p-value of a KS distance `d` from `n` values: `P(K > (√n + 0.12 + 0.11/√n)·d)`
/// (Stephens 1970, as in Numerical Recipes §14.3). NaN when `n = 0` or `d` is NaN.
pub fn ks_p_value(d: f64, n: u64) -> f64 {
    if n == 0 {
        return f64::NAN;
    }
    let root = (n as f64).sqrt();
    kolmogorov_survival((root + 0.12 + 0.11 / root) * d)
}

/// CDF of the Kolmogorov distribution, `P(K ≤ x)`, `K = sup |B(t)|` of a Brownian bridge.
pub fn kolmogorov_cdf(x: f64) -> f64 {
    if x.is_nan() {
        f64::NAN
    } else if x <= 0.0 {
        0.0
    } else if x < 1.0 {
        kolmogorov_cdf_small(x)
    } else {
        1.0 - kolmogorov_survival_large(x)
    }
}

/// `P(K > x)`, accurate also where it is tiny.
pub fn kolmogorov_survival(x: f64) -> f64 {
    if x.is_nan() {
        f64::NAN
    } else if x <= 0.0 {
        1.0
    } else if x < 1.0 {
        1.0 - kolmogorov_cdf_small(x)
    } else {
        kolmogorov_survival_large(x)
    }
}

/// `√(2π)/x · Σ_{k≥1} exp(-(2k-1)²π²/(8x²))`, the form (via Jacobi's theta identity) that
/// converges fast for small x.
fn kolmogorov_cdf_small(x: f64) -> f64 {
    let factor = -std::f64::consts::PI * std::f64::consts::PI / (8.0 * x * x);
    let mut sum = 0.0;
    for k in 1..=50 {
        let odd = f64::from(2 * k - 1);
        let term = libm::exp(factor * odd * odd);
        sum += term;
        if term <= 1e-17 * sum {
            break;
        }
    }
    ((2.0 * std::f64::consts::PI).sqrt() / x * sum).clamp(0.0, 1.0)
}

/// `2 Σ_{k≥1} (-1)^(k-1) exp(-2k²x²)`, Kolmogorov's (1933) series, fast for x ≳ 1.
fn kolmogorov_survival_large(x: f64) -> f64 {
    let mut sum = 0.0;
    let mut sign = 1.0;
    for k in 1..=50 {
        let k = f64::from(k);
        let term = libm::exp(-2.0 * k * k * x * x);
        sum += sign * term;
        if term <= 1e-17 * sum.abs() {
            break;
        }
        sign = -sign;
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

/// Normal CDF `Φ((x - mean)/sd) = erfc(-(x - mean)/(sd √2))/2`.
pub fn normal_cdf(x: f64, mean: f64, sd: f64) -> f64 {
    0.5 * libm::erfc(-(x - mean) / (sd * std::f64::consts::SQRT_2))
}

/// Lognormal CDF `Φ((ln x - mu)/sigma)`, 0 for `x ≤ 0`.
pub fn lognormal_cdf(x: f64, mu: f64, sigma: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    normal_cdf(libm::log(x), mu, sigma)
}

/// Weibull CDF `1 - exp(-(x/scale)^shape)`, 0 for `x ≤ 0`.
pub fn weibull_cdf(x: f64, shape: f64, scale: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    -libm::expm1(-libm::pow(x / scale, shape))
}

#[cfg(test)]
mod tests {
    use super::super::sketch::SketchConfig;
    use super::*;
    use crate::monte_carlo::stats::test_numbers::splitmix64;

    /// Uniform in (0, 1): 53 random bits, shifted off zero.
    fn uniform(state: &mut u64) -> f64 {
        ((splitmix64(state) >> 11) as f64 + 0.5) * 2f64.powi(-53)
    }

    /// Standard normal by Box–Muller (exact transformation, no approximate inverse CDF).
    fn standard_normals(state: &mut u64, n: usize) -> Vec<f64> {
        let mut values = Vec::with_capacity(n + 1);
        while values.len() < n {
            let radius = (-2.0 * libm::log(uniform(state))).sqrt();
            let angle = 2.0 * std::f64::consts::PI * uniform(state);
            values.push(radius * libm::cos(angle));
            values.push(radius * libm::sin(angle));
        }
        values.truncate(n);
        values
    }

    fn stats_of(values: &[f64], max_buckets: usize) -> ScalarStats {
        let config = SketchConfig::new(max_buckets).expect("valid");
        let mut stats = ScalarStats::new(&[], config).expect("valid");
        for value in values {
            stats.add(*value);
        }
        stats
    }

    fn laws(fits: &[Fit]) -> Vec<Law> {
        fits.iter().map(|fit| fit.law).collect()
    }

    #[test]
    fn kolmogorov_distribution_matches_published_values() {
        // Quantiles of the Kolmogorov distribution, 4 decimals (e.g. Smirnov 1948, and the
        // usual KS tables): K_0.5 = 0.8276, K_0.9 = 1.2238, K_0.95 = 1.3581, K_0.99 = 1.6276.
        for (x, probability) in [(0.8276, 0.5), (1.2238, 0.9), (1.3581, 0.95), (1.6276, 0.99)] {
            let cdf = kolmogorov_cdf(x);
            assert!((cdf - probability).abs() < 1e-4, "P(K ≤ {x}) = {cdf}");
        }
        assert!((kolmogorov_cdf(1.36) - 0.95).abs() < 1e-3);
        assert!((kolmogorov_cdf(1.63) - 0.99).abs() < 1e-3);
        // P(K ≤ 1) = 0.7300003283 (both series; the value quoted in the literature is 0.7300).
        assert!((kolmogorov_cdf(1.0) - 0.730_000_328_3).abs() < 1e-9);
        assert!((kolmogorov_cdf_small(1.0) - 0.730_000_328_3).abs() < 1e-9);
        // The two series agree where both converge.
        for step in 0..=40 {
            let x = 0.6 + 0.025 * f64::from(step);
            let difference = kolmogorov_cdf_small(x) - (1.0 - kolmogorov_survival_large(x));
            assert!(difference.abs() < 1e-14, "x = {x}: {difference:e}");
        }
        assert_eq!(kolmogorov_cdf(0.0), 0.0);
        assert_eq!(kolmogorov_survival(0.0), 1.0);
        // Far tail: 2 exp(-2x²) to leading order, not rounded to 0 by 1 - cdf.
        let tail = kolmogorov_survival(6.0);
        assert!(
            (tail / (2.0 * libm::exp(-72.0)) - 1.0).abs() < 1e-12,
            "{tail:e}"
        );
    }

    #[test]
    fn p_value_uses_stephens_correction() {
        let n = 100;
        let d = 0.1;
        let expected = kolmogorov_survival((10.0 + 0.12 + 0.011) * d);
        assert_eq!(ks_p_value(d, n), expected);
        assert!(ks_p_value(d, 0).is_nan());
    }

    #[test]
    fn ks_statistic_is_exact_for_an_exact_sketch() {
        let mut state = 51;
        let values: Vec<f64> = standard_normals(&mut state, 1500);
        let stats = stats_of(&values, 2048);
        assert!(stats.sketch().is_exact());
        let cdf = |x: f64| normal_cdf(x, 0.1, 1.05);
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len() as f64;
        let direct = sorted
            .iter()
            .enumerate()
            .map(|(index, x)| {
                let rank = index as f64;
                ((rank + 1.0) / n - cdf(*x)).max(cdf(*x) - rank / n)
            })
            .fold(0.0, f64::max);
        let from_sketch = ks_statistic(stats.sketch(), cdf);
        assert!(
            (from_sketch - direct).abs() < 1e-15,
            "{from_sketch} vs {direct}"
        );
    }

    #[test]
    fn normal_data_recover_their_parameters_and_rank_first() {
        let mut state = 52;
        let values: Vec<f64> = standard_normals(&mut state, 100_000)
            .into_iter()
            .map(|z| 10.0 + 2.0 * z)
            .collect();
        let stats = stats_of(&values, 2048);
        let fits = fit_all(&stats);
        assert_eq!(fits[0].law, Law::Normal, "{fits:?}");
        let normal = &fits[0];
        // Standard errors: 2/√n = 0.0063 for the mean, 2/√(2n) = 0.0045 for sd; 5 of them.
        assert!((normal.parameter("mean").expect("has mean") - 10.0).abs() < 0.03);
        assert!((normal.parameter("sd").expect("has sd") - 2.0).abs() < 0.025);
        assert!(normal.p_value > 0.01, "{normal:?}");
        assert!(fits[1].p_value < 1e-6, "{fits:?}");
    }

    #[test]
    fn lognormal_data_recover_their_parameters_and_rank_first() {
        let mut state = 53;
        let values: Vec<f64> = standard_normals(&mut state, 100_000)
            .into_iter()
            .map(|z| libm::exp(1.0 + 0.5 * z))
            .collect();
        let stats = stats_of(&values, 2048);
        let fits = fit_all(&stats);
        assert_eq!(laws(&fits)[0], Law::Lognormal, "{fits:?}");
        let lognormal = &fits[0];
        // Standard errors 0.5/√n = 0.0016 (mu), 0.5/√(2n) = 0.0011 (sigma).
        assert!((lognormal.parameter("mu").expect("has mu") - 1.0).abs() < 0.008);
        assert!((lognormal.parameter("sigma").expect("has sigma") - 0.5).abs() < 0.006);
        assert!(lognormal.p_value > 0.01, "{lognormal:?}");
        assert!(fits[1].p_value < 1e-6, "{fits:?}");
    }

    #[test]
    fn weibull_data_recover_their_parameters_and_rank_first() {
        let mut state = 54;
        let (shape, scale) = (1.5, 3.0);
        // Inverse CDF: λ (-ln(1 - u))^(1/k).
        let values: Vec<f64> = (0..100_000)
            .map(|_| scale * libm::pow(-libm::log1p(-uniform(&mut state)), 1.0 / shape))
            .collect();
        let stats = stats_of(&values, 2048);
        assert!(!stats.sketch().is_exact());
        let fits = fit_all(&stats);
        assert_eq!(laws(&fits)[0], Law::Weibull, "{fits:?}");
        let weibull = &fits[0];
        // Asymptotic standard errors: 0.78 k/√n = 0.0037 (shape), 1.05 λ/(k √n) = 0.0067
        // (scale); 5 of them, plus the binning (bucket width ~2^-12 relative).
        assert!((weibull.parameter("shape").expect("has shape") - shape).abs() < 0.02);
        assert!((weibull.parameter("scale").expect("has scale") - scale).abs() < 0.035);
        assert!(weibull.p_value > 0.01, "{weibull:?}");
        assert!(fits[1].p_value < 1e-6, "{fits:?}");
    }

    #[test]
    fn weibull_fit_of_an_exact_sketch_maximizes_the_likelihood() {
        let mut state = 55;
        let values: Vec<f64> = (0..1000)
            .map(|_| 2.0 * libm::pow(-libm::log1p(-uniform(&mut state)), 1.0 / 3.0))
            .collect();
        let stats = stats_of(&values, 2048);
        assert!(stats.sketch().is_exact());
        let fit = fit_weibull(&stats).expect("positive values");
        let (shape, scale) = (
            fit.parameter("shape").expect("has shape"),
            fit.parameter("scale").expect("has scale"),
        );
        // Log-likelihood of the raw values, computed directly.
        let log_likelihood = |k: f64, lambda: f64| -> f64 {
            values
                .iter()
                .map(|x| {
                    libm::log(k / lambda) + (k - 1.0) * libm::log(x / lambda)
                        - libm::pow(x / lambda, k)
                })
                .sum()
        };
        let best = log_likelihood(shape, scale);
        for (dk, dl) in [
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
        ] {
            let other = log_likelihood(shape * (1.0 + 1e-4 * dk), scale * (1.0 + 1e-4 * dl));
            assert!(other < best, "({dk}, {dl}): {other} vs {best}");
        }
        assert!(
            (shape - 3.0).abs() < 0.25 && (scale - 2.0).abs() < 0.05,
            "{fit:?}"
        );
    }

    #[test]
    fn laws_that_do_not_apply_are_skipped() {
        let stats = stats_of(&[-1.0, 0.5, 2.0, 3.0], 2048);
        assert_eq!(laws(&fit_all(&stats)), vec![Law::Normal]);
        assert_eq!(
            fit_weibull(&stats),
            Err(FitError::NotAllPositive {
                n_positive: 3,
                n: 4
            })
        );
        assert_eq!(
            fit_lognormal(&stats).map_err(|error| error.to_string()),
            Err("the law needs positive values, but only 3 of 4 are > 0".to_string())
        );
        let constant = stats_of(&[2.0; 10], 2048);
        assert!(fit_all(&constant).is_empty());
        assert_eq!(fit_normal(&constant), Err(FitError::ZeroSpread));
        assert_eq!(
            fit_normal(&stats_of(&[1.0], 2048)),
            Err(FitError::TooFewValues { n: 1 })
        );
    }

    #[test]
    fn rescaled_fits_describe_the_rescaled_values() {
        let mut state = 56;
        let values: Vec<f64> = standard_normals(&mut state, 20_000)
            .into_iter()
            .map(|z| libm::exp(8.0 + 0.4 * z))
            .collect();
        // A power of two, so that the sketch buckets of the rescaled values are the rescaled
        // buckets and even the binned Weibull fit must agree to rounding.
        let unit_scale = 1024.0;
        let rescaled_values: Vec<f64> = values.iter().map(|x| x / unit_scale).collect();
        let fits = fit_all(&stats_of(&values, 2048));
        let direct = fit_all(&stats_of(&rescaled_values, 2048));
        assert_eq!(fits.len(), 3);
        for (fit, expected) in fits.iter().zip(&direct) {
            let rescaled = fit.rescaled(unit_scale);
            assert_eq!(rescaled.law, expected.law);
            assert_eq!(rescaled.ks_d, fit.ks_d);
            for (parameter, expected) in rescaled.parameters.iter().zip(&expected.parameters) {
                assert_eq!(parameter.name, expected.name);
                let tolerance = 1e-12 * expected.value.abs().max(1.0);
                assert!(
                    (parameter.value - expected.value).abs() < tolerance,
                    "{} {}: {} vs {}",
                    fit.law,
                    parameter.name,
                    parameter.value,
                    expected.value
                );
            }
        }
    }

    #[test]
    fn cdfs_match_closed_forms() {
        assert!((normal_cdf(1.959_963_984_540_054, 0.0, 1.0) - 0.975).abs() < 1e-15);
        assert!((normal_cdf(12.0, 10.0, 2.0) - 0.841_344_746_068_542_9).abs() < 1e-15);
        assert!((lognormal_cdf(std::f64::consts::E, 1.0, 0.3) - 0.5).abs() < 1e-15);
        assert_eq!(lognormal_cdf(-1.0, 0.0, 1.0), 0.0);
        // F(λ) = 1 - 1/e for every shape.
        assert!((weibull_cdf(3.0, 1.7, 3.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        assert_eq!(weibull_cdf(0.0, 2.0, 1.0), 0.0);
    }
}
