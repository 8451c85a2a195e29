//! `emtm view` end to end: the page the binary writes for the crane, opened in headless
//! Chromium through Playwright (`view/browser/check.mjs`). The page must load without console
//! errors or network requests, hold one scene object per body, put the cargo where the run's
//! own `tip_height` and `reach` outputs say once the slider is at its end, and look different
//! at the first and last frame; a spring drawn between the points the pendulum's own geometry
//! gives at a chosen time; the crane cycle, AST-4-A and bulldozer pages without console errors,
//! the long ones thinned to the frame cap with their event instants kept, the camera following
//! a body. Skipped, with a note, where Chromium, Node.js or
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
        serde_json::json!(["column", "boom", "jib", "cargo", "lift_cyl", "fold_cyl"])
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

    // README's picture: compared loosely with the committed one (same size, something
    // drawn), not pixel for pixel, which fonts and anti-aliasing would break. Written to
    // docs/ when missing or with EMTM_UPDATE_DOCS=1.
    let fresh = picture("page.png");
    let ink = result["readme"]["inkFraction"].as_f64().expect("ink");
    assert!(ink > 0.005, "the README scene is blank: {ink}");
    assert_eq!(png_size(&fresh), (1000, 700), "the viewport");
    let committed = root().join("docs/view-crane.png");
    if !committed.exists() || std::env::var_os("EMTM_UPDATE_DOCS").is_some() {
        std::fs::create_dir_all(committed.parent().expect("docs")).expect("docs/");
        std::fs::write(&committed, &fresh).expect("write docs/view-crane.png");
    }
    let kept = std::fs::read(&committed).expect("docs/view-crane.png");
    assert_eq!(
        png_size(&kept),
        png_size(&fresh),
        "docs/view-crane.png's size"
    );
    assert!(kept.len() > 20_000, "docs/view-crane.png is nearly empty");
}

/// Width and height from a PNG's IHDR chunk (after the 8-byte signature and the chunk's
/// length and type).
fn png_size(png: &[u8]) -> (u32, u32) {
    assert!(
        png.starts_with(b"\x89PNG\r\n\x1a\n") && &png[12..16] == b"IHDR",
        "not a PNG"
    );
    let word = |at: usize| u32::from_be_bytes(png[at..at + 4].try_into().expect("4 bytes"));
    (word(16), word(20))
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
    // Thinned to a cap, and a body to follow that the model lacks.
    let stderr = success(&[
        "view",
        "examples/pendulum.emtm",
        csv.to_str().expect("path"),
        "--max-frames",
        "40",
        "-o",
        page.to_str().expect("path"),
    ]);
    assert!(stderr.contains("40 frames of 101 rows"), "{stderr}");
    let out = emtm(&[
        "view",
        "examples/pendulum.emtm",
        csv.to_str().expect("path"),
        "--follow",
        "nobody",
        "-o",
        dir.join("other.html").to_str().expect("path"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr
            .contains("--follow nobody: model `Pendulum` has no body `nobody` (its bodies: `bob`)"),
        "{stderr}"
    );
    let html = std::fs::read_to_string(&page).expect("page");
    assert!(html.starts_with("<!doctype html>"));
    assert!(html.contains("window.emtmView"));
}

/// `node probe.mjs PAGE CHROMIUM STEPS` (see the script): its JSON report.
fn probe(page: &Path, dir: &Path, steps: serde_json::Value) -> serde_json::Value {
    let steps_file = dir.join("steps.json");
    std::fs::write(&steps_file, steps.to_string()).expect("steps");
    let out = Command::new("node")
        .arg(root().join("tests/view/browser/probe.mjs"))
        .arg(page)
        .arg(CHROMIUM)
        .arg(&steps_file)
        .output()
        .expect("run node");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "probe.mjs failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(stdout.trim()).expect("probe.mjs JSON")
}

/// The rows of a trajectory CSV as numbers, with its header.
fn table(csv: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = csv.lines().filter(|l| !l.is_empty());
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|f| f.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

fn close(a: [f64; 3], b: [f64; 3], tolerance: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tolerance)
}

#[test]
fn view_spring_is_drawn_between_the_points_the_pendulum_geometry_gives() {
    if let Some(why) = missing_browser() {
        eprintln!("note: skipping the browser test of `emtm view`: {why}");
        return;
    }
    let dir = scratch("spring");
    let model = root().join("tests/view/spring_pendulum.emtm");
    let (model_s, csv, page) = (
        model.to_str().expect("path"),
        dir.join("run.csv"),
        dir.join("spring.html"),
    );
    let (csv_s, page_s) = (csv.to_str().expect("path"), page.to_str().expect("path"));
    success(&["run", model_s, "-o", csv_s]);
    success(&["view", model_s, csv_s, "-o", page_s]);
    let chosen = 1.2345;
    let result = probe(&page, &dir, serde_json::json!([{ "seekTime": chosen }]));
    assert_eq!(result["errors"], serde_json::json!([]), "console errors");
    assert_eq!(
        result["requests"],
        serde_json::json!([]),
        "network requests"
    );
    let step = &result["steps"][0];

    // The row shown is the last at or before the chosen time; its θ gives the tip by hand:
    // a revolute joint about y at the world origin turns [0, 0, -l] into l (-sin θ, 0, -cos θ).
    let (header, rows) = table(&std::fs::read_to_string(&csv).expect("csv"));
    let theta_column = header.iter().position(|h| h == "theta").expect("theta");
    let row = rows
        .iter()
        .rfind(|r| r[0] <= chosen)
        .expect("a row before the chosen time");
    assert_eq!(step["time"].as_f64(), Some(row[0]));
    let (l, theta) = (1.0, row[theta_column]);
    let tip = [-l * theta.sin(), 0.0, -l * theta.cos()];
    let anchor = [0.6, 0.0, 0.2];

    let drawn = step["drawnElements"].as_array().expect("drawn elements");
    assert_eq!(drawn.len(), 1, "{drawn:?}");
    assert_eq!(drawn[0]["name"], "pull");
    assert_eq!(drawn[0]["kind"], "spring");
    // Single precision on the page: 1e-6 m on a metre-sized pendulum.
    let (from, to) = (vector(&drawn[0]["from"]), vector(&drawn[0]["to"]));
    assert!(
        close(from, anchor, 1e-6),
        "{from:?} vs world.anchor {anchor:?}"
    );
    assert!(
        close(to, tip, 1e-6),
        "{to:?} vs the tip by hand {tip:?} (θ = {theta})"
    );
    // And on the canvas: the drawn ends are distinct points inside the scene.
    let canvas = vector(&serde_json::json!([
        step["canvas"][0],
        step["canvas"][1],
        0
    ]));
    for end in ["screenFrom", "screenTo"] {
        let p = drawn[0][end].as_array().expect(end);
        let (x, y) = (p[0].as_f64().expect("x"), p[1].as_f64().expect("y"));
        assert!(
            x > 0.0 && x < canvas[0] && y > 0.0 && y < canvas[1],
            "{end} {p:?}"
        );
    }
    assert_ne!(drawn[0]["screenFrom"], drawn[0]["screenTo"]);
    let markers = step["worldMarkers"].as_array().expect("world markers");
    assert_eq!(markers.len(), 1);
    assert_eq!(markers[0]["name"], "anchor");
    assert!(close(vector(&markers[0]["at"]), anchor, 1e-6));
    // The point mass sits at the tip.
    assert!(close(vector(&step["positions"]["load"]), tip, 1e-6));
}

/// Run `model` (`--model` and `--solver` as given), write its page and probe it: the probe's
/// report, the trajectory's rows and the event log's firing times.
fn page_of(
    name: &str,
    model: &str,
    choice: &[&str],
    steps: serde_json::Value,
) -> (serde_json::Value, usize, Vec<f64>) {
    let dir = scratch(name);
    let (csv, events, page) = (
        dir.join("run.csv"),
        dir.join("events.csv"),
        dir.join("page.html"),
    );
    let (csv_s, events_s, page_s) = (
        csv.to_str().expect("path"),
        events.to_str().expect("path"),
        page.to_str().expect("path"),
    );
    let mut run = vec!["run", model, "-o", csv_s, "--events", events_s];
    run.extend(choice);
    if choice.contains(&"--model") {
        // The hydraulic and driveline models are stiff.
        run.extend(["--solver", "radau5"]);
    }
    success(&run);
    let mut view = vec!["view", model, csv_s, "--events", events_s, "-o", page_s];
    view.extend(choice);
    success(&view);
    let rows = table(&std::fs::read_to_string(&csv).expect("csv")).1.len();
    let (_, firings) = table(&std::fs::read_to_string(&events).expect("events"));
    let firings = firings.iter().map(|r| r[0]).collect();
    (probe(&page, &dir, steps), rows, firings)
}

fn times_of(result: &serde_json::Value) -> Vec<f64> {
    result["times"]
        .as_array()
        .expect("times")
        .iter()
        .map(|t| t.as_f64().expect("a time"))
        .collect()
}

#[test]
fn view_example_pages_load_clean_thin_long_runs_and_follow_a_body() {
    if let Some(why) = missing_browser() {
        eprintln!("note: skipping the browser test of `emtm view`: {why}");
        return;
    }
    for (name, model, choice, body) in [
        ("cycle", "examples/crane_cycle.emtm", vec![], "jib"),
        (
            "ast4a",
            "examples/ast4a_crane.emtm",
            vec!["--model", "Joint"],
            "crane.jib",
        ),
        (
            "bulldozer",
            "examples/bulldozer.emtm",
            vec!["--model", "TorqueConverterDrive"],
            "dozer.chassis",
        ),
    ] {
        let steps = serde_json::json!([
            { "follow": body, "seekTime": 0.0 },
            { "seekTime": 1e9 },
            { "follow": null },
        ]);
        let (result, rows, firings) = page_of(name, model, &choice, steps);
        assert_eq!(
            result["errors"],
            serde_json::json!([]),
            "{name}: console errors"
        );
        assert_eq!(
            result["requests"],
            serde_json::json!([]),
            "{name}: requests"
        );
        assert_eq!(result["sourceRows"].as_u64(), Some(rows as u64), "{name}");
        let frames = result["frameCount"].as_u64().expect("frames") as usize;
        assert_eq!(frames, rows.min(5000), "{name}: {rows} rows, cap 5000");
        // Every firing of the event log is a frame's time, thinned or not.
        let times = times_of(&result);
        assert_eq!(times.len(), frames);
        assert!(!firings.is_empty(), "{name}: the run fires events");
        for t in &firings {
            assert!(
                times.iter().any(|x| x == t),
                "{name}: the firing at {t} s has no frame"
            );
        }
        // Followed, the camera looks at the body's origin at both ends of the run; freed, at
        // a fixed point.
        let steps = result["steps"].as_array().expect("steps");
        for step in &steps[..2] {
            let target = vector(&step["cameraTarget"]);
            let at = vector(&step["positions"][body]);
            assert!(
                close(target, at, 0.0),
                "{name}: camera {target:?} vs {body} {at:?}"
            );
            assert!(
                step["inkFraction"].as_f64() > Some(0.001),
                "{name}: blank scene"
            );
        }
        let moved = vector(&steps[1]["positions"][body]);
        let started = vector(&steps[0]["positions"][body]);
        assert!(!close(moved, started, 1e-3), "{name}: {body} did not move");
        assert!(
            !close(vector(&steps[2]["cameraTarget"]), moved, 1e-9),
            "{name}: still following"
        );
    }
}
