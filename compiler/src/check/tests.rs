//! The binding pass on small models: each kind of name use against the declaration it means.

use super::{Checked, DeclKind};
use crate::diag::{Diagnostics, FileId, SourceMap};
use crate::resolve::{Files, NoFiles};

struct Fixture {
    sources: SourceMap,
    checked: Checked,
}

fn check(source: &str) -> Fixture {
    let mut sources = SourceMap::default();
    let root = sources.add("m.emtm", source);
    let mut diags = Diagnostics::default();
    let files = Files::load(&mut sources, root, &NoFiles, &mut diags);
    let components = files.components(&sources, &mut diags);
    let checked = super::check(&files, &components);
    Fixture { sources, checked }
}

impl Fixture {
    fn root(&self) -> &str {
        &self.sources.get(FileId(0)).text
    }

    /// The offset of `|` in `needle`, found in the root file.
    fn offset(&self, needle: &str) -> u32 {
        let cursor = needle.find('|').expect("a `|` in the needle");
        let text = needle.replace('|', "");
        let start = self.root().find(&text).expect("needle in the source");
        (start + cursor) as u32
    }

    /// The declaration the name at the needle's cursor means: its kind, its name, the file
    /// it lives in and where its name starts.
    fn bound(&self, needle: &str) -> Option<(DeclKind, String, String, u32)> {
        let o = self.checked.at(FileId(0), self.offset(needle))?;
        let d = self.checked.decl(o.decl);
        let file = self.sources.get(d.name_span.file).name.clone();
        Some((d.kind, d.name.clone(), file, d.name_span.start))
    }

    fn kind(&self, needle: &str) -> Option<(DeclKind, String)> {
        self.bound(needle).map(|(k, n, _, _)| (k, n))
    }

    /// Where the declaration the needle's name means is declared, as a needle of its own.
    fn declared_at(&self, needle: &str, declaration: &str) -> bool {
        self.bound(needle).is_some_and(|(_, _, file, start)| {
            file == "m.emtm" && start == self.offset(declaration)
        })
    }
}

const CRANE: &str = "use std.mechanics;
enum Other { open, extend }
enum Valve { lock, extend, retract }
model Crane {
    param m: kg = 100 kg;
    param k: N/m = 5 kN/m ~ normal(5 kN/m, 1 kN/m);
    let half = m / 2;
    state p: bar = 1 bar;
    der(p) = -p / 1 s;
    discrete valve: Valve = lock;
    world { marker anchor = [0, 0, 3] m; }
    body boom { mass = half; marker tip = [2, 0, 0] m; }
    joint lift: revolute(world -> boom) { axis = [0, 1, 0]; }
    point_mass hook on boom { mass = m; at = tip; }
    drive motor on lift = if valve == extend then 10 N*m else 0 N*m;
    table curve(linear) { x = [0, 1] s; y = [0, 1]; }
    instance hang: SpringDamper(a = world.anchor, b = boom.tip, k = k, free_length = 1 m);
    output force: N = match valve { lock => 0 N, extend | Valve.retract => hang.length * k };
    output c: 1 = curve(time) + Valve.extend == valve;
    timeline {
        event open at 1 s { valve = extend; reinit(p, 2 bar); }
        event close after open + 2 s { valve = lock; }
    }
    sampling { correlation m, k = 0.5; }
    output missing = nowhere;
}
";

#[test]
fn plain_names_bind_to_their_declarations_in_the_model() {
    let f = check(CRANE);
    assert!(f.declared_at("let half = |m / 2", "param |m: kg"));
    assert!(f.declared_at("mass = h|alf;", "let |half"));
    assert!(f.declared_at("der(|p)", "state |p: bar"));
    assert!(f.declared_at("= -|p / 1 s", "state |p: bar"));
    assert!(f.declared_at("world -> bo|om", "body |boom"));
    assert!(f.declared_at("on bo|om {", "body |boom"));
    assert!(f.declared_at("drive motor on li|ft", "joint |lift"));
    assert!(f.declared_at("= cu|rve(time)", "table |curve"));
    assert!(f.declared_at("correlation |m, k", "param |m: kg"));
    assert!(f.declared_at("correlation m, |k", "param |k: N/m"));
    assert!(f.declared_at("reinit(|p, 2 bar)", "state |p: bar"));
    // A declaration's own name is its definition.
    let own = f
        .checked
        .at(FileId(0), f.offset("param |m: kg"))
        .expect("m");
    assert!(own.definition);
    assert_eq!(f.kind("output missing = now|here"), None);
}

#[test]
fn markers_bind_through_bodies_and_the_world() {
    let f = check(CRANE);
    assert!(f.declared_at("a = world.anc|hor", "marker |anchor"));
    assert!(f.declared_at("b = boom.t|ip", "marker |tip = [2"));
    assert!(f.declared_at("b = bo|om.tip", "body |boom"));
    assert!(f.declared_at("at = t|ip;", "marker |tip = [2"));
    // `world` itself is no declaration.
    assert_eq!(f.kind("a = wor|ld.anchor"), None);
}

#[test]
fn variants_bind_in_the_enumeration_the_context_expects() {
    let f = check(CRANE);
    let extend = "enum Valve { lock, |extend";
    assert!(f.declared_at("valve = exte|nd; reinit", extend));
    assert!(f.declared_at("valve == ext|end then", extend));
    assert!(f.declared_at("lock => 0 N, ext|end |", extend));
    assert!(f.declared_at("Valve.retr|act =>", "lock, extend, |retract"));
    assert!(f.declared_at("Val|ve.retract =>", "enum |Valve"));
    assert!(f.declared_at("+ Valve.ext|end ==", extend));
    assert!(f.declared_at("discrete valve: Va|lve", "enum |Valve"));
    assert!(f.declared_at("discrete valve: Valve = lo|ck", "enum Valve { |lock"));
}

#[test]
fn instances_reach_into_their_components() {
    let f = check(CRANE);
    let (kind, name, file, _) = f.bound("hang.len|gth").expect("length");
    assert_eq!(file, "<std.mechanics>");
    assert_eq!(name, "length");
    assert!(matches!(kind, DeclKind::Let | DeclKind::Output), "{kind:?}");
    assert!(f.declared_at("ha|ng.length", "instance |hang"));
    let (kind, _, file, _) = f.bound("SpringDa|mper(").expect("component");
    assert_eq!(
        (kind, file.as_str()),
        (DeclKind::Component, "<std.mechanics>")
    );
    let (kind, name, _, _) = f.bound("free_len|gth = 1 m").expect("argument");
    assert_eq!(
        (kind, name.as_str()),
        (DeclKind::ComponentParam, "free_length")
    );
    // An argument's value is written in the model.
    assert!(f.declared_at("k = |k, free", "param |k: N/m"));
}

#[test]
fn events_bind_by_name_in_their_timeline() {
    let f = check(CRANE);
    assert!(f.declared_at("after op|en + 2 s", "event |open"));
}

const CIRCUIT: &str = "component Restrictor(a: node, b: node, r: Pa*s/m^3, c: table(1 -> 1)) {
    flow through(a -> b) = (a - b) / r * c(1);
}
component Pair(a: node) {
    instance inner: Restrictor(a = a, b = a, r = 1 Pa*s/m^3, c = own);
    table own(linear) { x = [0, 1]; y = [1, 1]; }
}
model Circuit {
    node tank { pressure = 0 bar; }
    node supply { volume = 1 L; bulk_modulus = 1.4 GPa; init = 0 bar; }
    instance leak: Restrictor(a = supply, b = tank, r = 1e11 Pa*s/m^3, c = shape);
    instance pair: Pair(a = supply);
    table shape(linear) { x = [0, 1]; y = [1, 1]; }
    flow back(supply -> tank) = leak.through + pair.inner.through;
}
";

#[test]
fn component_parameters_and_nested_instances_bind() {
    let f = check(CIRCUIT);
    assert!(f.declared_at("through(|a -> b)", "Restrictor(|a: node"));
    assert!(f.declared_at("/ r * |c(1)", "r: Pa*s/m^3, |c: table"));
    assert!(f.declared_at("back(supply -> ta|nk)", "node |tank"));
    assert!(f.declared_at("= leak.thro|ugh", "flow |through"));
    assert!(f.declared_at("pair.inner.thr|ough", "flow |through"));
    assert!(f.declared_at("pair.in|ner.through", "instance |inner"));
    assert!(f.declared_at("c = ow|n);", "table |own"));
    let component = f.checked.decl(
        f.checked
            .at(FileId(0), f.offset("model Cir|cuit"))
            .expect("model")
            .decl,
    );
    assert_eq!(component.kind, DeclKind::Model);
}

#[test]
fn declarations_know_their_units_and_dimensions() {
    let f = check(CIRCUIT);
    let decl = |needle: &str| {
        f.checked
            .decl(
                f.checked
                    .at(FileId(0), f.offset(needle))
                    .expect("a name")
                    .decl,
            )
            .clone()
    };
    let r = decl("|r: Pa");
    assert_eq!(r.kind, DeclKind::ComponentParam);
    assert_eq!(r.port, Some(super::Port::Quantity));
    let resistance = crate::units::parse_unit_str("Pa*s/m^3").expect("unit").dim;
    assert_eq!(r.dimension(), Some(resistance));
    assert_eq!(
        decl("node |tank").dimension(),
        Some(crate::units::Dimension::PRESSURE)
    );
    assert_eq!(
        decl("flow |back").dimension(),
        Some(crate::units::Dimension::FLOW)
    );
    assert_eq!(decl("Pair(|a: node").port, Some(super::Port::Node));
}

#[test]
fn uses_are_found_in_every_component_and_file() {
    let f = check(CIRCUIT);
    let through = f
        .checked
        .at(FileId(0), f.offset("flow |through"))
        .expect("through")
        .decl;
    assert_eq!(f.checked.uses_of(through).len(), 2);
}

#[test]
fn a_file_with_syntax_errors_binds_its_valid_items() {
    let f = check("model M {\n    param a = 1;\n    param b = ;\n    let c = a * 2;\n}\n");
    assert!(f.declared_at("let c = |a * 2", "param |a = 1"));
}

#[test]
fn deep_expressions_and_recursive_components_do_not_overflow() {
    let deep = format!(
        "model M {{ param a = 1; let b = a{}; }}",
        " + a".repeat(20_000)
    );
    let _ = check(&deep);
    let f = check(
        "component C() { instance c: C(); let x = c.c.c.c.x; }\nmodel M { instance c: C(); output y = c.c.x; }\n",
    );
    assert!(f.declared_at("output y = c.c.|x", "let |x"));
}

/// The codes and first labels of what compiling `source` reports.
fn reports(source: &str) -> Vec<(String, String)> {
    let compiled = crate::pipeline::compile_text(
        "m.emtm",
        source,
        &crate::pipeline::CompileOptions::default(),
    );
    compiled
        .diags
        .items
        .iter()
        .map(|d| {
            let label = d.labels.first().map_or("", |l| l.message.as_str());
            (d.code.as_str().to_owned(), label.to_owned())
        })
        .collect()
}

const VALVES: &str = "enum Valve { lock, extend }\nenum Pump { idle, run }\n";

#[test]
fn a_misspelt_variant_where_one_enumeration_is_expected_is_an_unknown_variant_once() {
    let source = format!(
        "{VALVES}model M {{ discrete v: Valve = lock; output o = if v == extnd then 1 else 0; \
         state x = 0; der(x) = 1 / 1 s; }}\n"
    );
    assert_eq!(
        reports(&source),
        [(
            "unknown-variant".to_owned(),
            "not a variant of this enum".to_owned()
        )]
    );
}

#[test]
fn a_variant_of_another_enumeration_is_reported_once_with_its_owner() {
    let source = format!(
        "{VALVES}model M {{ discrete v: Valve = lock; output o = if v == run then 1 else 0; \
         state x = 0; der(x) = 1 / 1 s; }}\n"
    );
    let compiled = crate::pipeline::compile_text(
        "m.emtm",
        &source,
        &crate::pipeline::CompileOptions::default(),
    );
    let unknown: Vec<_> = compiled
        .diags
        .items
        .iter()
        .filter(|d| d.code.as_str() == "unknown-name")
        .collect();
    assert_eq!(unknown.len(), 1, "{}", compiled.rendered());
    assert!(
        unknown[0]
            .notes
            .iter()
            .any(|n| n.contains("variant of enum `Pump`"))
    );
}

#[test]
fn unknown_names_are_reported_for_the_compiled_model_and_what_it_instantiates() {
    let source = "component Used() { output a = missing_a; }\n\
                  component Unused() { output b = missing_b; }\n\
                  component Outer() { instance inner: Used(); }\n\
                  model M { instance o: Outer(); instance p: Used(); state x = 0; der(x) = 1 / 1 s; }\n";
    assert_eq!(
        reports(source),
        [(
            "unknown-name".to_owned(),
            "not defined in this component".to_owned()
        )]
    );
}
