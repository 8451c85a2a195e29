//! Every mergeable statistic reads back from JSON to the same bits, so shard summaries merge
//! exactly after a round trip through files; malformed JSON is an error, not a panic.

use emtm_runtime::monte_carlo::stats::exact_sum::ExactSum;
use emtm_runtime::monte_carlo::stats::histogram::Histogram;
use emtm_runtime::monte_carlo::stats::rainflow::*;
use emtm_runtime::monte_carlo::stats::sketch::*;
use emtm_runtime::monte_carlo::stats::summary::*;

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[test]
fn every_type_round_trips_exactly_through_serde_json() {
    let mut state = 3;
    for round in 0..200 {
        let n = (splitmix64(&mut state) % 5000) as usize;
        let values: Vec<f64> = (0..n)
            .map(|_| {
                let bits = splitmix64(&mut state);
                let x = f64::from_bits(bits);
                if splitmix64(&mut state).is_multiple_of(3) {
                    x
                } else {
                    ((bits >> 11) as f64 * 2f64.powi(-53) - 0.3) * 1e3
                }
            })
            .collect();
        let thresholds = [f64::from_bits(splitmix64(&mut state) >> 2), 0.1, -1e-300];
        let mut stats = ScalarStats::new(
            &thresholds,
            SketchConfig::new(2 + (round % 300)).expect("test data"),
        )
        .expect("test data");
        let mut sum = ExactSum::new();
        let mut hist = Histogram::new(-0.3e3, 0.7e3 + 1e-9, 17).expect("test data");
        for v in &values {
            stats.add(*v);
            sum.add(*v);
            hist.add(*v);
        }
        let text = serde_json::to_string(&stats).expect("test data");
        let back: ScalarStats = serde_json::from_str(&text).expect("test data");
        assert_eq!(back, stats, "round {round}");
        assert_eq!(
            back.mean().map(f64::to_bits),
            stats.mean().map(f64::to_bits)
        );
        let text = serde_json::to_string(&sum).expect("test data");
        let back: ExactSum = serde_json::from_str(&text).expect("test data");
        assert_eq!(back, sum);
        let back: Histogram =
            serde_json::from_str(&serde_json::to_string(&hist).expect("test data"))
                .expect("test data");
        assert_eq!(back, hist);
        let mut matrix =
            RainflowMatrix::new(0.1 + 0.2, 7, -1.0 / 3.0, 1.0 / 7.0, 5).expect("test data");
        for c in count_cycles(
            &values
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect::<Vec<_>>(),
        )
        .expect("test data")
        {
            matrix.add(&c);
        }
        let back: RainflowMatrix =
            serde_json::from_str(&serde_json::to_string(&matrix).expect("test data"))
                .expect("test data");
        assert_eq!(back, matrix);
    }
}

#[test]
fn malformed_json_is_an_error_not_a_panic() {
    let st = ScalarStats::new(&[1.0], SketchConfig::default()).expect("test data");
    let text = serde_json::to_string(&st).expect("test data");
    for broken in [
        text.replace("\"1.0\"", "1.0"),
        text.replace("0x0p+0", "0xzz"),
        text.replace("\"n\":0", "\"n\":5"),
        text.replace("4096", "1"),
    ] {
        assert!(
            serde_json::from_str::<ScalarStats>(&broken).is_err(),
            "{broken}"
        );
    }
}
