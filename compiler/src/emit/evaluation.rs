//! A compiled system evaluated at one state (`emtm eval`): M, f, g, the accelerations, M's
//! spectrum, the energies and the outputs, so that a derivation can be cross-checked, and a
//! nearly singular M diagnosed, at any state.

use std::io::{self, Write};

use emtm_runtime::linalg::spectrum::spectrum;
use emtm_runtime::linalg::{cholesky_in_place, cholesky_solve_in_place};
use emtm_runtime::model::Model;
use serde_json::{Value, json};

use crate::compiled::CompiledModel;
use crate::pipeline::System;

/// Everything the generated code gives at one `(t, y)` with inputs `p`, in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub t: f64,
    /// The state vector's entries by name, in order.
    pub y: Vec<(String, f64)>,
    /// The mass matrix, row by row (`n × n`).
    pub mass_matrix: Vec<f64>,
    pub forcing: Vec<f64>,
    pub state_rates: Vec<f64>,
    /// `M⁻¹ f` by Cholesky; `None` when M is not positive definite here.
    pub accelerations: Option<Vec<f64>>,
    /// M's eigenvalues, ascending, and its condition number; `None` when the analysis fails.
    pub eigenvalues: Option<Vec<f64>>,
    pub condition: Option<f64>,
    pub kinetic: f64,
    pub potential: f64,
    /// The outputs by name, in SI.
    pub outputs: Vec<(String, f64)>,
}

/// Evaluate `model` (compiled from `system`) at time `t`, state `y`, inputs `p`.
pub fn evaluate(
    system: &System,
    model: &CompiledModel,
    t: f64,
    y: &[f64],
    p: &[f64],
) -> Evaluation {
    let dims = model.dims();
    let n = dims.n_coords;
    let mut dynamics = vec![0.0; dims.n_dynamics()];
    model.eval_dynamics(t, y, p, &mut dynamics);
    let mut outputs = vec![0.0; dims.n_outputs];
    model.eval_outputs(t, y, p, &mut outputs);
    let (kinetic, potential) = model.energy(t, y, p);
    let mass_matrix = dynamics[..n * n].to_vec();
    let forcing = dynamics[n * n..n * n + n].to_vec();
    let state_rates = dynamics[n * n + n..].to_vec();
    let mut factor = mass_matrix.clone();
    let accelerations = cholesky_in_place(&mut factor, n).ok().map(|()| {
        let mut rhs = forcing.clone();
        cholesky_solve_in_place(&factor, n, &mut rhs);
        rhs
    });
    let analysis = spectrum(&mass_matrix, n);
    Evaluation {
        t,
        y: model
            .y_names()
            .iter()
            .cloned()
            .zip(y.iter().copied())
            .collect(),
        accelerations,
        eigenvalues: analysis.as_ref().map(|a| a.eigenvalues.clone()),
        condition: analysis.as_ref().map(|a| a.condition_number()),
        mass_matrix,
        forcing,
        state_rates,
        kinetic,
        potential,
        outputs: system
            .outputs
            .iter()
            .map(|o| o.name.clone())
            .zip(outputs)
            .collect(),
    }
}

impl Evaluation {
    /// The coordinates, in order: the rows and columns of M, the entries of f and q̈.
    pub fn coordinate_names(&self) -> Vec<&str> {
        let n = self.forcing.len();
        self.y[..n].iter().map(|(name, _)| name.as_str()).collect()
    }

    /// The first-order states, in order: the entries of g.
    pub fn state_names(&self) -> Vec<&str> {
        let n = self.forcing.len();
        self.y[2 * n..]
            .iter()
            .map(|(name, _)| name.as_str())
            .collect()
    }

    /// The JSON document `emtm eval` prints; numbers that are not finite become strings
    /// (`"NaN"`, `"inf"`), which JSON has no numbers for.
    pub fn to_json(&self) -> Value {
        let num = |v: f64| {
            if v.is_finite() {
                json!(v)
            } else {
                json!(v.to_string())
            }
        };
        let list = |values: &[f64]| Value::Array(values.iter().map(|&v| num(v)).collect());
        let named = |pairs: &[(String, f64)]| {
            pairs
                .iter()
                .map(|(name, v)| (name.clone(), num(*v)))
                .collect::<serde_json::Map<_, _>>()
        };
        let n = self.forcing.len();
        let m: Vec<Value> = (0..n)
            .map(|i| list(&self.mass_matrix[i * n..(i + 1) * n]))
            .collect();
        let coordinates = self.coordinate_names();
        let y_order: Vec<&str> = self.y.iter().map(|(name, _)| name.as_str()).collect();
        json!({
            "t": self.t,
            "y": named(&self.y),
            // The arrays in model order, labelled: `y` above is an object, keyed by name.
            "labels": {
                "y": y_order,
                "M_rows": coordinates,
                "M_columns": coordinates,
                "f": coordinates,
                "qdd": coordinates,
                "g": self.state_names(),
            },
            "M": m,
            "f": list(&self.forcing),
            "g": list(&self.state_rates),
            "qdd": self.accelerations.as_deref().map_or(Value::Null, list),
            "M_eigenvalues": self.eigenvalues.as_deref().map_or(Value::Null, list),
            "M_condition": self.condition.map_or(Value::Null, num),
            "T": num(self.kinetic),
            "V": num(self.potential),
            "outputs_si": named(&self.outputs),
        })
    }

    /// [`to_json`](Self::to_json), pretty-printed with a final newline.
    pub fn write_json(&self, out: &mut dyn Write) -> io::Result<()> {
        serde_json::to_writer_pretty(&mut *out, &self.to_json())?;
        writeln!(out)
    }
}
