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
    pub(super) fn err(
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

    /// An error from the TOML parser or serde in a scenario file: located by its span, its key
    /// path found from that span in the parsed document, an unknown key told with the keys its
    /// table takes and the nearest of them.
    pub(super) fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        self.toml_error_in(e, Some(scenario_fields))
    }

    /// As [`Cx::toml_error`], for a file whose tables' keys `fields` gives (by table path, `[]`
    /// for the top), or of unknown schema (`None`: an unknown key keeps serde's message).
    fn toml_error_in(&self, e: &toml::de::Error, fields: Option<Fields>) -> ScenarioError {
        let Some(span) = e.span() else {
            return self.err(None, "", plain_types(e.message().trim()));
        };
        // An empty span (serde's "missing field" at the top level) points at no key.
        let hit = (!span.is_empty()).then(|| key_at(self.text, span.start));
        let Some(hit) = hit.flatten() else {
            // A syntax error (the document does not parse), or nothing at the span.
            return self.err(Some(span), "", plain_types(e.message().trim()));
        };
        let key = hit.path.join(".");
        if hit.on_key
            && let Some(known) = fields.and_then(|f| f(&hit.tables))
        {
            let field = hit.tables.last().map_or("", String::as_str);
            if !known.contains(&field) {
                return self.err(Some(span), &key, unknown_key(field, known));
            }
        }
        let message = match e.message().trim() {
            // toml's words for an integer beyond i64 in a field of any type, without the value:
            // the span holds it.
            "u64 value was too large" => {
                beyond_toml(&format!("integer `{}`", self.text[span.clone()].trim()))
            }
            m => plain_types(m),
        };
        self.err(Some(span), &key, message)
    }

    /// An error at a written value.
    pub(super) fn at<T>(&self, v: &S<T>, key: &str, message: impl Into<String>) -> ScenarioError {
        self.err(Some(v.span()), key, message)
    }
}

/// An error from the TOML parser or serde in any TOML file the program reads besides a scenario
/// (a sweep file, a scenario re-read as a plain table), located and with its key.
pub(crate) fn toml_error(text: &str, file: &Path, e: &toml::de::Error) -> ScenarioError {
    Cx { text, file }.toml_error_in(e, None)
}

/// The keys a table takes, by its path of keys (`["human"]` for any `[[human]]`, `[]` for the
/// top level); `None` where the path is not a table of the schema.
type Fields = fn(&[String]) -> Option<&'static [&'static str]>;

/// The keys of a scenario file's tables, as serde derives them for the raw structs (so a key
/// added there is known here without a list to keep in step).
fn scenario_fields(path: &[String]) -> Option<&'static [&'static str]> {
    use super::raw::*;
    let table: Vec<&str> = path.iter().map(String::as_str).collect();
    Some(match table[..table.len().saturating_sub(1)] {
        [] => fields_of::<RawScenario>(),
        ["run"] => fields_of::<RawRun>(),
        ["arena"] => fields_of::<RawArena>(),
        ["location"] => fields_of::<RawLocation>(),
        ["robot"] => fields_of::<RawRobot>(),
        ["human"] => fields_of::<RawHuman>(),
        ["noise"] => fields_of::<RawNoise>(),
        ["world"] => fields_of::<RawWorld>(),
        ["layer"] => layer_fields(),
        ["expect"] => fields_of::<RawExpect>(),
        _ => return None,
    })
}

/// `[layer]`'s keys without the old spelling of asimov's parameters ([`super::raw::OLD_PARAMS`]),
/// which a file should no longer be told to write there.
fn layer_fields() -> &'static [&'static str] {
    static FIELDS: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    FIELDS.get_or_init(|| {
        let old = super::raw::OLD_PARAMS.1;
        fields_of::<super::raw::RawLayer>()
            .iter()
            .copied()
            .filter(|f| !old.contains(f))
            .collect()
    })
}

/// "unknown field `spead`; expected one of `start`, `speed`; did you mean `speed`?"
fn unknown_key(field: &str, known: &[&str]) -> String {
    let mut m = format!(
        "unknown field `{}`; expected one of {}",
        field,
        quoted(known)
    );
    if let Some(hint) = nearest(field, known) {
        m.push_str(&format!("; did you mean `{hint}`?"));
    }
    m
}

/// The field names serde's derive gives struct `T` (those `deny_unknown_fields` accepts, after
/// renames), asked of the derive itself: a deserializer that records what `deserialize_struct`
/// is told and stops there.
fn fields_of<'de, T: serde::Deserialize<'de>>() -> &'static [&'static str] {
    use serde::de::{Error as _, Visitor, value::Error};
    struct Ask<'a>(&'a mut &'static [&'static str]);
    impl<'de> serde::Deserializer<'de> for Ask<'_> {
        type Error = Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Error> {
            Err(Error::custom("not a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Error> {
            *self.0 = fields;
            Err(Error::custom("fields recorded"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Ask(&mut fields));
    fields
}

/// What is at a byte offset of a TOML document: the key path as this program writes key paths
/// (an element of an array of tables by its `name`, `human.Ann.speed`; the `name` itself, and an
/// element without one, by the array's key alone, `human.name`, `expect.rate`), the path of table
/// keys alone (for the schema), and whether the offset is on a key rather than a value.
#[derive(Debug, PartialEq)]
struct Hit {
    path: Vec<String>,
    tables: Vec<String>,
    on_key: bool,
}

/// The [`Hit`] at byte `at`, if the document parses and something is there.
fn key_at(text: &str, at: usize) -> Option<Hit> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut hit = Hit {
        path: Vec::new(),
        tables: Vec::new(),
        on_key: false,
    };
    find(doc.get_ref(), at, &mut hit).then_some(hit)
}

fn find(table: &toml::de::DeTable<'_>, at: usize, hit: &mut Hit) -> bool {
    use toml::de::DeValue;
    for (k, v) in table {
        let key = k.get_ref().to_string();
        if k.span().contains(&at) {
            hit.path.push(key.clone());
            hit.tables.push(key);
            hit.on_key = true;
            return true;
        }
        // A table's own span is its header (`[robot]`, `[[human]]`): a hit on the table itself
        // (a missing key); its keys are searched below.
        let here = v.span().contains(&at);
        match v.get_ref() {
            DeValue::Table(inner) => {
                // Its keys first: an inline table's span covers them.
                if within(inner, at, hit, &key, None) {
                    return true;
                }
                if here {
                    hit.path.push(key.clone());
                    hit.tables.push(key);
                    return true;
                }
            }
            DeValue::Array(items) => {
                for item in items {
                    let DeValue::Table(inner) = item.get_ref() else {
                        continue;
                    };
                    let name = inner
                        .get("name")
                        .and_then(|n| n.get_ref().as_str())
                        .map(|n| n.trim().to_string());
                    if within(inner, at, hit, &key, name.as_deref()) {
                        return true;
                    }
                    if item.span().contains(&at) {
                        hit.path.push(key.clone());
                        hit.tables.push(key);
                        return true;
                    }
                }
                if here {
                    hit.path.push(key.clone());
                    hit.tables.push(key);
                    return true;
                }
            }
            _ if here => {
                hit.path.push(key.clone());
                hit.tables.push(key);
                return true;
            }
            _ => {}
        }
    }
    false
}

/// Searches `inner`, the table under `key` (an element named `name` of an array of tables),
/// and on a hit puts `key` (and the element's name) in front of what it found.
fn within(
    inner: &toml::de::DeTable<'_>,
    at: usize,
    hit: &mut Hit,
    key: &str,
    name: Option<&str>,
) -> bool {
    let mut sub = Hit {
        path: Vec::new(),
        tables: Vec::new(),
        on_key: false,
    };
    if !find(inner, at, &mut sub) {
        return false;
    }
    hit.path.push(key.to_string());
    let names_itself = sub.path.first().is_some_and(|p| p == "name");
    if let Some(n) = name.filter(|n| !n.is_empty() && !names_itself) {
        hit.path.push(n.to_string());
    }
    hit.path.extend(sub.path);
    hit.tables.push(key.to_string());
    hit.tables.extend(sub.tables);
    hit.on_key = sub.on_key;
    true
}

/// An error for bytes that are not UTF-8, at the first bad byte.
pub(super) fn not_utf8(file: &Path, bytes: &[u8], e: &std::str::Utf8Error) -> ScenarioError {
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
pub(super) fn too_long_file(file: &Path, text: &str) -> ScenarioError {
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
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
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
    // An integer beyond what the field holds: toml reports it as an i128.
    if let Some(i) = m.find(" as i128, expected ") {
        let n = m[..i].trim_start_matches("invalid type: ");
        let expected = &m[i + " as i128, expected ".len()..];
        m = if expected == "any valid TOML value" {
            beyond_toml(n)
        } else {
            format!("{n} is too large: expected {expected}")
        };
    }
    m
}

/// The message for an integer TOML cannot hold (`what` names it).
fn beyond_toml(what: &str) -> String {
    format!(
        "{what} is beyond TOML's whole numbers (at most {})",
        i64::MAX
    )
}

/// A number for a message: as written for ordinary magnitudes, in exponent form for huge and
/// tiny ones (`1e308`, not three hundred digits).
pub(super) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Names as a list for a message: `` `A`, `B` ``.
pub(super) fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The name in `known` nearest to `unknown` by edit distance, if near enough to be a misspelling
/// (at most a third of the longer name's characters differ, or one).
pub(super) fn nearest<'a>(unknown: &str, known: &[&'a str]) -> Option<&'a str> {
    known
        .iter()
        .map(|k| (edit_distance(unknown, k), *k))
        .filter(|(d, k)| *d <= (k.chars().count().max(unknown.chars().count()) / 3).max(1))
        .min()
        .map(|(_, k)| k)
}

/// Levenshtein distance, for key suggestions.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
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
        let known = ["start", "heading", "goal", "speed"];
        assert_eq!(nearest("spead", &known), Some("speed"));
        assert_eq!(nearest("xyzzy", &["start", "goal"]), None);
    }

    #[test]
    fn the_fields_are_the_derives_own() {
        assert_eq!(
            fields_of::<super::super::raw::RawHuman>(),
            ["name", "start", "heading", "goal", "speed", "command"]
        );
        // Renamed fields by their names in the file.
        let top = fields_of::<super::super::raw::RawScenario>();
        assert!(top.contains(&"human") && top.contains(&"expect") && !top.contains(&"humans"));
    }

    /// Key paths from spans: a table's key, an element of an array of tables by its name (its
    /// `name` and an element without one by the array alone), an inline table, a header.
    #[test]
    fn the_key_path_at_a_byte() {
        let text = "name = \"x\"\n[robot]\nspeed = 1.0\n[[human]]\nname = \"Ann\"\nsped = 1\n[[expect]]\nrate = [0.0, 1.0]\n[layer]\nw = { a = 1 }\n";
        let at = |needle: &str| text.find(needle).unwrap();
        let path = |needle: &str| key_at(text, at(needle)).map(|h| (h.path.join("."), h.on_key));
        assert_eq!(path("speed"), Some(("robot.speed".into(), true)));
        assert_eq!(path("1.0\n["), Some(("robot.speed".into(), false)));
        assert_eq!(path("sped"), Some(("human.Ann.sped".into(), true)));
        assert_eq!(path("\"Ann"), Some(("human.name".into(), false)));
        assert_eq!(path("[0.0"), Some(("expect.rate".into(), false)));
        assert_eq!(path("a = 1"), Some(("layer.w.a".into(), true)));
        assert_eq!(path("[[human]]"), Some(("human".into(), false)));
        assert_eq!(path("[robot]"), Some(("robot".into(), false)));
        assert_eq!(key_at("name = = 1", 7), None);
    }

    /// The wording of every kind of TOML or serde error a scenario can meet, pinned: a
    /// dependency update that changes it fails here, not silently in a user's terminal.
    #[test]
    fn toml_and_serde_errors_are_worded_and_keyed() {
        let cx = |text: &'static str| {
            let e = toml::from_str::<super::super::raw::RawScenario>(text).unwrap_err();
            let e = Cx {
                text,
                file: Path::new("f.toml"),
            }
            .toml_error(&e);
            (e.key.unwrap_or_default(), e.message, e.position)
        };
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[robot]\nspead = 1.0\n"),
            (
                "robot.spead".into(),
                "unknown field `spead`; expected one of `start`, `heading`, `goal`, `speed`; did you mean `speed`?".into(),
                Some((4, 1))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[[human]]\nname = \"Ann\"\nsped = 1.0\n"),
            (
                "human.Ann.sped".into(),
                "unknown field `sped`; expected one of `name`, `start`, `heading`, `goal`, `speed`, `command`; did you mean `speed`?".into(),
                Some((5, 1))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[[human]]\nname = \"Ann\"\nspeed = \"fast\"\n"),
            (
                "human.Ann.speed".into(),
                "invalid type: string \"fast\", expected a number".into(),
                Some((5, 9))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[run]\ntrials = 1.5\n"),
            (
                "run.trials".into(),
                "invalid type: floating point `1.5`, expected a whole number".into(),
                Some((4, 10))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[[human]]\nstart = [1.0, 1.0]\n"),
            ("human".into(), "missing field `name`".into(), Some((3, 1)))
        );
        // serde's huge floats in all their digits are shown short, and an integer beyond i64
        // (which toml reports as an i128 no TOML value can hold) says what the limit is.
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[run]\ntrials = 1e300\n"),
            (
                "run.trials".into(),
                "invalid type: floating point `1e300`, expected a whole number".into(),
                Some((4, 10))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[run]\nseed = 99999999999999999999\n"),
            (
                "run.seed".into(),
                "integer `99999999999999999999` is too large: expected a whole number".into(),
                Some((4, 8))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = \"\"\n[layer.params]\nobey_when_safe = 9223372036854775808\n"),
            (
                "layer.params.obey_when_safe".into(),
                "integer `9223372036854775808` is beyond TOML's whole numbers (at most 9223372036854775807)".into(),
                Some((4, 18))
            )
        );
        assert_eq!(
            cx("name = \"x\"\n"),
            (
                "".into(),
                "missing field `description`".into(),
                Some((1, 1))
            )
        );
        assert_eq!(
            cx("name = \"x\"\ndescription = = 1\n"),
            (
                "".into(),
                "extra `=`, expected nothing".into(),
                Some((2, 15))
            )
        );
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
