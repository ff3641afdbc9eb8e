//! The public surface (ARCHITECTURE.md, "The public surface"): its tables name exactly the
//! modules `src/lib.rs` declares `pub`, and every item they list exists at that path, public
//! (declared `pub` there or re-exported with `pub use`), so the list cannot go stale.

use std::collections::BTreeSet;
use std::path::PathBuf;

use super::common::root;
use super::layering::code_only;

/// The rows of the public-surface tables: (module, items as paths within it).
fn documented() -> Vec<(String, Vec<String>)> {
    let doc = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let start = doc.find("## The public surface").expect("the section");
    let section = &doc[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |e| e + 3)];
    let mut rows = Vec::new();
    for l in section.lines() {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        if cells.len() < 5 || !cells[1].starts_with('`') {
            continue;
        }
        let first_code = |s: &str| s.split('`').nth(1).map(str::to_string);
        let items = cells[3].split(", ").filter_map(first_code).collect();
        rows.push((first_code(cells[1]).unwrap(), items));
    }
    rows
}

/// The source file of a module path (`["layer", "rules"]`).
fn file_of(module: &[&str]) -> PathBuf {
    let base = root().join("src").join(module.join("/"));
    let flat = base.with_extension("rs");
    if flat.exists() {
        flat
    } else {
        base.join("mod.rs")
    }
}

/// Whether `code` (a module's source, comments stripped) makes `name` public: a `pub` item of
/// that name, or a `pub use` that names it.
fn exports(code: &str, name: &str) -> bool {
    let is_word = |s: &str| {
        s.split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .any(|w| w == name)
    };
    let declared = code.lines().any(|l| {
        let l = l.trim_start();
        [
            "const",
            "static",
            "fn",
            "struct",
            "enum",
            "trait",
            "type",
            "mod",
            "unsafe fn",
        ]
        .iter()
        .any(|kind| {
            l.strip_prefix("pub ")
                .and_then(|r| r.strip_prefix(kind))
                .and_then(|r| r.strip_prefix(' '))
                .is_some_and(|r| {
                    r.starts_with(name) && !r[name.len()..].starts_with(char::is_alphanumeric)
                })
        })
    });
    declared
        || code.match_indices("pub use ").any(|(i, _)| {
            let stmt = &code[i + "pub use ".len()..];
            is_word(&stmt[..stmt.find(';').unwrap_or(stmt.len())])
        })
}

#[test]
fn architecture_md_lists_the_public_modules_and_items_that_exist() {
    let lib = code_only(&std::fs::read_to_string(root().join("src/lib.rs")).unwrap());
    let public: BTreeSet<String> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').trim().to_string())
        .collect();
    let rows = documented();
    let listed: BTreeSet<String> = rows.iter().map(|(m, _)| m.clone()).collect();
    assert_eq!(rows.len(), listed.len(), "a module is listed twice");
    assert_eq!(
        listed, public,
        "ARCHITECTURE.md's public surface lists other modules than lib.rs declares `pub`"
    );
    let mut missing = Vec::new();
    for (module, items) in &rows {
        assert!(!items.is_empty(), "`{module}` lists no item");
        for item in items {
            let path: Vec<&str> = module.split("::").chain(item.split("::")).collect();
            let (name, parents) = path.split_last().unwrap();
            // Every module on the way is public in its parent, and the last one exports it.
            let mut ok = true;
            for k in 1..parents.len() {
                let parent = code_only(&std::fs::read_to_string(file_of(&parents[..k])).unwrap());
                ok &= exports(&parent, parents[k]);
            }
            let code = code_only(&std::fs::read_to_string(file_of(parents)).unwrap());
            if !(ok && exports(&code, name)) {
                missing.push(format!("{module}::{item}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "ARCHITECTURE.md's public surface names items that are not public at that path: {missing:?}"
    );
}

/// The checker itself: it tells a public item from a private one and a near name.
#[test]
fn the_surface_checker_tells_public_from_private() {
    let code = "pub fn run() {}\npub(crate) fn hidden() {}\npub use a::{Score, Valuation};\n\
                pub struct Runner;\nfn private() {}\n";
    assert!(exports(code, "run"));
    assert!(exports(code, "Runner"));
    assert!(exports(code, "Valuation"));
    assert!(!exports(code, "hidden"));
    assert!(!exports(code, "private"));
    assert!(!exports(code, "Run"));
    assert!(!exports(code, "Scor"));
}
