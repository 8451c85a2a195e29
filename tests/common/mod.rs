//! Shared helpers of the integration tests: compile a model from text, run it.

#![allow(dead_code, reason = "each test file uses a different subset")]

pub mod wait;

use emtm_compiler::compiled::{Backend, BuildOptions, CompiledModel};
use emtm_compiler::pipeline::{self, CompileOptions, Override, System};
use emtm_compiler::symbolic::lagrange::Form;
use emtm_runtime::output::Solution;
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Config, Dopri5, OutputGrid};

pub fn example(name: &str) -> String {
    let path = format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

/// The text of `tests/DIR/NAME`.
pub fn test_file(dir: &str, name: &str) -> String {
    let path = format!("{}/tests/{dir}/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

/// The model `model_name` of the file `file` with text `source` as JIT code, with the
/// Jacobian implicit solvers use when `jacobian`; panics with the diagnostics if it does not
/// compile.
pub fn compiled_model(file: &str, source: &str, model_name: &str, jacobian: bool) -> CompiledModel {
    let compilation = compile_source(file, source, Some(model_name.to_string()), None);
    let rendered = compilation.rendered();
    let system = compilation
        .system
        .unwrap_or_else(|| panic!("{file}, {model_name} does not compile:\n{rendered}"));
    CompiledModel::build_with(&system, Backend::Jit, BuildOptions { jacobian })
        .expect("code generation")
}

/// Compile `source`; panics with the rendered diagnostics if it does not compile.
pub fn system(source: &str) -> System {
    system_with_form(source, None)
}

/// What compiling an in-memory file gives ([`pipeline::compile_text`]).
pub use emtm_compiler::pipeline::Compilation;

/// Compile `source` as the root file `file_name` (imports: the standard library only).
pub fn compile_source(
    file_name: &str,
    source: &str,
    model: Option<String>,
    form: Option<Form>,
) -> Compilation {
    compile_source_with(file_name, source, model, form, Vec::new())
}

/// [`compile_source`] with parameter overrides, as `--set` gives them.
pub fn compile_source_with(
    file_name: &str,
    source: &str,
    model: Option<String>,
    form: Option<Form>,
    overrides: Vec<Override>,
) -> Compilation {
    let options = CompileOptions {
        model,
        overrides,
        simplify: true,
        form,
    };
    pipeline::compile_text(file_name, source, &options)
}

/// The names of the models `source` declares, in order (a line starting `model NAME`).
pub fn model_names(source: &str) -> Vec<&str> {
    source
        .lines()
        .filter_map(|line| line.strip_prefix("model "))
        .filter_map(|rest| {
            rest.split(|c: char| !c.is_alphanumeric() && c != '_')
                .next()
        })
        .collect()
}

/// Every model of the file `file` with text `source`, labelled `file` or, when the file
/// declares several, `file, NAME`; panics with the diagnostics if one does not compile.
pub fn systems(file: &str, source: &str) -> Vec<(String, System)> {
    let names = model_names(source);
    let chosen: Vec<Option<String>> = if names.len() > 1 {
        names.iter().map(|name| Some(name.to_string())).collect()
    } else {
        vec![None]
    };
    chosen
        .into_iter()
        .map(|model| {
            let label = model
                .as_ref()
                .map_or(file.to_owned(), |m| format!("{file}, {m}"));
            let compilation = compile_source(file, source, model, None);
            let rendered = compilation.rendered();
            let system = compilation
                .system
                .unwrap_or_else(|| panic!("{label}: {rendered}"));
            (label, system)
        })
        .collect()
}

/// [`system`] with the form of the Lagrange velocity terms fixed (`None`: the compiler picks).
pub fn system_with_form(source: &str, form: Option<Form>) -> System {
    let compilation = compile_source("test.emtm", source, None, form);
    let rendered = compilation.rendered();
    compilation.system.unwrap_or_else(|| panic!("{rendered}"))
}

pub fn model(system: &System, backend: Backend) -> CompiledModel {
    CompiledModel::build(system, backend).expect("code generation")
}

/// Adaptive steps as `emtm run` takes them ([`Config::adaptive`]).
pub fn config(rtol: f64, atol: f64, output: OutputGrid) -> Config {
    Config::adaptive(rtol, atol, output)
}

pub fn simulate(model: &CompiledModel, t_end: f64, config: &Config) -> Solution {
    let solution = RunPlan::new(model, t_end, config.clone()).simulate(&mut Dopri5::new());
    if let Some(f) = &solution.failure {
        panic!("run failed: {f}");
    }
    solution
}

/// Index of a named entry of the model's `y`.
pub fn y_index(model: &dyn emtm_runtime::model::Model, name: &str) -> usize {
    let names = model.y_names();
    names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no state `{name}` in {names:?}"))
}

/// Index of a named output of the model.
pub fn output_index(model: &dyn emtm_runtime::model::Model, name: &str) -> usize {
    let names = model.output_names();
    names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no output `{name}` in {names:?}"))
}

/// Index of a named parameter of a compiled model.
pub fn param_index(model: &CompiledModel, name: &str) -> usize {
    model
        .param_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no parameter `{name}` in {:?}", model.param_names))
}

/// A run of `model` with `params` under `solver`; panics with the failure if it fails.
pub fn solve(
    solver: &mut dyn emtm_runtime::solvers::Solver,
    model: &CompiledModel,
    params: &[f64],
    t_end: f64,
    config: &Config,
) -> Solution {
    let solution = RunPlan::new(model, t_end, config.clone())
        .with_params(params)
        .simulate(solver);
    if let Some(failure) = &solution.failure {
        panic!("run failed: {failure}");
    }
    solution
}

/// A small deterministic generator for random states (xorshift64*).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// Compare `text` with the golden file at `path`, or rewrite the file when the environment sets
/// `EMTM_UPDATE_GOLDEN`. `what` names the text in the failure message.
pub fn check_golden(path: &std::path::Path, text: &str, what: &str) {
    if std::env::var_os("EMTM_UPDATE_GOLDEN").is_some() {
        std::fs::write(path, text).expect("write golden");
        return;
    }
    let expected = std::fs::read_to_string(path).unwrap_or_default();
    assert_eq!(
        text, expected,
        "{what} changed; rerun with EMTM_UPDATE_GOLDEN=1 if intended"
    );
}

/// The repository's root directory.
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `emtm args` in this process, through the library's entry point the binary calls: for tests
/// of what a run computes and writes rather than of the command's own messages. Relative
/// paths are taken from the repository's root, where cargo runs the tests.
pub fn emtm_in_process(args: &[&str]) -> std::process::ExitCode {
    emtm::main_with_args(std::iter::once("emtm").chain(args.iter().copied()))
}

/// Run the built `emtm` binary with `args` in the repository's root, to completion.
pub fn emtm(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run emtm")
}
