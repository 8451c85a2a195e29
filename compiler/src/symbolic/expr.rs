//! The hash-consed expression DAG every derivation is built in.
//!
//! Nodes live in an append-only [`Arena`] and are identified by [`ExprId`]. Building a node that
//! already exists returns the existing id, so common subexpressions are shared by construction
//! and equality of ids is structural equality. Children are always created before their parents,
//! so ids are a topological order: code generation walks reachable ids in increasing order.
//!
//! The constructors fold constants and apply the identities that are always exact in real
//! arithmetic (`x + 0`, `x * 1`, `x * 0`, `--x`, `x - x`); deeper rewrites live in `simplify`.

use rustc_hash::{FxHashMap, FxHashSet};

/// An expression node's identity in its [`Arena`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);

impl ExprId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The leaves an expression can depend on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    Time,
    /// Generalized coordinate q_i.
    Coord(u32),
    /// Generalized velocity q̇_i.
    Rate(u32),
    /// First-order state x_k.
    State(u32),
    /// Model parameter p_j (a runtime input, so parameter sets can change without recompiling).
    Param(u32),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Log,
    Sqrt,
    /// The real cube root: negative for a negative argument.
    Cbrt,
    Abs,
    /// -1, 0 or 1 (0 for ±0 and NaN → NaN).
    Sign,
}

impl Func1 {
    /// Every function, for tests and tools that must cover them all.
    pub const ALL: [Func1; 15] = [
        Func1::Sin,
        Func1::Cos,
        Func1::Tan,
        Func1::Asin,
        Func1::Acos,
        Func1::Atan,
        Func1::Sinh,
        Func1::Cosh,
        Func1::Tanh,
        Func1::Exp,
        Func1::Log,
        Func1::Sqrt,
        Func1::Cbrt,
        Func1::Abs,
        Func1::Sign,
    ];
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func2 {
    Atan2,
    /// Minimum; NaN if either operand is NaN.
    Min,
    /// Maximum; NaN if either operand is NaN.
    Max,
    /// Real power a^b for non-integer b.
    Pow,
}

impl Func2 {
    /// Every function, for tests and tools that must cover them all.
    pub const ALL: [Func2; 4] = [Func2::Atan2, Func2::Min, Func2::Max, Func2::Pow];
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl CmpOp {
    /// Every comparison, for tests and tools that must cover them all.
    pub const ALL: [CmpOp; 6] = [
        CmpOp::Lt,
        CmpOp::Le,
        CmpOp::Gt,
        CmpOp::Ge,
        CmpOp::Eq,
        CmpOp::Ne,
    ];
}

/// Index of an interpolation table in [`Arena::tables`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TableId(pub u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored by bit pattern so that nodes can be hashed (`-0.0` and `0.0` are
    /// distinct; NaN constants never arise from folding because folding refuses to make them).
    Const(u64),
    Var(Var),
    Add(ExprId, ExprId),
    Mul(ExprId, ExprId),
    Neg(ExprId),
    Div(ExprId, ExprId),
    /// Integer power, expanded to multiplications by code generation.
    Powi(ExprId, i32),
    Func1(Func1, ExprId),
    Func2(Func2, ExprId, ExprId),
    /// 1.0 when the comparison holds, else 0.0.
    Cmp(CmpOp, ExprId, ExprId),
    /// `if cond != 0 then a else b`.
    Select(ExprId, ExprId, ExprId),
    /// Table value at the argument.
    Table(TableId, ExprId),
    /// Table slope dy/dx at the argument.
    TableSlope(TableId, ExprId),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableMethod {
    Linear,
    /// Monotone piecewise cubic Hermite (Fritsch–Carlson slopes).
    Cubic,
}

/// A 1-D characteristic in SI units. Outside its range the value is held at the end points.
#[derive(Clone, Debug, PartialEq)]
pub struct TableData {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// Node slopes for the cubic method (empty for linear).
    pub slopes: Vec<f64>,
    pub method: TableMethod,
}

#[derive(Clone, Debug, Default)]
pub struct Arena {
    nodes: Vec<Node>,
    dedup: FxHashMap<Node, ExprId>,
    pub tables: Vec<TableData>,
}

impl Arena {
    pub fn new() -> Arena {
        Arena::default()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn node(&self, id: ExprId) -> Node {
        self.nodes[id.index()]
    }

    /// Insert a node as is (no folding); the constructors below should be preferred.
    pub fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.dedup.get(&node) {
            return id;
        }
        let id = ExprId(self.nodes.len() as u32);
        self.nodes.push(node);
        self.dedup.insert(node, id);
        id
    }

    pub fn constant(&mut self, value: f64) -> ExprId {
        // One zero: -0.0 and 0.0 compare equal and only differ in ways a model never observes.
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    pub fn zero(&mut self) -> ExprId {
        self.constant(0.0)
    }

    pub fn one(&mut self) -> ExprId {
        self.constant(1.0)
    }

    pub fn var(&mut self, var: Var) -> ExprId {
        self.intern(Node::Var(var))
    }

    pub fn as_const(&self, id: ExprId) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    pub fn is_const(&self, id: ExprId, value: f64) -> bool {
        self.as_const(id) == Some(value)
    }

    /// Fold only when the result is an ordinary number: a NaN or infinite constant would hide
    /// the place that produced it, so such expressions are kept for evaluation to report.
    fn folded(&mut self, value: f64) -> Option<ExprId> {
        value.is_finite().then(|| self.constant(value))
    }

    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.folded(x + y)
        {
            return id;
        }
        if self.is_const(a, 0.0) {
            return b;
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        // x + (-x) = 0
        if self.node(b) == Node::Neg(a) || self.node(a) == Node::Neg(b) {
            return self.zero();
        }
        // (-a) + (-b) = -(a + b)
        if let (Node::Neg(x), Node::Neg(y)) = (self.node(a), self.node(b)) {
            let sum = self.add(x, y);
            return self.neg(sum);
        }
        // x + x = 2x
        if a == b {
            let two = self.constant(2.0);
            return self.mul(two, a);
        }
        let (a, b) = ordered(a, b);
        self.intern(Node::Add(a, b))
    }

    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if a == b {
            return self.zero();
        }
        let nb = self.neg(b);
        self.add(a, nb)
    }

    pub fn neg(&mut self, a: ExprId) -> ExprId {
        match self.node(a) {
            Node::Const(bits) => self.constant(-f64::from_bits(bits)),
            Node::Neg(inner) => inner,
            // -(c * x) = (-c) * x keeps constants in front where folding can reach them.
            Node::Mul(x, y) if self.as_const(x).is_some() => {
                let c = self.constant(-self.as_const(x).unwrap_or(0.0));
                self.mul(c, y)
            }
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                if let Some(id) = self.folded(x * y) {
                    return id;
                }
            }
            (Some(x), None) => return self.scale(x, b),
            (None, Some(y)) => return self.scale(y, a),
            (None, None) => {}
        }
        // Pull negations out so that they can cancel: (-x) * y = -(x * y).
        if let Node::Neg(x) = self.node(a) {
            let p = self.mul(x, b);
            return self.neg(p);
        }
        if let Node::Neg(y) = self.node(b) {
            let p = self.mul(a, y);
            return self.neg(p);
        }
        // Constants gather in front: x * (c * y) = c * (x * y).
        if let Node::Mul(c, y) = self.node(b)
            && let Some(cv) = self.as_const(c)
        {
            let p = self.mul(a, y);
            return self.scale(cv, p);
        }
        if let Node::Mul(c, x) = self.node(a)
            && let Some(cv) = self.as_const(c)
        {
            let p = self.mul(x, b);
            return self.scale(cv, p);
        }
        if a == b {
            return self.powi(a, 2);
        }
        if let Some((base, n)) = self.as_power(a)
            && let Some((base_b, m)) = self.as_power(b)
            && base == base_b
        {
            return self.powi(base, n + m);
        }
        let (a, b) = ordered(a, b);
        self.intern(Node::Mul(a, b))
    }

    /// c * x with the constant folded into x where possible.
    fn scale(&mut self, c: f64, x: ExprId) -> ExprId {
        if c == 0.0 {
            return self.zero();
        }
        if c == 1.0 {
            return x;
        }
        if c == -1.0 {
            return self.neg(x);
        }
        match self.node(x) {
            Node::Mul(k, y) if self.as_const(k).is_some() => {
                let kv = self.as_const(k).unwrap_or(1.0);
                match self.folded(c * kv) {
                    Some(_) => self.scale(c * kv, y),
                    None => {
                        let cid = self.constant(c);
                        self.intern(Node::Mul(cid, x))
                    }
                }
            }
            Node::Neg(y) => self.scale(-c, y),
            _ => {
                let cid = self.constant(c);
                self.intern(Node::Mul(cid, x))
            }
        }
    }

    fn as_power(&self, id: ExprId) -> Option<(ExprId, i32)> {
        match self.node(id) {
            Node::Powi(base, n) => Some((base, n)),
            Node::Const(_) => None,
            _ => Some((id, 1)),
        }
    }

    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.folded(x / y)
        {
            return id;
        }
        if self.is_const(a, 0.0) && !self.is_const(b, 0.0) {
            return a;
        }
        if let Some(y) = self.as_const(b)
            && y != 0.0
        {
            // Division by a constant becomes multiplication only when the reciprocal is exact,
            // so that x / 3 stays bit-identical to what the user wrote.
            let r = 1.0 / y;
            if y.abs().log2().fract() == 0.0 {
                return self.scale(r, a);
            }
        }
        // x / x = 1 except where x is known to be zero (0 / 0 stays NaN).
        if a == b && !self.is_const(a, 0.0) {
            return self.one();
        }
        if let Node::Neg(x) = self.node(a) {
            let q = self.div(x, b);
            return self.neg(q);
        }
        self.intern(Node::Div(a, b))
    }

    pub fn powi(&mut self, a: ExprId, n: i32) -> ExprId {
        if n == 0 {
            return self.one();
        }
        if n == 1 {
            return a;
        }
        if let Some(x) = self.as_const(a)
            && let Some(id) = self.folded(x.powi(n))
        {
            return id;
        }
        match self.node(a) {
            Node::Powi(base, m) => match m.checked_mul(n) {
                Some(k) => self.powi(base, k),
                None => self.intern(Node::Powi(a, n)),
            },
            Node::Neg(x) if n % 2 == 0 => self.powi(x, n),
            _ => self.intern(Node::Powi(a, n)),
        }
    }

    /// a^b: an integer constant exponent becomes [`Arena::powi`].
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let Some(e) = self.as_const(b)
            && e.fract() == 0.0
            && e.abs() <= 64.0
        {
            return self.powi(a, e as i32);
        }
        if let Some(e) = self.as_const(b)
            && e == 0.5
        {
            return self.func1(Func1::Sqrt, a);
        }
        self.func2(Func2::Pow, a, b)
    }

    pub fn func1(&mut self, f: Func1, a: ExprId) -> ExprId {
        if let Some(x) = self.as_const(a)
            && let Some(id) = self.folded(eval_func1(f, x))
        {
            return id;
        }
        match (f, self.node(a)) {
            (Func1::Abs, Node::Neg(x)) => self.func1(Func1::Abs, x),
            (Func1::Abs, Node::Func1(Func1::Abs, _)) => a,
            (Func1::Cos, Node::Neg(x)) => self.func1(Func1::Cos, x),
            (
                Func1::Sin | Func1::Tan | Func1::Sinh | Func1::Tanh | Func1::Atan | Func1::Cbrt,
                Node::Neg(x),
            ) => {
                let inner = self.func1(f, x);
                self.neg(inner)
            }
            _ => self.intern(Node::Func1(f, a)),
        }
    }

    pub fn func2(&mut self, f: Func2, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && let Some(id) = self.folded(eval_func2(f, x, y))
        {
            return id;
        }
        if matches!(f, Func2::Min | Func2::Max) && a == b {
            return a;
        }
        let (a, b) = match f {
            Func2::Min | Func2::Max => ordered(a, b),
            Func2::Atan2 | Func2::Pow => (a, b),
        };
        self.intern(Node::Func2(f, a, b))
    }

    pub fn cmp(&mut self, op: CmpOp, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.constant(f64::from(u8::from(eval_cmp(op, x, y))));
        }
        self.intern(Node::Cmp(op, a, b))
    }

    pub fn select(&mut self, cond: ExprId, then: ExprId, otherwise: ExprId) -> ExprId {
        if let Some(c) = self.as_const(cond) {
            return if c != 0.0 { then } else { otherwise };
        }
        if then == otherwise {
            return then;
        }
        self.intern(Node::Select(cond, then, otherwise))
    }

    /// Logical and of two truth values (1.0 / 0.0).
    pub fn and(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let zero = self.zero();
        self.select(a, b, zero)
    }

    pub fn or(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let one = self.one();
        self.select(a, one, b)
    }

    pub fn not(&mut self, a: ExprId) -> ExprId {
        let zero = self.zero();
        self.cmp(CmpOp::Eq, a, zero)
    }

    pub fn add_table(&mut self, table: TableData) -> TableId {
        self.tables.push(table);
        TableId((self.tables.len() - 1) as u32)
    }

    pub fn table(&mut self, table: TableId, x: ExprId) -> ExprId {
        if let Some(v) = self.as_const(x) {
            return self.constant(self.tables[table.0 as usize].eval(v));
        }
        self.intern(Node::Table(table, x))
    }

    pub fn table_slope(&mut self, table: TableId, x: ExprId) -> ExprId {
        if let Some(v) = self.as_const(x) {
            return self.constant(self.tables[table.0 as usize].slope(v));
        }
        self.intern(Node::TableSlope(table, x))
    }

    /// Sum of many terms, in order.
    pub fn sum(&mut self, terms: impl IntoIterator<Item = ExprId>) -> ExprId {
        let mut acc = self.zero();
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// Direct children of a node, in evaluation order.
    pub fn children(&self, id: ExprId) -> Children {
        let mut c = Children::default();
        match self.node(id) {
            Node::Const(_) | Node::Var(_) => {}
            Node::Neg(a) | Node::Powi(a, _) | Node::Func1(_, a) => c.push(a),
            Node::Table(_, a) | Node::TableSlope(_, a) => c.push(a),
            Node::Add(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Func2(_, a, b)
            | Node::Cmp(_, a, b) => {
                c.push(a);
                c.push(b);
            }
            Node::Select(p, a, b) => {
                c.push(p);
                c.push(a);
                c.push(b);
            }
        }
        c
    }

    /// All nodes reachable from `roots`, in increasing id order (a topological order).
    ///
    /// Costs what it visits, whatever the arena's size: small expressions in a large arena are
    /// the common case while lowering (one per parameter, let or table point), so the walk
    /// starts with a hash set and moves to a bitmap over the arena only once it has seen an
    /// eighth of the arena, when clearing the bitmap costs at most eight times the walk so far.
    pub fn reachable(&self, roots: &[ExprId]) -> Vec<ExprId> {
        // Below this arena size the bitmap is always cheaper than hashing.
        const SMALL_ARENA: usize = 1024;
        if self.nodes.len() <= SMALL_ARENA {
            return self.reachable_dense(FxHashSet::default(), roots.to_vec());
        }
        let dense_from = self.nodes.len() / 8;
        let mut seen = FxHashSet::default();
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if !seen.insert(id.0) {
                continue;
            }
            if seen.len() > dense_from {
                stack.push(id);
                return self.reachable_dense(seen, stack);
            }
            stack.extend(self.children(id).iter());
        }
        let mut order: Vec<ExprId> = seen.into_iter().map(ExprId).collect();
        order.sort_unstable();
        order
    }

    /// [`Arena::reachable`] continued with a bitmap, from the nodes `seen` so far (whose
    /// children are all on `stack` or seen) and the pending `stack`.
    fn reachable_dense(&self, seen: FxHashSet<u32>, mut stack: Vec<ExprId>) -> Vec<ExprId> {
        let mut dense = vec![false; self.nodes.len()];
        for &index in &seen {
            dense[index as usize] = true;
        }
        // The node that overflowed the set was marked but its children not yet pushed.
        if !seen.is_empty()
            && let Some(&id) = stack.last()
        {
            stack.extend(self.children(id).iter());
        }
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut dense[id.index()], true) {
                continue;
            }
            stack.extend(self.children(id).iter());
        }
        dense
            .iter()
            .enumerate()
            .filter(|(_, s)| **s)
            .map(|(i, _)| ExprId(i as u32))
            .collect()
    }

    /// Number of distinct nodes reachable from `roots`.
    pub fn count(&self, roots: &[ExprId]) -> usize {
        self.reachable(roots).len()
    }

    /// Whether `id` depends on `var`.
    pub fn depends_on(&self, id: ExprId, var: Var) -> bool {
        self.reachable(&[id])
            .iter()
            .any(|&n| self.node(n) == Node::Var(var))
    }
}

/// Up to three children without allocating.
#[derive(Clone, Copy, Debug, Default)]
pub struct Children {
    ids: [ExprId; 3],
    len: usize,
}

impl Children {
    fn push(&mut self, id: ExprId) {
        self.ids[self.len] = id;
        self.len += 1;
    }

    pub fn iter(&self) -> impl Iterator<Item = ExprId> + '_ {
        self.ids[..self.len].iter().copied()
    }
}

fn ordered(a: ExprId, b: ExprId) -> (ExprId, ExprId) {
    if a <= b { (a, b) } else { (b, a) }
}

/// The one definition of each function's value, shared by folding, the interpreter and (through
/// the symbols it registers) the JIT, so that all three agree bit for bit.
///
/// The transcendental functions come from the `libm` crate (a pure-Rust port of musl's), not
/// from the platform's C library, so a model computes the same bits on every machine, and so
/// that `libm::sincos`, which the JIT calls when a tape needs both `sin x` and `cos x`, is
/// guaranteed to match `sin` and `cos` (same argument reduction, same kernels).
pub fn eval_func1(f: Func1, x: f64) -> f64 {
    match f {
        Func1::Sin => libm::sin(x),
        Func1::Cos => libm::cos(x),
        Func1::Tan => libm::tan(x),
        Func1::Asin => libm::asin(x),
        Func1::Acos => libm::acos(x),
        Func1::Atan => libm::atan(x),
        Func1::Sinh => libm::sinh(x),
        Func1::Cosh => libm::cosh(x),
        Func1::Tanh => libm::tanh(x),
        Func1::Exp => libm::exp(x),
        Func1::Log => libm::log(x),
        Func1::Sqrt => x.sqrt(),
        Func1::Cbrt => libm::cbrt(x),
        Func1::Abs => x.abs(),
        Func1::Sign => {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else if x.is_nan() {
                f64::NAN
            } else {
                0.0
            }
        }
    }
}

pub fn eval_func2(f: Func2, x: f64, y: f64) -> f64 {
    match f {
        Func2::Atan2 => libm::atan2(x, y),
        Func2::Min => {
            if x.is_nan() || y.is_nan() {
                f64::NAN
            } else {
                x.min(y)
            }
        }
        Func2::Max => {
            if x.is_nan() || y.is_nan() {
                f64::NAN
            } else {
                x.max(y)
            }
        }
        Func2::Pow => libm::pow(x, y),
    }
}

pub fn eval_cmp(op: CmpOp, x: f64, y: f64) -> bool {
    match op {
        CmpOp::Lt => x < y,
        CmpOp::Le => x <= y,
        CmpOp::Gt => x > y,
        CmpOp::Ge => x >= y,
        CmpOp::Eq => x == y,
        CmpOp::Ne => x != y,
    }
}

/// x^n by repeated squaring, in the exact multiplication order code generation emits.
pub fn eval_powi(x: f64, n: i32) -> f64 {
    let mut base = x;
    let mut k = n.unsigned_abs();
    let mut acc: Option<f64> = None;
    while k > 0 {
        if k & 1 == 1 {
            acc = Some(match acc {
                Some(a) => a * base,
                None => base,
            });
        }
        k >>= 1;
        if k > 0 {
            base *= base;
        }
    }
    let v = acc.unwrap_or(1.0);
    if n < 0 { 1.0 / v } else { v }
}

impl TableData {
    /// Build a table; `xs` must be strictly increasing with at least two points (checked by
    /// the caller, which can point at the source).
    pub fn new(xs: Vec<f64>, ys: Vec<f64>, method: TableMethod) -> TableData {
        let slopes = match method {
            TableMethod::Linear => Vec::new(),
            TableMethod::Cubic => monotone_slopes(&xs, &ys),
        };
        TableData {
            xs,
            ys,
            slopes,
            method,
        }
    }

    fn segment(&self, x: f64) -> usize {
        // Index i of the interval [x_i, x_{i+1}] containing x (x is inside the range).
        let i = self.xs.partition_point(|&xi| xi <= x);
        i.saturating_sub(1).min(self.xs.len() - 2)
    }

    pub fn eval(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if x.is_nan() {
            return f64::NAN;
        }
        if x <= self.xs[0] {
            return self.ys[0];
        }
        if x >= self.xs[n - 1] {
            return self.ys[n - 1];
        }
        let i = self.segment(x);
        let (x0, x1, y0, y1) = (self.xs[i], self.xs[i + 1], self.ys[i], self.ys[i + 1]);
        let h = x1 - x0;
        let s = (x - x0) / h;
        match self.method {
            TableMethod::Linear => y0 + s * (y1 - y0),
            TableMethod::Cubic => {
                let (m0, m1) = (self.slopes[i], self.slopes[i + 1]);
                let s2 = s * s;
                let s3 = s2 * s;
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1
            }
        }
    }

    pub fn slope(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if x.is_nan() {
            return f64::NAN;
        }
        if x < self.xs[0] || x > self.xs[n - 1] {
            return 0.0;
        }
        let i = self.segment(x);
        let (x0, x1, y0, y1) = (self.xs[i], self.xs[i + 1], self.ys[i], self.ys[i + 1]);
        let h = x1 - x0;
        match self.method {
            TableMethod::Linear => (y1 - y0) / h,
            TableMethod::Cubic => {
                let s = (x - x0) / h;
                let (m0, m1) = (self.slopes[i], self.slopes[i + 1]);
                let s2 = s * s;
                let d00 = 6.0 * s2 - 6.0 * s;
                let d10 = 3.0 * s2 - 4.0 * s + 1.0;
                let d01 = -6.0 * s2 + 6.0 * s;
                let d11 = 3.0 * s2 - 2.0 * s;
                (d00 * y0 + d01 * y1) / h + d10 * m0 + d11 * m1
            }
        }
    }
}

/// Fritsch–Carlson slopes: the interpolant is monotone wherever the data are.
fn monotone_slopes(xs: &[f64], ys: &[f64]) -> Vec<f64> {
    let n = xs.len();
    let delta: Vec<f64> = (0..n - 1)
        .map(|i| (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]))
        .collect();
    let mut m = vec![0.0; n];
    m[0] = delta[0];
    m[n - 1] = delta[n - 2];
    for i in 1..n - 1 {
        m[i] = if delta[i - 1] * delta[i] <= 0.0 {
            0.0
        } else {
            (delta[i - 1] + delta[i]) / 2.0
        };
    }
    for i in 0..n - 1 {
        if delta[i] == 0.0 {
            m[i] = 0.0;
            m[i + 1] = 0.0;
            continue;
        }
        let a = m[i] / delta[i];
        let b = m[i + 1] / delta[i];
        let r = a * a + b * b;
        if r > 9.0 {
            let tau = 3.0 / r.sqrt();
            m[i] = tau * a * delta[i];
            m[i + 1] = tau * b * delta[i];
        }
    }
    m
}
