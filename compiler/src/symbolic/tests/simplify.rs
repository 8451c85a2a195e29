//! Simplification: value preservation, idempotence and size on random DAGs; the rewrites the
//! derivation relies on by hand; size and time on a 3-link arm's kinetic energy.

use std::cell::Cell;
use std::time::Instant;

use proptest::prelude::*;

use super::super::diff::{DiffCache, diff};
use super::super::eval::eval;
use super::super::expr::{Arena, ExprId, Func1, Node, Var};
use super::super::print::to_text_with_shared;
use super::super::simplify::simplify;
use super::{
    Point, largest_intermediate, names, near_discontinuity, points, random_dag, runner,
    steps_strategy,
};

/// Relative perturbation of every leaf used to detect ill-conditioned points.
const PERTURBATION: f64 = 1e-10;

/// Whether the roots respond to a relative leaf perturbation of [`PERTURBATION`] by at most
/// 1e-7 of `scale`: at such points a rearrangement's rounding (≈1e-16 relative per operation)
/// cannot move the value by the 1e-9 the tests allow. Points near branch switches of
/// comparisons, selects and tables fail this and are skipped.
fn well_conditioned(
    arena: &Arena,
    roots: &[ExprId],
    point: &Point,
    base: &[f64],
    scale: f64,
) -> bool {
    for sign in [1.0, -1.0] {
        let mut perturbed = point.clone();
        for value in perturbed
            .coords
            .iter_mut()
            .chain(perturbed.rates.iter_mut())
            .chain(perturbed.params.iter_mut())
            .chain(std::iter::once(&mut perturbed.time))
        {
            *value *= 1.0 + sign * PERTURBATION;
        }
        let moved = eval(arena, roots, &perturbed.env());
        let stable = moved
            .iter()
            .zip(base)
            .all(|(m, b)| m.is_finite() && (m - b).abs() <= 1e-7 * scale);
        if !stable {
            return false;
        }
    }
    true
}

fn listing(arena: &Arena, roots: &[ExprId]) -> String {
    let named: Vec<(String, ExprId)> = roots
        .iter()
        .enumerate()
        .map(|(i, &root)| (format!("root{i}"), root))
        .collect();
    to_text_with_shared(arena, &named, &names)
}

#[test]
fn simplify_preserves_values_on_random_dags() {
    let checked_points = Cell::new(0usize);
    let total_points = Cell::new(0usize);
    let result = runner().run(&steps_strategy(40), |(steps, seed)| {
        let mut dag = random_dag(&steps, 3);
        let roots = dag.roots.clone();
        let simplified = simplify(&mut dag.arena, &roots);
        for point in points(seed, 6) {
            total_points.set(total_points.get() + 1);
            let before = eval(&dag.arena, &roots, &point.env());
            let after = eval(&dag.arena, &simplified, &point.env());
            if before.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
                continue;
            }
            let scale = 1f64
                .max(largest_intermediate(&dag.arena, &roots, &point, true))
                .max(largest_intermediate(&dag.arena, &simplified, &point, false));
            if scale > 1e8
                || near_discontinuity(&dag.arena, &roots, &point, 1e-8 * scale)
                || !well_conditioned(&dag.arena, &roots, &point, &before, scale)
            {
                continue;
            }
            checked_points.set(checked_points.get() + 1);
            for (b, a) in before.iter().zip(&after) {
                prop_assert!(
                    (b - a).abs() <= 1e-9 * scale,
                    "value changed: {b} -> {a} (scale {scale}) at {point:?}\n{}\n=>\n{}",
                    listing(&dag.arena, &roots),
                    listing(&dag.arena, &simplified)
                );
            }
        }
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
    // Guards against a generator or filter that silently skips everything.
    let (checked_points, total_points) = (checked_points.get(), total_points.get());
    assert!(
        checked_points * 3 > total_points,
        "only {checked_points} of {total_points} points were checked"
    );
}

#[test]
fn simplify_is_idempotent_and_never_grows() {
    let count_before = Cell::new(0usize);
    let count_after = Cell::new(0usize);
    let result = runner().run(&steps_strategy(60), |(steps, _seed)| {
        let mut dag = random_dag(&steps, 3);
        let roots = dag.roots.clone();
        let once = simplify(&mut dag.arena, &roots);
        let twice = simplify(&mut dag.arena, &once);
        prop_assert_eq!(&once, &twice, "simplify is not idempotent");
        let (n_before, n_after) = (dag.arena.count(&roots), dag.arena.count(&once));
        prop_assert!(
            n_after <= n_before,
            "grew from {} to {} nodes",
            n_before,
            n_after
        );
        count_before.set(count_before.get() + n_before);
        count_after.set(count_after.get() + n_after);
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{failure}");
    }
    let (count_before, count_after) = (count_before.get(), count_after.get());
    eprintln!("random DAGs: {count_before} reachable nodes before simplify, {count_after} after");
    assert!(
        count_after < count_before,
        "simplify never found anything to do"
    );
}

fn x_and_y(arena: &mut Arena) -> (ExprId, ExprId) {
    (arena.var(Var::Coord(0)), arena.var(Var::Coord(1)))
}

#[test]
fn sin_squared_plus_cos_squared_is_the_constant_one() {
    let mut arena = Arena::new();
    let (x, y) = x_and_y(&mut arena);
    let u = arena.mul(x, y);
    let sin = arena.func1(Func1::Sin, u);
    let cos = arena.func1(Func1::Cos, u);
    let sin2 = arena.powi(sin, 2);
    let cos2 = arena.powi(cos, 2);
    let sum = arena.add(sin2, cos2);
    let one = arena.one();
    assert_eq!(simplify(&mut arena, &[sum]), vec![one]);

    // Scaled by a parameter and mixed into a longer sum: 3 m sin² + y + 3 m cos² = 3 m + y.
    let m = arena.var(Var::Param(0));
    let three = arena.constant(3.0);
    let k = arena.mul(three, m);
    let scaled_sin = arena.mul(k, sin2);
    let scaled_cos = arena.mul(cos2, k);
    let partial = arena.add(scaled_sin, y);
    let mixed = arena.add(partial, scaled_cos);
    let expected = arena.add(k, y);
    assert_eq!(simplify(&mut arena, &[mixed]), vec![expected]);
}

#[test]
fn like_terms_and_like_factors_collect() {
    let mut arena = Arena::new();
    let (x, y) = x_and_y(&mut arena);
    let (two, three, five) = (
        arena.constant(2.0),
        arena.constant(3.0),
        arena.constant(5.0),
    );
    // 3x + 2x = 5x, with a term in between: 3x + y + 2x = 5x + y.
    let three_x = arena.mul(three, x);
    let two_x = arena.mul(two, x);
    let partial = arena.add(three_x, y);
    let sum = arena.add(partial, two_x);
    let five_x = arena.mul(five, x);
    let expected = arena.add(five_x, y);
    assert_eq!(simplify(&mut arena, &[sum]), vec![expected]);

    // x² · y / x = x y.
    let square = arena.powi(x, 2);
    let product = arena.mul(square, y);
    let quotient = arena.div(product, x);
    let xy = arena.mul(x, y);
    assert_eq!(simplify(&mut arena, &[quotient]), vec![xy]);
}

#[test]
fn x_times_its_inverse_is_one_even_where_x_is_zero() {
    // Documented real-arithmetic behaviour: x · x⁻¹ → 1 although it evaluates to NaN at x = 0.
    let mut arena = Arena::new();
    let (x, y) = x_and_y(&mut arena);
    let inverse = arena.powi(x, -1);
    // Interned directly: the constructor would already fold x · x⁻¹.
    let product = arena.intern(Node::Mul(x, inverse));
    let with_y = arena.mul(product, y);
    let simplified = simplify(&mut arena, &[product, with_y]);
    assert_eq!(simplified, vec![arena.one(), y]);
    let at_zero = Point {
        time: 0.0,
        coords: vec![0.0, 2.0],
        rates: vec![],
        states: Vec::new(),
        params: vec![],
    };
    assert!(eval(&arena, &[product], &at_zero.env())[0].is_nan());
    assert_eq!(eval(&arena, &simplified, &at_zero.env()), vec![1.0, 2.0]);
}

#[test]
fn common_factors_are_pulled_out() {
    let mut arena = Arena::new();
    let (x, y) = x_and_y(&mut arena);
    let a = arena.var(Var::Param(0));
    let b = arena.var(Var::Param(1));
    // a x + a y + b x + b y = (x + y)(a + b) in some canonical order: 3 operations instead of 7.
    let terms = [
        arena.mul(a, x),
        arena.mul(a, y),
        arena.mul(b, x),
        arena.mul(b, y),
    ];
    let sum = arena.sum(terms);
    let simplified = simplify(&mut arena, &[sum])[0];
    let sum_xy = arena.add(x, y);
    let sum_ab = arena.add(a, b);
    let expected = arena.mul(sum_xy, sum_ab);
    assert_eq!(simplified, expected);
}

#[test]
fn overflowing_coefficients_are_left_alone() {
    // Folding 1e300 · 1e300 would create an infinity the original expression does not have
    // in this order of evaluation; simplification must not panic and must keep the value.
    let mut arena = Arena::new();
    let (x, y) = x_and_y(&mut arena);
    let big = arena.constant(1e300);
    let big_x = arena.mul(big, x);
    let big_y = arena.mul(big, y);
    let quotient = arena.div(big_x, big_y);
    let product = arena.mul(big_x, big);
    let roots = [quotient, product];
    let simplified = simplify(&mut arena, &roots);
    let point = Point {
        time: 0.0,
        coords: vec![1e-300, 2.0],
        rates: vec![],
        states: Vec::new(),
        params: vec![],
    };
    let before = eval(&arena, &roots, &point.env());
    let after = eval(&arena, &simplified, &point.env());
    assert!((before[0] - after[0]).abs() <= 1e-15 * before[0].abs());
    assert!((before[1] - after[1]).abs() <= 1e-15 * before[1].abs());
}

/// A planar 3-link arm: point masses m_k at the link ends, absolute angles θ_k = q0 + … + q_{k-1}.
/// Returns (T with squared velocity sums, T with the squares expanded by hand, the 9 entries of
/// the mass matrix ∂²T/∂q̇_i∂q̇_j).
fn three_link_kinetic_energy(arena: &mut Arena) -> (ExprId, ExprId, Vec<ExprId>) {
    let n_links = 3;
    let q: Vec<ExprId> = (0..n_links).map(|i| arena.var(Var::Coord(i))).collect();
    let qd: Vec<ExprId> = (0..n_links).map(|i| arena.var(Var::Rate(i))).collect();
    let mass: Vec<ExprId> = (0..n_links).map(|i| arena.var(Var::Param(i))).collect();
    let length: Vec<ExprId> = (0..n_links)
        .map(|i| arena.var(Var::Param(10 + i)))
        .collect();
    let mut theta = Vec::new();
    let mut theta_rate = Vec::new();
    let (mut angle, mut rate) = (arena.zero(), arena.zero());
    for k in 0..n_links as usize {
        angle = arena.add(angle, q[k]);
        rate = arena.add(rate, qd[k]);
        theta.push(angle);
        theta_rate.push(rate);
    }
    let half = arena.constant(0.5);
    let mut squared_terms = Vec::new();
    let mut expanded_terms = Vec::new();
    let (mut vx, mut vy) = (arena.zero(), arena.zero());
    for k in 0..n_links as usize {
        // Velocity of mass k: Σ_{j ≤ k} l_j θ̇_j (-sin θ_j, cos θ_j).
        let sin = arena.func1(Func1::Sin, theta[k]);
        let cos = arena.func1(Func1::Cos, theta[k]);
        let speed = arena.mul(length[k], theta_rate[k]);
        let dx = arena.mul(speed, sin);
        let dy = arena.mul(speed, cos);
        vx = arena.sub(vx, dx);
        vy = arena.add(vy, dy);
        let vx2 = arena.powi(vx, 2);
        let vy2 = arena.powi(vy, 2);
        let v2 = arena.add(vx2, vy2);
        let weighted = arena.mul(mass[k], v2);
        squared_terms.push(arena.mul(half, weighted));
        // The same square expanded: Σ_i Σ_j l_i l_j θ̇_i θ̇_j (sin θi sin θj + cos θi cos θj).
        for i in 0..=k {
            for j in 0..=k {
                let (si, ci) = (
                    arena.func1(Func1::Sin, theta[i]),
                    arena.func1(Func1::Cos, theta[i]),
                );
                let (sj, cj) = (
                    arena.func1(Func1::Sin, theta[j]),
                    arena.func1(Func1::Cos, theta[j]),
                );
                let ss = arena.mul(si, sj);
                let cc = arena.mul(ci, cj);
                let lengths = arena.mul(length[i], length[j]);
                let rates = arena.mul(theta_rate[i], theta_rate[j]);
                let scale = arena.mul(lengths, rates);
                let scale = arena.mul(scale, mass[k]);
                let scale = arena.mul(half, scale);
                let a = arena.mul(scale, ss);
                let b = arena.mul(scale, cc);
                expanded_terms.push(a);
                expanded_terms.push(b);
            }
        }
    }
    let squared = arena.sum(squared_terms);
    let expanded = arena.sum(expanded_terms);
    let mut cache = DiffCache::new();
    let mut mass_matrix = Vec::new();
    for i in 0..n_links {
        let first = diff(arena, expanded, Var::Rate(i), &mut cache);
        for j in 0..n_links {
            mass_matrix.push(diff(arena, first, Var::Rate(j), &mut cache));
        }
    }
    (squared, expanded, mass_matrix)
}

/// The Lagrange residuals d/dt ∂L/∂q̇_i - ∂L/∂q_i of the arm with L = T - V, V = Σ m_k g y_k and
/// the accelerations as states x_i, by the chain rule d/dt f = Σ_j ∂f/∂q_j q̇_j + ∂f/∂q̇_j x_j.
fn three_link_lagrange_residuals(arena: &mut Arena, kinetic: ExprId) -> Vec<ExprId> {
    let n_links = 3u32;
    let gravity = arena.var(Var::Param(20));
    let mut potential = arena.zero();
    let mut height = arena.zero();
    let mut angle = arena.zero();
    for k in 0..n_links {
        let q = arena.var(Var::Coord(k));
        angle = arena.add(angle, q);
        let sin = arena.func1(Func1::Sin, angle);
        let length = arena.var(Var::Param(10 + k));
        let rise = arena.mul(length, sin);
        height = arena.add(height, rise);
        let mass = arena.var(Var::Param(k));
        let weight = arena.mul(mass, gravity);
        let energy = arena.mul(weight, height);
        potential = arena.add(potential, energy);
    }
    let lagrangian = arena.sub(kinetic, potential);
    let mut cache = DiffCache::new();
    let mut residuals = Vec::new();
    for i in 0..n_links {
        let momentum = diff(arena, lagrangian, Var::Rate(i), &mut cache);
        let mut rate_of_change = arena.zero();
        for j in 0..n_links {
            let by_coord = diff(arena, momentum, Var::Coord(j), &mut cache);
            let rate = arena.var(Var::Rate(j));
            let term = arena.mul(by_coord, rate);
            rate_of_change = arena.add(rate_of_change, term);
            let by_rate = diff(arena, momentum, Var::Rate(j), &mut cache);
            let acceleration = arena.var(Var::State(j));
            let term = arena.mul(by_rate, acceleration);
            rate_of_change = arena.add(rate_of_change, term);
        }
        let force = diff(arena, lagrangian, Var::Coord(i), &mut cache);
        residuals.push(arena.sub(rate_of_change, force));
    }
    residuals
}

#[test]
fn three_link_kinetic_energy_shrinks_and_keeps_its_value() {
    let mut arena = Arena::new();
    let (squared, expanded, mass_matrix) = three_link_kinetic_energy(&mut arena);
    let residuals_squared = three_link_lagrange_residuals(&mut arena, squared);
    let residuals_expanded = three_link_lagrange_residuals(&mut arena, expanded);
    let point = Point {
        time: 0.0,
        coords: vec![0.3, -0.7, 1.1],
        rates: vec![0.9, -0.4, 0.25],
        states: vec![0.2, -0.1, 0.4],
        params: (0..21).map(|i| 1.0 + 0.1 * f64::from(i)).collect(),
    };
    let mut report = Vec::new();
    for (label, roots) in [
        ("T (squared sums)", vec![squared]),
        ("T (expanded)", vec![expanded]),
        ("mass matrix", mass_matrix.clone()),
        (
            "Lagrange residuals from squared T",
            residuals_squared.clone(),
        ),
        (
            "Lagrange residuals from expanded T",
            residuals_expanded.clone(),
        ),
    ] {
        let before = arena.count(&roots);
        let start = Instant::now();
        let simplified = simplify(&mut arena, &roots);
        let elapsed = start.elapsed();
        let after = arena.count(&simplified);
        let (v0, v1) = (
            eval(&arena, &roots, &point.env()),
            eval(&arena, &simplified, &point.env()),
        );
        for (a, b) in v0.iter().zip(&v1) {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                "{label}: {a} vs {b}"
            );
        }
        assert!(after <= before, "{label}: grew from {before} to {after}");
        report.push(format!("{label}: {before} -> {after} nodes in {elapsed:?}"));
    }
    eprintln!("3-link arm: {}", report.join("; "));
    // The expanded energy has the sin² + cos² pairs on its diagonal terms.
    let before = arena.count(&[expanded]);
    let simplified = simplify(&mut arena, &[expanded]);
    let after = arena.count(&simplified);
    assert!(
        after * 2 <= before,
        "expanded T only went from {before} to {after} nodes"
    );
    // Both forms of T agree (an independent check of the expansion itself).
    let values = eval(&arena, &[squared, expanded], &point.env());
    assert!((values[0] - values[1]).abs() <= 1e-12 * values[0].abs());
}

#[test]
fn simplify_of_five_thousand_nodes_does_not_grow() {
    // A long random DAG of ~5k reachable nodes. How fast it simplifies is measured by
    // `cargo bench -p emtm-compiler --bench derive_scaling`, not here.
    let steps: Vec<super::Step> = (0..9000u32)
        .map(|i| {
            let h = i.wrapping_mul(2_654_435_761);
            (
                (h >> 3) as u8,
                (h >> 7) as u16,
                (h >> 13) as u16,
                (h >> 19) as u16,
                (h >> 25) as i8,
            )
        })
        .collect();
    let dag = random_dag(&steps, 64);
    let roots = dag.roots.clone();
    let before = dag.arena.count(&roots);
    let mut arena = dag.arena.clone();
    let simplified = simplify(&mut arena, &roots);
    let after = arena.count(&simplified);
    assert!(before >= 3000, "the generator only made {before} nodes");
    assert!(after <= before, "grew from {before} to {after}");
}
