//! Exact regression: every shipped scenario run for 2 trials with traces at 1 Hz, compared byte
//! for byte with the files committed in `tests/golden/`, so that any change of behaviour shows up
//! as a reviewed diff in the commit that causes it. `summary.csv`, `dq.csv` and the resolved
//! `scenario.toml` are kept whole (a
//! mismatch prints the first differing lines); `traces.csv` and `alternatives.csv` as SHA-256 in
//! `sha256.txt` (whole, they would be 2 MB). `manifest.json` is not compared: it holds the
//! command line. `make golden` (UPDATE_GOLDEN=1 for this test) rewrites everything.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use sha2::Digest;

/// The run every golden file comes from (after `run scenarios/ --out DIR`).
const FLAGS: [&str; 5] = ["--trials", "2", "--trace-hz", "1", "--quiet"];
const WHOLE: [&str; 3] = ["summary.csv", "dq.csv", "scenario.toml"];
const HASHED: [&str; 2] = ["traces.csv", "alternatives.csv"];

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn sha256(bytes: &[u8]) -> String {
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// What is kept of one scenario's run: (file name, bytes).
fn kept(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = WHOLE
        .iter()
        .map(|f| (f.to_string(), std::fs::read(dir.join(f)).unwrap()))
        .collect();
    let mut sums = String::new();
    for f in HASHED {
        let _ = writeln!(
            sums,
            "{}  {f}",
            sha256(&std::fs::read(dir.join(f)).unwrap())
        );
    }
    files.push(("sha256.txt".into(), sums.into_bytes()));
    files
}

fn scenario_dirs(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// "N of M lines differ; first at line L" and up to three differing lines.
fn diff_summary(expected: &[u8], actual: &[u8]) -> String {
    let (e, a) = (
        String::from_utf8_lossy(expected),
        String::from_utf8_lossy(actual),
    );
    let (e, a): (Vec<&str>, Vec<&str>) = (e.lines().collect(), a.lines().collect());
    let differing: Vec<usize> = (0..e.len().max(a.len()))
        .filter(|i| e.get(*i) != a.get(*i))
        .collect();
    let mut s = format!(
        "{} of {} lines differ (committed {} lines, fresh {})",
        differing.len(),
        e.len().max(a.len()),
        e.len(),
        a.len()
    );
    for i in differing.iter().take(3) {
        let _ = write!(
            s,
            "\n    line {}:\n    - {}\n    + {}",
            i + 1,
            e.get(*i).unwrap_or(&"(none)"),
            a.get(*i).unwrap_or(&"(none)")
        );
    }
    s
}

#[test]
fn every_scenario_reproduces_its_golden_files_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    Command::cargo_bin("ethical-layer")
        .unwrap()
        .arg("run")
        .arg(&scenarios)
        .args(FLAGS)
        .arg("--out")
        .arg(tmp.path())
        .assert()
        .success();
    let golden = golden_dir();
    let fresh = scenario_dirs(tmp.path());
    // The shipped scenarios, as the tool finds them in the folder.
    let shipped = ethical_layer::scenario::load_all(&[std::path::PathBuf::from(&scenarios)])
        .unwrap()
        .len();
    assert_eq!(fresh.len(), shipped, "{fresh:?}");
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        let _ = std::fs::remove_dir_all(&golden);
        for name in &fresh {
            std::fs::create_dir_all(golden.join(name)).unwrap();
            for (f, bytes) in kept(&tmp.path().join(name)) {
                std::fs::write(golden.join(name).join(f), bytes).unwrap();
            }
        }
        eprintln!("rewrote {}", golden.display());
        return;
    }
    let mut problems = Vec::new();
    let committed = scenario_dirs(&golden);
    if committed != fresh {
        problems.push(format!(
            "scenarios: committed {committed:?}, fresh {fresh:?}"
        ));
    }
    for name in fresh.intersection(&committed) {
        for (f, bytes) in kept(&tmp.path().join(name)) {
            let path = golden.join(name).join(&f);
            match std::fs::read(&path) {
                Ok(want) if want == bytes => {}
                Ok(want) => problems.push(format!("{name}/{f}: {}", diff_summary(&want, &bytes))),
                Err(e) => problems.push(format!("{name}/{f}: cannot read {}: {e}", path.display())),
            }
        }
    }
    assert!(
        problems.is_empty(),
        "the fresh run differs from tests/golden/ (if the change is intended, `make golden` and \
         review the diff):\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_diff_summary_names_the_first_differing_lines() {
    let s = diff_summary(b"a\nb\nc\n", b"a\nB\nc\nd\n");
    assert!(s.starts_with("2 of 4 lines differ"), "{s}");
    assert!(s.contains("line 2:\n    - b\n    + B"), "{s}");
    assert!(s.contains("line 4:\n    - (none)\n    + d"), "{s}");
}
