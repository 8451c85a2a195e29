//! The one integration loop every stepper runs under: checks, the output grid, landing on
//! `t_end`, and the events of the system ([`crate::events`]) — detection after each step,
//! the two rows and the rounds of every event instant, and the restart after it.
//!
//! For a system without events the loop is: step (limited by `t_end`), deliver the grid
//! times the step passed (interior ones from the dense output, the step end as computed),
//! repeat — no root evaluation and no extra interpolation, so event-free runs do exactly the
//! work they did before events existed.

use super::grid::GridCursor;
use super::stats::DriverCounts;
use super::{Failure, Observer, Outcome, RunResult, Sample, Stats};
use crate::error::SolveError;
use crate::events::{Detection, EventCounts, Events};
use crate::solvers::{Config, Solver, StepCounts, check_problem};
use crate::system::OdeSystem;

/// The counters of a run as it goes: the events' and the driver's (the stepper keeps its
/// own, from its reset on).
#[derive(Default)]
struct Counts {
    events: EventCounts,
    driver: DriverCounts,
    /// The stepper was reset for this run, so its counts are this run's.
    is_stepper_reset: bool,
}

/// Integrate with `stepper`; see [`super::Integrate::integrate`].
pub(super) fn run<S: Solver + ?Sized>(
    stepper: &mut S,
    system: &mut dyn OdeSystem,
    (t0, t_end): (f64, f64),
    y0: &[f64],
    config: &Config,
    observer: &mut dyn Observer,
) -> RunResult {
    let mut counts = Counts::default();
    let mut events = None;
    let result = drive(
        stepper,
        system,
        (t0, t_end),
        y0,
        config,
        observer,
        (&mut counts, &mut events),
    );
    let steps = if counts.is_stepper_reset {
        stepper.counts()
    } else {
        StepCounts::default()
    };
    let stats = Stats::of(&steps, &counts.events, &counts.driver);
    let events = events.map(|events| events.summary()).unwrap_or_default();
    match result {
        Ok(()) => Ok(Outcome { stats, events }),
        Err(error) => Err(Box::new(Failure {
            error,
            stats,
            events,
        })),
    }
}

/// The output side of a run: the grid, the segment number, and the observer.
struct Output<'g, 'o> {
    grid: GridCursor<'g>,
    segment: u64,
    observer: &'o mut dyn Observer,
    /// Interpolated states for grid times inside a step.
    y_grid: Vec<f64>,
}

impl Output<'_, '_> {
    fn record(&mut self, system: &dyn OdeSystem, t: f64, y: &[f64], counts: &mut Counts) {
        self.observer.record(&Sample {
            t,
            y,
            params: system.params(),
            discrete: system.discrete_values(),
            segment: self.segment,
        });
        counts.driver.n_output_points += 1;
    }

    /// Deliver the grid times of the start, `t0`, with the state `y0`.
    fn start_rows(&mut self, system: &dyn OdeSystem, t0: f64, y0: &[f64], counts: &mut Counts) {
        while let Some(t_out) = self.grid.peek(t0) {
            self.record(system, t_out, y0, counts);
            self.grid.advance(t_out);
        }
    }

    /// Deliver the grid times of the step the stepper just took up to `bound`: those before
    /// it from the dense output, those equal to it from the step end (`bound` is the step
    /// end) or not at all (`bound` is an event instant, whose two rows stand for them).
    /// False if the stepper withdrew the step (before anything was delivered).
    fn step_rows<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        (bound, is_instant): (f64, bool),
        counts: &mut Counts,
    ) -> Result<bool, SolveError> {
        while let Some(t_out) = self.grid.peek(bound) {
            if t_out == bound {
                if !is_instant {
                    self.record(system, t_out, stepper.y(), counts);
                }
            } else {
                if !stepper.interpolate(system, t_out, &mut self.y_grid)? {
                    return Ok(false);
                }
                let y_grid = std::mem::take(&mut self.y_grid);
                self.record(system, t_out, &y_grid, counts);
                self.y_grid = y_grid;
            }
            self.grid.advance(t_out);
        }
        Ok(true)
    }

    /// An event instant at `t` with the state `y` before it: the row before, the rounds,
    /// the row after (a new segment). Grid times at `t` must have been consumed.
    fn instant(
        &mut self,
        system: &mut dyn OdeSystem,
        events: &mut Events,
        (t, y): (f64, &mut [f64]),
        counts: &mut Counts,
    ) -> Result<(), SolveError> {
        self.record(system, t, y, counts);
        let observer = &mut *self.observer;
        events.instant(
            system,
            t,
            y,
            &mut |record| observer.event(record),
            &mut counts.events,
        )?;
        self.segment += 1;
        self.record(system, t, y, counts);
        Ok(())
    }
}

fn drive<S: Solver + ?Sized>(
    stepper: &mut S,
    system: &mut dyn OdeSystem,
    (t0, t_end): (f64, f64),
    y0: &[f64],
    config: &Config,
    observer: &mut dyn Observer,
    (counts, events_slot): (&mut Counts, &mut Option<Events>),
) -> Result<(), SolveError> {
    // The order of the checks is part of the contract: the first problem found is reported.
    check_problem(system, t0, y0, t_end)?;
    let n = y0.len();
    counts.is_stepper_reset = true;
    stepper.reset(config, n)?;
    if y0.iter().any(|value| !value.is_finite()) {
        return Err(SolveError::NonFinite {
            time: t0,
            state: y0.to_vec(),
        });
    }
    let mut output = Output {
        grid: GridCursor::new(&config.output, t0, t_end)?,
        segment: 0,
        observer,
        y_grid: vec![0.0; n],
    };
    let limits = config.events.resolve(t0, t_end)?;
    let events = events_slot.insert(Events::new(system, n, limits, t_end)?);
    let has_events = !events.is_empty();

    // The state at event instants (changed by reinits), and the restart state.
    let mut y_instant = y0.to_vec();
    let is_instant_at_start = match events.init(system, t0, y0, &mut counts.events) {
        Ok(is_due) => is_due,
        Err(error) => {
            output.start_rows(system, t0, y0, counts);
            return Err(error);
        }
    };
    if is_instant_at_start {
        while let Some(t_out) = output.grid.peek(t0) {
            output.grid.advance(t_out);
        }
        output.instant(system, events, (t0, &mut y_instant), counts)?;
        if events.stop().is_some() {
            return Ok(());
        }
    } else {
        output.start_rows(system, t0, y0, counts);
    }
    if t_end == t0 {
        return Ok(());
    }

    stepper.start(system, t0, &y_instant)?;
    loop {
        let t_limit = match events.next_time() {
            Some(time) if time < t_end => time,
            _ => t_end,
        };
        stepper.step(system, t_limit)?;
        let t_new = stepper.t();
        if !has_events {
            if !output.step_rows(stepper, system, (t_new, false), counts)? {
                continue;
            }
            output.observer.step_end(t_new, stepper.y());
            if t_new == t_end {
                return Ok(());
            }
            continue;
        }

        let crossing = match events.detect(stepper, system, &mut counts.events)? {
            Detection::Withdrawn => continue,
            Detection::Crossing(time) => Some(time),
            Detection::Nothing => None,
        };
        let is_time_event_due = t_new == t_limit && events.next_time() == Some(t_new);
        let instant = crossing.or(is_time_event_due.then_some(t_new));
        let bound = instant.unwrap_or(t_new);
        if !output.step_rows(stepper, system, (bound, instant.is_some()), counts)? {
            continue;
        }
        let Some(t_event) = instant else {
            output.observer.step_end(t_new, stepper.y());
            if t_new == t_end {
                return Ok(());
            }
            continue;
        };

        // The step is cut at the instant: its state there comes from the dense output.
        if !stepper.interpolate(system, t_event, &mut y_instant)? {
            // Cannot happen (detection or the grid built the dense output already); taking
            // the step again is the safe reading.
            continue;
        }
        output.instant(system, events, (t_event, &mut y_instant), counts)?;
        if events.stop().is_some() || t_event == t_end {
            return Ok(());
        }
        counts.driver.n_restarts += 1;
        stepper.start(system, t_event, &y_instant)?;
    }
}
