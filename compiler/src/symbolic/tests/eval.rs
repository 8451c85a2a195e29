//! Evaluation: agreement with the documented functions, sharing, and out-of-range leaves.

use super::super::eval::{Env, eval, eval_one};
use super::super::expr::{Arena, CmpOp, Func2, TableData, TableId, TableMethod, Var};

#[test]
fn leaves_read_their_slices_and_missing_ones_are_nan() {
    let mut arena = Arena::new();
    let roots = [
        arena.var(Var::Time),
        arena.var(Var::Coord(1)),
        arena.var(Var::Rate(0)),
        arena.var(Var::State(0)),
        arena.var(Var::Param(2)),
        arena.var(Var::Param(3)),
    ];
    let env = Env {
        time: 1.5,
        coords: &[0.0, -2.0],
        rates: &[3.0],
        states: &[4.0],
        params: &[0.0, 0.0, 7.0],
    };
    let values = eval(&arena, &roots, &env);
    assert_eq!(values[..5], [1.5, -2.0, 3.0, 4.0, 7.0]);
    assert!(values[5].is_nan());
}

#[test]
fn select_tables_and_comparisons_follow_their_definitions() {
    let mut arena = Arena::new();
    let x = arena.var(Var::Coord(0));
    let table = arena.add_table(TableData::new(
        vec![0.0, 1.0, 3.0],
        vec![0.0, 2.0, 0.0],
        TableMethod::Linear,
    ));
    let value = arena.table(table, x);
    let slope = arena.table_slope(table, x);
    let half = arena.constant(0.5);
    let below = arena.cmp(CmpOp::Lt, x, half);
    let chosen = arena.select(below, value, slope);
    let missing = arena.table(TableId(9), x);
    let min = arena.func2(Func2::Min, x, half);
    let roots = [value, slope, chosen, min, missing];
    let at = |q: f64| {
        let coords = [q];
        let env = Env {
            time: 0.0,
            coords: &coords,
            rates: &[],
            states: &[],
            params: &[],
        };
        eval(&arena, &roots, &env)
    };
    // Hand values of the hat function 0 → 2 → 0 on [0, 1, 3].
    let v = at(0.25);
    assert_eq!(v[..4], [0.5, 2.0, 0.5, 0.25]);
    assert!(v[4].is_nan());
    let v = at(2.0);
    assert_eq!(v[..4], [1.0, -1.0, -1.0, 0.5]);
    // Held at the end points, with zero slope outside.
    let v = at(5.0);
    assert_eq!(v[..2], [0.0, 0.0]);
}

#[test]
fn shared_subexpressions_evaluate_once_and_agree_with_eval_one() {
    let mut arena = Arena::new();
    let x = arena.var(Var::Coord(0));
    let three = arena.constant(3.0);
    let cube = arena.powi(x, 3);
    let shifted = arena.add(cube, three);
    let quotient = arena.div(shifted, cube);
    let env = Env {
        time: 0.0,
        coords: &[1.7],
        rates: &[],
        states: &[],
        params: &[],
    };
    let together = eval(&arena, &[quotient, cube], &env);
    assert_eq!(together[0], eval_one(&arena, quotient, &env));
    let c = 1.7f64 * 1.7 * 1.7;
    assert_eq!(together[1], c);
    assert_eq!(together[0], (c + 3.0) / c);
}

#[test]
fn zero_over_zero_is_not_folded_to_one() {
    let mut arena = Arena::new();
    let zero = arena.zero();
    let q = arena.var(Var::Coord(0));
    let ratio = arena.div(zero, zero);
    assert!(!arena.is_const(ratio, 1.0), "0 / 0 must not become 1");
    let env = Env {
        time: 0.0,
        coords: &[0.5],
        rates: &[],
        states: &[],
        params: &[],
    };
    assert!(eval_one(&arena, ratio, &env).is_nan());
    // x / x is still 1 for anything that is not the constant zero.
    let same = arena.div(q, q);
    assert!(arena.is_const(same, 1.0));
}
