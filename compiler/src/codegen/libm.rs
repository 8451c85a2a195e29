//! The math functions compiled tapes call, as plain `extern "C"` symbols.
//!
//! Both back ends must produce the same bits for every input. Arithmetic, `sqrt` and `abs` are
//! correctly rounded, so they can be emitted inline; libm's transcendental functions and
//! `min`/`max` (whose treatment of signed zeros Rust leaves unspecified, and which cranelift's
//! `fmin`/`fmax` resolve differently) must come from exactly one machine-code definition: the
//! shims below. The JIT registers them by name with `JITBuilder::symbol` and the interpreter
//! calls the very same functions, so the two cannot drift apart even where the optimiser would
//! compile an inlined copy differently. `#[inline(never)]` keeps that one copy.
//!
//! Every shim forwards to the single definition of the function's value in
//! [`crate::symbolic::expr`] (`eval_func1`, `eval_func2`, `TableData::eval`/`slope`), which
//! constant folding uses as well. The one exception is [`emtm_sincos`], the JIT's fused sine
//! and cosine, which calls the same `libm` crate's `sincos`; a test checks it against
//! [`emtm_sin`] and [`emtm_cos`] bit for bit over every binade. The table shims exist for the JIT only: table look-ups are
//! plain IEEE arithmetic, which Rust never contracts or reorders, so the interpreter can call
//! `TableData` directly and still match.

use crate::symbolic::expr::{Func1, Func2, TableData, eval_func1, eval_func2};

/// A shim for a one-argument function.
pub type Func1Shim = extern "C" fn(f64) -> f64;
/// A shim for a two-argument function.
pub type Func2Shim = extern "C" fn(f64, f64) -> f64;
/// A shim for a table look-up; the first argument points at the table.
pub type TableShim = unsafe extern "C" fn(*const TableData, f64) -> f64;

macro_rules! func1_shims {
    ($($name:ident => $func:ident),* $(,)?) => {
        $(
            #[inline(never)]
            pub extern "C" fn $name(x: f64) -> f64 {
                eval_func1(Func1::$func, x)
            }
        )*
    };
}

func1_shims! {
    emtm_sin => Sin,
    emtm_cos => Cos,
    emtm_tan => Tan,
    emtm_asin => Asin,
    emtm_acos => Acos,
    emtm_atan => Atan,
    emtm_sinh => Sinh,
    emtm_cosh => Cosh,
    emtm_tanh => Tanh,
    emtm_exp => Exp,
    emtm_log => Log,
    emtm_sqrt => Sqrt,
    emtm_cbrt => Cbrt,
    emtm_abs => Abs,
    emtm_sign => Sign,
}

macro_rules! func2_shims {
    ($($name:ident => $func:ident),* $(,)?) => {
        $(
            #[inline(never)]
            pub extern "C" fn $name(x: f64, y: f64) -> f64 {
                eval_func2(Func2::$func, x, y)
            }
        )*
    };
}

func2_shims! {
    emtm_atan2 => Atan2,
    emtm_min => Min,
    emtm_max => Max,
    emtm_pow => Pow,
}

/// Symbol of [`emtm_sincos`].
pub const SINCOS_SYMBOL: &str = "emtm_sincos";

/// The shape of [`emtm_sincos`].
pub type SinCosShim = unsafe extern "C" fn(f64, *mut f64);

/// `sin x` into `out[0]` and `cos x` into `out[1]`, with one argument reduction: the JIT calls
/// this where a tape needs both (every revolute joint's rotation does). `libm::sincos` runs the
/// same reduction and kernels as `libm::sin` and `libm::cos`, so the values are those of
/// [`emtm_sin`] and [`emtm_cos`] bit for bit (a test checks it), and the interpreter, which
/// calls those two, still agrees.
///
/// # Safety
///
/// `out` must point at two writable `f64`s.
#[inline(never)]
pub unsafe extern "C" fn emtm_sincos(x: f64, out: *mut f64) {
    let (sine, cosine) = libm::sincos(x);
    // SAFETY: by the contract above.
    unsafe {
        out.write(sine);
        out.add(1).write(cosine);
    }
}

/// `TableData::eval` of the table behind `table`.
///
/// # Safety
///
/// `table` must point at a live `TableData` that satisfies the invariants
/// [`crate::codegen::interp::verify`] checks (at least two points, as many values as abscissas,
/// node slopes for the cubic method); otherwise the look-up indexes out of bounds.
#[inline(never)]
pub unsafe extern "C" fn emtm_table_eval(table: *const TableData, x: f64) -> f64 {
    // SAFETY: the caller guarantees `table` points at a live, verified table.
    let table = unsafe { &*table };
    table.eval(x)
}

/// `TableData::slope` of the table behind `table`.
///
/// # Safety
///
/// As for [`emtm_table_eval`].
#[inline(never)]
pub unsafe extern "C" fn emtm_table_slope(table: *const TableData, x: f64) -> f64 {
    // SAFETY: the caller guarantees `table` points at a live, verified table.
    let table = unsafe { &*table };
    table.slope(x)
}

/// The symbol name and shim of a one-argument function.
pub fn func1_shim(func: Func1) -> (&'static str, Func1Shim) {
    match func {
        Func1::Sin => ("emtm_sin", emtm_sin),
        Func1::Cos => ("emtm_cos", emtm_cos),
        Func1::Tan => ("emtm_tan", emtm_tan),
        Func1::Asin => ("emtm_asin", emtm_asin),
        Func1::Acos => ("emtm_acos", emtm_acos),
        Func1::Atan => ("emtm_atan", emtm_atan),
        Func1::Sinh => ("emtm_sinh", emtm_sinh),
        Func1::Cosh => ("emtm_cosh", emtm_cosh),
        Func1::Tanh => ("emtm_tanh", emtm_tanh),
        Func1::Exp => ("emtm_exp", emtm_exp),
        Func1::Log => ("emtm_log", emtm_log),
        Func1::Sqrt => ("emtm_sqrt", emtm_sqrt),
        Func1::Cbrt => ("emtm_cbrt", emtm_cbrt),
        Func1::Abs => ("emtm_abs", emtm_abs),
        Func1::Sign => ("emtm_sign", emtm_sign),
    }
}

/// The symbol name and shim of a two-argument function.
pub fn func2_shim(func: Func2) -> (&'static str, Func2Shim) {
    match func {
        Func2::Atan2 => ("emtm_atan2", emtm_atan2),
        Func2::Min => ("emtm_min", emtm_min),
        Func2::Max => ("emtm_max", emtm_max),
        Func2::Pow => ("emtm_pow", emtm_pow),
    }
}

/// Symbol name of the table-value shim.
pub const TABLE_EVAL_SYMBOL: &str = "emtm_table_eval";
/// Symbol name of the table-slope shim.
pub const TABLE_SLOPE_SYMBOL: &str = "emtm_table_slope";
