//! Editor answers about `table(X -> Y)` component parameters: the outline's detail, hover,
//! definition of a call through the parameter, and completion of the kind and its units.

use super::analysis::Analysis;
use super::symbols::SymbolKind;
use crate::resolve::NoFiles;

const SOURCE: &str =
    "component Engine(characteristic: table(1/s -> N*m), ratio: table(1 -> 1) = own) {
    table own(linear) { x = [0, 1]; y = [1, 1]; }
    state w: 1/s = 0 Hz;
    der(w) = characteristic(w) * ratio(0.5) / (1 kg*m^2);
}
model M {
    table curve(linear) { x = [0, 1] Hz; y = [1, 1] N*m; }
    instance e: Engine(characteristic = curve);
}
";

fn offset_of(needle: &str) -> usize {
    let cursor = needle.find('|').expect("a `|` in the needle");
    let text = needle.replace('|', "");
    SOURCE.find(&text).expect("needle in the source") + cursor
}

#[test]
fn the_outline_shows_a_table_parameter_with_its_units() {
    let analysis = Analysis::new("engine.emtm", SOURCE, &NoFiles);
    let symbols = &analysis.root().symbols.symbols;
    let param = symbols
        .iter()
        .find(|s| s.kind == SymbolKind::ComponentParam && s.name == "characteristic")
        .expect("the parameter is in the outline");
    assert_eq!(param.unit.as_deref(), Some("table(1/s -> N*m)"));
    let ratio = symbols.iter().find(|s| s.name == "ratio").expect("ratio");
    assert_eq!(ratio.unit.as_deref(), Some("table(1 -> 1)"));
    assert_eq!(ratio.value.as_deref(), Some("own"));
}

#[test]
fn hover_names_the_kind_and_both_dimensions() {
    let analysis = Analysis::new("engine.emtm", SOURCE, &NoFiles);
    let text = super::hover(&analysis, offset_of("der(w) = characte|ristic(w)")).expect("hover");
    assert!(text.contains("characteristic: table(1/s -> N*m)"), "{text}");
    assert!(
        text.contains("table parameter in component `Engine`"),
        "{text}"
    );
    assert!(
        text.contains("argument: frequency or angular velocity (1/s)"),
        "{text}"
    );
    assert!(
        text.contains("result: energy or torque (kg·m²/s²)"),
        "{text}"
    );
    let text = super::hover(&analysis, offset_of("ratio: table(1 -> 1) = o|wn")).expect("hover");
    assert!(text.contains("table own(linear)"), "{text}");
}

#[test]
fn a_call_through_the_parameter_goes_to_its_declaration() {
    let analysis = Analysis::new("engine.emtm", SOURCE, &NoFiles);
    let target =
        super::definition(&analysis, offset_of("der(w) = characte|ristic(w)")).expect("a target");
    let symbol = analysis.symbol(target);
    assert_eq!(symbol.kind, SymbolKind::ComponentParam);
    assert_eq!(symbol.name, "characteristic");
    let target = super::definition(&analysis, offset_of("characteristic = cur|ve")).expect("curve");
    assert_eq!(analysis.symbol(target).kind, SymbolKind::Table);
}

#[test]
fn completion_offers_the_table_kind_and_units_inside_it() {
    let labels = |source: &str| -> Vec<String> {
        let analysis = Analysis::new("c.emtm", source, &NoFiles);
        super::completions(&analysis, source.len())
            .into_iter()
            .map(|c| c.label)
            .collect()
    };
    let kinds = labels("component C(c: ");
    assert!(kinds.iter().any(|l| l == "table"), "{kinds:?}");
    let units = labels("component C(c: table(");
    assert!(units.iter().any(|l| l == "rpm"), "{units:?}");
    let units = labels("component C(c: table(rpm -> ");
    assert!(units.iter().any(|l| l == "N"), "{units:?}");
}
