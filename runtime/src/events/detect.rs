//! Finding the state events of an accepted step: the detection points (the step's end, three
//! interior points, and every turning point of a root function between them), and the
//! location of the earliest crossing on the stepper's dense output. The guarantee this gives
//! is stated in the docs of [`super`].

use super::EventCounts;
use super::engine::{Detection, Events, check_roots, eval_roots_into};
use super::locate::{locate, locate_within};
use crate::error::SolveError;
use crate::solvers::Solver;
use crate::system::OdeSystem;

/// The interior points of a step at which the roots are checked, as fractions of the step.
const INTERIOR_POINTS: [f64; 3] = [0.25, 0.5, 0.75];

/// The offset of a root's rate estimate, as a fraction of the step. Only the sign of the
/// rate is used: the difference over `1e-7 h` has the rate's sign unless the point lies within
/// about that distance of a turning point (where the value at the point is then the extremum
/// to within `g''·(1e-7 h)²`) or the rate is below the rounding of `g` over the offset.
const RATE_OFFSET: f64 = 1e-7;

/// How closely a turning point is located, as a fraction of the step: the value of `g` at
/// the located point differs from the extremum by about `g''·(1e-9 h)²/2`, far below any
/// crossing the comparison could resolve.
const TURNING_WIDTH: f64 = 1e-9;

/// Bisections that pin down where a root stops being defined: enough to reach adjacent
/// floating-point numbers from any step.
const MAX_BISECTIONS: u32 = 200;

/// Where [`Events::last_defined`] found the roots last defined.
enum LastDefined {
    At(f64),
    /// Nowhere after the start of the interval.
    Nowhere,
    /// The stepper withdrew its step while building the dense output.
    Withdrawn,
}

/// What examining one detection point found.
enum Examined {
    /// No event fires up to the point; the state machines have advanced to it.
    Seen,
    /// The search ends: a crossing before the point, or the step was withdrawn.
    Found(Detection),
}

impl Events {
    /// Look for a state event in the step the stepper just took: advance the state machines
    /// through the detection points of the step in order, and locate the first crossing.
    pub(crate) fn detect<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        counts: &mut EventCounts,
    ) -> Result<Detection, SolveError> {
        if self.when.is_empty() {
            return Ok(Detection::Nothing);
        }
        let t_prev = stepper.t_prev();
        let t_new = stepper.t();
        let span = (t_prev, t_new);
        // The rates at the start of the step. This first interpolation builds the dense
        // output, which may withdraw the step; nothing has changed yet then.
        if !self.rates_at(stepper, system, t_prev, span, counts, RatesInto::Seen)? {
            return Ok(Detection::Withdrawn);
        }
        let mut t_seen = t_prev;
        for point_idx in 0..=INTERIOR_POINTS.len() {
            let t_point = match INTERIOR_POINTS.get(point_idx) {
                Some(fraction) => t_prev + fraction * (t_new - t_prev),
                None => t_new,
            };
            if !stepper.interpolate(system, t_point, &mut self.y_probe)? {
                return Ok(Detection::Withdrawn);
            }
            eval_roots_into(system, t_point, &self.y_probe, &mut self.roots, counts);
            if !self.rates_at(stepper, system, t_point, span, counts, RatesInto::Point)? {
                return Ok(Detection::Withdrawn);
            }
            if !self.find_turning_points(stepper, system, (t_seen, t_point), span, counts)? {
                return Ok(Detection::Withdrawn);
            }
            if !self.turning.is_empty() {
                // Each turning point is a detection point of its own, before this one.
                self.y_point.copy_from_slice(&self.y_probe);
                self.roots_point.copy_from_slice(&self.roots);
                let turning = std::mem::take(&mut self.turning);
                for &t_turn in &turning {
                    if !stepper.interpolate(system, t_turn, &mut self.y_probe)? {
                        self.turning = turning;
                        return Ok(Detection::Withdrawn);
                    }
                    eval_roots_into(system, t_turn, &self.y_probe, &mut self.roots, counts);
                    if let Examined::Found(detection) =
                        self.examine(stepper, system, (t_seen, t_turn), counts)?
                    {
                        self.turning = turning;
                        return Ok(detection);
                    }
                    t_seen = t_turn;
                }
                self.turning = turning;
                self.y_probe.copy_from_slice(&self.y_point);
                self.roots.copy_from_slice(&self.roots_point);
            }
            if let Examined::Found(detection) =
                self.examine(stepper, system, (t_seen, t_point), counts)?
            {
                return Ok(detection);
            }
            std::mem::swap(&mut self.rates_seen, &mut self.rates);
            t_seen = t_point;
        }
        Ok(Detection::Nothing)
    }

    /// Examine the detection point `t_point` (its state in `self.y_probe`, its roots in
    /// `self.roots`), the state machines having seen `t_seen`: locate a crossing in between,
    /// or advance the state machines to the point.
    fn examine<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        (t_seen, t_point): (f64, f64),
        counts: &mut EventCounts,
    ) -> Result<Examined, SolveError> {
        let mut t_point = t_point;
        if self.roots.iter().any(|g| g.is_nan()) {
            // A root is undefined here. A crossing may still come first, before the point
            // where it stops being defined: look there before reporting the NaN.
            match self.last_defined(stepper, system, (t_seen, t_point), counts)? {
                LastDefined::Withdrawn => return Ok(Examined::Found(Detection::Withdrawn)),
                LastDefined::At(t_defined) if self.any_fires() => {
                    t_point = t_defined;
                }
                LastDefined::At(_) | LastDefined::Nowhere => {
                    let t_undefined = self.t_undefined;
                    if !stepper.interpolate(system, t_undefined, &mut self.y_probe)? {
                        return Ok(Examined::Found(Detection::Withdrawn));
                    }
                    eval_roots_into(system, t_undefined, &self.y_probe, &mut self.roots, counts);
                    check_roots(
                        &self.when,
                        &self.specs,
                        &self.roots,
                        t_undefined,
                        &self.y_probe,
                    )?;
                }
            }
        }
        check_roots(&self.when, &self.specs, &self.roots, t_point, &self.y_probe)?;
        if self.any_fires() {
            let detection = self.locate_in(stepper, system, (t_seen, t_point), counts)?;
            return Ok(Examined::Found(detection));
        }
        for when in &mut self.when {
            let g = self.roots[when.root];
            if when.rearmed_at.is_some() && when.state.inside_value(g) <= 0.0 {
                when.rearmed_at = None;
            }
            let evaluation = when.state.evaluate(g, when.hysteresis, when.guard);
            when.state.apply(evaluation);
        }
        std::mem::swap(&mut self.roots_seen, &mut self.roots);
        Ok(Examined::Seen)
    }

    /// The rate of every root at `t` (its value there in `self.roots_seen` for
    /// [`RatesInto::Seen`], in `self.roots` for [`RatesInto::Point`]) as a one-sided
    /// difference along the dense output of the step `span`, into `self.rates_seen` or
    /// `self.rates`. False if the stepper withdrew the step.
    fn rates_at<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        t: f64,
        span: (f64, f64),
        counts: &mut EventCounts,
        into: RatesInto,
    ) -> Result<bool, SolveError> {
        let (t_probe, sign) = rate_probe(t, span);
        if !stepper.interpolate(system, t_probe, &mut self.y_rate)? {
            return Ok(false);
        }
        eval_roots_into(
            system,
            t_probe,
            &self.y_rate,
            &mut self.roots_rate_probe,
            counts,
        );
        let (base, rates) = match into {
            RatesInto::Seen => (&self.roots_seen, &mut self.rates_seen),
            RatesInto::Point => (&self.roots, &mut self.rates),
        };
        for ((rate, &g), &g_probe) in rates.iter_mut().zip(base).zip(&self.roots_rate_probe) {
            let difference = sign * (g_probe - g);
            // An undefined root has no turning point to look for; its NaN is reported where
            // it is examined.
            *rate = if difference.is_nan() { 0.0 } else { difference };
        }
        Ok(true)
    }

    /// The turning points between the detection points `t_a` and `t_b` of every watched
    /// root whose rate has opposite strict signs there (rates in `self.rates_seen` and
    /// `self.rates`), located on the dense output, into `self.turning` in time order. False
    /// if the stepper withdrew the step.
    fn find_turning_points<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        (t_a, t_b): (f64, f64),
        span: (f64, f64),
        counts: &mut EventCounts,
    ) -> Result<bool, SolveError> {
        self.turning.clear();
        for when_idx in 0..self.when.len() {
            let root = self.when[when_idx].root;
            if self.when[..when_idx].iter().any(|when| when.root == root) {
                continue;
            }
            let (rate_a, rate_b) = (self.rates_seen[root], self.rates[root]);
            let turns = (rate_a < 0.0 && rate_b > 0.0) || (rate_a > 0.0 && rate_b < 0.0);
            if !turns || t_b <= t_a {
                continue;
            }
            // The located function is the rate, signed to rise through zero: rising at a
            // minimum, falling at a maximum.
            let sign = if rate_a < 0.0 { 1.0 } else { -1.0 };
            let mut is_withdrawn = false;
            let y_rate = &mut self.y_rate;
            let (base, probe) = (&mut self.roots_rate_base, &mut self.roots_rate_probe);
            let located = locate_within(
                (t_a, sign * rate_a),
                (t_b, sign * rate_b),
                TURNING_WIDTH * (span.1 - span.0),
                |t| -> Result<f64, SolveError> {
                    let (t_probe, direction) = rate_probe(t, span);
                    if !stepper.interpolate(system, t, y_rate)? {
                        is_withdrawn = true;
                        return Ok(1.0);
                    }
                    eval_roots_into(system, t, y_rate, base, counts);
                    stepper.interpolate(system, t_probe, y_rate)?;
                    eval_roots_into(system, t_probe, y_rate, probe, counts);
                    let rate = direction * (probe[root] - base[root]);
                    // Where the root is undefined, bisect towards the defined side.
                    Ok(if rate.is_nan() { 1.0 } else { sign * rate })
                },
            )?;
            if is_withdrawn {
                return Ok(false);
            }
            if located > t_a && located < t_b {
                self.turning.push(located);
            }
        }
        self.turning.sort_by(f64::total_cmp);
        self.turning.dedup();
        Ok(true)
    }

    /// The latest time in `(t_defined, t_undefined)` at which every root is defined, by
    /// bisection on the dense output (the roots are defined at `t_defined` and not at
    /// `t_undefined`). Leaves the roots there in `self.roots` and the earliest undefined time
    /// found in `self.t_undefined`.
    fn last_defined<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        (mut t_defined, mut t_undefined): (f64, f64),
        counts: &mut EventCounts,
    ) -> Result<LastDefined, SolveError> {
        let t_start = t_defined;
        for _ in 0..MAX_BISECTIONS {
            let t_mid = 0.5 * (t_defined + t_undefined);
            if t_mid <= t_defined || t_mid >= t_undefined {
                break;
            }
            if !stepper.interpolate(system, t_mid, &mut self.y_probe)? {
                return Ok(LastDefined::Withdrawn);
            }
            eval_roots_into(system, t_mid, &self.y_probe, &mut self.roots, counts);
            if self.roots.iter().any(|g| g.is_nan()) {
                t_undefined = t_mid;
            } else {
                t_defined = t_mid;
            }
        }
        self.t_undefined = t_undefined;
        if t_defined == t_start {
            return Ok(LastDefined::Nowhere);
        }
        if !stepper.interpolate(system, t_defined, &mut self.y_probe)? {
            return Ok(LastDefined::Withdrawn);
        }
        eval_roots_into(system, t_defined, &self.y_probe, &mut self.roots, counts);
        Ok(LastDefined::At(t_defined))
    }

    /// Shrink `(t_left, t_right]`, at whose right end (roots in `self.roots`) some state
    /// event fires, to the earliest located crossing. Marks each located event.
    fn locate_in<S: Solver + ?Sized>(
        &mut self,
        stepper: &mut S,
        system: &mut dyn OdeSystem,
        (t_left, mut t_right): (f64, f64),
        counts: &mut EventCounts,
    ) -> Result<Detection, SolveError> {
        self.roots_right.copy_from_slice(&self.roots);
        for when_idx in 0..self.when.len() {
            let when = &self.when[when_idx];
            let g_right = self.roots_right[when.root];
            if when
                .state
                .evaluate(g_right, when.hysteresis, when.guard)
                .fires
                .is_none()
            {
                continue;
            }
            let state = when.state;
            let root = when.root;
            let left = (t_left, state.locate_value(self.roots_seen[root]));
            let right = (t_right, state.locate_value(g_right));
            if !(left.1 <= 0.0 && right.1 > 0.0 && t_left < t_right) {
                // Only a `crosses` event leaving exactly zero, or an event re-armed at an
                // instant whose state no detection point has seen outside since, can fire
                // without a sign change of the located function. The first fires at the
                // right end; for the second the excursion outside and back was too small
                // for the dense output to resolve, and where it ended is unknown.
                if let Some(rearmed_at) = when.rearmed_at {
                    return Err(SolveError::UnresolvedCrossing {
                        event: self.specs[when.event].name.clone(),
                        rearmed_at,
                        time: t_right,
                        step: stepper.t() - stepper.t_prev(),
                        state: self.y_probe.clone(),
                    });
                }
                continue;
            }
            let mut is_withdrawn = false;
            let located = locate(left, right, |t| -> Result<f64, SolveError> {
                if !stepper.interpolate(system, t, &mut self.y_probe)? {
                    is_withdrawn = true;
                    return Ok(1.0);
                }
                eval_roots_into(system, t, &self.y_probe, &mut self.roots, counts);
                check_roots(&self.when, &self.specs, &self.roots, t, &self.y_probe)?;
                let located_value = state.locate_value(self.roots[root]);
                if located_value > 0.0 {
                    self.roots_right.copy_from_slice(&self.roots);
                }
                Ok(located_value)
            })?;
            if is_withdrawn {
                return Ok(Detection::Withdrawn);
            }
            self.when[when_idx].is_located_here = true;
            self.when[when_idx].rearmed_at = None;
            t_right = located;
        }
        Ok(Detection::Crossing(t_right))
    }
}

/// Which rates [`Events::rates_at`] computes.
#[derive(Clone, Copy)]
enum RatesInto {
    /// At the last point seen, from `roots_seen`.
    Seen,
    /// At the point being examined, from `roots`.
    Point,
}

/// The time a rate at `t` is differenced with, inside the step `span`, and the sign that
/// turns the difference into a rate: ahead of `t`, or behind it at the step's end.
fn rate_probe(t: f64, (t_prev, t_new): (f64, f64)) -> (f64, f64) {
    let offset = RATE_OFFSET * (t_new - t_prev);
    if t + offset <= t_new {
        (t + offset, 1.0)
    } else {
        (t - offset, -1.0)
    }
}
