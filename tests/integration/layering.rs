//! The crate's floors (ARCHITECTURE.md, "Floors"), checked the way rust-analyzer's `tidy` tests
//! check their invariants: by reading the source.
//!
//! Every `crate::` and `super::` path in `src/` is resolved to the top-level module it names. A
//! module may import modules on lower floors only: one on a higher floor, or a peer on its own
//! floor, is an error naming the file, the line and both floors. Since every floor only looks
//! down, the import graph of the top-level modules has no cycle. Unit tests obey the same
//! floors, with one exception: they may use [`scenario`](ethical_layer::scenario) to build their
//! fixtures from TOML text.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::common::root;

/// The floors, lowest first: (floor name, its top-level modules). ARCHITECTURE.md mirrors this
/// table (checked below).
const FLOORS: &[(&str, &[&str])] = &[
    ("ground", &["model", "geometry", "error", "progress"]),
    ("simulation", &["world", "layer"]),
    ("input and control", &["scenario", "controller"]),
    ("trial", &["trial", "wire"]),
    ("records and stepping", &["output", "protocol", "episode"]),
    ("one run", &["batch", "explain", "list", "completions"]),
    ("many runs", &["run", "sweep"]),
    ("analysis", &["check", "verify", "plot"]),
    ("reports", &["compare", "replay"]),
    ("command line", &["cli"]),
];

/// Methods of model types that are defined on a higher floor (inherent impls next to the code
/// they need): a call of one is an import of that floor, though no path names it.
const METHODS_ABOVE: &[(&str, &str)] = &[
    ("Scenario::from_toml", "scenario"),
    (".check_trace_hz(", "scenario"),
];

/// The module unit tests may use to build fixtures, whatever their floor.
const FIXTURES: &str = "scenario";

/// Known exceptions, each with the reason and what removes it. An entry that no longer matches
/// anything fails the test, so the list only shrinks.
const ALLOWED: &[(&str, &str, &str)] = &[];

/// One import found in a file.
#[derive(Debug, Clone, PartialEq)]
struct Import {
    line: usize,
    /// The top-level module it reaches.
    target: String,
    /// Whether it is in test code (`#[cfg(test)]`).
    test: bool,
}

fn floor_of(module: &str) -> Option<usize> {
    FLOORS.iter().position(|(_, ms)| ms.contains(&module))
}

fn describe(module: &str) -> String {
    match floor_of(module) {
        Some(f) => format!("`{module}` (floor {f}, {})", FLOORS[f].0),
        None => format!("`{module}` (on no floor)"),
    }
}

/// `src`'s text with comments, strings and character literals blanked out (newlines kept, so
/// line numbers hold).
pub(super) fn code_only(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if let Some(len) = raw_string_len(&c[i..]) {
            for ch in &c[i..i + len] {
                blank(&mut out, *ch);
            }
            i += len;
        } else if c[i] == '"' {
            blank(&mut out, c[i]);
            i += 1;
            while i < c.len() && c[i] != '"' {
                let skip = if c[i] == '\\' { 2 } else { 1 };
                for ch in c.iter().skip(i).take(skip) {
                    blank(&mut out, *ch);
                }
                i += skip;
            }
            if i < c.len() {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '\'' && (next == Some('\\') || c.get(i + 2) == Some(&'\'')) {
            // A character literal ('x', '\n', '\u{7b}'); a lifetime ('a) has no closing quote.
            blank(&mut out, c[i]);
            i += 1;
            while i < c.len() && c[i] != '\'' {
                let skip = if c[i] == '\\' { 2 } else { 1 };
                for ch in c.iter().skip(i).take(skip) {
                    blank(&mut out, *ch);
                }
                i += skip;
            }
            if i < c.len() {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// The length of a raw string literal (`r"…"`, `r#"…"#`, `br##"…"##`) starting at `c[0]`.
fn raw_string_len(c: &[char]) -> Option<usize> {
    let mut i = usize::from(c.first() == Some(&'b'));
    if c.get(i) != Some(&'r') {
        return None;
    }
    i += 1;
    let hashes = c[i..].iter().take_while(|ch| **ch == '#').count();
    i += hashes;
    if c.get(i) != Some(&'"') {
        return None;
    }
    let close: Vec<char> = std::iter::once('"')
        .chain(std::iter::repeat_n('#', hashes))
        .collect();
    let body = i + 1;
    (body..=c.len().saturating_sub(close.len()))
        .find(|&k| c[k..k + close.len()] == close[..])
        .map(|k| k + close.len())
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// The identifier starting at `c[i]` (after spaces), and the index after it.
fn ident_at(c: &[char], mut i: usize) -> (String, usize) {
    while i < c.len() && c[i].is_whitespace() {
        i += 1;
    }
    let start = i;
    while i < c.len() && is_ident(c[i]) {
        i += 1;
    }
    (c[start..i].iter().collect(), i)
}

/// Skips spaces and one `::` at `c[i]`, if there.
fn path_sep(c: &[char], mut i: usize) -> Option<usize> {
    while i < c.len() && c[i].is_whitespace() {
        i += 1;
    }
    (c.get(i) == Some(&':') && c.get(i + 1) == Some(&':')).then_some(i + 2)
}

/// The first segment of each path of a `{…}` group opening at `c[i]`.
fn group_heads(c: &[char], i: usize) -> Vec<String> {
    let (mut depth, mut k, mut heads, mut expect) = (0, i, Vec::new(), true);
    while k < c.len() {
        match c[k] {
            '{' => {
                depth += 1;
                expect = depth == 1;
                k += 1;
            }
            '}' => {
                depth -= 1;
                k += 1;
                if depth == 0 {
                    break;
                }
            }
            ',' => {
                expect = depth == 1;
                k += 1;
            }
            ch if expect && is_ident(ch) => {
                let (id, end) = ident_at(c, k);
                heads.push(id);
                expect = false;
                k = end;
            }
            _ => k += 1,
        }
    }
    heads
}

/// The top-level modules a file's code reaches through `crate::` and `super::` paths, with
/// their lines. `module` is the file's module path (`["scenario", "validate"]` for
/// `src/scenario/validate.rs`); `roots` maps the crate root's re-exports (`Error`) to their
/// modules. Inline `mod name { … }` blocks are followed, so `super` in one resolves right.
fn imports(src: &str, module: &[String], roots: &BTreeMap<String, String>) -> Vec<Import> {
    let c: Vec<char> = code_only(src).chars().collect();
    let mut found = Vec::new();
    let mut line = 1;
    let mut depth = 0usize;
    // Open inline modules: (name, brace depth inside it, whether it is test code).
    let mut inline: Vec<(String, usize, bool)> = Vec::new();
    // A `#[cfg(test)]` seen, waiting for its item; and the depth at which a test item ends.
    let mut cfg_test_pending = false;
    let mut test_item_until: Option<usize> = None;
    let cfg_test: Vec<char> = "#[cfg(test)]".chars().collect();
    let mut i = 0;
    let root_target = |seg: &str| roots.get(seg).cloned().unwrap_or_else(|| seg.to_string());
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
        }
        let at_word = i == 0 || !is_ident(c[i - 1]);
        let in_test = cfg_test_pending || test_item_until.is_some() || inline.iter().any(|m| m.2);
        if c[i..].starts_with(&cfg_test) {
            cfg_test_pending = true;
            i += cfg_test.len();
            continue;
        }
        if ch == '{' {
            depth += 1;
            if cfg_test_pending && test_item_until.is_none() {
                test_item_until = Some(depth - 1);
            }
            cfg_test_pending = false;
        } else if ch == '}' {
            depth = depth.saturating_sub(1);
            if inline.last().is_some_and(|m| m.1 == depth + 1) {
                inline.pop();
            }
            if test_item_until == Some(depth) {
                test_item_until = None;
            }
        } else if ch == ';' {
            if cfg_test_pending {
                cfg_test_pending = false;
            }
        } else if at_word && is_ident(ch) {
            let (word, end) = ident_at(&c, i);
            if word == "mod" {
                let (name, after) = ident_at(&c, end);
                let mut k = after;
                while k < c.len() && c[k].is_whitespace() {
                    k += 1;
                }
                if c.get(k) == Some(&'{') {
                    line += c[end..k].iter().filter(|ch| **ch == '\n').count();
                    inline.push((name, depth + 1, cfg_test_pending || in_test));
                    cfg_test_pending = false;
                    depth += 1;
                    i = k + 1;
                    continue;
                }
            } else if word == "crate" || word == "super" {
                // Resolve the path's start to a module path.
                let mut here: Vec<String> = module
                    .iter()
                    .cloned()
                    .chain(inline.iter().map(|m| m.0.clone()))
                    .collect();
                let mut k = end;
                let mut ok = true;
                if word == "crate" {
                    here.clear();
                } else {
                    here.pop();
                }
                loop {
                    let Some(after) = path_sep(&c, k) else {
                        ok = false;
                        break;
                    };
                    k = after;
                    let (next, e) = ident_at(&c, k);
                    if next == "super" {
                        here.pop();
                        k = e;
                        continue;
                    }
                    break;
                }
                if ok {
                    let mut targets = Vec::new();
                    if !here.is_empty() {
                        targets.push(here[0].clone());
                    } else {
                        while k < c.len() && c[k].is_whitespace() {
                            k += 1;
                        }
                        if c.get(k) == Some(&'{') {
                            // The group's lines are counted as the scan goes on through it.
                            let heads = group_heads(&c, k);
                            targets.extend(heads.iter().map(|h| root_target(h)));
                        } else {
                            let (seg, _) = ident_at(&c, k);
                            if !seg.is_empty() {
                                targets.push(root_target(&seg));
                            }
                        }
                    }
                    for target in targets {
                        found.push(Import {
                            line,
                            target,
                            test: in_test,
                        });
                    }
                }
            }
            i = end;
            continue;
        }
        i += 1;
    }
    found
}

/// The lines of `src`'s code (not comments, strings or test code) that call a method of
/// [`METHODS_ABOVE`]: (line, method, its module).
fn methods_above(src: &str) -> Vec<(usize, &'static str, &'static str)> {
    let code = code_only(src);
    let cut = code.find("#[cfg(test)]").unwrap_or(code.len());
    let mut out = Vec::new();
    for (n, l) in code[..cut].lines().enumerate() {
        for (m, module) in METHODS_ABOVE {
            if l.contains(m) {
                out.push((n + 1, *m, *module));
            }
        }
    }
    out
}

/// The module path of a file under `src/` (`src/scenario/validate/layer.rs` →
/// `["scenario", "validate", "layer"]`, `src/layer/mod.rs` → `["layer"]`).
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The crate root's `pub use MODULE::{…}` re-exports: name → module.
fn root_reexports(lib: &str) -> BTreeMap<String, String> {
    let code = code_only(lib);
    let mut map = BTreeMap::new();
    for stmt in code.split(';') {
        let s = stmt.trim();
        let Some(rest) = s.strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, names)) = rest.split_once("::") else {
            continue;
        };
        for name in names.trim_matches(|c| c == '{' || c == '}').split(',') {
            let name = name.trim();
            let name = name.rsplit(" as ").next().unwrap_or(name).trim();
            if !name.is_empty() {
                map.insert(name.to_string(), module.trim().to_string());
            }
        }
    }
    map
}

/// The top-level modules `lib.rs` declares.
fn declared_modules(lib: &str) -> BTreeSet<String> {
    code_only(lib)
        .lines()
        .filter_map(|l| {
            let l = l.trim();
            let l = l.strip_prefix("pub ").unwrap_or(l);
            let l = l
                .strip_prefix("pub(crate) ")
                .unwrap_or(l)
                .strip_prefix("mod ")?;
            Some(l.trim_end_matches(';').trim().to_string())
        })
        .collect()
}

/// Every violation of the floors in the files under `src` (relative paths, text), as messages.
fn violations(files: &[(String, String)], roots: &BTreeMap<String, String>) -> Vec<String> {
    let mut out = Vec::new();
    for (rel, text) in files {
        let module = module_path(Path::new(rel.strip_prefix("src/").unwrap_or(rel)));
        let Some(own) = module.first() else { continue };
        if own == "main" || own == "lib" {
            continue;
        }
        let Some(own_floor) = floor_of(own) else {
            out.push(format!(
                "{rel}: module `{own}` is on no floor: add it to FLOORS in tests/integration/layering.rs and to ARCHITECTURE.md"
            ));
            continue;
        };
        let mut seen = BTreeSet::new();
        for imp in imports(text, &module, roots) {
            if imp.target == *own || (imp.test && imp.target == FIXTURES) {
                continue;
            }
            let Some(f) = floor_of(&imp.target) else {
                out.push(format!(
                    "{rel}:{}: `crate::{}` names no module on a floor",
                    imp.line, imp.target
                ));
                continue;
            };
            if f >= own_floor && seen.insert((imp.line, imp.target.clone())) {
                let why = if f == own_floor {
                    "modules on one floor do not import each other"
                } else {
                    "a module imports only floors below its own"
                };
                out.push(format!(
                    "{rel}:{}: {} imports {}{}: {why}",
                    imp.line,
                    describe(own),
                    describe(&imp.target),
                    if imp.test { " in test code" } else { "" }
                ));
            }
        }
        for (line, method, module) in methods_above(text) {
            let f = floor_of(module).expect("METHODS_ABOVE names modules on floors");
            if own != module && f >= own_floor {
                out.push(format!(
                    "{rel}:{line}: {} calls `{method}`, defined in {}: a module imports only floors below its own",
                    describe(own),
                    describe(module)
                ));
            }
        }
    }
    out
}

fn sources() -> (Vec<(String, String)>, String) {
    let mut paths = Vec::new();
    rust_files(&root().join("src"), &mut paths);
    let files = paths
        .iter()
        .map(|p| {
            let rel = p
                .strip_prefix(root())
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, std::fs::read_to_string(p).unwrap())
        })
        .collect();
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).unwrap();
    (files, lib)
}

#[test]
fn every_module_imports_only_floors_below_its_own() {
    let (files, lib) = sources();
    let roots = root_reexports(&lib);
    let found = violations(&files, &roots);
    let mut unexplained = Vec::new();
    let mut used = vec![false; ALLOWED.len()];
    for v in &found {
        match ALLOWED.iter().position(|(file, target, _)| {
            v.starts_with(&format!("{file}:")) && v.contains(&format!("imports `{target}`"))
        }) {
            Some(k) => used[k] = true,
            None => unexplained.push(v.clone()),
        }
    }
    for (k, (file, target, why)) in ALLOWED.iter().enumerate() {
        if !used[k] {
            unexplained.push(format!(
                "ALLOWED lists {file} importing `{target}` ({why}), which no longer happens: remove the entry"
            ));
        }
    }
    assert!(
        unexplained.is_empty(),
        "the floors of ARCHITECTURE.md are broken:\n{}",
        unexplained.join("\n")
    );
}

#[test]
fn every_module_of_the_crate_is_on_exactly_one_floor() {
    let (_, lib) = sources();
    let declared = declared_modules(&lib);
    let mut on_floors = BTreeSet::new();
    for (_, ms) in FLOORS {
        for m in *ms {
            assert!(on_floors.insert(m.to_string()), "`{m}` is on two floors");
        }
    }
    let missing: Vec<_> = declared.difference(&on_floors).collect();
    let stale: Vec<_> = on_floors.difference(&declared).collect();
    assert!(
        missing.is_empty() && stale.is_empty(),
        "lib.rs declares {missing:?} on no floor, and FLOORS lists {stale:?} that lib.rs does not declare; \
         update FLOORS in tests/integration/layering.rs and ARCHITECTURE.md"
    );
}

/// ARCHITECTURE.md's table of floors ("| 0 | ground | `model`, … |") says what [`FLOORS`] says.
#[test]
fn architecture_md_mirrors_the_floors() {
    let doc = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut rows = Vec::new();
    for l in doc.lines() {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        if cells.len() >= 4 && cells[1].parse::<usize>().is_ok() {
            let modules: Vec<String> = cells[3]
                .split(',')
                .map(|m| m.trim().trim_matches('`').to_string())
                .filter(|m| !m.is_empty())
                .collect();
            rows.push((
                cells[1].parse::<usize>().unwrap(),
                cells[2].to_string(),
                modules,
            ));
        }
    }
    let want: Vec<(usize, String, Vec<String>)> = FLOORS
        .iter()
        .enumerate()
        .map(|(k, (name, ms))| {
            (
                k,
                name.to_string(),
                ms.iter().map(|m| m.to_string()).collect(),
            )
        })
        .collect();
    assert_eq!(
        rows, want,
        "ARCHITECTURE.md's floors table differs from FLOORS in tests/integration/layering.rs"
    );
}

/// The checker itself, on made-up files: it finds what it must and nothing else.
#[test]
fn the_checker_finds_upward_imports_in_every_form_and_nothing_in_comments_or_strings() {
    let roots: BTreeMap<String, String> = [("Error".to_string(), "error".to_string())].into();
    let check = |rel: &str, text: &str| violations(&[(rel.to_string(), text.to_string())], &roots);
    // Upward, in a plain path, a group, an inline path, through `super` from the crate root,
    // and a peer on the same floor.
    let bad = [
        ("src/world/x.rs", "use crate::trial::Recorder;\n"),
        ("src/world/x.rs", "use crate::{model::Law, sweep::grid};\n"),
        (
            "src/layer/x.rs",
            "fn f() { let _ = crate::scenario::load; }\n",
        ),
        (
            "src/layer/rules/x.rs",
            "use super::super::super::check::Verdict;\n",
        ),
        ("src/world/mod.rs", "use crate::layer::Decision;\n"),
        (
            "src/model/mod.rs",
            "fn f() { let s = Scenario::from_toml(t, p); }\n",
        ),
        (
            "src/error.rs",
            "#[cfg(test)]\nmod tests {\n    use crate::sweep::Axis;\n}\n",
        ),
    ];
    for (rel, text) in bad {
        let v = check(rel, text);
        assert_eq!(v.len(), 1, "{rel}: {text:?} gave {v:?}");
    }
    let v = check("src/world/x.rs", "\n\nuse crate::trial::Recorder;\n");
    assert!(
        v[0].starts_with(
            "src/world/x.rs:3: `world` (floor 1, simulation) imports `trial` (floor 3, trial)"
        ),
        "{}",
        v[0]
    );
    let v = check("src/world/mod.rs", "use crate::layer::Decision;\n");
    assert!(
        v[0].contains("modules on one floor do not import each other"),
        "{}",
        v[0]
    );
    // Downward, within the module, in comments and strings, test fixtures, `super` inside an
    // inline module, and a root re-export of a lower floor.
    let good = [
        (
            "src/trial.rs",
            "use crate::{model::Law, world::{Agent, World}};\nuse crate::Error;\n",
        ),
        (
            "src/world/x.rs",
            "use super::agent::Agent;\nuse crate::world::noise;\n",
        ),
        (
            "src/world/x.rs",
            "// use crate::trial::Recorder;\n/* crate::cli */ fn f() {}\n",
        ),
        (
            "src/world/x.rs",
            "const S: &str = \"crate::cli\";\nconst R: &str = r#\"crate::cli\"#;\n",
        ),
        (
            "src/world/x.rs",
            "fn f<'a>(c: char) -> bool { c == '{' }\nuse crate::model::Pose;\n",
        ),
        (
            "src/world/x.rs",
            "#[cfg(test)]\nmod tests {\n    use super::*;\n    use crate::scenario::Scenario;\n    fn f() { crate::scenario::load(p); Scenario::from_toml(t, p); }\n}\n",
        ),
        (
            "src/output/mod.rs",
            "mod tests {\n    use super::float;\n}\n",
        ),
    ];
    for (rel, text) in good {
        let v = check(rel, text);
        assert!(v.is_empty(), "{rel}: {text:?} gave {v:?}");
    }
    // Test code may build fixtures with `scenario`, nothing else from above.
    let v = check(
        "src/world/x.rs",
        "#[cfg(test)]\nmod tests {\n    use crate::scenario::load;\n    use crate::batch::run;\n}\n",
    );
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(
        v[0].contains("`batch`")
            && v[0].ends_with("in test code: a module imports only floors below its own"),
        "{}",
        v[0]
    );
}
