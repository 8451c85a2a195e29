//! Every `.emtm` file of the repository, for the tests that run over all of them: the parser's
//! (pieces against a whole-file parse, recovery) and, included through `#[path]`, the language
//! server's agreement with `emtm check`.

use std::path::{Path, PathBuf};

/// The `.emtm` files under the `examples`, `tests` and `stdlib` folders of the repository at
/// `root`, sorted.
pub fn model_files(root: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![
        root.join("examples"),
        root.join("tests"),
        root.join("stdlib"),
    ];
    while let Some(dir) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "emtm") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}
