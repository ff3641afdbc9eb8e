//! Key paths and values: the `KEY=VALUES` syntax of `--set` and of a sweep's axes, and setting a
//! key path in a scenario file's TOML (`layer.beta`, `human.H.speed`, `human.*.speed`,
//! `location.A.position`). [`super::overrides`] applies settings with it; the sweep
//! ([`crate::sweep`]) builds its grids on it.

use toml::{Table, Value};

use crate::error::{Error, Result, ScenarioError};

/// One key path with its values, as given after `--set` (`layer.beta=5,10,20`,
/// `human.H.speed=0.02:0.08:0.01`): an axis of a sweep, or, with one value, a setting.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Key path (`layer.beta`, `human.H.speed`, `human.*.speed`, `location.A.position`).
    pub key: String,
    /// Its values, in order.
    pub values: Vec<Value>,
    /// Where the values were written (one per value, one for all of a range, or none when not
    /// known), so that a value a scenario rejects is shown where the user wrote it.
    pub sites: Vec<Site>,
}

impl Axis {
    /// Where value `i` was written, if known.
    pub fn site(&self, i: usize) -> Option<&Site> {
        match self.sites.len() {
            1 => self.sites.first(),
            _ => self.sites.get(i),
        }
    }

    /// Whether a scenario error about `key` (`human.H.speed`) is about this axis's key
    /// (`human.H.speed`, `human.*.speed`, or a table it names).
    pub fn covers(&self, key: &str) -> bool {
        let mut k = key.split('.');
        self.key
            .split('.')
            .all(|a| k.next().is_some_and(|b| a == "*" || a == b))
    }
}

/// Where a value was written: a place in a sweep file, or in a `--set` argument.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// The sweep file, or `None` for a `--set` argument.
    pub file: Option<std::path::PathBuf>,
    /// 1-based line and column (in characters) of the value.
    pub position: (usize, usize),
    /// The line it is on: the file's line, or the argument as `--set KEY=VALUES`.
    pub line: String,
}

impl Site {
    /// A located error about this value: at `file:line:col` of a sweep file, or, for a `--set`
    /// argument, naming the argument with a caret under the value.
    pub fn error(&self, key: &str, message: String) -> Error {
        let e = ScenarioError {
            file: self.file.clone().unwrap_or_default(),
            position: Some(self.position),
            key: Some(key.to_string()),
            message,
            snippet: Some(self.line.clone()),
        };
        match self.file {
            Some(_) => Error::Scenario(e),
            None => {
                let col = self.position.1;
                Error::setting(
                    key,
                    format!(
                        "{}: key `{key}`: {}\n |\n | {}\n | {:>col$}",
                        self.line, e.message, self.line, "^"
                    ),
                )
            }
        }
    }
}

/// Parses one value as TOML (`0.03`, `5`, `true`, `"B"`, `[2.6, 0.6]`).
/// One value of `--set KEY=VALUES`, as TOML. A bare word that is no TOML value
/// (`layer.rules=asimv`) is read as the string it means, so that it reaches the key's own
/// validation and its "did you mean" rather than a TOML syntax error.
fn value(key: &str, text: &str) -> Result<Value> {
    let text = text.trim();
    match toml::from_str::<Table>(&format!("v = {text}")) {
        Ok(t) => Ok(t["v"].clone()),
        Err(_) if is_bare_word(text) => Ok(Value::String(text.to_string())),
        Err(e) => Err(Error::setting(
            key,
            format!(
                "--set {key}: `{text}` is not a TOML value: {}",
                super::plain_types(e.message())
            ),
        )),
    }
}

/// A word TOML would take for a string if it were quoted: a letter or `_`, then letters, digits,
/// `_` or `-` (so no number, list, range or quoted text is ever re-read).
fn is_bare_word(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// Splits on commas outside brackets and quotes.
fn split_list(s: &str) -> Vec<&str> {
    let (mut depth, mut quoted, mut start, mut out) = (0i32, false, 0, Vec::new());
    for (i, c) in s.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '[' if !quoted => depth += 1,
            ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

fn number(key: &str, text: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            Error::setting(
                key,
                format!(
                    "--set {key}: range bound `{}` is not a finite number",
                    text.trim()
                ),
            )
        })
}

/// [`range`] as TOML values: whole numbers when start, end and step are all written as whole
/// numbers (`layer.plan_length=1:4:1`, a key that takes only whole numbers), floats otherwise.
pub(crate) fn range_values(key: &str, spec: &str) -> Result<Vec<Value>> {
    let values = range(key, spec)?;
    let whole = spec.split(':').all(|p| p.trim().parse::<i64>().is_ok());
    Ok(values
        .into_iter()
        .map(|v| {
            if whole && v.fract() == 0.0 && v.abs() < 9.0e15 {
                Value::Integer(v as i64)
            } else {
                Value::Float(v)
            }
        })
        .collect())
}

/// Expands `start:end:step` (inclusive of `end` within rounding) into its values.
pub(crate) fn range(key: &str, spec: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = spec.split(':').collect();
    let [a, b, step] = parts[..] else {
        return Err(Error::setting(
            key,
            format!("--set {key}: a range is start:end:step, found `{spec}`"),
        ));
    };
    let (a, b, step) = (number(key, a)?, number(key, b)?, number(key, step)?);
    if step <= 0.0 {
        return Err(Error::setting(
            key,
            format!("--set {key}: the step of `{spec}` must be > 0"),
        ));
    }
    if b < a {
        return Err(Error::setting(
            key,
            format!("--set {key}: the range `{spec}` is inverted (end < start)"),
        ));
    }
    let n = ((b - a) / step + 1e-9).floor() as usize + 1;
    if n > 1_000_000 {
        return Err(Error::Limit {
            message: format!("--set {key}: the range `{spec}` has {n} values; at most 1,000,000"),
            asked: n as u64,
            limit: 1_000_000,
        });
    }
    // Rounded to 12 significant digits so that 0.02 + 3 × 0.01 prints as 0.05.
    Ok((0..n)
        .map(|i| {
            format!("{:.12e}", a + i as f64 * step)
                .parse()
                .expect("a formatted float parses")
        })
        .collect())
}

impl Axis {
    /// Parses `KEY=VALUES`.
    pub fn parse(setting: &str) -> Result<Axis> {
        let Some((key, values)) = setting.split_once('=') else {
            return Err(Error::setting(
                setting,
                format!("--set `{setting}`: expected KEY=VALUES, e.g. layer.beta=5,10,20"),
            ));
        };
        let key = key.trim().to_string();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(Error::setting(
                setting,
                format!("--set `{setting}`: `{key}` is not a key path (e.g. human.H.speed)"),
            ));
        }
        let text = values.trim();
        if text.is_empty() {
            return Err(Error::setting(&key, format!("--set {key}: no values")));
        }
        let is_range = !text.starts_with('[') && !text.starts_with('"') && text.contains(':');
        let values: Vec<Value> = if is_range {
            range_values(&key, text)?
        } else {
            split_list(text)
                .into_iter()
                .map(|v| value(&key, v))
                .collect::<Result<_>>()?
        };
        // Each value's column in `--set KEY=VALUES` (a range is one site for all its values).
        let arg = format!("--set {setting}");
        let site = |v: &str| {
            let at = v.as_ptr() as usize - setting.as_ptr() as usize;
            let at = at + v.len() - v.trim_start().len();
            Site {
                file: None,
                position: (1, arg[.."--set ".len() + at].chars().count() + 1),
                line: arg.clone(),
            }
        };
        let sites = if is_range {
            vec![site(text)]
        } else {
            split_list(text).into_iter().map(site).collect()
        };
        Ok(Axis { key, values, sites })
    }
}

/// Makes way for `layer.rules = rules` in a scenario's TOML: when `rules` names another rule set
/// than the file does (no `rules` and the old `"plan"` both name the default), the file's own
/// parameters (`[layer.params]`, and asimov's old spelling directly under `[layer]`) are removed,
/// so that the new rule set starts from its own defaults. Settings of `layer.params.NAME`
/// applied after this are kept, and validated against the new rule set.
pub(crate) fn forget_params_if_rules_change(doc: &mut Table, rules: &Value) {
    let canonical = |v: Option<&str>| match v {
        None | Some("plan") => crate::layer::rules::DEFAULT.to_string(),
        Some(name) => name.to_string(),
    };
    let Some(Value::Table(layer)) = doc.get_mut("layer") else {
        return;
    };
    let before = canonical(layer.get("rules").and_then(Value::as_str));
    if rules.as_str().map(|r| canonical(Some(r))) == Some(before) {
        return;
    }
    layer.remove("params");
    for old in super::raw::OLD_PARAMS.1 {
        layer.remove(*old);
    }
}

/// Sets `key` to `value` in a scenario's TOML. A segment after an array of tables (`human`,
/// `location`, `expect`) selects its elements by `name` (`*`: all of them).
pub(crate) fn set(doc: &mut Table, key: &str, value: &Value) -> std::result::Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    set_in(doc, &parts, value, key)
}

fn set_in(
    table: &mut Table,
    parts: &[&str],
    value: &Value,
    key: &str,
) -> std::result::Result<(), String> {
    let (head, rest) = (parts[0], &parts[1..]);
    if rest.is_empty() {
        table.insert(head.to_string(), value.clone());
        return Ok(());
    }
    let entry = table
        .entry(head.to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    match entry {
        Value::Table(t) => set_in(t, rest, value, key),
        Value::Array(items) => {
            let name = rest[0];
            if rest.len() < 2 {
                return Err(format!(
                    "`{key}`: `{head}` is a list; name an element and a key, e.g. {head}.NAME.KEY"
                ));
            }
            let mut found = false;
            for item in items.iter_mut() {
                let Value::Table(t) = item else { continue };
                if name == "*" || t.get("name").and_then(Value::as_str) == Some(name) {
                    found = true;
                    set_in(t, &rest[1..], value, key)?;
                }
            }
            if found {
                Ok(())
            } else {
                let names: Vec<String> = items
                    .iter()
                    .filter_map(|i| {
                        i.get("name")
                            .and_then(Value::as_str)
                            .map(|n| format!("`{n}`"))
                    })
                    .collect();
                Err(format!(
                    "`{key}`: no {head} named `{name}`; the scenario has {}",
                    names.join(", ")
                ))
            }
        }
        _ => Err(format!("`{key}`: `{head}` is a value, not a table")),
    }
}

/// A value as written in the sweep's CSV (TOML's own representation: `0.03`, `[2.6, 0.6]`).
/// Floats too large or too small to read written out (1e308 is not three hundred digits) are in
/// exponent form, which TOML reads back; every other value as TOML writes it.
pub(crate) fn show(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Float(x) if x.is_finite() && *x != 0.0 && !(1e-6..1e15).contains(&x.abs()) => {
            format!("{x:e}")
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axis_without_values_is_a_setting_error() {
        match Axis::parse("layer.beta") {
            Err(crate::Error::Setting { key, .. }) => assert_eq!(key, "layer.beta"),
            other => panic!("expected Setting, got {other:?}"),
        }
    }

    #[test]
    fn a_range_of_whole_numbers_is_whole_numbers_and_huge_floats_show_short() {
        let a = Axis::parse("layer.plan_length=1:3:1").unwrap();
        assert_eq!(
            a.values,
            vec![Value::Integer(1), Value::Integer(2), Value::Integer(3)]
        );
        let f = Axis::parse("layer.beta=1:2:0.5").unwrap();
        assert_eq!(f.values[0], Value::Float(1.0));
        assert_eq!(show(&Value::Float(1e308)), "1e308");
        assert_eq!(show(&Value::Float(0.03)), "0.03");
        assert_eq!(show(&Value::Float(5.0)), "5.0");
        match Axis::parse("run.seed=99999999999999999999") {
            Err(crate::Error::Setting { message, .. }) => {
                assert!(message.contains("beyond TOML's whole numbers"), "{message}");
                assert!(!message.contains("i128"), "{message}");
            }
            other => panic!("expected Setting, got {other:?}"),
        }
    }

    #[test]
    fn lists_ranges_and_arrays() {
        let a = Axis::parse("layer.beta=5,10,20").unwrap();
        assert_eq!(
            a.values,
            vec![Value::Integer(5), Value::Integer(10), Value::Integer(20)]
        );
        let r = Axis::parse("human.H.speed=0.02:0.05:0.01").unwrap();
        let shown: Vec<String> = r.values.iter().map(show).collect();
        assert_eq!(shown, ["0.02", "0.03", "0.04", "0.05"]);
        let p = Axis::parse("location.A.position=[2.6, 0.6],[2.5, 0.7]").unwrap();
        assert_eq!(p.values.len(), 2);
        assert!(matches!(p.values[0], Value::Array(_)));
    }

    #[test]
    fn bad_ranges() {
        for bad in [
            "k=1:0:0.1",
            "k=0:1:0",
            "k=0:1:-1",
            "k=0:1",
            "k=a:1:0.1",
            "k=",
            "novalue",
            "k.=1",
        ] {
            assert!(Axis::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn an_axis_knows_where_each_value_was_written_and_which_keys_it_covers() {
        let a = Axis::parse("human.*.speed= 0.02, [1, 2],0.5").unwrap();
        let cols: Vec<usize> = (0..3).map(|i| a.site(i).unwrap().position.1).collect();
        assert_eq!(cols, [22, 28, 35]);
        assert_eq!(
            a.site(0).unwrap().line,
            "--set human.*.speed= 0.02, [1, 2],0.5"
        );
        assert!(a.covers("human.H2.speed") && !a.covers("human.H2.goal") && !a.covers("human"));
        let r = Axis::parse("layer.beta=1:3:1").unwrap();
        assert_eq!(r.values.len(), 3);
        assert_eq!(r.site(2).unwrap().position, (1, 18));
    }

    #[test]
    fn setting_keys_in_tables_and_named_lists() {
        let mut doc: Table = toml::from_str(
            "[layer]\nbeta = 10.0\n[[human]]\nname = \"H1\"\n[[human]]\nname = \"H2\"\n",
        )
        .unwrap();
        set(&mut doc, "layer.beta", &Value::Float(5.0)).unwrap();
        set(&mut doc, "noise.tracking", &Value::Float(0.0)).unwrap();
        set(&mut doc, "human.H2.speed", &Value::Float(0.07)).unwrap();
        set(&mut doc, "human.*.goal", &Value::String("A".into())).unwrap();
        assert_eq!(doc["layer"]["beta"].as_float(), Some(5.0));
        assert_eq!(doc["noise"]["tracking"].as_float(), Some(0.0));
        assert_eq!(doc["human"][1]["speed"].as_float(), Some(0.07));
        assert!(doc["human"][0].get("speed").is_none());
        assert_eq!(doc["human"][0]["goal"].as_str(), Some("A"));
        let e = set(&mut doc, "human.H3.speed", &Value::Float(0.1)).unwrap_err();
        assert!(
            e.contains("no human named `H3`") && e.contains("`H1`, `H2`"),
            "{e}"
        );
    }
}
