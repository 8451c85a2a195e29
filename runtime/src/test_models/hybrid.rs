//! Hand-written models with discrete variables and events, for the event tests: a bouncing
//! ball in mass-matrix form ([`BouncingBall`]) and first-order models assembled from plain
//! functions ([`ScriptedModel`]), so each test states its time diagram next to its check.

use crate::model::hybrid::{
    Action, Direction, DiscreteKind, DiscreteVar, EventSpec, Shown, Trigger,
};
use crate::model::{Dims, Inputs, Model};

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|name| (*name).to_string()).collect()
}

/// A ball dropped from rest at height `h0` under gravity `g`, bouncing with restitution `e`:
/// `h'' = -g`, and the event `impact` (`when h < 0`, falling) does `reinit(der(h), -e ·
/// der(h))`. A second event, `apex` (`when der(h) < 0`), shows `h` at every top of a flight
/// (the start is the first). Parameters `[g, e, h0]`.
pub struct BouncingBall {
    events: Vec<EventSpec>,
}

impl Default for BouncingBall {
    fn default() -> Self {
        let shown_height = Shown {
            label: "h".to_string(),
            slot: 1,
            scale: 1.0,
            unit: "m".to_string(),
        };
        BouncingBall {
            events: vec![
                EventSpec {
                    name: "impact".to_string(),
                    trigger: Trigger::When {
                        root: 0,
                        direction: Direction::Falling,
                        hysteresis: None,
                        guard: None,
                    },
                    actions: vec![Action::Reinit {
                        y_index: 1,
                        value: 0,
                    }],
                    trigger_text: "when h < 0 m".to_string(),
                    shown: vec![shown_height.clone()],
                },
                EventSpec {
                    name: "apex".to_string(),
                    trigger: Trigger::When {
                        root: 1,
                        direction: Direction::Falling,
                        hysteresis: None,
                        guard: None,
                    },
                    actions: Vec::new(),
                    trigger_text: "when der(h) < 0 m/s".to_string(),
                    shown: vec![shown_height],
                },
            ],
        }
    }
}

impl BouncingBall {
    /// Impact `k` (from 1) of the closed form: `t_1 = sqrt(2 h0 / g)`, then flights of
    /// `2 e^k v_1 / g` with `v_1 = sqrt(2 g h0)`.
    pub fn impact_time(params: &[f64; 3], k: u32) -> f64 {
        let [g, e, h0] = *params;
        let v1 = (2.0 * g * h0).sqrt();
        let mut time = (2.0 * h0 / g).sqrt();
        for flight in 1..k {
            time += 2.0 * e.powi(flight as i32) * v1 / g;
        }
        time
    }

    /// Height of apex `k` (from 0, the start): `e^(2k) h0`.
    pub fn apex_height(params: &[f64; 3], k: u32) -> f64 {
        let [_, e, h0] = *params;
        e.powi(2 * k as i32) * h0
    }
}

impl Model for BouncingBall {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 1,
            n_states: 0,
            n_params: 3,
            n_outputs: 0,
            mass_depends_on_states: false,
        }
    }

    /// Earth's gravity, restitution 0.8, dropped from 1 m.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&[9.81, 0.8, 1.0])
    }

    fn y_names(&self) -> Vec<String> {
        names(&["h", "der(h)"])
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn initial_state(&self, p: &[f64], y0: &mut [f64]) {
        y0[0] = p[2];
        y0[1] = 0.0;
    }

    fn eval_dynamics(&self, _t: f64, _y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        out[1] = -p[0];
    }

    fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}

    fn events(&self) -> &[EventSpec] {
        &self.events
    }

    fn n_roots(&self) -> usize {
        2
    }

    fn eval_roots(&self, _t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0];
        out[1] = y[1];
    }

    fn n_event_values(&self) -> usize {
        2
    }

    fn eval_event_values(&self, _t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = -p[1] * y[1];
        out[1] = y[0];
    }
}

/// `(t, y, p, out)`: the shape of every function of a [`ScriptedModel`]. `p` is the user's
/// parameters followed by the discrete values (the model prepares nothing).
pub type Function = fn(f64, &[f64], &[f64], &mut [f64]);

/// A first-order model `x' = rates(t, x, p)` (no coordinates) with discrete variables and
/// events given as plain data and functions.
pub struct ScriptedModel {
    /// Names of the states.
    pub y_names: Vec<String>,
    /// The initial state.
    pub y0: Vec<f64>,
    /// Number of user parameters.
    pub params: usize,
    /// Writes `x'`.
    pub rates: Function,
    /// The discrete variables.
    pub discrete: Vec<DiscreteVar>,
    /// The events, in declaration order.
    pub events: Vec<EventSpec>,
    /// Number of root functions.
    pub n_roots: usize,
    /// Writes the root functions.
    pub roots: Function,
    /// Number of event values.
    pub n_values: usize,
    /// Writes the event values.
    pub values: Function,
}

fn no_function(_t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}

impl ScriptedModel {
    /// States named `y_names` starting at `y0`, with `params` parameters and rates `rates`;
    /// no discrete variables, events, roots or values yet.
    pub fn new(y_names: &[&str], y0: &[f64], params: usize, rates: Function) -> Self {
        ScriptedModel {
            y_names: names(y_names),
            y0: y0.to_vec(),
            params,
            rates,
            discrete: Vec::new(),
            events: Vec::new(),
            n_roots: 0,
            roots: no_function,
            n_values: 0,
            values: no_function,
        }
    }

    /// With `n` roots computed by `roots`.
    pub fn with_roots(mut self, n: usize, roots: Function) -> Self {
        self.n_roots = n;
        self.roots = roots;
        self
    }

    /// With `n` event values computed by `values`.
    pub fn with_values(mut self, n: usize, values: Function) -> Self {
        self.n_values = n;
        self.values = values;
        self
    }

    /// With a discrete variable.
    pub fn with_discrete(mut self, name: &str, kind: DiscreteKind, initial: f64) -> Self {
        self.discrete.push(DiscreteVar {
            name: name.to_string(),
            kind,
            initial,
        });
        self
    }

    /// With an event (declared after the ones before).
    pub fn with_event(mut self, name: &str, trigger: Trigger, actions: Vec<Action>) -> Self {
        self.events.push(EventSpec {
            name: name.to_string(),
            trigger,
            actions,
            trigger_text: String::new(),
            shown: Vec::new(),
        });
        self
    }
}

impl Model for ScriptedModel {
    fn dims(&self) -> Dims {
        Dims {
            n_coords: 0,
            n_states: self.y0.len(),
            n_params: self.params,
            n_outputs: 0,
            mass_depends_on_states: false,
        }
    }

    /// A scripted model has no nominal parameters: they are NaN, so a run that does not give
    /// its own fails at the first evaluation that reads one.
    fn default_inputs(&self) -> Inputs {
        self.inputs(&vec![f64::NAN; self.params])
    }

    fn y_names(&self) -> Vec<String> {
        self.y_names.clone()
    }

    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn initial_state(&self, _p: &[f64], y0: &mut [f64]) {
        y0.copy_from_slice(&self.y0);
    }

    fn eval_dynamics(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        (self.rates)(t, y, p, out);
    }

    fn eval_outputs(&self, _t: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}

    fn discrete_vars(&self) -> &[DiscreteVar] {
        &self.discrete
    }

    fn events(&self) -> &[EventSpec] {
        &self.events
    }

    fn n_roots(&self) -> usize {
        self.n_roots
    }

    fn eval_roots(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        (self.roots)(t, y, p, out);
    }

    fn n_event_values(&self) -> usize {
        self.n_values
    }

    fn eval_event_values(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        (self.values)(t, y, p, out);
    }
}

/// A `when` trigger on root `root` without hysteresis or guard.
pub fn when(root: usize, direction: Direction) -> Trigger {
    Trigger::When {
        root,
        direction,
        hysteresis: None,
        guard: None,
    }
}

/// An integer discrete variable kind.
pub fn int_kind() -> DiscreteKind {
    DiscreteKind::Int
}

/// `x' = -x / τ` in mode 0 and `x' = +c` in mode 1; the event `switch` (`when x < x_s`)
/// sets the mode to 1. From `x = 1` the switch comes at `t* = τ ln(1 / x_s)`, after which
/// `x = x_s + c (t - t*)`. Parameters `[τ, c, x_s]`, then the mode.
pub fn two_mode_decay() -> ScriptedModel {
    fn rates(_t: f64, y: &[f64], p: &[f64], dy: &mut [f64]) {
        dy[0] = if p[3] == 0.0 { -y[0] / p[0] } else { p[1] };
    }
    fn roots(_t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = y[0] - p[2];
    }
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    ScriptedModel::new(&["x"], &[1.0], 3, rates)
        .with_discrete("mode", int_kind(), 0.0)
        .with_roots(1, roots)
        .with_values(1, values)
        .with_event(
            "switch",
            when(0, Direction::Falling),
            vec![Action::Assign { var: 0, value: 0 }],
        )
}

/// A sliding mode: `x' = +1` while `side` is `below` (0) and `-1` while it is `above` (1),
/// with `up` (`when x > 0 and side == below`, sets `above`) and `down` (`when x < 0 and
/// side == above`, sets `below`). From `x = -1` it reaches 0 at `t = 1` and then switches
/// at every step of the event location: an ideal chattering model.
pub fn sliding_mode() -> ScriptedModel {
    fn rates(_t: f64, _y: &[f64], p: &[f64], dy: &mut [f64]) {
        dy[0] = if p[0] == 0.0 { 1.0 } else { -1.0 };
    }
    fn roots(_t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0];
    }
    fn values(_t: f64, _y: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = f64::from(p[0] == 0.0);
        out[1] = f64::from(p[0] == 1.0);
        out[2] = 0.0;
        out[3] = 1.0;
    }
    let guarded = |direction, guard| Trigger::When {
        root: 0,
        direction,
        hysteresis: None,
        guard: Some(guard),
    };
    ScriptedModel::new(&["x"], &[-1.0], 0, rates)
        .with_discrete(
            "side",
            DiscreteKind::Enum {
                type_name: "Side".to_string(),
                variants: names(&["below", "above"]),
            },
            0.0,
        )
        .with_roots(1, roots)
        .with_values(4, values)
        .with_event(
            "up",
            guarded(Direction::Rising, 0),
            vec![Action::Assign { var: 0, value: 3 }],
        )
        .with_event(
            "down",
            guarded(Direction::Falling, 1),
            vec![Action::Assign { var: 0, value: 2 }],
        )
}

/// Two events that trigger each other at one instant: `x' = 1` from `x = -1`; `flip`
/// (`when x > 0`) does `reinit(x, -1)` and `flop` (`when x < 0`) does `reinit(x, 1)`.
pub fn ping_pong() -> ScriptedModel {
    fn rates(_t: f64, _y: &[f64], _p: &[f64], dy: &mut [f64]) {
        dy[0] = 1.0;
    }
    fn roots(_t: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = y[0];
    }
    fn values(_t: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = -1.0;
        out[1] = 1.0;
    }
    ScriptedModel::new(&["x"], &[-1.0], 0, rates)
        .with_roots(1, roots)
        .with_values(2, values)
        .with_event(
            "flip",
            when(0, Direction::Rising),
            vec![Action::Reinit {
                y_index: 0,
                value: 0,
            }],
        )
        .with_event(
            "flop",
            when(0, Direction::Falling),
            vec![Action::Reinit {
                y_index: 0,
                value: 1,
            }],
        )
}
