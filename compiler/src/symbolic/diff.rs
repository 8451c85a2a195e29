//! Exact symbolic differentiation.
//!
//! The Lagrange derivation differentiates the same energy expressions with respect to every
//! coordinate and rate, so results are memoized per `(node, variable)` in a [`DiffCache`] and
//! built with the arena's folding constructors: derivatives of shared subexpressions are shared,
//! and terms that vanish (`0 * x`) never become nodes. The walk uses an explicit stack because
//! derived sums are long chains that would overflow the call stack under recursion.
//!
//! Rules where the real derivative is not defined everywhere:
//! - `abs(x)' = sign(x) x'`, `sign(x)' = 0`, comparisons have derivative 0 and
//!   `select(c, a, b)' = select(c, a', b')`: the derivative of the branch that is taken.
//! - `min(a, b)' = select(a <= b, a', b')` and `max(a, b)' = select(a >= b, a', b')`.
//! - `table(t, x)' = table_slope(t, x) x'` and `table_slope(t, x)' = 0`. The second derivative
//!   of a table is neglected: a linear table's slope is piecewise constant, so that is exact
//!   between break points; for a cubic table it is an approximation, acceptable because second
//!   derivatives of tables only enter Jacobians, which steer Newton iterations but do not change
//!   the solution they converge to.

use rustc_hash::FxHashMap;

use super::expr::{Arena, CmpOp, ExprId, Func1, Func2, Node, Var};

/// Memo for repeated differentiation with respect to the same variable.
///
/// Keyed by `(expression, variable)`, so one cache can serve several variables. A cache belongs
/// to one arena: ids from another arena would look up unrelated entries.
#[derive(Clone, Debug, Default)]
pub struct DiffCache {
    derivatives: FxHashMap<(ExprId, Var), ExprId>,
}

impl DiffCache {
    pub fn new() -> DiffCache {
        DiffCache::default()
    }

    /// Number of memoized derivatives.
    pub fn len(&self) -> usize {
        self.derivatives.len()
    }

    pub fn is_empty(&self) -> bool {
        self.derivatives.is_empty()
    }
}

/// d(expr)/d(var), exact, built with the arena constructors (so results are shared/folded).
pub fn diff(arena: &mut Arena, expr: ExprId, var: Var, cache: &mut DiffCache) -> ExprId {
    // Post-order walk: a node is differentiated once all its children have derivatives.
    let mut stack: Vec<(ExprId, bool)> = vec![(expr, false)];
    while let Some((id, children_done)) = stack.pop() {
        if cache.derivatives.contains_key(&(id, var)) {
            continue;
        }
        if children_done {
            let derivatives = &cache.derivatives;
            let d = |child: ExprId| -> ExprId {
                *derivatives
                    .get(&(child, var))
                    .expect("invariant: children are differentiated before their parent")
            };
            let leaf = |arena: &mut Arena, leaf: Var| {
                if leaf == var {
                    arena.one()
                } else {
                    arena.zero()
                }
            };
            let derivative = diff_node(arena, id, &leaf, &d);
            cache.derivatives.insert((id, var), derivative);
            continue;
        }
        stack.push((id, true));
        for child in arena.children(id).iter() {
            if !cache.derivatives.contains_key(&(child, var)) {
                stack.push((child, false));
            }
        }
    }
    *cache
        .derivatives
        .get(&(expr, var))
        .expect("invariant: the walk ends with the root differentiated")
}

/// Memo for [`directional`]: one derivative per node.
#[derive(Clone, Debug, Default)]
pub struct DirectionalCache {
    derivatives: FxHashMap<ExprId, ExprId>,
}

/// The directional derivative `Σ_v seed(v) ∂e/∂v`, for all leaves `v` with a seed (others
/// count as constants). With `seed(q_k) = q̇_k` this is the time derivative along the motion at
/// zero acceleration, which the Lagrange derivation needs for `d/dt ∂T/∂q̇`: one pass over the
/// expression instead of one partial derivative per coordinate.
pub fn directional(
    arena: &mut Arena,
    expr: ExprId,
    seed: &dyn Fn(&mut Arena, Var) -> Option<ExprId>,
    cache: &mut DirectionalCache,
) -> ExprId {
    let mut stack: Vec<(ExprId, bool)> = vec![(expr, false)];
    while let Some((id, children_done)) = stack.pop() {
        if cache.derivatives.contains_key(&id) {
            continue;
        }
        if children_done {
            let derivatives = &cache.derivatives;
            let d = |child: ExprId| -> ExprId {
                *derivatives
                    .get(&child)
                    .expect("invariant: children are differentiated before their parent")
            };
            let leaf =
                |arena: &mut Arena, leaf: Var| seed(arena, leaf).unwrap_or_else(|| arena.zero());
            let derivative = diff_node(arena, id, &leaf, &d);
            cache.derivatives.insert(id, derivative);
            continue;
        }
        stack.push((id, true));
        for child in arena.children(id).iter() {
            if !cache.derivatives.contains_key(&child) {
                stack.push((child, false));
            }
        }
    }
    *cache
        .derivatives
        .get(&expr)
        .expect("invariant: the walk ends with the root differentiated")
}

/// The derivative of one node from its children's derivatives `d` and the derivatives of the
/// leaves.
fn diff_node(
    arena: &mut Arena,
    id: ExprId,
    leaf: &dyn Fn(&mut Arena, Var) -> ExprId,
    d: &dyn Fn(ExprId) -> ExprId,
) -> ExprId {
    match arena.node(id) {
        Node::Const(_) => arena.zero(),
        Node::Var(var) => leaf(arena, var),
        Node::Add(a, b) => arena.add(d(a), d(b)),
        Node::Neg(a) => arena.neg(d(a)),
        Node::Mul(a, b) => {
            let left = arena.mul(d(a), b);
            let right = arena.mul(a, d(b));
            arena.add(left, right)
        }
        Node::Div(a, b) => {
            // (a/b)' = (a' - (a/b) b') / b reuses the quotient node itself.
            let (da, db) = (d(a), d(b));
            if arena.is_const(db, 0.0) {
                return arena.div(da, b);
            }
            let quotient_term = arena.mul(id, db);
            let numerator = arena.sub(da, quotient_term);
            arena.div(numerator, b)
        }
        Node::Powi(a, n) => {
            let da = d(a);
            if arena.is_const(da, 0.0) {
                return da;
            }
            let lowered = arena.powi(a, n - 1);
            let factor = arena.constant(f64::from(n));
            let scaled = arena.mul(factor, lowered);
            arena.mul(scaled, da)
        }
        Node::Func1(f, a) => {
            let da = d(a);
            if arena.is_const(da, 0.0) {
                return da;
            }
            let outer = diff_func1(arena, f, a, id);
            arena.mul(outer, da)
        }
        Node::Func2(f, a, b) => diff_func2(arena, f, a, b, id, d(a), d(b)),
        Node::Cmp(..) | Node::TableSlope(..) => arena.zero(),
        Node::Select(cond, then, otherwise) => {
            let (dt, de) = (d(then), d(otherwise));
            arena.select(cond, dt, de)
        }
        Node::Table(table, x) => {
            let dx = d(x);
            if arena.is_const(dx, 0.0) {
                return dx;
            }
            let slope = arena.table_slope(table, x);
            arena.mul(slope, dx)
        }
    }
}

/// f'(a) for `node = f(a)`; `node` is reused where the derivative contains f(a) itself.
fn diff_func1(arena: &mut Arena, f: Func1, a: ExprId, node: ExprId) -> ExprId {
    match f {
        Func1::Sin => arena.func1(Func1::Cos, a),
        Func1::Cos => {
            let sin = arena.func1(Func1::Sin, a);
            arena.neg(sin)
        }
        Func1::Tan => {
            // 1 + tan²(a)
            let square = arena.powi(node, 2);
            let one = arena.one();
            arena.add(one, square)
        }
        Func1::Asin | Func1::Acos => {
            // ±1 / sqrt(1 - a²)
            let one = arena.one();
            let square = arena.powi(a, 2);
            let radicand = arena.sub(one, square);
            let root = arena.func1(Func1::Sqrt, radicand);
            let sign = if f == Func1::Asin { 1.0 } else { -1.0 };
            let numerator = arena.constant(sign);
            arena.div(numerator, root)
        }
        Func1::Atan => {
            let one = arena.one();
            let square = arena.powi(a, 2);
            let denominator = arena.add(one, square);
            arena.div(one, denominator)
        }
        Func1::Sinh => arena.func1(Func1::Cosh, a),
        Func1::Cosh => arena.func1(Func1::Sinh, a),
        Func1::Tanh => {
            let one = arena.one();
            let square = arena.powi(node, 2);
            arena.sub(one, square)
        }
        Func1::Exp => node,
        Func1::Log => {
            let one = arena.one();
            arena.div(one, a)
        }
        Func1::Sqrt => {
            let two = arena.constant(2.0);
            let denominator = arena.mul(two, node);
            let one = arena.one();
            arena.div(one, denominator)
        }
        Func1::Cbrt => {
            // 1 / (3 cbrt(a)²): infinite at a = 0, where the root has a vertical tangent.
            let square = arena.powi(node, 2);
            let three = arena.constant(3.0);
            let denominator = arena.mul(three, square);
            let one = arena.one();
            arena.div(one, denominator)
        }
        Func1::Abs => arena.func1(Func1::Sign, a),
        Func1::Sign => arena.zero(),
    }
}

/// The derivative of `node = f(a, b)` given `da` and `db`.
fn diff_func2(
    arena: &mut Arena,
    f: Func2,
    a: ExprId,
    b: ExprId,
    node: ExprId,
    da: ExprId,
    db: ExprId,
) -> ExprId {
    if arena.is_const(da, 0.0) && arena.is_const(db, 0.0) {
        return da;
    }
    match f {
        Func2::Atan2 => {
            // atan2(y, x)' = (x y' - y x') / (x² + y²)
            let (y, x, dy, dx) = (a, b, da, db);
            let x_dy = arena.mul(x, dy);
            let y_dx = arena.mul(y, dx);
            let numerator = arena.sub(x_dy, y_dx);
            let x_squared = arena.powi(x, 2);
            let y_squared = arena.powi(y, 2);
            let denominator = arena.add(x_squared, y_squared);
            arena.div(numerator, denominator)
        }
        Func2::Min => {
            let a_is_smaller = arena.cmp(CmpOp::Le, a, b);
            arena.select(a_is_smaller, da, db)
        }
        Func2::Max => {
            let a_is_larger = arena.cmp(CmpOp::Ge, a, b);
            arena.select(a_is_larger, da, db)
        }
        Func2::Pow => {
            if arena.is_const(db, 0.0) {
                // b a^(b-1) a' stays finite at a = 0, where a^b b a'/a would be 0/0.
                let one = arena.one();
                let lowered_exponent = arena.sub(b, one);
                let lowered = arena.pow(a, lowered_exponent);
                let scaled = arena.mul(b, lowered);
                return arena.mul(scaled, da);
            }
            // a^b (b' ln a + b a'/a)
            let ln_a = arena.func1(Func1::Log, a);
            let exponent_part = arena.mul(db, ln_a);
            let base_part = if arena.is_const(da, 0.0) {
                da
            } else {
                let b_da = arena.mul(b, da);
                arena.div(b_da, a)
            };
            let bracket = arena.add(exponent_part, base_part);
            arena.mul(node, bracket)
        }
    }
}
