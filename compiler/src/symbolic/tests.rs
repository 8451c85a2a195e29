//! Tests of the symbolic engine, and the fixtures they share: a random expression-DAG generator
//! over every node kind, seeded proptest runners, leaf naming and evaluation points.
//!
//! Property tests run a fixed number of cases from a fixed seed so `cargo test` is reproducible;
//! set `EMTM_PROPTEST_CASES` to run more.

mod diff;
mod eval;
mod print;
mod simplify;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use super::expr::{Arena, CmpOp, ExprId, Func1, Func2, TableData, TableId, TableMethod, Var};

const DEFAULT_CASES: u32 = 256;

/// A runner with a fixed seed and no regression files.
fn runner() -> TestRunner {
    let cases = std::env::var("EMTM_PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let seed = [7u8; 32];
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

/// Leaf names as the golden strings expect them.
fn names(var: Var) -> String {
    match var {
        Var::Time => "t".to_owned(),
        Var::Coord(i) => format!("q{i}"),
        Var::Rate(i) => format!("qd{i}"),
        Var::State(i) => format!("x{i}"),
        Var::Param(i) => format!("p{i}"),
    }
}

/// The leaves random expressions use.
const LEAVES: [Var; 5] = [
    Var::Coord(0),
    Var::Coord(1),
    Var::Rate(0),
    Var::Param(0),
    Var::Time,
];

/// Leaf values for one evaluation point.
#[derive(Clone, Debug)]
struct Point {
    time: f64,
    coords: Vec<f64>,
    rates: Vec<f64>,
    states: Vec<f64>,
    params: Vec<f64>,
}

impl Point {
    fn env(&self) -> super::eval::Env<'_> {
        super::eval::Env {
            time: self.time,
            coords: &self.coords,
            rates: &self.rates,
            states: &self.states,
            params: &self.params,
        }
    }

    fn get(&self, var: Var) -> f64 {
        self.env().var(var)
    }

    fn with(&self, var: Var, value: f64) -> Point {
        let mut point = self.clone();
        match var {
            Var::Time => point.time = value,
            Var::Coord(i) => point.coords[i as usize] = value,
            Var::Rate(i) => point.rates[i as usize] = value,
            Var::Param(i) => point.params[i as usize] = value,
            Var::State(i) => point.states[i as usize] = value,
        }
        point
    }
}

/// Evaluation points in [-2, 2]⁵ from a seed (a tiny xorshift keeps them reproducible and
/// independent of proptest's shrinking).
fn points(seed: u64, n_points: usize) -> Vec<Point> {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    (0..n_points)
        .map(|_| Point {
            coords: vec![next(), next()],
            rates: vec![next()],
            states: Vec::new(),
            params: vec![next()],
            time: next(),
        })
        .collect()
}

/// One instruction of a random DAG program: an operation and operand picks into the pool of
/// nodes built so far.
type Step = (u8, u16, u16, u16, i8);

/// A random DAG over every node kind: leaves, a few constants, two tables, then each step adds
/// one node built with the folding constructors from earlier nodes. Operands are biased towards
/// recent nodes so that expressions get deep, and sums of like terms and `sin² + cos²` pairs
/// are generated on purpose so that simplification has something to find.
struct RandomDag {
    arena: Arena,
    roots: Vec<ExprId>,
}

fn random_dag(steps: &[Step], n_roots: usize) -> RandomDag {
    let mut arena = Arena::new();
    let linear = arena.add_table(TableData::new(
        vec![-1.0, 0.0, 0.5, 2.0],
        vec![0.0, 1.0, -1.0, 3.0],
        TableMethod::Linear,
    ));
    let cubic = arena.add_table(TableData::new(
        vec![-2.0, -0.5, 1.0, 1.5],
        vec![1.0, 0.0, 2.0, 2.5],
        TableMethod::Cubic,
    ));
    let tables = [linear, cubic];
    let mut pool: Vec<ExprId> = LEAVES.iter().map(|&var| arena.var(var)).collect();
    for value in [1.0, 2.0, 0.5, -3.0] {
        pool.push(arena.constant(value));
    }
    for &step in steps {
        let node = random_node(&mut arena, &pool, step, tables);
        pool.push(node);
    }
    let roots = pool.iter().rev().take(n_roots.max(1)).copied().collect();
    RandomDag { arena, roots }
}

fn random_node(arena: &mut Arena, pool: &[ExprId], step: Step, tables: [TableId; 2]) -> ExprId {
    let (op, ia, ib, ic, small) = step;
    let pick = |i: u16| -> ExprId {
        // Half of the picks come from the last eight nodes, the rest from anywhere.
        let n = pool.len();
        let i = usize::from(i);
        if i % 2 == 0 {
            pool[n - 1 - (i / 2) % n.min(8)]
        } else {
            pool[(i / 2) % n]
        }
    };
    let (a, b, c) = (pick(ia), pick(ib), pick(ic));
    let k = f64::from(small % 5);
    const FUNC1: [Func1; 15] = Func1::ALL;
    const FUNC2: [Func2; 4] = Func2::ALL;
    const CMP: [CmpOp; 6] = CmpOp::ALL;
    match op % 24 {
        0..=2 => arena.add(a, b),
        3 => arena.sub(a, b),
        4..=6 => arena.mul(a, b),
        7 => arena.neg(a),
        8 => arena.div(a, b),
        9 => arena.powi(a, i32::from(small % 4) + if small < 0 { -1 } else { 1 }),
        10 => {
            let f = FUNC1[usize::from(ia) % FUNC1.len()];
            arena.func1(f, b)
        }
        11 | 12 => {
            let f = if op % 2 == 0 { Func1::Sin } else { Func1::Cos };
            arena.func1(f, a)
        }
        13 => {
            let f = FUNC2[usize::from(ic) % FUNC2.len()];
            arena.func2(f, a, b)
        }
        14 => {
            let op = CMP[usize::from(ic) % CMP.len()];
            arena.cmp(op, a, b)
        }
        15 => arena.select(a, b, c),
        16 => arena.table(tables[usize::from(ic) % 2], a),
        17 => arena.table_slope(tables[usize::from(ic) % 2], a),
        18 => arena.constant(k - 2.0),
        19 => {
            // k·sin²(a) + k·cos²(a) + b, scattered into a sum.
            let coeff = arena.constant(k + 1.0);
            let sin = arena.func1(Func1::Sin, a);
            let cos = arena.func1(Func1::Cos, a);
            let sin2 = arena.powi(sin, 2);
            let cos2 = arena.powi(cos, 2);
            let s = arena.mul(coeff, sin2);
            let t = arena.mul(cos2, coeff);
            let partial = arena.add(s, b);
            arena.add(partial, t)
        }
        20 => {
            // Like terms: k·a·b + (a·b)·c.
            let coeff = arena.constant(k - 1.0);
            let product = arena.mul(a, b);
            let left = arena.mul(coeff, product);
            let right = arena.mul(product, c);
            arena.add(left, right)
        }
        21 => {
            // Like factors: a^2 · b / a.
            let square = arena.powi(a, 2);
            let product = arena.mul(square, b);
            arena.div(product, a)
        }
        22 => {
            // A common factor: a·b + a·c.
            let left = arena.mul(a, b);
            let right = arena.mul(a, c);
            arena.add(left, right)
        }
        _ => arena.pow(a, b),
    }
}

/// The cubic table [`random_dag`] registers.
fn cubic_table() -> TableId {
    TableId(1)
}

fn steps_strategy(max_steps: usize) -> impl Strategy<Value = (Vec<Step>, u64)> {
    (
        prop::collection::vec(any::<Step>(), 1..max_steps),
        any::<u64>(),
    )
}

/// The largest magnitude among the values of the nodes reachable from `roots` (it bounds how
/// much rounding a rearrangement of the arithmetic can change the result), or infinity if any
/// of them is not finite: a NaN swallowed by a comparison, or by `sin² + cos²` which
/// simplification replaces by 1, makes the original's value meaningless to compare against.
/// With `strict` false, non-finite values are ignored instead (for the rewritten expression,
/// whose untaken select branches may legitimately be NaN).
fn largest_intermediate(arena: &Arena, roots: &[ExprId], point: &Point, strict: bool) -> f64 {
    let nodes = arena.reachable(roots);
    super::eval::eval(arena, &nodes, &point.env())
        .into_iter()
        .fold(0.0, |acc: f64, value| match (value.is_finite(), strict) {
            (true, _) => acc.max(value.abs()),
            (false, true) => f64::INFINITY,
            (false, false) => acc,
        })
}

/// Whether some node under `roots` sits within `margin` of a point where it jumps or leaves its
/// domain (a comparison between nearly equal values, a select condition or `sign` argument near
/// zero, a table slope near a break point, `sqrt`/`log`/`pow` near zero, `asin`/`acos` near ±1,
/// `atan2` near its branch cut).
/// There, rounding differences of a rewritten expression legitimately change the result.
fn near_discontinuity(arena: &Arena, roots: &[ExprId], point: &Point, margin: f64) -> bool {
    use super::expr::Node;
    let nodes = arena.reachable(roots);
    let values = super::eval::eval(arena, &nodes, &point.env());
    let mut value_of = vec![f64::NAN; arena.len()];
    for (&id, &value) in nodes.iter().zip(&values) {
        value_of[id.index()] = value;
    }
    let v = |id: ExprId| value_of[id.index()];
    let near = |x: f64, at: f64| (x - at).abs() <= margin;
    nodes.iter().any(|&id| match arena.node(id) {
        Node::Cmp(_, a, b) => near(v(a), v(b)),
        Node::Select(cond, _, _) => near(v(cond), 0.0),
        Node::Func1(Func1::Sign | Func1::Sqrt | Func1::Cbrt | Func1::Log, a) => near(v(a), 0.0),
        Node::Func1(Func1::Asin | Func1::Acos, a) => near(v(a).abs(), 1.0),
        Node::Func2(Func2::Pow, a, _) => near(v(a), 0.0),
        // The branch cut along the negative x axis, where the sign of a zero y decides ±π.
        Node::Func2(Func2::Atan2, y, x) => near(v(y), 0.0) && v(x) <= margin,
        Node::TableSlope(table, x) => arena
            .tables
            .get(table.0 as usize)
            .is_some_and(|data| data.xs.iter().any(|&knot| near(v(x), knot))),
        _ => false,
    })
}
