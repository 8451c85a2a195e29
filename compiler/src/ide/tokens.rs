//! Semantic tokens: every name of the root file that the check bound, classified by what it
//! declares, and every unit written in it. The names come from the check's index (the same
//! binding hover, definition and references read), so highlighting cannot disagree with them.

use super::Analysis;
use super::walk;
use crate::check::{DeclKind, Port};
use crate::diag::FileId;

/// What a token is, in the order of the legend the server announces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum TokenKind {
    Parameter,
    State,
    Let,
    Body,
    Joint,
    Unit,
    EnumVariant,
    Component,
}

impl TokenKind {
    /// Every kind, in legend order.
    pub const ALL: [TokenKind; 8] = [
        TokenKind::Parameter,
        TokenKind::State,
        TokenKind::Let,
        TokenKind::Body,
        TokenKind::Joint,
        TokenKind::Unit,
        TokenKind::EnumVariant,
        TokenKind::Component,
    ];

    /// The token type's name in the legend: the protocol's standard ones where they fit,
    /// else ours (the VS Code extension declares them with a standard super type).
    pub fn legend_name(self) -> &'static str {
        match self {
            TokenKind::Parameter => "parameter",
            TokenKind::State => "state",
            TokenKind::Let => "let",
            TokenKind::Body => "body",
            TokenKind::Joint => "joint",
            TokenKind::Unit => "unit",
            TokenKind::EnumVariant => "enumMember",
            TokenKind::Component => "class",
        }
    }
}

/// One token: a byte range of the root file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token {
    pub start: usize,
    pub end: usize,
    pub kind: TokenKind,
    /// A declaration's own name, not a use of it.
    pub declaration: bool,
}

/// The kind of token a name of a declaration of `kind` (with `port`, for a component
/// parameter) is, if it is highlighted.
fn kind_of(kind: DeclKind, port: Option<Port>) -> Option<TokenKind> {
    Some(match kind {
        DeclKind::Param => TokenKind::Parameter,
        DeclKind::ComponentParam => match port {
            Some(Port::Body) => TokenKind::Body,
            Some(Port::Joint) => TokenKind::Joint,
            Some(Port::Node) => TokenKind::State,
            _ => TokenKind::Parameter,
        },
        DeclKind::State | DeclKind::Node | DeclKind::Discrete => TokenKind::State,
        DeclKind::Let => TokenKind::Let,
        DeclKind::Body => TokenKind::Body,
        DeclKind::Joint => TokenKind::Joint,
        DeclKind::Variant => TokenKind::EnumVariant,
        DeclKind::Component => TokenKind::Component,
        _ => return None,
    })
}

/// The root file's tokens, ordered by start, none overlapping another.
pub fn tokens(analysis: &Analysis) -> Vec<Token> {
    let checked = &analysis.checked;
    let mut tokens: Vec<Token> = checked
        .index
        .in_file(FileId(0))
        .iter()
        .filter_map(|o| {
            let decl = checked.decl(o.decl);
            Some(Token {
                start: o.span.start as usize,
                end: o.span.end as usize,
                kind: kind_of(decl.kind, decl.port)?,
                declaration: o.definition,
            })
        })
        .collect();
    tokens.extend(
        walk::units(&analysis.root().ast)
            .into_iter()
            .map(|u| Token {
                start: u.unit.start as usize,
                end: u.unit.end as usize,
                kind: TokenKind::Unit,
                declaration: false,
            }),
    );
    tokens.retain(|t| t.end > t.start);
    tokens.sort_by_key(|t| (t.start, t.end));
    let mut out: Vec<Token> = Vec::with_capacity(tokens.len());
    for t in tokens {
        if out.last().is_none_or(|last| last.end <= t.start) {
            out.push(t);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{TokenKind, tokens};
    use crate::ide::Analysis;
    use crate::resolve::NoFiles;

    #[test]
    fn ide_tokens_classify_every_bound_name_and_unit() {
        let source = "enum Valve { open, shut }\n\
            model M {\n    param m: kg = 2 kg;\n    let w: N = m * 9.81 m/s^2;\n    \
            state x: m = 0 m;\n    der(x) = 1 m/s;\n    discrete v: Valve = open;\n    \
            body b { mass = m; }\n    joint j: revolute(world -> b) { axis = [0, 1, 0]; }\n}\n";
        let analysis = Analysis::new("m.emtm", source, &NoFiles);
        let found: Vec<(&str, TokenKind, bool)> = tokens(&analysis)
            .iter()
            .map(|t| (&source[t.start..t.end], t.kind, t.declaration))
            .collect();
        use TokenKind::*;
        assert_eq!(
            found,
            [
                ("open", EnumVariant, true),
                ("shut", EnumVariant, true),
                ("m", Parameter, true),
                ("kg", Unit, false),
                ("kg", Unit, false),
                ("w", Let, true),
                ("N", Unit, false),
                ("m", Parameter, false),
                ("m/s^2", Unit, false),
                ("x", State, true),
                ("m", Unit, false),
                ("m", Unit, false),
                ("x", State, false),
                ("m/s", Unit, false),
                ("v", State, true),
                ("open", EnumVariant, false),
                ("b", Body, true),
                ("m", Parameter, false),
                ("j", Joint, true),
                ("b", Body, false),
            ]
        );
    }
}
