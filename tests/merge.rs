//! `emtm merge` trusts nothing: inputs whose counts and ranges contradict their header, the
//! shard split or each other are refused; special, oversized or missing inputs are refused
//! before being read; the output may not be an input, a link or a special file; a failed
//! write is an error; and missing shards are named. Every refusal exits non-zero and leaves
//! every file as it was.

use crate::common;

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

use serde_json::Value;

const OSCILLATOR: &str = "tests/monte_carlo/oscillator.emtm";
const SAMPLES: u64 = 40;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-merge-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn text(path: &Path) -> String {
    path.display().to_string()
}

/// The four shards of a 40-sample run of the oscillator, in `dir` (run in this process: they
/// are the inputs of the `emtm merge` processes under test).
fn shards(dir: &Path) -> Vec<PathBuf> {
    (0..4)
        .map(|k| {
            let code = common::emtm_in_process(&[
                "run",
                OSCILLATOR,
                "--samples",
                &SAMPLES.to_string(),
                "--shard",
                &format!("{k}/4"),
                "--results",
                &text(dir),
                "--quiet",
            ]);
            assert_eq!(code, std::process::ExitCode::SUCCESS, "shard {k}");
            dir.join(format!("summary-shard-{k}-of-4.json"))
        })
        .collect()
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn merge(inputs: &[&Path], output: &Path) -> std::process::Output {
    let mut args = vec!["merge".to_string()];
    args.extend(inputs.iter().map(|p| text(p)));
    args.extend(["-o".to_string(), text(output)]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    common::emtm(&args)
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json")
}

/// Shard 1 of 4 edited by `edit`, written to `dir/NAME.json`.
fn edited(dir: &Path, shard: &Path, name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let mut value = json(shard);
    edit(&mut value);
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string_pretty(&value).expect("json")).expect("write");
    path
}

/// A change to a summary's JSON.
type Edit = Box<dyn FnOnce(&mut Value)>;

#[test]
fn inputs_that_contradict_themselves_or_each_other_are_refused() {
    let dir = scratch("contradictions");
    let shards = shards(&dir);
    // Shard 1 of 4 of 40 samples is 10..20 (`floor(40 k / 4)`).
    let one = &shards[1];
    assert_eq!(
        json(one)["state"]["indices"]["ranges"],
        serde_json::json!([[10, 20]])
    );
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "reversed",
            Box::new(|v| v["state"]["indices"]["ranges"] = serde_json::json!([[20, 10]])),
            "the sample range 20..10 is reversed",
        ),
        (
            "outside",
            Box::new(|v| v["state"]["indices"]["ranges"] = serde_json::json!([[10, 25]])),
            "the sample range 10..25 lies outside 10..20",
        ),
        (
            "failed",
            Box::new(|v| {
                v["state"]["n_failed"] = serde_json::json!(u64::MAX);
                v["failed"] = serde_json::json!(u64::MAX);
            }),
            "18446744073709551615 samples failed of the 10 that ran",
        ),
        (
            "completed",
            Box::new(|v| v["completed"] = serde_json::json!(11)),
            "`completed` is 11, but the statistics hold 10",
        ),
        (
            "partial",
            Box::new(|v| v["partial"] = serde_json::json!(true)),
            "`partial` is true but 10 of the 10 samples ran",
        ),
        (
            "slice",
            Box::new(|v| v["shard"]["first"] = serde_json::json!(5)),
            "shard 1 of 4 of 40 samples is 10..20, not 5..20",
        ),
        (
            "values",
            Box::new(|v| {
                v["state"]["indices"]["ranges"] = serde_json::json!([[10, 15]]);
                v["completed"] = serde_json::json!(5);
                v["partial"] = serde_json::json!(true);
            }),
            "summary `x_peak` has 10 values for 5 completed samples",
        ),
        (
            "t-end",
            Box::new(|v| {
                v["state"]["n_cycles_at_t_end"] = serde_json::json!(11);
                v["work"]["cycles_at_t_end"] = serde_json::json!(11);
            }),
            "11 cycles ran to t_end of the 10 cycles of the completed samples",
        ),
        (
            "thresholds",
            Box::new(|v| v["plan"]["summaries"][0]["exceed"] = serde_json::json!([0.1])),
            "the statistics do not match the plan",
        ),
        (
            "fingerprint",
            Box::new(|v| v["model_hash"] = serde_json::json!("0".repeat(64))),
            "come from different runs: their `model_hash` differ",
        ),
        (
            "seed",
            Box::new(|v| v["seed"] = serde_json::json!(8)),
            "come from different runs: their `seed` differ",
        ),
        (
            "rtol",
            Box::new(|v| v["rtol"] = serde_json::json!(1e-6)),
            "come from different runs: their `rtol` differ",
        ),
        (
            "samples",
            // Shard 1 of 4 of 41 samples is 10..20 as well: only the header tells.
            Box::new(|v| v["samples"] = serde_json::json!(41)),
            "come from different runs: their `samples` differ",
        ),
    ];
    for (name, edit, message) in cases {
        let bad = edited(&dir, one, name, edit);
        let output = dir.join(format!("merged-{name}.json"));
        let before = std::fs::read(&bad).expect("read");
        let out = merge(&[&shards[0], &bad, &shards[2], &shards[3]], &output);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(message), "{name}: {err}");
        assert!(!output.exists(), "{name}: nothing is written");
        assert_eq!(std::fs::read(&bad).expect("read"), before, "{name}");
    }
    // Two inputs holding the same samples: both are named.
    let output = dir.join("merged-twice.json");
    let copy = dir.join("copy.json");
    std::fs::copy(one, &copy).expect("copy");
    let out = merge(&[&shards[0], one, &copy], &output);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "samples 10..20 are in both results {} and {}",
            text(one),
            text(&copy)
        )),
        "{err}"
    );
    assert!(!output.exists());
}

#[test]
fn the_output_is_never_an_input_a_link_or_a_special_file() {
    let dir = scratch("destinations");
    let shards = shards(&dir);
    let inputs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    let originals: Vec<Vec<u8>> = shards
        .iter()
        .map(|p| std::fs::read(p).expect("read"))
        .collect();
    let unchanged = || {
        for (path, bytes) in shards.iter().zip(&originals) {
            assert_eq!(&std::fs::read(path).expect("read"), bytes, "{}", text(path));
        }
    };
    // The input itself, spelled differently, and through a hard link.
    let spelled = dir.join(".").join("summary-shard-2-of-4.json");
    let hard = dir.join("hard.json");
    std::fs::hard_link(&shards[3], &hard).expect("hard link");
    for output in [&shards[0], &spelled, &hard] {
        let out = merge(&inputs, output);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("would overwrite the input"), "{err}");
        unchanged();
    }
    // A link, even to a file that is no input: it stays a link, its target untouched.
    let target = dir.join("target.json");
    std::fs::write(&target, "keep").expect("write");
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&target, &link).expect("symlink");
    let out = merge(&inputs, &link);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("is a symbolic link"),
        "{}",
        stderr(&out)
    );
    assert!(std::fs::symlink_metadata(&link).expect("link").is_symlink());
    assert_eq!(std::fs::read(&target).expect("read"), b"keep");
    // A FIFO (a special file like /dev/full, which a rename would replace) and a directory.
    let fifo = dir.join("fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo");
    assert!(made.success());
    for output in [&fifo, &dir] {
        let out = merge(&inputs, output);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("is not a regular file"), "{err}");
    }
    assert!(
        std::fs::symlink_metadata(&fifo)
            .expect("fifo")
            .file_type()
            .is_fifo()
    );
    unchanged();
    // A write that fails (no such directory) is an output error, exit 1.
    let missing = dir.join("no-such-dir").join("merged.json");
    let out = merge(&inputs, &missing);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("cannot write {}", text(&missing))),
        "{err}"
    );
    // No temporary is left beside any destination tried.
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    unchanged();
}

#[test]
fn special_and_oversized_inputs_are_refused_unread() {
    let dir = scratch("inputs");
    let output = dir.join("merged.json");
    let out = merge(&[Path::new("/dev/zero")], &output);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("/dev/zero is not a regular file"),
        "{}",
        stderr(&out)
    );
    // A FIFO would block a reader: it is refused by its type, before any read.
    let fifo = dir.join("fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo");
    assert!(made.success());
    let out = merge(&[&fifo], &output);
    assert!(
        stderr(&out).contains("is not a regular file"),
        "{}",
        stderr(&out)
    );
    // One byte over the documented cap of 256 MiB (a sparse file: no disk space used).
    let big = dir.join("big.json");
    let file = std::fs::File::create(&big).expect("create");
    file.set_len((256 << 20) + 1).expect("sparse length");
    let out = merge(&[&big], &output);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("has 268435457 bytes, more than the 268435456 a summary may have"),
        "{}",
        stderr(&out)
    );
    assert!(!output.exists());
}

#[test]
fn missing_shards_make_a_partial_summary_that_names_them() {
    let dir = scratch("gaps");
    let shards = shards(&dir);
    let output = dir.join("merged.json");
    let out = merge(&[&shards[2], &shards[0]], &output);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    // Shards 1 and 3 of 4 of 40 samples are 10..20 and 30..40.
    assert!(
        err.contains("merged 2 shards: 20 of 40 samples (partial), 0 failed"),
        "{err}"
    );
    assert!(
        err.contains(
            "warning: the merged summary is partial: samples 10..20, 30..40 did not run; not given: shards 1, 3 of 4"
        ),
        "{err}"
    );
    let merged = json(&output);
    assert_eq!(merged["partial"], true);
    assert_eq!(merged["completed"], 20);
    assert_eq!(
        merged["state"]["indices"]["ranges"],
        serde_json::json!([[0, 10], [20, 30]])
    );
    // All four: complete, no warning.
    let inputs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    let out = merge(&inputs, &output);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    assert_eq!(json(&output)["partial"], false);
}
