//! `emtm merge`: the summaries of the shards of one run combined into the summary a single
//! run writes.
//!
//! Nothing is trusted: the destination is checked before anything is read (not an input,
//! not a link, a regular file if it exists); each input is read with a size cap and checked
//! against its own header ([`crate::summary_check`]); the inputs must agree on the header and
//! hold disjoint samples. Samples that no input holds make the result `partial`, and the
//! terminal says which.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Result, bail};

use crate::cli::MergeArgs;
use crate::result_files;
use crate::summary::{self, Header, Summary};

/// How many missing sample ranges the terminal lists.
const MISSING_LISTED: usize = 5;

pub fn merge(args: &MergeArgs) -> Result<ExitCode> {
    let output = &args.output;
    result_files::check_destination(output)?;
    if let Some(input) = args.summaries.iter().find(|input| same_file(output, input)) {
        bail!(
            "`-o {}` would overwrite the input {}",
            output.display(),
            input.display()
        );
    }
    let mut shards: Vec<(&PathBuf, Summary)> = Vec::new();
    for path in &args.summaries {
        let shard = summary::read(path)?;
        crate::summary_check::check(&shard).map_err(|e| {
            anyhow::anyhow!("{} is not a consistent emtm summary: {e}", path.display())
        })?;
        shards.push((path, shard));
    }
    let (first_path, first) = &shards[0];
    let header = first.header.clone();
    for (path, shard) in &shards[1..] {
        if shard.header != header {
            bail!(
                "{} and {} come from different runs: their {} differ",
                first_path.display(),
                path.display(),
                first_difference(&header, &shard.header)
            );
        }
    }
    check_disjoint(&shards)?;
    let mut state = first.state.clone();
    for (path, shard) in &shards[1..] {
        state
            .merge(&shard.state)
            .map_err(|e| anyhow::anyhow!("cannot merge {}: {e}", path.display()))?;
    }
    let merged = Summary::derive(header, None, state);
    result_files::write_atomically(output, &summary::to_json(&merged)?)?;
    eprintln!(
        "merged {} shard{}: {} of {} samples{}, {} failed -> {}",
        shards.len(),
        if shards.len() == 1 { "" } else { "s" },
        merged.completed,
        merged.header.samples,
        if merged.partial { " (partial)" } else { "" },
        merged.failed,
        output.display()
    );
    if merged.partial {
        eprintln!("warning: {}", missing_note(&merged, &shards));
    }
    Ok(ExitCode::SUCCESS)
}

/// No sample in two inputs; else an error naming both files and the samples they share.
fn check_disjoint(shards: &[(&PathBuf, Summary)]) -> Result<()> {
    let mut ranges: Vec<(u64, u64, usize)> = shards
        .iter()
        .enumerate()
        .flat_map(|(k, (_, s))| s.state.indices.ranges.iter().map(move |&(a, b)| (a, b, k)))
        .collect();
    ranges.sort_unstable();
    // The range reaching furthest so far, and its file.
    let mut reach: Option<(u64, usize)> = None;
    for (a, b, k) in ranges {
        if let Some((end, owner)) = reach
            && a < end
        {
            bail!(
                "samples {a}..{} are in both results {} and {}",
                b.min(end),
                shards[owner].0.display(),
                shards[k].0.display()
            );
        }
        if reach.is_none_or(|(end, _)| b > end) {
            reach = Some((b, k));
        }
    }
    Ok(())
}

/// Which samples the merged summary lacks: the missing ranges (the first few), the shards
/// not given when all inputs are shards of one split, and the inputs that are partial
/// themselves.
fn missing_note(merged: &Summary, shards: &[(&PathBuf, Summary)]) -> String {
    let mut missing = Vec::new();
    let mut next = 0;
    for &(a, b) in &merged.state.indices.ranges {
        if a > next {
            missing.push((next, a));
        }
        next = b;
    }
    if next < merged.header.samples {
        missing.push((next, merged.header.samples));
    }
    let mut listed: Vec<String> = missing
        .iter()
        .take(MISSING_LISTED)
        .map(|(a, b)| format!("{a}..{b}"))
        .collect();
    if missing.len() > MISSING_LISTED {
        listed.push(format!(
            "and {} more ranges",
            missing.len() - MISSING_LISTED
        ));
    }
    let mut note = format!(
        "the merged summary is partial: samples {} did not run",
        listed.join(", ")
    );
    let counts: Vec<Option<u64>> = shards
        .iter()
        .map(|(_, s)| s.shard.as_ref().map(|s| s.count))
        .collect();
    if let Some(Some(n)) = counts.first()
        && counts.iter().all(|c| *c == Some(*n))
    {
        let absent: Vec<String> = (0..*n)
            .filter(|k| {
                !shards
                    .iter()
                    .any(|(_, s)| s.shard.as_ref().is_some_and(|s| s.index == *k))
            })
            .take(MISSING_LISTED)
            .map(|k| k.to_string())
            .collect();
        if !absent.is_empty() {
            let n_absent = n - shards.len() as u64;
            let more = if n_absent > absent.len() as u64 {
                format!(" and {} more", n_absent - absent.len() as u64)
            } else {
                String::new()
            };
            note.push_str(&format!(
                "; not given: shard{} {}{more} of {n}",
                if n_absent == 1 { "" } else { "s" },
                absent.join(", ")
            ));
        }
    }
    for (path, s) in shards.iter().filter(|(_, s)| s.partial) {
        let expected = s
            .shard
            .as_ref()
            .map_or(s.header.samples, |x| x.end - x.first);
        note.push_str(&format!(
            "; {} is partial ({} of {expected} samples)",
            path.display(),
            s.completed
        ));
    }
    note
}

/// The header fields in which `a` and `b` differ, as "`seed`" or "`atol`, `rtol`".
fn first_difference(a: &Header, b: &Header) -> String {
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) =
        (serde_json::to_value(a), serde_json::to_value(b))
    else {
        return "`headers`".into();
    };
    let differing: Vec<String> = a
        .iter()
        .filter(|(key, value)| b.get(*key) != Some(*value))
        .map(|(key, _)| format!("`{key}`"))
        .collect();
    if differing.is_empty() {
        "`headers`".into()
    } else {
        differing.join(", ")
    }
}

/// Whether `a` and `b` are one existing file: the same inode (however spelled, through links
/// and hard links).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}
