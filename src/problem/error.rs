//! Field-level validation errors for problem files.

/// Why a problem file was rejected. Each variant renders as one line:
/// `FILE: FIELD: expected ..., found ...`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// The file could not be opened or read, is larger than [`super::MAX_PROBLEM_FILE_BYTES`], is
    /// not UTF-8, or (gain files) a CSV record could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file name, as given.
        file: String,
        /// The I/O, size, UTF-8 or CSV error message.
        message: String,
    },
    /// The text is not valid TOML.
    #[error("{file}{}: malformed TOML: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Toml {
        /// The file name, as given.
        file: String,
        /// The TOML parser's message, its lines joined with `"; "`.
        message: String,
        /// The 1-based line where the error starts, when the parser reports a position.
        line: Option<usize>,
    },
    /// A required key is absent.
    #[error("{file}: missing required field `{field}` ({expected})")]
    Missing {
        /// The file name, as given.
        file: String,
        /// The full path of the missing key, e.g. `plant.B2` or `uncertainty[1].name`.
        field: String,
        /// What the key should hold, e.g. `"a matrix, as an array of rows"`.
        expected: String,
    },
    /// A value has the wrong type, shape or range (also used for gain-file entries and shapes).
    #[error("{file}: {field}: expected {expected}, found {found}")]
    Invalid {
        /// The file name, as given.
        file: String,
        /// The offending field, e.g. `plant.A[2][3]`, `uncertainty "m".range` or `row 2 column 1`.
        field: String,
        /// What was expected there.
        expected: String,
        /// What was found there (a type name, a value or a shape).
        found: String,
    },
    /// A `[twip]` or `[specs]` section failed its own deserialisation or validation.
    #[error("{file}: [{section}]: {message}")]
    Section {
        /// The file name, as given.
        file: String,
        /// The section name without brackets: `"twip"` or `"specs"`.
        section: String,
        /// The section's own message (it names the field).
        message: String,
    },
    /// A table has a key that is not allowed there.
    #[error("{file}: unknown key `{key}`{}", hint.as_ref().map(|h| format!(" (did you mean `{h}`?)")).unwrap_or_else(|| format!(" (allowed: {})", allowed.join(", "))))]
    UnknownKey {
        /// The file name, as given.
        file: String,
        /// The unknown key with its table prefix, e.g. `plant.B3`.
        key: String,
        /// The allowed key closest by edit distance (with the same prefix), if it looks like a
        /// typo; otherwise `allowed` is listed in the message.
        hint: Option<String>,
        /// The keys allowed in that table, without the prefix.
        allowed: Vec<String>,
    },
}

/// The allowed key closest to `key` by edit distance, if it is close enough to be a typo.
pub(crate) fn closest_key<'a>(key: &str, allowed: &[&'a str]) -> Option<&'a str> {
    let lower = key.to_ascii_lowercase();
    allowed
        .iter()
        .map(|&k| (edit_distance(&lower, &k.to_ascii_lowercase()), k))
        .filter(|&(d, k)| d <= 2.max(k.len() / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

/// Edit distance with adjacent transpositions (optimal string alignment), by chars.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = best;
        }
    }
    d[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typos_get_hints() {
        assert_eq!(closest_key("plnt", &["plant", "name"]), Some("plant"));
        assert_eq!(
            closest_key("uncertainties", &["uncertainty", "plant"]),
            Some("uncertainty")
        );
        assert_eq!(closest_key("zzzzzz", &["plant", "name"]), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("rnage", "range"), 1);
    }
}
