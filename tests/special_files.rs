//! `emtm check` on files that are not regular files: a named pipe, a directory, a device. Each
//! is refused at once with a message naming what it is, as the root file (exit 2) and through
//! `use` (the diagnostic `unreadable-import` at the import, exit 1); so are `emtm fmt` and
//! `emtm plot` given a named pipe. Opening a named pipe
//! blocks until a writer comes, so every run here has a deadline: a regression fails the test
//! instead of hanging it.

#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use crate::common;

const DEADLINE: Duration = Duration::from_secs(30);

fn scratch_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("emtm-special-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("run mkfifo");
    assert!(status.success(), "mkfifo {}", path.display());
}

/// `emtm check FILE`, killed (and the test failed) if it has not ended by the deadline.
fn check_with_deadline(file: &Path) -> Output {
    emtm_with_deadline(&["check".as_ref(), file.as_os_str()])
}

/// `emtm ARGS...`, killed (and the test failed) if it has not ended by the deadline.
fn emtm_with_deadline(args: &[&std::ffi::OsStr]) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run emtm");
    let what = format!("`emtm {args:?}`");
    common::wait::exit_within(child, DEADLINE, &what)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// `model.emtm` importing `target` at line 1, column 5; the check's output.
fn check_importer(dir: &Path, target: &str) -> Output {
    let model = dir.join("model.emtm");
    std::fs::write(
        &model,
        format!("use \"{target}\";\nmodel M {{ state x = 1; der(x) = -x / 1 s; }}\n"),
    )
    .expect("model");
    check_with_deadline(&model)
}

#[test]
fn a_named_pipe_is_refused_at_once() {
    let dir = scratch_dir("fifo");
    let pipe = dir.join("parts.emtm");
    mkfifo(&pipe);

    let output = check_with_deadline(&pipe);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("is a named pipe (FIFO), not a regular file"),
        "{}",
        stderr(&output)
    );

    let output = check_importer(&dir, "parts.emtm");
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    let text = stderr(&output);
    assert!(text.contains("unreadable-import"), "{text}");
    assert!(text.contains("named pipe (FIFO)"), "{text}");
    // The label sits at the import's path, line 1 from column 5.
    assert!(text.contains("model.emtm:1:5"), "{text}");
}

#[test]
fn a_directory_is_refused() {
    let dir = scratch_dir("dir");
    std::fs::create_dir_all(dir.join("parts.emtm")).expect("a directory");

    let output = check_with_deadline(&dir.join("parts.emtm"));
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("is a directory, not a regular file"),
        "{}",
        stderr(&output)
    );

    let output = check_importer(&dir, "parts.emtm");
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    let text = stderr(&output);
    assert!(
        text.contains("unreadable-import") && text.contains("a directory"),
        "{text}"
    );
}

#[test]
fn standard_input_as_an_import_is_refused() {
    // `/dev/stdin` is whatever the process reads from: here a pipe nobody writes to, which a
    // reader would wait on for good.
    let dir = scratch_dir("stdin");
    let model = dir.join("model.emtm");
    std::fs::write(
        &model,
        "use \"/dev/stdin\";\nmodel M { state x = 1; der(x) = -x / 1 s; }\n",
    )
    .expect("model");
    let mut child = Command::new(env!("CARGO_BIN_EXE_emtm"))
        .arg("check")
        .arg(&model)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run emtm");
    // Standard input stays open and silent: reading it would block until the deadline.
    let stdin = child.stdin.take();
    let output = common::wait::exit_within(child, DEADLINE, "`emtm check` on `use \"/dev/stdin\"`");
    drop(stdin);
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("not a regular file"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn fmt_and_plot_refuse_a_named_pipe_at_once() {
    let dir = scratch_dir("fmt-plot");
    let pipe = dir.join("model.emtm");
    mkfifo(&pipe);
    for check in [false, true] {
        let mut args = vec!["fmt".as_ref()];
        if check {
            args.push("--check".as_ref());
        }
        args.push(pipe.as_os_str());
        let output = emtm_with_deadline(&args);
        assert_ne!(output.status.code(), Some(0), "{}", stderr(&output));
        assert!(
            stderr(&output).contains("is a named pipe (FIFO), not a regular file"),
            "{}",
            stderr(&output)
        );
    }

    let summary = dir.join("summary.json");
    mkfifo(&summary);
    let plots = dir.join("plots");
    let output = emtm_with_deadline(&[
        "plot".as_ref(),
        summary.as_os_str(),
        "-o".as_ref(),
        plots.as_os_str(),
    ]);
    assert_ne!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("is not a regular file"),
        "{}",
        stderr(&output)
    );
}
