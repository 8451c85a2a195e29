//! The work counters of a run: the stepper's, the events', and the driver's own.

use crate::events::EventCounts;
use crate::solvers::StepCounts;

/// Work counters of one integration. Deterministic for a given problem and config, so tests
/// snapshot them to notice controller changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub n_accepted_steps: u64,
    pub n_rejected_steps: u64,
    /// Calls of [`crate::system::OdeSystem::rhs`], including the starting-step heuristic's
    /// and restarts', those of finite-difference Jacobians, and those of the events' re-arming
    /// test.
    pub n_rhs_evals: u64,
    /// Observer calls ([`super::Observer::record`]).
    pub n_output_points: u64,
    /// Event firings.
    pub n_events: u64,
    /// Instants at which at least one event fired (each starts a new segment).
    pub n_event_instants: u64,
    /// Rounds of event iteration, over all instants.
    pub n_event_rounds: u64,
    /// Calls of [`crate::system::OdeSystem::eval_roots`] (detection and location of state
    /// events).
    pub n_root_evals: u64,
    /// Restarts of the stepper after event instants.
    pub n_restarts: u64,
    /// Jacobians evaluated by an implicit solver (the system's own or by differences);
    /// 0 for explicit solvers.
    pub n_jacobian_evals: u64,
    /// Factorizations of an implicit solver's iteration matrix. For Radau IIA one
    /// decomposition is the pair of the real and the complex `n × n` matrices it splits
    /// into. 0 for explicit solvers.
    pub n_lu_decompositions: u64,
    /// Simplified Newton iterations of an implicit solver (each one evaluation per stage
    /// and one solve); 0 for explicit solvers.
    pub n_newton_iterations: u64,
}

/// What the driver itself counts.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct DriverCounts {
    pub(super) n_output_points: u64,
    pub(super) n_restarts: u64,
}

impl Stats {
    /// The counters of a run from its parts.
    pub(super) fn of(steps: &StepCounts, events: &EventCounts, driver: &DriverCounts) -> Stats {
        Stats {
            n_accepted_steps: steps.n_accepted_steps,
            n_rejected_steps: steps.n_rejected_steps,
            n_rhs_evals: steps.n_rhs_evals + events.n_rhs_evals,
            n_output_points: driver.n_output_points,
            n_events: events.n_events,
            n_event_instants: events.n_event_instants,
            n_event_rounds: events.n_event_rounds,
            n_root_evals: events.n_root_evals,
            n_restarts: driver.n_restarts,
            n_jacobian_evals: steps.n_jacobian_evals,
            n_lu_decompositions: steps.n_lu_decompositions,
            n_newton_iterations: steps.n_newton_iterations,
        }
    }

    pub fn n_step_attempts(&self) -> u64 {
        self.n_accepted_steps + self.n_rejected_steps
    }

    /// Add the counters of another run (a Monte-Carlo sample's work cycles, a batch).
    pub fn add(&mut self, more: &Stats) {
        self.n_accepted_steps += more.n_accepted_steps;
        self.n_rejected_steps += more.n_rejected_steps;
        self.n_rhs_evals += more.n_rhs_evals;
        self.n_output_points += more.n_output_points;
        self.n_events += more.n_events;
        self.n_event_instants += more.n_event_instants;
        self.n_event_rounds += more.n_event_rounds;
        self.n_root_evals += more.n_root_evals;
        self.n_restarts += more.n_restarts;
        self.n_jacobian_evals += more.n_jacobian_evals;
        self.n_lu_decompositions += more.n_lu_decompositions;
        self.n_newton_iterations += more.n_newton_iterations;
    }
}
