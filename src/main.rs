//! The `emtm` command: check, compile, evaluate and simulate `.emtm` models.
//!
//! This binary is glue: it reads files, parses arguments, calls the compiler and the runtime,
//! and writes results. Exit codes: 0 success, 1 diagnostics with errors, a failed run or a
//! failure to write a result, 2 bad command-line usage.

mod at_state;
mod cli;
mod event_log;
mod fmt;
mod load;
mod lsp;
mod merge;
mod number;
mod plot;
mod result_files;
mod run;
mod sample;
mod stream;
mod summary;
mod summary_check;
mod view;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    let result = match args.command {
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
