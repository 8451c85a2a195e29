//! `emtm eval` as data: M's rows and columns, f, q̈ and g labelled in the model's order, and
//! the values under those labels against hand derivations.

use crate::common;

use serde_json::Value;

fn eval_json(args: &[&str]) -> Value {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    let out = common::emtm(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json")
}

fn names(value: &Value) -> Vec<String> {
    value
        .as_array()
        .expect("a list")
        .iter()
        .map(|v| v.as_str().expect("a name").to_string())
        .collect()
}

/// The entry of M at the coordinates named `row` and `column`, found through the labels.
fn m_at(doc: &Value, row: &str, column: &str) -> f64 {
    let rows = names(&doc["labels"]["M_rows"]);
    let columns = names(&doc["labels"]["M_columns"]);
    let i = rows.iter().position(|r| r == row).expect("row label");
    let j = columns
        .iter()
        .position(|c| c == column)
        .expect("column label");
    doc["M"][i][j].as_f64().expect("a number")
}

/// The labels are the coordinates in the order `emtm compile --emit json` lists them (the
/// order of `--at q=[..]`), and M under them is the double pendulum's by hand: two uniform
/// rods of masses m1, m2 and lengths l1, l2, the elbow angle φ relative to the upper rod,
///   M11 = m1 l1²/3 + m2 (l1² + l2²/3 + l1 l2 cos φ),
///   M12 = m2 (l2²/3 + l1 l2 cos φ / 2),   M22 = m2 l2²/3.
#[test]
fn eval_labels_follow_the_coordinate_order_and_m_matches_the_hand_derivation() {
    let model = "examples/double_pendulum.emtm";
    let compiled = common::emtm(&["compile", model, "--emit", "json"]);
    let system: Value = serde_json::from_slice(&compiled.stdout).expect("json");
    let coordinates: Vec<String> = system["coordinates"]
        .as_array()
        .expect("coordinates")
        .iter()
        .map(|c| c["name"].as_str().expect("name").to_string())
        .collect();
    assert_eq!(coordinates, ["shoulder", "elbow"]);

    let (shoulder, elbow) = (0.3_f64, -0.7_f64);
    let at = format!("q=[{shoulder}, {elbow}], qd=[0.5, -1]");
    let doc = eval_json(&[model, "--at", &at]);
    let labels = &doc["labels"];
    for key in ["M_rows", "M_columns", "f", "qdd"] {
        assert_eq!(names(&labels[key]), coordinates, "{key}");
    }
    assert_eq!(
        names(&labels["y"]),
        ["shoulder", "elbow", "der(shoulder)", "der(elbow)"]
    );
    assert!(names(&labels["g"]).is_empty());
    // The state entries under their labels are the values given, in the given order.
    assert_eq!(doc["y"]["shoulder"].as_f64(), Some(shoulder));
    assert_eq!(doc["y"]["elbow"].as_f64(), Some(elbow));

    let (m1, m2, l1, l2) = (2.0, 1.0, 1.0, 0.7);
    let m11 = m1 * l1 * l1 / 3.0 + m2 * (l1 * l1 + l2 * l2 / 3.0 + l1 * l2 * elbow.cos());
    let m12 = m2 * (l2 * l2 / 3.0 + l1 * l2 * elbow.cos() / 2.0);
    let m22 = m2 * l2 * l2 / 3.0;
    // Symbolic derivation against the formula: agreement to rounding.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    for (row, column, expected) in [
        ("shoulder", "shoulder", m11),
        ("shoulder", "elbow", m12),
        ("elbow", "shoulder", m12),
        ("elbow", "elbow", m22),
    ] {
        let got = m_at(&doc, row, column);
        assert!(
            close(got, expected),
            "M[{row}][{column}] = {got}, by hand {expected}"
        );
    }
}

/// A pendulum's M = m l² and f = -m g l sin θ, with the parameters set on the command line;
/// the text form shows the same numbers under the coordinate's name.
#[test]
fn a_pendulum_evaluates_to_m_l_squared_in_json_and_text() {
    let model = "examples/pendulum.emtm";
    let (m, l, theta) = (3.0_f64, 0.5_f64, 0.4_f64);
    let at = format!("q=[{theta}], qd=[0]");
    let sets = ["--set", "m=3kg", "--set", "l=0.5m"];
    let mut args = vec![model, "--at", &at];
    args.extend_from_slice(&sets);
    let doc = eval_json(&args);
    assert_eq!(names(&doc["labels"]["f"]), ["theta"]);
    let expected_m = m * l * l;
    let expected_f = -m * 9.81 * l * theta.sin();
    assert!((m_at(&doc, "theta", "theta") - expected_m).abs() < 1e-14);
    let f = doc["f"][0].as_f64().expect("f");
    assert!(
        (f - expected_f).abs() < 1e-12,
        "f = {f}, by hand {expected_f}"
    );

    let mut text_args = vec!["eval", model, "--at", &at, "--format", "text"];
    text_args.extend_from_slice(&sets);
    let out = common::emtm(&text_args);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    // The row of M under the coordinate's name: M, then f and qdd, as the JSON's numbers.
    let row = text
        .lines()
        .skip_while(|line| !line.starts_with("M (rows and columns"))
        // The title, then the row of column names.
        .skip(2)
        .find(|line| line.trim_start().starts_with("theta"))
        .unwrap_or_else(|| panic!("no row `theta` under M in:\n{text}"));
    let cells: Vec<&str> = row.split_whitespace().collect();
    let qdd = doc["qdd"][0].as_f64().expect("qdd");
    assert_eq!(
        cells,
        [
            "theta",
            &doc["M"][0][0].as_f64().expect("M").to_string(),
            "|",
            &f.to_string(),
            &qdd.to_string()
        ]
    );
    assert!(text.starts_with("Pendulum at t = 0 s"), "{text}");
}
