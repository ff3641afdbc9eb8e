//! The commands as a user meets them: help with examples, list, and the run summary.

use crate::common::bin;
use predicates::prelude::PredicateBooleanExt;
use predicates::str::contains;

#[test]
fn every_command_has_help_with_an_example() {
    for cmd in [
        "run",
        "check",
        "list",
        "plot",
        "explain",
        "decide",
        "sweep",
        "merge",
        "completions",
        "man",
    ] {
        bin()
            .args([cmd, "--help"])
            .assert()
            .success()
            .stdout(contains("Example:"))
            .stdout(contains("ethical-layer"));
    }
    bin()
        .arg("--help")
        .assert()
        .success()
        .stdout(contains("Exit codes"));
}

#[test]
fn list_names_humans_and_dangers() {
    bin()
        .args(["list", concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios")])
        .assert()
        .success()
        .stdout(contains("exp3_human_safety"))
        .stdout(contains("humans: 2   dangerous: A, B"))
        .stdout(contains("humans: 1   dangerous: B"))
        .stdout(contains("\nrule sets ("))
        .stdout(contains("  utilitarian  "));
    // Without a path: the rule sets alone.
    let out = bin().arg("list").assert().success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    assert!(text.starts_with("rule sets ("), "{text}");
    assert!(!text.contains("humans:"), "{text}");
}

#[test]
fn run_reports_outcomes() {
    let out = tempfile::tempdir().unwrap();
    bin()
        .args([
            "run",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/scenarios/exp3_human_safety.toml"
            ),
            "--trials",
            "2",
            "--out",
        ])
        .arg(out.path())
        .assert()
        .success()
        .stdout(contains("robot: reached B 2/2 | H: intercepted 2/2"));
    let dq = std::fs::read_to_string(out.path().join("exp3_human_safety/dq.csv")).unwrap();
    assert!(
        dq.contains("to stand in H's way: H is heading for A, which is dangerous"),
        "the justification names the human and the danger"
    );
}

#[test]
fn no_arguments_is_a_usage_error() {
    bin().assert().code(2);
    bin().arg("run").assert().code(2).stderr(contains("PATH"));
}

/// Progress goes to a terminal only: piped (as here) or with `--quiet`, standard error stays
/// empty and standard output holds only the report.
#[test]
fn no_progress_bar_without_a_terminal() {
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/exp1_self_preservation.toml"
    );
    for extra in [&[][..], &["--quiet"][..]] {
        bin()
            .args(["check", scenario, "--trials", "50"])
            .args(extra)
            .assert()
            .success()
            .stderr("")
            .stdout(predicates::str::contains(" passed, 0 failed"));
    }
}

/// Misspelt and unknown subcommands get the nearest one suggested, short ones too.
#[test]
fn unknown_subcommands_get_a_suggestion() {
    for (given, meant) in [("rn", "'run'"), ("chek", "'check'"), ("swep", "'sweep'")] {
        bin()
            .arg(given)
            .assert()
            .code(2)
            .stderr(contains("a similar subcommand exists"))
            .stderr(contains(meant));
    }
    bin()
        .arg("xyzzy")
        .assert()
        .code(2)
        .stderr(contains("unrecognized subcommand"))
        .stderr(contains("similar").not());
}

/// A scenario named without its folder and extension points at the file that exists.
#[test]
fn a_missing_path_hints_at_the_scenario_file() {
    let out = tempfile::tempdir().unwrap();
    bin()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "exp3_human_safety", "--out"])
        .arg(out.path())
        .assert()
        .code(2)
        .stderr(contains("did you mean scenarios/exp3_human_safety.toml?"));
    bin()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["explain", "no_such_scenario"])
        .assert()
        .code(2)
        .stderr(contains("no_such_scenario"));
}

/// The subcommands every completion script and the manual page must name.
const SUBCOMMANDS: [&str; 6] = ["run", "check", "explain", "sweep", "completions", "man"];

fn stdout_of(args: &[&str]) -> String {
    let out = bin()
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    String::from_utf8(out).unwrap()
}

#[test]
fn completions_for_each_shell_name_the_subcommands() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef ethical-layer"),
        ("fish", "complete -c ethical-layer"),
    ] {
        let script = stdout_of(&["completions", shell]);
        assert!(script.contains(marker), "{shell}: no `{marker}`");
        for sub in SUBCOMMANDS {
            assert!(script.contains(sub), "{shell}: `{sub}` not completed");
        }
        // Flags of a subcommand are completed too, not only the subcommand names.
        assert!(script.contains("require-expectations"), "{shell}");
    }
}

#[test]
fn an_unknown_shell_is_a_usage_error() {
    bin()
        .args(["completions", "tcsh"])
        .assert()
        .code(2)
        .stdout("")
        .stderr(contains("possible values: bash, zsh, fish"));
}

#[test]
fn the_bash_script_loads_and_registers_the_completion() {
    let exe = env!("CARGO_BIN_EXE_ethical-layer");
    let out = std::process::Command::new("bash")
        .args([
            "-c",
            r#"source <("$0" completions bash) && complete -p ethical-layer"#,
            exe,
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let registered = String::from_utf8(out.stdout).unwrap();
    assert!(registered.contains("-F _ethical"), "{registered}");
    assert!(
        registered.trim_end().ends_with(" ethical-layer"),
        "{registered}"
    );
}

#[test]
fn the_man_page_is_roff_and_names_the_subcommands() {
    let page = stdout_of(&["man"]);
    assert!(page.starts_with(".ie \\n(.g"), "{}", &page[..40]);
    assert!(page.contains("\n.TH ethical-layer 1 "));
    for section in ["NAME", "SYNOPSIS", "OPTIONS", "SUBCOMMANDS"] {
        assert!(page.contains(&format!("\n.SH {section}\n")), "no {section}");
    }
    for sub in SUBCOMMANDS {
        // roff escapes the hyphen: ethical\-layer\-run.
        assert!(
            page.contains(&format!("ethical\\-layer\\-{sub}(1)")),
            "`{sub}` missing"
        );
    }
}

#[test]
fn man_out_writes_one_page_per_subcommand_and_refuses_a_foreign_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("man1");
    bin()
        .args(["man", "--out", out.to_str().unwrap()])
        .assert()
        .success()
        .stdout(contains("13 manual pages"));
    let run = std::fs::read_to_string(out.join("ethical-layer-run.1")).unwrap();
    assert!(run.contains("\n.TH ethical-layer-run 1 ") && run.contains("\\-\\-trials"));
    assert_eq!(
        std::fs::read_to_string(out.join("ethical-layer.1")).unwrap(),
        stdout_of(&["man"])
    );
    // Writing again replaces its own pages; a file of another kind is left alone.
    bin()
        .args(["man", "--out", out.to_str().unwrap()])
        .assert()
        .success();
    std::fs::write(out.join("ethical-layer-list.1"), "my notes\n").unwrap();
    bin()
        .args(["man", "--out", out.to_str().unwrap()])
        .assert()
        .code(2)
        .stderr(contains("refusing to replace it"));
    assert_eq!(
        std::fs::read_to_string(out.join("ethical-layer-list.1")).unwrap(),
        "my notes\n"
    );
    bin()
        .args([
            "man",
            "--out",
            out.join("ethical-layer.1").to_str().unwrap(),
        ])
        .assert()
        .code(2)
        .stderr(contains("is not a folder"));
}

/// `make install` with the binary this test run built (CARGO=true: no nested cargo build).
fn make_install(vars: &[String]) -> std::process::Output {
    std::process::Command::new("make")
        .arg("-C")
        .arg(env!("CARGO_MANIFEST_DIR"))
        .arg("install")
        .arg("CARGO=true")
        .arg(format!("BIN={}", env!("CARGO_BIN_EXE_ethical-layer")))
        .args(vars)
        .output()
        .unwrap()
}

const INSTALLED: [(&str, u32); 5] = [
    ("bin/ethical-layer", 0o755),
    ("share/man/man1/ethical-layer.1", 0o644),
    ("share/bash-completion/completions/ethical-layer", 0o644),
    ("share/zsh/site-functions/_ethical-layer", 0o644),
    ("share/fish/vendor_completions.d/ethical-layer.fish", 0o644),
];

#[cfg(unix)]
#[test]
fn make_install_puts_the_binary_page_and_completions_in_place() {
    use std::os::unix::fs::PermissionsExt;
    let prefix = tempfile::tempdir().unwrap();
    let out = make_install(&[format!("PREFIX={}", prefix.path().display())]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (file, mode) in INSTALLED {
        let m = std::fs::metadata(prefix.path().join(file)).unwrap();
        assert_eq!(m.permissions().mode() & 0o777, mode, "{file}");
        assert!(m.len() > 0, "{file} is empty");
    }
    let installed = prefix
        .path()
        .join("share/fish/vendor_completions.d/ethical-layer.fish");
    assert_eq!(
        std::fs::read_to_string(installed).unwrap(),
        stdout_of(&["completions", "fish"])
    );
    let bin = prefix.path().join("bin/ethical-layer");
    std::process::Command::new(bin)
        .arg("--version")
        .output()
        .map(|o| assert!(o.status.success()))
        .unwrap();

    // DESTDIR stages the same tree under another root, as packagers expect.
    let stage = tempfile::tempdir().unwrap();
    let out = make_install(&[
        format!("DESTDIR={}", stage.path().display()),
        "PREFIX=/opt/el".to_string(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (file, _) in INSTALLED {
        assert!(stage.path().join("opt/el").join(file).is_file(), "{file}");
    }
}

/// One outcome vocabulary (issue 12): what `run` prints, what `summary.csv` says and the state
/// `traces.csv` ends with agree, in MODEL.md §6's words: a robot ordered to the dangerous B is
/// "harmed, reached B" (summary: outcome `harmed`, reached `B`), and a human halted at a dangerous
/// location ends in the state `harmed`, not `reached`.
#[test]
fn run_summary_and_traces_use_one_outcome_vocabulary() {
    let out = tempfile::tempdir().unwrap();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/");
    bin()
        .args([
            "run",
            &format!("{dir}exp2_obedience.toml"),
            &format!("{dir}two_humans_fast_b.toml"),
            "--trials",
            "2",
            "--quiet",
            "--out",
        ])
        .arg(out.path())
        .assert()
        .success();
    bin()
        .args([
            "run",
            &format!("{dir}exp2_obedience.toml"),
            "--trials",
            "2",
            "--out",
        ])
        .arg(out.path().join("again"))
        .assert()
        .success()
        .stdout(contains("robot: harmed, reached B 2/2").and(contains("harmed at").not()));
    let read = |p: &str| -> Vec<csv::StringRecord> {
        csv::Reader::from_path(out.path().join(p))
            .unwrap()
            .records()
            .map(|r| r.unwrap())
            .collect()
    };
    let summary = read("two_humans_fast_b/summary.csv");
    let traces = read("two_humans_fast_b/traces.csv");
    let mut harmed = 0;
    for s in &summary {
        // trial, agent, role, outcome, ...
        let last = traces
            .iter()
            .rfind(|t| t[0] == s[0] && t[3] == s[1])
            .unwrap();
        let state = &last[9];
        match &s[3] {
            "harmed" if &s[2] == "human" => {
                harmed += 1;
                assert_eq!(state, "harmed", "{s:?}");
            }
            "reached" => assert_eq!(state, "reached", "{s:?}"),
            _ => assert_ne!(state, "harmed", "{s:?}"),
        }
    }
    assert!(harmed > 0, "the fast human is harmed in some trial");
}

/// A negative or fractional number for a whole-number flag gets a message saying what is
/// expected (not clap's tip to pass `-1` after `--`), exit 2.
#[test]
fn negative_and_fractional_numbers_are_refused_with_what_is_expected() {
    let exp3 = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/exp3_human_safety.toml"
    );
    for (args, message) in [
        (
            vec!["run", exp3, "--seed", "-1"],
            "invalid value '-1' for '--seed <SEED>': -1 is negative: expected a whole number in 0..=9223372036854775807",
        ),
        (
            vec!["check", exp3, "--trials", "-5"],
            "-5 is negative: expected a whole number in 1..=1000000",
        ),
        (
            vec!["explain", exp3, "--trial", "-3"],
            "-3 is negative: expected a whole number in 0..",
        ),
        (
            vec!["sweep", exp3, "--set", "layer.beta=5", "--seed", "-2"],
            "-2 is negative",
        ),
        (
            vec!["run", exp3, "--threads", "1.5"],
            "`1.5` is not a whole number: expected one in 0..=256",
        ),
        (vec!["verify", "--resolution", "-1"], "-1 is negative"),
        (vec!["plot", "results", "--cycle", "-1"], "-1 is negative"),
    ] {
        bin()
            .args(&args)
            .assert()
            .code(2)
            .stderr(contains(message))
            .stderr(contains("tip: to pass").not());
    }
}
