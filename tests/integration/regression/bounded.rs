//! Issue 21, "Bounded input, the last two holes" (mutating the shipped files 20,000 ways), and
//! the rest of their class: strings and files with no size limit. Every limit is in
//! docs/scenarios.md, "Limits".

use std::time::Duration;

use ethical_layer::scenario::limits::{MAX_DESCRIPTION_CHARS, MAX_FILE_BYTES, MAX_NAME_CHARS};
use predicates::prelude::*;
use predicates::str::contains;

use crate::common::{bin, scenario};

/// Writes `bytes` as `name` in a fresh folder; `check`s it with two trials; returns standard
/// error after asserting exit code 2 within ten seconds and no panic.
fn refused(name: &str, bytes: &[u8]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join(name);
    std::fs::write(&f, bytes).unwrap();
    let out = bin()
        .args(["check", f.to_str().unwrap(), "--trials", "2"])
        .timeout(Duration::from_secs(10))
        .assert()
        .code(2)
        .stderr(contains("panicked").not())
        .get_output()
        .clone();
    let e = String::from_utf8(out.stderr).unwrap();
    // The offending line is shown cut to a window around the column, not a megabyte of it.
    assert!(e.len() < 2000, "{} bytes of error", e.len());
    e
}

#[test]
fn a_megabyte_line_with_an_invalid_utf8_byte_is_an_error_not_a_panic() {
    let mut bytes = b"name = \"x\"\ndescription = \"".to_vec();
    bytes.extend(std::iter::repeat_n(b'a', 1_000_000));
    bytes.push(0xff);
    bytes.extend(b"\"\n[robot]\n");
    let e = refused("utf8.toml", &bytes);
    assert!(e.contains("utf8.toml:2:1000016:"), "{e}");
    assert!(e.contains("not valid UTF-8") && e.contains("0xff"), "{e}");
    // The caret sits under the bad byte (shown as U+FFFD) in the window.
    let lines: Vec<&str> = e.lines().collect();
    let (shown, caret) = (lines[lines.len() - 2], lines[lines.len() - 1]);
    let at = caret.find('^').unwrap();
    assert_eq!(shown.chars().nth(at), Some('\u{fffd}'), "{e}");
}

#[test]
fn an_error_far_along_a_megabyte_line_shows_a_window_of_it() {
    let mut text = String::from("name = \"x\"\ndescription = \"\"\n[robot]\nspeed = ");
    text.push_str(&"9".repeat(1_000_000));
    text.push('\n');
    let e = refused("long.toml", text.as_bytes());
    assert!(e.contains("long.toml:4:"), "{e}");
    assert!(e.contains('…'), "{e}");
}

#[test]
fn a_human_named_with_a_million_characters_is_an_error_not_gigabytes() {
    let text = std::fs::read_to_string(scenario("three_humans_plan")).unwrap();
    let long = "N".repeat(1_000_000);
    let text = text.replacen("name = \"H1\"", &format!("name = \"{long}\""), 1);
    let e = refused("three_humans_plan.toml", text.as_bytes());
    assert!(e.contains("three_humans_plan.toml:31:8:"), "{e}");
    assert!(e.contains("key `human.name`"), "{e}");
    assert!(
        e.contains(&format!(
            "a name is at most {MAX_NAME_CHARS} characters; this one has 1000000"
        )),
        "{e}"
    );
}

#[test]
fn a_name_at_the_limit_runs_and_one_past_it_is_refused() {
    let text = std::fs::read_to_string(scenario("three_humans_plan")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (chars, ok) in [(MAX_NAME_CHARS, true), (MAX_NAME_CHARS + 1, false)] {
        // Multi-byte characters: the limit counts characters, not bytes.
        let name = "é".repeat(chars);
        let f = dir.path().join(format!("n{chars}.toml"));
        let t = text
            .replacen("name = \"H1\"", &format!("name = \"{name}\""), 1)
            .replace("agent = \"H1\"", &format!("agent = \"{name}\""));
        std::fs::write(&f, t).unwrap();
        let a = bin()
            .args(["check", f.to_str().unwrap(), "--trials", "1"])
            .args(["--allow-undecided", "--out"])
            .arg(dir.path().join(format!("out{chars}")))
            .timeout(Duration::from_secs(60))
            .assert();
        if ok {
            a.code(predicate::in_iter([0, 1, 3]));
        } else {
            a.code(2).stderr(contains("human.name"));
        }
    }
}

#[test]
fn every_kind_of_name_is_bounded_and_free_of_control_characters() {
    let long = "L".repeat(MAX_NAME_CHARS + 1);
    let cases = [
        (
            format!("name = \"{long}\"\ndescription = \"\"\n[robot]\n"),
            "1:8",
            "name",
        ),
        (
            format!(
                "name = \"x\"\ndescription = \"\"\n[[location]]\nname = \"{long}\"\nposition = [1.0, 1.0]\n[robot]\n"
            ),
            "4:8",
            "location.name",
        ),
        (
            "name = \"x\"\ndescription = \"\"\n[robot]\n[[human]]\nname = \"H\\u0007\"\n"
                .to_string(),
            "5:8",
            "human.name",
        ),
    ];
    for (text, at, key) in cases {
        let e = refused("names.toml", text.as_bytes());
        assert!(e.contains(&format!("names.toml:{at}:")), "{e}");
        assert!(e.contains(&format!("key `{key}`")), "{e}");
    }
    let e = refused(
        "names.toml",
        b"name = \"x\"\ndescription = \"\"\n[robot]\n[[human]]\nname = \"H\\u0007\"\n",
    );
    assert!(
        e.contains("control characters") && e.contains("U+0007"),
        "{e}"
    );
}

#[test]
fn a_description_past_its_limit_is_refused_where_it_is_written() {
    let text = format!(
        "name = \"x\"\ndescription = \"{}\"\n[robot]\n",
        "d".repeat(MAX_DESCRIPTION_CHARS + 1)
    );
    let e = refused("d.toml", text.as_bytes());
    assert!(
        e.contains("d.toml:2:15:") && e.contains("key `description`"),
        "{e}"
    );
}

#[test]
fn a_file_past_its_limit_is_refused_without_reading_it_all() {
    let mut text = String::from("name = \"x\"\ndescription = \"\"\n[robot]\n");
    let line = format!("# {}\n", "c".repeat(1000));
    while text.len() <= MAX_FILE_BYTES {
        text.push_str(&line);
    }
    let e = refused("big.toml", text.as_bytes());
    assert!(
        e.contains(&format!("longer than {MAX_FILE_BYTES} bytes")),
        "{e}"
    );
    let lines_before = MAX_FILE_BYTES / line.len();
    assert!(
        e.contains(&format!("big.toml:{}:", 4 + lines_before)),
        "{e}"
    );
    // The library's entry point, given the text, says the same.
    let e = ethical_layer::model::Scenario::from_toml(&text, "big.toml".as_ref())
        .unwrap_err()
        .to_string();
    assert!(e.contains("longer than"), "{e}");
}

/// An endless stream (a FIFO or a device) is read no further than the limit.
#[cfg(unix)]
#[test]
fn an_endless_file_is_refused_at_the_limit() {
    let e = bin()
        .args(["check", "/dev/zero"])
        .timeout(Duration::from_secs(10))
        .assert()
        .code(2)
        .get_output()
        .stderr
        .clone();
    let e = String::from_utf8(e).unwrap();
    assert!(e.contains("longer than") && e.len() < 2000, "{e}");
}
