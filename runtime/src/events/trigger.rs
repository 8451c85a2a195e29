//! The state machine of one state event: its comparison (with hysteresis), its condition
//! (`comparison && guard`), and when it fires. The rules are in the module docs of
//! [`super`].

use super::Cause;
use crate::model::hybrid::Direction;

/// The part of a state event that persists between evaluations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WhenState {
    direction: Direction,
    /// Rising/Falling: the comparison holds (with hysteresis). Both: `g` was last strictly on
    /// the positive side.
    active: bool,
    /// Both: `g` has not yet been strictly on either side (it was exactly 0 at the start).
    is_unsided: bool,
    /// Both: `|g|` has reached `H` on the current side, so the next change of side counts.
    armed: bool,
    /// Rising/Falling: `comparison && guard` at the last evaluation.
    condition: bool,
}

/// The result of evaluating a state event at a new value of its root function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Evaluation {
    next: WhenState,
    /// Why it fires, if it does.
    pub(crate) fires: Option<Cause>,
}

impl WhenState {
    /// The state at the start, from the root value `g` and the guard there.
    pub(crate) fn start(direction: Direction, g: f64, guard: bool) -> Self {
        let (active, is_unsided) = match direction {
            Direction::Rising => (g > 0.0, false),
            Direction::Falling => (g < 0.0, false),
            Direction::Both => (g > 0.0, g == 0.0),
        };
        WhenState {
            direction,
            active,
            is_unsided,
            // At the start `g` has not travelled the band yet; with `H = 0` the first change
            // of side counts (see `evaluate`).
            armed: true,
            condition: active && guard && direction != Direction::Both,
        }
    }

    /// The condition holds (Rising/Falling; never for Both, which has no level).
    pub(crate) fn condition(&self) -> bool {
        self.condition
    }

    /// What happens at root value `g` with hysteresis `hysteresis` and guard `guard`.
    pub(crate) fn evaluate(&self, g: f64, hysteresis: f64, guard: bool) -> Evaluation {
        let mut next = *self;
        let fires = match self.direction {
            Direction::Rising | Direction::Falling => {
                // Falling is Rising of -g.
                let g = if self.direction == Direction::Rising {
                    g
                } else {
                    -g
                };
                next.active = if self.active {
                    g > -hysteresis
                } else {
                    g > 0.0
                };
                next.condition = next.active && guard;
                if next.condition && !self.condition {
                    Some(if self.active {
                        Cause::Guard
                    } else {
                        Cause::State {
                            direction: self.direction,
                        }
                    })
                } else {
                    None
                }
            }
            Direction::Both => {
                let changes_side = if self.is_unsided {
                    g != 0.0
                } else {
                    self.armed && if self.active { g < 0.0 } else { g > 0.0 }
                };
                if changes_side {
                    next.active = g > 0.0;
                    next.is_unsided = false;
                    next.armed = g.abs() >= hysteresis;
                    guard.then_some(Cause::State {
                        direction: if g > 0.0 {
                            Direction::Rising
                        } else {
                            Direction::Falling
                        },
                    })
                } else {
                    if !self.is_unsided && !self.armed {
                        next.armed = if self.active {
                            g >= hysteresis
                        } else {
                            g <= -hysteresis
                        };
                    }
                    None
                }
            }
        };
        Evaluation { next, fires }
    }

    /// Take the state of an evaluation.
    pub(crate) fn apply(&mut self, evaluation: Evaluation) {
        *self = evaluation.next;
    }

    /// A function of `g` that is `> 0` on the side the event last fired into: inside the
    /// comparison for Rising and Falling, the current side for Both. After a firing the state
    /// sits just inside, by at most what `g` travelled over the located bracket.
    pub(crate) fn inside_value(&self, g: f64) -> f64 {
        match self.direction {
            Direction::Rising => g,
            Direction::Falling => -g,
            Direction::Both if self.active => g,
            Direction::Both => -g,
        }
    }

    /// Undo the side the last firing left the state on, without firing: the comparison is
    /// false again (Rising, Falling) or the state is back on the side it came from (Both),
    /// armed for the next crossing. Used when the actions of an instant send `g` straight
    /// back out of the side it was located on (a ball's velocity reversed at the floor).
    pub(crate) fn rearm(&mut self) {
        match self.direction {
            Direction::Rising | Direction::Falling => {
                self.active = false;
                self.condition = false;
            }
            Direction::Both => {
                self.active = !self.active;
                self.armed = true;
                self.is_unsided = false;
            }
        }
    }

    /// A function of `g` that is `> 0` exactly where [`WhenState::evaluate`] fires by a
    /// crossing (guard true, no other change), and `<= 0` where the state was last seen: the
    /// function the locator brackets.
    pub(crate) fn locate_value(&self, g: f64) -> f64 {
        match self.direction {
            Direction::Rising => g,
            Direction::Falling => -g,
            Direction::Both if self.is_unsided => g.abs(),
            Direction::Both if self.active => -g,
            Direction::Both => g,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(direction: Direction, hysteresis: f64, values: &[f64]) -> Vec<bool> {
        let mut state = WhenState::start(direction, values[0], true);
        values[1..]
            .iter()
            .map(|&g| {
                let evaluation = state.evaluate(g, hysteresis, true);
                state.apply(evaluation);
                evaluation.fires.is_some()
            })
            .collect()
    }

    #[test]
    fn rising_without_hysteresis_fires_at_every_upward_crossing() {
        let fired = run(Direction::Rising, 0.0, &[-1.0, 1.0, -1.0, 0.0, 1.0, 2.0]);
        assert_eq!(fired, [true, false, false, true, false]);
    }

    #[test]
    fn rising_from_exactly_zero_fires() {
        assert_eq!(run(Direction::Rising, 0.0, &[0.0, 1e-300]), [true]);
    }

    #[test]
    fn rising_rearms_only_below_minus_hysteresis() {
        // Up (fires), down to -0.5 (inside the band of 1), up (no), down to -1 (re-arms), up.
        let fired = run(Direction::Rising, 1.0, &[-2.0, 0.1, -0.5, 0.1, -1.0, 0.1]);
        assert_eq!(fired, [true, false, false, false, true]);
    }

    #[test]
    fn falling_mirrors_rising() {
        let fired = run(Direction::Falling, 1.0, &[2.0, -0.1, 0.5, -0.1, 1.0, -0.1]);
        assert_eq!(fired, [true, false, false, false, true]);
    }

    #[test]
    fn both_fires_at_every_sign_change_without_hysteresis() {
        let fired = run(Direction::Both, 0.0, &[-1.0, 1.0, 0.0, -1.0, -2.0, 3.0]);
        assert_eq!(fired, [true, false, true, false, true]);
    }

    #[test]
    fn both_needs_the_band_crossed_on_the_new_side() {
        // Crosses up (fires), dips below 0 before reaching 1 (ignored), reaches 1, crosses
        // down (fires), reaches -0.5 only, crosses up (ignored).
        let fired = run(
            Direction::Both,
            1.0,
            &[-1.0, 0.1, -0.1, 1.0, -0.1, -0.5, 0.1],
        );
        assert_eq!(fired, [true, false, false, true, false, false]);
    }

    #[test]
    fn both_from_exactly_zero_fires_at_the_first_strict_sign() {
        assert_eq!(run(Direction::Both, 0.0, &[0.0, 0.0, -1.0]), [false, true]);
    }

    #[test]
    fn a_guard_edge_fires_while_the_comparison_holds() {
        let mut state = WhenState::start(Direction::Rising, -1.0, false);
        // Crossing with the guard false: tracked, not fired.
        let evaluation = state.evaluate(1.0, 0.0, false);
        assert_eq!(evaluation.fires, None);
        state.apply(evaluation);
        // The guard turns true while g > 0.
        let evaluation = state.evaluate(1.0, 0.0, true);
        assert_eq!(evaluation.fires, Some(Cause::Guard));
        state.apply(evaluation);
        // No second edge.
        assert_eq!(state.evaluate(2.0, 0.0, true).fires, None);
    }

    #[test]
    fn a_rearmed_falling_event_fires_at_the_next_crossing() {
        // Fired just below the level; re-armed there; the next value below fires again.
        let mut state = WhenState::start(Direction::Falling, 1.0, true);
        state.apply(state.evaluate(-1e-12, 0.0, true));
        assert!(state.condition());
        assert!(state.inside_value(-1e-12) > 0.0);
        state.rearm();
        assert!(!state.condition());
        assert_eq!(state.evaluate(0.5, 0.0, true).fires, None);
        assert!(state.evaluate(-1e-12, 0.0, true).fires.is_some());
    }

    #[test]
    fn a_rearmed_crossing_event_is_back_on_the_side_it_came_from() {
        let mut state = WhenState::start(Direction::Both, 1.0, true);
        state.apply(state.evaluate(-1e-12, 0.0, true));
        assert!(state.inside_value(-1e-12) > 0.0);
        state.rearm();
        // Back on the positive side: going positive does not fire, going negative does.
        assert_eq!(state.evaluate(0.5, 0.0, true).fires, None);
        let evaluation = state.evaluate(-0.5, 0.0, true);
        assert_eq!(
            evaluation.fires,
            Some(Cause::State {
                direction: Direction::Falling
            })
        );
    }

    #[test]
    fn a_condition_true_at_the_start_does_not_fire_until_it_was_false() {
        let mut state = WhenState::start(Direction::Rising, 1.0, true);
        assert!(state.condition());
        assert_eq!(state.evaluate(2.0, 0.0, true).fires, None);
        state.apply(state.evaluate(-1.0, 0.0, true));
        assert!(state.evaluate(1.0, 0.0, true).fires.is_some());
    }
}
