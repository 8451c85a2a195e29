//! How the derivation's cost grows with the model: with the coupling, not with the number of
//! coordinates alone. `cargo bench --bench derive_scaling` prints the derivation time of
//! n independent pendulums and of an n-link chain, and each time's ratio to the previous n.
//!
//! n pendulums hinged to the world have a diagonal mass matrix and a few nodes per pendulum, so
//! their derivation should take time proportional to n. It used to grow like n³ (the mass
//! matrix summed every body into every entry) and n² (every partial derivative walked the whole
//! energy): 0.23 s at n = 100 and 9.4 s at n = 400, 41 times as long for 4 times the pendulums.

use emtm_compiler::diag::{Diagnostics, SourceMap};
use emtm_compiler::pipeline::{self, CompileOptions, Timings};
use emtm_compiler::resolve::NoFiles;

/// `n` identical pendulums, each hinged to the world at its own point.
fn star(n: usize) -> String {
    let mut source = String::from("model Star {\n    gravity = [0, 0, -9.81] m/s^2;\n");
    for i in 0..n {
        source.push_str(&format!(
            "    body b{i} {{ mass = 1 kg; com = [0.5, 0, 0] m; \
             inertia = diag(0.01, 0.1, 0.1) kg*m^2; }}\n    \
             joint j{i}: revolute(world -> b{i}) {{ axis = [0, 1, 0]; origin = [{i}, 0, 0] m; \
             init = 0.1; }}\n"
        ));
    }
    source.push_str("}\n");
    source
}

/// The derivation stage's time, the best of three compilations.
fn derive_seconds(source: &str) -> f64 {
    (0..3)
        .map(|_| {
            let mut sources = SourceMap::default();
            let root = sources.add("star.emtm", source);
            let options = CompileOptions {
                model: None,
                overrides: Vec::new(),
                simplify: false,
                form: None,
            };
            let mut diags = Diagnostics::default();
            let mut timings = Timings::default();
            let system = pipeline::compile(
                &mut sources,
                root,
                &NoFiles,
                &options,
                &mut diags,
                &mut timings,
            );
            let system = system.expect("the star compiles");
            assert_eq!(system.n_coords(), source.matches("joint").count());
            timings.derive
        })
        .fold(f64::INFINITY, f64::min)
}

/// A model family: its name, its source for size n, and the sizes timed.
type Family = (&'static str, fn(usize) -> String, &'static [usize]);

fn main() {
    println!("derivation time (best of 3), ms, and its ratio to the previous size");
    let families: [Family; 2] = [
        ("independent pendulums", star, &[50, 100, 200, 400]),
        ("planar chain", chain, &[10, 20, 40]),
    ];
    for (family, build, sizes) in families {
        let mut previous: Option<f64> = None;
        for &n in sizes {
            let seconds = derive_seconds(&build(n));
            let ratio = previous.map_or(String::new(), |p| format!("  x{:.1}", seconds / p));
            println!(
                "  {family:<22} n = {n:>3}: {:>9.2} ms{ratio}",
                seconds * 1e3
            );
            previous = Some(seconds);
        }
    }
}

/// An `n`-link planar chain of equal links, each hinged to the previous one.
fn chain(n: usize) -> String {
    let mut source = String::from("model Chain {\n    gravity = [0, 0, -9.81] m/s^2;\n");
    for i in 0..n {
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("b{}", i - 1)
        };
        let origin = if i == 0 { 0 } else { 1 };
        source.push_str(&format!(
            "    body b{i} {{ mass = 1 kg; com = [0.5, 0, 0] m; \
             inertia = diag(0.01, 0.1, 0.1) kg*m^2; }}\n    \
             joint j{i}: revolute({parent} -> b{i}) {{ axis = [0, 1, 0]; origin = [{origin}, 0, 0] m; \
             init = 0.1; }}\n"
        ));
    }
    source.push_str("}\n");
    source
}
