//! Output file names: quantity and column names made safe as file names, and kept distinct
//! within one `emtm plot` run.
//!
//! Names come from models and CSV headers (`lift_force [kN]`), so they may hold spaces,
//! brackets or slashes; only `[A-Za-z0-9_.-]` reaches the file system. Two plots whose names
//! sanitise alike (or two summaries with the same quantity) would overwrite each other, so a
//! later one gets `-2`, `-3`, ... before the extension.

use std::collections::HashSet;

/// `name` with every character outside `[A-Za-z0-9_.-]` replaced by `_`. A leading `.` also
/// becomes `_` (no hidden files), and an empty name becomes `unnamed`.
pub fn sanitise_file_stem(name: &str) -> String {
    let mut stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if stem.starts_with('.') {
        stem.replace_range(0..1, "_");
    }
    if stem.is_empty() {
        stem.push_str("unnamed");
    }
    stem
}

/// A column name without its unit: `lift_force [kN]` → `lift_force`.
pub fn strip_unit(column: &str) -> &str {
    match column.find(" [") {
        Some(open) if column.ends_with(']') => &column[..open],
        _ => column,
    }
}

/// The file names handed out so far in one run.
#[derive(Debug, Default)]
pub struct FileNames {
    taken: HashSet<String>,
}

impl FileNames {
    /// A file name `<prefix><sanitised name>.<extension>` not handed out before.
    pub fn claim(&mut self, prefix: &str, name: &str, extension: &str) -> String {
        let stem = format!("{prefix}{}", sanitise_file_stem(name));
        let mut candidate = format!("{stem}.{extension}");
        let mut copy_number = 2_u64;
        while self.taken.contains(&candidate) {
            candidate = format!("{stem}-{copy_number}.{extension}");
            copy_number += 1;
        }
        self.taken.insert(candidate.clone());
        candidate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unsafe_characters_become_underscores() {
        assert_eq!(sanitise_file_stem("lift_force [kN]"), "lift_force__kN_");
        assert_eq!(sanitise_file_stem("a/b\\c:d"), "a_b_c_d");
        assert_eq!(sanitise_file_stem("peak-lift.v2"), "peak-lift.v2");
        assert_eq!(sanitise_file_stem("Größe"), "Gr__e");
        assert_eq!(sanitise_file_stem(".."), "_.");
        assert_eq!(sanitise_file_stem(""), "unnamed");
    }

    #[test]
    fn units_are_stripped_only_when_bracketed_at_the_end() {
        assert_eq!(strip_unit("lift_force [kN]"), "lift_force");
        assert_eq!(strip_unit("time [s]"), "time");
        assert_eq!(strip_unit("der(slew)"), "der(slew)");
        assert_eq!(strip_unit("a [b] c"), "a [b] c");
    }

    #[test]
    fn clashing_names_get_numbered() {
        let mut names = FileNames::default();
        assert_eq!(names.claim("", "peak lift", "svg"), "peak_lift.svg");
        assert_eq!(names.claim("", "peak_lift", "svg"), "peak_lift-2.svg");
        assert_eq!(names.claim("", "peak/lift", "svg"), "peak_lift-3.svg");
        assert_eq!(
            names.claim("factor-", "peak_lift", "svg"),
            "factor-peak_lift.svg"
        );
        assert_eq!(names.claim("", "peak_lift", "png"), "peak_lift.png");
    }
}
