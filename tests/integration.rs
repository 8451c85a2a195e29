//! The integration tests, one binary: each module is one file of `tests/` (a subject such as
//! `diagnostics` or `hand_crane`). One binary links the compiler, cranelift and the runtime
//! once instead of once per file. `cargo test --release --test integration NAME` runs the
//! tests whose path contains NAME, e.g. `diagnostics::`.
//!
//! `no_panic` stays a binary of its own: it silences the process's panic hook while it runs.

mod common;

#[path = "ast4a.rs"]
mod ast4a;
#[path = "bind.rs"]
mod bind;
#[path = "bulldozer.rs"]
mod bulldozer;
#[path = "cli.rs"]
mod cli;
#[path = "cli_overview.rs"]
mod cli_overview;
#[path = "columnar.rs"]
mod columnar;
#[path = "diagnostics.rs"]
mod diagnostics;
#[path = "differential.rs"]
mod differential;
#[path = "diffsol_cross_check.rs"]
mod diffsol_cross_check;
#[path = "driveline.rs"]
mod driveline;
#[path = "equations.rs"]
mod equations;
#[path = "eval.rs"]
mod eval;
#[path = "event_detection.rs"]
mod event_detection;
#[path = "events.rs"]
mod events;
#[path = "fmt.rs"]
mod fmt;
#[path = "generated_solve.rs"]
mod generated_solve;
#[path = "hand_crane.rs"]
mod hand_crane;
#[path = "hydraulic_nodes.rs"]
mod hydraulic_nodes;
#[path = "hydraulics.rs"]
mod hydraulics;
#[path = "ide/main.rs"]
mod ide;
#[path = "jacobian.rs"]
mod jacobian;
#[path = "latex/main.rs"]
mod latex;
#[path = "lsp.rs"]
mod lsp;
#[path = "mechanics.rs"]
mod mechanics;
#[path = "merge.rs"]
mod merge;
#[path = "monte_carlo.rs"]
mod monte_carlo;
#[path = "plot.rs"]
mod plot;
#[path = "rational_powers.rs"]
mod rational_powers;
#[path = "reference.rs"]
mod reference;
#[path = "run.rs"]
mod run;
#[path = "scale.rs"]
mod scale;
#[path = "spec_examples.rs"]
mod spec_examples;
#[path = "special_files.rs"]
mod special_files;
#[path = "stiff_references.rs"]
mod stiff_references;
#[path = "table_params.rs"]
mod table_params;
#[path = "tolerances.rs"]
mod tolerances;
#[path = "variable_mass.rs"]
mod variable_mass;
#[path = "view.rs"]
mod view;
