//! A mutation fuzzer over the shipped scenario files and minimal files that rely on defaults
//! (deleted, duplicated and retyped lines, extreme and non-finite numbers, wrong-length arrays,
//! unicode and empty names, misplaced tables), and a `decide` session of garbage.
//!
//! Each scenario mutant is validated in-process under `catch_unwind` with a time bound, and an
//! accepted one runs a trial whose every number is checked finite; a smaller sample goes
//! through the real binary for exit codes and messages. Everything is seeded, so a failure
//! names a mutant that can be replayed.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use ethical_layer::layer::Decision;
use ethical_layer::model::{Observation, Scenario};
use ethical_layer::protocol::Session;
use ethical_layer::trial::{self, Recorder};
use ethical_layer::world::{Target, World};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A recorder that fails on the first non-finite number the world or the layer produces.
#[derive(Default)]
pub struct FiniteCheck {
    /// The first non-finite number found, described.
    pub bad: Option<String>,
}

impl FiniteCheck {
    fn check(&mut self, what: &str, xs: &[f64]) {
        if self.bad.is_none() && xs.iter().any(|x| !x.is_finite()) {
            self.bad = Some(format!("{what}: {xs:?}"));
        }
    }
}

impl Recorder for FiniteCheck {
    fn tick(&mut self, world: &World) {
        for a in &world.agents {
            let d = a.min_danger_distance.unwrap_or(0.0);
            self.check(
                &format!("{} at tick {}", a.name, world.tick),
                &[a.pos.x, a.pos.y, a.heading(), a.speed, d],
            );
        }
    }
    fn cycle(&mut self, c: u32, _w: &World, obs: &Observation, d: &Decision, _t: Target) {
        self.check(
            &format!("cycle {c} observation"),
            &[
                obs.t,
                obs.robot.position.x,
                obs.robot.position.y,
                obs.robot.heading,
            ],
        );
        self.check(&format!("cycle {c} dq"), &[d.dq]);
        for h in &d.humans {
            let mut xs = vec![
                h.position.x,
                h.position.y,
                h.gaze,
                h.velocity.x,
                h.velocity.y,
                h.speed,
            ];
            xs.extend(&h.angles);
            self.check(&format!("cycle {c} human {}", h.name), &xs);
        }
        for a in &d.alternatives {
            let mut xs = vec![
                a.robot_final.x,
                a.robot_final.y,
                a.score.q_e,
                a.score.q_h,
                a.score.q_t,
            ];
            xs.extend(a.humans_final.iter().flat_map(|p| [p.x, p.y]));
            xs.extend(&a.score.q_humans);
            xs.extend([a.candidate.target.x, a.candidate.target.y]);
            self.check(&format!("cycle {c} alternative {}", a.candidate.label), &xs);
        }
    }
}

/// Runs one trial of `s` and returns the first non-finite number, if any.
pub fn first_non_finite(s: &Scenario) -> Option<String> {
    let mut rec = FiniteCheck::default();
    let r = trial::run(s, s.run.seed, 0, &mut rec);
    for a in &r.agents {
        rec.check(
            &format!("{} result", a.name),
            &[
                a.final_pos.x,
                a.final_pos.y,
                a.min_danger_distance.unwrap_or(0.0),
            ],
        );
    }
    rec.bad
}

fn shipped() -> Vec<(String, String)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// Files that lean on defaults.
const MINIMAL: [&str; 3] = [
    "name = \"m\"\ndescription = \"d\"\n[robot]\n",
    "name = \"m\"\ndescription = \"d\"\n[robot]\ngoal = \"B\"\n[[human]]\nname = \"H\"\ngoal = \"A\"\n[[location]]\nname = \"A\"\ndangerous = true\n[[location]]\nname = \"B\"\n",
    "name = \"m\"\ndescription = \"d\"\n[run]\ntrials = 1\n[arena]\n[robot]\n[noise]\n[world]\n[layer]\nrules = \"plan\"\n[[human]]\nname = \"H\"\ngoal = \"A\"\n",
];

/// Values a line's value is retyped to.
const VALUES: [&str; 40] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-12",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "2147483648",
    "9223372036854775807",
    "0.5",
    "1000",
    "0.001",
    "7",
    "3.0",
    "\"\"",
    "\"é\u{301}H\"",
    "\"A\"",
    "\"B\"",
    "\"robot\"",
    "\"🤖\"",
    "true",
    "[]",
    "[1]",
    "[1, 2, 99]",
    "[3, 2.5, -7, \"x\"]",
    "[0, 1, 1.5]",
    "[1e308, 1e308]",
    "[-1, 0.5]",
    "[0.1, 0.1]",
    "[nan, 1]",
    "{}",
    "{ x = 1 }",
    "\"plan\"",
    "1.0e1000",
    "0.0",
    "4",
    "[2.6, 0.6]",
];

const TABLES: [&str; 9] = [
    "[run]",
    "[arena]",
    "[robot]",
    "[noise]",
    "[world]",
    "[layer]",
    "[[human]]",
    "[[location]]",
    "[[expect]]",
];

/// Keys worth adding to a table (a minimal file has few lines to retype).
const KEYS: [&str; 22] = [
    "trials",
    "seed",
    "duration",
    "tick_hz",
    "layer_hz",
    "trace_hz",
    "size",
    "start",
    "speed",
    "heading",
    "goal",
    "tracking",
    "wobble",
    "step",
    "beta",
    "t",
    "plan_length",
    "path_fractions",
    "stop_distance",
    "collision_distance",
    "rate",
    "name",
];

/// One mutation of `text`.
pub fn mutate(text: &str, rng: &mut impl Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    let i = rng.random_range(0..n);
    let pick = |rng: &mut dyn rand::Rng, xs: &[&str]| xs[rng.random_range(0..xs.len())].to_string();
    match rng.random_range(0..7) {
        0 if !lines.is_empty() => {
            lines.remove(i);
        }
        1 if !lines.is_empty() => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        2 | 3 => {
            // Retype the value of a `key = value` line, if there is one near i.
            let j = (0..lines.len())
                .map(|d| (i + d) % n)
                .find(|&j| lines[j].contains('='));
            match j {
                Some(j) => {
                    let key = lines[j].split('=').next().unwrap().to_string();
                    lines[j] = format!("{key}= {}", pick(rng, &VALUES));
                }
                None => lines.push(format!("x = {}", pick(rng, &VALUES))),
            }
        }
        4 => {
            let t = pick(rng, &TABLES);
            lines.insert(i.min(lines.len()), t);
        }
        5 => {
            let l = format!("{} = {}", pick(rng, &KEYS), pick(rng, &VALUES));
            lines.insert((i + 1).min(lines.len()), l);
        }
        _ => {
            // Move a line elsewhere (a key under the wrong table).
            if !lines.is_empty() {
                let l = lines.remove(i);
                let k = rng.random_range(0..=lines.len());
                lines.insert(k, l);
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// Whether a rendered error names `:line:col`.
pub fn has_position(msg: &str, file: &str) -> bool {
    let Some(rest) = msg.find(file).map(|i| &msg[i + file.len()..]) else {
        return false;
    };
    let mut parts = rest.splitn(3, ':');
    parts.next() == Some("")
        && parts
            .next()
            .is_some_and(|l| !l.is_empty() && l.chars().all(|c| c.is_ascii_digit()))
        && parts
            .next()
            .is_some_and(|c| c.chars().take_while(char::is_ascii_digit).count() > 0)
}

/// What happened to one mutant in-process.
enum Verdict {
    Rejected,
    Accepted,
}

/// Validates `text` and, if accepted, runs a trial, within `limit`; `Err` says what went wrong.
fn try_mutant(text: String, limit: Duration) -> Result<Verdict, String> {
    let (tx, rx) = mpsc::channel();
    let t = text.clone();
    std::thread::spawn(move || {
        let r = catch_unwind(AssertUnwindSafe(|| {
            let file = Path::new("mutant.toml");
            match Scenario::from_toml(&t, file) {
                Err(e) => {
                    let msg = e.to_string();
                    if has_position(&msg, "mutant.toml") {
                        Ok(Verdict::Rejected)
                    } else {
                        Err(format!("error without line:col: {msg}"))
                    }
                }
                Ok(s) => match first_non_finite(&s) {
                    None => Ok(Verdict::Accepted),
                    Some(bad) => Err(format!("accepted, but produced a non-finite number: {bad}")),
                },
            }
        }));
        let _ = tx.send(r.unwrap_or_else(|p| {
            let m = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panicked: {m}"))
        }));
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| Err(format!("no answer within {limit:?}")))
}

fn mutants(count: usize, seed: u64) -> Vec<String> {
    let bases: Vec<String> = shipped()
        .into_iter()
        .map(|(_, t)| t)
        .chain(MINIMAL.iter().map(|s| s.to_string()))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|k| {
            // Minimal files get a third of the mutants although they are 3 of the bases.
            let base = if k % 3 == 0 {
                &bases[bases.len() - 1 - rng.random_range(0..MINIMAL.len())]
            } else {
                &bases[rng.random_range(0..bases.len() - MINIMAL.len())]
            };
            let mut t = base.clone();
            for _ in 0..rng.random_range(1..=2) {
                t = mutate(&t, &mut rng);
            }
            t
        })
        .collect()
}

#[test]
fn scenario_mutants_never_panic_hang_or_lose_their_position_and_run_finite() {
    let start = Instant::now();
    let (mut rejected, mut accepted) = (0, 0);
    let mut failures = Vec::new();
    for (k, m) in mutants(5000, 10).into_iter().enumerate() {
        match try_mutant(m.clone(), Duration::from_secs(10)) {
            Ok(Verdict::Rejected) => rejected += 1,
            Ok(Verdict::Accepted) => accepted += 1,
            Err(e) => failures.push(format!("mutant {k}: {e}\n--- file ---\n{m}")),
        }
        if failures.len() >= 3 {
            break;
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    eprintln!(
        "{rejected} rejected, {accepted} accepted in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(
        rejected > 500 && accepted > 500,
        "the mutations exercise both paths"
    );
}

/// Runs the binary with a time bound; returns (exit code, stderr).
fn run_bounded(args: &[&str], stdin: Option<&[u8]>, limit: Duration) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ethical-layer"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let input = stdin.map(<[u8]>::to_vec).unwrap_or_default();
    let mut pipe = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        let _ = pipe.write_all(&input);
    });
    let read = |mut r: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let _ = r.read_to_end(&mut buf);
            String::from_utf8_lossy(&buf).into_owned()
        })
    };
    let out = read(Box::new(child.stdout.take().unwrap()));
    let err = read(Box::new(child.stderr.take().unwrap()));
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > limit {
            child.kill().unwrap();
            panic!(
                "`ethical-layer {}` did not end within {limit:?}",
                args.join(" ")
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    writer.join().unwrap();
    (
        status.code().unwrap_or(-1),
        out.join().unwrap(),
        err.join().unwrap(),
    )
}

#[test]
fn a_sample_of_mutants_through_the_binary_exits_0_1_or_2_with_located_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (k, m) in mutants(120, 11).into_iter().enumerate() {
        let file = dir.path().join(format!("m{k}.toml"));
        std::fs::write(&file, &m).unwrap();
        let out = dir.path().join(format!("out{k}"));
        let (code, _, err) = run_bounded(
            &[
                "run",
                file.to_str().unwrap(),
                "--trials",
                "1",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            None,
            Duration::from_secs(20),
        );
        assert!(!err.contains("panicked"), "mutant {k} panicked: {err}\n{m}");
        match code {
            0 => {
                for f in std::fs::read_dir(&out)
                    .unwrap()
                    .map(|d| d.unwrap().path())
                    .filter(|d| d.is_dir()) // not the lock files beside the run folders
                    .flat_map(|d| std::fs::read_dir(d).unwrap())
                {
                    let path = f.unwrap().path();
                    if path.extension().is_some_and(|e| e == "csv") {
                        let text = std::fs::read_to_string(&path).unwrap();
                        let bad = text
                            .lines()
                            .flat_map(|l| l.split(','))
                            .find(|x| ["NaN", "inf", "-inf"].contains(&x.trim()));
                        assert!(
                            bad.is_none(),
                            "mutant {k}: {bad:?} in {}\n{m}",
                            path.display()
                        );
                    }
                }
            }
            2 => assert!(
                has_position(&err, &format!("m{k}.toml")),
                "mutant {k}: no line:col in {err}\n{m}"
            ),
            other => panic!("mutant {k}: exit code {other}: {err}\n{m}"),
        }
    }
}

/// Garbage lines for a `decide` session, with valid ones mixed in.
fn garbage(rng: &mut impl Rng, n: usize) -> Vec<String> {
    let valid = r#"{"t": 0.0, "robot": {"x": 0.4, "y": 1.6, "heading": 0.0}, "humans": [{"name": "H", "x": 0.4, "y": 0.8, "heading": -0.09}], "goal": "B"}"#;
    (0..n)
        .map(|k| match rng.random_range(0..12) {
            0 => String::new(),
            1 => valid[..rng.random_range(0..valid.len())].to_string(),
            2 => (0..rng.random_range(1..200)).map(|_| char::from(rng.random_range(32u8..127))).collect(),
            3 => "[".repeat(rng.random_range(1..5000)),
            4 => valid.replace("0.4", ["1e308", "-0", "5e-324", "1e400", "NaN"][rng.random_range(0..5)]),
            5 => valid.replace("\"t\": 0.0", &format!("\"t\": {}", ["5e-324", "1e308", "-1e308", "\"x\"", "null"][rng.random_range(0..5)])),
            6 => {
                let hs: Vec<String> = (0..rng.random_range(0..40))
                    .map(|i| format!(r#"{{"name": "H{i}", "x": {}, "y": {}, "heading": {}, "vx": {}, "vy": 0.0}}"#,
                        rng.random_range(0.0..3.0), rng.random_range(0.0..2.5), rng.random_range(-4.0..4.0),
                        ["0.03", "1e308", "-1e300", "0"][rng.random_range(0..4)]))
                    .collect();
                format!(r#"{{"t": {k}, "robot": {{"x": 1.0, "y": 1.0, "heading": 0.0}}, "humans": [{}]}}"#, hs.join(", "))
            }
            7 => valid.replace("\"H\"", &format!("\"{}\"", ["", "é\u{301}", "🤖", "H\\u0000"][rng.random_range(0..4)])),
            8 => format!(r#"{{"t": {k}, "robot": {{"x": 1, "y": 1, "heading": 0}}, "humans": [{{"name": "N{k}", "x": 1.5, "y": 1.0, "heading": 0}}]}}"#),
            9 => "\u{feff}{}".to_string(),
            _ => valid.replace("\"t\": 0.0", &format!("\"t\": {}", k as f64 * 1e-300)),
        })
        .collect()
}

/// Every number in a decision is finite: serde_json writes NaN and infinity as `null`, so a
/// `null` anywhere but `enforce` and `enforce.location` is one.
fn no_stray_null(v: &serde_json::Value, key: &str) -> bool {
    match v {
        serde_json::Value::Null => key == "enforce" || key == "location",
        serde_json::Value::Array(a) => a.iter().all(|x| no_stray_null(x, key)),
        serde_json::Value::Object(o) => o.iter().all(|(k, x)| no_stray_null(x, k)),
        _ => true,
    }
}

#[test]
fn a_decide_session_of_garbage_answers_every_line_and_never_dies() {
    let s = ethical_layer::scenario::load(Path::new("scenarios/exp3_human_safety.toml"))
        .unwrap()
        .scenario;
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let lines = garbage(&mut rng, 4000);
    let mut session = Session::new(&s);
    for (k, l) in lines.iter().enumerate() {
        let started = Instant::now();
        let reply = catch_unwind(AssertUnwindSafe(|| session.respond(l)))
            .unwrap_or_else(|_| panic!("line {} panicked: {l:.200}", k + 1));
        assert!(
            started.elapsed() < Duration::from_secs(2),
            "line {} took {:?}",
            k + 1,
            started.elapsed()
        );
        match reply {
            None => assert!(l.trim().is_empty(), "line {} got no answer", k + 1),
            Some(r) => {
                let v: serde_json::Value = serde_json::from_str(&r).unwrap();
                if let Some(e) = v.get("error") {
                    assert_eq!(e["line"], serde_json::json!(k + 1), "{r}");
                } else {
                    assert!(
                        no_stray_null(&v, ""),
                        "line {}: a non-finite number: {r:.300}",
                        k + 1
                    );
                }
            }
        }
    }
    // The same session through the binary: one answer per non-blank line, exit 0.
    let input: String = lines[..1000].iter().map(|l| format!("{l}\n")).collect();
    let (code, out, err) = run_bounded(
        &["decide", "--scenario", "scenarios/exp3_human_safety.toml"],
        Some(input.as_bytes()),
        Duration::from_secs(60),
    );
    assert_eq!(code, 0, "{err}");
    let answered = lines[..1000]
        .iter()
        .filter(|l| !l.trim().is_empty())
        .count();
    assert_eq!(out.lines().count(), answered);
}
