//! Walking the output grid of a run ([`OutputGrid`]) as the driver delivers its rows.

use crate::error::InputError;
use crate::solvers::OutputGrid;

/// Walks the output grid in order. The driver looks at the next grid time ([`GridCursor::peek`])
/// and consumes it ([`GridCursor::advance`]) once it has been delivered (or, at an event
/// instant, replaced by the event's two rows), so a step that is withdrawn after the look
/// loses nothing.
pub(super) struct GridCursor<'g> {
    grid: &'g OutputGrid,
    t0: f64,
    t_end: f64,
    /// Index of the next grid time: `k` in `t0 + k dt`, or the position in `Times`.
    next_idx: usize,
    /// The last time consumed (`Steps` uses it to hand out each step end once).
    last_taken: f64,
    /// The next time of an `Interval` or `Times` grid (`None`: none left), computed when the
    /// previous one is consumed, so the look after every step is one comparison.
    next_time: Option<f64>,
}

impl<'g> GridCursor<'g> {
    pub(super) fn new(grid: &'g OutputGrid, t0: f64, t_end: f64) -> Result<Self, InputError> {
        match grid {
            OutputGrid::Interval(dt) => {
                if !(*dt > 0.0 && dt.is_finite()) {
                    return Err(InputError::OutputGrid {
                        reason: "interval must be a positive number",
                    });
                }
            }
            OutputGrid::Times(times) => {
                if times.iter().any(|time| !(*time >= t0 && *time <= t_end)) {
                    return Err(InputError::OutputGrid {
                        reason: "times must lie within [t0, t_end]",
                    });
                }
                if times.windows(2).any(|pair| pair[1] < pair[0]) {
                    return Err(InputError::OutputGrid {
                        reason: "times must be sorted",
                    });
                }
            }
            OutputGrid::Steps => {}
        }
        let mut cursor = GridCursor {
            grid,
            t0,
            t_end,
            next_idx: 0,
            last_taken: f64::NEG_INFINITY,
            next_time: None,
        };
        cursor.next_time = cursor.time_at_next_idx();
        Ok(cursor)
    }

    /// The grid time at `next_idx` (`None` past the end, and for `Steps`).
    fn time_at_next_idx(&self) -> Option<f64> {
        match self.grid {
            OutputGrid::Interval(dt) => {
                if self.last_taken == self.t_end {
                    return None;
                }
                let regular = self.t0 + self.next_idx as f64 * dt;
                // A last grid time within rounding of t_end becomes t_end; "rounding" is
                // relative to the smaller of the interval and the span, so that an interval
                // longer than the whole run still gives its first time, t0.
                let snap = 1e-9 * dt.min(self.t_end - self.t0);
                Some(if self.next_idx == 0 || regular < self.t_end - snap {
                    regular
                } else {
                    self.t_end
                })
            }
            OutputGrid::Times(times) => times.get(self.next_idx).copied(),
            OutputGrid::Steps => None,
        }
    }

    /// The next grid time if it is `<= t_step_end`, without consuming it. Call with `t0`
    /// before the first step and with the end of every accepted step (for
    /// [`OutputGrid::Steps`] the step end is the grid time).
    pub(super) fn peek(&self, t_step_end: f64) -> Option<f64> {
        let time = match self.grid {
            OutputGrid::Interval(_) | OutputGrid::Times(_) => self.next_time?,
            OutputGrid::Steps => {
                if t_step_end <= self.last_taken {
                    return None;
                }
                t_step_end
            }
        };
        (time <= t_step_end).then_some(time)
    }

    /// Consume `time`, the value [`GridCursor::peek`] just returned.
    pub(super) fn advance(&mut self, time: f64) {
        self.next_idx += 1;
        self.last_taken = time;
        self.next_time = self.time_at_next_idx();
    }
}
