//! The `emtm` command: [`emtm::main_with_args`] on the process's arguments.

use std::process::ExitCode;

fn main() -> ExitCode {
    // The process is the command's own: Monte-Carlo runs may take over Ctrl-C.
    emtm::sample::catch_interrupts();
    emtm::main_with_args(std::env::args_os())
}
