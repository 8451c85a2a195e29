//! What `emtm compile --emit` prints of a compiled system, as library functions: the
//! summary, the equations as text or LaTeX, and JSON; and the system evaluated at one state
//! (`emtm eval`) as data.
//!
//! Everything writes to a `dyn Write`, so the CLI, tests and other tools get the same bytes.

mod equations;
mod evaluation;
mod json;
mod latex;
mod summary;

pub use equations::equations;
pub use evaluation::{Evaluation, evaluate};
pub use json::json;
pub use latex::latex;
pub use summary::summary;

use crate::pipeline::System;
use crate::symbolic::expr::Var;

/// The names the printed equations give the system's variables.
fn namer(system: &System) -> impl Fn(Var) -> String + '_ {
    move |var| match var {
        Var::Time => "time".to_string(),
        Var::Coord(k) => system.coords[k as usize].name.clone(),
        Var::Rate(k) => format!("der({})", system.coords[k as usize].name),
        Var::State(k) => system.states[k as usize].name.clone(),
        Var::Param(j) => system.input_name(j).to_string(),
    }
}
