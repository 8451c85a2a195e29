//! The table against `grammar.pest`: every keyword the grammar matches is in the table, the
//! reserved ones are exactly the grammar's `keyword` rule, and the words that start items are
//! exactly those the grammar's `item` and `top_item` rules start with.

use super::{KEYWORDS, Role, has_role, is_reserved};

const GRAMMAR: &str = include_str!("../syntax/grammar.pest");

/// The body of rule `name` (from its `{` to the line that closes it), one string.
fn rule_body(name: &str) -> String {
    let mut lines = GRAMMAR.lines().skip_while(|line| {
        line.split_whitespace().next() != Some(name)
            || !line.trim_start()[name.len()..]
                .trim_start()
                .starts_with('=')
    });
    let mut body = String::new();
    for line in lines.by_ref() {
        let code = line.split("//").next().unwrap_or_default();
        body.push_str(code);
        body.push(' ');
        if code.trim_end().ends_with('}') {
            break;
        }
    }
    assert!(!body.is_empty(), "no rule `{name}` in the grammar");
    body
}

/// The quoted words of a rule's body.
fn quoted_words(body: &str) -> Vec<String> {
    body.split('"')
        .skip(1)
        .step_by(2)
        .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphabetic() || c == '_'))
        .map(str::to_owned)
        .collect()
}

/// The names of the rules a rule's body refers to, in order.
fn referenced_rules(body: &str) -> Vec<String> {
    let inner = body.split_once('{').map_or("", |(_, rest)| rest);
    inner
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty() && !w.starts_with(|c: char| c.is_ascii_digit()))
        .map(str::to_owned)
        .collect()
}

/// Every rule name defined in the grammar.
fn rule_names() -> Vec<String> {
    GRAMMAR
        .lines()
        .filter(|line| !line.starts_with(char::is_whitespace) && !line.starts_with("//"))
        .filter_map(|line| {
            let (name, rest) = line.split_once('=')?;
            let name = name.trim();
            (rest.trim_start().starts_with(['{', '_', '@', '$', '!'])
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
            .then(|| name.to_owned())
        })
        .collect()
}

#[test]
fn the_reserved_words_are_the_grammars_keyword_rule() {
    let mut grammar = quoted_words(&rule_body("keyword"));
    grammar.sort();
    let mut table: Vec<String> = KEYWORDS
        .iter()
        .filter(|k| k.reserved)
        .map(|k| k.word.to_owned())
        .collect();
    table.sort();
    assert!(grammar.len() > 30, "only {grammar:?} in the `keyword` rule");
    assert_eq!(table, grammar);
}

#[test]
fn every_keyword_token_of_the_grammar_is_in_the_table() {
    let names = rule_names();
    let tokens: Vec<&String> = names
        .iter()
        .filter(|name| {
            name.starts_with("kw_") || matches!(name.as_str(), "op_or" | "op_and" | "op_not")
        })
        .collect();
    assert!(tokens.len() > 50, "only {tokens:?}");
    for token in tokens {
        for word in quoted_words(&rule_body(token)) {
            assert!(
                KEYWORDS.iter().any(|k| k.word == word),
                "`{word}` ({token}) is not in the lexicon"
            );
        }
    }
    let mut words: Vec<&str> = KEYWORDS.iter().map(|k| k.word).collect();
    words.sort_unstable();
    let n = words.len();
    words.dedup();
    assert_eq!(words.len(), n, "a word is listed twice");
}

/// The keyword each alternative of rule `name` starts with.
fn first_keywords(name: &str) -> Vec<String> {
    referenced_rules(&rule_body(name))
        .iter()
        .map(|alternative| {
            let first = referenced_rules(&rule_body(alternative))
                .into_iter()
                .find(|r| r.starts_with("kw_"))
                .unwrap_or_else(|| panic!("`{alternative}` does not start with a keyword"));
            first.trim_start_matches("kw_").to_owned()
        })
        .collect()
}

#[test]
fn the_item_keywords_are_the_words_items_start_with() {
    let mut grammar = first_keywords("item");
    grammar.sort();
    let mut table: Vec<String> = super::keywords(Role::Item).map(str::to_owned).collect();
    table.sort();
    assert!(table.contains(&"sampling".to_owned()));
    assert_eq!(table, grammar);

    let mut grammar = first_keywords("top_item");
    grammar.sort();
    let mut table: Vec<String> = super::keywords(Role::TopItem).map(str::to_owned).collect();
    table.sort();
    assert_eq!(table, grammar);
    assert!(has_role("model", Role::TopItem) && is_reserved("model"));
    assert!(has_role("flow", Role::Item) && !is_reserved("flow"));
}

#[test]
fn functions_are_listed_once_and_lowered() {
    let mut names: Vec<&str> = super::function_names().collect();
    let n = names.len();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), n, "a function is listed twice");
    // Every listed function is one the lowering knows: calling it with a wrong argument count
    // is an arity error, not an unknown function.
    for name in super::function_names() {
        let source = format!("model M {{ param p = {name}(1, 2, 3, 4, 5); }}");
        let mut sources = crate::diag::SourceMap::default();
        let root = sources.add("f.emtm", source);
        let mut diags = crate::diag::Diagnostics::default();
        let options = crate::pipeline::CompileOptions {
            model: None,
            overrides: Vec::new(),
            simplify: false,
            form: None,
        };
        let _ = crate::pipeline::compile(
            &mut sources,
            root,
            &crate::resolve::NoFiles,
            &options,
            &mut diags,
            &mut crate::pipeline::Timings::default(),
        );
        assert!(
            diags
                .items
                .iter()
                .all(|d| d.code != crate::diag::Code::UnknownFunction),
            "{name}: {:?}",
            diags.items
        );
        assert!(!diags.items.is_empty(), "{name}");
    }
}
