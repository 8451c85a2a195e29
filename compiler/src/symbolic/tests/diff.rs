//! Differentiation: hand-derived derivatives and central finite differences on random DAGs.

use std::cell::Cell;

use proptest::prelude::*;

use super::super::diff::{DiffCache, diff};
use super::super::eval::{eval, eval_one};
use super::super::expr::{Arena, Func1, Node, Var};
use super::super::print::to_text;
use super::{
    LEAVES, Point, cubic_table, largest_intermediate, names, points, random_dag, runner,
    steps_strategy,
};

/// Central difference of `f` in `var` with step `h`, and the two one-sided differences.
fn differences(f: &dyn Fn(&Point) -> f64, point: &Point, var: Var, h: f64) -> (f64, f64, f64) {
    let x = point.get(var);
    let (minus, centre, plus) = (
        f(&point.with(var, x - h)),
        f(point),
        f(&point.with(var, x + h)),
    );
    (
        (plus - minus) / (2.0 * h),
        (plus - centre) / h,
        (centre - minus) / h,
    )
}

#[test]
fn derivatives_match_central_differences_on_random_dags() {
    let checked = Cell::new(0usize);
    let total = Cell::new(0usize);
    let result = runner().run(&steps_strategy(30), |(steps, seed)| {
        let mut dag = random_dag(&steps, 1);
        let root = dag.roots[0];
        // The second derivative of a cubic table is neglected by design (see `diff`).
        let cubic_slope = dag.arena.reachable(&[root]).iter().any(|&id| {
            matches!(dag.arena.node(id), Node::TableSlope(table, _) if table == cubic_table())
        });
        if cubic_slope {
            return Ok(());
        }
        let mut cache = DiffCache::new();
        let derivatives: Vec<_> = LEAVES
            .iter()
            .map(|&var| (var, diff(&mut dag.arena, root, var, &mut cache)))
            .collect();
        let arena = &dag.arena;
        let f = |p: &Point| eval_one(arena, root, &p.env());
        for point in points(seed, 4) {
            for &(var, derivative) in &derivatives {
                total.set(total.get() + 1);
                let value = f(&point);
                let symbolic = eval_one(arena, derivative, &point.env());
                // Huge intermediates (cos of 1e60) make finite differences meaningless.
                let largest = largest_intermediate(arena, &[root], &point, false);
                if !value.is_finite() || !symbolic.is_finite() || largest > 1e6 {
                    continue;
                }
                let h = 1e-6 * point.get(var).abs().max(1.0);
                let (central, forward, backward) = differences(&f, &point, var, h);
                let (central_fine, _, _) = differences(&f, &point, var, h / 8.0);
                let scale = 1f64.max(central.abs()).max(symbolic.abs());
                // Smooth here: the one-sided differences agree, and refining the step does not
                // move the central difference (no kink of abs/min/max/sign/select/table, no
                // singularity within a few steps).
                let smooth = (forward - backward).abs() <= 1e-3 * scale
                    && (central - central_fine).abs() <= 1e-6 * scale;
                if !smooth {
                    continue;
                }
                checked.set(checked.get() + 1);
                // Rounding of the differences is about 1e-16 |f| / h.
                let tolerance = 1e-5 * scale + 1e-9 * value.abs();
                prop_assert!(
                    (symbolic - central).abs() <= tolerance,
                    "d/d{var:?}: symbolic {symbolic}, central difference {central} at {point:?}\n{}\n{}",
                    to_text(arena, root, &names),
                    to_text(arena, derivative, &names)
                );
            }
        }
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
    let (checked, total) = (checked.get(), total.get());
    assert!(
        checked * 3 > total,
        "only {checked} of {total} derivatives were checked"
    );
}

fn point(q: f64) -> Point {
    Point {
        time: 0.0,
        coords: vec![q],
        rates: vec![0.0],
        states: Vec::new(),
        params: vec![2.0, 9.81, 0.75],
    }
}

#[test]
fn derivative_of_sin_squared_is_two_sin_cos() {
    let mut arena = Arena::new();
    let x = arena.var(Var::Coord(0));
    let sin = arena.func1(Func1::Sin, x);
    let square = arena.powi(sin, 2);
    let derivative = diff(&mut arena, square, Var::Coord(0), &mut DiffCache::new());
    for q in [-2.5, -0.3, 0.0, 0.7, 1.9] {
        let value = eval_one(&arena, derivative, &point(q).env());
        let expected = 2.0 * q.sin() * q.cos();
        assert!(
            (value - expected).abs() <= 1e-15,
            "at {q}: {value} vs {expected}"
        );
    }
}

#[test]
fn pendulum_potential_gives_the_restoring_torque() {
    // V = m g l (1 - cos q), dV/dq = m g l sin q.
    let mut arena = Arena::new();
    let q = arena.var(Var::Coord(0));
    let (m, g, l) = (
        arena.var(Var::Param(0)),
        arena.var(Var::Param(1)),
        arena.var(Var::Param(2)),
    );
    let cos = arena.func1(Func1::Cos, q);
    let one = arena.one();
    let height = arena.sub(one, cos);
    let mg = arena.mul(m, g);
    let mgl = arena.mul(mg, l);
    let potential = arena.mul(mgl, height);
    let torque = diff(&mut arena, potential, Var::Coord(0), &mut DiffCache::new());
    for angle in [-1.0, 0.2, 3.0] {
        let value = eval_one(&arena, torque, &point(angle).env());
        let expected = 2.0 * 9.81 * 0.75 * f64::sin(angle);
        assert!(
            (value - expected).abs() <= 1e-14 * 15.0,
            "{value} vs {expected}"
        );
    }
    // Nothing depends on the rate: the derivative is the zero node, not a zero-valued tree.
    let by_rate = diff(&mut arena, potential, Var::Rate(0), &mut DiffCache::new());
    assert!(arena.is_const(by_rate, 0.0));
}

#[test]
fn one_cache_serves_several_variables_and_repeats() {
    let mut arena = Arena::new();
    let (x, y) = (arena.var(Var::Coord(0)), arena.var(Var::Coord(1)));
    let product = arena.mul(x, y);
    let e = arena.func1(Func1::Exp, product);
    let mut cache = DiffCache::new();
    let dx = diff(&mut arena, e, Var::Coord(0), &mut cache);
    let dy = diff(&mut arena, e, Var::Coord(1), &mut cache);
    let n_nodes = arena.len();
    assert_eq!(diff(&mut arena, e, Var::Coord(0), &mut cache), dx);
    assert_eq!(
        arena.len(),
        n_nodes,
        "a cached derivative must not build nodes"
    );
    let p = Point {
        time: 0.0,
        coords: vec![0.5, -1.5],
        rates: vec![],
        states: Vec::new(),
        params: vec![],
    };
    let values = eval(&arena, &[dx, dy], &p.env());
    let exp = (0.5f64 * -1.5).exp();
    assert!((values[0] - -1.5 * exp).abs() <= 1e-15);
    assert!((values[1] - 0.5 * exp).abs() <= 1e-15);
}

#[test]
fn deep_chains_do_not_overflow_the_stack() {
    // A sum built term by term is a chain as deep as it is long.
    let mut arena = Arena::new();
    let x = arena.var(Var::Coord(0));
    let mut acc = arena.zero();
    for k in 1..=100_000 {
        let c = arena.constant(f64::from(k));
        let term = arena.func1(Func1::Sin, x);
        let scaled = arena.mul(c, term);
        acc = arena.add(acc, scaled);
    }
    let derivative = diff(&mut arena, acc, Var::Coord(0), &mut DiffCache::new());
    let value = eval_one(&arena, derivative, &point(0.0).env());
    // Σ k cos 0 = n (n + 1) / 2, exact in binary64 at this size.
    assert_eq!(value, 100_000.0 * 100_001.0 / 2.0);
}

/// The directional derivative is the seed-weighted sum of the partial derivatives: checked
/// against `diff` on random DAGs, with constant seeds and with a variable as a seed (the way
/// the Lagrange derivation uses it, `D q = q̇`).
#[test]
fn directional_derivative_is_the_weighted_sum_of_partials() {
    use super::super::diff::{DirectionalCache, directional};
    let checked = Cell::new(0usize);
    let result = runner().run(&steps_strategy(30), |(steps, seed)| {
        let mut dag = random_dag(&steps, 1);
        let root = dag.roots[0];
        let weights = [1.5, -0.75, 0.0, 2.0, -1.25];
        let seed_of = |arena: &mut Arena, var: Var| {
            let k = LEAVES.iter().position(|&v| v == var)?;
            // The first leaf is seeded with the second leaf itself, the rest with constants.
            Some(if k == 0 {
                arena.var(LEAVES[1])
            } else {
                arena.constant(weights[k])
            })
        };
        let mut cache = DirectionalCache::default();
        let along = directional(&mut dag.arena, root, &seed_of, &mut cache);
        let mut partial_cache = DiffCache::new();
        let mut terms = Vec::new();
        for (k, &var) in LEAVES.iter().enumerate() {
            let d = diff(&mut dag.arena, root, var, &mut partial_cache);
            let w = if k == 0 {
                dag.arena.var(LEAVES[1])
            } else {
                dag.arena.constant(weights[k])
            };
            terms.push(dag.arena.mul(w, d));
        }
        let expected = dag.arena.sum(terms);
        for point in points(seed, 4) {
            let values = eval(&dag.arena, &[along, expected], &point.env());
            let (a, b) = (values[0], values[1]);
            if !(a.is_finite() && b.is_finite())
                || largest_intermediate(&dag.arena, &[root], &point, false) > 1e6
            {
                continue;
            }
            checked.set(checked.get() + 1);
            prop_assert!(
                (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0),
                "directional {a} vs Σ w ∂ {b} at {point:?}"
            );
        }
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
    assert!(checked.get() > 100, "only {} points checked", checked.get());
}
