//! Numeric evaluation of expressions straight from the arena.
//!
//! This is the reference semantics the property tests compare simplification and
//! differentiation against, and what the compiler uses for one-off values (initial conditions,
//! constant folding of user parameters). It calls exactly the functions documented in `expr`
//! ([`eval_func1`], [`eval_func2`], [`eval_powi`], [`eval_cmp`], [`TableData::eval`](super::expr::TableData::eval) and
//! [`TableData::slope`](super::expr::TableData::slope)), so it agrees bit for bit with the tape interpreter and the JIT on the
//! same DAG. It is not a hot path: every call allocates its scratch.

use super::expr::{Arena, ExprId, Node, Var, eval_cmp, eval_func1, eval_func2, eval_powi};

/// Values of the leaves.
///
/// A leaf whose index lies outside its slice, or a table id the arena does not hold, evaluates
/// to NaN: a caller's mistake shows up as a non-finite result instead of a panic.
#[derive(Clone, Copy, Debug)]
pub struct Env<'a> {
    pub time: f64,
    pub coords: &'a [f64],
    pub rates: &'a [f64],
    pub states: &'a [f64],
    pub params: &'a [f64],
}

impl Env<'_> {
    /// The value of one leaf (NaN when the index is out of range).
    pub fn var(&self, var: Var) -> f64 {
        let read = |values: &[f64], idx: u32| values.get(idx as usize).copied().unwrap_or(f64::NAN);
        match var {
            Var::Time => self.time,
            Var::Coord(idx) => read(self.coords, idx),
            Var::Rate(idx) => read(self.rates, idx),
            Var::State(idx) => read(self.states, idx),
            Var::Param(idx) => read(self.params, idx),
        }
    }
}

/// Evaluate several roots at once, sharing subexpressions (allocates a scratch per call; fine,
/// it is not a hot path). The scratch is indexed by node id when the expression covers much of
/// the arena, else it holds the reachable nodes only, so that evaluating a small expression in
/// a large arena (a table point while lowering) costs the expression's size, not the arena's.
pub fn eval(arena: &Arena, roots: &[ExprId], env: &Env) -> Vec<f64> {
    let order = arena.reachable(roots);
    // `order` is sorted by id and ids are topological, so every child is evaluated before its
    // parent reads it.
    if order.len() >= arena.len() / 8 {
        let mut values = vec![f64::NAN; arena.len()];
        for &id in &order {
            values[id.index()] = eval_node(arena, arena.node(id), &|c| values[c.index()], env);
        }
        return roots.iter().map(|&root| values[root.index()]).collect();
    }
    // A node's value sits at its position in `order`.
    let position = |id: ExprId| order.binary_search(&id).unwrap_or(usize::MAX);
    let mut values: Vec<f64> = Vec::with_capacity(order.len());
    for &id in &order {
        let read = |child: ExprId| values.get(position(child)).copied().unwrap_or(f64::NAN);
        let value = eval_node(arena, arena.node(id), &read, env);
        values.push(value);
    }
    roots
        .iter()
        .map(|&root| values.get(position(root)).copied().unwrap_or(f64::NAN))
        .collect()
}

pub fn eval_one(arena: &Arena, root: ExprId, env: &Env) -> f64 {
    eval(arena, &[root], env)[0]
}

/// One node's value from its children's values.
fn eval_node(arena: &Arena, node: Node, v: &dyn Fn(ExprId) -> f64, env: &Env) -> f64 {
    match node {
        Node::Const(bits) => f64::from_bits(bits),
        Node::Var(var) => env.var(var),
        Node::Add(a, b) => v(a) + v(b),
        Node::Mul(a, b) => v(a) * v(b),
        Node::Neg(a) => -v(a),
        Node::Div(a, b) => v(a) / v(b),
        Node::Powi(a, n) => eval_powi(v(a), n),
        Node::Func1(f, a) => eval_func1(f, v(a)),
        Node::Func2(f, a, b) => eval_func2(f, v(a), v(b)),
        Node::Cmp(op, a, b) => f64::from(u8::from(eval_cmp(op, v(a), v(b)))),
        Node::Select(cond, then, otherwise) => {
            if v(cond) != 0.0 {
                v(then)
            } else {
                v(otherwise)
            }
        }
        Node::Table(table, x) => arena
            .tables
            .get(table.0 as usize)
            .map_or(f64::NAN, |data| data.eval(v(x))),
        Node::TableSlope(table, x) => arena
            .tables
            .get(table.0 as usize)
            .map_or(f64::NAN, |data| data.slope(v(x))),
    }
}
