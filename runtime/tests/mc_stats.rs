//! End-to-end check of the Monte-Carlo statistics as `emtm run` and `emtm merge` use them:
//! per-sample results reduced on thread pools of different sizes (rayon's fold/reduce, whose
//! grouping depends on scheduling) and in shards merged afterwards must give statistics equal,
//! field by field and in every derived number, to a sequential reduction.

use emtm_runtime::monte_carlo::stats::{
    Histogram, RainflowCounter, RainflowMatrix, ReversalFilter, ScalarStats, SketchConfig, fit_all,
};
use rayon::prelude::*;

const N_SAMPLES: u64 = 4000;

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn uniform(state: &mut u64) -> f64 {
    ((splitmix64(state) >> 11) as f64 + 0.5) * 2f64.powi(-53)
}

/// Everything reduced over the samples.
#[derive(Clone, Debug, PartialEq)]
struct Results {
    peak: ScalarStats,
    peak_histogram: Histogram,
    loading_blocks: RainflowMatrix,
}

impl Results {
    fn empty() -> Results {
        Results {
            peak: ScalarStats::new(&[8.0, 10.0, 12.0], SketchConfig::new(256).expect("valid"))
                .expect("valid"),
            peak_histogram: Histogram::new(0.0, 20.0, 40).expect("valid"),
            loading_blocks: RainflowMatrix::new(20.0, 20, -10.0, 10.0, 10).expect("valid"),
        }
    }

    /// Simulates sample `index` (a load history from its own random stream) and adds it.
    fn add_sample(mut self, index: u64) -> Results {
        let mut state = index.wrapping_mul(0xA076_1D64_78BD_642F);
        let amplitude = 3.0 + 2.0 * uniform(&mut state);
        let mut filter = ReversalFilter::new();
        let mut counter = RainflowCounter::new();
        let mut peak = f64::NEG_INFINITY;
        let matrix = &mut self.loading_blocks;
        for step in 0..300 {
            let time = f64::from(step) * 0.05;
            let load = amplitude * (time * 1.3).sin() + 1.5 * (uniform(&mut state) - 0.5);
            peak = peak.max(load);
            if let Some(reversal) = filter.push(load).expect("finite load") {
                counter
                    .push(reversal, |cycle| matrix.add(&cycle))
                    .expect("finite load");
            }
        }
        if let Some(reversal) = filter.finish() {
            counter
                .push(reversal, |cycle| matrix.add(&cycle))
                .expect("finite load");
        }
        counter.finish(|cycle| matrix.add(&cycle));
        // A lognormal-ish positive summary value, with the occasional failed sample.
        let summary = if index.is_multiple_of(997) {
            f64::NAN
        } else {
            peak * 2.0
        };
        self.peak.add(summary);
        self.peak_histogram.add(summary);
        self
    }

    fn merge(mut self, other: Results) -> Results {
        self.peak.merge(&other.peak).expect("same configuration");
        self.peak_histogram
            .merge(&other.peak_histogram)
            .expect("same bins");
        self.loading_blocks
            .merge(&other.loading_blocks)
            .expect("same bins");
        self
    }
}

fn sequential(indices: std::ops::Range<u64>) -> Results {
    indices.fold(Results::empty(), Results::add_sample)
}

fn parallel(indices: std::ops::Range<u64>, n_threads: usize) -> Results {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n_threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        indices
            .into_par_iter()
            .fold(Results::empty, Results::add_sample)
            .reduce(Results::empty, Results::merge)
    })
}

#[test]
fn thread_counts_and_shards_give_identical_statistics() {
    let reference = sequential(0..N_SAMPLES);
    assert_eq!(
        reference.peak.n() + reference.peak.n_non_finite(),
        N_SAMPLES
    );
    assert!(reference.peak.n_non_finite() > 0);
    assert!(
        !reference.peak.sketch().is_exact(),
        "the sketch must have coarsened for the test to mean something"
    );

    for n_threads in [1, 2, 3] {
        assert_eq!(
            parallel(0..N_SAMPLES, n_threads),
            reference,
            "{n_threads} threads"
        );
    }
    // Shards k/n: contiguous slices of the sample indices, each on its own pool, merged in
    // reverse order.
    for n_shards in [2u64, 3, 7] {
        let bounds: Vec<u64> = (0..=n_shards)
            .map(|shard| shard * N_SAMPLES / n_shards)
            .collect();
        let shards: Vec<Results> = bounds
            .windows(2)
            .enumerate()
            .map(|(shard, range)| parallel(range[0]..range[1], 1 + shard % 3))
            .collect();
        let merged = shards
            .into_iter()
            .rev()
            .fold(Results::empty(), Results::merge);
        assert_eq!(merged, reference, "{n_shards} shards");
        // Derived numbers, bit for bit.
        let bits = |value: Option<f64>| value.map(f64::to_bits);
        assert_eq!(bits(merged.peak.mean()), bits(reference.peak.mean()));
        assert_eq!(bits(merged.peak.sd()), bits(reference.peak.sd()));
        for p in [0.01, 0.5, 0.99] {
            assert_eq!(
                merged.peak.quantile(p).map(f64::to_bits),
                reference.peak.quantile(p).map(f64::to_bits)
            );
        }
        assert_eq!(fit_all(&merged.peak), fit_all(&reference.peak));
        assert_eq!(merged.peak.exceedance(1), reference.peak.exceedance(1));
    }
    // Every half cycle landed somewhere.
    assert!(reference.loading_blocks.total_half_cycles() > N_SAMPLES * 10);
}
