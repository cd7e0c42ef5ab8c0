//! Names are identifiers. A problem's `name` and each `[[uncertainty]]` parameter's `name` end up
//! in CSV headers and cells (`batch.csv`, `runs.csv`: `delta_<name>`), in output paths and in the
//! one-line messages and reports; a control character there (a newline from a TOML `"a\nb"`, a
//! tab, a NUL, an escape sequence) or a line separator would break a line or a cell for every
//! reader after it. So such a name is refused when the file is loaded, naming the file and the
//! field, rather than escaped in each writer.

use super::generic::Ctx;
use super::ProblemError;

/// What a name may be, for messages.
const EXPECTED: &str = "a name without control characters or line breaks";

/// True for a character a name may not hold: a control character (Unicode `Cc`: C0, DEL, C1) or
/// the line and paragraph separators U+2028, U+2029.
fn forbidden(c: char) -> bool {
    c.is_control() || c == '\u{2028}' || c == '\u{2029}'
}

/// Refuses `name` (the value of `field`) when it holds a [`forbidden`] character; the message
/// quotes it with Rust's escapes (`"a\nb"`), so it stays on one line.
pub(super) fn check_name(ctx: &Ctx, field: &str, name: &str) -> Result<(), ProblemError> {
    if name.chars().any(forbidden) {
        Err(ctx.invalid(field, EXPECTED, format!("{name:?}")))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_and_line_separators_are_refused() {
        let ctx = Ctx { file: "f.toml" };
        for ok in ["a21", "δa1", "mass, kg", "x y", "\"q\""] {
            assert!(check_name(&ctx, "name", ok).is_ok(), "{ok}");
        }
        for bad in [
            "a\nb",
            "a\rb",
            "a\tb",
            "\0",
            "\u{1b}[31m",
            "\u{7f}",
            "\u{85}",
            "a\u{2028}b",
        ] {
            let m = check_name(&ctx, "name", bad).unwrap_err().to_string();
            assert!(!m.contains(['\n', '\r']), "{m}");
            assert!(
                m.starts_with("f.toml: name: expected a name without control"),
                "{m}"
            );
        }
    }
}
