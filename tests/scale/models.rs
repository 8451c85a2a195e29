//! Generated models that grow along one axis each, for the scaling tests (`tests/scale.rs`)
//! and the scaling benchmark (`benches/scale.rs`). Each takes its size and returns the file's
//! text; the sizes a user met are in the benchmark, the tests use smaller ones.

#![allow(
    dead_code,
    reason = "the tests and the benchmark use different subsets"
)]

use std::fmt::Write as _;

/// One model with a state `x` and `n` lets, each naming the next: `let l0 = l1 + x; ...`.
/// With `cycle` the last let names the first (a `cyclic-definition`), else it is `x` alone.
pub fn let_chain(n: usize, cycle: bool) -> String {
    let mut text = String::from("model LetChain {\n    state x: m = 1 m;\n");
    for i in 0..n {
        let next = if i + 1 < n {
            format!("l{} + x", i + 1)
        } else if cycle {
            "l0 + x".to_string()
        } else {
            "x".to_string()
        };
        let _ = writeln!(text, "    let l{i} = {next};");
    }
    text.push_str("    der(x) = -l0 / 1 s;\n}\n");
    text
}

/// A planar chain of `links` uniform rods, each hanging from the previous one by a revolute
/// joint about y (the n-link pendulum).
pub fn link_chain(links: usize) -> String {
    let mut text = String::from(
        "model Chain {\n    param m: kg = 1 kg;\n    param l: m = 0.5 m;\n    \
         gravity = [0, 0, -9.81] m/s^2;\n",
    );
    for i in 0..links {
        let _ = writeln!(
            text,
            "    body b{i} {{\n        mass = m;\n        com = [0 m, 0 m, -l / 2];\n        \
             inertia = diag(m * l^2 / 12, m * l^2 / 12, 0 kg*m^2);\n    }}"
        );
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("b{}", i - 1)
        };
        let origin = if i == 0 {
            "[0 m, 0 m, 0 m]"
        } else {
            "[0 m, 0 m, -l]"
        };
        let _ = writeln!(
            text,
            "    joint j{i}: revolute({parent} -> b{i}) {{\n        axis = [0, 1, 0];\n        \
             origin = {origin};\n        init = 10 deg;\n    }}"
        );
    }
    text.push_str("    simulation { t_end = 1 s; dt_out = 10 ms; }\n}\n");
    text
}

/// A spatial chain of `links` rods whose joints turn alternately about y and x, each rod with
/// a small inertia about its own axis too.
pub fn spatial_chain(links: usize) -> String {
    let mut text = String::from(
        "model Spatial {\n    param m: kg = 1 kg;\n    param l: m = 0.5 m;\n    \
         gravity = [0, 0, -9.81] m/s^2;\n",
    );
    for i in 0..links {
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("b{}", i - 1)
        };
        let origin = if i == 0 {
            "[0 m, 0 m, 0 m]"
        } else {
            "[0 m, 0 m, -l]"
        };
        let axis = if i % 2 == 0 { "[0, 1, 0]" } else { "[1, 0, 0]" };
        let _ = writeln!(
            text,
            "    body b{i} {{ mass = m; com = [0 m, 0 m, -l / 2]; \
             inertia = diag(m * l^2 / 12, m * l^2 / 12, m * l^2 / 100); }}\n    \
             joint j{i}: revolute({parent} -> b{i}) {{ axis = {axis}; origin = {origin}; \
             init = 10 deg; }}"
        );
    }
    text.push_str("}\n");
    text
}

/// An enum of `variants` variants, a discrete variable of it and a `match` on it.
pub fn big_enum(variants: usize) -> String {
    let mut text = String::from("enum Big {");
    for i in 0..variants {
        let _ = write!(text, "{} v{i}", if i == 0 { "" } else { "," });
    }
    text.push_str(" }\n\nmodel Enum {\n    state x: m = 0 m;\n    discrete d: Big = v0;\n");
    text.push_str(
        "    der(x) = match d { v0 => 1 m/s, _ => 0 m/s };\n    \
         output last: 1 = if d == Big.v",
    );
    let _ = writeln!(text, "{} then 1 else 0;\n}}", variants.saturating_sub(1));
    text
}

/// One sum of `terms` copies of `x` on one line, with a metre added to the seconds: far more
/// operators than an expression may have, so the line draws one `syntax-error`.
pub fn long_sum(terms: usize) -> String {
    let mut text = String::from("model Long {\n    state x: s = 0 s;\n    der(x) = 1 + 0 * (");
    for i in 0..terms {
        text.push_str(if i == 0 { "x" } else { " + x" });
    }
    text.push_str(" + 1 m) / 1 s;\n}\n");
    text
}

/// One line holding `terms` lets, every `error_every`-th of which adds metres to the state's
/// seconds (a `unit-mismatch` each): many diagnostics on one long line.
pub fn long_line(terms: usize, error_every: usize) -> String {
    let mut text = String::from("model Long {\n    state x: s = 0 s;\n    der(x) = 1;\n   ");
    for i in 0..terms {
        let unit = if i % error_every == error_every - 1 {
            "m"
        } else {
            "s"
        };
        let _ = write!(text, " let a{i} = x + 1 {unit};");
    }
    text.push_str("\n}\n");
    text
}

/// A linear table of `points` points used by one state's derivative.
pub fn big_table(points: usize) -> String {
    let mut xs = String::new();
    let mut ys = String::new();
    for i in 0..points {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(xs, "{sep}{i}");
        let _ = write!(ys, "{sep}{}", (i % 7) as f64 * 0.5);
    }
    format!(
        "model Table {{\n    table curve(linear) {{ x = [{xs}] s; y = [{ys}]; }}\n    \
         state x: 1 = 0;\n    der(x) = curve(time) / 1 s;\n}}\n"
    )
}
