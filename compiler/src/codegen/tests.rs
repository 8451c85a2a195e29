//! Tests of the two tape back ends.
//!
//! The interpreter is checked against values computed directly in Rust (and against analytic
//! values for tables) on hand-written tapes; the JIT is then checked against the interpreter,
//! bit for bit, on random expression DAGs that use every instruction, at inputs that include
//! NaN, infinities, signed zeros, subnormals and huge values. `EMTM_PROPTEST_CASES` raises the
//! number of random tapes (default 300).

use std::collections::BTreeSet;

use crate::codegen::interp::{Interpreter, TapeError};
use crate::codegen::jit::{self, JitConfig, JitError, JitFunction};
use crate::codegen::tape::{Input, Op, Reg, Tape, VarLayout};
use crate::symbolic::expr::{
    Arena, CmpOp, ExprId, Func1, Func2, Node, TableData, TableMethod, Var, eval_powi,
};

const FUNC1S: [Func1; 15] = Func1::ALL;
const FUNC2S: [Func2; 4] = Func2::ALL;
const CMPS: [CmpOp; 6] = CmpOp::ALL;
const POWI_EXPONENTS: [i32; 16] = [
    -64,
    -7,
    -3,
    -2,
    -1,
    0,
    1,
    2,
    3,
    5,
    17,
    64,
    1000,
    -1001,
    i32::MAX,
    i32::MIN,
];
const SPECIAL_VALUES: [f64; 17] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    std::f64::consts::PI,
    1e308,
    -1e308,
    1e-310,
    -5e-324,
    f64::MAX,
    710.0,
    -745.5,
    1e-8,
];

/// xorshift64*: tiny, fixed-seed, and good enough to pick operations and operands.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
}

/// State vector layout `[q, q̇, x]`, the one the model compiler uses.
struct TestLayout {
    n_coord: u32,
}

impl VarLayout for TestLayout {
    fn input(&self, var: Var) -> Input {
        match var {
            Var::Time => Input::Time,
            Var::Coord(i) => Input::State(i),
            Var::Rate(i) => Input::State(self.n_coord + i),
            Var::State(k) => Input::State(2 * self.n_coord + k),
            Var::Param(j) => Input::Param(j),
        }
    }
}

const N_COORD: u32 = 2;
const N_FIRST_ORDER: u32 = 1;
const N_PARAM: u32 = 3;
const N_STATE: usize = (2 * N_COORD + N_FIRST_ORDER) as usize;

fn random_table(rng: &mut Rng, method: TableMethod) -> TableData {
    let n_points = 2 + rng.below(5);
    let mut x = -3.0 + rng.unit();
    let mut xs = Vec::with_capacity(n_points);
    let mut ys = Vec::with_capacity(n_points);
    for _ in 0..n_points {
        xs.push(x);
        ys.push(if rng.chance(0.2) {
            0.0
        } else {
            rng.unit() * 20.0 - 10.0
        });
        x += 0.1 + rng.unit() * 1.5;
    }
    TableData::new(xs, ys, method)
}

fn random_constant(rng: &mut Rng, arena: &mut Arena) -> ExprId {
    if rng.chance(0.3) {
        // Interned directly: the constructor would canonicalise -0.0, and folding never makes
        // NaN or infinite constants, but a tape may still carry them.
        let value = rng.pick(&SPECIAL_VALUES);
        arena.intern(Node::Const(value.to_bits()))
    } else {
        let value = (rng.unit() * 8.0 - 4.0) * 10f64.powi(rng.below(5) as i32 - 2);
        arena.constant(value)
    }
}

/// A random DAG over every leaf kind whose nodes use every instruction kind.
fn random_dag(rng: &mut Rng) -> (Arena, Vec<ExprId>) {
    let mut arena = Arena::new();
    let linear = arena.add_table(random_table(rng, TableMethod::Linear));
    let cubic = arena.add_table(random_table(rng, TableMethod::Cubic));
    let mut pool = vec![arena.var(Var::Time)];
    for i in 0..N_COORD {
        pool.push(arena.var(Var::Coord(i)));
        pool.push(arena.var(Var::Rate(i)));
    }
    for k in 0..N_FIRST_ORDER {
        pool.push(arena.var(Var::State(k)));
    }
    for j in 0..N_PARAM {
        pool.push(arena.var(Var::Param(j)));
    }
    for _ in 0..3 {
        pool.push(random_constant(rng, &mut arena));
    }
    // Mostly small tapes, which find bugs fastest, and now and then one large enough to make
    // the register allocator spill heavily.
    let n_nodes = if rng.chance(0.03) {
        400 + rng.below(800)
    } else {
        20 + rng.below(100)
    };
    for _ in 0..n_nodes {
        let operand = |rng: &mut Rng| {
            if rng.chance(0.6) {
                pool[pool.len() - 1 - rng.below(pool.len().min(6))]
            } else {
                pool[rng.below(pool.len())]
            }
        };
        let a = operand(rng);
        let b = operand(rng);
        let c = operand(rng);
        let id = match rng.below(17) {
            0 => arena.add(a, b),
            1 => arena.sub(a, b),
            2 => arena.mul(a, b),
            3 => arena.div(a, b),
            4 => arena.neg(a),
            5 => arena.powi(a, rng.pick(&POWI_EXPONENTS)),
            // Bypasses the constructor, which turns x^0 and x^1 into constants and copies.
            6 => arena.intern(Node::Powi(a, rng.pick(&POWI_EXPONENTS))),
            7 | 8 => arena.func1(rng.pick(&FUNC1S), a),
            9 => arena.func2(rng.pick(&FUNC2S), a, b),
            10 => arena.cmp(rng.pick(&CMPS), a, b),
            11 => arena.select(a, b, c),
            12 => arena.table(linear, a),
            13 => arena.table(cubic, a),
            14 => arena.table_slope(linear, a),
            15 => arena.table_slope(cubic, a),
            _ => random_constant(rng, &mut arena),
        };
        pool.push(id);
    }
    let mut roots: Vec<ExprId> = pool[pool.len() - 3..].to_vec();
    for _ in 0..3 {
        roots.push(pool[rng.below(pool.len())]);
    }
    (arena, roots)
}

fn random_tape(rng: &mut Rng) -> Tape {
    let (arena, roots) = random_dag(rng);
    Tape::build(
        &arena,
        &roots,
        &TestLayout { n_coord: N_COORD },
        N_STATE,
        N_PARAM as usize,
    )
}

fn random_input(rng: &mut Rng) -> f64 {
    if rng.chance(0.25) {
        rng.pick(&SPECIAL_VALUES)
    } else if rng.chance(0.5) {
        // Mostly inside the tables' ranges, to reach every segment.
        rng.unit() * 10.0 - 5.0
    } else {
        let sign = if rng.chance(0.5) { -1.0 } else { 1.0 };
        sign * rng.unit() * 10f64.powi(rng.below(40) as i32 - 20)
    }
}

/// Equal bit patterns, except that any NaN equals any NaN (payloads are unspecified).
fn same_bits(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

fn case_count() -> usize {
    std::env::var("EMTM_PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(300)
}

fn verified_jit(tape: &Tape) -> JitFunction {
    verified_jit_with_regalloc(tape, false)
}

/// Compiled with the IR verifier on, and with the register allocator chosen explicitly so that
/// both of cranelift's allocators get tested.
fn verified_jit_with_regalloc(tape: &Tape, single_pass: bool) -> JitFunction {
    let config = JitConfig {
        verify_ir: true,
        single_pass_regalloc_above: if single_pass { 0 } else { usize::MAX },
    };
    let mut functions = jit::compile_many_with(&[tape], &config).expect("tape compiles");
    functions.pop().expect("one function per tape")
}

/// Instruction kinds, finely enough to tell whether the generator reached each code path.
fn op_label(tape: &Tape, op: &Op) -> String {
    match *op {
        Op::Const(value) if value.is_nan() => "Const(NaN)".to_string(),
        Op::Const(value) if value.to_bits() == (-0.0f64).to_bits() => "Const(-0)".to_string(),
        Op::Const(_) => "Const".to_string(),
        Op::Input(input) => format!("{input:?}")
            .split('(')
            .next()
            .unwrap_or_default()
            .to_string(),
        Op::Add(..) => "Add".to_string(),
        Op::Sub(..) => "Sub".to_string(),
        Op::Mul(..) => "Mul".to_string(),
        Op::Div(..) => "Div".to_string(),
        Op::Neg(..) => "Neg".to_string(),
        Op::Powi(_, n) if n < 0 => "Powi(<0)".to_string(),
        Op::Powi(_, 0) => "Powi(0)".to_string(),
        Op::Powi(_, n) if n > 100 => "Powi(large)".to_string(),
        Op::Powi(..) => "Powi".to_string(),
        Op::Call1(func, _) => format!("Call1({func:?})"),
        Op::Call2(func, _, _) => format!("Call2({func:?})"),
        Op::Cmp(cmp, _, _) => format!("Cmp({cmp:?})"),
        Op::Select(..) => "Select".to_string(),
        Op::Table(t, _) => format!("Table({:?})", tape.tables[t as usize].method),
        Op::TableSlope(t, _) => format!("TableSlope({:?})", tape.tables[t as usize].method),
    }
}

fn expected_labels() -> BTreeSet<String> {
    let mut labels: BTreeSet<String> = [
        "Const",
        "Const(NaN)",
        "Const(-0)",
        "Time",
        "State",
        "Param",
        "Add",
        "Sub",
        "Mul",
        "Div",
        "Neg",
        "Powi",
        "Powi(<0)",
        "Powi(0)",
        "Powi(large)",
        "Select",
        "Table(Linear)",
        "Table(Cubic)",
        "TableSlope(Linear)",
        "TableSlope(Cubic)",
    ]
    .iter()
    .map(|label| label.to_string())
    .collect();
    labels.extend(FUNC1S.iter().map(|func| format!("Call1({func:?})")));
    labels.extend(FUNC2S.iter().map(|func| format!("Call2({func:?})")));
    labels.extend(CMPS.iter().map(|cmp| format!("Cmp({cmp:?})")));
    labels
}

fn assert_backends_agree(tape: &Tape, jit: &JitFunction, t: f64, y: &[f64], p: &[f64], case: &str) {
    let interpreter = Interpreter::new(tape.clone()).expect("random tapes are valid");
    let mut expected = vec![0.0; tape.outputs.len()];
    let mut actual = vec![0.0; tape.outputs.len()];
    interpreter.eval(t, y, p, &mut expected);
    jit.call(t, y, p, &mut actual);
    for (output_idx, (e, a)) in expected.iter().zip(&actual).enumerate() {
        let reg = tape.outputs[output_idx];
        assert!(
            same_bits(*e, *a),
            "{case}: output {output_idx} ({:?}) differs: interpreter {e:e} ({:#x}), jit {a:e} \
             ({:#x}) at t={t:e}, y={y:?}, p={p:?}\ntape: {:?}",
            tape.ops[reg.0 as usize],
            e.to_bits(),
            a.to_bits(),
            tape.ops,
        );
    }
}

#[test]
fn jit_matches_interpreter_bit_for_bit_on_random_tapes() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut seen = BTreeSet::new();
    let n_cases = case_count();
    let mut n_ops_total = 0;
    for case_idx in 0..n_cases {
        let tape = random_tape(&mut rng);
        n_ops_total += tape.ops.len();
        seen.extend(tape.ops.iter().map(|op| op_label(&tape, op)));
        let jit = verified_jit_with_regalloc(&tape, case_idx % 2 == 1);
        for point_idx in 0..16 {
            let t = random_input(&mut rng);
            let y: Vec<f64> = (0..N_STATE).map(|_| random_input(&mut rng)).collect();
            let p: Vec<f64> = (0..N_PARAM).map(|_| random_input(&mut rng)).collect();
            let case = format!("case {case_idx}, point {point_idx}");
            assert_backends_agree(&tape, &jit, t, &y, &p, &case);
        }
    }
    let missing: Vec<String> = expected_labels().difference(&seen).cloned().collect();
    assert!(
        missing.is_empty(),
        "the generator never produced {missing:?} in {n_cases} tapes"
    );
    assert!(
        n_ops_total > 20 * n_cases,
        "tapes are too small to test much"
    );
}

#[test]
fn offsets_beyond_the_immediate_range_compile() {
    // y[3e8] lies 2.4 GB into the array, past a 32-bit load offset; the test only checks that
    // the address arithmetic passes cranelift's verifier, since no such array can be allocated.
    let far = 300_000_000;
    let tape = Tape {
        ops: vec![Op::Input(Input::State(far)), Op::Input(Input::Param(0))],
        outputs: vec![Reg(0), Reg(1)],
        tables: Vec::new(),
        n_state: far as usize + 1,
        n_param: 1,
    };
    let jit = verified_jit(&tape);
    assert_eq!(jit.n_state(), far as usize + 1);
}

#[test]
fn min_max_agree_on_signed_zeros_and_nan() {
    let mut arena = Arena::new();
    let x = arena.var(Var::Param(0));
    let y = arena.var(Var::Param(1));
    let roots: Vec<ExprId> = FUNC2S.iter().map(|&f| arena.func2(f, x, y)).collect();
    let tape = Tape::build(&arena, &roots, &TestLayout { n_coord: 0 }, 0, 2);
    let jit = verified_jit(&tape);
    let values = [
        0.0,
        -0.0,
        f64::NAN,
        1.0,
        -1.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for &a in &values {
        for &b in &values {
            assert_backends_agree(&tape, &jit, 0.0, &[], &[a, b], "min/max");
        }
    }
}

#[test]
fn extreme_integer_powers_agree() {
    let mut arena = Arena::new();
    let x = arena.var(Var::Param(0));
    let roots: Vec<ExprId> = POWI_EXPONENTS
        .iter()
        .map(|&n| arena.intern(Node::Powi(x, n)))
        .collect();
    let tape = Tape::build(&arena, &roots, &TestLayout { n_coord: 0 }, 0, 1);
    let jit = verified_jit(&tape);
    let mut interp_out = vec![0.0; roots.len()];
    let interpreter = Interpreter::new(tape.clone()).expect("valid tape");
    for &value in SPECIAL_VALUES
        .iter()
        .chain(&[1.0000001, -0.9999999, 2.0, -2.0])
    {
        assert_backends_agree(&tape, &jit, 0.0, &[], &[value], "powi");
        interpreter.eval(0.0, &[], &[value], &mut interp_out);
        for (&n, &got) in POWI_EXPONENTS.iter().zip(&interp_out) {
            assert!(same_bits(got, eval_powi(value, n)), "powi({value}, {n})");
        }
    }
}

/// `[t, y0, y1, p0]` → outputs computed by hand below.
fn hand_tape() -> Tape {
    use Op::*;
    let r = Reg;
    Tape {
        ops: vec![
            Input(crate::codegen::tape::Input::Time),     // 0: t
            Input(crate::codegen::tape::Input::State(0)), // 1: y0
            Input(crate::codegen::tape::Input::State(1)), // 2: y1
            Input(crate::codegen::tape::Input::Param(0)), // 3: p0
            Const(2.0),                                   // 4
            Mul(r(1), r(2)),                              // 5: y0 y1
            Call1(Func1::Sin, r(3)),                      // 6: sin p0
            Add(r(5), r(6)),                              // 7
            Div(r(0), r(4)),                              // 8: t / 2
            Sub(r(7), r(8)),                              // 9: y0 y1 + sin p0 - t/2
            Powi(r(1), -3),                               // 10: y0^-3
            Call1(Func1::Abs, r(2)),                      // 11
            Call1(Func1::Sqrt, r(11)),                    // 12: sqrt |y1|
            Cmp(CmpOp::Lt, r(1), r(2)),                   // 13: y0 < y1
            Call1(Func1::Exp, r(1)),                      // 14
            Call1(Func1::Log, r(2)),                      // 15
            Select(r(13), r(14), r(15)),                  // 16: y0 < y1 ? exp y0 : ln y1
            Call2(Func2::Atan2, r(1), r(2)),              // 17
            Call2(Func2::Pow, r(12), r(3)),               // 18: sqrt|y1| ^ p0
            Neg(r(0)),                                    // 19
            Call2(Func2::Max, r(19), r(1)),               // 20: max(-t, y0)
            Cmp(CmpOp::Ne, r(1), r(1)),                   // 21: y0 != y0 (true only for NaN)
            Call1(Func1::Sign, r(1)),                     // 22
        ],
        outputs: [9, 10, 12, 16, 17, 18, 20, 21, 22]
            .iter()
            .map(|&i| Reg(i))
            .collect(),
        tables: Vec::new(),
        n_state: 2,
        n_param: 1,
    }
}

/// The tape's values computed directly, with the same math library (`libm`) the tapes use.
fn hand_reference(t: f64, y0: f64, y1: f64, p0: f64) -> [f64; 9] {
    let sqrt_abs_y1 = y1.abs().sqrt();
    let sign = if y0 > 0.0 {
        1.0
    } else if y0 < 0.0 {
        -1.0
    } else if y0.is_nan() {
        f64::NAN
    } else {
        0.0
    };
    [
        y0 * y1 + libm::sin(p0) - t / 2.0,
        1.0 / (y0 * (y0 * y0)),
        sqrt_abs_y1,
        if y0 < y1 {
            libm::exp(y0)
        } else {
            libm::log(y1)
        },
        libm::atan2(y0, y1),
        libm::pow(sqrt_abs_y1, p0),
        if y0.is_nan() { f64::NAN } else { (-t).max(y0) },
        if y0.is_nan() { 1.0 } else { 0.0 },
        sign,
    ]
}

#[test]
fn interpreter_matches_direct_evaluation() {
    let tape = hand_tape();
    let interpreter = Interpreter::new(tape.clone()).expect("valid tape");
    let jit = verified_jit(&tape);
    let points = [
        [0.5, 1.5, -2.0, 0.3],
        [3.0, -0.25, 4.0, 2.5],
        [-1.0, 2.0, 1.0, -0.5],
        [0.0, f64::NAN, 1.0, 1.0],
        [1e300, -0.0, 0.0, f64::INFINITY],
        [f64::NEG_INFINITY, 1e-310, f64::INFINITY, 0.0],
    ];
    let mut out = [0.0; 9];
    for [t, y0, y1, p0] in points {
        interpreter.eval(t, &[y0, y1], &[p0], &mut out);
        let reference = hand_reference(t, y0, y1, p0);
        for (output_idx, (got, want)) in out.iter().zip(&reference).enumerate() {
            assert!(
                same_bits(*got, *want),
                "output {output_idx} at {:?}: got {got:e}, want {want:e}",
                [t, y0, y1, p0]
            );
        }
        assert_backends_agree(&tape, &jit, t, &[y0, y1], &[p0], "hand tape");
    }
    // An independent check of the power: within two roundings of libm's powi.
    interpreter.eval(0.0, &[1.7, 0.0], &[0.0], &mut out);
    let reference = 1.7f64.powi(-3);
    assert!((out[1] - reference).abs() <= 4.0 * f64::EPSILON * reference);
}

fn table_tape(table: TableData) -> Tape {
    Tape {
        ops: vec![
            Op::Input(Input::Param(0)),
            Op::Table(0, Reg(0)),
            Op::TableSlope(0, Reg(0)),
        ],
        outputs: vec![Reg(1), Reg(2)],
        tables: vec![table],
        n_state: 0,
        n_param: 1,
    }
}

#[test]
fn linear_table_matches_hand_values() {
    let table = TableData::new(
        vec![0.0, 1.0, 2.0],
        vec![0.0, 10.0, 40.0],
        TableMethod::Linear,
    );
    let tape = table_tape(table);
    let interpreter = Interpreter::new(tape.clone()).expect("valid tape");
    let jit = verified_jit(&tape);
    // (x, value, slope): interior points of both segments, held ends, and a NaN.
    let cases = [
        (0.5, 5.0, 10.0),
        (1.5, 25.0, 30.0),
        (0.25, 2.5, 10.0),
        (-1.0, 0.0, 0.0),
        (3.0, 40.0, 0.0),
        (f64::INFINITY, 40.0, 0.0),
    ];
    let mut out = [0.0; 2];
    for (x, value, slope) in cases {
        interpreter.eval(0.0, &[], &[x], &mut out);
        assert!((out[0] - value).abs() <= 1e-14, "value at {x}: {}", out[0]);
        assert!((out[1] - slope).abs() <= 1e-14, "slope at {x}: {}", out[1]);
        assert_backends_agree(&tape, &jit, 0.0, &[], &[x], "linear table");
    }
    interpreter.eval(0.0, &[], &[f64::NAN], &mut out);
    assert!(out[0].is_nan() && out[1].is_nan());
}

#[test]
fn cubic_table_reproduces_a_straight_line() {
    // Fritsch–Carlson slopes on collinear data all equal the line's slope, and cubic Hermite
    // interpolation with exact slopes reproduces a line exactly (up to rounding).
    let xs = vec![-1.0, 0.0, 0.5, 2.0, 3.5];
    let ys: Vec<f64> = xs.iter().map(|x| 2.0 * x + 1.0).collect();
    let tape = table_tape(TableData::new(xs, ys, TableMethod::Cubic));
    let interpreter = Interpreter::new(tape.clone()).expect("valid tape");
    let jit = verified_jit(&tape);
    let mut out = [0.0; 2];
    for step in 0..=90 {
        let x = -1.0 + f64::from(step) * 0.05;
        interpreter.eval(0.0, &[], &[x], &mut out);
        assert!(
            (out[0] - (2.0 * x + 1.0)).abs() <= 1e-13,
            "value at {x}: {}",
            out[0]
        );
        assert!((out[1] - 2.0).abs() <= 1e-12, "slope at {x}: {}", out[1]);
        assert_backends_agree(&tape, &jit, 0.0, &[], &[x], "cubic table");
    }
}

#[test]
fn interpreter_reuses_its_registers() {
    let tape = hand_tape();
    let interpreter = Interpreter::new(tape).expect("valid tape");
    let mut registers = Vec::new();
    let mut out = [0.0; 9];
    interpreter.eval_with(&mut registers, 1.0, &[0.5, 0.25], &[0.1], &mut out);
    let (address, capacity) = (registers.as_ptr(), registers.capacity());
    interpreter.eval_with(&mut registers, 2.0, &[0.7, 0.35], &[0.2], &mut out);
    assert_eq!(
        (registers.as_ptr(), registers.capacity()),
        (address, capacity)
    );
    assert_eq!(registers.len(), interpreter.n_registers());
}

fn assert_rejected(tape: Tape, expected: &TapeError) {
    match Interpreter::new(tape.clone()) {
        Err(error) => assert_eq!(&error, expected),
        Ok(_) => panic!("interpreter accepted a tape with {expected}"),
    }
    match jit::compile(&tape) {
        Err(JitError::InvalidTape { tape_idx: 0, error }) => assert_eq!(&error, expected),
        Err(error) => panic!("wrong error {error} for a tape with {expected}"),
        Ok(_) => panic!("jit accepted a tape with {expected}"),
    }
}

#[test]
fn malformed_tapes_are_rejected_by_both_back_ends() {
    let base = || {
        table_tape(TableData::new(
            vec![0.0, 1.0],
            vec![1.0, 2.0],
            TableMethod::Linear,
        ))
    };

    let mut tape = base();
    tape.ops[1] = Op::Table(0, Reg(1));
    assert_rejected(tape, &TapeError::ForwardReference { op_idx: 1, reg: 1 });

    let mut tape = base();
    tape.ops[0] = Op::Input(Input::State(0));
    assert_rejected(
        tape,
        &TapeError::StateOutOfRange {
            op_idx: 0,
            state_idx: 0,
            n_state: 0,
        },
    );

    let mut tape = base();
    tape.ops[0] = Op::Input(Input::Param(7));
    assert_rejected(
        tape,
        &TapeError::ParamOutOfRange {
            op_idx: 0,
            param_idx: 7,
            n_param: 1,
        },
    );

    let mut tape = base();
    tape.ops[2] = Op::TableSlope(3, Reg(0));
    assert_rejected(
        tape,
        &TapeError::UnknownTable {
            op_idx: 2,
            table_idx: 3,
        },
    );

    let mut tape = base();
    tape.outputs.push(Reg(9));
    assert_rejected(
        tape,
        &TapeError::OutputOutOfRange {
            output_idx: 2,
            reg: 9,
        },
    );

    let malformed_tables = [
        (
            vec![0.0],
            vec![1.0],
            TableMethod::Linear,
            "fewer than two points",
        ),
        (
            vec![0.0, 1.0],
            vec![1.0],
            TableMethod::Linear,
            "number of values differs from number of abscissas",
        ),
        (
            vec![0.0, 0.0],
            vec![1.0, 2.0],
            TableMethod::Linear,
            "abscissas are not strictly increasing",
        ),
        (
            vec![0.0, f64::NAN],
            vec![1.0, 2.0],
            TableMethod::Linear,
            "abscissas are not strictly increasing",
        ),
    ];
    for (xs, ys, method, reason) in malformed_tables {
        let table = TableData {
            xs,
            ys,
            slopes: Vec::new(),
            method,
        };
        assert_rejected(
            table_tape(table),
            &TapeError::InvalidTable {
                table_idx: 0,
                reason,
            },
        );
    }
    let mut cubic = TableData::new(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 0.0], TableMethod::Cubic);
    cubic.slopes.pop();
    assert_rejected(
        table_tape(cubic),
        &TapeError::InvalidTable {
            table_idx: 0,
            reason: "number of node slopes differs from number of abscissas",
        },
    );
}

#[test]
fn one_module_serves_several_tapes_and_outlives_its_sources() {
    let mut rng = Rng(42);
    let tapes: Vec<Tape> = (0..4).map(|_| random_tape(&mut rng)).collect();
    let refs: Vec<&Tape> = tapes.iter().collect();
    let mut functions = jit::compile_many(&refs).expect("tapes compile");
    // Dropping some functions must not free code the others still use, and the tables must
    // not depend on the source tapes.
    let kept = functions.remove(2);
    drop(functions);
    let kept_tape = tapes[2].clone();
    drop(tapes);
    for _ in 0..32 {
        let t = random_input(&mut rng);
        let y: Vec<f64> = (0..N_STATE).map(|_| random_input(&mut rng)).collect();
        let p: Vec<f64> = (0..N_PARAM).map(|_| random_input(&mut rng)).collect();
        assert_backends_agree(&kept_tape, &kept, t, &y, &p, "shared module");
    }
}

#[test]
fn compiled_tapes_run_on_many_threads() {
    fn is_send_sync<T: Send + Sync>() {}
    is_send_sync::<JitFunction>();

    let tape = hand_tape();
    let jit = jit::compile(&tape).expect("tape compiles");
    let interpreter = Interpreter::new(tape).expect("valid tape");
    std::thread::scope(|scope| {
        for thread_idx in 0..4 {
            let jit = &jit;
            let interpreter = &interpreter;
            scope.spawn(move || {
                let mut expected = [0.0; 9];
                let mut actual = [0.0; 9];
                for step in 0..1000 {
                    let x = f64::from(thread_idx * 1000 + step) * 1e-3;
                    interpreter.eval(x, &[x, 1.0 - x], &[0.5 * x], &mut expected);
                    jit.call(x, &[x, 1.0 - x], &[0.5 * x], &mut actual);
                    assert!(expected.iter().zip(&actual).all(|(e, a)| same_bits(*e, *a)));
                }
            });
        }
    });
}

/// The JIT computes a sine and cosine of one argument with one `emtm_sincos` call; the
/// interpreter calls `emtm_sin` and `emtm_cos`. They agree only because `libm::sincos` shares
/// their argument reduction and kernels: checked here over every class of input.
#[test]
fn sincos_matches_sin_and_cos_bit_for_bit() {
    use crate::codegen::libm::{emtm_cos, emtm_sin, emtm_sincos};
    let sincos = |x: f64| {
        let mut out = [0.0; 2];
        // SAFETY: `out` holds two f64.
        unsafe { emtm_sincos(x, out.as_mut_ptr()) };
        out
    };
    let mut inputs = vec![
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -f64::MAX,
        std::f64::consts::FRAC_PI_4,
        std::f64::consts::PI,
        1e22,
        2.0_f64.powi(120),
    ];
    // Every binade, both signs, several mantissas; then a dense sweep of the range joint
    // angles live in, across the multiples of π/4 where the reduction switches kernels.
    let mut state = 0x5eed_u64;
    for exponent in -1074..1024 {
        for _ in 0..4 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let mantissa = 1.0 + (state >> 12) as f64 / (1_u64 << 52) as f64;
            let x = mantissa * 2.0_f64.powi(exponent);
            inputs.extend([x, -x]);
        }
    }
    inputs.extend((0..200_000).map(|k| -20.0 + 40.0 * f64::from(k) / 200_000.0));
    for x in inputs {
        let [sine, cosine] = sincos(x);
        assert!(
            same_bits(sine, emtm_sin(x)) && same_bits(cosine, emtm_cos(x)),
            "sincos({x:e}) = ({sine:e}, {cosine:e}), sin, cos = ({:e}, {:e})",
            emtm_sin(x),
            emtm_cos(x)
        );
    }
}

/// A tape needing both `sin` and `cos` of some arguments (and only one of another) gives the
/// same bits on the JIT, which pairs them, as on the interpreter, which does not.
#[test]
fn paired_sine_and_cosine_agree_between_back_ends() {
    let ops = vec![
        Op::Input(Input::State(0)),
        Op::Input(Input::State(1)),
        Op::Call1(Func1::Cos, Reg(0)),
        Op::Call1(Func1::Sin, Reg(1)),
        Op::Call1(Func1::Sin, Reg(0)),
        Op::Add(Reg(0), Reg(1)),
        Op::Call1(Func1::Sin, Reg(5)),
        Op::Call1(Func1::Cos, Reg(5)),
        Op::Mul(Reg(2), Reg(4)),
    ];
    let tape = Tape {
        outputs: (2..ops.len() as u32).map(Reg).collect(),
        ops,
        tables: Vec::new(),
        n_state: 2,
        n_param: 0,
    };
    let jit = verified_jit(&tape);
    let values = [
        0.0,
        -0.0,
        0.7,
        -2.5,
        1e300,
        5e-324,
        f64::NAN,
        f64::INFINITY,
        std::f64::consts::PI,
    ];
    for &a in &values {
        for &b in &values {
            assert_backends_agree(&tape, &jit, 0.0, &[a, b], &[], "paired sin/cos");
        }
    }
}
