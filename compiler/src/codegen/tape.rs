//! The straight-line program both back ends execute.
//!
//! A [`Tape`] is the reachable part of the expression DAG for a set of roots, in topological
//! order, with every leaf mapped to where it is read from at run time. The JIT (`jit.rs`) turns
//! it into machine code and the interpreter (`interp.rs`) walks it; both implement exactly the
//! semantics documented on [`Op`], so they agree bit for bit.
//!
//! Calling convention of a compiled tape: `fn(t: f64, y: *const f64, p: *const f64, out: *mut f64)`
//! — `y` is the solver state, `p` the parameter vector, `out` receives one value per root.

use crate::symbolic::expr::{Arena, CmpOp, ExprId, Func1, Func2, Node, TableData, Var};

/// An instruction's result, by instruction index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Reg(pub u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Input {
    Time,
    /// `y[i]`
    State(u32),
    /// `p[j]`
    Param(u32),
}

/// One instruction. Semantics (IEEE-754 binary64 throughout):
/// - `Add/Sub/Mul/Div/Neg`: the correctly rounded operation.
/// - `Powi(a, n)`: [`crate::symbolic::expr::eval_powi`] — repeated squaring in that order,
///   reciprocal last for negative `n`.
/// - `Call1/Call2`: [`crate::symbolic::expr::eval_func1`] / `eval_func2`; `Sqrt`, `Abs` may be
///   emitted inline (they are correctly rounded / exact), the rest call the registered Rust
///   functions so both back ends use the same libm.
/// - `Cmp`: 1.0 if the comparison holds else 0.0 (NaN compares false, except `Ne`).
/// - `Select(c, a, b)`: `a` if `c != 0.0` else `b` (both operands are computed).
/// - `Table(t, x)` / `TableSlope(t, x)`: `TableData::eval` / `TableData::slope` of table `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    Const(f64),
    Input(Input),
    Add(Reg, Reg),
    Sub(Reg, Reg),
    Mul(Reg, Reg),
    Div(Reg, Reg),
    Neg(Reg),
    Powi(Reg, i32),
    Call1(Func1, Reg),
    Call2(Func2, Reg, Reg),
    Cmp(CmpOp, Reg, Reg),
    Select(Reg, Reg, Reg),
    Table(u32, Reg),
    TableSlope(u32, Reg),
}

#[derive(Clone, Debug)]
pub struct Tape {
    pub ops: Vec<Op>,
    /// `out[k]` receives the value of `outputs[k]`.
    pub outputs: Vec<Reg>,
    pub tables: Vec<TableData>,
    /// Length the `y` array must have.
    pub n_state: usize,
    /// Length the `p` array must have.
    pub n_param: usize,
}

/// Where each symbolic leaf is read from.
pub trait VarLayout {
    fn input(&self, var: Var) -> Input;
}

impl Tape {
    /// Linearize the DAG under `roots`. Ids are topological, so reachable nodes in id order are
    /// a valid schedule; `a + (-b)` is emitted as a subtraction.
    pub fn build(
        arena: &Arena,
        roots: &[ExprId],
        layout: &dyn VarLayout,
        n_state: usize,
        n_param: usize,
    ) -> Tape {
        let order = arena.reachable(roots);
        let mut reg_of: Vec<u32> = vec![u32::MAX; arena.len()];
        let mut ops: Vec<Op> = Vec::with_capacity(order.len());
        let r = |reg_of: &Vec<u32>, id: ExprId| Reg(reg_of[id.index()]);
        for &id in &order {
            let op = match arena.node(id) {
                Node::Const(bits) => Op::Const(f64::from_bits(bits)),
                Node::Var(var) => Op::Input(layout.input(var)),
                Node::Add(a, b) => match (arena.node(a), arena.node(b)) {
                    (_, Node::Neg(nb)) if reg_of[nb.index()] != u32::MAX => {
                        Op::Sub(r(&reg_of, a), r(&reg_of, nb))
                    }
                    (Node::Neg(na), _) if reg_of[na.index()] != u32::MAX => {
                        Op::Sub(r(&reg_of, b), r(&reg_of, na))
                    }
                    _ => Op::Add(r(&reg_of, a), r(&reg_of, b)),
                },
                Node::Mul(a, b) => Op::Mul(r(&reg_of, a), r(&reg_of, b)),
                Node::Neg(a) => Op::Neg(r(&reg_of, a)),
                Node::Div(a, b) => Op::Div(r(&reg_of, a), r(&reg_of, b)),
                Node::Powi(a, n) => Op::Powi(r(&reg_of, a), n),
                Node::Func1(f, a) => Op::Call1(f, r(&reg_of, a)),
                Node::Func2(f, a, b) => Op::Call2(f, r(&reg_of, a), r(&reg_of, b)),
                Node::Cmp(c, a, b) => Op::Cmp(c, r(&reg_of, a), r(&reg_of, b)),
                Node::Select(c, a, b) => Op::Select(r(&reg_of, c), r(&reg_of, a), r(&reg_of, b)),
                Node::Table(t, a) => Op::Table(t.0, r(&reg_of, a)),
                Node::TableSlope(t, a) => Op::TableSlope(t.0, r(&reg_of, a)),
            };
            reg_of[id.index()] = ops.len() as u32;
            ops.push(op);
        }
        let outputs = roots.iter().map(|&id| r(&reg_of, id)).collect();
        let mut tape = Tape {
            ops,
            outputs,
            tables: arena.tables.clone(),
            n_state,
            n_param,
        };
        tape.remove_dead();
        tape
    }

    /// Drop instructions no output needs (a `Neg` folded into a `Sub`, for instance).
    fn remove_dead(&mut self) {
        let mut live = vec![false; self.ops.len()];
        for out in &self.outputs {
            live[out.0 as usize] = true;
        }
        for i in (0..self.ops.len()).rev() {
            if !live[i] {
                continue;
            }
            for arg in operands(&self.ops[i]) {
                live[arg.0 as usize] = true;
            }
        }
        let mut new_index = vec![u32::MAX; self.ops.len()];
        let mut ops = Vec::with_capacity(self.ops.len());
        for (i, op) in self.ops.iter().enumerate() {
            if live[i] {
                new_index[i] = ops.len() as u32;
                ops.push(map_regs(*op, |r| Reg(new_index[r.0 as usize])));
            }
        }
        self.outputs = self
            .outputs
            .iter()
            .map(|r| Reg(new_index[r.0 as usize]))
            .collect();
        self.ops = ops;
    }
}

/// The registers an instruction reads.
pub fn operands(op: &Op) -> impl Iterator<Item = Reg> {
    let (a, b, c) = match *op {
        Op::Const(_) | Op::Input(_) => (None, None, None),
        Op::Neg(a) | Op::Powi(a, _) | Op::Call1(_, a) | Op::Table(_, a) | Op::TableSlope(_, a) => {
            (Some(a), None, None)
        }
        Op::Add(a, b)
        | Op::Sub(a, b)
        | Op::Mul(a, b)
        | Op::Div(a, b)
        | Op::Call2(_, a, b)
        | Op::Cmp(_, a, b) => (Some(a), Some(b), None),
        Op::Select(x, a, b) => (Some(x), Some(a), Some(b)),
    };
    a.into_iter().chain(b).chain(c)
}

fn map_regs(op: Op, f: impl Fn(Reg) -> Reg) -> Op {
    match op {
        Op::Const(_) | Op::Input(_) => op,
        Op::Add(a, b) => Op::Add(f(a), f(b)),
        Op::Sub(a, b) => Op::Sub(f(a), f(b)),
        Op::Mul(a, b) => Op::Mul(f(a), f(b)),
        Op::Div(a, b) => Op::Div(f(a), f(b)),
        Op::Neg(a) => Op::Neg(f(a)),
        Op::Powi(a, n) => Op::Powi(f(a), n),
        Op::Call1(g, a) => Op::Call1(g, f(a)),
        Op::Call2(g, a, b) => Op::Call2(g, f(a), f(b)),
        Op::Cmp(c, a, b) => Op::Cmp(c, f(a), f(b)),
        Op::Select(x, a, b) => Op::Select(f(x), f(a), f(b)),
        Op::Table(t, a) => Op::Table(t, f(a)),
        Op::TableSlope(t, a) => Op::TableSlope(t, f(a)),
    }
}
