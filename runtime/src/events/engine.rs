//! The event engine of one run: validation of the model's event tables, the state of every
//! event, detection and location of state events on a stepper's dense output, and the
//! rounds of an event instant. The driver (the `integrate` module) decides when to call it;
//! the semantics are in the docs of [`super`].

use std::collections::VecDeque;

use super::locate::width_at;
use super::queue::{Occurrence, TimedQueue};
use super::trigger::WhenState;
use super::{
    Cause, EventCount, EventCounts, EventRecord, EventSummary, ReinitChange, ShownValue, StopInfo,
};
use crate::error::{EventValueKind, InputError, SolveError};
use crate::model::hybrid::{Action, Direction, DiscreteVar, EventSpec, Trigger};
use crate::solvers::ResolvedEventLimits;
use crate::system::OdeSystem;

/// How far past an instant, in location widths, the state after its actions is first
/// projected along its derivative to see whether it moves out of the side an event fired
/// into (see [`Events::rearm_leaving`]): short enough that the projection is the
/// derivative's direction, not a guess at the trajectory.
const REARM_WIDTHS: f64 = 64.0;

/// How many of the last rounds of an instant name their events in
/// [`SolveError::EventIteration`].
const ROUNDS_NAMED: u32 = 10;

/// What [`Events::detect`] found in the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Detection {
    /// No state event fires in the step.
    Nothing,
    /// A state event fires at this time (within the step).
    Crossing(f64),
    /// The stepper withdrew the step while building its dense output; take it again.
    Withdrawn,
}

/// A state event and the values its state machine needs.
pub(super) struct When {
    /// Index into the events.
    pub(super) event: usize,
    direction: Direction,
    pub(super) root: usize,
    hysteresis_slot: Option<usize>,
    guard_slot: Option<usize>,
    /// The hysteresis and guard from the last evaluation.
    pub(super) hysteresis: f64,
    pub(super) guard: bool,
    pub(super) state: WhenState,
    /// Whether this event fired at the current instant by a located crossing.
    pub(super) is_located_here: bool,
    /// The instant at which [`Events::rearm_leaving`] last re-armed this event, until a
    /// detection point sees its state outside the fired side.
    pub(super) rearmed_at: Option<f64>,
}

/// The times of an event's last firings at distinct instants, for the chattering test.
#[derive(Default)]
struct Recent {
    times: VecDeque<f64>,
}

/// Everything the driver needs to run the events of one system.
pub(crate) struct Events {
    pub(super) specs: Vec<EventSpec>,
    pub(super) vars: Vec<DiscreteVar>,
    pub(super) limits: ResolvedEventLimits,
    pub(super) t_end: f64,
    /// The state events, in declaration order.
    pub(super) when: Vec<When>,
    /// For each event, the after events that refer to it (declaration order) with their
    /// delay slots.
    pub(super) followers: Vec<Vec<(usize, usize)>>,
    pub(super) queue: TimedQueue,
    pub(super) counts: Vec<EventCount>,
    recent: Vec<Recent>,
    /// `eval_event_values` output.
    pub(super) values: Vec<f64>,
    /// Roots at the last point the state machines have seen.
    pub(super) roots_seen: Vec<f64>,
    /// Roots at the point being examined.
    pub(super) roots: Vec<f64>,
    /// Roots at the right end of the bracket being shrunk.
    pub(super) roots_right: Vec<f64>,
    /// A state from the dense output.
    pub(super) y_probe: Vec<f64>,
    /// The state and the roots at the detection point being examined, kept while the
    /// turning points before it are looked at.
    pub(super) y_point: Vec<f64>,
    pub(super) roots_point: Vec<f64>,
    /// The roots' rates (differences along the dense output) at the last point seen and at
    /// the point being examined.
    pub(super) rates_seen: Vec<f64>,
    pub(super) rates: Vec<f64>,
    /// Work space of the rate estimates: a state and the roots at two nearby times.
    pub(super) y_rate: Vec<f64>,
    pub(super) roots_rate_base: Vec<f64>,
    pub(super) roots_rate_probe: Vec<f64>,
    /// The turning points of the roots between two detection points.
    pub(super) turning: Vec<f64>,
    /// The derivative at an instant's state after its actions.
    pub(super) dy_probe: Vec<f64>,
    /// The earliest time [`Events::last_defined`] found a root undefined at.
    pub(super) t_undefined: f64,
    /// The current discrete values.
    pub(super) discrete: Vec<f64>,
    /// Work lists of an instant.
    pub(super) due_timed: Vec<Occurrence>,
    pub(super) due_state: Vec<(usize, Cause)>,
    /// (round, event) of every firing at the current instant.
    pub(super) fired_at_instant: Vec<(u32, usize)>,
    pub(super) n_fired: u64,
    pub(super) stop: Option<StopInfo>,
}

/// The problem with one event's tables, if any.
fn check_spec(
    spec: &EventSpec,
    n_events: usize,
    (n_values, n_roots, n_vars, n_y): (usize, usize, usize, usize),
) -> Result<(), String> {
    let slot = |slot: usize, what: &str| {
        if slot < n_values {
            Ok(())
        } else {
            Err(format!(
                "{what} refers to event value {slot}, but the model has {n_values}"
            ))
        }
    };
    match spec.trigger {
        Trigger::At { time } => slot(time, "its time")?,
        Trigger::After { event, delay } => {
            if event >= n_events {
                return Err(format!(
                    "it follows event {event}, but the model has {n_events}"
                ));
            }
            slot(delay, "its delay")?;
        }
        Trigger::When {
            root,
            hysteresis,
            guard,
            ..
        } => {
            if root >= n_roots {
                return Err(format!(
                    "it watches root {root}, but the model has {n_roots}"
                ));
            }
            if let Some(hysteresis) = hysteresis {
                slot(hysteresis, "its hysteresis")?;
            }
            if let Some(guard) = guard {
                slot(guard, "its guard")?;
            }
        }
    }
    for action in &spec.actions {
        match action {
            Action::Assign { var, value } => {
                if *var >= n_vars {
                    return Err(format!(
                        "it assigns discrete variable {var}, but the model has {n_vars}"
                    ));
                }
                slot(*value, "an assignment")?;
            }
            Action::Reinit { y_index, value } => {
                if *y_index >= n_y {
                    return Err(format!(
                        "it reinitializes state {y_index}, but the state has {n_y} components"
                    ));
                }
                slot(*value, "a reinit")?;
            }
            Action::Stop { .. } | Action::Log { .. } | Action::Warn { .. } => {}
        }
    }
    for shown in &spec.shown {
        slot(shown.slot, "a shown value")?;
        if !(shown.scale.is_finite() && shown.scale != 0.0) {
            return Err(format!(
                "the shown value `{}` has the unit scale {}",
                shown.label, shown.scale
            ));
        }
    }
    Ok(())
}

impl Events {
    /// The events of `system` (none for a plain ODE), with their tables checked against the
    /// system's sizes (`n_y` state components).
    pub(crate) fn new(
        system: &dyn OdeSystem,
        n_y: usize,
        limits: ResolvedEventLimits,
        t_end: f64,
    ) -> Result<Self, InputError> {
        let specs = system.events().to_vec();
        let vars = system.discrete_vars().to_vec();
        let discrete = system.discrete_values().to_vec();
        if discrete.len() != vars.len() {
            return Err(InputError::Length {
                what: "discrete values",
                expected: vars.len(),
                found: discrete.len(),
            });
        }
        let sizes = (system.n_event_values(), system.n_roots(), vars.len(), n_y);
        let mut when = Vec::new();
        let mut followers = vec![Vec::new(); specs.len()];
        for (event_idx, spec) in specs.iter().enumerate() {
            check_spec(spec, specs.len(), sizes).map_err(|problem| InputError::Event {
                event: spec.name.clone(),
                problem,
            })?;
            match spec.trigger {
                Trigger::After { event, delay } => followers[event].push((event_idx, delay)),
                Trigger::When {
                    root,
                    direction,
                    hysteresis,
                    guard,
                } => when.push(When {
                    event: event_idx,
                    direction,
                    root,
                    hysteresis_slot: hysteresis,
                    guard_slot: guard,
                    hysteresis: 0.0,
                    guard: true,
                    state: WhenState::start(direction, 0.0, true),
                    is_located_here: false,
                    rearmed_at: None,
                }),
                Trigger::At { .. } => {}
            }
        }
        let counts = specs
            .iter()
            .map(|spec| EventCount {
                name: spec.name.clone(),
                is_state_event: matches!(spec.trigger, Trigger::When { .. }),
                n_fired: 0,
                first: None,
                last: None,
                held_at_start: false,
                warnings: spec
                    .actions
                    .iter()
                    .filter_map(|action| match action {
                        Action::Warn { text } => Some(text.clone()),
                        _ => None,
                    })
                    .collect(),
            })
            .collect();
        let recent = specs
            .iter()
            .map(|_| Recent {
                times: VecDeque::with_capacity(limits.chatter_count),
            })
            .collect();
        let n_roots = system.n_roots();
        let n_probe = if when.is_empty() { 0 } else { n_y };
        Ok(Events {
            limits,
            t_end,
            when,
            followers,
            queue: TimedQueue::default(),
            counts,
            recent,
            values: vec![0.0; system.n_event_values()],
            roots_seen: vec![0.0; n_roots],
            roots: vec![0.0; n_roots],
            roots_right: vec![0.0; n_roots],
            t_undefined: f64::NAN,
            y_probe: vec![0.0; n_probe],
            y_point: vec![0.0; n_probe],
            roots_point: vec![0.0; n_roots],
            rates_seen: vec![0.0; n_roots],
            rates: vec![0.0; n_roots],
            y_rate: vec![0.0; n_probe],
            roots_rate_base: vec![0.0; n_roots],
            roots_rate_probe: vec![0.0; n_roots],
            turning: Vec::with_capacity(n_roots),
            dy_probe: vec![0.0; n_probe],
            discrete,
            due_timed: Vec::new(),
            due_state: Vec::new(),
            fired_at_instant: Vec::new(),
            n_fired: 0,
            stop: None,
            specs,
            vars,
        })
    }

    /// The model has no events: the driver skips every event step.
    pub(crate) fn is_empty(&self) -> bool {
        self.specs.is_empty()
    }

    /// The counts so far, and the stop.
    pub(crate) fn summary(&self) -> EventSummary {
        EventSummary {
            events: self.counts.clone(),
            stop: self.stop.clone(),
        }
    }

    /// The stop of the last instant, if an event stopped the run.
    pub(crate) fn stop(&self) -> Option<&StopInfo> {
        self.stop.as_ref()
    }

    /// The earliest pending time or after event.
    pub(crate) fn next_time(&self) -> Option<f64> {
        self.queue.next_time()
    }

    /// Evaluate everything at the start `(t0, y0)`: schedule the time events, and set every
    /// state event's state from its root, guard and hysteresis there. True if an instant is
    /// due at `t0` (a time event at `t0`).
    pub(crate) fn init(
        &mut self,
        system: &mut dyn OdeSystem,
        t0: f64,
        y0: &[f64],
        counts: &mut EventCounts,
    ) -> Result<bool, SolveError> {
        if self.is_empty() {
            return Ok(false);
        }
        system.eval_event_values(t0, y0, &mut self.values);
        for (event_idx, spec) in self.specs.iter().enumerate() {
            if let Trigger::At { time } = spec.trigger {
                let time = self.values[time];
                if !time.is_finite() {
                    return Err(SolveError::EventValue {
                        event: spec.name.clone(),
                        what: EventValueKind::AtTime,
                        value: time,
                        time: t0,
                        state: y0.to_vec(),
                    });
                }
                if time >= t0 && time <= self.t_end {
                    self.queue.push(time, event_idx);
                }
            }
        }
        self.update_guards(t0, y0)?;
        self.eval_roots(system, t0, y0, counts)?;
        for when in &mut self.when {
            when.state = WhenState::start(when.direction, self.roots[when.root], when.guard);
            self.counts[when.event].held_at_start = when.state.condition();
        }
        self.roots_seen.copy_from_slice(&self.roots);
        Ok(self.queue.next_time() == Some(t0))
    }

    /// Guards and hysteresis from `self.values` (evaluated at `(t, y)`), checked.
    fn update_guards(&mut self, t: f64, y: &[f64]) -> Result<(), SolveError> {
        for when in &mut self.when {
            if let Some(slot) = when.hysteresis_slot {
                let value = self.values[slot];
                if !(value >= 0.0 && value.is_finite()) {
                    return Err(SolveError::EventValue {
                        event: self.specs[when.event].name.clone(),
                        what: EventValueKind::Hysteresis,
                        value,
                        time: t,
                        state: y.to_vec(),
                    });
                }
                when.hysteresis = value;
            }
            if let Some(slot) = when.guard_slot {
                let value = self.values[slot];
                if value.is_nan() {
                    return Err(SolveError::EventValue {
                        event: self.specs[when.event].name.clone(),
                        what: EventValueKind::Guard,
                        value,
                        time: t,
                        state: y.to_vec(),
                    });
                }
                when.guard = value != 0.0;
            }
        }
        Ok(())
    }

    /// The roots at `(t, y)` into `self.roots`, checked.
    fn eval_roots(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
        counts: &mut EventCounts,
    ) -> Result<(), SolveError> {
        eval_roots_into(system, t, y, &mut self.roots, counts);
        check_roots(&self.when, &self.specs, &self.roots, t, y)
    }

    /// Whether some state event fires at `self.roots` from the states as they are.
    pub(super) fn any_fires(&self) -> bool {
        self.when.iter().any(|when| {
            when.state
                .evaluate(self.roots[when.root], when.hysteresis, when.guard)
                .fires
                .is_some()
        })
    }

    /// Fire everything due at the instant `t` with state `y` (updated in place by `reinit`s):
    /// round after round until a round fires nothing or a `stop` fired. Each firing's record
    /// goes to `on_record`.
    pub(crate) fn instant(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        y: &mut [f64],
        on_record: &mut dyn FnMut(&EventRecord),
        counts: &mut EventCounts,
    ) -> Result<(), SolveError> {
        counts.n_event_instants += 1;
        self.fired_at_instant.clear();
        self.eval_roots(system, t, y, counts)?;
        self.collect_state_firings();
        let mut round = 0;
        loop {
            self.queue.pop_due(t, &mut self.due_timed);
            if self.due_timed.is_empty() && self.due_state.is_empty() {
                break;
            }
            if round == self.limits.max_rounds {
                return Err(self.iteration_error(t, y, round));
            }
            round += 1;
            counts.n_event_rounds += 1;
            let due_timed = std::mem::take(&mut self.due_timed);
            for occurrence in &due_timed {
                let cause = match self.specs[occurrence.event].trigger {
                    Trigger::After { event, .. } => Cause::After { after: event },
                    _ => Cause::Time,
                };
                self.fire(
                    system,
                    (t, round),
                    y,
                    (occurrence.event, cause),
                    on_record,
                    counts,
                )?;
            }
            self.due_timed = due_timed;
            let due_state = std::mem::take(&mut self.due_state);
            for &(event, cause) in &due_state {
                self.fire(system, (t, round), y, (event, cause), on_record, counts)?;
            }
            self.due_state = due_state;
            self.due_state.clear();
            if self.stop.is_some() {
                return Ok(());
            }
            system.eval_event_values(t, y, &mut self.values);
            self.update_guards(t, y)?;
            self.eval_roots(system, t, y, counts)?;
            self.collect_state_firings();
        }
        self.rearm_leaving(system, t, y, counts)?;
        for when in &mut self.when {
            when.is_located_here = false;
        }
        self.roots_seen.copy_from_slice(&self.roots);
        Ok(())
    }

    /// Re-arm the state events that fired at this instant by a located crossing and that the
    /// actions send back out: the state after the actions, still inside the fired side (by
    /// about the location bracket's travel and the rounding of the state), moves outward
    /// along its derivative. The crossing's location found it moving inward, so the actions
    /// reversed it. Without this a ball whose velocity a `reinit` reversed would still sit a
    /// hair below the floor, its `h < 0` still true, and its next impact would count only if
    /// some detection point saw it above the floor in between. Events with a hysteresis keep
    /// their band's rule.
    fn rearm_leaving(
        &mut self,
        system: &mut dyn OdeSystem,
        t: f64,
        y: &[f64],
        counts: &mut EventCounts,
    ) -> Result<(), SolveError> {
        let is_candidate = |when: &When, roots: &[f64]| {
            let inside = when.state.inside_value(roots[when.root]);
            when.is_located_here && when.hysteresis == 0.0 && inside > 0.0
        };
        if !self.when.iter().any(|when| is_candidate(when, &self.roots)) {
            return Ok(());
        }
        // A derivative that cannot be evaluated here is the restart's error to report.
        counts.n_rhs_evals += 1;
        if system.rhs(t, y, &mut self.dy_probe).is_err() {
            return Ok(());
        }
        // The direction of each root along the derivative, from a projection long enough
        // for the change to show above the root's rounding: 64 location widths, then up to
        // three times a thousand times longer while some candidate's change is still zero.
        let mut ahead = REARM_WIDTHS * width_at(t);
        for _ in 0..4 {
            for ((probe, &value), &rate) in self.y_probe.iter_mut().zip(y).zip(&self.dy_probe) {
                *probe = value + ahead * rate;
            }
            eval_roots_into(
                system,
                t + ahead,
                &self.y_probe,
                &mut self.roots_rate_probe,
                counts,
            );
            let is_unresolved = self.when.iter().any(|when| {
                is_candidate(when, &self.roots)
                    && self.roots_rate_probe[when.root] == self.roots[when.root]
            });
            if !is_unresolved {
                break;
            }
            ahead *= 1e3;
        }
        for when in &mut self.when {
            let (now, projected) = (self.roots[when.root], self.roots_rate_probe[when.root]);
            if is_candidate(when, &self.roots)
                && when.state.inside_value(projected) < when.state.inside_value(now)
            {
                when.state.rearm();
                when.rearmed_at = Some(t);
            }
        }
        Ok(())
    }

    /// Advance every state event to `self.roots` and list those that fire.
    fn collect_state_firings(&mut self) {
        self.due_state.clear();
        for when in &mut self.when {
            let evaluation =
                when.state
                    .evaluate(self.roots[when.root], when.hysteresis, when.guard);
            when.state.apply(evaluation);
            if let Some(cause) = evaluation.fires {
                self.due_state.push((when.event, cause));
            }
        }
    }

    #[cold]
    fn iteration_error(&self, t: f64, y: &[f64], rounds: u32) -> SolveError {
        let first_named = rounds.saturating_sub(ROUNDS_NAMED);
        let mut named = vec![false; self.specs.len()];
        for &(round, event) in &self.fired_at_instant {
            if round > first_named {
                named[event] = true;
            }
        }
        SolveError::EventIteration {
            time: t,
            rounds,
            events: self
                .specs
                .iter()
                .zip(named)
                .filter(|(_, is_named)| *is_named)
                .map(|(spec, _)| spec.name.clone())
                .collect(),
            state: y.to_vec(),
        }
    }

    /// Fire one event at `(t, y)` in round `round`.
    fn fire(
        &mut self,
        system: &mut dyn OdeSystem,
        (t, round): (f64, u32),
        y: &mut [f64],
        (event, cause): (usize, Cause),
        on_record: &mut dyn FnMut(&EventRecord),
        counts: &mut EventCounts,
    ) -> Result<(), SolveError> {
        counts.n_events += 1;
        // Every value of this firing comes from the state before its actions.
        system.eval_event_values(t, y, &mut self.values);
        let spec = &self.specs[event];
        let values = &self.values;
        let shown = spec
            .shown
            .iter()
            .map(|shown| ShownValue {
                label: shown.label.clone(),
                value: values[shown.slot] / shown.scale,
                unit: shown.unit.clone(),
            })
            .collect();
        for &(follower, delay) in &self.followers[event] {
            let delay = values[delay];
            if !(delay >= 0.0 && delay.is_finite()) {
                return Err(SolveError::EventValue {
                    event: self.specs[follower].name.clone(),
                    what: EventValueKind::Delay,
                    value: delay,
                    time: t,
                    state: y.to_vec(),
                });
            }
            let time = t + delay;
            if time <= self.t_end {
                self.queue.push(time, follower);
            }
        }
        let discrete_before = self.discrete.clone();
        let mut reinits = Vec::new();
        let mut logs = Vec::new();
        let mut warnings = Vec::new();
        let mut stop = None;
        for action in &spec.actions {
            match action {
                Action::Assign { var, value } => {
                    let value = values[*value];
                    let variable = &self.vars[*var];
                    if !variable.accepts(value) {
                        return Err(SolveError::InvalidAssign {
                            event: spec.name.clone(),
                            variable: variable.name.clone(),
                            value,
                            time: t,
                            state: y.to_vec(),
                        });
                    }
                    self.discrete[*var] = value;
                }
                Action::Reinit { y_index, value } => {
                    let value = values[*value];
                    if !value.is_finite() {
                        return Err(SolveError::NonFiniteReinit {
                            event: spec.name.clone(),
                            y_index: *y_index,
                            value,
                            time: t,
                            state: y.to_vec(),
                        });
                    }
                    reinits.push(ReinitChange {
                        y_index: *y_index,
                        before: y[*y_index],
                        after: value,
                    });
                    y[*y_index] = value;
                }
                Action::Stop { reason } => {
                    stop.get_or_insert_with(|| reason.clone());
                }
                Action::Log { text } => logs.push(text.clone()),
                Action::Warn { text } => warnings.push(text.clone()),
            }
        }
        let is_changed = self
            .discrete
            .iter()
            .zip(&discrete_before)
            .any(|(now, before)| now.to_bits() != before.to_bits());
        if is_changed {
            system.set_discrete_values(&self.discrete);
        }
        if let Some(reason) = &stop
            && self.stop.is_none()
        {
            self.stop = Some(StopInfo {
                event,
                name: spec.name.clone(),
                time: t,
                reason: reason.clone(),
            });
        }

        let count = &mut self.counts[event];
        count.n_fired += 1;
        count.first.get_or_insert(t);
        count.last = Some(t);
        let record = EventRecord {
            seq: self.n_fired,
            time: t,
            round,
            event,
            name: spec.name.clone(),
            cause,
            shown,
            discrete_before,
            discrete_after: self.discrete.clone(),
            reinits,
            logs,
            warnings,
            stop,
        };
        self.n_fired += 1;
        self.fired_at_instant.push((round, event));
        on_record(&record);

        self.check_chattering(event, t, y)?;
        if self.n_fired > self.limits.max_firings {
            return Err(self.too_many_events(t, y));
        }
        Ok(())
    }

    /// Chattering: the event's last `chatter_count` instants within the window.
    fn check_chattering(&mut self, event: usize, t: f64, y: &[f64]) -> Result<(), SolveError> {
        let count = self.limits.chatter_count;
        let times = &mut self.recent[event].times;
        // Repeats at one instant are the iteration limit's business.
        if times.back() == Some(&t) {
            return Ok(());
        }
        if times.len() == count {
            times.pop_front();
        }
        times.push_back(t);
        let Some(&oldest) = times.front() else {
            return Ok(());
        };
        let span = t - oldest;
        if times.len() == count && span < self.limits.chatter_window {
            return Err(SolveError::Chattering {
                event: self.specs[event].name.clone(),
                time: t,
                count: count as u64,
                window: self.limits.chatter_window,
                span,
                state: y.to_vec(),
            });
        }
        Ok(())
    }

    #[cold]
    fn too_many_events(&self, t: f64, y: &[f64]) -> SolveError {
        // The most frequent event; the first declared among equals.
        let (event, count) =
            self.counts
                .iter()
                .enumerate()
                .fold((0, 0), |best, (event_idx, count)| {
                    if count.n_fired > best.1 {
                        (event_idx, count.n_fired)
                    } else {
                        best
                    }
                });
        SolveError::TooManyEvents {
            limit: self.limits.max_firings,
            event: self.specs[event].name.clone(),
            count,
            time: t,
            state: y.to_vec(),
        }
    }
}

/// `eval_roots` at `(t, y)` into `roots`, counted.
pub(super) fn eval_roots_into(
    system: &mut dyn OdeSystem,
    t: f64,
    y: &[f64],
    roots: &mut [f64],
    counts: &mut EventCounts,
) {
    counts.n_root_evals += 1;
    system.eval_roots(t, y, roots);
}

/// A NaN root is an error naming the first state event that watches it (a comparison with
/// NaN would silently never fire).
pub(super) fn check_roots(
    when: &[When],
    specs: &[EventSpec],
    roots: &[f64],
    t: f64,
    y: &[f64],
) -> Result<(), SolveError> {
    match when.iter().find(|when| roots[when.root].is_nan()) {
        Some(when) => Err(SolveError::EventValue {
            event: specs[when.event].name.clone(),
            what: EventValueKind::Root,
            value: roots[when.root],
            time: t,
            state: y.to_vec(),
        }),
        None => Ok(()),
    }
}
