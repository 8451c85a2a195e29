//! Probability densities drawn over a quantity's histogram: the histogram itself as a density
//! (count / (n · class width), so its area is the fraction of the values inside the classes)
//! and the fitted laws' density functions.
//!
//! Drawing both as densities puts a histogram with any class width and the fitted curves on
//! one scale.

use anyhow::{Result, bail};

use super::summary_file::{FitReport, HistogramReport};
use super::text::{format_number, with_unit};

/// One histogram class as a density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DensityBar {
    /// Lower class edge.
    pub lo: f64,
    /// Upper class edge.
    pub hi: f64,
    /// count / (n · (hi - lo)).
    pub density: f64,
}

/// The classes of `histogram` as densities of the `n_values` values; `name` is the quantity,
/// for errors.
pub fn histogram_density(
    histogram: &HistogramReport,
    n_values: u64,
    name: &str,
) -> Result<Vec<DensityBar>> {
    let (Some(lo), Some(hi)) = (histogram.lo, histogram.hi) else {
        bail!("the histogram of `{name}` has no finite bounds");
    };
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        bail!("the histogram of `{name}` runs from {lo} to {hi}, not an interval");
    }
    if histogram.counts.is_empty() {
        bail!("the histogram of `{name}` has no classes");
    }
    if n_values == 0 {
        bail!("`{name}` has no finite values");
    }
    let width = (hi - lo) / histogram.counts.len() as f64;
    Ok(histogram
        .counts
        .iter()
        .enumerate()
        .map(|(index, &count)| DensityBar {
            lo: lo + index as f64 * width,
            hi: lo + (index + 1) as f64 * width,
            density: count as f64 / (n_values as f64 * width),
        })
        .collect())
}

/// A fitted law with its parameters in the quantity's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FittedLaw {
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
    },
    /// Log-normal: ln X is normal with mean ln(median) and standard deviation sigma.
    LogNormal {
        /// exp(mean of ln X) (> 0).
        median: f64,
        /// Standard deviation of ln X (> 0, dimensionless).
        sigma: f64,
    },
    /// Two-parameter Weibull.
    Weibull {
        /// Scale λ (> 0).
        scale: f64,
        /// Shape k (> 0, dimensionless).
        shape: f64,
    },
}

/// The first parameter whose name is one of `names` (any case).
fn parameter(parameters: &[(String, Option<f64>)], names: &[&str]) -> Option<f64> {
    parameters
        .iter()
        .find(|(name, _)| names.iter().any(|wanted| name.eq_ignore_ascii_case(wanted)))
        .and_then(|(_, value)| *value)
}

fn positive(value: Option<f64>) -> Option<f64> {
    value.filter(|v| v.is_finite() && *v > 0.0)
}

impl FittedLaw {
    /// The law a fit report describes; `None` for a law this plot does not know or
    /// parameters that are missing or out of range. A log-normal given by `mu` (the mean of
    /// ln X) instead of `median` has median exp(mu).
    pub fn from_report(fit: &FitReport) -> Option<FittedLaw> {
        let law = fit.law.to_ascii_lowercase().replace(['-', '_', ' '], "");
        let parameters = &fit.parameters;
        match law.as_str() {
            "normal" | "gaussian" => Some(FittedLaw::Normal {
                mean: parameter(parameters, &["mean", "mu", "location", "loc"])
                    .filter(|v| v.is_finite())?,
                sd: positive(parameter(parameters, &["sd", "sigma", "std", "scale"]))?,
            }),
            "lognormal" => {
                let median = match parameter(parameters, &["median"]) {
                    Some(median) => median,
                    None => parameter(parameters, &["mu", "meanlog"])?.exp(),
                };
                Some(FittedLaw::LogNormal {
                    median: positive(Some(median))?,
                    sigma: positive(parameter(parameters, &["sigma", "sdlog", "sd", "shape"]))?,
                })
            }
            "weibull" => Some(FittedLaw::Weibull {
                scale: positive(parameter(parameters, &["scale", "lambda"]))?,
                shape: positive(parameter(parameters, &["shape", "k"]))?,
            }),
            _ => None,
        }
    }

    /// The probability density at `x`.
    pub fn density(&self, x: f64) -> f64 {
        let sqrt_two_pi = (2.0 * std::f64::consts::PI).sqrt();
        match *self {
            FittedLaw::Normal { mean, sd } => {
                let z = (x - mean) / sd;
                (-0.5 * z * z).exp() / (sd * sqrt_two_pi)
            }
            FittedLaw::LogNormal { median, sigma } => {
                if x <= 0.0 {
                    return 0.0;
                }
                let z = (x / median).ln() / sigma;
                (-0.5 * z * z).exp() / (x * sigma * sqrt_two_pi)
            }
            FittedLaw::Weibull { scale, shape } => {
                if x < 0.0 {
                    return 0.0;
                }
                let ratio = x / scale;
                shape / scale * ratio.powf(shape - 1.0) * (-ratio.powf(shape)).exp()
            }
        }
    }

    /// The law and its parameters for a legend, with `unit` after the dimensional ones.
    pub fn describe(&self, unit: &str) -> String {
        let with_unit = |value: f64| with_unit(value, unit);
        match *self {
            FittedLaw::Normal { mean, sd } => {
                format!("normal (mean {}, sd {})", with_unit(mean), with_unit(sd))
            }
            FittedLaw::LogNormal { median, sigma } => format!(
                "lognormal (median {}, sigma {})",
                with_unit(median),
                format_number(sigma)
            ),
            FittedLaw::Weibull { scale, shape } => format!(
                "Weibull (scale {}, shape {})",
                with_unit(scale),
                format_number(shape)
            ),
        }
    }
}

/// The fits the plot can draw, best (smallest KS distance) first; a fit without a distance
/// goes last. Also returns the names of the laws it cannot draw.
pub fn drawable_fits(fits: &[FitReport]) -> (Vec<(FittedLaw, Option<f64>)>, Vec<String>) {
    let mut drawable = Vec::new();
    let mut skipped = Vec::new();
    for fit in fits {
        match FittedLaw::from_report(fit) {
            Some(law) => drawable.push((law, fit.ks_distance.filter(|d| d.is_finite()))),
            None => skipped.push(fit.law.clone()),
        }
    }
    drawable.sort_by(|(_, a), (_, b)| match (a, b) {
        (Some(a), Some(b)) => a.total_cmp(b),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    });
    (drawable, skipped)
}

/// The one class that holds every value of a quantity whose values are all `value` (or its
/// single sample), which the summary gives no histogram: centred on the value, a fifth as
/// wide as the axis [`point_axis`] puts around it.
pub fn point_class(value: f64) -> (f64, f64) {
    let axis = point_axis(value);
    let half_width = 0.1 * (axis.end - axis.start);
    (value - half_width, value + half_width)
}

/// The x axis around a single value: ± 5 % of it (± 1 at 0).
pub fn point_axis(value: f64) -> std::ops::Range<f64> {
    super::figure::padded_range(value, value, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(law: &str, parameters: &[(&str, f64)], ks_distance: Option<f64>) -> FitReport {
        FitReport {
            law: law.to_string(),
            parameters: parameters
                .iter()
                .map(|(name, value)| (name.to_string(), Some(*value)))
                .collect(),
            ks_distance,
            p_value: None,
        }
    }

    /// The density's area is the fraction of values inside the classes: 995 of 1000 here,
    /// since 2 fell below and 3 above.
    #[test]
    fn the_density_integrates_to_the_fraction_inside() {
        let histogram = HistogramReport {
            lo: Some(10.0),
            hi: Some(16.0),
            counts: vec![50, 400, 450, 60, 30, 5],
            below: 2,
            above: 3,
        };
        let bars = histogram_density(&histogram, 1000, "peak").expect("valid");
        assert_eq!(bars.len(), 6);
        let area: f64 = bars.iter().map(|bar| bar.density * (bar.hi - bar.lo)).sum();
        assert!((area - 0.995).abs() < 1e-12, "area {area}");
        // Class 2 holds 450 of 1000 values over 1 kN: 0.45 per kN.
        assert!((bars[2].density - 0.45).abs() < 1e-12);
        assert_eq!((bars[2].lo, bars[2].hi), (12.0, 13.0));
        assert_eq!(bars[5].hi, 16.0);
    }

    #[test]
    fn unusable_histograms_are_refused_by_name() {
        let mut histogram = HistogramReport {
            lo: Some(1.0),
            hi: Some(1.0),
            counts: vec![3],
            below: 0,
            above: 0,
        };
        let message = format!(
            "{:#}",
            histogram_density(&histogram, 3, "x").expect_err("empty")
        );
        assert!(message.contains("`x` runs from 1 to 1"), "{message}");
        histogram.hi = None;
        assert!(histogram_density(&histogram, 3, "x").is_err());
        histogram.hi = Some(2.0);
        assert!(histogram_density(&histogram, 0, "x").is_err());
        histogram.counts.clear();
        assert!(histogram_density(&histogram, 3, "x").is_err());
    }

    /// Closed forms at a point: the normal density one sd from the mean is
    /// exp(-1/2) / (sd √(2π)); the log-normal's at its median is 1 / (median σ √(2π)); the
    /// Weibull's with shape 1 is the exponential λ⁻¹ exp(-x/λ), and with shape 2 at x = λ
    /// it is 2/λ · e⁻¹.
    #[test]
    fn fitted_densities_match_closed_forms() {
        let normal = FittedLaw::Normal {
            mean: 12.3,
            sd: 0.8,
        };
        let expected = (-0.5_f64).exp() / (0.8 * (2.0 * std::f64::consts::PI).sqrt());
        assert!((normal.density(13.1) - expected).abs() < 1e-15);
        assert!((normal.density(12.3) - 0.498_677_850_501_790_6).abs() < 1e-12);

        let lognormal = FittedLaw::LogNormal {
            median: 12.2,
            sigma: 0.065,
        };
        let expected = 1.0 / (12.2 * 0.065 * (2.0 * std::f64::consts::PI).sqrt());
        assert!((lognormal.density(12.2) - expected).abs() < 1e-12);
        assert_eq!(lognormal.density(0.0), 0.0);
        assert_eq!(lognormal.density(-1.0), 0.0);

        let exponential = FittedLaw::Weibull {
            scale: 2.0,
            shape: 1.0,
        };
        assert!((exponential.density(3.0) - 0.5 * (-1.5_f64).exp()).abs() < 1e-15);
        let rayleigh_like = FittedLaw::Weibull {
            scale: 4.0,
            shape: 2.0,
        };
        assert!((rayleigh_like.density(4.0) - 0.5 * (-1.0_f64).exp()).abs() < 1e-15);
        assert_eq!(rayleigh_like.density(-0.1), 0.0);
    }

    /// A second method: each density integrates to 1 (trapezoid rule on a fine grid).
    #[test]
    fn fitted_densities_integrate_to_one() {
        let laws = [
            (
                FittedLaw::Normal {
                    mean: 12.3,
                    sd: 0.8,
                },
                5.0,
                20.0,
            ),
            (
                FittedLaw::LogNormal {
                    median: 12.2,
                    sigma: 0.065,
                },
                8.0,
                17.0,
            ),
            (
                FittedLaw::Weibull {
                    scale: 12.7,
                    shape: 17.0,
                },
                0.0,
                20.0,
            ),
        ];
        for (law, lo, hi) in laws {
            let n_steps = 20_000;
            let step = (hi - lo) / n_steps as f64;
            let mut area = 0.5 * (law.density(lo) + law.density(hi));
            for index in 1..n_steps {
                area += law.density(lo + index as f64 * step);
            }
            area *= step;
            assert!((area - 1.0).abs() < 1e-6, "{law:?}: {area}");
        }
    }

    #[test]
    fn fit_reports_become_laws_with_lenient_names() {
        let normal = fit("normal", &[("mean", 1.0), ("sd", 2.0)], None);
        assert_eq!(
            FittedLaw::from_report(&normal),
            Some(FittedLaw::Normal { mean: 1.0, sd: 2.0 })
        );
        let by_median = fit("lognormal", &[("median", 12.2), ("sigma", 0.065)], None);
        assert_eq!(
            FittedLaw::from_report(&by_median),
            Some(FittedLaw::LogNormal {
                median: 12.2,
                sigma: 0.065
            })
        );
        let by_mu = fit("LogNormal", &[("mu", 2.0), ("sigma", 0.5)], None);
        let Some(FittedLaw::LogNormal { median, sigma }) = FittedLaw::from_report(&by_mu) else {
            panic!("mu form not read");
        };
        assert!((median - 2.0_f64.exp()).abs() < 1e-12);
        assert_eq!(sigma, 0.5);
        let weibull = fit("Weibull", &[("scale", 12.7), ("shape", 17.0)], None);
        assert_eq!(
            FittedLaw::from_report(&weibull),
            Some(FittedLaw::Weibull {
                scale: 12.7,
                shape: 17.0
            })
        );
        assert_eq!(
            FittedLaw::from_report(&fit("normal", &[("mean", 1.0), ("sd", 0.0)], None)),
            None
        );
        assert_eq!(
            FittedLaw::from_report(&fit("gumbel", &[("loc", 1.0)], None)),
            None
        );
        assert_eq!(
            FittedLaw::from_report(&fit("weibull", &[("scale", 1.0)], None)),
            None
        );
    }

    #[test]
    fn fits_are_ordered_best_first() {
        let fits = [
            fit("weibull", &[("scale", 12.7), ("shape", 17.0)], None),
            fit(
                "lognormal",
                &[("median", 12.2), ("sigma", 0.065)],
                Some(0.03),
            ),
            fit("gumbel", &[("loc", 12.0), ("scale", 1.0)], Some(0.001)),
            fit("normal", &[("mean", 12.3), ("sd", 0.8)], Some(0.02)),
        ];
        let (drawable, skipped) = drawable_fits(&fits);
        let distances: Vec<Option<f64>> = drawable.iter().map(|(_, d)| *d).collect();
        assert_eq!(distances, vec![Some(0.02), Some(0.03), None]);
        assert!(matches!(drawable[0].0, FittedLaw::Normal { .. }));
        assert_eq!(skipped, vec!["gumbel".to_string()]);
    }

    #[test]
    fn laws_describe_themselves_with_units() {
        let normal = FittedLaw::Normal {
            mean: 12.3,
            sd: 0.8,
        };
        assert_eq!(normal.describe("kN"), "normal (mean 12.3 kN, sd 0.8 kN)");
        let lognormal = FittedLaw::LogNormal {
            median: 12.2,
            sigma: 0.065,
        };
        assert_eq!(
            lognormal.describe(""),
            "lognormal (median 12.2, sigma 0.065)"
        );
    }
}
