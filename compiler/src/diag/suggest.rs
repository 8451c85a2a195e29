//! "Did you mean …?" suggestions for misspelled names.
//!
//! Every stage that meets an unknown name (units, parameters, bodies, markers, built-in
//! functions) wants the same help line, so the edit distance lives here once. The distance is
//! the optimal-string-alignment variant of Damerau–Levenshtein: a swapped pair of neighbouring
//! characters (`lenght`, `dampign`) counts as one edit, which matches how people mistype.

/// Names longer than this get no suggestion.
pub const MAX_SUGGESTED_NAME_CHARS: usize = 64;

/// The candidate closest to `name`, if one is close enough to be a plausible typo.
///
/// A candidate that differs only in letter case wins outright (`KN` → `kN`, `PA` → `Pa`),
/// because case slips are the most common unit mistake. Otherwise the candidate with the
/// smallest edit distance is returned, provided the distance is at most a third of the name's
/// length (and at least 1) and leaves at least one character in place, so short names do not
/// attract arbitrary suggestions (`x` never becomes `m`). Ties go to the candidate that comes
/// first, which keeps the output deterministic. A candidate equal to `name` is never
/// suggested: a name that exists is not a typo.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let n_name_chars = name.chars().count();
    // Typos happen in names people type; a longer one is generated text, and the distance
    // costs the product of the lengths.
    if n_name_chars > MAX_SUGGESTED_NAME_CHARS {
        return None;
    }
    let max_distance = (n_name_chars / 3).max(1);
    let mut best: Option<(&'a str, usize)> = None;
    let mut scratch = EditDistanceScratch::default();
    for candidate in candidates {
        if candidate == name {
            continue;
        }
        let is_case_slip = candidate
            .chars()
            .flat_map(char::to_lowercase)
            .eq(name.chars().flat_map(char::to_lowercase));
        if is_case_slip {
            return Some(candidate);
        }
        let n_candidate_chars = candidate.chars().count();
        if n_candidate_chars.abs_diff(n_name_chars) > max_distance {
            continue;
        }
        let distance = scratch.distance(name, candidate);
        let is_close = distance <= max_distance && distance < n_name_chars;
        let is_better = best.is_none_or(|(_, best_distance)| distance < best_distance);
        if is_close && is_better {
            best = Some((candidate, distance));
        }
    }
    best.map(|(candidate, _)| candidate)
}

/// The optimal-string-alignment edit distance between two strings, counted in characters:
/// insertions, deletions, substitutions and transpositions of adjacent characters each cost 1.
pub fn edit_distance(lhs: &str, rhs: &str) -> usize {
    EditDistanceScratch::default().distance(lhs, rhs)
}

/// Buffers reused across the candidates of one suggestion, so scanning a catalogue does not
/// allocate three rows per candidate.
#[derive(Default)]
struct EditDistanceScratch {
    lhs_chars: Vec<char>,
    rhs_chars: Vec<char>,
    row_before_previous: Vec<usize>,
    previous_row: Vec<usize>,
    current_row: Vec<usize>,
}

impl EditDistanceScratch {
    fn distance(&mut self, lhs: &str, rhs: &str) -> usize {
        self.lhs_chars.clear();
        self.lhs_chars.extend(lhs.chars());
        self.rhs_chars.clear();
        self.rhs_chars.extend(rhs.chars());
        let n_rhs = self.rhs_chars.len();
        if self.lhs_chars.is_empty() {
            return n_rhs;
        }
        if n_rhs == 0 {
            return self.lhs_chars.len();
        }

        // Row `i` holds the distances between the first `i` characters of `lhs` and every
        // prefix of `rhs`; a transposition looks two rows back.
        self.row_before_previous.clear();
        self.row_before_previous.resize(n_rhs + 1, 0);
        self.previous_row.clear();
        self.previous_row.extend(0..=n_rhs);
        self.current_row.clear();
        self.current_row.resize(n_rhs + 1, 0);

        for lhs_idx in 1..=self.lhs_chars.len() {
            self.current_row[0] = lhs_idx;
            let lhs_char = self.lhs_chars[lhs_idx - 1];
            for rhs_idx in 1..=n_rhs {
                let rhs_char = self.rhs_chars[rhs_idx - 1];
                let substitution_cost = usize::from(lhs_char != rhs_char);
                let mut distance = (self.previous_row[rhs_idx] + 1)
                    .min(self.current_row[rhs_idx - 1] + 1)
                    .min(self.previous_row[rhs_idx - 1] + substitution_cost);
                let is_transposition = lhs_idx > 1
                    && rhs_idx > 1
                    && lhs_char == self.rhs_chars[rhs_idx - 2]
                    && self.lhs_chars[lhs_idx - 2] == rhs_char;
                if is_transposition {
                    distance = distance.min(self.row_before_previous[rhs_idx - 2] + 1);
                }
                self.current_row[rhs_idx] = distance;
            }
            std::mem::swap(&mut self.row_before_previous, &mut self.previous_row);
            std::mem::swap(&mut self.previous_row, &mut self.current_row);
        }
        self.previous_row[n_rhs]
    }
}

#[cfg(test)]
mod tests;
