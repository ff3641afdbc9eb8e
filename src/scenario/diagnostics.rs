//! Diagnostics for scenario files: where a value is (line and column from a byte span), how an
//! error is put together (file, position, key, message, the offending line) and what the user
//! may have meant (the nearest valid key by edit distance).
//!
//! Every error names a position: a value's own span when the file has it, else the span of the
//! value that made a default invalid, else the top of the file (a missing table, a default that
//! no written value explains).

use std::ops::Range;
use std::path::Path;

use super::limits::MAX_FILE_BYTES;
use super::raw::S;
use crate::error::ScenarioError;

/// The text being validated and its file name, to turn spans into located errors.
pub(super) struct Cx<'a> {
    /// The whole file.
    pub text: &'a str,
    /// Its name, as given.
    pub file: &'a Path,
}

impl Cx<'_> {
    /// An error at `span` (the top of the file when `None`) about `key`.
    pub fn err(
        &self,
        span: Option<Range<usize>>,
        key: &str,
        message: impl Into<String>,
    ) -> ScenarioError {
        let offset = span.map_or(0, |s| s.start);
        let (line, col) = line_col(self.text, offset);
        let snippet = self.text.lines().nth(line - 1).map(str::to_string);
        ScenarioError {
            file: self.file.to_path_buf(),
            position: Some((line, col)),
            key: (!key.is_empty()).then(|| key.to_string()),
            message: message.into(),
            snippet,
        }
    }

    /// An error from the TOML parser or serde, with a suggestion for a misspelt key.
    pub fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let mut message = plain_types(e.message().trim());
        if let Some(hint) = suggest_unknown_field(&message) {
            message.push_str(&format!("; did you mean `{hint}`?"));
        }
        // An unknown field's key is the field itself (`robot.spead`), not its table.
        let mut key = toml_key(e);
        if let Some(field) = message
            .strip_prefix("unknown field `")
            .and_then(|r| r.split('`').next())
        {
            key = if key.is_empty() {
                field.to_string()
            } else {
                format!("{key}.{field}")
            };
        }
        self.err(e.span(), &key, message)
    }

    /// An error at a written value.
    pub fn at<T>(&self, v: &S<T>, key: &str, message: impl Into<String>) -> ScenarioError {
        self.err(Some(v.span()), key, message)
    }
}

/// An error from the TOML parser or serde in any TOML file the program reads (a scenario, a
/// sweep file), located and with its key, as in a scenario file.
pub(crate) fn toml_error(text: &str, file: &Path, e: &toml::de::Error) -> ScenarioError {
    Cx { text, file }.toml_error(e)
}

/// The key path a TOML or serde error is about (`arena.size`), empty when it has none (a syntax
/// error). The parser keeps the path private but writes it as "in `a.b`" when the error is shown
/// without its input. Tables in an array are not numbered there: `human.speed` for any human; the
/// position says which.
fn toml_key(e: &toml::de::Error) -> String {
    let mut plain = e.clone();
    plain.set_input(None);
    let shown = plain.to_string();
    shown
        .lines()
        .find_map(|l| l.strip_prefix("in `").and_then(|r| r.strip_suffix('`')))
        .unwrap_or_default()
        .to_string()
}

/// An error for bytes that are not UTF-8, at the first bad byte.
pub fn not_utf8(file: &Path, bytes: &[u8], e: &std::str::Utf8Error) -> ScenarioError {
    let good = &bytes[..e.valid_up_to()];
    let text = std::str::from_utf8(good).expect("the prefix before the bad byte is UTF-8");
    let (line, col) = line_col(text, text.len());
    let line_text = String::from_utf8_lossy(bytes)
        .lines()
        .nth(line - 1)
        .map(str::to_string);
    ScenarioError {
        file: file.to_path_buf(),
        position: Some((line, col)),
        key: None,
        message: format!(
            "the file is not valid UTF-8 text: byte 0x{:02x} at offset {}",
            bytes[e.valid_up_to()],
            e.valid_up_to()
        ),
        snippet: line_text,
    }
}

/// An error for a file longer than [`MAX_FILE_BYTES`], at its first byte past the limit (`text`
/// holds at least that many bytes).
pub fn too_long_file(file: &Path, text: &str) -> ScenarioError {
    let (line, col) = line_col(text, MAX_FILE_BYTES);
    ScenarioError {
        file: file.to_path_buf(),
        position: Some((line, col)),
        key: None,
        message: format!(
            "the file is longer than {MAX_FILE_BYTES} bytes (1 MiB), the most a scenario file may be"
        ),
        snippet: text.lines().nth(line - 1).map(str::to_string),
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, text[line_start..offset].chars().count() + 1)
}

/// A serde message in the file's words: `expected i64` is "expected a whole number", `expected
/// f64` "expected a number", and an integer TOML cannot hold says so.
pub(crate) fn plain_types(message: &str) -> String {
    let mut m = message.to_string();
    for t in ["i64", "u64", "i32", "u32", "usize"] {
        m = m.replace(&format!("expected {t}"), "expected a whole number");
    }
    m = m.replace("expected f64", "expected a number");
    // serde writes a huge float with all its digits (1e300 as 301 of them): shown short.
    if let Some(start) = m
        .find("floating point `")
        .map(|i| i + "floating point `".len())
        && let Some(len) = m[start..].find('`')
        && len > 20
        && let Ok(x) = m[start..start + len].parse::<f64>()
    {
        m.replace_range(start..start + len, &format!("{x:e}"));
    }
    if let Some(i) = m.find(" as i128, expected any valid TOML value") {
        let n = m[..i].trim_start_matches("invalid type: ");
        m = format!("{n} is beyond TOML's whole numbers (at most 9223372036854775807)");
    }
    m
}

/// A number for a message: as written for ordinary magnitudes, in exponent form for huge and
/// tiny ones (`1e308`, not three hundred digits).
pub fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Names as a list for a message: `` `A`, `B` ``.
pub fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" message, the nearest valid name.
pub fn suggest_unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let (unknown, rest) = rest.split_once('`')?;
    let expected: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    expected
        .iter()
        .map(|e| (edit_distance(unknown, e), *e))
        .filter(|(d, e)| *d <= (e.len().max(unknown.len()) / 3).max(1))
        .min()
        .map(|(_, e)| e.to_string())
}

/// Levenshtein distance, for key suggestions.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestion_for_a_misspelt_key() {
        let m = "unknown field `spead`, expected one of `start`, `heading`, `goal`, `speed`";
        assert_eq!(suggest_unknown_field(m).as_deref(), Some("speed"));
        let far = "unknown field `xyzzy`, expected one of `start`, `goal`";
        assert_eq!(suggest_unknown_field(far), None);
    }

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }

    #[test]
    fn a_bad_byte_is_located() {
        let bytes: Vec<u8> = b"name = \"x\"\nde\xffsc = 1\n".to_vec();
        let e = std::str::from_utf8(&bytes).unwrap_err();
        let err = not_utf8(Path::new("f.toml"), &bytes, &e);
        assert_eq!(err.position, Some((2, 3)));
    }
}
