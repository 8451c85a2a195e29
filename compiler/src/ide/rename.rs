//! Renaming a declaration: which declaration the name at a position is, and whether the new
//! name may replace it. The places to edit are its references ([`super::references_to`]).

use super::{Analysis, occurrence_at};
use crate::check::{DeclId, DeclKind};
use crate::lexicon;

/// A declaration that can be renamed, with its current name's place in the root file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Renamable {
    pub decl: DeclId,
    /// The byte range of the name at the position asked about.
    pub start: usize,
    pub end: usize,
}

/// The declaration the name at byte `offset` of the root file means, if it can be renamed:
/// not a library's, and not a `world` block or timeline keyword.
pub fn prepare(analysis: &Analysis, offset: usize) -> Result<Renamable, String> {
    let at = occurrence_at(analysis, offset).ok_or("there is no declared name here to rename")?;
    let decl = analysis.checked.decl(at.decl);
    let file = &analysis.files[decl.span.file.0 as usize];
    if let Some(module) = &file.library {
        return Err(format!(
            "`{}` is declared in the standard library (`{module}`), which cannot be edited",
            decl.name
        ));
    }
    Ok(Renamable {
        decl: at.decl,
        start: at.span.start as usize,
        end: at.span.end as usize,
    })
}

/// Why declaration `decl` cannot be named `new_name`, if it cannot: the name is not an
/// identifier, is a keyword or built-in name, or is already taken where the declaration
/// lives.
pub fn refusal(analysis: &Analysis, decl: DeclId, new_name: &str) -> Option<String> {
    let mut chars = new_name.chars();
    let identifier = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !identifier {
        return Some(format!(
            "`{new_name}` is not a name (letters, digits and `_`, not starting with a digit)"
        ));
    }
    if lexicon::is_reserved(new_name) {
        return Some(format!("`{new_name}` is a keyword"));
    }
    if lexicon::is_reserved_name(new_name) || lexicon::is_function(new_name) {
        return Some(format!("`{new_name}` is a built-in name"));
    }
    let checked = &analysis.checked;
    let this = checked.decl(decl);
    if this.name == new_name {
        return None;
    }
    // Declarations beside it: markers of one body, variants of one enum, items of one
    // model, the top-level declarations of the loaded files.
    let sibling = checked
        .decls
        .iter()
        .enumerate()
        .find(|(i, d)| *i != decl.0 as usize && d.parent == this.parent && d.name == new_name);
    if let Some((_, other)) = sibling {
        return Some(format!(
            "`{new_name}` is already declared here ({} `{new_name}`)",
            other.kind.keyword()
        ));
    }
    // Names of the model or component it belongs to: its items and instances, and for a
    // timeline's event the events of every timeline, for a world marker every world block's.
    let mut container = this.parent;
    while let Some(c) = container {
        if checked.decl(c).kind.is_container() {
            break;
        }
        container = checked.decl(c).parent;
    }
    let scope = container.and_then(|c| checked.scope(c))?;
    let names = match this.kind {
        DeclKind::Event => &scope.events,
        DeclKind::Marker
            if this
                .parent
                .is_some_and(|p| checked.decl(p).kind == DeclKind::World) =>
        {
            &scope.world_markers
        }
        DeclKind::Marker | DeclKind::Variant => return None,
        _ => &scope.names,
    };
    names.get(new_name).map(|&other| {
        format!(
            "`{new_name}` is already declared in this {} ({} `{new_name}`)",
            checked
                .decl(container.expect("a scope has its container"))
                .kind
                .keyword(),
            checked.decl(other).kind.keyword()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::{prepare, refusal};
    use crate::ide::{Analysis, references_to};
    use crate::resolve::NoFiles;

    const SOURCE: &str = "model M {\n    param k: N/m = 10 N/m;\n    let f: N = k * 1 m;\n    \
        body b { mass = 1 kg; marker tip = [1, 0, 0] m; marker end = [2, 0, 0] m; }\n    \
        output o: N = f + k * 2 m;\n}\n";

    #[test]
    fn ide_rename_finds_the_declaration_and_its_uses() {
        let analysis = Analysis::new("m.emtm", SOURCE, &NoFiles);
        let at = SOURCE.find("k * 1").expect("use");
        let r = prepare(&analysis, at).expect("renamable");
        assert_eq!(&SOURCE[r.start..r.end], "k");
        let places: Vec<usize> = references_to(&analysis, r.decl, true)
            .iter()
            .map(|p| p.start)
            .collect();
        assert_eq!(
            places,
            [
                SOURCE.find("k: N/m").expect("decl"),
                at,
                SOURCE.find("k * 2").expect("use")
            ]
        );
        assert_eq!(refusal(&analysis, r.decl, "stiffness"), None);
    }

    #[test]
    fn ide_rename_refuses_taken_names_keywords_and_non_names() {
        let analysis = Analysis::new("m.emtm", SOURCE, &NoFiles);
        let k = prepare(&analysis, SOURCE.find("k:").expect("k"))
            .expect("k")
            .decl;
        let refused = |decl, name| refusal(&analysis, decl, name).unwrap_or_default();
        assert!(
            refused(k, "f").contains("already declared"),
            "{}",
            refused(k, "f")
        );
        assert!(refused(k, "b").contains("already declared"));
        assert!(refused(k, "param").contains("keyword"));
        assert!(refused(k, "model").contains("keyword"));
        assert!(refused(k, "sin").contains("built-in"));
        assert!(refused(k, "pi").contains("built-in"));
        assert!(refused(k, "2k").contains("not a name"));
        assert!(refused(k, "").contains("not a name"));
        let tip = prepare(&analysis, SOURCE.find("tip").expect("tip"))
            .expect("tip")
            .decl;
        assert!(refused(tip, "end").contains("already declared"));
        // A marker's name is its body's: another item of the model may share it.
        assert_eq!(refusal(&analysis, tip, "f"), None);
        assert!(prepare(&analysis, SOURCE.find("1 kg").expect("number")).is_err());
    }
}
