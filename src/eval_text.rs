//! `emtm eval --format text`: the evaluation as labelled tables to read — M with its rows
//! and columns named by coordinate, f and q̈ beside it, g by state — every number in its
//! shortest exact form, as the JSON has it.

use std::fmt::Write;

use emtm_compiler::emit::Evaluation;

/// The text `emtm eval --format text` prints for `evaluation` of the model `model`.
pub fn render(model: &str, evaluation: &Evaluation) -> String {
    let mut out = String::new();
    let coordinates = evaluation.coordinate_names();
    let n = coordinates.len();
    let _ = writeln!(out, "{model} at t = {} s (SI units)", evaluation.t);

    out.push_str("\nstate\n");
    let rows: Vec<Vec<String>> = evaluation
        .y
        .iter()
        .map(|(name, value)| vec![name.clone(), number(*value)])
        .collect();
    table(&mut out, None, &rows);

    if n > 0 {
        let mut head = vec![String::new()];
        head.extend(coordinates.iter().map(|c| c.to_string()));
        head.push("|".into());
        head.push("f".into());
        head.push("qdd".into());
        let rows: Vec<Vec<String>> = coordinates
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let mut row = vec![name.to_string()];
                row.extend(
                    evaluation.mass_matrix[i * n..(i + 1) * n]
                        .iter()
                        .map(|&v| number(v)),
                );
                row.push("|".into());
                row.push(number(evaluation.forcing[i]));
                row.push(match &evaluation.accelerations {
                    Some(qdd) => number(qdd[i]),
                    None => "-".into(),
                });
                row
            })
            .collect();
        out.push_str("\nM (rows and columns by coordinate) | f, qdd\n");
        table(&mut out, Some(&head), &rows);
        if evaluation.accelerations.is_none() {
            out.push_str("(qdd: M is not positive definite here)\n");
        }
        let eigenvalues = match &evaluation.eigenvalues {
            Some(values) => values
                .iter()
                .map(|&v| number(v))
                .collect::<Vec<_>>()
                .join(", "),
            None => "-".into(),
        };
        let condition = evaluation.condition.map_or("-".to_string(), |c| {
            if c.is_finite() {
                number(c)
            } else {
                "inf".into()
            }
        });
        let _ = writeln!(out, "M eigenvalues: {eigenvalues}; condition: {condition}");
    }

    let states = evaluation.state_names();
    if !states.is_empty() {
        out.push_str("\ng (state rates)\n");
        let rows: Vec<Vec<String>> = states
            .iter()
            .zip(&evaluation.state_rates)
            .map(|(name, &value)| vec![format!("der({name})"), number(value)])
            .collect();
        table(&mut out, None, &rows);
    }

    let _ = writeln!(
        out,
        "\nT = {} J, V = {} J",
        number(evaluation.kinetic),
        number(evaluation.potential)
    );
    if !evaluation.outputs.is_empty() {
        out.push_str("\noutputs (SI)\n");
        let rows: Vec<Vec<String>> = evaluation
            .outputs
            .iter()
            .map(|(name, value)| vec![name.clone(), number(*value)])
            .collect();
        table(&mut out, None, &rows);
    }
    out
}

fn number(value: f64) -> String {
    value.to_string()
}

/// Rows of cells, each column as wide as its widest cell, indented by two spaces; the first
/// column left-aligned (names), the others right-aligned (numbers).
fn table(out: &mut String, head: Option<&[String]>, rows: &[Vec<String>]) {
    let all: Vec<&[String]> = head
        .into_iter()
        .chain(rows.iter().map(Vec::as_slice))
        .collect();
    let n_columns = all.iter().map(|r| r.len()).max().unwrap_or(0);
    let widths: Vec<usize> = (0..n_columns)
        .map(|j| {
            all.iter()
                .filter_map(|r| r.get(j))
                .map(|c| c.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    for row in all {
        out.push(' ');
        for (j, cell) in row.iter().enumerate() {
            let pad = widths[j] - cell.chars().count();
            out.push(' ');
            if j == 0 {
                out.push_str(cell);
                // No trailing spaces after the last cell.
                if row.len() > 1 {
                    out.push_str(&" ".repeat(pad));
                }
            } else {
                out.push_str(&" ".repeat(pad));
                out.push_str(cell);
            }
        }
        out.push('\n');
    }
}
