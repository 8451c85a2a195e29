//! Reference interpreter over a tape, and the tape checks both back ends rely on.
//!
//! The interpreter is the executable definition of [`Op`]'s semantics: one `f64` register per
//! instruction, evaluated in order. It is what the JIT is tested against, what runs where no JIT
//! is available, and what a debugger can single-step. Speed is secondary to being obviously
//! right, but it still does not allocate per call.
//!
//! [`verify`] is the gate in front of both back ends: a [`Tape`] is plain data with public
//! fields, and an out-of-range register or a malformed table would otherwise become an index
//! panic here or undefined behaviour in machine code. Everything it checks:
//! - every operand refers to an earlier instruction (the tape is in topological order);
//! - every output refers to an instruction;
//! - `Input::State(i)` has `i < n_state` and `Input::Param(j)` has `j < n_param`;
//! - every table index is in range;
//! - every table has at least two points, strictly increasing abscissas, as many values as
//!   abscissas, and (cubic method) one node slope per point.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::fmt;

use crate::codegen::libm;
use crate::codegen::tape::{Input, Op, Reg, Tape, operands};
use crate::symbolic::expr::{TableData, TableMethod, eval_cmp, eval_powi};

/// Why a tape cannot be executed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TapeError {
    /// Instruction `op_idx` reads register `reg`, which is not computed before it.
    ForwardReference { op_idx: usize, reg: u32 },
    /// Output `output_idx` names register `reg`, which does not exist.
    OutputOutOfRange { output_idx: usize, reg: u32 },
    /// Instruction `op_idx` reads `y[state_idx]` but the tape declares `n_state` states.
    StateOutOfRange {
        op_idx: usize,
        state_idx: u32,
        n_state: usize,
    },
    /// Instruction `op_idx` reads `p[param_idx]` but the tape declares `n_param` parameters.
    ParamOutOfRange {
        op_idx: usize,
        param_idx: u32,
        n_param: usize,
    },
    /// Instruction `op_idx` uses table `table_idx`, which the tape does not carry.
    UnknownTable { op_idx: usize, table_idx: u32 },
    /// Table `table_idx` is malformed.
    InvalidTable {
        table_idx: usize,
        reason: &'static str,
    },
}

impl fmt::Display for TapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TapeError::ForwardReference { op_idx, reg } => write!(
                f,
                "instruction {op_idx} reads register {reg}, which is not computed before it"
            ),
            TapeError::OutputOutOfRange { output_idx, reg } => {
                write!(f, "output {output_idx} names missing register {reg}")
            }
            TapeError::StateOutOfRange {
                op_idx,
                state_idx,
                n_state,
            } => write!(
                f,
                "instruction {op_idx} reads state {state_idx} of a tape with {n_state} states"
            ),
            TapeError::ParamOutOfRange {
                op_idx,
                param_idx,
                n_param,
            } => write!(
                f,
                "instruction {op_idx} reads parameter {param_idx} of a tape with {n_param} parameters"
            ),
            TapeError::UnknownTable { op_idx, table_idx } => {
                write!(f, "instruction {op_idx} uses missing table {table_idx}")
            }
            TapeError::InvalidTable { table_idx, reason } => {
                write!(f, "table {table_idx} is malformed: {reason}")
            }
        }
    }
}

impl std::error::Error for TapeError {}

/// Check everything listed in the module doc; on success both back ends can run the tape
/// without any further bounds checks on registers, inputs or tables.
pub fn verify(tape: &Tape) -> Result<(), TapeError> {
    for (table_idx, table) in tape.tables.iter().enumerate() {
        verify_table(table).map_err(|reason| TapeError::InvalidTable { table_idx, reason })?;
    }
    for (op_idx, op) in tape.ops.iter().enumerate() {
        for reg in operands(op) {
            if reg.0 as usize >= op_idx {
                return Err(TapeError::ForwardReference { op_idx, reg: reg.0 });
            }
        }
        match *op {
            Op::Input(Input::State(state_idx)) if state_idx as usize >= tape.n_state => {
                return Err(TapeError::StateOutOfRange {
                    op_idx,
                    state_idx,
                    n_state: tape.n_state,
                });
            }
            Op::Input(Input::Param(param_idx)) if param_idx as usize >= tape.n_param => {
                return Err(TapeError::ParamOutOfRange {
                    op_idx,
                    param_idx,
                    n_param: tape.n_param,
                });
            }
            Op::Table(table_idx, _) | Op::TableSlope(table_idx, _)
                if table_idx as usize >= tape.tables.len() =>
            {
                return Err(TapeError::UnknownTable { op_idx, table_idx });
            }
            _ => {}
        }
    }
    for (output_idx, reg) in tape.outputs.iter().enumerate() {
        if reg.0 as usize >= tape.ops.len() {
            return Err(TapeError::OutputOutOfRange {
                output_idx,
                reg: reg.0,
            });
        }
    }
    Ok(())
}

fn verify_table(table: &TableData) -> Result<(), &'static str> {
    if table.xs.len() < 2 {
        return Err("fewer than two points");
    }
    if table.ys.len() != table.xs.len() {
        return Err("number of values differs from number of abscissas");
    }
    if table.method == TableMethod::Cubic && table.slopes.len() != table.xs.len() {
        return Err("number of node slopes differs from number of abscissas");
    }
    // Anything but "less" fails, so a NaN abscissa is rejected too.
    if table
        .xs
        .windows(2)
        .any(|pair| pair[0].partial_cmp(&pair[1]) != Some(Ordering::Less))
    {
        return Err("abscissas are not strictly increasing");
    }
    Ok(())
}

/// Evaluates a verified tape one instruction at a time.
#[derive(Clone, Debug)]
pub struct Interpreter {
    tape: Tape,
}

impl Interpreter {
    /// Take ownership of `tape` after [`verify`]ing it.
    pub fn new(tape: Tape) -> Result<Interpreter, TapeError> {
        verify(&tape)?;
        Ok(Interpreter { tape })
    }

    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Number of `f64` registers one evaluation needs.
    pub fn n_registers(&self) -> usize {
        self.tape.ops.len()
    }

    /// Evaluate into `out`, using `registers` as scratch space. `registers` grows to
    /// [`Interpreter::n_registers`] on the first call and is reused afterwards, so repeated
    /// calls do not allocate.
    ///
    /// # Panics
    ///
    /// If `y`, `p` or `out` do not have the lengths the tape declares (a caller bug).
    pub fn eval_with(
        &self,
        registers: &mut Vec<f64>,
        t: f64,
        y: &[f64],
        p: &[f64],
        out: &mut [f64],
    ) {
        let tape = &self.tape;
        assert_eq!(y.len(), tape.n_state, "state vector length");
        assert_eq!(p.len(), tape.n_param, "parameter vector length");
        assert_eq!(out.len(), tape.outputs.len(), "output vector length");
        registers.clear();
        registers.reserve(tape.ops.len());
        for op in &tape.ops {
            // `verify` guarantees every operand index is below `registers.len()` here.
            let r = |reg: Reg| registers[reg.0 as usize];
            let value = match *op {
                Op::Const(value) => value,
                Op::Input(Input::Time) => t,
                Op::Input(Input::State(state_idx)) => y[state_idx as usize],
                Op::Input(Input::Param(param_idx)) => p[param_idx as usize],
                Op::Add(a, b) => r(a) + r(b),
                Op::Sub(a, b) => r(a) - r(b),
                Op::Mul(a, b) => r(a) * r(b),
                Op::Div(a, b) => r(a) / r(b),
                Op::Neg(a) => -r(a),
                Op::Powi(a, n) => eval_powi(r(a), n),
                Op::Call1(func, a) => (libm::func1_shim(func).1)(r(a)),
                Op::Call2(func, a, b) => (libm::func2_shim(func).1)(r(a), r(b)),
                Op::Cmp(cmp, a, b) => {
                    if eval_cmp(cmp, r(a), r(b)) {
                        1.0
                    } else {
                        0.0
                    }
                }
                Op::Select(cond, a, b) => {
                    if r(cond) != 0.0 {
                        r(a)
                    } else {
                        r(b)
                    }
                }
                Op::Table(table_idx, a) => tape.tables[table_idx as usize].eval(r(a)),
                Op::TableSlope(table_idx, a) => tape.tables[table_idx as usize].slope(r(a)),
            };
            registers.push(value);
        }
        for (slot, reg) in out.iter_mut().zip(&tape.outputs) {
            *slot = registers[reg.0 as usize];
        }
    }

    /// [`Interpreter::eval_with`] with a per-thread scratch buffer, so that callers holding only
    /// `&self` do not allocate per call either (the buffer grows to the largest tape the thread
    /// has run and stays).
    pub fn eval(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        SCRATCH.with(|scratch| match scratch.try_borrow_mut() {
            Ok(mut registers) => self.eval_with(&mut registers, t, y, p, out),
            // Evaluation never calls back into user code, so the buffer cannot be in use; a
            // fresh one keeps this correct even if that ever changes.
            Err(_) => self.eval_with(&mut Vec::new(), t, y, p, out),
        });
    }
}

thread_local! {
    static SCRATCH: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}
