//! Wall time of DOP853 against DOPRI5 on the Arenstorf orbit at tight tolerances, where the
//! 8th-order method should win. Step counts are printed once per case so timings can be read
//! per step; they are asserted in `tests/dop853.rs`.

use criterion::{Criterion, criterion_group, criterion_main};
use emtm_runtime::integrate::Integrate;
use emtm_runtime::output::Recorder;
use emtm_runtime::solvers::{Config, Dop853, Dopri5, OutputGrid, Solver};
use emtm_runtime::test_models::Arenstorf;

fn arenstorf_config(tolerance: f64) -> Config {
    Config::adaptive(tolerance, tolerance, OutputGrid::Interval(0.1))
}

fn run(solver: &mut dyn Solver, config: &Config, y0: &[f64; 4]) -> usize {
    let mut recorder = Recorder::new(4);
    let result = solver.integrate(
        &mut Arenstorf,
        0.0,
        std::hint::black_box(y0),
        Arenstorf::PERIOD,
        config,
        &mut recorder,
    );
    std::hint::black_box(result).map_or(0, |_| recorder.n_samples())
}

fn arenstorf(criterion: &mut Criterion) {
    let y0 = Arenstorf::initial_state();
    for tolerance in [1e-8, 1e-10] {
        let config = arenstorf_config(tolerance);
        let mut solvers: [Box<dyn Solver>; 2] = [Box::new(Dopri5::new()), Box::new(Dop853::new())];
        for solver in &mut solvers {
            let name = solver.name();
            let mut recorder = Recorder::new(4);
            match solver.integrate(
                &mut Arenstorf,
                0.0,
                &y0,
                Arenstorf::PERIOD,
                &config,
                &mut recorder,
            ) {
                Ok(stats) => eprintln!("{name} arenstorf tolerance {tolerance:e}: {stats:?}"),
                Err(failure) => eprintln!("{name} arenstorf failed: {}", failure.error),
            }
            criterion.bench_function(&format!("{name} arenstorf tol {tolerance:e}"), |bencher| {
                bencher.iter(|| run(solver.as_mut(), &config, &y0));
            });
        }
    }
}

criterion_group!(benches, arenstorf);
criterion_main!(benches);
