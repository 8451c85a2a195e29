//! The LaTeX and JSON emitters (`emtm compile --emit latex|json`): golden LaTeX of the pendulums
//! (`tests/latex/NAME.tex`; `EMTM_UPDATE_GOLDEN=1` rewrites them), output that stays linear in
//! the expression DAG, LaTeX that is structurally valid for every example, and — where
//! `pdflatex` is installed — LaTeX that compiles.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emtm-latex-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// `emtm compile MODEL --emit EMIT`'s standard output; fails the test on an error.
fn emit(model: &Path, emit: &str) -> String {
    emit_model(model, None, emit)
}

/// [`emit`] for the model `name` of a file that declares several: the library's emitter,
/// which `emtm compile --emit` prints (`tests/cli.rs` checks that).
fn emit_model(model: &Path, name: Option<&str>, emit: &str) -> String {
    let source = std::fs::read_to_string(model)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", model.display()));
    let file_name = model.to_str().expect("path");
    let compilation = common::compile_source(file_name, &source, name.map(str::to_owned), None);
    let rendered = compilation.rendered();
    let system = compilation
        .system
        .unwrap_or_else(|| panic!("{file_name} does not compile:\n{rendered}"));
    let mut text = Vec::new();
    match emit {
        "latex" => emtm_compiler::emit::latex(&mut text, &system),
        "json" => emtm_compiler::emit::json(&mut text, &system),
        other => panic!("no emitter `{other}`"),
    }
    .expect("writing to memory");
    String::from_utf8(text).expect("utf-8")
}

fn example(name: &str) -> PathBuf {
    root().join("examples").join(name)
}

fn golden_latex(model: &str, golden: &str) {
    let text = emit(&example(model), "latex");
    common::check_golden(
        &root().join("tests/latex").join(golden),
        &text,
        "emitted LaTeX",
    );
}

#[test]
fn pendulum_latex_is_stable() {
    golden_latex("pendulum.emtm", "pendulum.tex");
}

#[test]
fn double_pendulum_latex_is_stable() {
    golden_latex("double_pendulum.emtm", "double_pendulum.tex");
}

#[test]
fn the_cli_reference_shows_the_latex_the_compiler_emits() {
    let spec = std::fs::read_to_string(root().join("spec/cli.md")).expect("spec/cli.md");
    let marker = "$ emtm compile --emit latex examples/pendulum.emtm\n";
    let start = spec.find(marker).expect("the example in spec/cli.md") + marker.len();
    let end = start + spec[start..].find("```").expect("end of the block");
    let golden = std::fs::read_to_string(root().join("tests/latex/pendulum.tex")).expect("golden");
    assert_eq!(&spec[start..end], golden, "spec/cli.md shows stale LaTeX");
}

/// `l{k} = sin(l{k-1}) cos(l{k-1}) + 0.5 l{k-1}`: each level uses the previous one three
/// times, so the expanded tree of `der(x)` has about 3^n nodes and the DAG about 5 n.
fn doubling_model(n: usize) -> String {
    let mut s = format!(
        "model Dag {{\n    state x = 0.1;\n    der(x) = -l{} / 1 s;\n",
        n - 1
    );
    s.push_str("    let l0 = x;\n");
    for k in 1..n {
        let p = k - 1;
        s.push_str(&format!(
            "    let l{k} = sin(l{p}) * cos(l{p}) + 0.5*l{p};\n"
        ));
    }
    s.push_str("}\n");
    s
}

#[test]
fn latex_and_json_stay_small_when_the_trees_explode() {
    let path = scratch("dag20.emtm");
    std::fs::write(&path, doubling_model(20)).expect("write model");
    for format in ["latex", "json"] {
        let text = emit(&path, format);
        assert!(
            text.len() < 20_000,
            "--emit {format}: {} bytes for a 20-level DAG",
            text.len()
        );
    }
    let latex = emit(&path, "latex");
    assert!(latex.contains("s_{18} &="), "{latex}");
    check_latex(&latex).unwrap_or_else(|e| panic!("{e}\n{latex}"));
}

#[test]
fn json_names_shared_subexpressions_before_their_uses() {
    let json = emit(&example("crane.emtm"), "json");
    let doc: serde_json::Value = serde_json::from_str(&json).expect("json");
    let shared = doc["shared"].as_array().expect("shared");
    assert!(shared.len() > 10, "{json}");
    let mut defined: Vec<String> = Vec::new();
    for (k, entry) in shared.iter().enumerate() {
        let name = entry["name"].as_str().expect("name");
        assert_eq!(name, format!("s{}", k + 1));
        let value = entry["value"].as_str().expect("value");
        for used in shared_references(value) {
            assert!(
                defined.contains(&used),
                "{name} uses {used} before it is defined"
            );
        }
        defined.push(name.to_owned());
    }
    let mut texts: Vec<&str> = Vec::new();
    for key in ["forcing", "state_rates"] {
        texts.extend(
            doc[key]
                .as_array()
                .expect(key)
                .iter()
                .map(|v| v.as_str().expect("text")),
        );
    }
    for row in doc["mass_matrix"].as_array().expect("mass_matrix") {
        texts.extend(
            row.as_array()
                .expect("row")
                .iter()
                .map(|v| v.as_str().expect("text")),
        );
    }
    for output in doc["outputs"].as_array().expect("outputs") {
        texts.push(output["value"].as_str().expect("value"));
    }
    texts.push(doc["kinetic_energy"].as_str().expect("T"));
    texts.push(doc["potential_energy"].as_str().expect("V"));
    let mut used_any = false;
    for text in texts {
        for used in shared_references(text) {
            assert!(defined.contains(&used), "{used} in `{text}` is not defined");
            used_any = true;
        }
    }
    assert!(used_any);
}

/// The `s<digits>` names in a text expression.
fn shared_references(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|word| {
            word.strip_prefix('s')
                .is_some_and(|rest| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
        })
        .map(str::to_owned)
        .collect()
}

#[test]
fn json_shared_names_avoid_the_model_names() {
    let path = scratch("names.emtm");
    std::fs::write(
        &path,
        "model Names {\n    param s1 = 2;\n    state x = 0.1;\n    let a = sin(x) * s1 + x;\n    der(x) = (cos(a) + sin(a)) / 1 s;\n}\n",
    )
    .expect("write model");
    let doc: serde_json::Value = serde_json::from_str(&emit(&path, "json")).expect("json");
    let shared = doc["shared"].as_array().expect("shared");
    assert_eq!(shared.len(), 1, "{doc}");
    assert_eq!(shared[0]["name"], "s_1", "{doc}");
    let value = shared[0]["value"].as_str().expect("value");
    assert!(value.contains("s1") && !value.contains("s_1"), "{doc}");
    let rate = doc["state_rates"][0].as_str().expect("rate");
    assert!(rate.contains("cos(s_1)"), "{doc}");
}

/// A planar chain of `n` links: rows long enough to be continued, inside parentheses too.
fn chain_model(n: usize) -> String {
    let mut s = String::from("model Chain {\n    gravity = [0, 0, -9.81] m/s^2;\n");
    for i in 0..n {
        let parent = if i == 0 {
            "world".to_owned()
        } else {
            format!("b{}", i - 1)
        };
        let origin = if i == 0 {
            "[0, 0, 0] m"
        } else {
            "[0, 0, -1] m"
        };
        s.push_str(&format!(
            "    body b{i} {{ mass = {} kg; com = [0 m, 0 m, -0.5 m]; inertia = diag(0.1, 0.1, 0.1) kg*m^2; }}\n",
            1 + i
        ));
        s.push_str(&format!(
            "    joint q_{i}: revolute({parent} -> b{i}) {{ axis = [0, 1, 0]; origin = {origin}; init = {} deg; }}\n",
            10 + i
        ));
    }
    s.push_str("}\n");
    s
}

#[test]
fn latex_of_every_example_and_a_chain_is_structurally_valid() {
    let chain = scratch("chain_check.emtm");
    std::fs::write(&chain, chain_model(8)).expect("write model");
    let latex = emit(&chain, "latex");
    assert!(
        latex.contains("\\right. \\notag \\\\\n  &\\quad \\left."),
        "{latex}"
    );
    check_latex(&latex).unwrap_or_else(|e| panic!("chain: {e}\n{latex}"));
    let mut count = 0;
    for entry in std::fs::read_dir(root().join("examples")).expect("examples") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "emtm") {
            // A file with several models (the crane's scenarios) is emitted model by model.
            let source = std::fs::read_to_string(&path).expect("example");
            let models = common::model_names(&source);
            let names: Vec<Option<&str>> = if models.len() > 1 {
                models.into_iter().map(Some).collect()
            } else {
                vec![None]
            };
            for name in names {
                let latex = emit_model(&path, name, "latex");
                check_latex(&latex)
                    .unwrap_or_else(|e| panic!("{} {name:?}: {e}\n{latex}", path.display()));
            }
            count += 1;
        }
    }
    assert!(count >= 3);
    let crane = emit(&example("crane.emtm"), "latex");
    for expected in [
        "\\mathrm{p\\_lift\\_hold}",
        "\\dot{\\mathrm{p\\_lift}} &=",
        "\\dot{\\mathrm{lift}}",
        "\\begin{cases} \\mathrm{slew\\_torque}",
    ] {
        assert!(crane.contains(expected), "no `{expected}` in\n{crane}");
    }
}

/// The checker rejects what the LaTeX emitter used to print.
#[test]
fn the_structural_checker_rejects_invalid_latex() {
    for bad in [
        "a &= p_lift_hold",
        "\\text{der(p_lift)} &= 1",
        "a &= \\mathrm{x^2}",
        "a &= x_{1}_{2}",
        "a &= x^{1}^{2}",
        "a &= \\frac{1}{2",
        "a &= \\left(x",
        "a &= x + -y",
        "\\begin{cases} x \\end{align}",
    ] {
        assert!(check_latex(bad).is_err(), "accepted `{bad}`");
    }
    check_latex("a &= \\mathrm{p\\_lift} x_{1}^{2} \\left(\\frac{1}{2}\\right) - y")
        .expect("valid");
}

/// Checks, without a TeX engine, what TeX would reject or set wrongly: balanced braces,
/// `\left`/`\right` and environments; nothing special unescaped in `\mathrm{}` or `\text{}`;
/// every sub- and superscript braced, none doubled; no `+ -`. Comment lines (`%`) are skipped.
fn check_latex(latex: &str) -> Result<(), String> {
    let body: String = latex
        .lines()
        .filter(|line| !line.trim_start().starts_with('%'))
        .collect::<Vec<_>>()
        .join("\n");
    let chars: Vec<char> = body.chars().collect();
    let mut depth = 0i64;
    let mut lefts = 0i64;
    let mut environments: Vec<String> = Vec::new();
    // Depth at which a `\mathrm{` or `\text{` group opened.
    let mut text_groups: Vec<i64> = Vec::new();
    // After a `_` or `^` group closes: which one, and the depth it closed at.
    let mut script: Option<char> = None;
    let mut pending_script: Vec<(i64, char)> = Vec::new();
    let mut k = 0;
    while k < chars.len() {
        let c = chars[k];
        if c == '\\' {
            let start = k + 1;
            let mut end = start;
            while end < chars.len() && chars[end].is_ascii_alphabetic() {
                end += 1;
            }
            if end == start {
                // A control symbol: `\_`, `\{`, `\\`, `\,`.
                k = start + 1;
                script = None;
                continue;
            }
            let word: String = chars[start..end].iter().collect();
            match word.as_str() {
                "left" => lefts += 1,
                "right" => {
                    lefts -= 1;
                    if lefts < 0 {
                        return Err(format!("`\\right` without `\\left` at {k}"));
                    }
                }
                "mathrm" | "text" | "operatorname" => text_groups.push(depth + 1),
                "begin" | "end" => {
                    let close = chars[end..]
                        .iter()
                        .position(|&c| c == '}')
                        .ok_or("unclosed environment name")?;
                    let name: String = chars[end + 1..end + close].iter().collect();
                    if word == "begin" {
                        environments.push(name);
                    } else if environments.pop().as_deref() != Some(name.as_str()) {
                        return Err(format!("`\\end{{{name}}}` does not close its environment"));
                    }
                    k = end + close + 1;
                    script = None;
                    continue;
                }
                _ => {}
            }
            k = end;
            script = None;
            continue;
        }
        let in_text = text_groups.last().is_some_and(|&d| d == depth && d > 0);
        match c {
            '{' => depth += 1,
            '}' => {
                if text_groups.last() == Some(&depth) {
                    text_groups.pop();
                }
                depth -= 1;
                if depth < 0 {
                    return Err(format!("unbalanced `}}` at {k}"));
                }
                if let Some(&(d, which)) = pending_script.last()
                    && d == depth
                {
                    pending_script.pop();
                    script = Some(which);
                    k += 1;
                    continue;
                }
            }
            '_' | '^' | '#' | '$' | '%' | '&' | '~' if in_text => {
                return Err(format!(
                    "unescaped `{c}` in `\\mathrm{{}}`/`\\text{{}}` at {k}"
                ));
            }
            '_' | '^' => {
                if script == Some(c) {
                    return Err(format!("double `{c}` at {k}"));
                }
                // The emitter braces every script: `p_lift` would be `p_{l}ift`.
                if chars.get(k + 1) != Some(&'{') {
                    return Err(format!("unbraced `{c}` at {k}"));
                }
                pending_script.push((depth, c));
                depth += 1;
                k += 2;
                continue;
            }
            '+' => {
                let rest: String = chars[k + 1..].iter().take(3).collect();
                if rest.trim_start().starts_with('-') {
                    return Err(format!("`+ -` at {k}"));
                }
            }
            _ => {}
        }
        if !c.is_whitespace() {
            script = None;
        }
        k += 1;
    }
    if depth != 0 {
        return Err(format!("{depth} unclosed `{{`"));
    }
    if lefts != 0 {
        return Err(format!("{lefts} `\\left` without `\\right`"));
    }
    if let Some(name) = environments.pop() {
        return Err(format!("unclosed environment `{name}`"));
    }
    Ok(())
}

/// With a TeX engine installed, the crane's LaTeX compiles in a minimal amsmath document.
#[test]
fn crane_latex_compiles_with_pdflatex_if_installed() {
    let found = Command::new("pdflatex").arg("--version").output();
    if !found.is_ok_and(|out| out.status.success()) {
        eprintln!("pdflatex not installed: skipped");
        return;
    }
    let dir = scratch("tex");
    std::fs::create_dir_all(&dir).expect("dir");
    let chain = scratch("chain.emtm");
    std::fs::write(&chain, chain_model(8)).expect("write model");
    let models = [
        example("crane.emtm"),
        example("double_pendulum.emtm"),
        chain,
    ];
    for model in &models {
        let latex = emit(model, "latex");
        let document = format!(
            "\\documentclass{{article}}\n\\usepackage{{amsmath}}\n\\allowdisplaybreaks\n\\begin{{document}}\n{latex}\\end{{document}}\n"
        );
        std::fs::write(dir.join("model.tex"), document).expect("write");
        let out = Command::new("pdflatex")
            .args(["-interaction=nonstopmode", "-halt-on-error", "model.tex"])
            .current_dir(&dir)
            .output()
            .expect("run pdflatex");
        let log = String::from_utf8_lossy(&out.stdout);
        let model = model.display();
        assert!(out.status.success(), "{model}: pdflatex failed:\n{log}");
        assert!(!log.contains("\n! "), "{model}: TeX error:\n{log}");
    }
}
