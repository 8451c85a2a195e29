//! The discrete side of a model: discrete variables (modes) and the events of its time
//! diagram, as the compiler emits them.
//!
//! A model's continuous equations may depend on its discrete variables; between two events
//! the discrete values are constant, so each segment of the time diagram is a smooth ODE. The
//! discrete values are inputs of the generated code like parameters: [`super::Inputs`] holds
//! the user's parameters followed by the discrete values, so everything that depends only on
//! parameters and modes is computed once per segment.
//!
//! Expressions an event needs (an `at` time, a delay, a guard, a hysteresis band, the value an
//! action assigns) are slots of one vector the model writes in
//! [`super::Model::eval_event_values`]; zero-crossing functions are the entries
//! [`super::Model::eval_roots`] writes. Both take the same `(t, y, p)` as the dynamics.

/// The values a discrete variable can take. All are stored as `f64`: an enumeration as its
/// variant's index, an integer as itself, a boolean as 0 or 1.
#[derive(Clone, Debug, PartialEq)]
pub enum DiscreteKind {
    /// `enum Valve { lock, extend, retract }`: the value is an index into `variants`.
    Enum {
        type_name: String,
        variants: Vec<String>,
    },
    Int,
    Bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteVar {
    pub name: String,
    pub kind: DiscreteKind,
    /// The value at the start of a run.
    pub initial: f64,
}

impl DiscreteVar {
    /// The value as the user writes it: a variant name, an integer, `true` or `false`.
    pub fn format_value(&self, value: f64) -> String {
        match &self.kind {
            DiscreteKind::Enum { variants, .. } => {
                let index = value as usize;
                if value >= 0.0
                    && value == index as f64
                    && let Some(name) = variants.get(index)
                {
                    return name.clone();
                }
                format!("<invalid {value}>")
            }
            DiscreteKind::Int => format!("{value}"),
            DiscreteKind::Bool => {
                if value == 0.0 {
                    "false".to_string()
                } else if value == 1.0 {
                    "true".to_string()
                } else {
                    format!("<invalid {value}>")
                }
            }
        }
    }

    /// Whether `value` is one this variable can hold (an existing variant index, an integer
    /// of magnitude below 2^53, 0 or 1).
    pub fn accepts(&self, value: f64) -> bool {
        match &self.kind {
            DiscreteKind::Enum { variants, .. } => {
                value >= 0.0 && value.fract() == 0.0 && (value as usize) < variants.len()
            }
            // Beyond 2^53 `n + 1 == n`: such a counter would silently stop counting.
            DiscreteKind::Int => value.fract() == 0.0 && value.abs() < 9_007_199_254_740_992.0,
            DiscreteKind::Bool => value == 0.0 || value == 1.0,
        }
    }
}

/// Which zero crossings of a root function `g` fire a state event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// `g` goes from `<= 0` to `> 0` (`when a > b`, `when a >= b`).
    Rising,
    /// `g` goes from `>= 0` to `< 0` (`when a < b`, `when a <= b`).
    Falling,
    /// Either (`when a crosses b`).
    Both,
}

/// What makes an event fire. Slot numbers index the vector of
/// [`super::Model::eval_event_values`].
#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// `at 2 s`: at a time fixed for the run (the slot depends on parameters only). The
    /// solver lands on it exactly; there is no root finding.
    At { time: usize },
    /// `after other + 1.5 s`: `delay` after every firing of event `event` (the delay is
    /// evaluated when `event` fires).
    After { event: usize, delay: usize },
    /// `when ...`: a zero crossing of root function `root` in `direction`.
    When {
        root: usize,
        direction: Direction,
        /// Width of the band `g` must leave, on the side the next crossing comes from, before
        /// the event can fire again (same unit as `g`, `>= 0`).
        hysteresis: Option<usize>,
        /// The event fires only while this slot is nonzero; the discrete conjuncts of the
        /// condition (`when x > 1 m and valve == extend`).
        guard: Option<usize>,
    },
}

/// One action of an event, executed in order.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// `valve = extend;`: discrete variable `var` takes the value of slot `value`.
    Assign { var: usize, value: usize },
    /// `reinit(v, -e * v);`: component `y_index` of the state takes slot `value`.
    Reinit { y_index: usize, value: usize },
    /// `stop "cycle complete";`: the run ends successfully here.
    Stop { reason: String },
    /// `log "boom up";`: a line in the event log.
    Log { text: String },
    /// `warn "engine power exceeded";`: a line in the event log that the run's summary
    /// reports as a warning (with how often and when its event fired).
    Warn { text: String },
}

/// A quantity shown in the event log when a state event fires: the two sides of its
/// comparison, as the user wrote them.
#[derive(Clone, Debug, PartialEq)]
pub struct Shown {
    /// The expression as written (`length(lift_cyl)`).
    pub label: String,
    pub slot: usize,
    /// Divide the SI slot value by this to print it in `unit`.
    pub scale: f64,
    /// Empty for dimensionless values.
    pub unit: String,
}

/// A named event of the model's time diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct EventSpec {
    pub name: String,
    pub trigger: Trigger,
    pub actions: Vec<Action>,
    /// The trigger as written (`when length(lift_cyl) >= 1.3 m`), for messages.
    pub trigger_text: String,
    /// Values printed in the event log when it fires.
    pub shown: Vec<Shown>,
}
