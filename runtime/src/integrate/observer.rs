//! The hook the driver hands its results to.

use crate::events::EventRecord;

/// One sample of the solution.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// The time.
    pub t: f64,
    /// The state at `t`.
    pub y: &'a [f64],
    /// The parameter vector the system is evaluated with at this sample (for a model: the
    /// prepared parameters for the current discrete values); outputs are computed with it.
    pub params: &'a [f64],
    /// The discrete values (empty without discrete variables).
    pub discrete: &'a [f64],
    /// The segment of the time diagram: 0 until the first event instant, then one more at
    /// every instant (whose two rows, before and after, have the same `t`).
    pub segment: u64,
}

/// Receives the solution at each output-grid time and at both sides of every event instant,
/// in time order, and the record of every event firing.
pub trait Observer {
    /// One sample (a grid time, or a side of an event instant).
    fn record(&mut self, sample: &Sample<'_>);

    /// One event fired (called between the instant's "before" and "after" rows).
    fn event(&mut self, record: &EventRecord) {
        let _ = record;
    }

    /// The state at the end of an accepted step that no event instant cut short, whether or
    /// not a row falls there: for what watches the whole trajectory, such as each state's
    /// magnitude against its tolerance.
    fn step_end(&mut self, t: f64, y: &[f64]) {
        let _ = (t, y);
    }
}
