//! `spec/cli.md`'s overview lists the commands `emtm --help` lists, in its order, and each
//! command is described: a `## \`emtm NAME\`` section of the chapter, or `spec/editors.md` for
//! the editor commands.

use crate::common::{emtm, root};

/// The command names of a `Commands:` list: the first word of each indented line after it,
/// up to the first line that is not indented.
fn commands(text: &str) -> Vec<String> {
    text.lines()
        .skip_while(|l| l.trim() != "Commands:")
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_owned)
        .collect()
}

#[test]
fn cli_spec_overview_lists_every_command_of_the_help() {
    let out = emtm(&["--help"]);
    assert!(out.status.success());
    let help = commands(&String::from_utf8_lossy(&out.stdout));
    assert!(help.len() >= 9, "{help:?}");
    let spec = std::fs::read_to_string(root().join("spec/cli.md")).expect("spec/cli.md");
    assert_eq!(
        commands(&spec),
        help,
        "spec/cli.md's overview against `emtm --help`"
    );
    let editors = std::fs::read_to_string(root().join("spec/editors.md")).expect("editors.md");
    for name in help.iter().filter(|n| *n != "help") {
        let section = format!("\n## `emtm {name}`");
        assert!(
            spec.contains(&section) || editors.contains(&format!("`emtm {name}`")),
            "`emtm {name}` is described neither in spec/cli.md nor in spec/editors.md"
        );
    }
}
