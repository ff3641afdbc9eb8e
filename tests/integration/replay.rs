//! `ethical-layer replay`: the page it writes, checked as a file (self-contained, every trial's
//! data inside, the same bytes twice, bad input refused) and, in the tests marked `ignore` that
//! `make test-browser` runs, in headless Chromium: at a moment given by the URL fragment, the
//! time, layer cycle, enforced alternative, justification, law and agent positions and states the
//! page shows are those in `dq.csv` and `traces.csv` for that moment.
//!
//! The CSV files are read here with the `csv` crate directly, not with the library's readers, so
//! the comparison does not share the code it checks.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command as Process;

use crate::common::bin;
use predicates::str::contains;

fn run(out: &Path, scenario: &str, extra: &[&str]) -> PathBuf {
    bin()
        .args([
            "run",
            &format!("{}/scenarios/{scenario}.toml", env!("CARGO_MANIFEST_DIR")),
            "--quiet",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .assert()
        .success();
    out.join(scenario)
}

fn replay(dir: &Path, html: &Path, extra: &[&str]) -> String {
    bin()
        .arg("replay")
        .arg(dir)
        .arg("--out")
        .arg(html)
        .args(extra)
        .assert()
        .success()
        .stdout(contains(html.display().to_string()));
    std::fs::read_to_string(html).unwrap()
}

/// The rows of a CSV file as maps from column name to value.
fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// The JSON of the `<script type="application/json" id="...">` element `id`.
fn block(html: &str, id: &str) -> Option<serde_json::Value> {
    let open = format!("<script type=\"application/json\" id=\"{id}\">");
    let start = html.find(&open)? + open.len();
    let end = start + html[start..].find("</script>")?;
    Some(serde_json::from_str(&html[start..end]).expect("the block is JSON"))
}

#[test]
fn the_page_is_self_contained_and_holds_every_trial() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp3_human_safety", &["--trials", "3"]);
    let html = replay(&dir, &tmp.path().join("r.html"), &["--trial", "2"]);
    // Nothing to fetch: no address, no external script, style, font or image.
    for bad in [
        "http://", "https://", "<link", " src=", "@import", "//cdn", "fetch(",
    ] {
        assert!(!html.contains(bad), "the page holds `{bad}`");
    }
    for (i, _) in html.match_indices("url(") {
        assert!(
            html[i + 4..].starts_with('#'),
            "only in-page references: {}",
            &html[i..i + 20]
        );
    }
    assert!(
        html.contains("Content-Security-Policy\" content=\"default-src 'none'"),
        "the browser is told to fetch nothing"
    );
    let meta = block(&html, "meta").expect("the run's block");
    assert_eq!(meta["trials"], 3);
    assert_eq!(meta["start_trial"], 2);
    assert_eq!(meta["name"], "exp3_human_safety");
    assert!(block(&html, "trial-3").is_none(), "no fourth trial");
    let dq = rows(&dir.join("dq.csv"));
    let traces = rows(&dir.join("traces.csv"));
    for k in 0..3 {
        let t = block(&html, &format!("trial-{k}")).expect("each trial's block");
        let cycles = t["cycles"].as_array().unwrap();
        let mine: Vec<_> = dq.iter().filter(|r| r["trial"] == k.to_string()).collect();
        assert_eq!(cycles.len(), mine.len(), "trial {k}: one entry per cycle");
        for (c, r) in cycles.iter().zip(&mine) {
            let why = &t["why"][c["why"].as_u64().unwrap() as usize];
            assert_eq!(why.as_str().unwrap(), r["justification"]);
            assert_eq!(c["law"].as_str().unwrap(), r["law"]);
            assert_eq!(c["best"].as_str().unwrap(), r["best"]);
        }
        // The robot's last position, decoded from its differences in millimetres.
        let pos: Vec<i64> = t["pos"][0]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_i64().unwrap())
            .collect();
        let x: i64 = pos.iter().step_by(2).sum();
        let y: i64 = pos.iter().skip(1).step_by(2).sum();
        let last = traces
            .iter()
            .rfind(|r| r["trial"] == k.to_string() && r["agent"] == "robot")
            .unwrap();
        let csv_mm = |v: &str| (v.parse::<f64>().unwrap() * 1000.0).round() as i64;
        assert_eq!((x, y), (csv_mm(&last["x"]), csv_mm(&last["y"])));
    }
}

/// Each alternative carries its humans' in-danger flags, the layer's own judgement of each
/// predicted end (the page crosses a ring by them, not by a q(d) of its own): as many set as
/// alternatives.csv's `humans_in_danger`, one per human, and some set (two_humans_fast_b's
/// alternatives leave the fast H2 in danger).
#[test]
fn each_predicted_end_carries_the_layers_in_danger_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "two_humans_fast_b", &["--trials", "2"]);
    let html = replay(&dir, &tmp.path().join("r.html"), &[]);
    let alts = rows(&dir.join("alternatives.csv"));
    let mut set = 0;
    for k in 0..2 {
        let t = block(&html, &format!("trial-{k}")).expect("each trial's block");
        let cycles = t["cycles"].as_array().unwrap();
        let mine: Vec<_> = alts
            .iter()
            .filter(|r| r["trial"] == k.to_string())
            .collect();
        let mut n = 0;
        for (c, cycle) in cycles.iter().enumerate() {
            for (i, a) in cycle["alts"].as_array().unwrap().iter().enumerate() {
                let r = mine
                    .iter()
                    .find(|r| r["cycle"] == c.to_string() && r["index"] == i.to_string())
                    .expect("the alternative's row");
                let flags: Vec<u64> = a[10]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|f| f.as_u64().unwrap())
                    .collect();
                assert_eq!(flags.len(), 2, "one flag per human: {a}");
                let count: u64 = flags.iter().sum();
                assert_eq!(
                    count.to_string(),
                    r["humans_in_danger"],
                    "trial {k} cycle {c}: {a}"
                );
                set += count;
                n += 1;
            }
        }
        assert_eq!(n, mine.len(), "trial {k}: every alternative");
    }
    assert!(set > 0, "some predicted end is in danger");
}

#[test]
fn the_same_folder_gives_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "two_humans_fast_b", &["--trials", "2"]);
    let a = replay(&dir, &tmp.path().join("a.html"), &[]);
    let b = replay(&dir, &tmp.path().join("b.html"), &[]);
    assert!(a == b, "two replays of one folder differ");
}

#[test]
fn by_default_the_page_goes_into_the_run_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp1_self_preservation", &["--trials", "1"]);
    bin().arg("replay").arg(&dir).assert().success();
    assert!(dir.join("replay.html").is_file());
}

#[test]
fn thinned_traces_replay_with_one_row_a_second() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(
        tmp.path(),
        "exp3_human_safety",
        &["--trials", "2", "--trace-hz", "1"],
    );
    let html = replay(&dir, &tmp.path().join("r.html"), &[]);
    let t = block(&html, "trial-1").unwrap();
    // 120 s at one row a second: 121 rows, an x and a y each.
    assert_eq!(t["pos"][0].as_array().unwrap().len(), 2 * 121);
    assert_eq!(t["head"][1].as_array().unwrap().len(), 121);
    assert_eq!(block(&html, "meta").unwrap()["trace_every"], 30);
}

#[test]
fn text_that_would_close_the_script_element_stays_data() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp3_human_safety", &["--trials", "1"]);
    // A hand-edited justification holding markup.
    let path = dir.join("dq.csv");
    let mut r = csv::Reader::from_path(&path).unwrap();
    let header = r.headers().unwrap().clone();
    let col = header.iter().position(|h| h == "justification").unwrap();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header).unwrap();
    for rec in r.records() {
        let mut fields: Vec<String> = rec.unwrap().iter().map(String::from).collect();
        fields[col] = "</script><script>document.title='owned'</script><!--".into();
        w.write_record(&fields).unwrap();
    }
    std::fs::write(&path, w.into_inner().unwrap()).unwrap();
    let html = replay(&dir, &tmp.path().join("r.html"), &[]);
    assert!(!html.contains("document.title='owned'</script>"));
    let t = block(&html, "trial-0").unwrap();
    assert_eq!(
        t["why"][0].as_str().unwrap(),
        "</script><script>document.title='owned'</script><!--"
    );
}

/// A refused command: exit code 2, the message, and no page written.
fn refused(args: &[&std::ffi::OsStr], message: &str, page: &Path) {
    bin()
        .arg("replay")
        .args(args)
        .assert()
        .code(2)
        .stderr(contains(message));
    assert!(!page.exists(), "no page written");
}

#[test]
fn bad_run_folders_are_refused_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let page = tmp.path().join("r.html");
    let out = ["--out".as_ref(), page.as_os_str()];
    let missing = tmp.path().join("no-such-run");
    refused(
        &[missing.as_os_str(), out[0], out[1]],
        "no such folder",
        &page,
    );
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    refused(
        &[empty.as_os_str(), out[0], out[1]],
        "manifest.json is missing",
        &page,
    );
    // A folder of runs names them.
    let runs = tmp.path().join("runs");
    run(&runs, "exp3_human_safety", &["--trials", "1"]);
    run(&runs, "exp1_self_preservation", &["--trials", "1"]);
    refused(
        &[runs.as_os_str(), out[0], out[1]],
        "holds 2 run folders (exp1_self_preservation, exp3_human_safety)",
        &page,
    );
    // A truncated traces.csv names the file.
    let dir = runs.join("exp3_human_safety");
    let traces = std::fs::read_to_string(dir.join("traces.csv")).unwrap();
    std::fs::write(dir.join("traces.csv"), &traces[..traces.len() / 2]).unwrap();
    refused(&[dir.as_os_str(), out[0], out[1]], "traces.csv", &page);
}

#[test]
fn a_trial_out_of_range_is_refused_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp3_human_safety", &["--trials", "3"]);
    let page = tmp.path().join("r.html");
    refused(
        &[
            dir.as_os_str(),
            "--trial".as_ref(),
            "3".as_ref(),
            "--out".as_ref(),
            page.as_os_str(),
        ],
        "--trial 3: ",
        &page,
    );
    bin()
        .arg("replay")
        .arg(&dir)
        .args(["--trial", "3"])
        .assert()
        .stderr(contains("has 3 trials (0 to 2)"));
    // --out naming a folder.
    refused(
        &[dir.as_os_str(), "--out".as_ref(), tmp.path().as_os_str()],
        "is a folder",
        &tmp.path().join("replay.html"),
    );
}

// ---- in a real browser (`make test-browser`) --------------------------------------------------

/// The Chromium binary: `$CHROMIUM`, else the first of the usual names on the PATH.
fn chromium() -> PathBuf {
    if let Some(c) = std::env::var_os("CHROMIUM") {
        return c.into();
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Some(p) = std::env::var_os("PATH").and_then(|paths| {
            std::env::split_paths(&paths)
                .map(|d| d.join(name))
                .find(|p| p.is_file())
        }) {
            return p;
        }
    }
    panic!("no Chromium found: install it (apt-get install chromium) or set CHROMIUM");
}

/// Chromium headless, as root in a container, fetching nothing.
fn browser(profile: &Path) -> Process {
    let mut c = Process::new(chromium());
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--virtual-time-budget=5000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

fn url(page: &Path, fragment: &str) -> String {
    format!(
        "file://{}#{fragment}",
        page.canonicalize().unwrap().display()
    )
}

/// The page's DOM after its script ran, opened at `fragment`.
fn dom(page: &Path, fragment: &str) -> String {
    dom_in(page, fragment, None)
}

/// The page's DOM after its script ran, opened at `fragment`, in a window `size` pixels if given
/// (else Chromium's default).
fn dom_in(page: &Path, fragment: &str, size: Option<(u32, u32)>) -> String {
    let profile = tempfile::tempdir().unwrap();
    let mut c = browser(profile.path());
    if let Some((w, h)) = size {
        c.arg(format!("--window-size={w},{h}"));
    }
    let out = c
        .arg("--dump-dom")
        .arg(url(page, fragment))
        .output()
        .expect("Chromium runs");
    assert!(
        out.status.success(),
        "Chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&nbsp;", "\u{a0}")
        .replace("&#39;", "'")
        .replace("&amp;", "&")
}

/// The attributes of a start tag (`<div id="probe" data-t="6.000">`).
fn attributes(tag: &str) -> HashMap<String, String> {
    let mut out = HashMap::new();
    let mut rest = tag;
    while let Some(eq) = rest.find("=\"") {
        let name = rest[..eq].rsplit([' ', '<']).next().unwrap().to_string();
        let value_start = eq + 2;
        let value_end = value_start + rest[value_start..].find('"').unwrap();
        out.insert(name, unescape(&rest[value_start..value_end]));
        rest = &rest[value_end + 1..];
    }
    out
}

/// The start tag of the element whose attribute `attr` is `value`.
fn start_tag<'a>(dom: &'a str, attr: &str, value: &str) -> &'a str {
    let needle = format!("{attr}=\"{value}\"");
    let at = dom
        .find(&needle)
        .unwrap_or_else(|| panic!("no element with {needle}"));
    let start = dom[..at].rfind('<').unwrap();
    let end = at + dom[at..].find('>').unwrap();
    &dom[start..=end]
}

/// The text of the element with id `id` (its content, tags removed).
fn text(dom: &str, id: &str) -> String {
    let tag = start_tag(dom, "id", id);
    let start = dom.find(tag).unwrap() + tag.len();
    let name = tag[1..].split([' ', '>']).next().unwrap();
    let end = start + dom[start..].find(&format!("</{name}>")).unwrap();
    let mut s = String::new();
    let mut inside = false;
    for ch in dom[start..end].chars() {
        match ch {
            '<' => inside = true,
            '>' => inside = false,
            c if !inside => s.push(c),
            _ => {}
        }
    }
    unescape(&s)
}

/// What the page shows at `fragment`, checked against the run's files for that moment.
fn check_moment(dir: &Path, page: &Path, trial: usize, t: f64, fragment: &str) {
    let dom = dom(page, fragment);
    assert!(!dom.contains("data-error"), "the page failed: {dom:.2000}");
    let probe = attributes(start_tag(&dom, "id", "probe"));
    assert_eq!(probe["data-ready"], "1", "the script ran");
    assert_eq!(probe["data-trial"], trial.to_string(), "{fragment}: trial");
    assert_eq!(probe["data-t"], format!("{t:.3}"), "{fragment}: time");
    assert_eq!(
        text(&dom, "clock-t"),
        format!("t = {t:.1} s"),
        "{fragment}: the clock shown"
    );
    // The layer cycle: the last row of dq.csv at or before t.
    let k = trial.to_string();
    let dq = rows(&dir.join("dq.csv"));
    let cycle = dq
        .iter()
        .rfind(|r| r["trial"] == k && r["t"].parse::<f64>().unwrap() <= t + 1e-9)
        .unwrap();
    assert_eq!(probe["data-cycle"], cycle["cycle"], "{fragment}: cycle");
    assert_eq!(probe["data-best"], cycle["best"], "{fragment}: alternative");
    assert_eq!(probe["data-enforced"], cycle["enforced"], "{fragment}");
    assert_eq!(probe["data-law"], cycle["law"], "{fragment}: law");
    assert_eq!(probe["data-why"], cycle["justification"], "{fragment}");
    assert_eq!(
        text(&dom, "why"),
        cycle["justification"],
        "{fragment}: the justification shown"
    );
    let shown_dq: f64 = probe["data-dq"].parse().unwrap();
    assert!((shown_dq - cycle["dq"].parse::<f64>().unwrap()).abs() < 1e-6);
    let verdict = text(&dom, "verdict");
    if cycle["enforced"] == "true" {
        assert!(
            verdict.contains(&format!("enforces {}", cycle["best"])),
            "{fragment}: {verdict}"
        );
    } else {
        assert!(
            verdict.contains("nothing enforced"),
            "{fragment}: {verdict}"
        );
    }
    check_table_and_map_agree(&dom, cycle, fragment);
    check_marks(&dom, fragment);
    // The agents: at a traced tick their row of traces.csv; between two, on the segment.
    let traces = rows(&dir.join("traces.csv"));
    let tick_hz = 30.0;
    let at = |r: &&HashMap<String, String>| r["tick"].parse::<f64>().unwrap() / tick_hz;
    let mine: Vec<_> = traces.iter().filter(|r| r["trial"] == k).collect();
    let before_t = mine
        .iter()
        .map(at)
        .filter(|s| *s <= t + 1e-9)
        .fold(0.0, f64::max);
    let after_t = mine
        .iter()
        .map(at)
        .filter(|s| *s > t + 1e-9)
        .fold(f64::INFINITY, f64::min);
    for agent in dir_agents(&mine) {
        let probe_part = &dom[dom.find("id=\"probe\"").unwrap()..];
        let shown = attributes(start_tag(probe_part, "data-agent", &agent));
        let row = |s: f64| {
            mine.iter()
                .find(|r| r["agent"] == agent && (at(r) - s).abs() < 1e-9)
                .copied()
        };
        let before = row(before_t).unwrap();
        let f = match row(after_t) {
            Some(_) => (t - before_t) / (after_t - before_t),
            None => 0.0,
        };
        for axis in ["x", "y"] {
            let a: f64 = before[axis].parse().unwrap();
            let b: f64 = row(after_t).map_or(a, |r| r[axis].parse().unwrap());
            let want = a + f * (b - a);
            let got: f64 = shown[&format!("data-{axis}")].parse().unwrap();
            // Shown to the millimetre, as the page stores them.
            assert!(
                (got - want).abs() <= 0.0015,
                "{fragment}: {agent}.{axis} shown {got}, traces.csv {want}"
            );
        }
        assert_eq!(shown["data-state"], before["state"], "{fragment}: {agent}");
        // The arena draws it there too.
        let drawn = attributes(start_tag(&dom, "id", &format!("agent-{agent}")));
        assert_eq!(
            drawn["data-x"], shown["data-x"],
            "{fragment}: {agent} drawn"
        );
        assert!(
            text(&dom, "agents").contains(&format!(
                "{agent}{}({}, {})",
                before["state"], shown["data-x"], shown["data-y"]
            )),
            "{fragment}: the agents table shows {agent}"
        );
    }
}

/// Every start tag in `dom` of element `name` with attribute `attr` present.
fn tags_with<'a>(dom: &'a str, name: &str, attr: &str) -> Vec<&'a str> {
    let open = format!("<{name} ");
    dom.match_indices(&open)
        .map(|(at, _)| &dom[at..=at + dom[at..].find('>').unwrap()])
        .filter(|t| t.contains(&format!(" {attr}=\"")))
        .collect()
}

/// The alternatives table and the map say the same about the cycle shown, and what dq.csv says:
/// when an alternative is enforced, the table's one row marked enforced (→) is dq.csv's chosen
/// one and the map's solid arrow ends on its marker; when none is, no row is marked enforced, the
/// best row says it is not, and the arrow (to the robot's own goal) is dashed or absent.
fn check_table_and_map_agree(dom: &str, cycle: &HashMap<String, String>, fragment: &str) {
    let table = {
        let at = dom.find("id=\"alts\"").unwrap();
        &dom[at..at + dom[at..].find("</table>").unwrap()]
    };
    let rows: Vec<(String, String)> = table
        .match_indices("<tr class=\"")
        .map(|(at, _)| {
            let tag = &table[at..=at + table[at..].find('>').unwrap()];
            let cell = &table[at + tag.len()..];
            let label = &cell[cell.find("<td>").unwrap() + 4..cell.find("</td>").unwrap()];
            (attributes(tag)["class"].clone(), unescape(label))
        })
        .collect();
    assert!(!rows.is_empty(), "{fragment}: the table has rows");
    let marked: Vec<&String> = rows
        .iter()
        .filter(|(c, _)| c.split(' ').any(|c| c == "enforced"))
        .map(|(_, l)| l)
        .collect();
    let best: Vec<&String> = rows
        .iter()
        .filter(|(c, _)| c.split(' ').any(|c| c == "best"))
        .map(|(_, l)| l)
        .collect();
    assert_eq!(best, [&cycle["best"]], "{fragment}: the table's best row");
    let arrow = attributes(start_tag(dom, "id", "arrow"));
    let visible = arrow.get("visibility").is_none_or(|v| v != "hidden");
    let dashed = arrow.get("stroke-dasharray").is_some_and(|d| !d.is_empty());
    if cycle["target_x"].is_empty() {
        assert!(!visible, "{fragment}: no target, no arrow");
    }
    if cycle["enforced"] == "true" {
        assert_eq!(marked, [&cycle["best"]], "{fragment}: the table's → row");
        assert!(!dashed, "{fragment}: an enforced arrow is solid");
        if visible {
            // The target itself (the head stops outside the marks there).
            let (x2, y2): (f64, f64) = (
                arrow["data-tx"].parse().unwrap(),
                arrow["data-ty"].parse().unwrap(),
            );
            let first = cycle["best"].split(' ').next().unwrap();
            let ends_on: Vec<String> = tags_with(dom, "path", "data-alt")
                .into_iter()
                .map(attributes)
                .filter(|m| {
                    let cx: f64 = m["data-cx"].parse().unwrap();
                    let cy: f64 = m["data-cy"].parse().unwrap();
                    (cx - x2).abs() < 1.0 && (cy - y2).abs() < 1.0
                })
                .map(|m| m["data-alt"].clone())
                .collect();
            assert!(
                ends_on.iter().any(|l| l.split(',').any(|l| l == first)),
                "{fragment}: the map's arrow ends on {ends_on:?}, the table enforces {first}"
            );
        }
    } else {
        assert!(marked.is_empty(), "{fragment}: nothing enforced, no → row");
        assert!(
            !visible || dashed,
            "{fragment}: the own-goal arrow is dashed"
        );
        assert!(
            text(dom, "alts-note").contains("Nothing enforced"),
            "{fragment}: the table says nothing is enforced"
        );
    }
}

/// The map draws every mark as the figures do (plot::state): layers bottom to top (the plan's
/// alternatives and predicted paths, the locations' squares, the agents, the predicted ends, the
/// arrow); a location's square over the larger diamond of the alternative that goes there;
/// predicted paths solid grey lines; predicted ends solid outlines in their agent's colour, a
/// human's crossed exactly as often as the table's "in danger" says for the alternative shown;
/// location labels as the figures' legend words them (issue 19).
fn check_marks(dom: &str, fragment: &str) {
    let at = |needle: &str| {
        dom.find(needle)
            .unwrap_or_else(|| panic!("{fragment}: no {needle}"))
    };
    let order = [
        at("id=\"plan\""),
        at("id=\"locations\""),
        at("id=\"agent-"),
        at("id=\"predicted\""),
        at("id=\"arrow\""),
    ];
    assert!(
        order.windows(2).all(|w| w[0] < w[1]),
        "{fragment}: the map's layers are out of order: {order:?}"
    );
    let var = |name: &str| {
        let at = dom.find(&format!("--{name}: ")).unwrap() + name.len() + 4;
        dom[at..at + 7].to_string()
    };
    let alts: Vec<(usize, HashMap<String, String>)> = dom
        .match_indices("<path ")
        .map(|(i, _)| (i, attributes(&dom[i..=i + dom[i..].find('>').unwrap()])))
        .filter(|(_, a)| a.get("class").is_some_and(|c| c == "alt"))
        .collect();
    let half = |d: &str| -> f64 {
        // "M{x},{y - k} L…": the half-diagonal k from the first two points.
        let n: Vec<f64> = d
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .filter(|s| !s.is_empty())
            .take(4)
            .map(|s| s.parse().unwrap())
            .collect();
        n[2] - n[0]
    };
    for (i, _) in dom.match_indices("class=\"location\"") {
        let start = dom[..i].rfind('<').unwrap();
        let sq = attributes(&dom[start..=i + dom[i..].find('>').unwrap()]);
        let w: f64 = sq["width"].parse().unwrap();
        let cx = sq["x"].parse::<f64>().unwrap() + w / 2.0;
        let cy = sq["y"].parse::<f64>().unwrap() + w / 2.0;
        for (j, a) in &alts {
            let (ax, ay): (f64, f64) =
                (a["data-cx"].parse().unwrap(), a["data-cy"].parse().unwrap());
            if (ax - cx).abs() < 3.0 && (ay - cy).abs() < 3.0 {
                assert!(
                    *j < start,
                    "{fragment}: a diamond over {}'s square",
                    sq["data-location"]
                );
                assert!(
                    half(&a["d"]) > w * 0.71,
                    "{fragment}: the diamond at {} does not show around its square",
                    sq["data-location"]
                );
            }
        }
        let label = text_of_class(dom, "location-label", &sq["data-location"]);
        assert!(
            label.ends_with("(dangerous)")
                || label.ends_with("(safe)")
                || label.ends_with(", ordered"),
            "{fragment}: the label {label:?}"
        );
    }
    let grey = var("grey");
    for tag in tags_with(dom, "line", "class")
        .into_iter()
        .filter(|t| t.contains("predicted-path"))
    {
        let a = attributes(tag);
        assert_eq!(a["stroke"], grey, "{fragment}: a predicted path is grey");
        assert!(!a.contains_key("stroke-dasharray"), "{fragment}: and solid");
    }
    let predicted = &dom[order[3]..order[4]];
    assert!(
        !predicted.contains("stroke-dasharray"),
        "{fragment}: the predicted ends are solid outlines"
    );
    let robot_end = attributes(start_tag(predicted, "class", "predicted-end"));
    assert_eq!(robot_end["stroke"], var("robot"), "{fragment}");
    // The best row of the table is the alternative shown: its "in danger" count is the number of
    // crossed rings.
    let table = &dom[at("id=\"alts\"")..];
    let best = &table[table.find("<tr class=\"best").unwrap()..];
    let cells: Vec<&str> = best
        .match_indices("<td>")
        .take(3)
        .map(|(i, _)| &best[i + 4..i + best[i..].find("</td>").unwrap()])
        .collect();
    let crossed = predicted.matches("predicted-end harmed").count();
    assert_eq!(
        cells[2].parse::<usize>().unwrap(),
        crossed,
        "{fragment}: the table's in danger for {} and the map's crossed rings",
        cells[0]
    );
}

/// The text of the element of class `class` whose text starts with `name`.
fn text_of_class(dom: &str, class: &str, name: &str) -> String {
    dom.match_indices(&format!("class=\"{class}\""))
        .map(|(i, _)| {
            let from = i + dom[i..].find('>').unwrap() + 1;
            unescape(&dom[from..from + dom[from..].find('<').unwrap()])
        })
        .find(|t| t.starts_with(&format!("{name} ")))
        .unwrap_or_else(|| panic!("no {class} for {name}"))
}

fn dir_agents(rows: &[&HashMap<String, String>]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        if !names.contains(&r["agent"]) {
            names.push(r["agent"].clone());
        }
    }
    names
}

#[test]
#[ignore = "needs Chromium: make test-browser"]
fn browser_experiment_3_shows_the_recorded_moment() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp3_human_safety", &[]);
    let page = tmp.path().join("exp3.html");
    replay(&dir, &page, &[]);
    check_moment(&dir, &page, 2, 6.0, "trial=2&t=6.0");
    check_moment(&dir, &page, 0, 0.0, "trial=0&t=0");
    check_moment(&dir, &page, 4, 3.5, "trial=4&t=3.5");
    check_moment(&dir, &page, 1, 45.0, "t=45&trial=1");
    check_moment(&dir, &page, 3, 120.0, "trial=3&t=120");
    // Between two trace rows: positions on the segment between them.
    check_moment(&dir, &page, 2, 6.01, "trial=2&t=6.01");
    // Issue 19: nothing enforced at 7 s, where the table once bolded → A and the arrow went to B.
    check_moment(&dir, &page, 0, 7.0, "trial=0&t=7");
    // The end shows the outcome.
    let end = dom(&page, "trial=3&t=120");
    let summary = rows(&dir.join("summary.csv"));
    let h = summary
        .iter()
        .find(|r| r["trial"] == "3" && r["agent"] == "H")
        .unwrap();
    assert!(text(&end, "banner").contains(&format!("H {}", h["outcome"])));
    // Without a fragment it opens at --trial, at 0 s; a bad fragment says so and is ignored.
    replay(&dir, &page, &["--trial", "3"]);
    check_moment(&dir, &page, 3, 0.0, "");
    let bad = dom(&page, "trial=9&t=500");
    assert!(text(&bad, "error").contains("#trial=9: this run has trials 0 to 4"));
    assert!(text(&bad, "error").contains("#t=500"));
    assert_eq!(
        attributes(start_tag(&bad, "id", "probe"))["data-trial"],
        "3"
    );
}

#[test]
#[ignore = "needs Chromium: make test-browser"]
fn browser_two_humans_show_the_recorded_moment() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "two_humans_fast_b", &[]);
    let page = tmp.path().join("two.html");
    replay(&dir, &page, &[]);
    check_moment(&dir, &page, 0, 4.0, "trial=0&t=4.0");
    check_moment(&dir, &page, 3, 10.5, "trial=3&t=10.5");
    check_moment(&dir, &page, 4, 33.0, "trial=4&t=33");
    check_moment(&dir, &page, 0, 30.0, "trial=0&t=30");
    check_moment(&dir, &page, 0, 3.0, "trial=0&t=3");
    let planned = run(tmp.path(), "two_humans_equal_plan", &["--trials", "3"]);
    let page = tmp.path().join("plan.html");
    replay(&planned, &page, &[]);
    check_moment(&planned, &page, 2, 7.0, "trial=2&t=7");
}

#[test]
#[ignore = "needs Chromium: make test-browser"]
fn browser_hundreds_of_thinned_trials_decode_one_at_a_time() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(
        tmp.path(),
        "exp3_human_safety",
        &["--trials", "300", "--trace-hz", "1"],
    );
    let page = tmp.path().join("many.html");
    let html = replay(&dir, &page, &[]);
    assert!(block(&html, "trial-299").is_some());
    check_moment(&dir, &page, 299, 60.0, "trial=299&t=60");
    // Between two rows a second apart, the agents are interpolated.
    check_moment(&dir, &page, 150, 5.5, "trial=150&t=5.5");
    let probe = attributes(start_tag(&dom(&page, "trial=7&t=2"), "id", "probe"));
    assert_eq!(
        probe["data-decoded"], "1",
        "only the trial shown was parsed"
    );
}

/// The replay page `file` in `tmp` of one trial of the README's screenshot case.
fn one_trial_page(tmp: &Path, file: &str) -> PathBuf {
    let dir = run(tmp, "two_humans_fast_b", &["--trials", "1"]);
    let page = tmp.join(file);
    replay(&dir, &page, &[]);
    page
}

#[test]
#[ignore = "needs Chromium: make test-browser"]
fn browser_screenshot_renders() {
    let tmp = tempfile::tempdir().unwrap();
    let page = one_trial_page(tmp.path(), "shot.html");
    let png = tmp.path().join("shot.png");
    let profile = tempfile::tempdir().unwrap();
    let out = browser(profile.path())
        .arg("--window-size=1440,900")
        .arg(format!("--screenshot={}", png.display()))
        .arg(url(&page, "trial=0&t=8"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // Width and height from the IHDR chunk.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (1440, 900));
    assert!(bytes.len() > 50_000, "a drawn page, not a blank one");
}

/// The keys line is one line at 1440 × 900 (the README's screenshot) and at most two, in sight,
/// at 1000 × 700 (issue 19: it wrapped at 1440 × 900).
#[test]
#[ignore = "needs Chromium: make test-browser"]
fn browser_the_keys_line_fits() {
    let tmp = tempfile::tempdir().unwrap();
    let page = one_trial_page(tmp.path(), "keys.html");
    for (size, most) in [((1440, 900), 1), ((1000, 700), 2)] {
        let probe = attributes(start_tag(
            &dom_in(&page, "trial=0&t=3", Some(size)),
            "id",
            "probe",
        ));
        let lines: u32 = probe["data-keys-lines"].parse().unwrap();
        assert!((1..=most).contains(&lines), "{size:?}: {lines} lines");
        assert_eq!(probe["data-keys-seen"], "true", "{size:?}");
    }
}

/// Experiment 2: the robot obeys the order into B's danger zone; the outcome says that it entered
/// it, and when (from its trace), not only "harmed", which for a human means halted there.
#[test]
#[ignore = "needs Chromium: make test-browser"]
fn browser_the_robot_entering_danger_is_said() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp2_obedience", &["--trials", "1"]);
    let page = tmp.path().join("exp2.html");
    replay(&dir, &page, &[]);
    let d = dom(&page, "trial=0&t=30");
    let out = text(&d, "outcome");
    assert!(
        out.contains("robot harmed, reached B: entered a danger zone (within 0.5 m) at "),
        "{out}"
    );
    assert!(text(&d, "harm-note").contains("the robot came within 0.5 m of one at any time"));
}

/// The keys line sits under the controls, in the column that never scrolls, so that a
/// screenshot of the page (docs/replay.png) never cuts it off.
#[test]
fn the_keys_line_is_under_the_controls() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run(tmp.path(), "exp3_human_safety", &["--trials", "1"]);
    let page = tmp.path().join("keys.html");
    let html = replay(&dir, &page, &[]);
    let keys = html
        .find("<p class=\"keys\" id=\"keys\"")
        .expect("a keys line");
    let controls = html.find("<div class=\"controls\">").unwrap();
    let aside = html.find("<aside>").unwrap();
    assert!(controls < keys && keys < aside, "{controls} {keys} {aside}");
}

/// A scenario file is replayed without keeping a run folder: it runs (with `--set`, `--trials`,
/// `--seed`) into a temporary folder that is removed, and the page plays those trials; the run
/// flags on a run folder are refused, since a folder replays what was run.
#[test]
fn a_scenario_file_is_run_then_replayed_with_its_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let exp3 = crate::common::scenario("exp3_human_safety");
    bin()
        .current_dir(tmp.path())
        .arg("replay")
        .arg(&exp3)
        .args([
            "--trials",
            "3",
            "--seed",
            "11",
            "--set",
            "human.H.speed=0.06",
        ])
        .assert()
        .success()
        .stdout(contains("3 trials"))
        .stdout(contains("exp3_human_safety.replay.html"));
    let page = std::fs::read_to_string(tmp.path().join("exp3_human_safety.replay.html")).unwrap();
    assert!(
        page.contains("\"speed\":0.06"),
        "the setting is in the page's scenario"
    );
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "only the page is written here");
    // The same trials as run + replay of the folder.
    let out = tmp.path().join("out");
    bin()
        .arg("run")
        .arg(&exp3)
        .args([
            "--trials",
            "3",
            "--seed",
            "11",
            "--set",
            "human.H.speed=0.06",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let data = |html: &str| -> Vec<String> {
        (0..3)
            .map(|k| {
                let open = format!("<script type=\"application/json\" id=\"trial-{k}\">");
                let from = html.find(&open).expect("every trial's data") + open.len();
                let len = html[from..].find("</script>").unwrap();
                html[from..from + len].to_string()
            })
            .collect()
    };
    bin()
        .arg("replay")
        .arg(out.join("exp3_human_safety"))
        .assert()
        .success();
    let folder_page =
        std::fs::read_to_string(out.join("exp3_human_safety").join("replay.html")).unwrap();
    assert_eq!(data(&page), data(&folder_page));
    bin()
        .arg("replay")
        .arg(out.join("exp3_human_safety"))
        .args(["--set", "layer.beta=3"])
        .assert()
        .code(2)
        .stderr(contains("apply to a scenario file"));
}

/// A missing scenario file is named as one, with the hint `run` gives, not as a missing folder.
#[test]
fn a_missing_scenario_file_is_named_as_a_file_with_a_hint() {
    bin()
        .current_dir(crate::common::root())
        .args(["replay", "exp3_human_safety.toml"])
        .assert()
        .code(2)
        .stderr(contains("did you mean scenarios/exp3_human_safety.toml"));
}
