//! `emtm plot` end to end: the real binary on files written to a temporary directory.
//!
//! Checks what a user sees: the files written (each named on stderr, nothing on stdout),
//! SVG that is well-formed text with the title and axis labels, PNG with its signature and
//! the plot size, text drawn with no system font reachable, and clear errors for bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Plot size in pixels, as `src/plot/figure.rs` sets it.
const WIDTH: u32 = 1024;
const HEIGHT: u32 = 640;

/// A hand-written summary in the producer's layout: a summary quantity with declared classes
/// and three fits (the log-normal given by `mu`), a factor with only the sketch histogram, a
/// quantity without values, a heat-map rainflow and a single-mean-class one.
const SUMMARY: &str = r#"{
  "format": "emtm-summary-1", "emtm_version": "0.1.0", "model": "CraneLoading",
  "seed": 1, "samples": 200, "completed": 150, "partial": true, "failed": 0,
  "factors": [
    { "name": "payload mass", "unit": "kg", "kind": "uniform (per sample)", "n": 150,
      "n_nan": 0, "mean": 450.0, "sd": 28.0, "min": 401.0, "max": 499.0,
      "quantiles": [], "exceedance": [], "histogram": null,
      "sketch_histogram": { "lo": 401.0, "hi": 499.0, "counts": [30, 40, 40, 40],
                            "below": 0, "above": 0 },
      "fits": [] }
  ],
  "summaries": [
    { "name": "peak_lift", "unit": "kN", "kind": "max", "n": 150, "n_nan": 0,
      "mean": 12.3, "sd": 0.8, "min": 10.1, "max": 15.2, "quantiles": [],
      "exceedance": [ {"threshold": 14.0, "count": 6, "probability": 0.04,
                       "lower": 0.018, "upper": 0.085} ],
      "histogram": { "lo": 10.0, "hi": 16.0, "counts": [5, 50, 70, 15, 8, 2],
                     "below": 0, "above": 0 },
      "sketch_histogram": { "lo": 10.1, "hi": 15.2, "counts": [1, 2], "below": 0, "above": 0 },
      "fits": [
        {"law": "weibull", "parameters": [["scale", 12.7], ["shape", 17.0]],
         "ks_distance": 0.05, "p_value": 0.8},
        {"law": "normal", "parameters": [["mean", 12.3], ["sd", 0.8]],
         "ks_distance": 0.02, "p_value": 0.9},
        {"law": "lognormal", "parameters": [["mu", 2.5], ["sigma", 0.065]],
         "ks_distance": 0.03, "p_value": 0.85} ] },
    { "name": "never_reached", "unit": "s", "kind": "time above 20 kN (SI)", "n": 0,
      "n_nan": 150, "mean": null, "sd": null, "min": null, "max": null, "quantiles": [],
      "exceedance": [], "histogram": null, "sketch_histogram": null, "fits": [] }
  ],
  "rainflows": [
    { "name": "lift_blocks", "unit": "kN", "range_max": 40.0, "mean_lo": -20.0,
      "mean_hi": 20.0, "cycles": [[0.0, 120.5, 3.0], [2.0, 10.0, 0.5], [0.0, 1.0, 0.0]],
      "total_cycles": 137.0, "outside": 0.0 },
    { "name": "fold_blocks", "unit": "kN", "range_max": 10.0, "mean_lo": null,
      "mean_hi": null, "cycles": [[400.0], [12.0], [0.0], [0.5]], "total_cycles": 412.5,
      "outside": 0.0 }
  ],
  "failures": [], "work": {"steps": 10, "rejected_steps": 0, "rhs_evaluations": 60,
  "events": 0}, "state": {}
}"#;

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let directory =
        std::env::temp_dir().join(format!("emtm-plot-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("temp dir");
    directory
}

/// Run `emtm` with `args` in `directory`, with every place a font could be looked up
/// pointing at an empty directory.
fn emtm_in(directory: &Path, args: &[&str]) -> Output {
    let no_fonts = directory.join("no-fonts");
    std::fs::create_dir_all(&no_fonts).expect("empty dir");
    Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args(args)
        .current_dir(directory)
        .env("FONTCONFIG_FILE", no_fonts.join("fonts.conf"))
        .env("FONTCONFIG_PATH", &no_fonts)
        .env("FONTCONFIG_SYSROOT", &no_fonts)
        .env("XDG_DATA_DIRS", &no_fonts)
        .env("XDG_DATA_HOME", &no_fonts)
        .env("XDG_CONFIG_HOME", &no_fonts)
        .env("HOME", &no_fonts)
        .output()
        .expect("emtm runs")
}

fn stderr_of(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn assert_success(output: &Output) {
    assert!(output.status.success(), "{}", stderr_of(output));
    assert!(
        output.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&output.stdout)
    );
}

/// The stderr lines that name written files (the others are `note:` lines).
fn written_files(output: &Output) -> Vec<String> {
    let mut files: Vec<String> = stderr_of(output)
        .lines()
        .filter(|line| !line.starts_with("note:"))
        .map(str::to_string)
        .collect();
    files.sort();
    files
}

/// A small XML well-formedness check: tags balance and nest, and text holds no bare `<` or
/// `&`.
fn assert_well_formed_svg(text: &str) {
    assert!(text.starts_with("<svg "), "{}", &text[..text.len().min(80)]);
    let mut open: Vec<String> = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        let between = &rest[..start];
        for (index, _) in between.match_indices('&') {
            let entity = &between[index..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|known| entity.starts_with(known)),
                "bare & in {between:?}"
            );
        }
        let end = rest[start..].find('>').expect("tag closed") + start;
        let tag = &rest[start + 1..end];
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(open.pop().as_deref(), Some(name.trim()), "closing {name}");
        } else if !tag.ends_with('/') && !tag.starts_with('?') && !tag.starts_with('!') {
            let name = tag.split_whitespace().next().expect("tag name");
            open.push(name.to_string());
        }
        rest = &rest[end + 1..];
    }
    assert!(open.is_empty(), "unclosed: {open:?}");
    assert!(rest.trim().is_empty(), "text after the root: {rest:?}");
    assert!(text.contains(&format!("width=\"{WIDTH}\" height=\"{HEIGHT}\"")));
}

fn assert_png_of_size(bytes: &[u8]) {
    assert!(bytes.len() > 33, "{} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let width = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let height = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    assert_eq!((width, height), (WIDTH, HEIGHT));
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_summary_plots_as_svg_and_names_every_file() {
    let directory = scratch("summary");
    std::fs::write(directory.join("summary.json"), SUMMARY).expect("write");
    let output = emtm_in(&directory, &["plot", "summary.json", "-o", "plots"]);
    assert_success(&output);
    assert_eq!(
        written_files(&output),
        vec![
            "plots/factor-payload_mass.svg",
            "plots/peak_lift.svg",
            "plots/rainflow-fold_blocks.svg",
            "plots/rainflow-lift_blocks.svg",
        ]
    );
    // The quantity without values is skipped with a note that names it.
    assert!(
        stderr_of(&output).contains("`never_reached` has no histogram"),
        "{}",
        stderr_of(&output)
    );

    let peak = read(&directory.join("plots/peak_lift.svg"));
    assert_well_formed_svg(&peak);
    for expected in [
        "CraneLoading: peak_lift (max), n = 150, partial",
        "peak_lift [kN]",
        "density [1/kN]",
        // Best fit first: normal (KS 0.02), then lognormal (0.03), then Weibull (0.05).
        "normal (mean 12.3 kN, sd 0.8 kN), KS 0.02",
        "lognormal (median 12.18 kN, sigma 0.065), KS 0.03",
        "Weibull (scale 12.7 kN, shape 17), KS 0.05",
        "mean 12.3 kN",
        "P(&gt; 14 kN) = 0.04 [0.018, 0.085]",
    ] {
        assert!(
            peak.contains(expected),
            "{expected} missing from peak_lift.svg"
        );
    }
    let normal_at = peak.find("normal (mean").expect("normal");
    let lognormal_at = peak.find("lognormal (median").expect("lognormal");
    let weibull_at = peak.find("Weibull (scale").expect("weibull");
    assert!(normal_at < lognormal_at && lognormal_at < weibull_at);

    let factor = read(&directory.join("plots/factor-payload_mass.svg"));
    assert_well_formed_svg(&factor);
    assert!(factor.contains("factor payload mass (uniform (per sample)), n = 150, partial"));
    assert!(factor.contains("payload mass [kg]"));

    let heat = read(&directory.join("plots/rainflow-lift_blocks.svg"));
    assert_well_formed_svg(&heat);
    for expected in [
        "CraneLoading: rainflow lift_blocks, 137 cycles, partial",
        "lift_blocks mean [kN]",
        "lift_blocks range [kN]",
        "cycles",
    ] {
        assert!(
            heat.contains(expected),
            "{expected} missing from the heat map"
        );
    }
    let bars = read(&directory.join("plots/rainflow-fold_blocks.svg"));
    assert_well_formed_svg(&bars);
    assert!(bars.contains("fold_blocks range [kN]"));
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn png_plots_have_their_size_without_any_system_font() {
    let directory = scratch("png");
    std::fs::write(directory.join("summary.json"), SUMMARY).expect("write");
    let output = emtm_in(
        &directory,
        &["plot", "summary.json", "--format", "png", "-o", "png"],
    );
    assert_success(&output);
    let files = written_files(&output);
    assert_eq!(files.len(), 4, "{files:?}");
    for file in files {
        assert!(file.ends_with(".png"), "{file}");
        let bytes = std::fs::read(directory.join(&file)).expect("png written");
        assert_png_of_size(&bytes);
    }
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn a_simulated_trajectory_plots_its_outputs_by_default() {
    let directory = scratch("run");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/crane_cycle.emtm");
    let run = emtm_in(
        &directory,
        &["run", model.to_str().expect("path"), "-o", "crane.csv"],
    );
    assert!(run.status.success(), "{}", stderr_of(&run));
    let output = emtm_in(&directory, &["plot", "crane.csv", "-o", "plots"]);
    assert_success(&output);
    let files = written_files(&output);
    // The outputs with units, not the states (`slew`), `segment` or the discrete variables
    // (whose enum coding is in brackets too).
    for expected in ["plots/series-lift_force.svg", "plots/series-tip_height.svg"] {
        assert!(
            files.iter().any(|file| file == expected),
            "{expected} not in {files:?}"
        );
    }
    for unexpected in [
        "series-slew",
        "series-segment",
        "series-lift_spool",
        "series-time",
    ] {
        assert!(
            !files.iter().any(|file| file.contains(unexpected)),
            "{unexpected} in {files:?}"
        );
    }
    let svg = read(&directory.join("plots/series-lift_force.svg"));
    assert_well_formed_svg(&svg);
    for expected in ["crane.csv: lift_force", "lift_force [kN]", "time [s]"] {
        assert!(svg.contains(expected), "{expected} missing");
    }

    let png = emtm_in(
        &directory,
        &[
            "plot",
            "crane.csv",
            "--format",
            "png",
            "--columns",
            "lift_force",
            "-o",
            "png",
        ],
    );
    assert_success(&png);
    assert_eq!(written_files(&png), vec!["png/series-lift_force.png"]);
    assert_png_of_size(&std::fs::read(directory.join("png/series-lift_force.png")).expect("png"));
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn a_directory_of_trajectories_plots_median_and_band() {
    let directory = scratch("band");
    let trajectories = directory.join("trajectories");
    std::fs::create_dir_all(&trajectories).expect("dir");
    // y = a·t with a = 1, 2, 3; the second runs twice as long.
    for (index, slope) in [1.0, 2.0, 3.0].into_iter().enumerate() {
        let end = if index == 1 { 2.0 } else { 1.0 };
        let mut text = String::from("time,x,force [kN]\n");
        for step in 0..=20 {
            let t = end * f64::from(step) / 20.0;
            text.push_str(&format!("{t},{t},{}\n", slope * t));
        }
        let name = format!("sample-{index:05}.csv");
        std::fs::write(trajectories.join(name), text).expect("csv");
    }
    std::fs::write(trajectories.join("README.txt"), "not a trajectory").expect("write");
    let output = emtm_in(&directory, &["plot", "trajectories", "-o", "plots"]);
    assert_success(&output);
    assert_eq!(written_files(&output), vec!["plots/series-force.svg"]);
    let svg = read(&directory.join("plots/series-force.svg"));
    assert_well_formed_svg(&svg);
    for expected in [
        "force: 3 trajectories, median and 5 %–95 % band",
        "force [kN]",
        "time [s]",
        "median",
        "trajectories (3)",
    ] {
        assert!(svg.contains(expected), "{expected} missing");
    }
    assert!(svg.contains("<polygon"), "no band drawn");
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// Bad inputs fail with an error naming the file and the problem, without a panic, and
/// before any plot is written.
#[test]
fn bad_inputs_are_clear_errors() {
    let directory = scratch("errors");
    std::fs::write(directory.join("settings.json"), r#"{"solver": "dopri5"}"#).expect("write");
    std::fs::write(directory.join("run.csv"), "time,x [m]\n0,1\n1,2\n").expect("write");
    std::fs::write(
        directory.join("events.csv"),
        "seq,time,round,event,cause\n0,0.5,1,go,time\n",
    )
    .expect("write");
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &["plot", "missing.json", "-o", "plots"],
            &["missing.json", "cannot read"],
        ),
        (
            &["plot", "settings.json", "-o", "plots"],
            &["settings.json is not an emtm summary"],
        ),
        (
            &["plot", "run.csv", "--columns", "hook_load", "-o", "plots"],
            &["run.csv has no column `hook_load`", "x [m]"],
        ),
        (&["plot", "no_such_dir/", "-o", "plots"], &["no_such_dir"]),
        (
            &["plot", "run.csv", "--y", "xx", "-o", "plots"],
            &["run.csv has no column `xx`"],
        ),
        (
            &[
                "plot",
                "run.csv",
                "--y",
                "x",
                "--events",
                "missing.csv",
                "-o",
                "plots",
            ],
            &["cannot read missing.csv"],
        ),
        (
            &["plot", "events.csv", "-o", "plots"],
            &["events.csv is an event log: give it with --events"],
        ),
    ];
    for (args, expected) in cases {
        let output = emtm_in(&directory, args);
        let stderr = stderr_of(&output);
        assert!(!output.status.success(), "{args:?} succeeded");
        assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        for text in expected {
            assert!(stderr.contains(text), "{args:?}: `{text}` not in {stderr}");
        }
        assert!(
            !directory.join("plots").exists(),
            "{args:?} created the output"
        );
    }
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// The texts of the SVG's `<text>` elements (plotters writes each on a line of its own).
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|tag| {
            let body = &tag[tag.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// The rows of a CSV written by emtm whose fields hold no quoted commas in the columns read.
fn csv_rows(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|line| !line.trim().is_empty())
        .map(|line| line.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// A real run with its event log: several signals in stacked panels (forces in kN share one,
/// the height in m has its own) with every event of the log named, and the jib tip's path
/// (tip_height against reach, both in m) to scale with the events on it.
#[test]
fn a_run_with_its_event_log_plots_signals_and_its_path() {
    let directory = scratch("events");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/crane_cycle.emtm");
    let run = emtm_in(
        &directory,
        &[
            "run",
            model.to_str().expect("path"),
            "-o",
            "crane.csv",
            "--events",
            "events.csv",
        ],
    );
    assert!(run.status.success(), "{}", stderr_of(&run));
    let (header, rows) = csv_rows(&read(&directory.join("events.csv")));
    let event_column = header.iter().position(|c| c == "event").expect("event");
    let mut names: Vec<String> = rows.iter().map(|row| row[event_column].clone()).collect();
    names.dedup();
    assert!(names.len() >= 3, "{names:?}");

    let output = emtm_in(
        &directory,
        &[
            "plot",
            "crane.csv",
            "--events",
            "events.csv",
            "--y",
            "lift_force,tip_height,fold_force",
            "-o",
            "plots",
        ],
    );
    assert_success(&output);
    assert_eq!(
        written_files(&output),
        vec!["plots/series-lift_force-tip_height-fold_force.svg"]
    );
    let svg = read(&directory.join("plots/series-lift_force-tip_height-fold_force.svg"));
    assert_well_formed_svg(&svg);
    let texts = svg_texts(&svg);
    for expected in [
        "crane.csv: lift_force, tip_height, fold_force",
        "lift_force, fold_force [kN]",
        "tip_height [m]",
        "time [s]",
    ] {
        assert!(
            texts.iter().any(|t| t == expected),
            "{expected} not in {texts:?}"
        );
    }
    // Every event of the log is named in both panels.
    for name in &names {
        assert!(
            texts.iter().filter(|t| *t == name).count() >= 2,
            "event {name} not marked in both panels"
        );
    }

    let output = emtm_in(
        &directory,
        &[
            "plot",
            "crane.csv",
            "--events",
            "events.csv",
            "--x",
            "reach",
            "--y",
            "tip_height",
            "-o",
            "plots",
        ],
    );
    assert_success(&output);
    assert_eq!(
        written_files(&output),
        vec!["plots/xy-tip_height-vs-reach.svg"]
    );
    let svg = read(&directory.join("plots/xy-tip_height-vs-reach.svg"));
    assert_well_formed_svg(&svg);
    let texts = svg_texts(&svg);
    assert!(
        texts
            .iter()
            .any(|t| t == "crane.csv: tip_height against reach, to scale"),
        "{texts:?}"
    );
    for name in &names {
        assert!(
            texts.iter().any(|t| t == name),
            "event {name} not on the path"
        );
    }
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// The Pearson correlation of two columns, by the textbook formula about the means.
fn pearson(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let mean_x = xs.iter().sum::<f64>() / n;
    let mean_y = ys.iter().sum::<f64>() / n;
    let covariance: f64 = xs
        .iter()
        .zip(ys)
        .map(|(x, y)| (x - mean_x) * (y - mean_y))
        .sum();
    let var_x: f64 = xs.iter().map(|x| (x - mean_x).powi(2)).sum();
    let var_y: f64 = ys.iter().map(|y| (y - mean_y).powi(2)).sum();
    covariance / (var_x * var_y).sqrt()
}

/// A real Monte-Carlo run: exceedance plots of its summaries, and scatters of a summary
/// against a factor whose title's r agrees with r computed here from `samples.csv` (to the
/// 4 significant digits the title shows).
#[test]
fn a_monte_carlo_run_plots_exceedance_and_scatters() {
    let directory = scratch("monte-carlo");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/crane_loading.emtm");
    let run = emtm_in(
        &directory,
        &[
            "run",
            model.to_str().expect("path"),
            "--samples",
            "12",
            "--results",
            "mc",
            "--quiet",
        ],
    );
    assert!(run.status.success(), "{}", stderr_of(&run));

    let output = emtm_in(
        &directory,
        &["plot", "mc/summary.json", "--exceedance", "-o", "plots"],
    );
    assert_success(&output);
    let files = written_files(&output);
    assert!(
        files.iter().any(|f| f == "plots/exceedance-peak_lift.svg"),
        "{files:?}"
    );
    let svg = read(&directory.join("plots/exceedance-peak_lift.svg"));
    assert_well_formed_svg(&svg);
    let texts = svg_texts(&svg);
    assert!(
        texts
            .iter()
            .any(|t| t.contains("P(peak_lift &gt; x), n = 12")),
        "{texts:?}"
    );

    let (header, rows) = csv_rows(&read(&directory.join("mc/samples.csv")));
    let column = |name: &str| -> Vec<f64> {
        let index = header
            .iter()
            .position(|c| c.starts_with(name))
            .unwrap_or_else(|| panic!("{name} not in {header:?}"));
        rows.iter()
            .filter(|row| row[1] == "ok")
            .map(|row| row[index].parse().expect("number"))
            .collect()
    };
    let expected = pearson(&column("c_cyl ["), &column("peak_lift ["));
    let output = emtm_in(
        &directory,
        &[
            "plot",
            "mc/samples.csv",
            "--x",
            "c_cyl",
            "--y",
            "peak_lift",
            "-o",
            "scatter",
        ],
    );
    assert_success(&output);
    assert_eq!(
        written_files(&output),
        vec!["scatter/scatter-peak_lift-vs-c_cyl.svg"]
    );
    let svg = read(&directory.join("scatter/scatter-peak_lift-vs-c_cyl.svg"));
    assert_well_formed_svg(&svg);
    let title = svg_texts(&svg)
        .into_iter()
        .find(|t| t.starts_with("peak_lift against c_cyl: r = "))
        .expect("title with r");
    let shown: f64 = title["peak_lift against c_cyl: r = ".len()..]
        .split(',')
        .next()
        .expect("r")
        .parse()
        .expect("r is a number");
    assert!(
        (shown - expected).abs() <= 5e-4 * expected.abs().max(1e-3),
        "{title}: r = {expected} by hand"
    );
    assert!(title.ends_with("n = 12"), "{title}");
    // One point per sample.
    assert_eq!(svg.matches("<circle ").count(), 12);

    // The bitmap backend draws the log axis and the markers too.
    let output = emtm_in(
        &directory,
        &[
            "plot",
            "mc/summary.json",
            "mc/samples.csv",
            "--x",
            "c_cyl",
            "--y",
            "peak_lift",
            "--exceedance",
            "--format",
            "png",
            "-o",
            "png",
        ],
    );
    assert_success(&output);
    let files = written_files(&output);
    for expected in [
        "png/exceedance-peak_lift.png",
        "png/scatter-peak_lift-vs-c_cyl.png",
    ] {
        assert!(
            files.iter().any(|f| f == expected),
            "{expected} not in {files:?}"
        );
        assert_png_of_size(&std::fs::read(directory.join(expected)).expect("png"));
    }

    // By default every summary against every factor column the summary beside it names.
    let output = emtm_in(&directory, &["plot", "mc/samples.csv", "-o", "all"]);
    assert_success(&output);
    let n_factor_columns = header
        .iter()
        .filter(|c| {
            ["m_cargo", "c_cyl", "v_lift", "v_fold"]
                .iter()
                .any(|f| c.starts_with(f))
        })
        .count();
    assert_eq!(written_files(&output).len(), 4 * n_factor_columns);
    std::fs::remove_dir_all(&directory).expect("cleanup");
}
