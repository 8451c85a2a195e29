//! `emtm view` end to end: the page the binary writes for the crane, opened in headless
//! Chromium through Playwright (`view/browser/check.mjs`). The page must load without console
//! errors or network requests, hold one scene object per body, put the cargo where the run's
//! own `tip_height` and `reach` outputs say once the slider is at its end, and look different
//! at the first and last frame. Skipped, with a note, where Chromium, Node.js or
//! playwright-core is missing (`.ci/run` installs them).

use crate::common::{emtm, root};

use std::path::{Path, PathBuf};
use std::process::Command;

const CHROMIUM: &str = "/usr/bin/chromium";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-view-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Why the browser test cannot run here, if it cannot.
fn missing_browser() -> Option<String> {
    if !Path::new(CHROMIUM).exists() {
        return Some(format!("{CHROMIUM} is not installed"));
    }
    if Command::new("node").arg("--version").output().is_err() {
        return Some("node is not installed".into());
    }
    let playwright = root().join("tests/view/browser/node_modules/playwright-core");
    if !playwright.exists() {
        return Some(
            "playwright-core is not installed (npm ci --prefix tests/view/browser)".into(),
        );
    }
    None
}

fn success(args: &[&str]) -> String {
    let out = emtm(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "emtm {args:?}: {stderr}");
    stderr
}

/// The last row's value of column `name`.
fn last_value(csv: &str, name: &str) -> f64 {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let index = header.iter().position(|h| *h == name).expect(name);
    let last = lines.rfind(|l| !l.is_empty()).expect("rows");
    last.split(',')
        .nth(index)
        .expect("field")
        .parse()
        .expect("number")
}

fn vector(value: &serde_json::Value) -> [f64; 3] {
    let v = value.as_array().expect("a position");
    [0, 1, 2].map(|k| v[k].as_f64().expect("a number"))
}

#[test]
fn view_crane_page_in_chromium_animates_the_bodies_where_the_run_puts_them() {
    if let Some(why) = missing_browser() {
        eprintln!("note: skipping the browser test of `emtm view`: {why}");
        return;
    }
    let dir = scratch("crane");
    let csv = dir.join("run.csv");
    let events = dir.join("events.csv");
    let page = dir.join("crane.html");
    let (csv_s, events_s, page_s) = (
        csv.to_str().expect("path"),
        events.to_str().expect("path"),
        page.to_str().expect("path"),
    );
    success(&[
        "run",
        "examples/crane.emtm",
        "-o",
        csv_s,
        "--events",
        events_s,
    ]);
    let note = success(&[
        "view",
        "examples/crane.emtm",
        csv_s,
        "--events",
        events_s,
        "--plot",
        "tip_height,lift_force",
        "-o",
        page_s,
    ]);
    assert!(note.contains("crane.html"), "{note}");
    let trajectory = std::fs::read_to_string(&csv).expect("csv");
    let rows = trajectory.lines().filter(|l| !l.is_empty()).count() - 1;

    let out = Command::new("node")
        .arg(root().join("tests/view/browser/check.mjs"))
        .arg(&page)
        .arg(&dir)
        .arg(CHROMIUM)
        .output()
        .expect("run node");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "check.mjs failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result: serde_json::Value = serde_json::from_str(stdout.trim()).expect("check.mjs JSON");
    assert_eq!(result["errors"], serde_json::json!([]), "console errors");
    assert_eq!(
        result["requests"],
        serde_json::json!([]),
        "network requests"
    );
    assert_eq!(result["bodyCount"], 3, "column, boom, jib");
    assert_eq!(result["pointMassCount"], 1);
    assert_eq!(
        result["names"],
        serde_json::json!(["column", "boom", "jib", "cargo"])
    );
    assert_eq!(result["frameCount"].as_u64(), Some(rows as u64));
    assert_eq!(result["start"]["frame"], 0);

    // The End key puts the slider, and the scene, at the last row.
    let end = &result["end"];
    assert_eq!(end["frame"].as_u64(), Some(rows as u64 - 1));
    assert_eq!(end["slider"].as_u64(), Some(rows as u64 - 1));
    assert_eq!(end["time"].as_f64(), Some(last_value(&trajectory, "time")));
    // The page holds single precision: 1e-6 relative of the crane's few metres.
    let cargo = vector(&end["cargo"]);
    let tip = vector(&end["tip"]);
    let height = last_value(&trajectory, "tip_height [m]");
    let reach = last_value(&trajectory, "reach [m]");
    assert!(
        (cargo[2] - height).abs() < 1e-5,
        "cargo z {} vs tip_height {height}",
        cargo[2]
    );
    let norm = (cargo[0].powi(2) + cargo[1].powi(2) + cargo[2].powi(2)).sqrt();
    assert!((norm - reach).abs() < 1e-5, "cargo reach {norm} vs {reach}");
    assert_eq!(cargo, tip, "the cargo rides at the jib tip");
    let start = vector(&result["start"]["cargo"]);
    assert!(
        (start[2] - cargo[2]).abs() > 0.05,
        "the cargo moved: {start:?} → {cargo:?}"
    );

    // Playing advances the frames.
    assert!(
        result["playing"]["frame"].as_u64() > Some(0),
        "{}",
        result["playing"]
    );

    let picture = |name: &str| std::fs::read(dir.join(name)).expect(name);
    let (first, last, orbit) = (
        picture("start.png"),
        picture("end.png"),
        picture("orbit.png"),
    );
    assert!(first.starts_with(b"\x89PNG") && first.len() > 1000);
    assert_ne!(first, last, "the first and last frame look the same");
    assert_ne!(last, orbit, "dragging did not turn the camera");
}

#[test]
fn view_command_writes_the_page_and_reports_bad_input_without_panicking() {
    let dir = scratch("cli");
    let empty = dir.join("empty.csv");
    std::fs::write(&empty, "").expect("write");
    let page = dir.join("page.html");
    let out = emtm(&[
        "view",
        "examples/crane.emtm",
        empty.to_str().expect("path"),
        "-o",
        page.to_str().expect("path"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("empty.csv is empty, not a trajectory CSV"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!page.exists(), "no page from bad input");

    let csv = dir.join("run.csv");
    success(&[
        "run",
        "examples/pendulum.emtm",
        "--t-end",
        "1s",
        "-o",
        csv.to_str().expect("path"),
    ]);
    let stderr = success(&[
        "view",
        "examples/pendulum.emtm",
        csv.to_str().expect("path"),
        "-o",
        page.to_str().expect("path"),
    ]);
    assert!(stderr.contains("101 frames"), "{stderr}");
    let html = std::fs::read_to_string(&page).expect("page");
    assert!(html.starts_with("<!doctype html>"));
    assert!(html.contains("window.emtmView"));
}
