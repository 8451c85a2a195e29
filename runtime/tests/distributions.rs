//! Tests of the Monte-Carlo distribution laws, the per-sample random streams and the correlated
//! normals, each number against an independent reference: closed forms and published values
//! (the reference moments were computed with mpmath at 40 digits, by quadrature of the
//! density where the law has no closed form), sampling statistics with tolerances of 4
//! standard errors, Kolmogorov–Smirnov tests at the 1 % level, and an independent ChaCha
//! implementation for the stream layout. Every seed is fixed, so no test is flaky.

use emtm_runtime::monte_carlo::correlation::{CorrelatedNormals, CorrelationError};
use emtm_runtime::monte_carlo::distribution::{
    Distribution, DistributionError, MIN_TRUNCATED_MASS, standard_normal_cdf,
    standard_normal_quantile,
};
use emtm_runtime::monte_carlo::random::{SampleStream, stream_description, uniform_from_bits};

const SEED: u64 = 0x5EED_2024;

fn normal(mean: f64, sd: f64) -> Distribution {
    Distribution::Normal { mean, sd }
}

fn truncated(base: Distribution, lo: f64, hi: f64) -> Distribution {
    Distribution::Truncated {
        base: Box::new(base),
        lo,
        hi,
    }
}

/// A law with its reference mean and standard deviation.
struct Case {
    name: &'static str,
    law: Distribution,
    mean: f64,
    sd: f64,
}

fn cases() -> Vec<Case> {
    let case = |name, law, mean, sd| Case {
        name,
        law,
        mean,
        sd,
    };
    vec![
        case("normal", normal(300.0, 30.0), 300.0, 30.0),
        case(
            "lognormal",
            Distribution::LogNormal {
                median: 2.0,
                sigma: 0.5,
            },
            2.266_296_906_133_652_6,
            1.207_801_066_421_762_5,
        ),
        case(
            "uniform",
            Distribution::Uniform { lo: -1.0, hi: 3.0 },
            1.0,
            4.0 / 12f64.sqrt(),
        ),
        case(
            "triangular",
            Distribution::Triangular {
                lo: 0.0,
                mode: 1.0,
                hi: 4.0,
            },
            5.0 / 3.0,
            0.849_836_585_598_797_5,
        ),
        case(
            "triangular with mode = lo",
            Distribution::Triangular {
                lo: 0.0,
                mode: 0.0,
                hi: 2.0,
            },
            2.0 / 3.0,
            0.471_404_520_791_031_7,
        ),
        case(
            "weibull",
            Distribution::Weibull {
                scale: 2.0,
                shape: 1.5,
            },
            1.805_490_585_901_867_2,
            1.225_871_583_509_352_7,
        ),
        case(
            "weibull with shape < 1",
            Distribution::Weibull {
                scale: 1.0,
                shape: 0.7,
            },
            1.265_823_506_057_283_3,
            1.851_171_400_398_448_6,
        ),
        case(
            "discrete",
            Distribution::Discrete {
                values: vec![100.0, 200.0, 300.0],
                weights: vec![0.2, 0.5, 0.3],
            },
            210.0,
            70.0,
        ),
        case(
            "empirical",
            Distribution::Empirical {
                values: vec![4.0, 1.0, 8.0, 2.0, 7.0],
            },
            4.375,
            2.368_411_915_187_052,
        ),
        case(
            "truncated normal, far upper tail",
            truncated(normal(0.0, 1.0), 8.0, 9.0),
            8.121_188_992_979_797,
            0.118_947_647_235_025_67,
        ),
        case(
            "truncated normal, lower tail, unbounded below",
            truncated(normal(0.0, 1.0), f64::NEG_INFINITY, -3.0),
            -3.283_098_654_930_436_5,
            0.265_629_792_729_031_3,
        ),
        case(
            "truncated normal, both bounds",
            truncated(normal(300.0, 30.0), 0.0, 320.0),
            287.179_472_250_055_1,
            21.891_174_322_406_62,
        ),
        case(
            "truncated exponential (memoryless: mean a + scale, sd scale)",
            truncated(
                Distribution::Weibull {
                    scale: 1.0,
                    shape: 1.0,
                },
                2.0,
                f64::INFINITY,
            ),
            3.0,
            1.0,
        ),
        case(
            "truncated weibull",
            truncated(
                Distribution::Weibull {
                    scale: 2.0,
                    shape: 1.5,
                },
                1.0,
                3.0,
            ),
            1.848_691_281_036_412_6,
            0.552_625_414_261_896_3,
        ),
        case(
            "truncated lognormal",
            truncated(
                Distribution::LogNormal {
                    median: 1.0,
                    sigma: 0.5,
                },
                0.5,
                2.0,
            ),
            1.062_932_891_315_549_2,
            0.372_179_091_285_045_2,
        ),
        case(
            "truncated uniform",
            truncated(Distribution::Uniform { lo: 0.0, hi: 10.0 }, 2.0, 5.0),
            3.5,
            3.0 / 12f64.sqrt(),
        ),
        case(
            "truncated triangular",
            truncated(
                Distribution::Triangular {
                    lo: 0.0,
                    mode: 1.0,
                    hi: 4.0,
                },
                0.5,
                3.0,
            ),
            1.601_626_016_260_162_6,
            0.658_618_132_058_326_9,
        ),
        case(
            "truncated empirical",
            truncated(
                Distribution::Empirical {
                    values: vec![4.0, 1.0, 8.0, 2.0, 7.0],
                },
                2.0,
                7.5,
            ),
            4.85,
            1.768_473_918_382_739_4,
        ),
    ]
}

/// One draw from each of the streams `0..n_draws`: the way a Monte-Carlo run draws a
/// per-sample parameter, so the statistics also test the independence of the streams.
fn draws(law: &Distribution, seed: u64, n_draws: u64) -> Vec<f64> {
    (0..n_draws)
        .map(|index| SampleStream::new(seed, index).draw(law))
        .collect()
}

fn relative_error(value: f64, reference: f64) -> f64 {
    ((value - reference) / reference).abs()
}

#[test]
fn every_case_is_valid() {
    for case in cases() {
        assert_eq!(case.law.validate(), Ok(()), "{}", case.name);
    }
}

#[test]
fn closed_form_moments_match_the_references() {
    for case in cases() {
        let (mean, sd) = case.law.mean_and_sd();
        println!(
            "{:<62} mean rel. error {:.1e}, sd rel. error {:.1e}",
            case.name,
            relative_error(mean, case.mean),
            relative_error(sd, case.sd)
        );
        // Closed forms to rounding; the quadrature of a truncated law to 1e-12.
        assert!(
            relative_error(mean, case.mean) < 1e-12,
            "{}: mean {mean}",
            case.name
        );
        assert!(
            relative_error(sd, case.sd) < 1e-11,
            "{}: sd {sd}",
            case.name
        );
        assert_eq!(case.law.mean(), mean);
        assert_eq!(case.law.sd(), sd);
    }
}

#[test]
fn sample_mean_and_sd_are_within_four_standard_errors() {
    const N_DRAWS: u64 = 100_000;
    for (k, case) in cases().iter().enumerate() {
        let values = draws(&case.law, SEED + k as u64, N_DRAWS);
        let n = N_DRAWS as f64;
        let mean = values.iter().sum::<f64>() / n;
        let central = |power: i32| values.iter().map(|v| (v - mean).powi(power)).sum::<f64>() / n;
        let variance = central(2) * n / (n - 1.0);
        let sd = variance.sqrt();
        // The standard error of the sd from the fourth central moment: Var(s²) ≈ (m4 - σ⁴)/n.
        let se_mean = case.sd / n.sqrt();
        let se_sd = ((central(4) - variance * variance) / n).sqrt() / (2.0 * sd);
        println!(
            "{:<62} mean off by {:+.2} SE, sd off by {:+.2} SE",
            case.name,
            (mean - case.mean) / se_mean,
            (sd - case.sd) / se_sd
        );
        assert!(
            (mean - case.mean).abs() < 4.0 * se_mean,
            "{}: mean {mean}",
            case.name
        );
        assert!((sd - case.sd).abs() < 4.0 * se_sd, "{}: sd {sd}", case.name);
    }
}

/// The Kolmogorov–Smirnov distance between the sample's empirical cdf and the law's cdf,
/// evaluated on both sides of every jump (so also right for a discrete law, where the test is
/// conservative).
fn ks_statistic(law: &Distribution, mut sample: Vec<f64>) -> f64 {
    sample.sort_by(f64::total_cmp);
    let n = sample.len() as f64;
    let mut distance: f64 = 0.0;
    let mut first = 0;
    while first < sample.len() {
        let value = sample[first];
        let mut last = first;
        while last + 1 < sample.len() && sample[last + 1] == value {
            last += 1;
        }
        let before = law.cdf(value.next_down()) - first as f64 / n;
        let after = law.cdf(value) - (last + 1) as f64 / n;
        distance = distance.max(before.abs()).max(after.abs());
        first = last + 1;
    }
    distance
}

#[test]
fn kolmogorov_smirnov_distance_is_below_the_one_percent_critical_value() {
    const N_DRAWS: u64 = 10_000;
    let critical = 1.63 / (N_DRAWS as f64).sqrt();
    for (k, case) in cases().iter().enumerate() {
        let sample = draws(&case.law, SEED ^ (0xC0FFEE + k as u64), N_DRAWS);
        let distance = ks_statistic(&case.law, sample);
        println!(
            "{:<62} D = {distance:.5} (critical {critical:.5})",
            case.name
        );
        assert!(distance < critical, "{}: D = {distance}", case.name);
    }
}

#[test]
fn quantile_inverts_cdf() {
    for case in cases() {
        if matches!(case.law, Distribution::Discrete { .. }) {
            continue;
        }
        let (lo, hi) = case.law.support();
        // Points spread over the central 98 % of the law, where the cdf is informative.
        let lo = if lo.is_finite() {
            lo
        } else {
            case.law.quantile(0.01)
        };
        let hi = if hi.is_finite() {
            hi
        } else {
            case.law.quantile(0.99)
        };
        for i in 1..100 {
            let x = lo + (hi - lo) * f64::from(i) / 100.0;
            let back = case.law.quantile(case.law.cdf(x));
            let scale = case.sd.max(x.abs());
            assert!(
                (back - x).abs() < 1e-12 * scale,
                "{}: quantile(cdf({x})) = {back}",
                case.name
            );
        }
    }
    // The normal lower tail, far out: the cdf keeps its relative accuracy there.
    let law = normal(0.0, 1.0);
    for x in [-5.0, -10.0, -20.0, -30.0, -37.0] {
        let back = law.quantile(law.cdf(x));
        assert!(
            relative_error(back, x) < 1e-13,
            "quantile(cdf({x})) = {back}"
        );
    }
    // And the upper tail of a law truncated there, through its survival function.
    let far = truncated(normal(0.0, 1.0), 8.0, 9.0);
    for x in [8.001, 8.1, 8.5, 8.9, 8.999] {
        let back = far.quantile(far.cdf(x));
        assert!(
            relative_error(back, x) < 1e-13,
            "quantile(cdf({x})) = {back}"
        );
    }
}

#[test]
fn the_discrete_quantile_returns_each_value_at_its_cdf() {
    let law = Distribution::Discrete {
        values: vec![300.0, 100.0, 200.0, 400.0],
        weights: vec![0.3, 0.2, 0.5, 0.0],
    };
    for value in [100.0, 200.0, 300.0] {
        assert_eq!(law.quantile(law.cdf(value)), value);
    }
    // The value of weight 0 is never drawn, not even at the top.
    assert_eq!(law.quantile(1.0 - f64::EPSILON / 2.0), 300.0);
    assert_eq!(law.support(), (100.0, 300.0));
}

#[test]
fn normal_quantile_matches_published_values() {
    // The first two are the published values (for the decimal p); the others are from
    // mpmath at 50 digits, for the double nearest to the p written.
    let published = [
        (0.975, 1.959_963_984_540_054),
        (1e-10, -6.361_340_902_404_056),
        (0.3, -0.524_400_512_708_040_8),
        (0.9, 1.281_551_565_544_600_6),
        (0.024_25, -1.972_961_051_311_884_8),
        // The double nearest to 0.5000000001 is 0.5 + 1.0000000827e-10.
        (0.500_000_000_1, 2.506_628_482_030_354e-10),
        (1e-17, -8.493_793_224_109_598),
        (1e-50, -14.933_337_534_788_489),
        (1e-300, -37.047_096_299_361_2),
    ];
    for (p, expected) in published {
        let z = standard_normal_quantile(p);
        println!("Φ⁻¹({p:e}) rel. error {:.1e}", relative_error(z, expected));
        assert!(relative_error(z, expected) < 1e-14, "Φ⁻¹({p}) = {z}");
    }
    // Its inverse, the cdf through erfc, in the far tail and at the centre.
    assert!(relative_error(standard_normal_cdf(-8.0), 6.220_960_574_271_784e-16) < 1e-14);
    assert!(relative_error(standard_normal_cdf(-9.0), 1.128_588_405_953_840_6e-19) < 1e-14);
    assert!((standard_normal_cdf(1.959_963_984_540_054) - 0.975).abs() < 1e-16);
    assert_eq!(standard_normal_quantile(0.5), 0.0);
    assert_eq!(standard_normal_quantile(0.0), f64::NEG_INFINITY);
    assert_eq!(standard_normal_quantile(1.0), f64::INFINITY);
    assert!(standard_normal_quantile(f64::NAN).is_nan());
}

#[test]
fn other_cdfs_match_closed_forms() {
    let lognormal = Distribution::LogNormal {
        median: 2.0,
        sigma: 0.5,
    };
    assert!(relative_error(lognormal.cdf(3.0), 0.791_297_126_615_528_7) < 1e-14);
    assert_eq!(lognormal.cdf(2.0), 0.5);
    let weibull = Distribution::Weibull {
        scale: 2.0,
        shape: 1.5,
    };
    assert!(relative_error(weibull.cdf(1.0), 0.297_811_498_673_440_4) < 1e-14);
    let triangular = Distribution::Triangular {
        lo: 0.0,
        mode: 1.0,
        hi: 4.0,
    };
    // The share left of the mode is (mode - lo)/(hi - lo).
    assert_eq!(triangular.cdf(1.0), 0.25);
    assert_eq!(triangular.quantile(0.25), 1.0);
    assert!((triangular.cdf(3.0) - (1.0 - 1.0 / 12.0)).abs() < 1e-15);
    let uniform = Distribution::Uniform { lo: -1.0, hi: 3.0 };
    assert_eq!(uniform.cdf(0.0), 0.25);
    assert_eq!(uniform.survival(0.0), 0.75);
    // The truncated far tail: (S(8) - S(x)) / (S(8) - S(9)), from the survival values.
    let far = truncated(normal(0.0, 1.0), 8.0, 9.0);
    let s8 = 6.220_960_574_271_784e-16;
    let s9 = 1.128_588_405_953_840_6e-19;
    let s_at = 0.5 * libm::erfc(8.5 / std::f64::consts::SQRT_2);
    assert!(relative_error(far.cdf(8.5), (s8 - s_at) / (s8 - s9)) < 1e-13);
    assert!(relative_error(far.survival(8.5), (s_at - s9) / (s8 - s9)) < 1e-13);
}

#[test]
fn truncated_laws_stay_inside_their_bounds() {
    let laws = [
        truncated(normal(0.0, 1.0), 8.0, 9.0),
        truncated(normal(0.0, 1.0), -9.0, -8.0),
        truncated(normal(0.0, 1.0), 30.0, f64::INFINITY),
        truncated(normal(300.0, 30.0), 0.0, 320.0),
        truncated(
            Distribution::Weibull {
                scale: 1.0,
                shape: 3.0,
            },
            2.5,
            2.6,
        ),
        truncated(
            Distribution::LogNormal {
                median: 1.0,
                sigma: 1.0,
            },
            100.0,
            f64::INFINITY,
        ),
    ];
    // The extreme uniforms the stream can give, then 10^5 draws.
    let extremes = [uniform_from_bits(0), uniform_from_bits(u64::MAX), 0.5];
    for (k, law) in laws.iter().enumerate() {
        let Distribution::Truncated { lo, hi, .. } = law else {
            unreachable!("all truncated");
        };
        assert_eq!(law.validate(), Ok(()), "{law:?}");
        let mut stream = SampleStream::new(SEED, k as u64);
        let values = extremes
            .iter()
            .map(|u| law.sample(*u))
            .chain((0..100_000).map(|_| stream.draw(law)));
        for value in values {
            assert!(*lo <= value && value <= *hi, "{law:?} drew {value}");
        }
    }
    // The far tail is not only inside but has the right shape: the mean of 10^5 draws from
    // [30, inf) is within 4 SE of the closed form (sd about 1/30).
    let tail = &laws[2];
    let values = draws(tail, SEED, 100_000);
    let mean = values.iter().sum::<f64>() / 1e5;
    let (expected_mean, expected_sd) = tail.mean_and_sd();
    // The inverse Mills ratio at 30, from its asymptotic series x + 1/x - 2/x^3 + 10/x^5.
    let mills = 30.0 + 1.0 / 30.0 - 2.0 / 27_000.0 + 10.0 / 24_300_000.0;
    assert!(
        relative_error(expected_mean, mills) < 1e-9,
        "{expected_mean}"
    );
    assert!(
        (mean - expected_mean).abs() < 4.0 * expected_sd / 1e5f64.sqrt(),
        "{mean}"
    );
}

#[test]
fn discrete_frequencies_are_within_four_standard_errors() {
    const N_DRAWS: u64 = 100_000;
    let values = [100.0, 200.0, 300.0];
    let probabilities = [0.2, 0.5, 0.3];
    // Unnormalised weights, in another order: normalised internally.
    let law = Distribution::Discrete {
        values: vec![300.0, 100.0, 200.0],
        weights: vec![3.0, 2.0, 5.0],
    };
    let sample = draws(&law, SEED, N_DRAWS);
    let n = N_DRAWS as f64;
    for (value, probability) in values.iter().zip(probabilities) {
        let frequency = sample.iter().filter(|v| *v == value).count() as f64 / n;
        let standard_error = (probability * (1.0 - probability) / n).sqrt();
        println!(
            "P({value}) = {probability}: frequency {frequency:.5}, off by {:+.2} SE",
            (frequency - probability) / standard_error
        );
        assert!((frequency - probability).abs() < 4.0 * standard_error);
    }
    assert!(sample.iter().all(|v| values.contains(v)));
}

#[test]
fn empirical_quantile_follows_its_documented_definition() {
    // Sorted: 1, 2, 4, 7, 8; h = 4u, Q = x_k + (h - k)(x_{k+1} - x_k).
    let law = Distribution::Empirical {
        values: vec![4.0, 1.0, 8.0, 2.0, 7.0],
    };
    let expected = [
        (0.1, 1.4),
        (0.25, 2.0),
        (0.5, 4.0),
        (0.6, 5.2),
        (0.99, 7.96),
    ];
    for (u, value) in expected {
        assert!(
            (law.quantile(u) - value).abs() < 1e-14,
            "Q({u}) = {}",
            law.quantile(u)
        );
    }
    assert_eq!(law.quantile(0.0), 1.0);
    assert_eq!(law.quantile(1.0), 8.0);
    assert_eq!(law.cdf(0.999), 0.0);
    assert_eq!(law.cdf(8.0), 1.0);
    assert!((law.cdf(5.5) - 0.625).abs() < 1e-15);
    // Tied observations: the cdf jumps over the tie, the quantile is flat across it.
    let tied = Distribution::Empirical {
        values: vec![1.0, 2.0, 2.0, 3.0],
    };
    assert!((tied.cdf(2.0_f64.next_down()) - 1.0 / 3.0).abs() < 1e-15);
    assert!((tied.cdf(2.0) - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!(tied.quantile(0.4), 2.0);
    assert_eq!(tied.quantile(0.6), 2.0);
    // One observation is a constant.
    let constant = Distribution::Empirical { values: vec![7.0] };
    assert_eq!(constant.sample(0.3), 7.0);
    assert_eq!(constant.mean_and_sd(), (7.0, 0.0));
    // The constructor sorts once, the law is the same.
    let built = Distribution::empirical(vec![4.0, 1.0, 8.0, 2.0, 7.0]).expect("valid");
    assert_eq!(
        built,
        Distribution::Empirical {
            values: vec![1.0, 2.0, 4.0, 7.0, 8.0]
        }
    );
    assert_eq!(built.quantile(0.6), law.quantile(0.6));
}

#[test]
fn correlated_normals_have_the_requested_correlations() {
    const N_DRAWS: u64 = 100_000;
    // (0, 2) unspecified, so 0.
    let pairs = [(0, 1, 0.6), (2, 1, -0.4)];
    let normals = CorrelatedNormals::new(3, &pairs).expect("positive definite");
    let mut samples = Vec::with_capacity(N_DRAWS as usize);
    for index in 0..N_DRAWS {
        let mut stream = SampleStream::new(SEED, index);
        let mut z = [0.0; 3];
        for value in &mut z {
            *value = stream.standard_normal();
        }
        normals.apply(&mut z).expect("three factors");
        samples.push(z);
    }
    let n = N_DRAWS as f64;
    let correlation = |i: usize, j: usize| {
        let mean = |k: usize| samples.iter().map(|z| z[k]).sum::<f64>() / n;
        let (mi, mj) = (mean(i), mean(j));
        let cov = |a: usize, ma: f64, b: usize, mb: f64| {
            samples
                .iter()
                .map(|z| (z[a] - ma) * (z[b] - mb))
                .sum::<f64>()
                / n
        };
        cov(i, mi, j, mj) / (cov(i, mi, i, mi) * cov(j, mj, j, mj)).sqrt()
    };
    let tolerance = 4.0 / n.sqrt();
    for (i, j, rho) in [(0, 1, 0.6), (1, 2, -0.4), (0, 2, 0.0)] {
        let r = correlation(i, j);
        println!(
            "ρ({i}, {j}) = {rho}: sample {r:+.5}, off by {:+.5}",
            r - rho
        );
        assert!((r - rho).abs() < tolerance, "ρ({i}, {j}) = {r}");
    }
    // Unit variances are kept (the diagonal of L Lᵀ is 1): within 4 SE of 1, SE = sqrt(2/n).
    for k in 0..3 {
        let variance = samples.iter().map(|z| z[k] * z[k]).sum::<f64>() / n;
        assert!(
            (variance - 1.0).abs() < 4.0 * (2.0 / n).sqrt(),
            "var {k} = {variance}"
        );
    }
    // For lognormal laws the correlation is that of the logarithms.
    let law = Distribution::LogNormal {
        median: 3.0,
        sigma: 0.2,
    };
    let z = samples[17];
    let x = law.from_standard_normal(z[0]).expect("lognormal");
    assert!(relative_error((x / 3.0).ln() / 0.2, z[0]) < 1e-12);
    assert!(law.is_gaussian());
    assert_eq!(
        Distribution::Uniform { lo: 0.0, hi: 1.0 }.from_standard_normal(0.0),
        None
    );
}

#[test]
fn uncorrelated_factors_keep_their_bits() {
    let normals = CorrelatedNormals::new(3, &[(0, 2, 0.5)]).expect("valid");
    let mut z = [0.3, -1.7, 2.2];
    normals.apply(&mut z).expect("three factors");
    assert_eq!(z[1], -1.7);
    assert_eq!(z[0], 0.3);
    let none = CorrelatedNormals::new(2, &[]).expect("identity");
    let mut w = [0.1, 0.2];
    none.apply(&mut w).expect("two factors");
    assert_eq!(w, [0.1, 0.2]);
    assert_eq!(
        none.apply(&mut [0.0; 3]),
        Err(CorrelationError::LengthMismatch {
            n_factors: 2,
            length: 3
        })
    );
}

#[test]
fn a_non_positive_definite_matrix_is_rejected_with_a_helpful_message() {
    // Each pair alone is fine; together, 0 and 2 cannot both be close to 1 and opposite.
    let pairs = [(0, 1, 0.9), (1, 2, 0.9), (0, 2, -0.9)];
    let error = CorrelatedNormals::new(3, &pairs).expect_err("not positive definite");
    let CorrelationError::NotPositiveDefinite {
        minor_size,
        factors,
        conditional_variance,
    } = &error
    else {
        panic!("wrong error: {error:?}");
    };
    assert_eq!(*minor_size, 3);
    assert_eq!(factors, &[0, 1, 2]);
    // det R / det R₂ = (1 - 3·0.81 - 2·0.729) / 0.19 = -3.078/0.19 + 0.19... computed directly:
    // the pivot is 1 - l20² - l21² with l20 = -0.9, l21 = (0.9 - 0.9·(-0.9)) / sqrt(0.19).
    let l21 = (0.9 + 0.81) / 0.19f64.sqrt();
    let pivot = 1.0 - 0.81 - l21 * l21;
    assert!(
        (conditional_variance - pivot).abs() < 1e-12,
        "{conditional_variance}"
    );
    let message = error.to_string();
    println!("{message}");
    assert!(message.contains("not positive definite"), "{message}");
    assert!(message.contains("factors 0, 1 and 2"), "{message}");
    assert!(message.contains("3×3"), "{message}");
}

#[test]
fn invalid_correlations_give_their_specific_errors() {
    type Pairs = &'static [(usize, usize, f64)];
    let cases: [(Pairs, CorrelationError); 6] = [
        (
            &[(0, 3, 0.1)],
            CorrelationError::FactorOutOfRange {
                factor: 3,
                n_factors: 3,
            },
        ),
        (
            &[(1, 1, 0.1)],
            CorrelationError::SelfCorrelation { factor: 1 },
        ),
        (
            &[(0, 1, 1.0)],
            CorrelationError::ValueOutOfRange {
                first: 0,
                second: 1,
                value: 1.0,
            },
        ),
        (
            &[(0, 1, -1.5)],
            CorrelationError::ValueOutOfRange {
                first: 0,
                second: 1,
                value: -1.5,
            },
        ),
        (
            &[(0, 1, 0.5), (1, 0, 0.4)],
            CorrelationError::Conflicting {
                first: 1,
                second: 0,
                value: 0.5,
                other: 0.4,
            },
        ),
        (
            &[(0, 1, 0.999_999_999_999_9)],
            CorrelationError::NotPositiveDefinite {
                minor_size: 2,
                factors: vec![0, 1],
                conditional_variance: 1.0 - 0.999_999_999_999_9f64 * 0.999_999_999_999_9,
            },
        ),
    ];
    for (pairs, expected) in cases {
        assert_eq!(CorrelatedNormals::new(3, pairs), Err(expected));
    }
    // The same pair twice with the same value is fine.
    assert!(CorrelatedNormals::new(2, &[(0, 1, 0.5), (1, 0, 0.5)]).is_ok());
    assert!(CorrelatedNormals::new(3, &[(0, 1, f64::NAN)]).is_err());
    let message = CorrelatedNormals::new(2, &[(0, 1, -1.0)])
        .expect_err("perfect correlation")
        .to_string();
    assert!(
        message.contains("strictly between -1 and 1 (got -1"),
        "{message}"
    );
}

#[test]
fn streams_are_reproducible_and_distinct() {
    let sequence = |seed, index| {
        let mut stream = SampleStream::new(seed, index);
        (0..1000).map(|_| stream.next_bits()).collect::<Vec<u64>>()
    };
    assert_eq!(sequence(SEED, 7), sequence(SEED, 7));
    assert_ne!(sequence(SEED, 7), sequence(SEED, 8));
    assert_ne!(sequence(SEED, 7), sequence(SEED + 1, 7));
    // No two of 1000 neighbouring streams share even their first output.
    let mut firsts: Vec<u64> = (0..1000)
        .map(|index| SampleStream::new(SEED, index).next_bits())
        .collect();
    firsts.sort_unstable();
    firsts.dedup();
    assert_eq!(firsts.len(), 1000);
    // Mixed draws replay identically.
    let law = normal(300.0, 30.0);
    let mut a = SampleStream::new(1, u64::MAX);
    let mut b = SampleStream::new(1, u64::MAX);
    for _ in 0..100 {
        assert_eq!(a.draw(&law).to_bits(), b.draw(&law).to_bits());
        assert_eq!(a.standard_normal().to_bits(), b.standard_normal().to_bits());
    }
    assert_eq!((a.seed(), a.sample_index()), (1, u64::MAX));
    assert!(stream_description().contains("ChaCha8"));
}

#[test]
fn uniforms_are_strictly_inside_the_unit_interval() {
    let grid = 2f64.powi(-53);
    assert_eq!(uniform_from_bits(0), grid / 2.0);
    assert_eq!(uniform_from_bits((1 << 11) - 1), grid / 2.0);
    assert_eq!(uniform_from_bits(1 << 11), grid);
    assert_eq!(uniform_from_bits(u64::MAX), 1.0 - grid);
    assert!(uniform_from_bits(u64::MAX) < 1.0);
    // The top 53 bits, exactly.
    assert_eq!(uniform_from_bits(1 << 63), 0.5);
    let mut stream = SampleStream::new(SEED, 0);
    let mut sum = 0.0;
    for _ in 0..100_000 {
        let u = stream.uniform();
        assert!(u > 0.0 && u < 1.0);
        sum += u;
    }
    // Mean 1/2 within 4 SE (SE = sqrt(1/12 / n)).
    assert!((sum / 1e5 - 0.5).abs() < 4.0 * (1.0 / 12.0 / 1e5f64).sqrt());
    // The normal tails the stream can reach are finite.
    assert!(standard_normal_quantile(uniform_from_bits(0)).is_finite());
    assert!(standard_normal_quantile(uniform_from_bits(u64::MAX)).is_finite());
}

/// An independent ChaCha block function (Bernstein 2008), original layout: words 12 and 13 the
/// 64-bit block counter, 14 and 15 the 64-bit stream id.
fn chacha_block(key: &[u32; 8], counter: u64, stream: u64, rounds: usize) -> [u32; 16] {
    fn quarter_round(s: &mut [u32; 16], a: usize, b: usize, c: usize, d: usize) {
        s[a] = s[a].wrapping_add(s[b]);
        s[d] = (s[d] ^ s[a]).rotate_left(16);
        s[c] = s[c].wrapping_add(s[d]);
        s[b] = (s[b] ^ s[c]).rotate_left(12);
        s[a] = s[a].wrapping_add(s[b]);
        s[d] = (s[d] ^ s[a]).rotate_left(8);
        s[c] = s[c].wrapping_add(s[d]);
        s[b] = (s[b] ^ s[c]).rotate_left(7);
    }
    let mut input = [0u32; 16];
    input[..4].copy_from_slice(&[0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574]);
    input[4..12].copy_from_slice(key);
    input[12] = counter as u32;
    input[13] = (counter >> 32) as u32;
    input[14] = stream as u32;
    input[15] = (stream >> 32) as u32;
    let mut state = input;
    for _ in 0..rounds / 2 {
        quarter_round(&mut state, 0, 4, 8, 12);
        quarter_round(&mut state, 1, 5, 9, 13);
        quarter_round(&mut state, 2, 6, 10, 14);
        quarter_round(&mut state, 3, 7, 11, 15);
        quarter_round(&mut state, 0, 5, 10, 15);
        quarter_round(&mut state, 1, 6, 11, 12);
        quarter_round(&mut state, 2, 7, 8, 13);
        quarter_round(&mut state, 3, 4, 9, 14);
    }
    for (word, start) in state.iter_mut().zip(input) {
        *word = word.wrapping_add(start);
    }
    state
}

#[test]
fn the_reference_chacha_matches_rfc_8439() {
    // RFC 8439 section 2.3.2: key bytes 00..1f, nonce 00 00 00 09 00 00 00 4a 00 00 00 00,
    // counter 1, ChaCha20; in the 64/64 layout the nonce's first word is the counter's top.
    let key: [u32; 8] =
        std::array::from_fn(|i| u32::from_le_bytes(std::array::from_fn(|b| (4 * i + b) as u8)));
    let block = chacha_block(&key, 0x0900_0000_0000_0001, 0x4a00_0000, 20);
    assert_eq!(
        block,
        [
            0xe4e7_f110,
            0x1559_3bd1,
            0x1fdd_0f50,
            0xc471_20a3,
            0xc7f4_d1c7,
            0x0368_c033,
            0x9aaa_2204,
            0x4e6c_d4c3,
            0x4664_82d2,
            0x09aa_9f07,
            0x05d7_c214,
            0xa202_8bd9,
            0xd19c_12b5,
            0xb94e_16de,
            0xe883_d0cb,
            0x4e3c_50a2
        ]
    );
}

#[test]
fn streams_follow_the_documented_derivation() {
    // key = 4 SplitMix64 outputs from the seed, little-endian; ChaCha8, stream = sample index,
    // counter from 0; each 64-bit output is two keystream words, the first the low half.
    fn split_mix_64(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    for (seed, index) in [(0, 0), (SEED, 12_345), (u64::MAX, u64::MAX - 3)] {
        let mut state = seed;
        let mut key = [0u32; 8];
        for pair in key.chunks_exact_mut(2) {
            let word = split_mix_64(&mut state);
            pair[0] = word as u32;
            pair[1] = (word >> 32) as u32;
        }
        let mut stream = SampleStream::new(seed, index);
        // 10 blocks, across the generator's 4-block buffer boundaries.
        for counter in 0..10 {
            let block = chacha_block(&key, counter, index, 8);
            for pair in block.chunks_exact(2) {
                let expected = u64::from(pair[0]) | (u64::from(pair[1]) << 32);
                assert_eq!(stream.next_bits(), expected, "seed {seed}, index {index}");
            }
        }
    }
}

#[test]
fn invalid_laws_give_their_specific_errors() {
    use DistributionError as E;
    let nan = f64::NAN;
    let cases = [
        (
            normal(0.0, -3.0),
            E::NotPositive {
                argument: "the standard deviation",
                value: -3.0,
            },
            "the standard deviation must be positive (got -3)",
        ),
        (
            normal(0.0, 0.0),
            E::NotPositive {
                argument: "the standard deviation",
                value: 0.0,
            },
            "the standard deviation must be positive (got 0)",
        ),
        (
            normal(f64::INFINITY, 1.0),
            E::NotFinite {
                argument: "the mean",
                value: f64::INFINITY,
            },
            "the mean must be finite (got inf)",
        ),
        (
            Distribution::LogNormal {
                median: -1.0,
                sigma: 0.1,
            },
            E::NotPositive {
                argument: "the median",
                value: -1.0,
            },
            "the median must be positive (got -1)",
        ),
        (
            Distribution::LogNormal {
                median: 1.0,
                sigma: 0.0,
            },
            E::NotPositive {
                argument: "sigma (the standard deviation of ln x)",
                value: 0.0,
            },
            "sigma (the standard deviation of ln x) must be positive (got 0)",
        ),
        (
            Distribution::Uniform { lo: 5.0, hi: 2.0 },
            E::BoundsNotOrdered { lo: 5.0, hi: 2.0 },
            "the lower bound must be below the upper bound (got lo = 5, hi = 2)",
        ),
        (
            Distribution::Uniform { lo: 2.0, hi: 2.0 },
            E::BoundsNotOrdered { lo: 2.0, hi: 2.0 },
            "the lower bound must be below the upper bound (got lo = 2, hi = 2)",
        ),
        (
            Distribution::Uniform {
                lo: -1e308,
                hi: 1e308,
            },
            E::BoundsTooFarApart {
                lo: -1e308,
                hi: 1e308,
            },
            "the bounds are too far apart",
        ),
        (
            Distribution::Triangular {
                lo: 0.0,
                mode: 7.0,
                hi: 5.0,
            },
            E::ModeOutsideBounds {
                lo: 0.0,
                mode: 7.0,
                hi: 5.0,
            },
            "the mode must lie between the lower and the upper bound (got mode = 7 with lo = 0, hi = 5)",
        ),
        (
            Distribution::Triangular {
                lo: 0.0,
                mode: nan,
                hi: 5.0,
            },
            E::NotFinite {
                argument: "the mode",
                value: nan,
            },
            "the mode must be finite (got NaN)",
        ),
        (
            Distribution::Weibull {
                scale: 1.0,
                shape: -2.0,
            },
            E::NotPositive {
                argument: "the shape",
                value: -2.0,
            },
            "the shape must be positive (got -2)",
        ),
        (
            Distribution::Weibull {
                scale: nan,
                shape: 2.0,
            },
            E::NotFinite {
                argument: "the scale",
                value: nan,
            },
            "the scale must be finite (got NaN)",
        ),
        (
            Distribution::Discrete {
                values: vec![],
                weights: vec![],
            },
            E::EmptyList { list: "values" },
            "the list of values must not be empty",
        ),
        (
            Distribution::Discrete {
                values: vec![1.0, 2.0, 3.0],
                weights: vec![1.0, 2.0],
            },
            E::WeightCountMismatch {
                n_values: 3,
                n_weights: 2,
            },
            "there must be one weight per value (got 3 values and 2 weights)",
        ),
        (
            Distribution::Discrete {
                values: vec![1.0, 2.0],
                weights: vec![1.0, -0.5],
            },
            E::NegativeWeight {
                index: 1,
                value: -0.5,
            },
            "the weights must not be negative (weight 2 is -0.5)",
        ),
        (
            Distribution::Discrete {
                values: vec![1.0, 2.0],
                weights: vec![0.0, 0.0],
            },
            E::WeightSumNotPositive { sum: 0.0 },
            "the weights must have a positive, finite sum (got 0)",
        ),
        (
            Distribution::Discrete {
                values: vec![1.0, 2.0],
                weights: vec![1e308, 1e308],
            },
            E::WeightSumNotPositive { sum: f64::INFINITY },
            "the weights must have a positive, finite sum (got inf)",
        ),
        (
            Distribution::Discrete {
                values: vec![1.0, f64::INFINITY],
                weights: vec![1.0, 1.0],
            },
            E::EntryNotFinite {
                entry: "value",
                index: 1,
                value: f64::INFINITY,
            },
            "value 2 must be finite (got inf)",
        ),
        (
            Distribution::Discrete {
                values: vec![1.0, 2.0],
                weights: vec![nan, 1.0],
            },
            E::EntryNotFinite {
                entry: "weight",
                index: 0,
                value: nan,
            },
            "weight 1 must be finite (got NaN)",
        ),
        (
            Distribution::Empirical { values: vec![] },
            E::EmptyList {
                list: "observations",
            },
            "the list of observations must not be empty",
        ),
        (
            Distribution::Empirical {
                values: vec![1.0, 2.0, nan],
            },
            E::EntryNotFinite {
                entry: "observation",
                index: 2,
                value: nan,
            },
            "observation 3 must be finite (got NaN)",
        ),
        (
            truncated(normal(0.0, -1.0), 0.0, 1.0),
            E::NotPositive {
                argument: "the standard deviation",
                value: -1.0,
            },
            "the standard deviation must be positive (got -1)",
        ),
        (
            truncated(
                Distribution::Discrete {
                    values: vec![1.0, 2.0],
                    weights: vec![1.0, 1.0],
                },
                0.0,
                1.5,
            ),
            E::NotTruncatable { base: "discrete" },
            "only a continuous law can be truncated (got a discrete law",
        ),
        (
            truncated(truncated(normal(0.0, 1.0), 0.0, 2.0), 0.5, 1.0),
            E::NotTruncatable { base: "truncated" },
            "a truncated law cannot be truncated again",
        ),
        (
            truncated(normal(0.0, 1.0), nan, 1.0),
            E::TruncationBoundNaN { bound: "lower" },
            "the lower truncation bound must be a number (got NaN)",
        ),
        (
            truncated(normal(0.0, 1.0), 0.0, nan),
            E::TruncationBoundNaN { bound: "upper" },
            "the upper truncation bound must be a number (got NaN)",
        ),
        (
            truncated(normal(0.0, 1.0), 3.0, 1.0),
            E::TruncationBoundsNotOrdered { lo: 3.0, hi: 1.0 },
            "the lower truncation bound must be below the upper one (got lo = 3, hi = 1)",
        ),
        (
            truncated(normal(0.0, 1.0), 40.0, 41.0),
            E::TruncationMassTooSmall {
                lo: 40.0,
                hi: 41.0,
                mass: 0.0,
            },
            "the truncation interval [40, 41] holds a probability of 0 under the base law",
        ),
        (
            truncated(Distribution::Uniform { lo: 0.0, hi: 1.0 }, 2.0, 3.0),
            E::TruncationMassTooSmall {
                lo: 2.0,
                hi: 3.0,
                mass: 0.0,
            },
            "the truncation interval [2, 3] holds a probability of 0",
        ),
    ];
    for (law, expected, message) in cases {
        let error = law.validate().expect_err("invalid");
        // NaN != NaN, so the variants with a NaN value compare through their Debug text.
        assert_eq!(format!("{error:?}"), format!("{expected:?}"), "{law:?}");
        let text = error.to_string();
        assert!(
            text.starts_with(message),
            "{text:?} does not start with {message:?}"
        );
        // An invalid law has no moments, and sampling it does not panic.
        assert!(law.mean().is_nan());
        let _ = law.sample(0.5);
        let _ = law.cdf(0.5);
    }
    // A far-tail interval is not "vanishingly small": its mass is 6.2e-16 > MIN_TRUNCATED_MASS.
    let far = truncated(normal(0.0, 1.0), 8.0, 9.0);
    assert_eq!(far.validate(), Ok(()));
    const { assert!(MIN_TRUNCATED_MASS < 6e-16) };
}
