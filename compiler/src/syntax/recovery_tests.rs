//! Recovery from syntax errors: every error reported with its own span, and every item that
//! parses kept. Checked on small files and on every model file of the repository with a broken
//! statement put in front of one of its items, or the `;` of one of its items taken away.

use super::parse;
use super::pieces_tests::model_files;
use super::print::{self, Spans};
use crate::ast;
use crate::diag::{Code, Diagnostic, FileId};

const FILE: FileId = FileId(5);

fn errors(source: &str) -> Vec<Diagnostic> {
    let (_, diagnostics) = parse(FILE, source);
    diagnostics
}

fn primary_start(d: &Diagnostic) -> u32 {
    d.labels
        .iter()
        .find(|l| l.primary)
        .map_or(u32::MAX, |l| l.span.start)
}

/// The names of the items of the file's models and components, in order.
fn item_names(file: &ast::File) -> Vec<String> {
    let mut names = Vec::new();
    for top in &file.items {
        match top {
            ast::TopItem::Model(m) => {
                names.push(m.name.name.clone());
                names.extend(m.items.iter().map(print_item));
            }
            ast::TopItem::Component(c) => {
                names.push(c.name.name.clone());
                names.extend(c.items.iter().map(print_item));
            }
            ast::TopItem::Enum(e) => names.push(e.name.name.clone()),
            ast::TopItem::Use(_) => names.push("use".to_owned()),
        }
    }
    names
}

/// An item's first printed word and its name, `param a`.
fn print_item(item: &ast::Item) -> String {
    let model = ast::File {
        items: vec![ast::TopItem::Model(ast::Model {
            name: ast::Ident {
                name: String::new(),
                span: item.span(),
            },
            items: vec![item.clone()],
            span: item.span(),
        })],
        skipped: Vec::new(),
    };
    let text = print::file(&model, Spans::Hide);
    let line = text
        .lines()
        .nth(1)
        .unwrap_or_default()
        .trim()
        .trim_start_matches('(');
    line.split_whitespace()
        .take(2)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The golden with a syntax error in each of five items.
const FIVE_ERRORS: &str = include_str!("../../../tests/diagnostics/syntax-error-five-items.emtm");

#[test]
fn five_errors_in_five_items_are_all_reported() {
    let (file, diagnostics) = parse(FILE, FIVE_ERRORS);
    assert_eq!(diagnostics.len(), 5, "{diagnostics:#?}");
    assert!(diagnostics.iter().all(|d| d.code == Code::SyntaxError));
    let starts: Vec<u32> = diagnostics.iter().map(primary_start).collect();
    let mut sorted = starts.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(starts, sorted, "one span each, in order");
    let line_of = |offset: u32| FIVE_ERRORS[..offset as usize].matches('\n').count() + 1;
    let lines: Vec<usize> = starts.iter().map(|&s| line_of(s)).collect();
    assert_eq!(lines, [5, 7, 9, 12, 13]);
    assert_eq!(file.skipped.len(), 5);
    assert_eq!(
        item_names(&file),
        ["M", "param a", "let c", "state x", "output y", "Valve"]
    );
}

#[test]
fn an_unclosed_brace_at_the_end_is_one_error() {
    let source = "model M {\n    param a = 1;\n    body b {\n        mass = 1 kg;\n";
    let (file, diagnostics) = parse(FILE, source);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    let label = diagnostics[0].labels.iter().find(|l| !l.primary);
    assert_eq!(
        label.map(|l| l.message.as_str()),
        Some("this `{` is never closed")
    );
    assert_eq!(item_names(&file), ["M", "param a"]);

    let source = "model A {\n    param a = 1;\n\nmodel B { param b = 2; }\n";
    let (file, diagnostics) = parse(FILE, source);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    assert_eq!(diagnostics[0].message, "expected `}` or an item");
    assert_eq!(item_names(&file), ["A", "param a", "B", "param b"]);
}

#[test]
fn an_unclosed_comment_is_one_error() {
    let source = "model M {\n    param a = 1; /* note\n    param b = 2;\n}\n";
    let (file, diagnostics) = parse(FILE, source);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    assert_eq!(diagnostics[0].message, "unclosed block comment");
    assert_eq!(item_names(&file), ["M", "param a"]);
}

#[test]
fn errors_at_the_top_level_cost_their_text_only() {
    let source = "param x = 1;\nmodel M { param a = 1; }\n}\nenum E { a b }\nuse std.mechanics\nmodel N {}\n";
    let diagnostics = errors(source);
    assert_eq!(diagnostics.len(), 4, "{diagnostics:#?}");
    let (file, _) = parse(FILE, source);
    assert_eq!(item_names(&file), ["M", "param a", "N"]);
}

/// Texts that are each one syntax error, whatever follows them.
const BROKEN: &[&str] = &[
    "param = ;\n",
    "let x = 1 +;\n",
    "state s = (1;\n",
    "body b { mass = ; }\n",
    "joint j: ball(a -> b) { axis = [0, 1, 0]; }\n",
    "output o = 2 kg m;\n",
];

/// Every model file with a broken statement in front of each of its first items (of every
/// model and component): one error, and the same items as before.
#[test]
fn a_broken_statement_costs_nothing_else() {
    let mut variants = 0;
    for (n, path) in model_files().iter().enumerate() {
        let source = std::fs::read_to_string(path).expect("model file");
        let (file, diagnostics) = parse(FILE, &source);
        if !diagnostics.is_empty() {
            continue;
        }
        let expected = print::file(&file, Spans::Hide);
        let starts = file.items.iter().flat_map(|top| {
            let items: &[ast::Item] = match top {
                ast::TopItem::Model(m) => &m.items,
                ast::TopItem::Component(c) => &c.items,
                _ => &[],
            };
            items.iter().take(3).map(|i| i.span().start as usize)
        });
        let starts: Vec<usize> = starts.chain(file.items.first().map(|_| 0)).collect();
        for (k, &at) in starts.iter().enumerate() {
            let broken = BROKEN[(n + k) % BROKEN.len()];
            let text = format!("{}{broken}{}", &source[..at], &source[at..]);
            let (again, diagnostics) = parse(FILE, &text);
            let what = format!("{} with `{}` at {at}", path.display(), broken.trim());
            assert_eq!(diagnostics.len(), 1, "{what}: {diagnostics:#?}");
            assert_eq!(diagnostics[0].code, Code::SyntaxError, "{what}");
            assert_eq!(print::file(&again, Spans::Hide), expected, "{what}");
            variants += 1;
        }
    }
    assert!(variants > 500, "only {variants} variants");
}

/// The places in front of the statements of blocks, with a broken statement for each: the
/// first event of a timeline and the first action of each event, the first setting of a
/// `simulation`, the first entry of a `sampling` block.
fn statement_places(file: &ast::File) -> Vec<(usize, &'static str)> {
    let mut places = Vec::new();
    for top in &file.items {
        let items: &[ast::Item] = match top {
            ast::TopItem::Model(m) => &m.items,
            ast::TopItem::Component(c) => &c.items,
            _ => continue,
        };
        for item in items {
            match item {
                ast::Item::Timeline(t) => {
                    if let Some(event) = t.events.first() {
                        places.push((event.span.start, "event broken at { stop; }\n"));
                    }
                    for event in &t.events {
                        if let Some(action) = event.actions.first() {
                            places.push((action.span().start, "reinit(x, );\n"));
                        }
                    }
                }
                ast::Item::Simulation(s) => {
                    if let Some(p) = s.props.first() {
                        places.push((p.span.start, "t_end = 2 s s;\n"));
                    }
                }
                ast::Item::Sampling(s) => {
                    if let Some(e) = s.entries.first() {
                        places.push((e.span().start, "summary peak = ;\n"));
                    }
                }
                _ => {}
            }
        }
    }
    places
        .into_iter()
        .map(|(at, broken)| (at as usize, broken))
        .collect()
}

/// Every model file with a broken statement in front of statements of its timelines, events,
/// `simulation` and `sampling` blocks: one error, and the same tree as before.
#[test]
fn a_broken_statement_inside_a_block_costs_nothing_else() {
    let mut variants = 0;
    for path in model_files() {
        let source = std::fs::read_to_string(&path).expect("model file");
        let (file, diagnostics) = parse(FILE, &source);
        if !diagnostics.is_empty() {
            continue;
        }
        let expected = print::file(&file, Spans::Hide);
        for (at, broken) in statement_places(&file) {
            let text = format!("{}{broken}{}", &source[..at], &source[at..]);
            let (again, diagnostics) = parse(FILE, &text);
            let what = format!("{} with `{}` at {at}", path.display(), broken.trim());
            assert_eq!(diagnostics.len(), 1, "{what}: {diagnostics:#?}");
            assert_eq!(diagnostics[0].code, Code::SyntaxError, "{what}");
            assert_eq!(print::file(&again, Spans::Hide), expected, "{what}");
            variants += 1;
        }
    }
    assert!(variants > 100, "only {variants} variants");
}

#[test]
fn an_event_left_open_ends_at_the_next_event_or_item() {
    let source = "model M {\n    state x = 0;\n    timeline {\n        event a at 1 s {\n            stop;\n        event b at 2 s { stop; }\n    }\n    param p = 1;\n}\n";
    let (file, diagnostics) = parse(FILE, source);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    let printed = print::file(&file, Spans::Hide);
    assert!(
        printed.contains("(event a") && printed.contains("(event b"),
        "{printed}"
    );
    assert!(printed.contains("(param p"), "{printed}");
    let source = "model M {\n    timeline {\n        event a at 1 s {\n            stop;\n    param p = 1;\n}\n";
    let (file, diagnostics) = parse(FILE, source);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    let printed = print::file(&file, Spans::Hide);
    assert!(
        printed.contains("(event a") && printed.contains("(param p"),
        "{printed}"
    );
}

/// Every model file with the `;` of one of its `param`, `let` or `output` items taken away:
/// one error, and every other item kept.
#[test]
fn a_missing_semicolon_costs_its_own_item() {
    let mut variants = 0;
    for path in model_files() {
        let source = std::fs::read_to_string(&path).expect("model file");
        let (file, diagnostics) = parse(FILE, &source);
        if !diagnostics.is_empty() {
            continue;
        }
        for (t, top) in file.items.iter().enumerate() {
            let ast::TopItem::Model(model) = top else {
                continue;
            };
            for (i, item) in model.items.iter().enumerate() {
                if !matches!(
                    item,
                    ast::Item::Param(_) | ast::Item::Let(_) | ast::Item::Output(_)
                ) {
                    continue;
                }
                let end = item.span().end as usize;
                // Only where a line break follows, as it does in the files people write.
                let after = &source[end..];
                let line_rest = after.split('\n').next().unwrap_or_default();
                if !after.contains('\n') || !line_rest.trim().is_empty() {
                    continue;
                }
                let text = format!("{}{}", &source[..end - 1], &source[end..]);
                let (again, diagnostics) = parse(FILE, &text);
                let what = format!("{} without the `;` at {end}", path.display());
                assert_eq!(diagnostics.len(), 1, "{what}: {diagnostics:#?}");
                let mut expected = file.clone();
                if let ast::TopItem::Model(m) = &mut expected.items[t] {
                    m.items.remove(i);
                }
                assert_eq!(
                    print::file(&again, Spans::Hide),
                    print::file(&expected, Spans::Hide),
                    "{what}"
                );
                variants += 1;
            }
        }
    }
    assert!(variants > 300, "only {variants} variants");
}

#[test]
fn parsing_stops_after_a_hundred_errors() {
    let limit = super::parse::MAX_SYNTAX_ERRORS;
    let lines: Vec<String> = (0..20_000).map(|i| format!("    param a{i} = ;")).collect();
    let source = format!(
        "model M {{\n{}\n    param last = 1;\n}}\n",
        lines.join("\n")
    );
    let (file, diagnostics) = parse(FILE, &source);
    assert_eq!(diagnostics.len(), limit);
    let last = diagnostics.last().expect("the last error");
    assert_eq!(
        last.notes,
        [format!("parsing stopped here after {limit} syntax errors")]
    );
    // The model is kept with what came before the last error; the rest is skipped.
    assert_eq!(file.items.len(), 1);
    assert_eq!(
        file.skipped.last().map(|s| s.end as usize),
        Some(source.len())
    );
}
