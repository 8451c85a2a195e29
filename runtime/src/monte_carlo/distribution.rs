//! The distribution laws of random model parameters, in SI, as the compiler hands them over
//! (`param m_cargo: kg ~ normal(300 kg, 30 kg);` becomes `Distribution::Normal { mean: 300.0,
//! sd: 30.0 }`).
//!
//! Every law is sampled by inverse-CDF sampling: one uniform `u` in (0, 1) per draw,
//! `x = quantile(u)`. That keeps the layout of a sample's random stream trivial (one uniform
//! per drawn value, whatever the law), makes a truncated law exact (the uniform is mapped into
//! the truncation interval's share of the base law), and lets correlated normal factors reuse
//! the same machinery. All transcendental functions come from `libm`, so a sampled value has
//! the same bits on every platform.
//!
//! Two numerical choices matter and are spelled out where they are made:
//! - The normal quantile is Wichura's AS 241 (PPND16), relative accuracy about 1e-16, and the
//!   normal cdf is `libm::erfc`, accurate in both tails.
//! - Every continuous law also has an accurate survival function and inverse survival
//!   function, and the internal quantile takes `u` together with `1 - u`; whichever of the two
//!   is smaller is used. This is what lets `Truncated(Normal(0, 1), 8, 9)` (probability
//!   6.2e-16) sample correctly: its cdf values are all `1 - 6e-16`, unusable, while its
//!   survival values are accurate to the last bits.
//!
//! The lists of [`Distribution::Discrete`] and [`Distribution::Empirical`] may come in any
//! order (the compiler passes them as the model author wrote them). The methods work on the
//! values in increasing order; for a list that is not sorted they sort a copy on every call,
//! which gives the same bits as sorting once with [`Distribution::sorted`], only slower.

use std::borrow::Cow;
use std::f64::consts::{FRAC_PI_2, SQRT_2};
use std::fmt;

use serde::{Deserialize, Serialize};

/// The smallest probability that the truncation interval of [`Distribution::Truncated`] may
/// hold under its base law.
///
/// The check is against zero in practice, not against "unlikely": the cdf and survival
/// functions used here are accurate relative to their value down to about 1e-300 (beyond
/// that `erfc` underflows into subnormal numbers and loses digits), so any interval holding
/// more than this is sampled correctly, however far in the tail, e.g. `[8, 9]` for a standard
/// normal (6.2e-16). An interval holding less is almost surely a mistake (a bound in the wrong
/// unit, swapped signs) and could not be sampled meaningfully.
pub const MIN_TRUNCATED_MASS: f64 = 1e-300;

/// A distribution law of a random parameter, with its arguments in SI.
///
/// Build it, then [`validate`](Distribution::validate) it once: the other methods assume a
/// valid law (they do not panic on an invalid one, but their results are meaningless, and
/// [`mean`](Distribution::mean) and [`sd`](Distribution::sd) return NaN).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum Distribution {
    /// The normal law with the given mean and standard deviation (`sd > 0`).
    Normal {
        /// The mean, in the parameter's SI unit.
        mean: f64,
        /// The standard deviation, in the parameter's SI unit, > 0.
        sd: f64,
    },
    /// The lognormal law: `ln X` is normal with mean `ln median` and standard deviation
    /// `sigma`.
    #[serde(rename = "lognormal")]
    LogNormal {
        /// The median `exp(mu)`, > 0, in the parameter's SI unit.
        median: f64,
        /// The standard deviation of `ln X`, dimensionless, > 0.
        sigma: f64,
    },
    /// The uniform law on `[lo, hi]`.
    Uniform {
        /// The lower bound.
        lo: f64,
        /// The upper bound, > `lo`.
        hi: f64,
    },
    /// The triangular law on `[lo, hi]` with its peak at `mode`.
    Triangular {
        /// The lower bound.
        lo: f64,
        /// The most likely value, `lo <= mode <= hi`.
        mode: f64,
        /// The upper bound, > `lo`.
        hi: f64,
    },
    /// The Weibull law, `P(X > x) = exp(-(x / scale)^shape)` for `x >= 0`.
    Weibull {
        /// The scale, > 0, in the parameter's SI unit.
        scale: f64,
        /// The shape, dimensionless, > 0 (1 is the exponential law).
        shape: f64,
    },
    /// A finite list of values, value `k` drawn with probability `weights[k] / sum(weights)`.
    ///
    /// The values may come in any order and may repeat (the weights of equal values add up).
    Discrete {
        /// The possible values, in the parameter's SI unit.
        values: Vec<f64>,
        /// One weight per value, >= 0, with a positive sum; normalised internally.
        weights: Vec<f64>,
    },
    /// The law of a list of observations, sampled through the piecewise-linear interpolated
    /// empirical quantile function.
    ///
    /// With the observations sorted, `x_0 <= ... <= x_{n-1}`, and `h = u (n - 1)`,
    /// `k = floor(h)`, the quantile is
    ///
    /// `Q(u) = x_k + (h - k) (x_{k+1} - x_k)`,
    ///
    /// the definition 7 of Hyndman and Fan (1996), R's default: `Q(0) = x_0`,
    /// `Q(1) = x_{n-1}`, and each gap between neighbouring observations holds probability
    /// `1 / (n - 1)`, spread uniformly over it. The cdf is the inverse of `Q`: piecewise linear,
    /// with a jump at tied observations. A single observation is a constant.
    Empirical {
        /// The observations, in any order, in the parameter's SI unit.
        values: Vec<f64>,
    },
    /// The base law conditioned on `lo < X <= hi` (the same as `lo <= X <= hi` for a
    /// continuous law). The bounds may be infinite (`lo = -inf` truncates above only).
    ///
    /// Sampled exactly: `u` is mapped into the base law's probability of the interval.
    Truncated {
        /// The law being truncated: normal, lognormal, uniform, triangular, Weibull or
        /// empirical.
        base: Box<Distribution>,
        /// The lower bound (may be `-inf`).
        lo: f64,
        /// The upper bound, > `lo` (may be `+inf`).
        hi: f64,
    },
}

/// Why a [`Distribution`] is not valid. The messages name the argument, not its place in the
/// source: the compiler attaches the span.
#[derive(Clone, Debug, PartialEq)]
pub enum DistributionError {
    /// A scalar argument is NaN or infinite.
    NotFinite {
        /// The argument, as a phrase ("the standard deviation").
        argument: &'static str,
        /// Its value.
        value: f64,
    },
    /// A scale-like argument (standard deviation, sigma, median, scale, shape) is not > 0.
    NotPositive {
        /// The argument, as a phrase ("the standard deviation").
        argument: &'static str,
        /// Its value.
        value: f64,
    },
    /// The lower bound of a uniform or triangular law is not below its upper bound.
    BoundsNotOrdered {
        /// The lower bound.
        lo: f64,
        /// The upper bound.
        hi: f64,
    },
    /// `hi - lo` overflows, so the law cannot be sampled.
    BoundsTooFarApart {
        /// The lower bound.
        lo: f64,
        /// The upper bound.
        hi: f64,
    },
    /// The mode of a triangular law is outside `[lo, hi]`.
    ModeOutsideBounds {
        /// The lower bound.
        lo: f64,
        /// The mode.
        mode: f64,
        /// The upper bound.
        hi: f64,
    },
    /// A list (the values of a discrete law, the observations of an empirical one) is empty.
    EmptyList {
        /// The list, as a phrase ("values").
        list: &'static str,
    },
    /// A discrete law has not one weight per value.
    WeightCountMismatch {
        /// The number of values.
        n_values: usize,
        /// The number of weights.
        n_weights: usize,
    },
    /// An entry of a list is NaN or infinite.
    EntryNotFinite {
        /// What an entry is ("value", "weight", "observation").
        entry: &'static str,
        /// Its index in the list, from 0 (the message counts from 1).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A weight of a discrete law is negative.
    NegativeWeight {
        /// Its index, from 0 (the message counts from 1).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The weights of a discrete law sum to zero (or overflow).
    WeightSumNotPositive {
        /// The sum.
        sum: f64,
    },
    /// The base of a truncated law is not a continuous law (a discrete or truncated one).
    NotTruncatable {
        /// The base law's name ("discrete", "truncated").
        base: &'static str,
    },
    /// A truncation bound is NaN.
    TruncationBoundNaN {
        /// Which bound ("lower", "upper").
        bound: &'static str,
    },
    /// The truncation bounds are not ordered, `lo >= hi`.
    TruncationBoundsNotOrdered {
        /// The lower bound.
        lo: f64,
        /// The upper bound.
        hi: f64,
    },
    /// The truncation interval holds less than [`MIN_TRUNCATED_MASS`] of the base law.
    TruncationMassTooSmall {
        /// The lower bound.
        lo: f64,
        /// The upper bound.
        hi: f64,
        /// The base law's probability of `(lo, hi]`.
        mass: f64,
    },
}

impl fmt::Display for DistributionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite { argument, value } => {
                write!(f, "{argument} must be finite (got {value})")
            }
            Self::NotPositive { argument, value } => {
                write!(f, "{argument} must be positive (got {value})")
            }
            Self::BoundsNotOrdered { lo, hi } => write!(
                f,
                "the lower bound must be below the upper bound (got lo = {lo}, hi = {hi})"
            ),
            Self::BoundsTooFarApart { lo, hi } => write!(
                f,
                "the bounds are too far apart to sample between them (got lo = {lo}, hi = {hi})"
            ),
            Self::ModeOutsideBounds { lo, mode, hi } => write!(
                f,
                "the mode must lie between the lower and the upper bound \
                 (got mode = {mode} with lo = {lo}, hi = {hi})"
            ),
            Self::EmptyList { list } => write!(f, "the list of {list} must not be empty"),
            Self::WeightCountMismatch {
                n_values,
                n_weights,
            } => write!(
                f,
                "there must be one weight per value (got {n_values} values and {n_weights} weights)"
            ),
            Self::EntryNotFinite {
                entry,
                index,
                value,
            } => write!(f, "{entry} {} must be finite (got {value})", index + 1),
            Self::NegativeWeight { index, value } => write!(
                f,
                "the weights must not be negative (weight {} is {value})",
                index + 1
            ),
            Self::WeightSumNotPositive { sum } => write!(
                f,
                "the weights must have a positive, finite sum (got {sum})"
            ),
            Self::NotTruncatable { base } => {
                if *base == "truncated" {
                    write!(
                        f,
                        "a truncated law cannot be truncated again: truncate the base law once, \
                         to the intersection of the intervals"
                    )
                } else {
                    write!(
                        f,
                        "only a continuous law can be truncated (got a {base} law; \
                         leave out its values instead)"
                    )
                }
            }
            Self::TruncationBoundNaN { bound } => {
                write!(f, "the {bound} truncation bound must be a number (got NaN)")
            }
            Self::TruncationBoundsNotOrdered { lo, hi } => write!(
                f,
                "the lower truncation bound must be below the upper one (got lo = {lo}, hi = {hi})"
            ),
            Self::TruncationMassTooSmall { lo, hi, mass } => write!(
                f,
                "the truncation interval [{lo}, {hi}] holds a probability of {mass} under the \
                 base law, below the minimum {MIN_TRUNCATED_MASS:e}: the law almost never takes \
                 a value there"
            ),
        }
    }
}

impl std::error::Error for DistributionError {}

impl Distribution {
    /// The law's name as the model language spells it ("normal", "lognormal", ...).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Normal { .. } => "normal",
            Self::LogNormal { .. } => "lognormal",
            Self::Uniform { .. } => "uniform",
            Self::Triangular { .. } => "triangular",
            Self::Weibull { .. } => "weibull",
            Self::Discrete { .. } => "discrete",
            Self::Empirical { .. } => "empirical",
            Self::Truncated { .. } => "truncated",
        }
    }

    /// An empirical law of `observations`, sorted once here so that sampling it does not sort.
    pub fn empirical(observations: Vec<f64>) -> Result<Self, DistributionError> {
        let law = Self::Empirical {
            values: observations,
        };
        law.validate()?;
        Ok(law.sorted())
    }

    /// The same law with the values of a discrete law (with their weights) and the
    /// observations of an empirical one sorted increasingly, also inside a truncated law.
    ///
    /// Sampling gives the same bits before and after; after, the methods need not sort a
    /// copy of the list on each call. The sort is stable, so equal discrete values keep the
    /// order of their weights.
    pub fn sorted(self) -> Self {
        match self {
            Self::Discrete { values, weights } => {
                let (values, weights) = sorted_pairs(&values, &weights);
                Self::Discrete {
                    values: values.into_owned(),
                    weights: weights.into_owned(),
                }
            }
            Self::Empirical { values } => Self::Empirical {
                values: sorted_values(&values).into_owned(),
            },
            Self::Truncated { base, lo, hi } => Self::Truncated {
                base: Box::new(base.sorted()),
                lo,
                hi,
            },
            other => other,
        }
    }

    /// Checks the arguments: scale-like ones finite and > 0, bounds finite and ordered, a
    /// mode inside its bounds, lists non-empty and finite, weights >= 0 with a positive sum,
    /// truncation only of a continuous law, to an interval of probability at least
    /// [`MIN_TRUNCATED_MASS`].
    pub fn validate(&self) -> Result<(), DistributionError> {
        match self {
            Self::Normal { mean, sd } => {
                finite("the mean", *mean)?;
                positive("the standard deviation", *sd)
            }
            Self::LogNormal { median, sigma } => {
                positive("the median", *median)?;
                positive("sigma (the standard deviation of ln x)", *sigma)
            }
            Self::Uniform { lo, hi } => ordered_bounds(*lo, *hi),
            Self::Triangular { lo, mode, hi } => {
                finite("the mode", *mode)?;
                ordered_bounds(*lo, *hi)?;
                if *mode < *lo || *mode > *hi {
                    return Err(DistributionError::ModeOutsideBounds {
                        lo: *lo,
                        mode: *mode,
                        hi: *hi,
                    });
                }
                Ok(())
            }
            Self::Weibull { scale, shape } => {
                positive("the scale", *scale)?;
                positive("the shape", *shape)
            }
            Self::Discrete { values, weights } => {
                if values.is_empty() {
                    return Err(DistributionError::EmptyList { list: "values" });
                }
                if values.len() != weights.len() {
                    return Err(DistributionError::WeightCountMismatch {
                        n_values: values.len(),
                        n_weights: weights.len(),
                    });
                }
                finite_entries("value", values)?;
                finite_entries("weight", weights)?;
                if let Some((index, &value)) = weights.iter().enumerate().find(|(_, w)| **w < 0.0) {
                    return Err(DistributionError::NegativeWeight { index, value });
                }
                let sum: f64 = weights.iter().sum();
                if !(sum > 0.0 && sum.is_finite()) {
                    return Err(DistributionError::WeightSumNotPositive { sum });
                }
                Ok(())
            }
            Self::Empirical { values } => {
                if values.is_empty() {
                    return Err(DistributionError::EmptyList {
                        list: "observations",
                    });
                }
                finite_entries("observation", values)
            }
            Self::Truncated { base, lo, hi } => {
                base.validate()?;
                if matches!(**base, Self::Discrete { .. } | Self::Truncated { .. }) {
                    return Err(DistributionError::NotTruncatable { base: base.name() });
                }
                if lo.is_nan() {
                    return Err(DistributionError::TruncationBoundNaN { bound: "lower" });
                }
                if hi.is_nan() {
                    return Err(DistributionError::TruncationBoundNaN { bound: "upper" });
                }
                if lo >= hi {
                    return Err(DistributionError::TruncationBoundsNotOrdered { lo: *lo, hi: *hi });
                }
                let mass = TruncationTerms::new(base, *lo, *hi).mass;
                if mass.is_nan() || mass < MIN_TRUNCATED_MASS {
                    return Err(DistributionError::TruncationMassTooSmall {
                        lo: *lo,
                        hi: *hi,
                        mass,
                    });
                }
                Ok(())
            }
        }
    }

    /// Whether the law is normal or lognormal, the laws that [`CorrelatedNormals`] can
    /// correlate through [`from_standard_normal`](Distribution::from_standard_normal).
    ///
    /// [`CorrelatedNormals`]: crate::monte_carlo::correlation::CorrelatedNormals
    pub fn is_gaussian(&self) -> bool {
        matches!(self, Self::Normal { .. } | Self::LogNormal { .. })
    }

    /// The value of a normal or lognormal law at the standard normal value `z`:
    /// `mean + sd z`, or `median exp(sigma z)`; `None` for the other laws.
    ///
    /// For `z = standard_normal_quantile(u)` this is `sample(u)`, bit for bit.
    pub fn from_standard_normal(&self, z: f64) -> Option<f64> {
        match self {
            Self::Normal { mean, sd } => Some(mean + sd * z),
            Self::LogNormal { median, sigma } => Some(median * libm::exp(sigma * z)),
            _ => None,
        }
    }

    /// The smallest and the largest value the law can take (infinite for an unbounded law).
    pub fn support(&self) -> (f64, f64) {
        match self {
            Self::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Self::LogNormal { .. } | Self::Weibull { .. } => (0.0, f64::INFINITY),
            Self::Uniform { lo, hi } | Self::Triangular { lo, hi, .. } => (*lo, *hi),
            Self::Discrete { values, weights } => {
                let (values, weights) = sorted_pairs(values, weights);
                let mut positive = values
                    .iter()
                    .zip(weights.iter())
                    .filter(|(_, w)| **w > 0.0)
                    .map(|(v, _)| *v);
                let first = positive.next().unwrap_or(f64::NAN);
                let last = positive.next_back().unwrap_or(first);
                (first, last)
            }
            Self::Empirical { values } => {
                let values = sorted_values(values);
                (
                    values.first().copied().unwrap_or(f64::NAN),
                    values.last().copied().unwrap_or(f64::NAN),
                )
            }
            Self::Truncated { base, lo, hi } => {
                let (base_lo, base_hi) = base.support();
                (lo.max(base_lo), hi.min(base_hi))
            }
        }
    }

    /// The cumulative distribution function `P(X <= x)`.
    pub fn cdf(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        match self {
            Self::Normal { mean, sd } => standard_normal_cdf((x - mean) / sd),
            Self::LogNormal { median, sigma } => {
                if x <= 0.0 {
                    0.0
                } else {
                    standard_normal_cdf((libm::log(x) - libm::log(*median)) / sigma)
                }
            }
            Self::Uniform { lo, hi } => {
                if x <= *lo {
                    0.0
                } else if x >= *hi {
                    1.0
                } else {
                    (x - lo) / (hi - lo)
                }
            }
            Self::Triangular { lo, mode, hi } => {
                if x <= *lo {
                    0.0
                } else if x >= *hi {
                    1.0
                } else if x <= *mode {
                    (x - lo) * (x - lo) / ((hi - lo) * (mode - lo))
                } else {
                    1.0 - (hi - x) * (hi - x) / ((hi - lo) * (hi - mode))
                }
            }
            Self::Weibull { scale, shape } => {
                if x <= 0.0 {
                    0.0
                } else {
                    -libm::expm1(-libm::pow(x / scale, *shape))
                }
            }
            Self::Discrete { values, weights } => {
                let (values, weights) = sorted_pairs(values, weights);
                let total: f64 = weights.iter().sum();
                let below: f64 = values
                    .iter()
                    .zip(weights.iter())
                    .take_while(|(v, _)| **v <= x)
                    .map(|(_, w)| *w)
                    .sum();
                below / total
            }
            Self::Empirical { values } => empirical_cdf(&sorted_values(values), x),
            Self::Truncated { base, lo, hi } => {
                if x <= *lo {
                    return 0.0;
                }
                if x >= *hi {
                    return 1.0;
                }
                let terms = TruncationTerms::new(base, *lo, *hi);
                let (below, above) = (base.cdf(x), base.survival(x));
                // Whichever of the two is below one half carries all its digits.
                let value = if below <= above {
                    (below - terms.cdf_lo) / terms.mass
                } else {
                    (terms.survival_lo - above) / terms.mass
                };
                value.clamp(0.0, 1.0)
            }
        }
    }

    /// The survival function `P(X > x) = 1 - cdf(x)`, computed without the cancellation of
    /// `1 - cdf(x)` in the upper tail.
    pub fn survival(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        match self {
            Self::Normal { mean, sd } => standard_normal_cdf(-(x - mean) / sd),
            Self::LogNormal { median, sigma } => {
                if x <= 0.0 {
                    1.0
                } else {
                    standard_normal_cdf(-(libm::log(x) - libm::log(*median)) / sigma)
                }
            }
            Self::Uniform { lo, hi } => {
                if x <= *lo {
                    1.0
                } else if x >= *hi {
                    0.0
                } else {
                    (hi - x) / (hi - lo)
                }
            }
            Self::Triangular { lo, mode, hi } => {
                if x <= *lo {
                    1.0
                } else if x >= *hi {
                    0.0
                } else if x <= *mode {
                    1.0 - (x - lo) * (x - lo) / ((hi - lo) * (mode - lo))
                } else {
                    (hi - x) * (hi - x) / ((hi - lo) * (hi - mode))
                }
            }
            Self::Weibull { scale, shape } => {
                if x <= 0.0 {
                    1.0
                } else {
                    libm::exp(-libm::pow(x / scale, *shape))
                }
            }
            Self::Discrete { values, weights } => {
                let (values, weights) = sorted_pairs(values, weights);
                let total: f64 = weights.iter().sum();
                let above: f64 = values
                    .iter()
                    .zip(weights.iter())
                    .filter(|(v, _)| **v > x)
                    .map(|(_, w)| *w)
                    .sum();
                above / total
            }
            Self::Empirical { values } => 1.0 - empirical_cdf(&sorted_values(values), x),
            Self::Truncated { base, lo, hi } => {
                if x <= *lo {
                    return 1.0;
                }
                if x >= *hi {
                    return 0.0;
                }
                let terms = TruncationTerms::new(base, *lo, *hi);
                let (below, above) = (base.cdf(x), base.survival(x));
                let value = if below <= above {
                    (terms.cdf_hi - below) / terms.mass
                } else {
                    (above - terms.survival_hi) / terms.mass
                };
                value.clamp(0.0, 1.0)
            }
        }
    }

    /// The quantile function, the inverse of [`cdf`](Distribution::cdf): the smallest `x`
    /// with `cdf(x) >= u`, for `u` in (0, 1).
    ///
    /// Outside (0, 1): `u <= 0` gives the lower end of the [`support`](Distribution::support),
    /// `u >= 1` the upper end (possibly infinite), NaN gives NaN.
    pub fn quantile(&self, u: f64) -> f64 {
        if u.is_nan() {
            return f64::NAN;
        }
        if u <= 0.0 {
            return self.support().0;
        }
        if u >= 1.0 {
            return self.support().1;
        }
        self.quantile_with_complement(u, 1.0 - u)
    }

    /// One draw from the law for the uniform `u` in (0, 1): [`quantile`](Distribution::quantile)
    /// `(u)` (inverse-CDF sampling).
    pub fn sample(&self, u: f64) -> f64 {
        self.quantile(u)
    }

    /// The quantile at `u`, given also `complement = 1 - u`; the smaller of the two is taken
    /// as exact, so that a caller who knows `1 - u` more precisely than it can be computed
    /// from `u` (the quadrature of the truncated moments, with nodes within 1e-37 of 1) gets an
    /// accurate upper tail.
    fn quantile_with_complement(&self, u: f64, complement: f64) -> f64 {
        let lower = u <= complement;
        match self {
            Self::Normal { mean, sd } => {
                if lower {
                    mean + sd * standard_normal_quantile(u)
                } else {
                    mean - sd * standard_normal_quantile(complement)
                }
            }
            Self::LogNormal { median, sigma } => {
                let z = if lower {
                    standard_normal_quantile(u)
                } else {
                    -standard_normal_quantile(complement)
                };
                median * libm::exp(sigma * z)
            }
            Self::Uniform { lo, hi } => {
                if lower {
                    lo + u * (hi - lo)
                } else {
                    hi - complement * (hi - lo)
                }
            }
            Self::Triangular { lo, mode, hi } => {
                let width = hi - lo;
                let split = (mode - lo) / width;
                let value = if u <= split {
                    lo + libm::sqrt(u * width * (mode - lo))
                } else {
                    hi - libm::sqrt(complement * width * (hi - mode))
                };
                value.max(*lo).min(*hi)
            }
            Self::Weibull { scale, shape } => {
                // -ln(1 - u) through log1p keeps the digits of a small u.
                let exponential = if lower {
                    -libm::log1p(-u)
                } else {
                    -libm::log(complement)
                };
                scale * libm::pow(exponential, 1.0 / shape)
            }
            Self::Discrete { values, weights } => {
                let (values, weights) = sorted_pairs(values, weights);
                discrete_quantile(&values, &weights, u)
            }
            Self::Empirical { values } => empirical_quantile(&sorted_values(values), u),
            Self::Truncated { base, lo, hi } => {
                let terms = TruncationTerms::new(base, *lo, *hi);
                // The base law's cdf and survival at the point: both are formed, from the end
                // of the interval nearer to the point (each a sum of positive terms there, so
                // accurate), and the base law uses the smaller one.
                let (below, above) = if lower {
                    (
                        terms.cdf_lo + u * terms.mass,
                        terms.survival_lo - u * terms.mass,
                    )
                } else {
                    (
                        terms.cdf_hi - complement * terms.mass,
                        terms.survival_hi + complement * terms.mass,
                    )
                };
                let value = base.quantile_with_complement(below, above);
                // The exact value is inside; rounding may put it an ulp outside.
                if value < *lo {
                    *lo
                } else if value > *hi {
                    *hi
                } else {
                    value
                }
            }
        }
    }

    /// The mean, in closed form (the Weibull law through `libm::tgamma`; a truncated law,
    /// whose moments have no closed form for every base, by quadrature of its quantile
    /// function, relative accuracy about 1e-13). NaN for an invalid law.
    pub fn mean(&self) -> f64 {
        self.mean_and_sd().0
    }

    /// The standard deviation, computed as [`mean`](Distribution::mean) is. NaN for an invalid
    /// law.
    pub fn sd(&self) -> f64 {
        self.mean_and_sd().1
    }

    /// The mean and the standard deviation together (one quadrature for a truncated law).
    pub fn mean_and_sd(&self) -> (f64, f64) {
        if self.validate().is_err() {
            return (f64::NAN, f64::NAN);
        }
        match self {
            Self::Normal { mean, sd } => (*mean, *sd),
            Self::LogNormal { median, sigma } => {
                let mean = median * libm::exp(0.5 * sigma * sigma);
                (mean, mean * libm::sqrt(libm::expm1(sigma * sigma)))
            }
            Self::Uniform { lo, hi } => (0.5 * lo + 0.5 * hi, (hi - lo) / libm::sqrt(12.0)),
            Self::Triangular { lo, mode, hi } => {
                // Relative to lo, so that a narrow law far from zero keeps its digits.
                let (b, c) = (mode - lo, hi - lo);
                (
                    lo + (b + c) / 3.0,
                    libm::sqrt((b * b + c * c - b * c) / 18.0),
                )
            }
            Self::Weibull { scale, shape } => {
                let g1 = libm::tgamma(1.0 + 1.0 / shape);
                let g2 = libm::tgamma(1.0 + 2.0 / shape);
                (scale * g1, scale * libm::sqrt((g2 - g1 * g1).max(0.0)))
            }
            Self::Discrete { values, weights } => {
                let (values, weights) = sorted_pairs(values, weights);
                let total: f64 = weights.iter().sum();
                let pairs = || values.iter().zip(weights.iter());
                let mean = pairs().map(|(v, w)| v * w).sum::<f64>() / total;
                let variance = pairs()
                    .map(|(v, w)| w * (v - mean) * (v - mean))
                    .sum::<f64>()
                    / total;
                (mean, libm::sqrt(variance))
            }
            Self::Empirical { values } => empirical_moments(&sorted_values(values), 0.0, 1.0),
            Self::Truncated { base, lo, hi } => {
                if let Self::Empirical { values } = &**base {
                    let terms = TruncationTerms::new(base, *lo, *hi);
                    return empirical_moments(&sorted_values(values), terms.cdf_lo, terms.cdf_hi);
                }
                // The triangular quantile has a kink at the mode: a panel edge there keeps the
                // quadrature converging as fast as for a smooth integrand.
                let breakpoints: Vec<f64> = match &**base {
                    Self::Triangular { mode, .. } => vec![self.cdf(*mode)],
                    _ => Vec::new(),
                };
                let mean = integrate_unit_interval(
                    &|u, complement| self.quantile_with_complement(u, complement),
                    &breakpoints,
                );
                let variance = integrate_unit_interval(
                    &|u, complement| {
                        let deviation = self.quantile_with_complement(u, complement) - mean;
                        deviation * deviation
                    },
                    &breakpoints,
                );
                (mean, libm::sqrt(variance.max(0.0)))
            }
        }
    }
}

/// The standard normal cdf `Φ(x) = erfc(-x / √2) / 2`, accurate relative to its value in
/// the lower tail (and `Φ(-x)` is the accurate upper tail).
pub fn standard_normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / SQRT_2)
}

/// The standard normal quantile `Φ⁻¹(p)`, by Wichura's algorithm AS 241 (PPND16), relative
/// accuracy about 1e-16.
///
/// M. J. Wichura (1988), "Algorithm AS 241: The percentage points of the normal
/// distribution", Applied Statistics 37(3), 477–484. `p <= 0` gives `-inf`, `p >= 1` gives
/// `+inf`, NaN gives NaN. For `p > 1/2` it works on `1 - p`, so the upper tail is only as
/// accurate as `1 - p` is: pass the small tail probability `q` as `-standard_normal_quantile(q)`
/// instead.
pub fn standard_normal_quantile(p: f64) -> f64 {
    if p.is_nan() {
        return f64::NAN;
    }
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q * horner(&AS241_A, r) / horner(&AS241_B, r);
    }
    let tail = if q < 0.0 { p } else { 1.0 - p };
    let r = libm::sqrt(-libm::log(tail));
    let magnitude = if r <= 5.0 {
        let r = r - 1.6;
        horner(&AS241_C, r) / horner(&AS241_D, r)
    } else {
        let r = r - 5.0;
        horner(&AS241_E, r) / horner(&AS241_F, r)
    };
    if q < 0.0 { -magnitude } else { magnitude }
}

/// `c[0] + c[1] x + ... + c[n] x^n`.
fn horner(coefficients: &[f64], x: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |sum, c| sum * x + c)
}

// The coefficients of AS 241, lowest power first, as published (the denominators' constant
// term 1 included). Wichura gives their "hash sums" (sums of mantissas) to check the
// transcription; the unit tests check them.
#[expect(
    clippy::excessive_precision,
    reason = "the published AS 241 coefficients, digit for digit, to be checkable against the paper"
)]
const AS241_A: [f64; 8] = [
    3.3871328727963666080e0,
    1.3314166789178437745e+2,
    1.9715909503065514427e+3,
    1.3731693765509461125e+4,
    4.5921953931549871457e+4,
    6.7265770927008700853e+4,
    3.3430575583588128105e+4,
    2.5090809287301226727e+3,
];
#[expect(
    clippy::excessive_precision,
    reason = "the published AS 241 coefficients, digit for digit, to be checkable against the paper"
)]
const AS241_B: [f64; 8] = [
    1.0,
    4.2313330701600911252e+1,
    6.8718700749205790830e+2,
    5.3941960214247511077e+3,
    2.1213794301586595867e+4,
    3.9307895800092710610e+4,
    2.8729085735721942674e+4,
    5.2264952788528545610e+3,
];
#[expect(
    clippy::excessive_precision,
    reason = "the published AS 241 coefficients, digit for digit, to be checkable against the paper"
)]
const AS241_C: [f64; 8] = [
    1.42343711074968357734e0,
    4.63033784615654529590e0,
    5.76949722146069140550e0,
    3.64784832476320460504e0,
    1.27045825245236838258e0,
    2.41780725177450611770e-1,
    2.27238449892691845833e-2,
    7.74545014278341407640e-4,
];
#[expect(
    clippy::excessive_precision,
    reason = "the published AS 241 coefficients, digit for digit, to be checkable against the paper"
)]
const AS241_D: [f64; 8] = [
    1.0,
    2.05319162663775882187e0,
    1.67638483018380384940e0,
    6.89767334985100004550e-1,
    1.48103976427480074590e-1,
    1.51986665636164571966e-2,
    5.47593808499534494600e-4,
    1.05075007164441684324e-9,
];
#[expect(
    clippy::excessive_precision,
    reason = "the published AS 241 coefficients, digit for digit, to be checkable against the paper"
)]
const AS241_E: [f64; 8] = [
    6.65790464350110377720e0,
    5.46378491116411436990e0,
    1.78482653991729133580e0,
    2.96560571828504891230e-1,
    2.65321895265761230930e-2,
    1.24266094738807843860e-3,
    2.71155556874348757815e-5,
    2.01033439929228813265e-7,
];
#[expect(
    clippy::excessive_precision,
    reason = "the published AS 241 coefficients, digit for digit, to be checkable against the paper"
)]
const AS241_F: [f64; 8] = [
    1.0,
    5.99832206555887937690e-1,
    1.36929880922735805310e-1,
    1.48753612908506148525e-2,
    7.86869131145613259100e-4,
    1.84631831751005468180e-5,
    1.42151175831644588870e-7,
    2.04426310338993978564e-15,
];

/// The base law's cdf and survival function at the truncation bounds and the probability of
/// the interval between them.
struct TruncationTerms {
    cdf_lo: f64,
    survival_lo: f64,
    cdf_hi: f64,
    survival_hi: f64,
    mass: f64,
}

impl TruncationTerms {
    fn new(base: &Distribution, lo: f64, hi: f64) -> Self {
        let (cdf_lo, survival_lo) = (base.cdf(lo), base.survival(lo));
        let (cdf_hi, survival_hi) = (base.cdf(hi), base.survival(hi));
        // From the side where the interval starts: in the upper tail the cdf values are all
        // nearly 1 and their difference is noise, the survival values are exact.
        let mass = if cdf_lo <= survival_lo {
            cdf_hi - cdf_lo
        } else {
            survival_lo - survival_hi
        };
        Self {
            cdf_lo,
            survival_lo,
            cdf_hi,
            survival_hi,
            mass,
        }
    }
}

fn finite(argument: &'static str, value: f64) -> Result<(), DistributionError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(DistributionError::NotFinite { argument, value })
    }
}

fn positive(argument: &'static str, value: f64) -> Result<(), DistributionError> {
    finite(argument, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(DistributionError::NotPositive { argument, value })
    }
}

fn ordered_bounds(lo: f64, hi: f64) -> Result<(), DistributionError> {
    finite("the lower bound", lo)?;
    finite("the upper bound", hi)?;
    if lo >= hi {
        return Err(DistributionError::BoundsNotOrdered { lo, hi });
    }
    if !(hi - lo).is_finite() {
        return Err(DistributionError::BoundsTooFarApart { lo, hi });
    }
    Ok(())
}

fn finite_entries(entry: &'static str, list: &[f64]) -> Result<(), DistributionError> {
    match list.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(DistributionError::EntryNotFinite {
            entry,
            index,
            value,
        }),
        None => Ok(()),
    }
}

/// The list in increasing order: borrowed when it is sorted already.
fn sorted_values(values: &[f64]) -> Cow<'_, [f64]> {
    if values.is_sorted() {
        Cow::Borrowed(values)
    } else {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        Cow::Owned(sorted)
    }
}

/// Values and their weights in increasing order of the values (a stable sort): borrowed when
/// sorted already.
fn sorted_pairs<'a>(values: &'a [f64], weights: &'a [f64]) -> (Cow<'a, [f64]>, Cow<'a, [f64]>) {
    if values.is_sorted() {
        return (Cow::Borrowed(values), Cow::Borrowed(weights));
    }
    let mut pairs: Vec<(f64, f64)> = values
        .iter()
        .copied()
        .zip(weights.iter().copied())
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (values, weights) = pairs.into_iter().unzip();
    (Cow::Owned(values), Cow::Owned(weights))
}

/// The smallest value whose cumulative probability reaches `u`, the values sorted.
fn discrete_quantile(values: &[f64], weights: &[f64], u: f64) -> f64 {
    let total: f64 = weights.iter().sum();
    let mut cumulative = 0.0;
    let mut last_possible = f64::NAN;
    for (value, weight) in values.iter().zip(weights) {
        cumulative += weight;
        // The same expression as `cdf`, so that quantile(cdf(v)) == v exactly. A value of
        // weight 0 is never returned: its cumulative probability equals its predecessor's.
        if u <= cumulative / total {
            return *value;
        }
        if *weight > 0.0 {
            last_possible = *value;
        }
    }
    last_possible
}

/// The piecewise-linear empirical quantile (Hyndman and Fan's definition 7), values sorted.
fn empirical_quantile(values: &[f64], u: f64) -> f64 {
    match values {
        [] => f64::NAN,
        [only] => *only,
        _ => {
            let last_gap = values.len() - 2;
            let position = u * (values.len() - 1) as f64;
            // A saturating cast: u outside [0, 1] lands on the first or the last gap.
            let k = (position.floor() as usize).min(last_gap);
            let (left, right) = (values[k], values[k + 1]);
            let value = left + (position - k as f64) * (right - left);
            value.max(left).min(right)
        }
    }
}

/// The inverse of [`empirical_quantile`], values sorted.
fn empirical_cdf(values: &[f64], x: f64) -> f64 {
    let (Some(first), Some(last)) = (values.first(), values.last()) else {
        return f64::NAN;
    };
    if x < *first {
        return 0.0;
    }
    if x >= *last {
        return 1.0;
    }
    // The last observation <= x; x < last, so it has a successor that is > x.
    let k = values
        .partition_point(|v| *v <= x)
        .saturating_sub(1)
        .min(values.len() - 2);
    let (left, right) = (values[k], values[k + 1]);
    let within = if right > left {
        (x - left) / (right - left)
    } else {
        0.0
    };
    ((k as f64 + within) / (values.len() - 1) as f64).clamp(0.0, 1.0)
}

/// The mean and standard deviation of the empirical law restricted to the quantile levels
/// `[p_lo, p_hi]`, exactly: the quantile is linear on each gap, so each gap's share of the
/// moments is a closed-form polynomial integral.
fn empirical_moments(values: &[f64], p_lo: f64, p_hi: f64) -> (f64, f64) {
    let [first, .., _] = values else {
        return (values.first().copied().unwrap_or(f64::NAN), 0.0);
    };
    let gaps = (values.len() - 1) as f64;
    // The pieces of [p_lo, p_hi] on which the quantile is linear, with its values at their ends.
    let pieces = || {
        (0..values.len() - 1).filter_map(move |k| {
            let start = (k as f64 / gaps).max(p_lo);
            let end = ((k + 1) as f64 / gaps).min(p_hi);
            (end > start).then(|| {
                (
                    end - start,
                    empirical_quantile(values, start),
                    empirical_quantile(values, end),
                )
            })
        })
    };
    let mass: f64 = pieces().map(|(width, _, _)| width).sum();
    if mass.is_nan() || mass <= 0.0 {
        return (*first, 0.0);
    }
    let mean = pieces()
        .map(|(width, a, b)| width * 0.5 * (a + b))
        .sum::<f64>()
        / mass;
    let variance = pieces()
        .map(|(width, a, b)| {
            let (a, b) = (a - mean, b - mean);
            width * (a * a + a * b + b * b) / 3.0
        })
        .sum::<f64>()
        / mass;
    (mean, libm::sqrt(variance.max(0.0)))
}

/// The step of the tanh-sinh rule, in its variable `t`; with [`TANH_SINH_T_MAX`] 257 nodes per
/// panel. The rule converges like `exp(-c / step)` also for integrands with end-point
/// singularities (a quantile function near 0 or 1), so 1/32 leaves the error at rounding level.
const TANH_SINH_STEP: f64 = 1.0 / 32.0;
/// Where the rule's sum is cut off: at `t = 4` the nodes are 1e-37 of a panel from its ends
/// and their weights 1e-36, negligible against any integrand that grows no faster than a
/// power of `ln(1/u)` (every quantile function here).
const TANH_SINH_T_MAX: f64 = 4.0;

/// `∫_0^1 f(u) du` by the tanh-sinh (double-exponential) rule of Takahasi and Mori (1974),
/// with panel edges at the breakpoints. The integrand gets `(u, 1 - u)` with the smaller of
/// the two exact, so that nodes within 1e-37 of 1 are still told apart from 1.
fn integrate_unit_interval(integrand: &dyn Fn(f64, f64) -> f64, breakpoints: &[f64]) -> f64 {
    let mut edges = vec![0.0];
    edges.extend(breakpoints.iter().copied().filter(|b| *b > 0.0 && *b < 1.0));
    edges.push(1.0);
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    let n_steps = (TANH_SINH_T_MAX / TANH_SINH_STEP) as i32;
    let mut total = 0.0;
    for panel in edges.windows(2) {
        let (start, end) = (panel[0], panel[1]);
        let half_width = 0.5 * (end - start);
        let mut sum = 0.0;
        for step in -n_steps..=n_steps {
            let t = f64::from(step) * TANH_SINH_STEP;
            let s = FRAC_PI_2 * libm::sinh(t);
            let cosh_s = libm::cosh(s);
            let weight = FRAC_PI_2 * libm::cosh(t) / (cosh_s * cosh_s);
            // The node's distance from the nearer end, half_width (1 - tanh |s|), in a form
            // without cancellation.
            let distance = half_width * 2.0 / (1.0 + libm::exp(2.0 * s.abs()));
            if distance <= 0.0 {
                continue;
            }
            let (u, complement) = if step <= 0 {
                (start + distance, (1.0 - start) - distance)
            } else {
                (end - distance, (1.0 - end) + distance)
            };
            let value = integrand(u, complement);
            // An infinite value can only come from a node so close to an unbounded end that
            // its probability underflowed; its weight there is below 1e-36.
            if value.is_finite() {
                sum += weight * value;
            }
        }
        total += sum * TANH_SINH_STEP * half_width;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wichura's transcription check: the sum of the mantissas (the coefficients scaled into
    /// [1, 10)) of each pair of coefficient sets, as printed in AS 241, without the
    /// denominators' leading 1.
    #[test]
    fn as241_coefficients_match_the_published_hash_sums() {
        fn mantissa_sum(sets: [&[f64]; 2], skip_first_of_second: bool) -> f64 {
            let first = sets[0].iter();
            let second = sets[1].iter().skip(usize::from(skip_first_of_second));
            first
                .chain(second)
                .map(|c| c / libm::pow(10.0, libm::floor(libm::log10(*c))))
                .sum()
        }
        let published = [
            (
                mantissa_sum([&AS241_A, &AS241_B], true),
                55.883_192_880_614_9,
            ),
            (
                mantissa_sum([&AS241_C, &AS241_D], true),
                49.332_065_033_016_1,
            ),
            (
                mantissa_sum([&AS241_E, &AS241_F], true),
                47.525_833_175_492_9,
            ),
        ];
        for (computed, expected) in published {
            assert!(
                (computed - expected).abs() < 1e-12,
                "hash sum {computed} differs from the published {expected}"
            );
        }
    }

    #[test]
    fn tanh_sinh_integrates_end_point_singularities() {
        // ∫ -ln u du = 1 and ∫ sqrt(u) du = 2/3, the first with a log singularity at 0.
        let log = integrate_unit_interval(&|u, _| -libm::log(u), &[]);
        assert!((log - 1.0).abs() < 1e-14, "{log}");
        let root = integrate_unit_interval(&|u, _| libm::sqrt(u), &[0.3]);
        assert!((root - 2.0 / 3.0).abs() < 1e-14, "{root}");
        // ∫ -ln(1 - u) du = 1: the singularity at 1 needs the exact complement.
        let upper = integrate_unit_interval(&|_, c| -libm::log(c), &[]);
        assert!((upper - 1.0).abs() < 1e-14, "{upper}");
    }

    #[test]
    fn normal_sample_equals_the_correlation_path_bit_for_bit() {
        let law = Distribution::Normal {
            mean: 300.0,
            sd: 30.0,
        };
        for i in 1..1000 {
            let u = f64::from(i) / 1000.0;
            let through_z = law.from_standard_normal(standard_normal_quantile(u));
            assert_eq!(Some(law.sample(u)), through_z, "u = {u}");
        }
    }

    #[test]
    fn unsorted_lists_sample_like_sorted_ones_bit_for_bit() {
        let discrete = Distribution::Discrete {
            values: vec![300.0, 100.0, 200.0, 100.0],
            weights: vec![0.3, 0.15, 0.5, 0.05],
        };
        let empirical = Distribution::Empirical {
            values: vec![5.0, 1.0, 4.0, 2.0, 3.0, 2.5],
        };
        for law in [discrete, empirical] {
            let sorted = law.clone().sorted();
            assert_ne!(law, sorted);
            for i in 1..200 {
                let u = f64::from(i) / 200.0;
                assert_eq!(law.sample(u).to_bits(), sorted.sample(u).to_bits());
                let x = sorted.sample(u) + 0.01;
                assert_eq!(law.cdf(x).to_bits(), sorted.cdf(x).to_bits());
            }
            assert_eq!(law.mean_and_sd(), sorted.mean_and_sd());
        }
    }
}
