//! Editor answers from the check's bindings that a name-by-name reading of the text could
//! not give: uses through instances in other scopes, names in events and actions, variants
//! by the enumeration the context expects, the members of an enumeration.

use super::analysis::Analysis;
use super::symbols::SymbolKind;
use crate::resolve::NoFiles;

const SOURCE: &str = "use std.mechanics;
enum Mode { idle, open }
enum Valve { lock, open }
component Restrictor(a: node, b: node, resistance: Pa*s/m^3) {
    flow through(a -> b) = (a - b) / resistance;
}
model Circuit {
    node tank { pressure = 0 bar; }
    node supply { volume = 1 L; bulk_modulus = 1.4 GPa; init = 0 bar; }
    discrete valve: Valve = lock;
    instance leak: Restrictor(a = supply, b = tank, resistance = 1e11 Pa*s/m^3);
    flow back(supply -> tank) = leak.through;
    output q: L/min = leak.through;
    timeline {
        event opening at 1 s { valve = open; }
        event closing after opening + 2 s { valve = lock; }
    }
}
";

fn offset_of(needle: &str) -> usize {
    let cursor = needle.find('|').expect("a `|` in the needle");
    let text = needle.replace('|', "");
    SOURCE.find(&text).expect("needle in the source") + cursor
}

fn texts(analysis: &Analysis, places: &[super::Place]) -> Vec<String> {
    places
        .iter()
        .map(|p| {
            let source = &analysis.files[p.file].source;
            let line_start = source[..p.start].rfind('\n').map_or(0, |i| i + 1);
            let line_end = source[p.end..]
                .find('\n')
                .map_or(source.len(), |i| p.end + i);
            source[line_start..line_end].trim().to_owned()
        })
        .collect()
}

#[test]
fn references_of_a_component_item_include_its_uses_through_instances() {
    let analysis = Analysis::new("c.emtm", SOURCE, &NoFiles);
    let places = super::references(&analysis, offset_of("flow thr|ough"), true);
    assert_eq!(
        texts(&analysis, &places),
        [
            "flow through(a -> b) = (a - b) / resistance;",
            "flow back(supply -> tank) = leak.through;",
            "output q: L/min = leak.through;",
        ]
    );
    // From a use, the same list.
    let from_use = super::references(&analysis, offset_of("= leak.thr|ough;\n    output"), true);
    assert_eq!(from_use, places);
    // A component parameter's uses: in the component, and the argument that gives it.
    let places = super::references(&analysis, offset_of("Restrictor(|a: node"), false);
    assert_eq!(
        texts(&analysis, &places),
        [
            "flow through(a -> b) = (a - b) / resistance;",
            "flow through(a -> b) = (a - b) / resistance;",
            "instance leak: Restrictor(a = supply, b = tank, resistance = 1e11 Pa*s/m^3);",
        ]
    );
}

#[test]
fn names_in_events_bind_to_their_declarations() {
    let analysis = Analysis::new("c.emtm", SOURCE, &NoFiles);
    // `open` is a variant of both enumerations; the assignment to `valve` wants a `Valve`.
    let target = super::definition(&analysis, offset_of("valve = op|en;")).expect("a variant");
    let symbol = analysis.symbol(target);
    assert_eq!(symbol.kind, SymbolKind::Variant);
    let parent = symbol.parent.expect("its enum");
    assert_eq!(analysis.root().symbols.symbols[parent].name, "Valve");
    let text = super::hover(&analysis, offset_of("valve = op|en;")).expect("hover");
    assert!(text.contains("enum Valve"), "{text}");
    // An event's uses.
    let places = super::references(&analysis, offset_of("event open|ing"), false);
    assert_eq!(
        texts(&analysis, &places),
        ["event closing after opening + 2 s { valve = lock; }"]
    );
    let target = super::definition(&analysis, offset_of("{ val|ve = lock")).expect("valve");
    assert_eq!(analysis.symbol(target).kind, SymbolKind::Discrete);
}

#[test]
fn completion_after_an_enumeration_offers_its_variants() {
    let source = format!("{}\nmodel N {{ discrete v: Valve = Valve.", SOURCE);
    let analysis = Analysis::new("c.emtm", &source, &NoFiles);
    let labels: Vec<String> = super::completions(&analysis, source.len())
        .into_iter()
        .map(|c| c.label)
        .collect();
    assert_eq!(labels, ["lock", "open"]);
}

#[test]
fn references_reach_into_imported_files() {
    let source = "use std.mechanics;
model M {
    body b { mass = 1 kg; marker p = [1, 0, 0] m; }
    joint j: prismatic(world -> b) { axis = [1, 0, 0]; }
    instance s: SpringDamper(a = world.origin, b = b.p, k = 1 N/m, free_length = 1 m);
    output l: m = s.length;
}
";
    let analysis = Analysis::new("m.emtm", source, &NoFiles);
    let offset = source.find("s.length").expect("use") + 3;
    let places = super::references(&analysis, offset, true);
    // The declaration in the library, then the use in the model.
    assert_eq!(places.len(), 2, "{places:?}");
    assert_eq!(analysis.files[places[0].file].name, "<std.mechanics>");
    assert_eq!(places[1].file, 0);
    let offset = source.find("SpringDamper").expect("component") + 2;
    let places = super::references(&analysis, offset, false);
    assert_eq!(places.len(), 1, "{places:?}");
}
