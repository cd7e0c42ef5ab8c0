//! Field-level validation errors for problem files.

/// Why a problem file was rejected. Each variant renders as one line:
/// `FILE: FIELD: expected ..., found ...`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    #[error("{file}: cannot read: {message}")]
    Io { file: String, message: String },
    #[error("{file}{}: malformed TOML: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Toml {
        file: String,
        message: String,
        line: Option<usize>,
    },
    #[error("{file}: missing required field `{field}` ({expected})")]
    Missing {
        file: String,
        field: String,
        expected: String,
    },
    #[error("{file}: {field}: expected {expected}, found {found}")]
    Invalid {
        file: String,
        field: String,
        expected: String,
        found: String,
    },
    #[error("{file}: [{section}]: {message}")]
    Section {
        file: String,
        section: String,
        message: String,
    },
    #[error("{file}: unknown key `{key}`{}", hint.as_ref().map(|h| format!(" (did you mean `{h}`?)")).unwrap_or_else(|| format!(" (allowed: {})", allowed.join(", "))))]
    UnknownKey {
        file: String,
        key: String,
        hint: Option<String>,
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
