//! Wall time of complete integrations. Step counts are asserted in `tests/stats_snapshot.rs`;
//! here they are printed once so timings can be read per step.

use criterion::{Criterion, criterion_group, criterion_main};
use emtm_runtime::integrate::Integrate;
use emtm_runtime::output::Recorder;
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid};
use emtm_runtime::test_models::Arenstorf;

fn arenstorf_config(tolerance: f64) -> Config {
    Config::adaptive(tolerance, tolerance, OutputGrid::Interval(0.1))
}

fn arenstorf(criterion: &mut Criterion) {
    let config = arenstorf_config(1e-8);
    let y0 = Arenstorf::initial_state();
    let mut solver = Dopri5::new();

    let mut recorder = Recorder::new(4);
    match solver.integrate(
        &mut Arenstorf,
        0.0,
        &y0,
        Arenstorf::PERIOD,
        &config,
        &mut recorder,
    ) {
        Ok(stats) => eprintln!("arenstorf rtol 1e-8: {stats:?}"),
        Err(failure) => eprintln!("arenstorf rtol 1e-8 failed: {}", failure.error),
    }

    criterion.bench_function("dopri5 arenstorf rtol 1e-8", |bencher| {
        bencher.iter(|| {
            let mut recorder = Recorder::new(4);
            let result = solver.integrate(
                &mut Arenstorf,
                0.0,
                std::hint::black_box(&y0),
                Arenstorf::PERIOD,
                &config,
                &mut recorder,
            );
            std::hint::black_box((result, recorder.n_samples()))
        });
    });
}

criterion_group!(benches, arenstorf);
criterion_main!(benches);
