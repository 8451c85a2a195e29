//! `emtm view`: a self-contained HTML page animating a run in 3D.
//!
//! The model is compiled as for `emtm run`; its figure (every body's pose and the world
//! positions of its joints, markers and centre of mass, and the point masses, as symbolic
//! expressions) is evaluated in Rust at each row of the trajectory CSV (`frames`), and the
//! page only draws those numbers (`viewer.js`, a small perspective renderer on a 2D canvas).
//! The page holds everything — script, style, frames, plotted columns, the event log — so it
//! opens from disk without a network.

mod decimate;
mod events;
mod frames;
mod page;
#[cfg(test)]
mod tests;

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Result, bail};

use crate::cli::ViewArgs;
use crate::plot::trajectory::{parse_header, parse_trajectory, read_text, select_columns};
use crate::result_files::{check_destination, write_atomically};

pub fn view(args: &ViewArgs) -> Result<ExitCode> {
    check_destination(&args.output)?;
    let (compiled, _, _) = crate::run::compile_model(&args.model)?;
    let Some(compiled) = compiled else {
        return Ok(ExitCode::from(1));
    };
    let start = Instant::now();
    let page = build(&compiled.system, args)?;
    write_atomically(&args.output, page.html.as_bytes())?;
    let decimated = if page.frames < page.rows {
        format!(" of {} rows", page.rows)
    } else {
        String::new()
    };
    eprintln!(
        "wrote {} ({} KiB, {} frames{decimated}, {:.0} ms)",
        args.output.display(),
        page.html.len().div_ceil(1024),
        page.frames,
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(ExitCode::SUCCESS)
}

/// A page, the number of frames it animates and the trajectory's number of rows.
pub struct Page {
    pub html: String,
    pub frames: usize,
    pub rows: usize,
}

/// The page for `system` and the files `args` names (read here).
pub fn build(system: &emtm_compiler::pipeline::System, args: &ViewArgs) -> Result<Page> {
    if system.figure.bodies.is_empty() {
        bail!(
            "model `{}` in {} has no bodies to draw (`emtm view` animates bodies and point masses)",
            system.name,
            args.model.file.display()
        );
    }
    let marks = match &args.events {
        Some(path) => events::parse(&read_text(path)?, path)?,
        None => Vec::new(),
    };
    let follow = match &args.follow {
        Some(name) => Some(followed_body(system, name)?),
        None => None,
    };
    let text = read_text(&args.trajectory)?;
    let firings: Vec<f64> = marks.iter().map(|m| m.time).collect();
    let frames = frames::compute(
        system,
        &text,
        &args.trajectory,
        &firings,
        args.max_frames as usize,
    )?;
    let plots = if args.plot.is_empty() {
        Vec::new()
    } else {
        let header = parse_header(&text, &args.trajectory)?;
        let columns = select_columns(&header, &args.plot, &args.trajectory)?;
        let trajectory = parse_trajectory(&text, &args.trajectory, &columns)?;
        columns
            .into_iter()
            .zip(&trajectory.values)
            .map(|(name, values)| {
                let kept: Vec<f64> = frames.source_rows.iter().map(|&r| values[r]).collect();
                page::Plot::new(name, &kept)
            })
            .collect()
    };
    let html = page::render(
        system,
        &frames,
        page::Sources {
            model_file: &args.model.file,
            trajectory_file: &args.trajectory,
            plots,
            events: &marks,
            follow,
        },
    );
    Ok(Page {
        html,
        frames: frames.rows(),
        rows: frames.source_count,
    })
}

/// The body `--follow` names, checked against the figure's bodies.
fn followed_body<'s>(system: &'s emtm_compiler::pipeline::System, name: &str) -> Result<&'s str> {
    let bodies: Vec<&str> = system
        .figure
        .bodies
        .iter()
        .map(|b| b.name.as_str())
        .collect();
    match bodies.iter().find(|b| **b == name) {
        Some(body) => Ok(body),
        None => bail!(
            "--follow {name}: model `{}` has no body `{name}` (its bodies: {})",
            system.name,
            bodies
                .iter()
                .map(|b| format!("`{b}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
