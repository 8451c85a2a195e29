//! `plot` end to end in the process: real files in a temporary directory, the SVG checked as
//! well-formed text with the expected title and labels, the PNG by its signature and size.

use std::path::{Path, PathBuf};

use super::figure::{HEIGHT, WIDTH};
use super::summary_file::tests::CRANE_SUMMARY;
use super::trajectory::tests::CRANE_CSV;
use super::*;

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let directory =
        std::env::temp_dir().join(format!("emtm-plot-unit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("temp dir");
    directory
}

fn args(inputs: &[&Path], output: &Path, format: PlotFormat, columns: &[&str]) -> PlotArgs {
    PlotArgs {
        inputs: inputs.iter().map(|path| path.to_path_buf()).collect(),
        output: output.to_path_buf(),
        format,
        columns: columns.iter().map(|column| column.to_string()).collect(),
        y: Vec::new(),
        x: None,
        events: None,
        exceedance: false,
    }
}

fn listing(directory: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(directory)
        .expect("output directory")
        .map(|entry| {
            entry
                .expect("entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}

/// A small XML well-formedness check: tags balance and nest, and text holds no bare `<` or
/// `&` (plotters escapes both).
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
                    .any(|e| entity.starts_with(e)),
                "bare & in {between:?}"
            );
        }
        let end = rest[start..].find('>').expect("tag closed") + start;
        let tag = &rest[start + 1..end];
        assert!(!tag.contains('<'), "< inside a tag: {tag}");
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

/// The PNG signature, then the IHDR chunk with width and height (big-endian).
fn assert_png_of_size(bytes: &[u8]) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let width = u32::from_be_bytes(bytes[16..20].try_into().expect("4 bytes"));
    let height = u32::from_be_bytes(bytes[20..24].try_into().expect("4 bytes"));
    assert_eq!((width, height), (WIDTH, HEIGHT));
}

fn write_summary(directory: &Path) -> PathBuf {
    let path = directory.join("summary.json");
    std::fs::write(&path, CRANE_SUMMARY).expect("write summary");
    path
}

#[test]
fn a_summary_becomes_svg_histograms_and_rainflow_plots() {
    let directory = scratch("summary-svg");
    let summary = write_summary(&directory);
    let output = directory.join("plots");
    let code = plot(&args(&[&summary], &output, PlotFormat::Svg, &[])).expect("plots");
    assert_eq!(code, ExitCode::SUCCESS);
    assert_eq!(
        listing(&output),
        vec![
            "factor-payload.svg",
            "peak_lift.svg",
            "rainflow-fold_blocks.svg",
            "rainflow-lift_blocks.svg"
        ]
    );
    let peak = std::fs::read_to_string(output.join("peak_lift.svg")).expect("svg");
    assert_well_formed_svg(&peak);
    for expected in [
        "CraneLoading: peak_lift (max), n = 1000, 2 NaN",
        "peak_lift [kN]",
        "density [1/kN]",
        "normal (mean 12.3 kN, sd 0.8 kN), KS 0.02",
        "mean 12.3 kN",
        "P(&gt; 14 kN) = 0.03 [0.021, 0.043]",
    ] {
        assert!(peak.contains(expected), "{expected} missing");
    }
    let heat = std::fs::read_to_string(output.join("rainflow-lift_blocks.svg")).expect("svg");
    assert_well_formed_svg(&heat);
    for expected in [
        "rainflow lift_blocks, 14 cycles",
        "lift_blocks range [kN]",
        "lift_blocks mean [kN]",
        "cycles",
    ] {
        assert!(heat.contains(expected), "{expected} missing");
    }
    // The cell holding the most cycles (10) is the top colour of the scale.
    assert!(heat.contains("fill=\"#FDE725\""), "no top-colour cell");
    let bars = std::fs::read_to_string(output.join("rainflow-fold_blocks.svg")).expect("svg");
    assert_well_formed_svg(&bars);
    assert!(bars.contains("fold_blocks range [kN]"));
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn png_files_have_the_signature_and_the_size() {
    let directory = scratch("png");
    let summary = write_summary(&directory);
    let csv = directory.join("crane.csv");
    std::fs::write(&csv, CRANE_CSV).expect("write csv");
    let output = directory.join("plots");
    plot(&args(&[&summary, &csv], &output, PlotFormat::Png, &[])).expect("plots");
    let names = listing(&output);
    assert_eq!(names.len(), 6, "{names:?}");
    for name in names {
        assert!(name.ends_with(".png"), "{name}");
        let bytes = std::fs::read(output.join(&name)).expect("png");
        assert_png_of_size(&bytes);
    }
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn one_trajectory_gives_one_series_plot_per_output() {
    let directory = scratch("single");
    let csv = directory.join("crane.csv");
    std::fs::write(&csv, CRANE_CSV).expect("write csv");
    let output = directory.join("plots");
    plot(&args(&[&csv], &output, PlotFormat::Svg, &[])).expect("plots");
    assert_eq!(
        listing(&output),
        vec!["series-lift_force.svg", "series-tip_height.svg"]
    );
    let svg = std::fs::read_to_string(output.join("series-lift_force.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    for expected in ["crane.csv: lift_force", "lift_force [kN]", "time [s]"] {
        assert!(svg.contains(expected), "{expected} missing");
    }
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn a_directory_of_trajectories_gives_bands() {
    let directory = scratch("ensemble");
    let trajectories = directory.join("trajectories");
    std::fs::create_dir_all(&trajectories).expect("dir");
    for (index, slope) in [1.0, 2.0, 3.0].into_iter().enumerate() {
        let end = if index == 1 { 2.0 } else { 1.0 };
        let mut text = String::from("time,x,force [kN],segment\n");
        for step in 0..=10 {
            let t = end * f64::from(step) / 10.0;
            text.push_str(&format!("{t},{t},{},0\n", slope * t));
        }
        std::fs::write(trajectories.join(format!("sample-{index:05}.csv")), text).expect("csv");
    }
    let output = directory.join("plots");
    plot(&args(
        &[&trajectories],
        &output,
        PlotFormat::Svg,
        &["force", "x"],
    ))
    .expect("plots");
    assert_eq!(listing(&output), vec!["series-force.svg", "series-x.svg"]);
    let svg = std::fs::read_to_string(output.join("series-force.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    for expected in [
        "force: 3 trajectories, median and 5 %–95 % band",
        "force [kN]",
        "median",
        "trajectories (3)",
    ] {
        assert!(svg.contains(expected), "{expected} missing");
    }
    assert!(svg.contains("<polygon"), "no band drawn");
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn bad_inputs_are_errors_naming_the_file() {
    let directory = scratch("errors");
    let output = directory.join("plots");

    let missing = directory.join("missing.json");
    let error = plot(&args(&[&missing], &output, PlotFormat::Svg, &[])).expect_err("missing");
    let message = format!("{error:#}");
    assert!(
        message.contains("cannot read") && message.contains("missing.json"),
        "{message}"
    );

    let other = directory.join("config.json");
    std::fs::write(&other, r#"{"solver": "dopri5"}"#).expect("write");
    let message = format!(
        "{:#}",
        plot(&args(&[&other], &output, PlotFormat::Svg, &[])).expect_err("not a summary")
    );
    assert!(
        message.contains("config.json is not an emtm summary"),
        "{message}"
    );

    let csv = directory.join("crane.csv");
    std::fs::write(&csv, CRANE_CSV).expect("write csv");
    let message = format!(
        "{:#}",
        plot(&args(&[&csv], &output, PlotFormat::Svg, &["hook_load"])).expect_err("unknown column")
    );
    assert!(
        message.contains("crane.csv has no column `hook_load`"),
        "{message}"
    );

    let not_csv = directory.join("notes.txt");
    std::fs::write(&not_csv, "hello\n").expect("write");
    let message = format!(
        "{:#}",
        plot(&args(&[&not_csv], &output, PlotFormat::Svg, &[])).expect_err("text")
    );
    assert!(
        message.contains("notes.txt: the first column is `hello`"),
        "{message}"
    );

    // Nothing was written for any of them: inputs are checked first.
    assert!(!output.exists());
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn quantities_without_values_are_skipped_and_nothing_to_plot_is_an_error() {
    let directory = scratch("empty");
    let summary = directory.join("summary.json");
    std::fs::write(
        &summary,
        r#"{"format": "emtm-summary-1", "model": "M", "partial": true,
            "summaries": [{"name": "never", "unit": "kN", "n": 0, "n_nan": 5}]}"#,
    )
    .expect("write");
    let output = directory.join("plots");
    let message = format!(
        "{:#}",
        plot(&args(&[&summary], &output, PlotFormat::Svg, &[])).expect_err("nothing")
    );
    assert_eq!(message, "nothing to plot in the inputs");
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

#[test]
fn a_summary_without_the_json_extension_is_sniffed() {
    let directory = scratch("sniff");
    let summary = directory.join("result.out");
    std::fs::write(&summary, CRANE_SUMMARY).expect("write");
    let output = directory.join("plots");
    plot(&args(&[&summary], &output, PlotFormat::Svg, &[])).expect("plots");
    assert!(output.join("peak_lift.svg").exists());
    std::fs::remove_dir_all(&directory).expect("cleanup");
}
