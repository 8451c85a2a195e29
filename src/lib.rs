//! The `emtm` command as a library: check, compile, evaluate and simulate `.emtm` models.
//!
//! This crate is glue: it reads files, parses arguments, calls the compiler and the runtime,
//! and writes results. The binary (`main.rs`) is [`main_with_args`] on the process's
//! arguments; tests call it, or the subcommands, in the test process. Exit codes: 0 success,
//! 1 diagnostics with errors, a failed run or a failure to write a result, 2 bad command-line
//! usage.

mod at_state;
pub mod cli;
pub mod columnar;
pub mod columns;
mod eval_text;
mod event_log;
pub mod fmt;
pub mod load;
pub mod lsp;
pub mod merge;
mod number;
pub mod plot;
mod result_files;
pub mod run;
pub mod sample;
mod samples_table;
pub mod stream;
pub mod summary;
mod summary_check;
pub mod view;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;

/// Run `emtm` with the command line `args` (the program name first), as the binary does:
/// usage errors are printed and give exit code 2.
pub fn main_with_args<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    match cli::Cli::try_parse_from(args) {
        Ok(args) => execute(args.command),
        Err(e) => {
            // `--help` and `--version` are "errors" that print to standard output and exit 0.
            let _ = e.print();
            ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
        }
    }
}

/// Run one parsed subcommand; errors are printed to standard error.
pub fn execute(command: cli::Command) -> ExitCode {
    let result = match command {
        cli::Command::Check(a) => run::check(&a),
        cli::Command::Compile(a) => run::compile(&a),
        cli::Command::Eval(a) => run::eval(&a),
        cli::Command::Run(a) => run::run(&a),
        cli::Command::Fmt(a) => fmt::fmt(&a),
        cli::Command::Lsp => lsp::run(),
        cli::Command::Merge(a) => merge::merge(&a),
        cli::Command::Plot(a) => plot::plot(&a),
        cli::Command::View(a) => view::view(&a),
    };
    match result {
        Ok(code) => code,
        // A closed pipe (`emtm run -o - | head`) is the reader's choice, not an error.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if is_output_error(&e) {
                ExitCode::from(1)
            } else {
                ExitCode::from(2)
            }
        }
    }
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .filter_map(|cause| cause.downcast_ref::<std::io::Error>())
        .any(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
}

fn is_output_error(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| cause.is::<run::OutputError>())
}
