//! Radau IIA steps allocate nothing: a run of many steps allocates exactly as often as a run
//! of a few (the per-run set-up of the driver), for exact and differenced Jacobians and for a
//! mechanical model. Counted by a global allocator that tallies this thread's allocations;
//! the only test in its binary, so no other test's allocations interfere.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use emtm_runtime::error::RhsError;
use emtm_runtime::integrate::Integrate;
use emtm_runtime::model::Model;
use emtm_runtime::output::{Observer, Sample};
use emtm_runtime::solvers::{Config, OutputGrid, Radau5};
use emtm_runtime::system::{MechanicalSystem, OdeSystem};
use emtm_runtime::test_models::{CartPendulum, Hires, VanDerPol};

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator unchanged; the counter is a thread-local `Cell`,
// which never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: the caller's contract for `alloc` is passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc` is passed on.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: the caller's contract for `realloc` is passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Counts samples without storing them.
struct Discard(u64);

impl Observer for Discard {
    fn record(&mut self, _sample: &Sample<'_>) {
        self.0 += 1;
    }
}

struct WithoutJacobian<S>(S);

impl<S: OdeSystem> OdeSystem for WithoutJacobian<S> {
    fn n(&self) -> usize {
        self.0.n()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.0.rhs(t, y, dy)
    }
}

fn config(output: OutputGrid) -> Config {
    Config::adaptive(1e-8, 1e-10, output)
}

/// Allocations of one run with an already used solver, and its step count.
fn measure(
    solver: &mut Radau5,
    system: &mut dyn OdeSystem,
    y0: &[f64],
    t_end: f64,
    output: OutputGrid,
) -> (u64, u64) {
    let config = config(output);
    let mut observer = Discard(0);
    let before = allocations();
    let outcome = solver
        .integrate(system, 0.0, y0, t_end, &config, &mut observer)
        .expect("the run completes");
    (allocations() - before, outcome.stats.n_accepted_steps)
}

/// One run of a case to the given end time: its allocations and steps.
type Case = Box<dyn FnMut(&mut Radau5, f64) -> (u64, u64)>;

#[test]
fn steps_do_not_allocate() {
    let mut solver = Radau5::new();
    let cases: Vec<(&str, Case, f64)> = vec![
        (
            "HIRES, exact Jacobian",
            Box::new(|solver, t_end| {
                measure(
                    solver,
                    &mut Hires,
                    &Hires::Y0,
                    t_end,
                    OutputGrid::Interval(1.0),
                )
            }),
            Hires::T_END,
        ),
        (
            "Van der Pol, differenced Jacobian",
            Box::new(|solver, t_end| {
                let mut system = WithoutJacobian(VanDerPol { epsilon: 1e-6 });
                measure(
                    solver,
                    &mut system,
                    &VanDerPol::Y0,
                    t_end,
                    OutputGrid::Steps,
                )
            }),
            VanDerPol::T_END,
        ),
        (
            "cart pendulum, mechanical Jacobian",
            Box::new(|solver, t_end| {
                let params = CartPendulum::params(1e-4);
                let mut system =
                    MechanicalSystem::new(&CartPendulum, &CartPendulum.inputs(&params))
                        .expect("ok");
                let y0 = system.initial_state();
                measure(solver, &mut system, &y0, t_end, OutputGrid::Interval(0.01))
            }),
            2.0,
        ),
    ];
    for (name, mut run, t_end) in cases {
        // The first run sizes the solver's buffers for this system.
        let _ = run(&mut solver, t_end);
        let (short, short_steps) = run(&mut solver, 0.01 * t_end);
        let (long, long_steps) = run(&mut solver, t_end);
        assert!(
            long_steps >= short_steps + 30,
            "{name}: {short_steps} vs {long_steps} steps"
        );
        assert_eq!(
            short, long,
            "{name}: {short} allocations for {short_steps} steps, {long} for {long_steps}"
        );
    }
}
