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

fn plot_args(inputs: &[&Path], output: &Path) -> PlotArgs {
    args(inputs, output, PlotFormat::Svg, &[])
}

/// The point counts of the SVG's polylines drawn in `colour` (`#RRGGBB`) at full opacity
/// and width 2: the data lines of a signal, and its legend sample (2 points).
fn polyline_lengths(svg: &str, colour: &str) -> Vec<usize> {
    let marker = format!("opacity=\"1\" stroke=\"{colour}\" stroke-width=\"2\" points=\"");
    svg.match_indices(&marker)
        .map(|(at, _)| {
            let points = &svg[at + marker.len()..];
            let end = points.find('"').expect("points closed");
            points[..end].split_whitespace().count()
        })
        .collect()
}

/// The `points` of the longest polyline in `colour`, as pixel pairs.
fn longest_polyline(svg: &str, colour: &str) -> Vec<(f64, f64)> {
    let marker = format!("stroke=\"{colour}\" stroke-width=\"2\" points=\"");
    svg.match_indices(&marker)
        .map(|(at, _)| {
            let points = &svg[at + marker.len()..];
            let end = points.find('"').expect("points closed");
            points[..end]
                .split_whitespace()
                .map(|pair| {
                    let (x, y) = pair.split_once(',').expect("x,y");
                    (x.parse().expect("x"), y.parse().expect("y"))
                })
                .collect::<Vec<(f64, f64)>>()
        })
        .max_by_key(Vec::len)
        .unwrap_or_default()
}

/// How many `<circle` elements are filled with `colour`.
fn filled_circles(svg: &str, colour: &str) -> usize {
    svg.split("<circle ")
        .skip(1)
        .filter(|tag| {
            tag[..tag.find('>').unwrap_or(tag.len())].contains(&format!("fill=\"{colour}\""))
        })
        .count()
}

fn text_count(svg: &str, text: &str) -> usize {
    svg.matches(&format!(">\n{text}\n</text>")).count()
}

const RED: &str = "#D62728";
const GREEN: &str = "#2CA02C";
const PURPLE: &str = "#9467BD";
const BLUE: &str = "#1F77B4";

/// Two forces in kN and a height in m, five rows: a panel for the forces (two lines) and
/// one for the height; the run's events at t = 1 and 3 are named in both panels, the one at
/// t = 10 lies past the run and is left out.
#[test]
fn several_signals_are_panels_by_unit_with_the_events() {
    let directory = scratch("signals");
    let csv = directory.join("run.csv");
    std::fs::write(
        &csv,
        "time,a [kN],b [kN],h [m],segment\n0,0,1,5,0\n1,1,2,5,0\n2,2,1,5,0\n3,3,0,5,1\n4,4,1,5,1\n",
    )
    .expect("csv");
    let events = directory.join("events.csv");
    std::fs::write(
        &events,
        "seq,time,round,event,cause,values,before,after,reinit,log,stop,warning\n\
0,1,1,lift_up,time,,,,,\"a, b\",,\n1,3,1,release,time,,,,,,,\n2,10,1,late,time,,,,,,,\n",
    )
    .expect("events");
    let output = directory.join("plots");
    let mut request = plot_args(&[&csv], &output);
    request.y = vec!["a".to_string(), "b".to_string(), "h".to_string()];
    request.events = Some(events);
    plot(&request).expect("plots");
    assert_eq!(listing(&output), vec!["series-a-b-h.svg"]);
    let svg = std::fs::read_to_string(output.join("series-a-b-h.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    for expected in ["run.csv: a, b, h", "a, b [kN]", "h [m]", "time [s]"] {
        assert_eq!(text_count(&svg, expected), 1, "{expected}");
    }
    // Each signal: its line through the 5 rows, and its legend sample.
    assert_eq!(polyline_lengths(&svg, RED), vec![5, 2]);
    assert_eq!(polyline_lengths(&svg, GREEN), vec![5, 2]);
    assert_eq!(polyline_lengths(&svg, PURPLE), vec![5, 2]);
    // Event names in each of the two panels; the late one not at all.
    assert_eq!(text_count(&svg, "lift_up"), 2);
    assert_eq!(text_count(&svg, "release"), 2);
    assert_eq!(text_count(&svg, "late"), 0);
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// A 10 m × 5 m rectangle drawn to scale: its pixel width is twice its pixel height.
#[test]
fn an_xy_path_of_lengths_is_drawn_to_scale() {
    let directory = scratch("xy");
    let csv = directory.join("path.csv");
    std::fs::write(
        &csv,
        "time,cargo_x [m],cargo_z [m]\n0,0,0\n1,10,0\n2,10,5\n3,0,5\n4,0,0\n",
    )
    .expect("csv");
    let output = directory.join("plots");
    let mut request = plot_args(&[&csv], &output);
    request.x = Some("cargo_x".to_string());
    request.y = vec!["cargo_z".to_string()];
    plot(&request).expect("plots");
    assert_eq!(listing(&output), vec!["xy-cargo_z-vs-cargo_x.svg"]);
    let svg = std::fs::read_to_string(output.join("xy-cargo_z-vs-cargo_x.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    assert_eq!(
        text_count(&svg, "path.csv: cargo_z against cargo_x, to scale"),
        1
    );
    assert_eq!(text_count(&svg, "cargo_x [m]"), 1);
    assert_eq!(text_count(&svg, "cargo_z [m]"), 1);
    let corners = longest_polyline(&svg, RED);
    assert_eq!(corners.len(), 5);
    let width = (corners[1].0 - corners[0].0).abs();
    let height = (corners[2].1 - corners[1].1).abs();
    assert!(width > 100.0, "{corners:?}");
    // Each corner is rounded to a pixel, so width and height are each within 1 px.
    assert!(
        (width / height - 2.0).abs() < 3.0 / height,
        "{width} × {height}"
    );
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// The crane's peak_lift: 7 class edges, all with values above (1000 … 5 of 1000), drawn as
/// 7 points plus the legend's; the threshold 14 kN as a cross; no plot for the factor.
#[test]
fn exceedance_plots_show_every_edge_with_its_interval() {
    let directory = scratch("exceedance");
    let summary = write_summary(&directory);
    let output = directory.join("plots");
    let mut request = plot_args(&[&summary], &output);
    request.exceedance = true;
    plot(&request).expect("plots");
    let names = listing(&output);
    assert!(
        names.contains(&"exceedance-peak_lift.svg".to_string()),
        "{names:?}"
    );
    assert!(
        !names.iter().any(|name| name.contains("exceedance-payload")),
        "{names:?}"
    );
    let svg = std::fs::read_to_string(output.join("exceedance-peak_lift.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    for expected in [
        "CraneLoading: P(peak_lift &gt; x), n = 1000",
        "P(peak_lift &gt; x)",
        "peak_lift [kN]",
        "at the class edges, 95 % Wilson interval",
        "model thresholds (exact counts), 95 % Wilson interval",
    ] {
        assert_eq!(text_count(&svg, expected), 1, "{expected}");
    }
    assert_eq!(filled_circles(&svg, BLUE), 7 + 1);
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// `samples.csv` beside its `summary.json`: the summary peak_lift against the factor
/// payload, one point per completed sample, r in the title.
#[test]
fn a_samples_table_scatters_summaries_against_factors() {
    let directory = scratch("scatter");
    write_summary(&directory);
    let samples = directory.join("samples.csv");
    std::fs::write(&samples, super::samples_file::tests::SAMPLES).expect("samples");
    let output = directory.join("plots");
    plot(&plot_args(&[&samples], &output)).expect("plots");
    assert_eq!(listing(&output), vec!["scatter-peak_lift-vs-payload.svg"]);
    let svg =
        std::fs::read_to_string(output.join("scatter-peak_lift-vs-payload.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    assert_eq!(
        text_count(
            &svg,
            "peak_lift against payload: r = 0.7182, n = 4, 1 failed"
        ),
        1
    );
    assert_eq!(text_count(&svg, "payload [t]"), 1);
    assert_eq!(filled_circles(&svg, BLUE), 4);
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// A summary of one sample has no histogram; it is drawn as one class around the value.
#[test]
fn a_single_sample_summary_is_drawn() {
    let directory = scratch("single-sample");
    let summary = directory.join("summary.json");
    std::fs::write(
        &summary,
        r#"{"format": "emtm-summary-1", "model": "M", "samples": 1, "completed": 1,
            "summaries": [{"name": "peak", "unit": "kN", "kind": "max", "n": 1, "n_nan": 0,
                           "mean": 3.0, "min": 3.0, "max": 3.0}]}"#,
    )
    .expect("write");
    let output = directory.join("plots");
    let mut request = plot_args(&[&summary], &output);
    request.exceedance = true;
    plot(&request).expect("plots");
    assert_eq!(listing(&output), vec!["exceedance-peak.svg", "peak.svg"]);
    let svg = std::fs::read_to_string(output.join("peak.svg")).expect("svg");
    assert_well_formed_svg(&svg);
    assert_eq!(text_count(&svg, "the single value, 3 kN"), 1);
    assert_eq!(text_count(&svg, "M: peak (max), n = 1"), 1);
    let svg = std::fs::read_to_string(output.join("exceedance-peak.svg")).expect("svg");
    assert_eq!(text_count(&svg, "no value above: 95 % upper bound"), 1);
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// Options that ask for what the inputs do not hold, and names that do not exist, are
/// errors naming the file, before anything is written.
#[test]
fn new_options_refuse_what_the_inputs_do_not_hold() {
    let directory = scratch("option-errors");
    let output = directory.join("plots");
    let csv = directory.join("crane.csv");
    std::fs::write(&csv, CRANE_CSV).expect("csv");
    let other = directory.join("other.csv");
    std::fs::write(&other, CRANE_CSV).expect("csv");
    let events = directory.join("events.csv");
    std::fs::write(&events, "seq,time,round,event\n0,0.2,1,go\n").expect("events");
    let summary = write_summary(&directory);
    let samples = directory.join("samples.csv");
    std::fs::write(&samples, super::samples_file::tests::SAMPLES).expect("samples");
    let lonely = directory.join("lonely");
    std::fs::create_dir_all(&lonely).expect("dir");
    let lonely_samples = lonely.join("samples.csv");
    std::fs::write(&lonely_samples, super::samples_file::tests::SAMPLES).expect("samples");

    let message = |request: PlotArgs| format!("{:#}", plot(&request).expect_err("refused"));
    let mut request = plot_args(&[&events], &output);
    assert!(message(request).contains("events.csv is an event log: give it with --events"));
    request = plot_args(&[&csv, &other], &output);
    request.events = Some(events.clone());
    assert!(message(request).contains("is the log of one run, and 2 trajectories are given"));
    request = plot_args(&[&csv], &output);
    request.exceedance = true;
    assert!(message(request).contains("--exceedance plots the summaries of summary.json"));
    request = plot_args(&[&csv], &output);
    request.y = vec!["lift_forse".to_string()];
    let text = message(request);
    assert!(
        text.contains("crane.csv has no column `lift_forse`")
            && text.ends_with("did you mean `lift_force`?"),
        "{text}"
    );
    request = plot_args(&[&summary], &output);
    request.y = vec!["peak_lift".to_string()];
    assert!(message(request).contains("--x and --y name columns of trajectory CSV"));
    request = plot_args(&[&lonely_samples], &output);
    assert!(message(request).contains("no summary.json beside it tells factors from summaries"));
    request = plot_args(&[&samples], &output);
    request.x = Some("payload".to_string());
    request.y = vec!["peak_lfit".to_string()];
    let text = message(request);
    assert!(text.contains("did you mean `peak_lift`?"), "{text}");
    request = plot_args(&[&csv], &output);
    request.x = Some("lift_force".to_string());
    request.y = vec!["lift_force".to_string()];
    assert!(message(request).contains("is also the only --y column"));
    assert!(!output.exists());
    std::fs::remove_dir_all(&directory).expect("cleanup");
}

/// A trajectory of one row: its point is drawn as a dot (a line through one point would draw
/// nothing), on axes around it.
#[test]
fn a_single_row_is_drawn_as_a_dot() {
    let directory = scratch("single-row");
    let csv = directory.join("one.csv");
    std::fs::write(&csv, "time,x [m],y [m]\n0,1,2\n").expect("csv");
    let output = directory.join("plots");
    plot(&plot_args(&[&csv], &output)).expect("plots");
    let mut request = plot_args(&[&csv], &output);
    request.x = Some("x".to_string());
    request.y = vec!["y".to_string()];
    plot(&request).expect("plots");
    assert_eq!(
        listing(&output),
        vec!["series-x.svg", "series-y.svg", "xy-y-vs-x.svg"]
    );
    let series = std::fs::read_to_string(output.join("series-y.svg")).expect("svg");
    assert_eq!(filled_circles(&series, BLUE), 1);
    let path = std::fs::read_to_string(output.join("xy-y-vs-x.svg")).expect("svg");
    assert_eq!(filled_circles(&path, RED), 1);
    std::fs::remove_dir_all(&directory).expect("cleanup");
}
