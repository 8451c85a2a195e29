//! The columns of a trajectory after `time` (the solver state, the outputs, the energies,
//! the segment and the discrete variables), and `--columns`: which of them a run writes.
//!
//! A column is chosen by its name (`x`, `der(theta)`, `lift.force`), its CSV header (`x
//! [m]`) or a glob pattern over the names (`*` any run of characters, `?` one character:
//! `blade.*`, `der(*)`). A name that is no column is an error listing the columns it is
//! close to, since a typo in a long list of names is the likely cause.

use anyhow::{Result, bail};
use emtm_compiler::diag::suggest::edit_distance;

/// One column of a trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// The name without unit: the state's, the output's, `segment`, the discrete variable's.
    pub name: String,
    /// The CSV header: the name, then ` [unit]` for outputs with a unit, an enum's coding.
    pub header: String,
    /// The unit the values are in (SI for states), for the Parquet schema.
    pub unit: Option<String>,
    /// An enum's coding, `idle=0 filling=1`.
    pub coding: Option<String>,
    /// Whole numbers by construction (`segment`): an integer column in Parquet.
    pub integer: bool,
}

impl Column {
    pub fn real(name: &str, header: &str, unit: Option<String>) -> Self {
        Column {
            name: name.to_string(),
            header: header.to_string(),
            unit,
            coding: None,
            integer: false,
        }
    }
}

/// Near matches listed for a name that is no column.
const NEAR_MATCHES: usize = 6;

/// The indices into `columns` that `wanted` (the items of `--columns`) select, in the order
/// given, each once; globs expand in the trajectory's order. `time` is always the first
/// column of a trajectory and may be named without effect.
pub fn select(columns: &[Column], wanted: &[String]) -> Result<Vec<usize>> {
    let mut selected: Vec<usize> = Vec::new();
    let mut add = |index: usize| {
        if !selected.contains(&index) {
            selected.push(index);
        }
    };
    for item in wanted {
        let item = item.trim();
        if item.is_empty() {
            bail!("`--columns`: an empty name (two commas, or a comma at an end)");
        }
        if item == "time" {
            continue;
        }
        if item.contains(['*', '?']) {
            let matches: Vec<usize> = (0..columns.len())
                .filter(|&i| glob(item, &columns[i].name) || glob(item, &columns[i].header))
                .collect();
            if matches.is_empty() {
                bail!(
                    "`--columns {item}`: the pattern matches no column{}",
                    near_matches_note(columns, item)
                );
            }
            matches.into_iter().for_each(&mut add);
            continue;
        }
        match columns
            .iter()
            .position(|c| c.name == item || c.header == item)
        {
            Some(index) => add(index),
            None => bail!(
                "`--columns {item}`: the trajectory has no column `{item}`{}",
                near_matches_note(columns, item)
            ),
        }
    }
    Ok(selected)
}

/// `; near matches: `a`, `b`` or, with none near, the first columns.
fn near_matches_note(columns: &[Column], item: &str) -> String {
    let near = near_matches(columns, item);
    if !near.is_empty() {
        return format!("; near matches: {}", quoted(&near));
    }
    let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
    let shown = &names[..names.len().min(12)];
    let more = names.len() - shown.len();
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!(" (its columns: time, {}{more})", quoted(shown))
}

fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The names within a third of `item`'s length in edits (at least 2), or that hold it or
/// its stem (the part before a glob character) as a part, nearest first.
fn near_matches<'a>(columns: &'a [Column], item: &str) -> Vec<&'a str> {
    let stem: String = item
        .chars()
        .take_while(|c| !matches!(c, '*' | '?'))
        .collect::<String>()
        .to_lowercase();
    let max_distance = (item.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, &str)> = columns
        .iter()
        .filter_map(|c| {
            let name = c.name.as_str();
            let distance = edit_distance(&item.to_lowercase(), &name.to_lowercase());
            let holds = stem.chars().count() >= 3 && name.to_lowercase().contains(&stem);
            (distance <= max_distance || holds).then_some((distance, name))
        })
        .collect();
    scored.sort_by_key(|&(distance, _)| distance);
    scored
        .into_iter()
        .map(|(_, name)| name)
        .take(NEAR_MATCHES)
        .collect()
}

/// Whether `pattern` (`*`: any run of characters, `?`: one character) matches all of `text`.
fn glob(pattern: &str, text: &str) -> bool {
    let pattern: Vec<char> = pattern.chars().collect();
    let text: Vec<char> = text.chars().collect();
    // The classic linear matcher: on a mismatch after a `*`, let the star take one more
    // character.
    let (mut p, mut t) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while t < text.len() {
        if p < pattern.len() && (pattern[p] == '?' || pattern[p] == text[t]) {
            p += 1;
            t += 1;
        } else if p < pattern.len() && pattern[p] == '*' {
            star = Some((p, t));
            p += 1;
        } else if let Some((star_p, star_t)) = star {
            p = star_p + 1;
            t = star_t + 1;
            star = Some((star_p, star_t + 1));
        } else {
            return false;
        }
    }
    pattern[p..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn columns() -> Vec<Column> {
        ["theta", "der(theta)", "blade.force", "blade.depth", "speed"]
            .iter()
            .map(|name| Column::real(name, name, None))
            .chain([Column::real("x", "x [m]", Some("m".into()))])
            .collect()
    }

    fn select_names(wanted: &[&str]) -> Result<Vec<usize>> {
        let wanted: Vec<String> = wanted.iter().map(|s| s.to_string()).collect();
        select(&columns(), &wanted)
    }

    #[test]
    fn names_headers_and_globs_select_in_the_order_given() {
        assert_eq!(
            select_names(&["speed", "theta"]).expect("selected"),
            vec![4, 0]
        );
        assert_eq!(select_names(&["x [m]"]).expect("selected"), vec![5]);
        assert_eq!(
            select_names(&["blade.*", "speed"]).expect("selected"),
            vec![2, 3, 4]
        );
        assert_eq!(
            select_names(&["der(*)", "theta", "?"]).expect("selected"),
            vec![1, 0, 5]
        );
        assert_eq!(
            select_names(&["time", "speed", "speed"]).expect("selected"),
            vec![4]
        );
    }

    #[test]
    fn an_unknown_name_lists_its_near_matches() {
        let message = select_names(&["blade.forse"])
            .expect_err("an error")
            .to_string();
        assert_eq!(
            message,
            "`--columns blade.forse`: the trajectory has no column `blade.forse`; near matches: `blade.force`"
        );
        let message = select_names(&["blade*x"])
            .expect_err("an error")
            .to_string();
        assert!(
            message.contains(
                "the pattern matches no column; near matches: `blade.force`, `blade.depth`"
            ),
            "{message}"
        );
        let message = select_names(&["zzzzzzzz"])
            .expect_err("an error")
            .to_string();
        assert!(message.ends_with("(its columns: time, `theta`, `der(theta)`, `blade.force`, `blade.depth`, `speed`, `x`)"), "{message}");
        assert!(select_names(&["speed", ""]).is_err());
    }

    #[test]
    fn globs_match_whole_names() {
        assert!(glob("a*c", "abbbc"));
        assert!(glob("*", ""));
        assert!(glob("a?c", "abc"));
        assert!(!glob("a*c", "abcd"));
        assert!(!glob("a?c", "ac"));
        assert!(glob("*.force", "blade.force"));
        assert!(glob("a*b*c", "aXbYbZc"));
    }
}
