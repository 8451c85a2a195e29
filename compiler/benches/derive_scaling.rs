//! How the derivation's cost grows with the model: with the coupling, not with the number of
//! coordinates alone. `cargo bench --bench derive_scaling` prints the derivation time of
//! n independent pendulums and of an n-link chain, and each time's ratio to the previous n.
//!
//! n pendulums hinged to the world have a diagonal mass matrix and a few nodes per pendulum, so
//! their derivation should take time proportional to n. It used to grow like n³ (the mass
//! matrix summed every body into every entry) and n² (every partial derivative walked the whole
//! energy): 0.23 s at n = 100 and 9.4 s at n = 400, 41 times as long for 4 times the pendulums.
//!
//! Then the exact Jacobian of the planar chain (`BuildOptions::jacobian`): what it adds to the
//! build and its tape's size next to the dynamics tape's. `∂M/∂q` alone has `n³` entries of
//! `O(n)` terms each, so its cost grows like `n⁴`: measured (release, 2 shared cores) 3 links
//! add 1.3 ms and a tape 1.9 times the dynamics', 6 links 28 ms (4.4 times), 12 links 0.31 s
//! (6.7 times), 24 links about 8 s (11 times the nodes: 2 s differentiation, 3 s
//! simplification, 3 s JIT), which is why 24 links are not in the table.
//!
//! Last, simplification alone on DAGs of 2,500 to 10,000 nodes: its time should double with
//! the size (it was budgeted at 2 ms for 5,000 nodes).

use std::time::Instant;

use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::diag::{Diagnostics, SourceMap};
use emtm_compiler::pipeline::{self, CompileOptions, System, Timings};
use emtm_compiler::resolve::NoFiles;
use emtm_compiler::symbolic::expr::{Arena, ExprId, Func1, Var};
use emtm_compiler::symbolic::simplify::simplify;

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

/// Compile `source` (simplified or not), with the stage times.
fn compile(source: &str, simplify: bool) -> (System, Timings) {
    let mut sources = SourceMap::default();
    let root = sources.add("star.emtm", source);
    let options = CompileOptions {
        model: None,
        overrides: Vec::new(),
        simplify,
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
    let system = system.expect("the model compiles");
    assert_eq!(system.n_coords(), source.matches("joint").count());
    (system, timings)
}

/// The derivation stage's time, the best of three compilations.
fn derive_seconds(source: &str) -> f64 {
    (0..3)
        .map(|_| compile(source, false).1.derive)
        .fold(f64::INFINITY, f64::min)
}

/// Build times without and with the Jacobian (best of three each) and the tape sizes.
fn print_jacobian_costs(sizes: &[usize]) {
    println!("\nplanar chain with its exact Jacobian: build time (best of 3), tape instructions");
    for &n in sizes {
        let (system, _) = compile(&chain(n), true);
        let best = |options: BuildOptions| {
            (0..3)
                .map(|_| {
                    let start = Instant::now();
                    let model = CompiledModel::build_with(&system, Backend::Jit, options)
                        .expect("code generation");
                    (start.elapsed().as_secs_f64(), model)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .expect("three builds")
        };
        let (plain_seconds, _) = best(BuildOptions::default());
        let (full_seconds, model) = best(BuildOptions { jacobian: true });
        let jacobian_ops = model.jacobian_ops.unwrap_or(0);
        println!(
            "  n = {n:>2}: build {:>8.2} ms, with Jacobian {:>8.2} ms; tapes: dynamics {}, \
             Jacobian {jacobian_ops} (x{:.1})",
            plain_seconds * 1e3,
            full_seconds * 1e3,
            model.dynamics_ops,
            jacobian_ops as f64 / model.dynamics_ops as f64
        );
    }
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
    print_jacobian_costs(&[3, 6, 12]);
    print_simplify_costs(&[2_500, 5_000, 10_000]);
}

/// A DAG of about `n` nodes over four variables, each node a sum, product, sine or square of
/// a recent node and an earlier one, with like terms on purpose: what simplification meets in
/// a derivation, without one.
fn random_dag(n: usize) -> (Arena, Vec<ExprId>) {
    let mut arena = Arena::new();
    let mut pool: Vec<ExprId> = [Var::Coord(0), Var::Coord(1), Var::Rate(0), Var::Param(0)]
        .into_iter()
        .map(|var| arena.var(var))
        .collect();
    for i in 0..n as u32 {
        let h = i.wrapping_mul(2_654_435_761);
        let recent = pool[pool.len() - 1 - (h as usize >> 3) % pool.len().min(8)];
        let earlier = pool[(h as usize >> 11) % pool.len()];
        let node = match (h >> 27) % 5 {
            0 => arena.add(recent, earlier),
            1 => arena.mul(recent, earlier),
            2 => arena.func1(Func1::Sin, recent),
            3 => arena.powi(recent, 2),
            _ => {
                let twice = arena.add(earlier, earlier);
                arena.sub(recent, twice)
            }
        };
        pool.push(node);
    }
    let roots = pool.iter().rev().take(64).copied().collect();
    (arena, roots)
}

/// Simplification of a DAG of each size: best of 5 runs on fresh copies, and its ratio to the
/// previous size (linear growth is x2.0 per doubling).
fn print_simplify_costs(sizes: &[usize]) {
    println!("simplification of a DAG (best of 5), ms, and its ratio to the previous size");
    let mut previous: Option<f64> = None;
    for &n in sizes {
        let (arena, roots) = random_dag(n);
        let before = arena.count(&roots);
        let mut best = f64::INFINITY;
        let mut after = 0;
        for _ in 0..5 {
            let mut copy = arena.clone();
            let start = Instant::now();
            let simplified = simplify(&mut copy, &roots);
            best = best.min(start.elapsed().as_secs_f64());
            after = copy.count(&simplified);
        }
        let ratio = previous.map_or(String::new(), |p| format!("  x{:.1}", best / p));
        println!(
            "  {before:>6} -> {after:>6} nodes: {:>9.3} ms{ratio}",
            best * 1e3
        );
        previous = Some(best);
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
