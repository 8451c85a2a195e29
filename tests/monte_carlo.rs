//! Monte-Carlo runs end to end (`emtm run --samples`): sampled statistics against closed
//! forms, per-sample reductions against the exact trajectory, bit-identical results for any
//! thread count and any split into shards, replay of one sample, failed samples, Ctrl-C, and
//! rainflow counting of the ASTM E1049 history.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::Value;

const OSCILLATOR: &str = "tests/monte_carlo/oscillator.emtm";

/// How long a run may take to start writing samples before the test fails.
const GUARD: std::time::Duration = std::time::Duration::from_secs(60);

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-mc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// `emtm args` in this process; it must succeed.
fn run_ok(args: &[&str]) {
    let code = common::emtm_in_process(args);
    assert_eq!(code, ExitCode::SUCCESS, "emtm {args:?} failed");
}

/// `emtm args` as a process, for its messages; it must succeed.
fn run_ok_spawned(args: &[&str]) -> std::process::Output {
    let out = common::emtm(args);
    assert!(
        out.status.success(),
        "emtm {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Run the oscillator's Monte Carlo into a fresh scratch directory `name`, with `args` added.
fn run_oscillator(name: &str, samples: &str, args: &[&str]) -> PathBuf {
    let dir = scratch(name);
    let dir_text = dir.display().to_string();
    let mut all = vec![
        "run",
        OSCILLATOR,
        "--results",
        &dir_text,
        "--samples",
        samples,
        "--quiet",
    ];
    all.extend_from_slice(args);
    run_ok(&all);
    dir
}

fn summary(dir: &Path, file: &str) -> Value {
    let text = std::fs::read_to_string(dir.join(file)).expect("summary written");
    serde_json::from_str(&text).expect("summary is JSON")
}

fn quantity<'a>(summary: &'a Value, name: &str) -> &'a Value {
    summary["summaries"]
        .as_array()
        .and_then(|all| all.iter().find(|q| q["name"] == name))
        .unwrap_or_else(|| panic!("no summary `{name}`"))
}

fn f(value: &Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("not a number: {value}"))
}

/// The standard normal quantile, by bisection on the CDF (an independent implementation).
fn normal_quantile(p: f64) -> f64 {
    let cdf = |z: f64| 0.5 * libm_erfc(-z / std::f64::consts::SQRT_2);
    let (mut lo, mut hi) = (-10.0_f64, 10.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// erfc by its continued fraction / series (Numerical Recipes' erfc Chebyshev fit, 1.2e-7),
/// enough for test tolerances far above it.
fn libm_erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// A lognormal law by its median and log-sd: exact mean, sd, quantile and survival.
struct LogNormal {
    median: f64,
    sigma: f64,
}

impl LogNormal {
    fn mean(&self) -> f64 {
        self.median * (0.5 * self.sigma * self.sigma).exp()
    }
    fn sd(&self) -> f64 {
        let s2 = self.sigma * self.sigma;
        self.median * ((s2.exp() - 1.0) * s2.exp()).sqrt()
    }
    fn quantile(&self, p: f64) -> f64 {
        self.median * (self.sigma * normal_quantile(p)).exp()
    }
    fn density(&self, x: f64) -> f64 {
        let z = (x / self.median).ln() / self.sigma;
        (-0.5 * z * z).exp() / (x * self.sigma * (2.0 * std::f64::consts::PI).sqrt())
    }
    fn survival(&self, x: f64) -> f64 {
        0.5 * libm_erfc((x / self.median).ln() / self.sigma / std::f64::consts::SQRT_2)
    }
}

/// Sampled mean, quantiles and exceedance against the exact law, within the Monte-Carlo error.
fn check_law(q: &Value, law: &LogNormal, n: f64) {
    let mean = f(&q["mean"]);
    let mc_error = law.sd() / n.sqrt();
    assert!(
        (mean - law.mean()).abs() < 3.0 * mc_error,
        "{}: mean {mean} vs exact {} (3σ/√N = {})",
        q["name"],
        law.mean(),
        3.0 * mc_error
    );
    let sd = f(&q["sd"]);
    // The sd of the sample sd is about sd·sqrt((κ - 1) / 4n) with κ the kurtosis; 10 % is
    // several of those for these laws at n = 2000.
    assert!(
        (sd / law.sd() - 1.0).abs() < 0.1,
        "{}: sd {sd} vs {}",
        q["name"],
        law.sd()
    );
    for entry in q["quantiles"].as_array().expect("quantiles") {
        let p = f(&entry["p"]);
        let value = f(&entry["value"]);
        let exact = law.quantile(p);
        // Standard error of a sample quantile: sqrt(p(1-p)/n) / f(x_p).
        let se = (p * (1.0 - p) / n).sqrt() / law.density(exact);
        assert!(
            (value - exact).abs() < 3.0 * se + 1e-6 * exact,
            "{}: quantile {p} = {value} vs exact {exact} (3 se = {})",
            q["name"],
            3.0 * se
        );
    }
}

#[test]
fn sampled_peaks_match_their_exact_distributions() {
    let dir = scratch("closed-form");
    let dir_text = dir.display().to_string();
    run_ok(&["run", OSCILLATOR, "--results", &dir_text, "--quiet"]);
    let s = summary(&dir, "summary.json");
    assert_eq!(s["completed"], 2000);
    assert_eq!(s["failed"], 0);
    assert_eq!(s["partial"], false);
    let n = 2000.0;
    // x_peak = 2F/k in mm: lognormal, median 2·50/1000 m = 100 mm, sigma 0.2.
    let x_law = LogNormal {
        median: 100.0,
        sigma: 0.2,
    };
    let x_peak = quantity(&s, "x_peak");
    check_law(x_peak, &x_law, n);
    // v_peak = F/sqrt(km): median 50/sqrt(1000·10) = 0.5 m/s and
    // sigma = ½·sqrt(σk² + σm² + 2ρσkσm) with ρ = 0.5.
    let v_law = LogNormal {
        median: 0.5,
        sigma: 0.5 * (0.04_f64 + 0.01 + 2.0 * 0.5 * 0.2 * 0.1).sqrt(),
    };
    check_law(quantity(&s, "v_peak"), &v_law, n);
    // Exceedance of 120 mm and 150 mm against the exact survival function, within the
    // Monte-Carlo error of a proportion; the reported Wilson interval must cover it.
    for (k, threshold) in [120.0, 150.0].into_iter().enumerate() {
        let e = &x_peak["exceedance"][k];
        let exact = x_law.survival(threshold);
        let p = f(&e["probability"]);
        let se = (exact * (1.0 - exact) / n).sqrt();
        assert!(
            (p - exact).abs() < 3.0 * se,
            "P(x_peak > {threshold}) = {p} vs exact {exact}"
        );
        assert!(f(&e["lower"]) <= exact && exact <= f(&e["upper"]));
    }
    // Every sample lasts one cycle of 1.2 s.
    let span = quantity(&s, "span");
    assert_eq!(f(&span["min"]), 1.2);
    assert_eq!(f(&span["max"]), 1.2);
    // The drawn factors: ln k has the declared median and sigma.
    let k = &s["factors"][0];
    assert_eq!(k["name"], "k");
    let k_law = LogNormal {
        median: 1000.0,
        sigma: 0.2,
    };
    assert!((f(&k["mean"]) - k_law.mean()).abs() < 3.0 * k_law.sd() / n.sqrt());
}

/// Time `x(t) = A (1 - cos ωt)` spends above `level` in `[0, t_end]`.
fn exact_time_above(a: f64, omega: f64, level: f64, t_end: f64) -> f64 {
    let c = 1.0 - level / a;
    if c <= -1.0 {
        return 0.0;
    }
    let theta = c.acos();
    // Above for ωt in (θ, 2π − θ) in every period.
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut total = 0.0;
    let mut start = 0.0;
    while start < t_end {
        let on = start + theta / omega;
        let off = start + (2.0 * std::f64::consts::PI - theta) / omega;
        total += (off.min(t_end) - on.min(t_end)).max(0.0);
        start += period;
    }
    total
}

#[test]
fn each_sample_row_holds_its_exact_reductions() {
    let dir = run_oscillator("per-sample", "40", &[]);
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(
        header,
        [
            "sample",
            "status",
            "k [N/m]",
            "m [kg]",
            "x_peak [mm]",
            "v_peak [m/s]",
            "above [s]",
            "span [s]",
            "failure"
        ]
    );
    let mut n_rows = 0;
    for (i, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[0], i.to_string());
        assert_eq!(fields[1], "ok");
        let num = |j: usize| fields[j].parse::<f64>().expect("number");
        let (k, m) = (num(2), num(3));
        let a = 50.0 / k;
        let omega = (k / m).sqrt();
        // Peaks on a 0.1 ms grid: relative error about (ω dt)² / 8 < 1e-7.
        assert!((num(4) / (2e3 * a) - 1.0).abs() < 1e-6, "x_peak of row {i}");
        assert!(
            (num(5) / (a * omega) - 1.0).abs() < 1e-6,
            "v_peak of row {i}"
        );
        // Crossings interpolated linearly between grid points: error O(dt²).
        let above = exact_time_above(a, omega, 0.1, 1.2);
        assert!(
            (num(6) - above).abs() < 1e-6,
            "time above of row {i}: {} vs {above}",
            num(6)
        );
        n_rows += 1;
    }
    assert_eq!(n_rows, 40);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let one = run_oscillator("threads-1", "300", &["--threads", "1"]);
    let two = run_oscillator("threads-2", "300", &["--threads", "2"]);
    for file in ["summary.json", "samples.csv"] {
        let a = std::fs::read(one.join(file)).expect("read");
        let b = std::fs::read(two.join(file)).expect("read");
        assert!(a == b, "{file} differs between 1 and 2 threads");
    }
}

#[test]
fn merged_shards_equal_one_run() {
    let whole = scratch("whole");
    let parts = scratch("shards");
    let whole_text = whole.display().to_string();
    let parts_text = parts.display().to_string();
    run_ok(&[
        "run",
        OSCILLATOR,
        "--results",
        &whole_text,
        "--samples",
        "203",
        "--quiet",
    ]);
    let mut shard_files = Vec::new();
    for k in 0..4 {
        let shard = format!("{k}/4");
        run_ok(&[
            "run",
            OSCILLATOR,
            "--results",
            &parts_text,
            "--samples",
            "203",
            "--shard",
            &shard,
            "--threads",
            "1",
            "--quiet",
        ]);
        let part = summary(&parts, &format!("summary-shard-{k}-of-4.json"));
        assert_eq!(part["partial"], false, "a complete shard is not partial");
        shard_files.push(parts.join(format!("summary-shard-{k}-of-4.json")));
    }
    // Merged in a scrambled order: the result must not care.
    shard_files.swap(0, 3);
    let merged = parts.join("merged.json");
    let mut args: Vec<String> = vec!["merge".into()];
    args.extend(shard_files.iter().map(|p| p.display().to_string()));
    args.extend(["-o".into(), merged.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run_ok(&args);
    let a = std::fs::read(whole.join("summary.json")).expect("read");
    let b = std::fs::read(&merged).expect("read");
    assert!(a == b, "the merged summary differs from the single run's");
    // Three shards are a partial result.
    let partial = parts.join("partial.json");
    let mut args: Vec<String> = vec!["merge".into()];
    args.extend(shard_files[..3].iter().map(|p| p.display().to_string()));
    args.extend(["-o".into(), partial.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run_ok(&args);
    let p: Value =
        serde_json::from_str(&std::fs::read_to_string(&partial).expect("read")).expect("json");
    assert_eq!(p["partial"], true);
    // The same shard twice is refused.
    let twice = common::emtm(&[
        "merge",
        &shard_files[0].display().to_string(),
        &shard_files[0].display().to_string(),
        "-o",
        &parts.join("twice.json").display().to_string(),
    ]);
    assert!(!twice.status.success());
    assert!(String::from_utf8_lossy(&twice.stderr).contains("in both results"));
}

#[test]
fn a_replayed_sample_reproduces_its_row() {
    let dir = run_oscillator("replay", "20", &[]);
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    let row: Vec<&str> = csv
        .lines()
        .nth(1 + 13)
        .expect("row 13")
        .split(',')
        .collect();
    let trajectory = dir.join("sample-13.csv");
    let out = run_ok_spawned(&[
        "run",
        OSCILLATOR,
        "--samples",
        "20",
        "--replay-sample",
        "13",
        "-o",
        &trajectory.display().to_string(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("k = {}", row[2])), "{stderr}");
    // The largest displacement in the trajectory is the row's x_peak, bit for bit.
    let text = std::fs::read_to_string(&trajectory).expect("trajectory");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let column = header
        .iter()
        .position(|h| h.starts_with("displacement"))
        .expect("displacement column");
    let peak = lines
        .map(|l| {
            l.split(',')
                .nth(column)
                .expect("field")
                .parse::<f64>()
                .expect("number")
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(peak, row[4].parse::<f64>().expect("x_peak"));
}

#[test]
fn failed_samples_are_recorded_and_the_run_goes_on() {
    let dir = scratch("fragile");
    let dir_text = dir.display().to_string();
    let code = common::emtm_in_process(&[
        "run",
        "tests/monte_carlo/fragile.emtm",
        "--results",
        &dir_text,
        "--samples",
        "100",
        "--quiet",
    ]);
    // Exit 1: some samples failed, but every result was written.
    assert_eq!(code, ExitCode::from(1));
    let s = summary(&dir, "summary.json");
    assert_eq!(s["completed"], 100);
    let failed = s["failed"].as_u64().expect("count");
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    let mut n_failed_rows = 0;
    for line in csv.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let a: f64 = fields[2].parse().expect("a");
        // The rate sqrt(a - 1) is NaN exactly when a < 1.
        assert_eq!(fields[1] == "failed", a < 1.0, "{line}");
        if fields[1] == "failed" {
            n_failed_rows += 1;
            assert!(line.contains("cycle 1:"), "{line}");
        }
    }
    assert_eq!(n_failed_rows, failed);
    assert!((30..=70).contains(&failed), "{failed} of 100 failed");
    let listed = s["failures"].as_array().expect("failures");
    assert_eq!(listed.len() as u64, failed);
    assert!(
        listed
            .iter()
            .all(|f| !f["reason"].as_str().unwrap_or("").is_empty())
    );
    // Statistics are over the completed samples only: final(x) = sqrt(a - 1) · 1 s.
    let q = quantity(&s, "final_x");
    assert_eq!(q["n"].as_u64(), Some(100 - failed));
}

#[test]
fn rainflow_counts_the_astm_example() {
    let dir = scratch("astm");
    let dir_text = dir.display().to_string();
    run_ok(&[
        "run",
        "tests/monte_carlo/astm_history.emtm",
        "--results",
        &dir_text,
        "--samples",
        "3",
        "--quiet",
    ]);
    let s = summary(&dir, "summary.json");
    let blocks = &s["rainflows"][0];
    // ASTM E1049-85, Table 4 (rainflow counting of Fig. 6): range 3 → 0.5 cycle, 4 → 1.5,
    // 6 → 0.5, 8 → 1.0, 9 → 0.5; here three samples of the same history.
    let expected = [0.0, 0.0, 0.0, 0.5, 1.5, 0.0, 0.5, 0.0, 1.0, 0.5];
    let cycles = blocks["cycles"].as_array().expect("cycles");
    for (class, row) in cycles.iter().enumerate() {
        let n = f(&row[0]);
        assert_eq!(n, 3.0 * expected[class], "range class {class}");
    }
    assert_eq!(f(&blocks["total_cycles"]), 3.0 * 4.0);
}

#[cfg(unix)]
#[test]
fn an_interrupted_run_writes_the_samples_it_completed() {
    interrupt_with("INT");
}

/// SIGTERM is what a batch system's time limit (Slurm, a Kubernetes eviction) sends.
#[cfg(unix)]
#[test]
fn a_terminated_run_writes_the_samples_it_completed() {
    interrupt_with("TERM");
}

#[cfg(unix)]
fn interrupt_with(signal: &str) {
    let dir = scratch(&format!("interrupt-{signal}"));
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args([
            "run",
            OSCILLATOR,
            "--samples",
            "100000000",
            "--threads",
            "1",
            "--quiet",
            "--results",
        ])
        .arg(&dir)
        .current_dir(common::root())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start emtm");
    // Wait until samples are being written (the temporary samples file grows), then Ctrl-C.
    common::wait::until_changed(&dir, GUARD, "samples written", || {
        std::fs::read_dir(&dir).is_ok_and(|entries| {
            entries
                .flatten()
                .any(|e| e.metadata().is_ok_and(|m| m.len() > 10_000))
        })
    });
    let status = std::process::Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("send the signal");
    assert!(status.success());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let s = summary(&dir, "summary.json");
    assert_eq!(s["partial"], true);
    let completed = s["completed"].as_u64().expect("count");
    assert!(completed > 0 && completed < 100_000_000);
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    assert_eq!(csv.lines().count() as u64, completed + 1);
    assert_eq!(quantity(&s, "x_peak")["n"].as_u64(), Some(completed));
}

#[test]
fn impossible_and_nan_samples_fail_and_the_discrete_law_keeps_its_weights() {
    let dir = scratch("odd");
    let dir_text = dir.display().to_string();
    let code = common::emtm_in_process(&[
        "run",
        "tests/monte_carlo/odd_samples.emtm",
        "--results",
        &dir_text,
        "--samples",
        "800",
        "--quiet",
    ]);
    assert_eq!(code, ExitCode::from(1), "some samples fail");
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    let mut lifts = [0u32; 3];
    for line in csv.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let m: f64 = fields[2].parse().expect("m");
        let n: f64 = fields[3].parse().expect("lifts");
        match n as u32 {
            1 => lifts[0] += 1,
            2 => lifts[1] += 1,
            4 => lifts[2] += 1,
            other => panic!("lifts = {other} is not one of the values"),
        }
        // m <= 0: not a mass; 0 < m < 2 kg: sqrt of a negative number; else ok.
        let expected = if m <= 0.0 {
            "must be positive"
        } else if m < 2.0 {
            "not a finite number"
        } else {
            ""
        };
        if expected.is_empty() {
            assert_eq!(fields[1], "ok", "{line}");
            let root: f64 = fields[4].parse().expect("root");
            assert!((root - ((m - 2.0).sqrt() + n)).abs() < 1e-12, "{line}");
        } else {
            assert_eq!(fields[1], "failed", "{line}");
            assert!(line.contains(expected), "{line}");
        }
    }
    // Weights 1:2:1 over 800 samples: each count within 4 standard errors.
    for (count, p) in lifts.iter().zip([0.25_f64, 0.5, 0.25]) {
        let expected = 800.0 * p;
        let sigma = (800.0 * p * (1.0 - p)).sqrt();
        assert!((*count as f64 - expected).abs() < 4.0 * sigma, "{lifts:?}");
    }
}

#[test]
fn shards_merge_whatever_path_and_spelling_they_were_run_with() {
    let dir = scratch("paths");
    let dir_text = dir.display().to_string();
    let absolute = common::root().join(OSCILLATOR).display().to_string();
    for (k, file, set) in [
        (0, OSCILLATOR, "F=50N"),
        (1, absolute.as_str(), "F=0.05 kN"),
    ] {
        let shard = format!("{k}/2");
        run_ok(&[
            "run",
            file,
            "--results",
            &dir_text,
            "--samples",
            "20",
            "--shard",
            &shard,
            "--set",
            set,
            "--quiet",
        ]);
    }
    let merged = dir.join("merged.json").display().to_string();
    run_ok(&[
        "merge",
        &dir.join("summary-shard-0-of-2.json").display().to_string(),
        &dir.join("summary-shard-1-of-2.json").display().to_string(),
        "-o",
        &merged,
    ]);
}

/// SIGKILL cannot be caught: the temporary samples file of the killed run stays behind. The
/// next run into the same directory removes it, and a summary temporary a kill left during
/// the final rename, but no other file.
#[cfg(unix)]
#[test]
fn a_killed_run_leaves_temporaries_that_the_next_run_removes() {
    let dir = scratch("killed");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_emtm"))
        .args([
            "run",
            OSCILLATOR,
            "--samples",
            "100000000",
            "--threads",
            "1",
            "--quiet",
            "--results",
        ])
        .arg(&dir)
        .current_dir(common::root())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("start emtm");
    let temporary = dir.join(format!(".samples.csv.{}.tmp", child.id()));
    common::wait::until_changed(&dir, GUARD, "samples written", || {
        std::fs::metadata(&temporary).is_ok_and(|m| m.len() > 10_000)
    });
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    assert!(temporary.exists(), "the killed run's temporary");
    assert!(!dir.join("samples.csv").exists() && !dir.join("summary.json").exists());
    let summary_temporary = dir.join(".summary.json.4242.tmp");
    std::fs::write(&summary_temporary, "{").expect("write");
    let unrelated = dir.join(".samples.csv.backup.tmp");
    std::fs::write(&unrelated, "keep").expect("write");

    let dir_text = dir.display().to_string();
    run_ok(&[
        "run",
        OSCILLATOR,
        "--samples",
        "20",
        "--quiet",
        "--results",
        &dir_text,
    ]);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            ".samples.csv.backup.tmp",
            "samples.csv",
            "samples.parquet",
            "summary.json"
        ]
    );
    assert_eq!(summary(&dir, "summary.json")["completed"], 20);
}

/// The normal CDF from the erfc above.
fn normal_cdf(z: f64) -> f64 {
    0.5 * libm_erfc(-z / std::f64::consts::SQRT_2)
}

/// `tests/monte_carlo/report.emtm` has a known answer for each line of the terminal summary:
/// - `picked` is 1 or 10: the normal law fitted by maximum likelihood (mean and sd with
///   denominator n) has the KS distance max(F(1), |p - F(1)|, |p - F(10)|, 1 - F(10)) for
///   the fraction p of ones, about 0.34, so every law is rejected and no "best fit" printed;
/// - `P(> 58 deg)` prints its threshold as written, and its count is the samples.csv count of
///   tilts above 58 deg (uniform on [40, 70] deg: 0.4 within 4 standard errors);
/// - the cycles that ran to t_end are the samples whose level is at least 1 (the ramp reaches
///   1 at t_end = 1 s), and the warning lists the first ten of them.
#[test]
fn the_terminal_summary_says_what_was_found_and_where() {
    let dir = scratch("report");
    let dir_text = dir.display().to_string();
    let out = run_ok_spawned(&[
        "run",
        "tests/monte_carlo/report.emtm",
        "--results",
        &dir_text,
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let s = summary(&dir, "summary.json");
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("samples.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .take(header.len() - 1)
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let n = rows.len() as f64;
    assert_eq!(n, 400.0);

    // No law fits a two-valued quantity.
    let picked = column("picked [1]");
    let p = rows.iter().filter(|r| r[picked] == 1.0).count() as f64 / n;
    let mean = p + (1.0 - p) * 10.0;
    let sd = 9.0 * (p * (1.0 - p)).sqrt();
    let (f1, f10) = (
        normal_cdf((1.0 - mean) / sd),
        normal_cdf((10.0 - mean) / sd),
    );
    let expected = f1.max((p - f1).abs()).max((p - f10).abs()).max(1.0 - f10);
    let fits = quantity(&s, "picked")["fits"].as_array().expect("fits");
    let normal = fits
        .iter()
        .find(|f| f["law"] == "normal")
        .expect("normal fit");
    assert!(
        (f(&normal["ks_distance"]) - expected).abs() < 1e-5,
        "D = {}, expected {expected}",
        normal["ks_distance"]
    );
    assert!(fits.iter().all(|fit| f(&fit["p_value"]) < 0.05), "{fits:?}");
    // A "best fit" line only for a summary whose best law has p >= 0.05, else "no fit
    // accepted".
    let rejected = s["summaries"]
        .as_array()
        .expect("summaries")
        .iter()
        .filter(|q| q["fits"][0]["p_value"].as_f64().is_some_and(|p| p < 0.05))
        .count();
    let count_lines = |prefix: &str| {
        stderr
            .lines()
            .filter(|l| l.trim_start().starts_with(prefix))
            .count()
    };
    assert!(rejected >= 1);
    assert_eq!(count_lines("no fit accepted: "), rejected, "{stderr}");
    assert_eq!(count_lines("best fit: "), 2 - rejected, "{stderr}");

    // The threshold as written, its count from the rows.
    let tilt = column("tilt [deg]");
    let above = rows.iter().filter(|r| r[tilt] > 58.0).count() as u64;
    let exceedance = &quantity(&s, "tilt")["exceedance"][0];
    assert_eq!(exceedance["threshold"], 58.0);
    assert_eq!(exceedance["count"].as_u64(), Some(above));
    let probability = above as f64 / n;
    assert!((probability - 0.4).abs() < 4.0 * (0.4 * 0.6 / n).sqrt());
    assert!(
        stderr.contains(&format!("    P(> 58 deg) = {probability:.4} (95 % CI ")),
        "{stderr}"
    );

    // The samples that ran to t_end, from their drawn levels.
    let level = column("level [1]");
    let at_t_end: Vec<u64> = rows
        .iter()
        .filter(|r| r[level] >= 1.0)
        .map(|r| r[0] as u64)
        .collect();
    assert!(at_t_end.len() > 10, "{at_t_end:?}");
    let listed: Vec<u64> = s["work"]["first_samples_at_t_end"]
        .as_array()
        .expect("list")
        .iter()
        .map(|v| v.as_u64().expect("index"))
        .collect();
    assert_eq!(listed, at_t_end);
    assert_eq!(
        s["work"]["samples_at_t_end"].as_u64(),
        Some(at_t_end.len() as u64)
    );
    let first_ten: Vec<String> = at_t_end[..10].iter().map(u64::to_string).collect();
    let expected = format!(
        "warning: {} of 400 cycles ran to t_end = 1 s instead of ending by a `stop` (a condition that already held at a cycle's start does not fire); in {} samples: {} and {} more (`--replay-sample i` reruns one)",
        at_t_end.len(),
        at_t_end.len(),
        first_ten.join(", "),
        at_t_end.len() - 10
    );
    assert!(stderr.contains(&expected), "{stderr}\nexpected: {expected}");
}
