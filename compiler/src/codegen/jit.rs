//! Cranelift JIT of a tape: the hot path every solver step goes through.
//!
//! A [`Tape`] becomes one straight-line function with the calling convention documented in
//! `tape.rs`. Every tape register is one SSA value (no variables, no stack slots): inputs are
//! loads from `y`/`p`, arithmetic, `sqrt` and `abs` are inline, integer powers are expanded into
//! the multiplication sequence of [`eval_powi`](crate::symbolic::expr::eval_powi), comparisons
//! and selects are `fcmp` + `select`, and everything else calls the shims in `libm.rs`, which are
//! registered by name so the generated code never depends on what the process happens to link.
//! The interpreter calls the same shims, which is why the two back ends agree bit for bit.
//!
//! `fmin`/`fmax` are deliberately not used for `Min`/`Max`: cranelift orders `-0.0` below `0.0`
//! while Rust's `f64::min` leaves that case unspecified (and, measured, returns `0.0` for
//! `min(0.0, -0.0)`), so only a call to the one shim keeps the back ends identical.
//!
//! Input loads are marked read-only and movable: by [`RawTapeFn`]'s contract `out` overlaps
//! neither input, so cranelift may fold each load into its first use instead of keeping every
//! input live (and spilled across shim calls) from the top of the function. Outputs are stored
//! as soon as they are computed, for the same reason.
//!
//! On x86-64 with AVX every entry point is a three-instruction trampoline, `vzeroupper` and a
//! jump to the function (see [`UPPER_STATE_TRAMPOLINE`]). Cranelift writes its spills, reloads
//! and register moves of floats with legacy-SSE instructions (`movdqu`, `movaps`) between VEX
//! arithmetic (`vaddsd`, `vmulsd`), and legacy-SSE code run while the upper halves of the
//! YMM/ZMM registers are dirty pays the SSE/AVX transition penalty on every such instruction.
//! Whether they are dirty depends on the caller, not on the tape: the AVX-512 kernels of the
//! mass-matrix check leave them dirty on models of 33 coordinates or more, and a planar chain of
//! 33 links then ran 300 times slower than one of 32 (6.5 ms per evaluation instead of 22 µs,
//! 45 times slower than the interpreter); any model compiled after dirty code slowed down alike.
//! Clearing the state on entry costs a few cycles and makes the code's speed its own.
//!
//! All cranelift code of the compiler lives in this file.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::sync::Arc;

use cranelift_codegen::binemit::Reloc;
use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::immediates::Ieee64;
use cranelift_codegen::ir::{
    AbiParam, FuncRef, Function, Inst, InstBuilder, MemFlagsData, Signature, StackSlot,
    StackSlotData, StackSlotKind, Type, UserFuncName, Value, types,
};
use cranelift_codegen::isa::TargetIsa;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{
    FuncId, Linkage, Module, ModuleReloc, ModuleRelocTarget, default_libcall_names,
};

use crate::codegen::interp::{TapeError, verify};
use crate::codegen::libm;
use crate::codegen::tape::{Input, Op, Tape};
use crate::symbolic::expr::{CmpOp, Func1, TableData};

/// The machine-level signature of a compiled tape: `(t, y, p, out)`.
///
/// # Safety
///
/// Calling it requires that `y` points at `n_state` readable `f64`s, `p` at `n_param`, `out` at
/// one writable `f64` per output, that `out` overlaps neither `y` nor `p`, and that the
/// [`JitFunction`] it came from (or a clone of it) is still alive.
pub type RawTapeFn = unsafe extern "C" fn(f64, *const f64, *const f64, *mut f64);

/// Options of the JIT.
#[derive(Clone, Debug)]
pub struct JitConfig {
    /// Run cranelift's IR verifier on every function: catches code generation bugs at the cost
    /// of some compile time.
    pub verify_ir: bool,
    /// Modules whose largest tape has more instructions than this use cranelift's single-pass
    /// register allocator instead of the backtracking one. Backtracking code is about 5% faster
    /// on a crane mass matrix, but its cost grows faster than linearly (measured: 0.3 ms for
    /// 64 instructions, 3 ms for 700, 75 ms for 7000, against 0.13, 0.9 and 9 ms single-pass).
    pub single_pass_regalloc_above: usize,
}

impl JitConfig {
    /// The verifier runs in debug builds only; backtracking allocation up to 1000 instructions,
    /// which keeps any one compilation within a few milliseconds.
    pub fn standard() -> JitConfig {
        JitConfig {
            verify_ir: cfg!(debug_assertions),
            single_pass_regalloc_above: 1000,
        }
    }
}

/// Why a tape could not be compiled.
#[derive(Debug)]
pub enum JitError {
    /// Cranelift cannot generate code for this machine.
    UnsupportedHost(String),
    /// A cranelift setting was rejected.
    Settings(String),
    /// Tape `tape_idx` failed [`verify`].
    InvalidTape { tape_idx: usize, error: TapeError },
    /// Cranelift failed to compile or link the module.
    Codegen(String),
}

impl fmt::Display for JitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            JitError::UnsupportedHost(message) => {
                write!(f, "the JIT does not support this machine: {message}")
            }
            JitError::Settings(message) => write!(f, "invalid JIT setting: {message}"),
            JitError::InvalidTape { tape_idx, error } => {
                write!(f, "tape {tape_idx} cannot be compiled: {error}")
            }
            JitError::Codegen(message) => write!(f, "code generation failed: {message}"),
        }
    }
}

impl std::error::Error for JitError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            JitError::InvalidTape { error, .. } => Some(error),
            JitError::UnsupportedHost(_) | JitError::Settings(_) | JitError::Codegen(_) => None,
        }
    }
}

/// A compiled tape. Cloning is cheap and shares the machine code.
#[derive(Clone)]
pub struct JitFunction {
    /// Keeps the code (and the tables it reads) alive; never read.
    #[expect(dead_code, reason = "held for its destructor")]
    code: Arc<CodeMemory>,
    entry: RawTapeFn,
    n_state: usize,
    n_param: usize,
    n_outputs: usize,
}

impl fmt::Debug for JitFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("JitFunction")
            .field("entry", &(self.entry as *const u8))
            .field("n_state", &self.n_state)
            .field("n_param", &self.n_param)
            .field("n_outputs", &self.n_outputs)
            .finish_non_exhaustive()
    }
}

impl JitFunction {
    /// Evaluate the tape at `(t, y, p)` into `out`.
    ///
    /// # Panics
    ///
    /// If `y`, `p` or `out` do not have the lengths the tape declares (a caller bug; the check
    /// is three comparisons, negligible next to the call).
    pub fn call(&self, t: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        assert_eq!(y.len(), self.n_state, "state vector length");
        assert_eq!(p.len(), self.n_param, "parameter vector length");
        assert_eq!(out.len(), self.n_outputs, "output vector length");
        // SAFETY: the lengths match what the code reads and writes, `out` is a unique borrow so
        // it overlaps neither input, and `self` keeps the code alive for the call.
        unsafe { (self.entry)(t, y.as_ptr(), p.as_ptr(), out.as_mut_ptr()) }
    }

    /// The entry point, for callers that check lengths once outside a hot loop. See
    /// [`RawTapeFn`] for what a call must guarantee; in particular the pointer dangles once
    /// every clone of this `JitFunction` is dropped.
    pub fn raw(&self) -> RawTapeFn {
        self.entry
    }

    pub fn n_state(&self) -> usize {
        self.n_state
    }

    pub fn n_param(&self) -> usize {
        self.n_param
    }

    pub fn n_outputs(&self) -> usize {
        self.n_outputs
    }
}

/// Compile one tape with [`JitConfig::standard`].
pub fn compile(tape: &Tape) -> Result<JitFunction, JitError> {
    let mut functions = compile_many_with(&[tape], &JitConfig::standard())?;
    Ok(functions.pop().expect("invariant: one function per tape"))
}

/// Compile several tapes into one module (one code allocation, one set of symbols), in order.
pub fn compile_many(tapes: &[&Tape]) -> Result<Vec<JitFunction>, JitError> {
    compile_many_with(tapes, &JitConfig::standard())
}

/// [`compile_many`] with explicit options.
pub fn compile_many_with(
    tapes: &[&Tape],
    config: &JitConfig,
) -> Result<Vec<JitFunction>, JitError> {
    for (tape_idx, tape) in tapes.iter().enumerate() {
        verify(tape).map_err(|error| JitError::InvalidTape { tape_idx, error })?;
    }
    let (module, clear_upper_state) = new_module(tapes, config)?;
    // The tables move to the heap before any code embeds their addresses; a boxed slice's
    // elements never move again, and `CodeMemory` keeps them alive as long as the code.
    let tables: Vec<Box<[TableData]>> = tapes
        .iter()
        .map(|tape| tape.tables.clone().into_boxed_slice())
        .collect();
    // From here on, dropping `code` on an error path frees whatever was already emitted.
    let mut code = CodeMemory {
        module: Some(module),
        tables,
    };
    let module = code
        .module
        .as_mut()
        .expect("invariant: the module is only taken on drop");

    let mut entry_signature = module.make_signature();
    let pointer_type = module.target_config().pointer_type();
    entry_signature.params.push(AbiParam::new(types::F64));
    for _ in 0..3 {
        entry_signature.params.push(AbiParam::new(pointer_type));
    }
    let mut imports = Imports::new();
    let mut context = module.make_context();
    let mut builder_context = FunctionBuilderContext::new();
    let mut func_ids = Vec::with_capacity(tapes.len());
    for (tape, tables) in tapes.iter().zip(&code.tables) {
        let func_id = module
            .declare_anonymous_function(&entry_signature)
            .map_err(|error| JitError::Codegen(error.to_string()))?;
        context.func.signature = entry_signature.clone();
        context.func.name = UserFuncName::user(0, func_id.as_u32());
        translate(
            tape,
            tables,
            module,
            &mut imports,
            &mut context.func,
            &mut builder_context,
            pointer_type,
        )?;
        module
            .define_function(func_id, &mut context)
            .map_err(|error| JitError::Codegen(error.to_string()))?;
        module.clear_context(&mut context);
        let entry_id = if clear_upper_state {
            define_upper_state_trampoline(module, &entry_signature, func_id)?
        } else {
            func_id
        };
        func_ids.push(entry_id);
    }
    module
        .finalize_definitions()
        .map_err(|error| JitError::Codegen(error.to_string()))?;
    let entries: Vec<RawTapeFn> = func_ids
        .iter()
        .map(|&func_id| {
            let address = module.get_finalized_function(func_id);
            // SAFETY: the function was defined with exactly the `RawTapeFn` signature (one
            // `f64` and three pointers, no results, the platform's C calling convention).
            unsafe { std::mem::transmute::<*const u8, RawTapeFn>(address) }
        })
        .collect();

    let code = Arc::new(code);
    Ok(tapes
        .iter()
        .zip(entries)
        .map(|(tape, entry)| JitFunction {
            code: Arc::clone(&code),
            entry,
            n_state: tape.n_state,
            n_param: tape.n_param,
            n_outputs: tape.outputs.len(),
        })
        .collect())
}

/// Owns the executable memory and the tables the code points at.
struct CodeMemory {
    /// `Some` until drop.
    module: Option<JITModule>,
    /// Kept alive, and never touched again, because the code embeds their addresses.
    tables: Vec<Box<[TableData]>>,
}

impl Drop for CodeMemory {
    fn drop(&mut self) {
        if let Some(module) = self.module.take() {
            // SAFETY: every entry point is reachable only through a `JitFunction`, each of which
            // holds an `Arc` to this `CodeMemory`; it is being dropped, so none is left and no
            // call can be running. `raw()` callers are bound by `RawTapeFn`'s contract.
            unsafe { module.free_memory() };
        }
    }
}

// SAFETY: after `compile_many_with` returns, the module is never used again except by `Drop`,
// which has exclusive access; its interior mutability (a symbol cache) is therefore never
// reached from two threads, and freeing the memory does not depend on the thread. The code
// itself is immutable, reads only its arguments and the immutable tables, and calls only the
// pure shims in `libm.rs`, so any number of threads may run it at once.
unsafe impl Send for CodeMemory {}
// SAFETY: see `Send`; no `&self` method of `CodeMemory` exists.
unsafe impl Sync for CodeMemory {}

/// A module for `tapes`, and whether its entry points need [`UPPER_STATE_TRAMPOLINE`].
fn new_module(tapes: &[&Tape], config: &JitConfig) -> Result<(JITModule, bool), JitError> {
    let mut flags = settings::builder();
    let verifier = if config.verify_ir { "true" } else { "false" };
    let largest_tape = tapes.iter().map(|tape| tape.ops.len()).max().unwrap_or(0);
    let regalloc = if largest_tape > config.single_pass_regalloc_above {
        "single_pass"
    } else {
        "backtracking"
    };
    for (name, value) in [
        ("opt_level", "speed"),
        ("is_pic", "false"),
        // Shims may be anywhere in the address space, so calls use absolute addresses.
        ("use_colocated_libcalls", "false"),
        ("enable_verifier", verifier),
        ("regalloc_algorithm", regalloc),
    ] {
        flags
            .set(name, value)
            .map_err(|error| JitError::Settings(format!("{name}={value}: {error}")))?;
    }
    let isa = cranelift_native::builder()
        .map_err(|message| JitError::UnsupportedHost(message.to_string()))?
        .finish(settings::Flags::new(flags))
        .map_err(|error| JitError::UnsupportedHost(error.to_string()))?;
    let clear_upper_state = emits_vex(&*isa);
    let mut builder = JITBuilder::with_isa(isa, default_libcall_names());
    // Register exactly the shims the tapes use, derived from the same match the interpreter
    // uses, so a new function cannot be forgotten here.
    for (name, address) in used_symbols(tapes) {
        builder.symbol(name, address);
    }
    Ok((JITModule::new(builder), clear_upper_state))
}

/// Whether cranelift generates VEX-encoded code for `isa`, which it mixes with legacy SSE.
fn emits_vex(isa: &dyn TargetIsa) -> bool {
    isa.name() == "x64"
        && isa
            .isa_flags()
            .iter()
            .any(|flag| flag.name == "has_avx" && flag.as_bool() == Some(true))
}

/// `vzeroupper; movabs r11, <function>; jmp r11`: the entry point of every function on x86-64
/// with AVX. `vzeroupper` clears the upper halves of the vector registers and keeps their low
/// 128 bits, so the `f64` argument in `xmm0` passes through; `r11` is a scratch register that
/// carries no argument in either x86-64 calling convention. The absolute jump works wherever
/// the function's memory lies.
const UPPER_STATE_TRAMPOLINE: [u8; 16] = [
    0xc5, 0xf8, 0x77, // vzeroupper
    0x49, 0xbb, 0, 0, 0, 0, 0, 0, 0, 0, // movabs r11, imm64 (relocated)
    0x41, 0xff, 0xe3, // jmp r11
];

/// Offset of the 64-bit immediate in [`UPPER_STATE_TRAMPOLINE`].
const UPPER_STATE_TRAMPOLINE_TARGET: u32 = 5;

/// Define an [`UPPER_STATE_TRAMPOLINE`] into `target` and return its id.
fn define_upper_state_trampoline(
    module: &mut JITModule,
    signature: &Signature,
    target: FuncId,
) -> Result<FuncId, JitError> {
    let trampoline = module
        .declare_anonymous_function(signature)
        .map_err(|error| JitError::Codegen(error.to_string()))?;
    let reloc = ModuleReloc {
        offset: UPPER_STATE_TRAMPOLINE_TARGET,
        kind: Reloc::Abs8,
        name: ModuleRelocTarget::user(0, target.as_u32()),
        addend: 0,
    };
    module
        .define_function_bytes(trampoline, 16, &UPPER_STATE_TRAMPOLINE, &[reloc])
        .map_err(|error| JitError::Codegen(error.to_string()))?;
    Ok(trampoline)
}

fn used_symbols(tapes: &[&Tape]) -> BTreeMap<&'static str, *const u8> {
    let mut symbols = BTreeMap::new();
    for op in tapes.iter().flat_map(|tape| &tape.ops) {
        let (name, address) = match *op {
            Op::Call1(func, _) => {
                let (name, shim) = libm::func1_shim(func);
                (name, shim as *const u8)
            }
            Op::Call2(func, _, _) => {
                let (name, shim) = libm::func2_shim(func);
                (name, shim as *const u8)
            }
            Op::Table(..) => (
                libm::TABLE_EVAL_SYMBOL,
                libm::emtm_table_eval as libm::TableShim as *const u8,
            ),
            Op::TableSlope(..) => (
                libm::TABLE_SLOPE_SYMBOL,
                libm::emtm_table_slope as libm::TableShim as *const u8,
            ),
            _ => continue,
        };
        symbols.insert(name, address);
    }
    if tapes.iter().any(|tape| !sincos_arguments(tape).is_empty()) {
        symbols.insert(
            libm::SINCOS_SYMBOL,
            libm::emtm_sincos as libm::SinCosShim as *const u8,
        );
    }
    symbols
}

/// The registers whose sine and cosine the tape both needs: each pair is computed by one
/// `emtm_sincos` call instead of two.
fn sincos_arguments(tape: &Tape) -> BTreeSet<u32> {
    let mut sines = BTreeSet::new();
    let mut cosines = BTreeSet::new();
    for op in &tape.ops {
        match *op {
            Op::Call1(Func1::Sin, a) => {
                sines.insert(a.0);
            }
            Op::Call1(Func1::Cos, a) => {
                cosines.insert(a.0);
            }
            _ => {}
        }
    }
    sines.intersection(&cosines).copied().collect()
}

/// Shape of an imported shim.
#[derive(Clone, Copy)]
enum ShimKind {
    Func1,
    Func2,
    Table,
    /// `(f64, *mut f64)`, no result.
    SinCos,
}

/// Module-level declarations of the shims, made once and shared by all functions.
struct Imports {
    declared: BTreeMap<&'static str, FuncId>,
}

impl Imports {
    fn new() -> Imports {
        Imports {
            declared: BTreeMap::new(),
        }
    }

    fn declare(
        &mut self,
        module: &mut JITModule,
        name: &'static str,
        kind: ShimKind,
        pointer_type: Type,
    ) -> Result<FuncId, JitError> {
        if let Some(&func_id) = self.declared.get(name) {
            return Ok(func_id);
        }
        let mut signature = module.make_signature();
        match kind {
            ShimKind::Func1 => signature.params.push(AbiParam::new(types::F64)),
            ShimKind::Func2 => {
                signature.params.push(AbiParam::new(types::F64));
                signature.params.push(AbiParam::new(types::F64));
            }
            ShimKind::Table => {
                signature.params.push(AbiParam::new(pointer_type));
                signature.params.push(AbiParam::new(types::F64));
            }
            ShimKind::SinCos => {
                signature.params.push(AbiParam::new(types::F64));
                signature.params.push(AbiParam::new(pointer_type));
            }
        }
        if !matches!(kind, ShimKind::SinCos) {
            signature.returns.push(AbiParam::new(types::F64));
        }
        let func_id = module
            .declare_function(name, Linkage::Import, &signature)
            .map_err(|error| JitError::Codegen(error.to_string()))?;
        self.declared.insert(name, func_id);
        Ok(func_id)
    }
}

/// Per-function state while emitting one tape.
struct Translator<'a, 'b> {
    builder: FunctionBuilder<'b>,
    module: &'a mut JITModule,
    imports: &'a mut Imports,
    /// Function-level references to the shims, by symbol name.
    func_refs: BTreeMap<&'static str, FuncRef>,
    pointer_type: Type,
    /// Flags of the `y`/`p` loads: aligned, in bounds, and never written during the call, so
    /// cranelift may place each load next to its first use instead of keeping it live.
    input_flags: MemFlagsData,
    /// Flags of the `out` stores: aligned and in bounds.
    output_flags: MemFlagsData,
    /// The 16-byte slot `emtm_sincos` writes into, created at its first use; one serves every
    /// call, since both values are loaded right after it.
    sincos_slot: Option<StackSlot>,
}

fn translate(
    tape: &Tape,
    tables: &[TableData],
    module: &mut JITModule,
    imports: &mut Imports,
    func: &mut Function,
    builder_context: &mut FunctionBuilderContext,
    pointer_type: Type,
) -> Result<(), JitError> {
    let mut builder = FunctionBuilder::new(func, builder_context);
    let block = builder.create_block();
    builder.append_block_params_for_function_params(block);
    builder.switch_to_block(block);
    builder.seal_block(block);
    let (t, y, p, out) = match *builder.block_params(block) {
        [t, y, p, out] => (t, y, p, out),
        _ => unreachable!("invariant: the entry signature has four parameters"),
    };
    // Sound by `RawTapeFn`'s contract: the arrays are valid and aligned, and `out` overlaps
    // neither input, so nothing the function does can change what a load reads.
    let input_flags = MemFlagsData::trusted().with_readonly().with_can_move();
    let output_flags = MemFlagsData::trusted();
    let mut translator = Translator {
        builder,
        module,
        imports,
        func_refs: BTreeMap::new(),
        pointer_type,
        input_flags,
        output_flags,
        sincos_slot: None,
    };
    let paired = sincos_arguments(tape);
    let mut sincos_values: BTreeMap<u32, (Value, Value)> = BTreeMap::new();

    // Stores are emitted as soon as their value exists rather than at the end, so that outputs
    // do not stay live (and spill across shim calls) until the return.
    let mut stores_at: Vec<Vec<usize>> = vec![Vec::new(); tape.ops.len()];
    for (output_idx, reg) in tape.outputs.iter().enumerate() {
        stores_at[reg.0 as usize].push(output_idx);
    }

    let mut values: Vec<Value> = Vec::with_capacity(tape.ops.len());
    for (op, stores) in tape.ops.iter().zip(&stores_at) {
        let v = |reg: crate::codegen::tape::Reg| values[reg.0 as usize];
        let value = match *op {
            Op::Const(value) => translator.f64const(value),
            Op::Input(Input::Time) => t,
            Op::Input(Input::State(state_idx)) => translator.load(y, state_idx as usize),
            Op::Input(Input::Param(param_idx)) => translator.load(p, param_idx as usize),
            Op::Add(a, b) => translator.builder.ins().fadd(v(a), v(b)),
            Op::Sub(a, b) => translator.builder.ins().fsub(v(a), v(b)),
            Op::Mul(a, b) => translator.builder.ins().fmul(v(a), v(b)),
            Op::Div(a, b) => translator.builder.ins().fdiv(v(a), v(b)),
            Op::Neg(a) => translator.builder.ins().fneg(v(a)),
            Op::Powi(a, n) => translator.powi(v(a), n),
            Op::Call1(Func1::Sqrt, a) => translator.builder.ins().sqrt(v(a)),
            Op::Call1(Func1::Abs, a) => translator.builder.ins().fabs(v(a)),
            Op::Call1(func @ (Func1::Sin | Func1::Cos), a) if paired.contains(&a.0) => {
                let (sine, cosine) = match sincos_values.get(&a.0) {
                    Some(&pair) => pair,
                    None => {
                        let pair = translator.sincos(v(a))?;
                        sincos_values.insert(a.0, pair);
                        pair
                    }
                };
                if func == Func1::Sin { sine } else { cosine }
            }
            Op::Call1(func, a) => {
                let name = libm::func1_shim(func).0;
                translator.call(name, ShimKind::Func1, &[v(a)])?
            }
            Op::Call2(func, a, b) => {
                let name = libm::func2_shim(func).0;
                translator.call(name, ShimKind::Func2, &[v(a), v(b)])?
            }
            Op::Cmp(cmp, a, b) => {
                let holds = translator.builder.ins().fcmp(float_cc(cmp), v(a), v(b));
                let one = translator.f64const(1.0);
                let zero = translator.f64const(0.0);
                translator.builder.ins().select(holds, one, zero)
            }
            Op::Select(cond, a, b) => {
                // `NotEqual` is true for NaN, matching `c != 0.0`.
                let zero = translator.f64const(0.0);
                let holds = translator
                    .builder
                    .ins()
                    .fcmp(FloatCC::NotEqual, v(cond), zero);
                translator.builder.ins().select(holds, v(a), v(b))
            }
            Op::Table(table_idx, a) => {
                let table = translator.table_address(&tables[table_idx as usize]);
                translator.call(libm::TABLE_EVAL_SYMBOL, ShimKind::Table, &[table, v(a)])?
            }
            Op::TableSlope(table_idx, a) => {
                let table = translator.table_address(&tables[table_idx as usize]);
                translator.call(libm::TABLE_SLOPE_SYMBOL, ShimKind::Table, &[table, v(a)])?
            }
        };
        for &output_idx in stores {
            translator.store(value, out, output_idx);
        }
        values.push(value);
    }
    translator.builder.ins().return_(&[]);
    let frontend_config = translator.module.target_config();
    translator.builder.finalize(frontend_config);
    Ok(())
}

impl Translator<'_, '_> {
    fn f64const(&mut self, value: f64) -> Value {
        // By bit pattern, so that `-0.0` and NaN payloads survive exactly.
        self.builder
            .ins()
            .f64const(Ieee64::with_bits(value.to_bits()))
    }

    /// Byte offset of element `idx` of an `f64` array, as an immediate if it fits.
    fn element_address(&mut self, base: Value, idx: usize) -> (Value, i32) {
        match i32::try_from(idx.saturating_mul(8)) {
            Ok(offset) => (base, offset),
            Err(_) => {
                let offset = i64::try_from(idx)
                    .ok()
                    .and_then(|idx| idx.checked_mul(8))
                    .expect("invariant: verified indices address an allocated array");
                (self.builder.ins().iadd_imm_s(base, offset), 0)
            }
        }
    }

    fn load(&mut self, base: Value, idx: usize) -> Value {
        let (address, offset) = self.element_address(base, idx);
        self.builder
            .ins()
            .load(types::F64, self.input_flags, address, offset)
    }

    fn store(&mut self, value: Value, base: Value, idx: usize) {
        let (address, offset) = self.element_address(base, idx);
        self.builder
            .ins()
            .store(self.output_flags, value, address, offset);
    }

    /// The multiplication sequence of `eval_powi`, operation for operation.
    fn powi(&mut self, x: Value, n: i32) -> Value {
        let mut base = x;
        let mut k = n.unsigned_abs();
        let mut acc: Option<Value> = None;
        while k > 0 {
            if k & 1 == 1 {
                acc = Some(match acc {
                    Some(a) => self.builder.ins().fmul(a, base),
                    None => base,
                });
            }
            k >>= 1;
            if k > 0 {
                base = self.builder.ins().fmul(base, base);
            }
        }
        let value = match acc {
            Some(value) => value,
            None => self.f64const(1.0),
        };
        if n < 0 {
            let one = self.f64const(1.0);
            self.builder.ins().fdiv(one, value)
        } else {
            value
        }
    }

    fn table_address(&mut self, table: &TableData) -> Value {
        let address = table as *const TableData as i64;
        self.builder.ins().iconst(self.pointer_type, address)
    }

    /// `(sin x, cos x)` from one `emtm_sincos` call.
    fn sincos(&mut self, x: Value) -> Result<(Value, Value), JitError> {
        let slot = match self.sincos_slot {
            Some(slot) => slot,
            None => {
                let data = StackSlotData::new(StackSlotKind::ExplicitSlot, 16, 3);
                let slot = self.builder.create_sized_stack_slot(data);
                self.sincos_slot = Some(slot);
                slot
            }
        };
        let address = self.builder.ins().stack_addr(self.pointer_type, slot, 0);
        self.emit_call(libm::SINCOS_SYMBOL, ShimKind::SinCos, &[x, address])?;
        // The slot is 8-byte aligned and both offsets lie inside it.
        let flags = MemFlagsData::trusted();
        let sine = self.builder.ins().load(types::F64, flags, address, 0);
        let cosine = self.builder.ins().load(types::F64, flags, address, 8);
        Ok((sine, cosine))
    }

    fn call(
        &mut self,
        name: &'static str,
        kind: ShimKind,
        args: &[Value],
    ) -> Result<Value, JitError> {
        let call = self.emit_call(name, kind, args)?;
        match *self.builder.inst_results(call) {
            [result] => Ok(result),
            _ => unreachable!("invariant: every value-returning shim returns one f64"),
        }
    }

    fn emit_call(
        &mut self,
        name: &'static str,
        kind: ShimKind,
        args: &[Value],
    ) -> Result<Inst, JitError> {
        let func_ref = match self.func_refs.get(name) {
            Some(&func_ref) => func_ref,
            None => {
                let func_id = self
                    .imports
                    .declare(self.module, name, kind, self.pointer_type)?;
                let func_ref = self.module.declare_func_in_func(func_id, self.builder.func);
                self.func_refs.insert(name, func_ref);
                func_ref
            }
        };
        Ok(self.builder.ins().call(func_ref, args))
    }
}

fn float_cc(cmp: CmpOp) -> FloatCC {
    match cmp {
        CmpOp::Lt => FloatCC::LessThan,
        CmpOp::Le => FloatCC::LessThanOrEqual,
        CmpOp::Gt => FloatCC::GreaterThan,
        CmpOp::Ge => FloatCC::GreaterThanOrEqual,
        CmpOp::Eq => FloatCC::Equal,
        // Unordered counts as "not equal", as in IEEE and Rust.
        CmpOp::Ne => FloatCC::NotEqual,
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::codegen::tape::Reg;
    use crate::symbolic::expr::eval_func1;

    /// Whether the upper halves of YMM0–15 may be dirty (bit 2 of XINUSE), if this processor
    /// reports it (`xgetbv` with ECX = 1).
    fn upper_state_in_use() -> Option<bool> {
        if !std::is_x86_feature_detected!("xsave")
            || std::arch::x86_64::__cpuid_count(0xd, 1).eax & 4 == 0
        {
            return None;
        }
        let (low, _high): (u32, u32);
        // SAFETY: CPUID says XGETBV with ECX = 1 exists; it only reads a register.
        unsafe {
            std::arch::asm!(
                "xgetbv",
                in("ecx") 1u32,
                out("eax") low,
                out("edx") _high,
                options(nomem, nostack, preserves_flags),
            );
        }
        Some(low & 4 != 0)
    }

    #[test]
    fn entry_clears_the_upper_vector_state() {
        if !std::is_x86_feature_detected!("avx") {
            return;
        }
        // x y + sin(x y), with a shim call.
        let tape = Tape {
            ops: vec![
                Op::Input(Input::State(0)),
                Op::Input(Input::State(1)),
                Op::Mul(Reg(0), Reg(1)),
                Op::Call1(Func1::Sin, Reg(2)),
                Op::Add(Reg(2), Reg(3)),
            ],
            outputs: vec![Reg(4)],
            tables: Vec::new(),
            n_state: 2,
            n_param: 0,
        };
        let function = compile(&tape).expect("tape compiles");
        let mut out = [0.0];
        // What a caller's AVX code without `vzeroupper` leaves behind.
        // SAFETY: AVX is available; the instruction only writes the clobbered ymm0.
        unsafe {
            std::arch::asm!(
                "vpcmpeqd ymm0, ymm0, ymm0",
                out("ymm0") _,
                options(nomem, nostack, preserves_flags),
            );
        }
        if upper_state_in_use() != Some(true) {
            // This processor does not show the state; nothing to check.
            return;
        }
        function.call(0.0, &[0.5, 2.0], &[], &mut out);
        assert_eq!(
            upper_state_in_use(),
            Some(false),
            "the entry clears the state"
        );
        assert_eq!(
            out[0].to_bits(),
            (1.0 + eval_func1(Func1::Sin, 1.0)).to_bits()
        );
    }
}
