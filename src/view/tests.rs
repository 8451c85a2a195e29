//! The frames against the models' own outputs for the same points, and bad input.

use std::path::{Path, PathBuf};

use clap::Parser;

use super::frames::{self, Frames};
use crate::cli::{Cli, Command, ViewArgs};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-view-unit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// `emtm run MODEL -o CSV EXTRA..` in process.
fn run(model: &Path, csv: &Path, extra: &[&str]) {
    let mut argv: Vec<String> = vec!["emtm".into(), "run".into(), model.display().to_string()];
    argv.extend(["-o".into(), csv.display().to_string()]);
    argv.extend(extra.iter().map(|s| s.to_string()));
    let Command::Run(args) = Cli::try_parse_from(argv).expect("run arguments").command else {
        panic!("not a run");
    };
    let code = crate::run::run(&args).expect("the run");
    assert_eq!(code, std::process::ExitCode::SUCCESS);
}

fn view_args(argv: &[&str]) -> ViewArgs {
    let mut all = vec!["emtm", "view"];
    all.extend(argv);
    let Command::View(args) = Cli::try_parse_from(all).expect("view arguments").command else {
        panic!("not a view");
    };
    *args
}

/// The model's system, the trajectory's frames and the trajectory's text.
fn frames_of(model: &Path, csv: &Path) -> (emtm_compiler::pipeline::System, Frames, String) {
    let args = view_args(&[
        &model.display().to_string(),
        &csv.display().to_string(),
        "-o",
        "unused.html",
    ]);
    let (compiled, _, _) = crate::run::compile_model(&args.model).expect("compile");
    let system = compiled.expect("the model compiles").system;
    let text = std::fs::read_to_string(csv).expect("csv");
    let frames = frames::compute(&system, &text, csv, &[], usize::MAX).expect("frames");
    (system, frames, text)
}

/// The column `name` of a trajectory, by full header name.
fn column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let index = header.iter().position(|h| *h == name).expect(name);
    lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            l.split(',')
                .nth(index)
                .expect("field")
                .parse()
                .expect("number")
        })
        .collect()
}

fn point(system: &emtm_compiler::pipeline::System, body: &str, name: &str) -> usize {
    let index = system
        .figure
        .bodies
        .iter()
        .position(|b| b.name == body)
        .expect(body);
    let p = system.figure.bodies[index]
        .points
        .iter()
        .position(|p| p.name == name)
        .expect(name);
    Frames::body_offset(system, index) + frames::BODY_POSE_LEN + 3 * p
}

#[test]
fn view_crane_tip_agrees_with_the_models_tip_outputs_at_every_row() {
    let dir = scratch("crane");
    let csv = dir.join("run.csv");
    let model = Path::new("examples/crane.emtm");
    run(model, &csv, &[]);
    let (system, frames, text) = frames_of(model, &csv);
    let height = column(&text, "tip_height [m]");
    let reach = column(&text, "reach [m]");
    assert_eq!(frames.rows(), height.len());
    assert!(frames.rows() > 100, "{} rows", frames.rows());
    let tip = point(&system, "jib", "tip");
    let cargo = Frames::point_mass_offset(&system, 0);
    assert_eq!(system.figure.point_masses[0].name, "cargo");
    let mut moved = 0.0_f64;
    for row in 0..frames.rows() {
        let values = frames.row(row);
        let p = &values[tip..tip + 3];
        assert!(
            (p[2] - height[row]).abs() < 1e-9,
            "row {row}: tip z {} vs tip_height {}",
            p[2],
            height[row]
        );
        let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        assert!((norm - reach[row]).abs() < 1e-9, "row {row}: reach");
        // The cargo rides at the jib tip; its mass is the parameter's.
        for k in 0..3 {
            assert!((values[cargo + k] - p[k]).abs() < 1e-12, "row {row}: cargo");
        }
        assert_eq!(values[cargo + 3], 250.0);
        moved = moved.max((p[2] - height[0]).abs());
    }
    // The run does move the tip, so the agreement is not that of a still picture.
    assert!(moved > 0.05, "the tip moved {moved} m");
}

#[test]
fn view_double_pendulum_tip_agrees_with_its_outputs() {
    let dir = scratch("double");
    let csv = dir.join("run.csv");
    let model = Path::new("examples/double_pendulum.emtm");
    run(model, &csv, &["--t-end", "2s"]);
    let (system, frames, text) = frames_of(model, &csv);
    let x = column(&text, "tip_x [m]");
    let z = column(&text, "tip_z [m]");
    let tip = point(&system, "lower", "tip");
    for row in 0..frames.rows() {
        let p = &frames.row(row)[tip..tip + 3];
        assert!(
            (p[0] - x[row]).abs() < 1e-9,
            "row {row}: x {} vs {}",
            p[0],
            x[row]
        );
        assert!(
            (p[2] - z[row]).abs() < 1e-9,
            "row {row}: z {} vs {}",
            p[2],
            z[row]
        );
    }
}

#[test]
fn view_spring_ends_are_the_anchor_and_the_pendulum_tip_by_hand_at_every_row() {
    let dir = scratch("spring");
    let csv = dir.join("run.csv");
    let model = Path::new("tests/view/spring_pendulum.emtm");
    run(model, &csv, &["--t-end", "2s"]);
    let (system, frames, text) = frames_of(model, &csv);
    assert_eq!(system.figure.elements.len(), 1);
    assert_eq!(system.figure.elements[0].name, "pull");
    assert_eq!(system.figure.world_markers[0].name, "anchor");
    let theta = column(&text, "theta");
    let spring = Frames::element_offset(&system, 0);
    let marker = Frames::world_marker_offset(&system, 0);
    assert_eq!(marker + 3, frames.stride);
    let mut swing = 0.0_f64;
    for (row, &q) in theta.iter().enumerate() {
        let values = frames.row(row);
        // A revolute joint about y at the origin turns [0, 0, -1 m] into (-sin θ, 0, -cos θ).
        let tip = [-q.sin(), 0.0, -q.cos()];
        for k in 0..3 {
            assert!(
                (values[spring + k] - [0.6, 0.0, 0.2][k]).abs() < 1e-12,
                "row {row}: anchor"
            );
            assert!(
                (values[spring + 3 + k] - tip[k]).abs() < 1e-12,
                "row {row}: tip"
            );
            assert_eq!(
                values[marker + k],
                values[spring + k],
                "row {row}: world.anchor"
            );
        }
        swing = swing.max((q - theta[0]).abs());
    }
    assert!(swing > 0.2, "the pendulum swung {swing} rad");
}

/// The error `emtm view` gives, with its causes.
fn view_error(model: &Path, csv: &Path, extra: &[&str]) -> String {
    let mut argv = vec![model.to_str().expect("path"), csv.to_str().expect("path")];
    argv.extend(["-o", "unused.html"]);
    argv.extend(extra);
    let args = view_args(&argv);
    let (compiled, _, _) = crate::run::compile_model(&args.model).expect("compile");
    let system = compiled.expect("the model compiles").system;
    match super::build(&system, &args) {
        Ok(_) => panic!("no error"),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn view_refuses_bad_trajectories_naming_the_file_and_what_is_missing() {
    let dir = scratch("bad");
    let crane = Path::new("examples/crane.emtm");
    let short = dir.join("short.csv");
    run(crane, &short, &["--t-end", "0.05s"]);
    let header = std::fs::read_to_string(&short).expect("csv");
    let header = format!("{}\n", header.lines().next().expect("header"));
    let cases: [(&str, &str, &[&str]); 4] = [
        ("empty.csv", "", &["empty.csv is empty"]),
        (
            "header.csv",
            &header,
            &["header.csv has a header but no rows"],
        ),
        (
            "other.csv",
            "time,x,y\n0,1,2\n",
            &[
                "other.csv lacks the state columns `slew`",
                "`p_fold` of model `LoaderCrane`",
            ],
        ),
        (
            "outputs.csv",
            "time,slew,lift,fold,der(slew),der(lift),der(fold),p_lift,p_fold,speed [m/s]\n0,0,0,0,0,0,0,0,0,0\n",
            &[
                "outputs.csv was not written by model `LoaderCrane`",
                "column 10 is `speed [m/s]`",
                "`reach [m]`",
            ],
        ),
    ];
    for (name, text, wanted) in cases {
        let csv = dir.join(name);
        std::fs::write(&csv, text).expect("write");
        let message = view_error(crane, &csv, &[]);
        for w in wanted {
            assert!(message.contains(w), "{name}: `{w}` not in: {message}");
        }
    }
    // Another model's trajectory.
    let pendulum = dir.join("pendulum.csv");
    run(
        Path::new("examples/pendulum.emtm"),
        &pendulum,
        &["--t-end", "0.1s"],
    );
    let message = view_error(crane, &pendulum, &[]);
    assert!(
        message.contains("pendulum.csv lacks the state columns `slew`"),
        "{message}"
    );
    // A file of many columns is named by its first ones.
    let wide = dir.join("wide.csv");
    let names: Vec<String> = (0..40).map(|i| format!("c{i}")).collect();
    std::fs::write(&wide, format!("time,{}\n", names.join(","))).expect("write");
    let message = view_error(crane, &wide, &[]);
    assert!(message.contains("c11, … (28 more)"), "{message}");
    assert!(!message.contains("c12"), "{message}");
    // A missing file.
    let message = view_error(crane, &dir.join("absent.csv"), &[]);
    assert!(message.contains("absent.csv"), "{message}");
}

#[test]
fn view_refuses_a_model_without_bodies_and_bad_plot_or_event_files() {
    let dir = scratch("nobody");
    let arenstorf = Path::new("examples/arenstorf.emtm");
    let csv = dir.join("orbit.csv");
    std::fs::write(&csv, "time\n0\n").expect("write");
    let message = view_error(arenstorf, &csv, &[]);
    assert!(
        message.contains("model `Arenstorf` in examples/arenstorf.emtm has no bodies"),
        "{message}"
    );

    let crane = Path::new("examples/crane.emtm");
    let run_csv = dir.join("run.csv");
    run(crane, &run_csv, &["--t-end", "0.05s"]);
    let message = view_error(crane, &run_csv, &["--plot", "nothing"]);
    assert!(
        message.contains("run.csv has no column `nothing`"),
        "{message}"
    );
    let events = dir.join("events.csv");
    std::fs::write(&events, "a,b\n1,2\n").expect("write");
    let shown = events.display().to_string();
    let message = view_error(crane, &run_csv, &["--events", &shown]);
    assert!(
        message.contains("events.csv is not an event log"),
        "{message}"
    );
}

#[test]
fn view_page_is_self_contained_and_names_cannot_end_its_script() {
    let dir = scratch("page");
    let crane = Path::new("examples/crane.emtm");
    let csv = dir.join("run.csv");
    run(crane, &csv, &["--t-end", "0.1s"]);
    let events = dir.join("events.csv");
    std::fs::write(
        &events,
        "seq,time,round,event,cause,values,before,after,reinit,log,stop,warning\n\
         1,0.05,0,lift.stop,time,,,,,\"done, </script><b>now</b>\",,\n",
    )
    .expect("write");
    let args = view_args(&[
        "examples/crane.emtm",
        csv.to_str().expect("path"),
        "-o",
        "unused.html",
        "--plot",
        "tip_height,lift_force [kN]",
        "--events",
        events.to_str().expect("path"),
    ]);
    let (compiled, _, _) = crate::run::compile_model(&args.model).expect("compile");
    let page = super::build(&compiled.expect("compiles").system, &args).expect("page");
    let html = page.html;
    assert_eq!(
        html.matches("</script>").count(),
        2,
        "only the two script elements close"
    );
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network"
    );
    assert!(html.contains("\"event\":\"lift.stop\""));
    assert!(html.contains("done, \\u003c/script>\\u003cb>now\\u003c/b>"));
    assert!(html.contains("\"name\":\"tip_height [m]\""));
    assert!(html.contains("\"name\":\"lift_force [kN]\""));
    assert_eq!(page.frames, 11);
}
