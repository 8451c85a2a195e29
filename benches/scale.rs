//! How compile time grows with the size of a model, one input class at a time: a chain of
//! `let`s, a `let` cycle, a planar and a spatial chain of links, a large enum, a long line with many
//! diagnostics, one over-long sum, and a large table (the generators are in
//! `tests/scale/models.rs`).
//!
//! `benches/scale.sh` builds this and the release binary, has this write every class at two or
//! three sizes up to the full size (`--write DIR`), and measures `emtm check` (and `emtm
//! compile` of the link chains) on each under `/usr/bin/time -v`: wall time and peak memory,
//! so the growth ratio between sizes is visible. Without arguments (and under `cargo test
//! --benches`) every class is written once at its smallest size to a temporary directory
//! and checked to be non-empty.

#[path = "../tests/scale/models.rs"]
mod models;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(at) = args.iter().position(|a| a == "--write") {
        let dir = std::path::PathBuf::from(args.get(at + 1).map_or(".", String::as_str));
        std::fs::create_dir_all(&dir).expect("output directory");
        for (name, text) in files(false) {
            std::fs::write(dir.join(name), text).expect("write model");
        }
        return;
    }
    for (name, text) in files(true) {
        assert!(
            text.starts_with("model") || text.starts_with("enum"),
            "{name}"
        );
        println!("{name}: {} bytes", text.len());
    }
}

/// The inputs at doubling sizes up to those a user met (file names carry the class and the
/// size; `smallest` keeps only the first size of each class).
fn files(smallest: bool) -> Vec<(String, String)> {
    type Generator = fn(usize) -> String;
    let classes: [(&str, Generator, &[usize]); 9] = [
        (
            "let_chain",
            |n| models::let_chain(n, false),
            &[750, 1_500, 3_000],
        ),
        (
            "let_cycle",
            |n| models::let_chain(n, true),
            &[1_250, 2_500, 5_000],
        ),
        // Checked and compiled up to 200 links; past about 450 the model is refused.
        ("link_chain", models::link_chain, &[50, 100, 200]),
        ("link_check", models::link_chain, &[400, 1_000]),
        // Joints about y and x in turn: the angular velocities depend on the coordinates.
        ("spatial_chain", models::spatial_chain, &[50, 100, 200]),
        ("enum", models::big_enum, &[12_500, 25_000, 50_000]),
        // One diagnostic per hundred lets, all on one line.
        (
            "long_line",
            |n| models::long_line(n, 100),
            &[25_000, 50_000, 100_000],
        ),
        ("long_sum", models::long_sum, &[25_000, 50_000, 100_000]),
        ("table", models::big_table, &[50_000, 100_000, 200_000]),
    ];
    let mut out = Vec::new();
    for (class, generate, sizes) in classes {
        let sizes = if smallest { &sizes[..1] } else { sizes };
        for &n in sizes {
            out.push((format!("{class}_{n}.emtm"), generate(n)));
        }
    }
    out
}
