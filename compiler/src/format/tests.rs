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

/// Item headers with `@` at every gap between their pieces: before and after the name, the
/// parameter list and its contents, the keywords, `:`, `->`, `=`, `;` and both braces.
const HEADERS: &[&str] = &[
    "component @ B @ ( @ a: m @ , @ b = 1 @ ) @ { @ let x = a; @ } @\n",
    "component B @ ( @ ) @ { @ } @\n",
    "component R @ ( @ a @ : @ node @ , @ b: node @ ) @ { @ flow @ q @ ( @ a @ -> @ b @ ) @ = @ (a - b) / r @ ; @ } @\n",
    "model @ M @ { @ param a: kg = 1 kg; @ } @\n",
    "model M @ { @ } @\n",
    "enum @ E @ { @ a @ , @ b @ } @\n",
    "use @ std.hydraulics @ ; @\nuse @ \"a.emtm\" @ ; @\nmodel M {}\n",
    "model M {\n    body @ b @ { @ mass = 1 kg; @ } @\n    body @ c @ ; @\n}\n",
    "model M { joint @ q @ : @ revolute @ ( @ world @ -> @ b @ ) @ { @ axis = [0, 0, 1]; @ } @ }\n",
    "model M { joint q: fixed(world -> b) @ ; @ }\n",
    "model M { point_mass @ p @ on @ b @ { @ mass = 1 kg; @ } @ }\n",
    "model M { spring @ s @ ( @ a.p @ -> @ b.q @ ) @ { @ stiffness = 1 N/m; @ } @ }\n",
    "model M { actuator @ s @ ( @ a.p @ -> @ b.q @ ) @ { @ force = 1 N; @ } @ }\n",
    "model M { table @ t @ ( @ linear @ ) @ { @ x = [0, 1]; y = [0, 1]; @ } @ }\n",
    "model M { node @ n @ { @ pressure = 0 bar; @ } @ }\n",
    "model M { world @ { @ marker a = [0, 0, 0] m; @ } @ simulation @ { @ t_end = 1 s; @ } @ }\n",
    "model M { timeline @ { @ event @ e @ at @ 1 s @ { @ stop; @ } @ event @ f @ when @ x > 1 m @ hysteresis @ 1 mm @ { @ stop; @ } @ event @ g @ after @ e @ + 1 s @ { @ stop \"done\"; @ } @ } @ }\n",
    "model M { sampling @ { @ samples = 10; @ summary @ p @ : @ m @ = @ max(x) @ { @ exceed = [1 m, 1 s]; @ } @ } @ }\n",
    "model M { instance @ i @ : @ C @ ( @ a = 1 @ ) @ ; @ }\n",
    "model M { let @ x @ : @ m @ = @ 1 m @ ; @ state @ s @ = @ 0 @ ; @ output @ o @ : @ m @ = @ x @ ; @ }\n",
    "model M { param @ a @ : @ kg @ = @ 1 kg @ ~ @ normal(1 kg, 0.1 kg) @ per cycle @ ; @ }\n",
    "model M { drive @ d @ on @ q @ = @ 1 N @ ; @ discrete @ v @ : @ V @ = @ a @ ; @ }\n",
    "model M { der @ ( @ x @ ) @ = @ 1 @ ; @ gravity @ = @ [0, 0, -9.81] m/s^2 @ ; @ }\n",
    "model M { body b { mass @ = @ 1 kg @ ; @ marker @ tip @ = @ [1, 0, 0] m @ ; @ } }\n",
];

/// `template` with `comment(k)` at its `k`-th `@` for the `k` that `at` selects, and nothing at
/// the others.
fn with_comments(
    template: &str,
    at: &dyn Fn(usize) -> bool,
    comment: &dyn Fn(usize) -> String,
) -> String {
    let mut text = String::new();
    for (k, piece) in template.split('@').enumerate() {
        if k > 0 && at(k - 1) {
            text.push_str(&comment(k - 1));
        }
        text.push_str(piece);
    }
    text
}

fn comment_texts(source: &str) -> Vec<String> {
    super::comments::scan(source)
        .iter()
        .map(|c| c.text(source).trim_end().to_owned())
        .collect()
}

/// Formatting twice gives what formatting once gave, and every comment survives in order, for
/// one comment of each kind at every gap of every header, and for comments at all gaps at once.
#[test]
fn comments_around_item_headers_format_idempotently_and_stay() {
    const KINDS: [&str; 5] = [
        "/* c */",
        "// c\n",
        "/* a\n   b */",
        "// c\n// d\n",
        "/* c */ // d\n",
    ];
    let mut sources = Vec::new();
    for template in HEADERS {
        let gaps = template.matches('@').count();
        for gap in 0..gaps {
            for kind in KINDS {
                sources.push(with_comments(template, &|k| k == gap, &|_| kind.to_owned()));
            }
        }
        sources.push(with_comments(template, &|_| true, &|k| {
            format!("/* c{k} */")
        }));
        sources.push(with_comments(template, &|_| true, &|k| {
            format!("// c{k}\n")
        }));
    }
    for source in &sources {
        let once = fmt(source);
        let twice = fmt(&once);
        assert_eq!(
            twice, once,
            "not idempotent for\n{source}\nformatted once:\n{once}"
        );
        assert_eq!(
            comment_texts(&once),
            comment_texts(source),
            "comments lost or reordered for\n{source}\nformatted:\n{once}"
        );
    }
    assert!(sources.len() > 1000, "{} cases", sources.len());
}

/// A comment between a header and its brace stays there, inline; a line comment ends the
/// header's line and the brace follows on the next.
#[test]
fn header_comments_stay_where_they_were_written() {
    assert_eq!(
        fmt("component B() /* c */ {\n}\n"),
        "component B() /* c */ {}\n"
    );
    assert_eq!(
        fmt("component  B( a: m )  /* c */  { let x = a; }"),
        "component B(a: m) /* c */ {\n    let x = a;\n}\n"
    );
    assert_eq!(
        fmt("model /* m */ M // header\n{ body b /* b */ { mass = 1 kg; } }"),
        "model /* m */ M // header\n{\n    body b /* b */ { mass = 1 kg; }\n}\n"
    );
    assert_eq!(
        fmt("model M { joint q: revolute(world -> /* child */ b) { axis = [0, 0, 1]; } }"),
        "model M {\n    joint q: revolute(world -> /* child */ b) { axis = [0, 0, 1]; }\n}\n"
    );
    // The rest of the item is formatted as usual, not copied as written.
    assert_eq!(
        fmt("model M {\n  let   x /* c */ =  1+2 ;\n}"),
        "model M {\n    let x /* c */ = 1 + 2;\n}\n"
    );
}
