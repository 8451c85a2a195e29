//! `emtm fmt`: format files in place, check them (`--check`), or format standard input.

use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use emtm_compiler::diag::SourceMap;
use emtm_compiler::diag::render::render;
use emtm_compiler::format::{FormatError, format_source};

use crate::cli::FmtArgs;

pub fn fmt(args: &FmtArgs) -> Result<ExitCode> {
    if args.files.is_empty() {
        bail!("name the files to format, or `-` for standard input");
    }
    let mut failed = false;
    let mut would_change = Vec::new();
    for path in expand(&args.files)? {
        if path.as_os_str() == "-" {
            let mut text = String::new();
            std::io::stdin()
                .read_to_string(&mut text)
                .context("cannot read standard input")?;
            match format_text("<stdin>", &text) {
                Some(formatted) if args.check => {
                    if formatted != text {
                        would_change.push(PathBuf::from("<stdin>"));
                    }
                }
                Some(formatted) => {
                    let mut stdout = std::io::stdout().lock();
                    stdout.write_all(formatted.as_bytes())?;
                    stdout.flush()?;
                }
                None => failed = true,
            }
            continue;
        }
        // Only a regular file is read, and without waiting on a named pipe or a terminal.
        let text = crate::load::read_text(&path).map_err(|e| anyhow::anyhow!(e))?;
        let Some(formatted) = format_text(&path.display().to_string(), &text) else {
            failed = true;
            continue;
        };
        if formatted == text {
            continue;
        }
        if args.check {
            would_change.push(path);
        } else {
            std::fs::write(&path, formatted)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    for path in &would_change {
        println!("{}", path.display());
    }
    if !would_change.is_empty() {
        eprintln!(
            "{} file{} would be reformatted",
            would_change.len(),
            if would_change.len() == 1 { "" } else { "s" }
        );
    }
    Ok(if failed || !would_change.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// The formatted text, or `None` after reporting why the file is left alone.
fn format_text(name: &str, text: &str) -> Option<String> {
    match format_source(text) {
        Ok(formatted) => Some(formatted),
        Err(FormatError::Syntax(diagnostics)) => {
            let mut sources = SourceMap::default();
            sources.add(name, text);
            eprint!("{}", render(&diagnostics, &sources, false));
            eprintln!("{name}: not formatted: it has syntax errors");
            None
        }
        Err(FormatError::Unsafe(why)) => {
            eprintln!("{name}: not formatted: {why} (please report this)");
            None
        }
    }
}

/// The files named, with each directory replaced by the `.emtm` files in it (sorted).
fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("cannot list {}", path.display()))?
                .filter_map(|entry| entry.ok().map(|e| e.path()))
                .filter(|p| is_model_file(p))
                .collect();
            found.sort();
            files.extend(found);
        } else {
            files.push(path.clone());
        }
    }
    Ok(files)
}

fn is_model_file(path: &Path) -> bool {
    path.is_file() && path.extension().is_some_and(|ext| ext == "emtm")
}
