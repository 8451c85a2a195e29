use super::{FormatError, format_source};

fn fmt(source: &str) -> String {
    match format_source(source) {
        Ok(text) => text,
        Err(e) => panic!("not formatted: {e:?}\n{source}"),
    }
}

#[test]
fn items_go_one_per_line_with_canonical_spacing() {
    let source = "model M{param m:kg=1 kg;let x=m*2+-3 ;body b{mass=m;com=[0 m,0 m,-1 m];}\n}";
    let expected = "model M {\n    param m: kg = 1 kg;\n    let x = m * 2 + -3;\n    body b { mass = m; com = [0 m, 0 m, -1 m]; }\n}\n";
    assert_eq!(fmt(source), expected);
    assert_eq!(fmt(expected), expected);
}

#[test]
fn parentheses_follow_precedence() {
    let source = "model M { let a = (x + y) * z - (u - v); let b = (2 m)^2 + x^-y^2; let c = (pos(b.c)).x + (a or b) and c; }\n";
    let text = fmt(source);
    assert!(text.contains("let a = (x + y) * z - (u - v);"), "{text}");
    assert!(text.contains("let b = (2 m)^2 + x^-y^2;"), "{text}");
    assert!(
        text.contains("let c = pos(b.c).x + (a or b) and c;"),
        "{text}"
    );
}

#[test]
fn comments_stay_in_place() {
    let source = "// file\nmodel M { // header\n    param a: kg = 1 kg;   // trailing\n\n    /* block */\n    body b {\n        mass = a; // inner\n        // last\n    }\n    // end\n}\n// after\n";
    let text = fmt(source);
    assert_eq!(text, source);
}

#[test]
fn comments_inside_expressions_keep_the_item_as_written() {
    let source = "model M {\n    let a = 1 + /* one */ 2;\n    let b   =   3;\n}\n";
    let text = fmt(source);
    assert_eq!(
        text,
        "model M {\n    let a = 1 + /* one */ 2;\n    let b = 3;\n}\n"
    );
}

#[test]
fn broken_lists_stay_broken() {
    let source = "model M {\n    instance s: SpringDamper(\n        a = b.p, // first\n        k = 1 N/m\n    );\n}\n";
    let text = fmt(source);
    assert_eq!(
        text,
        "model M {\n    instance s: SpringDamper(\n        a = b.p, // first\n        k = 1 N/m,\n    );\n}\n"
    );
}

#[test]
fn new_constructs_are_formatted() {
    let source = "enum Valve{lock,extend}\nmodel M{discrete v:Valve=lock;let f=match v{lock=>0 N,extend|_=>1 N};\ntimeline{event e when x crosses 1 m and v==lock hysteresis 1 mm{v=extend;reinit(der(q),0 m/s);log \"x\";stop;}\nevent g after e+1 s{stop \"done\";}\n}}";
    let text = fmt(source);
    assert_eq!(fmt(&text), text);
    assert!(
        text.contains("event e when x crosses 1 m and v == lock hysteresis 1 mm {"),
        "{text}"
    );
    assert!(
        text.contains("let f = match v { lock => 0 N, extend | _ => 1 N };"),
        "{text}"
    );
}

#[test]
fn calls_with_units_keep_their_unit() {
    let text = fmt("model M { let i = diag(1, 2, 3) kg*m^2; let j = 2 / f(x) s; }\n");
    assert!(text.contains("let i = diag(1, 2, 3) kg*m^2;"), "{text}");
}

#[test]
fn syntax_errors_are_refused() {
    assert!(matches!(
        format_source("model M { param = ; }"),
        Err(FormatError::Syntax(_))
    ));
}

#[test]
fn empty_and_comment_only_files() {
    assert_eq!(fmt(""), "");
    assert_eq!(fmt("// only\n"), "// only\n");
}

#[test]
fn nodes_flows_and_node_ports_are_formatted() {
    let source = "component R(a:node,b:node){flow q(a->b)=(a-b)/r;}\nmodel M{node t{pressure=0 bar;}\nnode s{volume=1 L;bulk_modulus=1.4 GPa;init=0 bar;}\nflow pump( t -> s )=10 L/min;}";
    let text = fmt(source);
    assert_eq!(fmt(&text), text);
    assert!(text.contains("component R(a: node, b: node) {"), "{text}");
    assert!(
        text.contains("    flow q(a -> b) = (a - b) / r;\n"),
        "{text}"
    );
    assert!(
        text.contains("    node t { pressure = 0 bar; }\n"),
        "{text}"
    );
    assert!(
        text.contains("    node s { volume = 1 L; bulk_modulus = 1.4 GPa; init = 0 bar; }\n"),
        "{text}"
    );
    assert!(
        text.contains("    flow pump(t -> s) = 10 L/min;\n"),
        "{text}"
    );
}
