//! The frames of the animation: the model's figure (its bodies' poses and points as symbolic
//! expressions of the coordinates) evaluated with the compiler's evaluator at every row of a
//! trajectory CSV, from that row's coordinates and states and the model's parameters.
//!
//! A trajectory belongs to the model when its header starts as `emtm run` writes it for that
//! model: `time`, the coordinates, their rates and the states (the model's `y` names), then
//! the outputs with their units. Anything else (another model's file, a table of other
//! numbers) is refused with the columns that differ.

use std::path::Path;

use anyhow::{Result, bail};
use emtm_compiler::pipeline::System;
use emtm_compiler::symbolic::eval::{Env, eval};
use emtm_compiler::symbolic::expr::ExprId;

use crate::plot::names::strip_unit;
use crate::plot::trajectory::{parse_header, parse_trajectory};

/// Numbers per body in a frame: origin (3), rotation body → world row by row (9), then 3 per
/// point of [`emtm_compiler::lower::ir::BodyFigure::points`].
pub const BODY_POSE_LEN: usize = 12;
/// Numbers per point mass: position (3) and mass.
pub const POINT_MASS_LEN: usize = 4;
/// Numbers per spring or actuator: its `from` end (3), then its `to` end (3).
pub const ELEMENT_LEN: usize = 6;
/// Numbers per world marker: its position.
pub const WORLD_MARKER_LEN: usize = 3;

/// Every row's figure, SI, row-major.
#[derive(Debug)]
pub struct Frames {
    pub times: Vec<f64>,
    /// The trajectory row of each frame (all rows, or those [`super::decimate::rows`] kept).
    pub source_rows: Vec<usize>,
    /// The trajectory's number of rows.
    pub source_count: usize,
    /// Numbers per row (the layout above: bodies in order, then point masses, springs and
    /// actuators, world markers).
    pub stride: usize,
    pub values: Vec<f64>,
}

impl Frames {
    pub fn rows(&self) -> usize {
        self.times.len()
    }

    #[cfg(test)]
    pub fn row(&self, index: usize) -> &[f64] {
        &self.values[index * self.stride..(index + 1) * self.stride]
    }

    /// Where body `body`'s numbers start in a row.
    pub fn body_offset(system: &System, body: usize) -> usize {
        system.figure.bodies[..body]
            .iter()
            .map(|b| BODY_POSE_LEN + 3 * b.points.len())
            .sum()
    }

    /// Where point mass `index`'s numbers start in a row.
    pub fn point_mass_offset(system: &System, index: usize) -> usize {
        Self::body_offset(system, system.figure.bodies.len()) + POINT_MASS_LEN * index
    }

    /// Where element `index`'s numbers start in a row.
    pub fn element_offset(system: &System, index: usize) -> usize {
        Self::point_mass_offset(system, system.figure.point_masses.len()) + ELEMENT_LEN * index
    }

    /// Where world marker `index`'s numbers start in a row.
    pub fn world_marker_offset(system: &System, index: usize) -> usize {
        Self::element_offset(system, system.figure.elements.len()) + WORLD_MARKER_LEN * index
    }
}

/// The output columns `emtm run` writes for `system`: `name [unit]` or `name`.
pub fn output_column_names(system: &System) -> Vec<String> {
    system
        .outputs
        .iter()
        .map(|o| match &o.unit_text {
            Some(u) => format!("{} [{u}]", o.name),
            None => o.name.clone(),
        })
        .collect()
}

/// The figure's expressions in frame order.
fn roots(system: &System) -> Vec<ExprId> {
    let figure = &system.figure;
    let mut roots = Vec::new();
    for body in &figure.bodies {
        roots.extend(body.origin);
        roots.extend(body.rotation.iter().flatten());
        for point in &body.points {
            roots.extend(point.position);
        }
    }
    for mass in &figure.point_masses {
        roots.extend(mass.position);
        roots.push(mass.mass);
    }
    for element in &figure.elements {
        roots.extend(element.from);
        roots.extend(element.to);
    }
    for marker in &figure.world_markers {
        roots.extend(marker.position);
    }
    roots
}

/// Check that `header` (of the file `source`) is a trajectory of `system`.
pub fn check_header(system: &System, header: &[String], source: &Path) -> Result<()> {
    let shown = source.display();
    let model = &system.name;
    let y_names = system.y_names();
    let columns = &header[1..];
    let missing: Vec<&str> = y_names
        .iter()
        .filter(|name| !columns.contains(name))
        .map(String::as_str)
        .collect();
    if !missing.is_empty() {
        bail!(
            "{shown} lacks the state column{} {} of model `{model}` (its columns: {}); write it with `emtm run` of the same model",
            if missing.len() == 1 { "" } else { "s" },
            quoted(&missing),
            listed(columns)
        );
    }
    let expected: Vec<String> = y_names
        .into_iter()
        .chain(output_column_names(system))
        .collect();
    if let Some(index) = (0..expected.len()).find(|&i| columns.get(i) != Some(&expected[i])) {
        bail!(
            "{shown} was not written by model `{model}`: its column {} is {}, the model's is `{}`; write it with `emtm run` of the same model",
            index + 2,
            columns
                .get(index)
                .map_or("missing".to_string(), |c| format!("`{c}`")),
            expected[index]
        );
    }
    Ok(())
}

/// The first columns of a file, enough to recognise it, and how many more there are.
fn listed(columns: &[String]) -> String {
    const SHOWN: usize = 12;
    let mut text = columns[..columns.len().min(SHOWN)].join(", ");
    if columns.len() > SHOWN {
        text.push_str(&format!(", … ({} more)", columns.len() - SHOWN));
    }
    text
}

fn quoted(names: &[&str]) -> String {
    let backticked: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    listed(&backticked)
}

/// Evaluate the figure of `system` at the rows of the trajectory `text` read from `source`
/// that [`super::decimate::rows`] keeps for `cap` frames and the firings at `events`.
pub fn compute(
    system: &System,
    text: &str,
    source: &Path,
    events: &[f64],
    cap: usize,
) -> Result<Frames> {
    let header = parse_header(text, source)?;
    check_header(system, &header, source)?;
    let n_coords = system.coords.len();
    let mut wanted: Vec<String> = system.coords.iter().map(|c| c.name.clone()).collect();
    wanted.extend(system.states.iter().map(|s| s.name.clone()));
    // Discrete variables come after `segment`; geometry may follow a mode through them.
    let discrete_columns: Vec<Option<String>> = system
        .discretes
        .iter()
        .map(|d| {
            header
                .iter()
                .skip_while(|name| name.as_str() != "segment")
                .find(|name| strip_unit(name) == d.name)
                .cloned()
        })
        .collect();
    wanted.extend(discrete_columns.iter().flatten().cloned());
    let trajectory = parse_trajectory(text, source, &wanted)?;
    if trajectory.times.is_empty() {
        bail!("{} has a header but no rows", source.display());
    }
    let roots = roots(system);
    let stride = roots.len();
    debug_assert_eq!(
        stride,
        Frames::world_marker_offset(system, system.figure.world_markers.len())
    );
    let mut inputs = system.param_values();
    let n_params = inputs.len();
    inputs.extend(system.discretes.iter().map(|d| d.initial));
    let mut coords = vec![0.0; n_coords];
    let mut states = vec![0.0; system.states.len()];
    let source_rows = super::decimate::rows(&trajectory.times, events, cap);
    let mut values = Vec::with_capacity(stride * source_rows.len());
    for &row in &source_rows {
        let time = trajectory.times[row];
        for (k, c) in coords.iter_mut().enumerate() {
            *c = trajectory.values[k][row];
        }
        for (k, s) in states.iter_mut().enumerate() {
            *s = trajectory.values[n_coords + k][row];
        }
        let mut column = n_coords + states.len();
        for (k, name) in discrete_columns.iter().enumerate() {
            if name.is_some() {
                inputs[n_params + k] = trajectory.values[column][row];
                column += 1;
            }
        }
        // Rates do not enter positions; zeros keep a stray rate from passing as NaN.
        let rates = vec![0.0; n_coords];
        let env = Env {
            time,
            coords: &coords,
            rates: &rates,
            states: &states,
            params: &inputs,
        };
        values.extend(eval(&system.arena, &roots, &env));
    }
    Ok(Frames {
        times: source_rows.iter().map(|&r| trajectory.times[r]).collect(),
        source_count: trajectory.times.len(),
        source_rows,
        stride,
        values,
    })
}
