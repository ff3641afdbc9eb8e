"""The package against the command line: the same scenario, seed and settings give the same
values, file for file; errors carry where they are; the GIL is released while trials run."""

import csv
import json
import math
import threading
import time

import pandas as pd
import pytest

import ethical_layer as el


def _same(cli_value: str, value) -> bool:
    """Whether a DataFrame cell holds the value of a CSV field (empty: missing)."""
    if cli_value == "":
        return value is None or (isinstance(value, float) and math.isnan(value))
    if isinstance(value, bool):
        return cli_value == ("true" if value else "false")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            return float(cli_value) == float(value)
        except ValueError:
            return False
    return cli_value == str(value)


def assert_frame_is_file(df: pd.DataFrame, path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(df.columns) == header, path
    assert len(df) == len(body), path
    values = df.astype(object).values.tolist()
    for i, (row, got) in enumerate(zip(body, values)):
        for col, a, b in zip(header, row, got):
            assert _same(a, b), f"{path.name} row {i + 2} {col}: file {a!r}, frame {b!r}"


@pytest.mark.parametrize(
    "name,settings",
    [
        ("exp3_human_safety", {"human.H.speed": 0.05}),
        ("two_humans_fast_b", {}),
        ("two_humans_equal_plan", {"layer.beta": 12}),
    ],
)
def test_run_frames_hold_the_values_of_the_cli_files(cli, scenario_path, tmp_path, name, settings):
    args = ["run", scenario_path(name), "--trials", 4, "--seed", 11, "--out", tmp_path / "cli", "--quiet"]
    for k, v in settings.items():
        args += ["--set", f"{k}={v}"]
    cli(*args)
    r = el.run(scenario_path(name), trials=4, seed=11, set=settings, traces=True)
    folder = tmp_path / "cli" / name
    assert_frame_is_file(r.summary, folder / "summary.csv")
    assert_frame_is_file(r.dq, folder / "dq.csv")
    assert_frame_is_file(r.alternatives, folder / "alternatives.csv")
    assert_frame_is_file(r.traces, folder / "traces.csv")
    assert r.summary["trial"].nunique() == 4
    assert r.manifest["seed"] == 11


def test_a_kept_run_folder_is_byte_for_byte_the_cli_one(cli, scenario_path, tmp_path):
    cli("run", scenario_path("exp1_self_preservation"), "--trials", 3, "--out", tmp_path / "cli", "--quiet")
    r = el.run(scenario_path("exp1_self_preservation"), trials=3, out=tmp_path / "py", traces=True)
    assert r.folder == tmp_path / "py" / "exp1_self_preservation"
    for f in ["summary.csv", "dq.csv", "alternatives.csv", "traces.csv", "scenario.toml"]:
        assert (r.folder / f).read_bytes() == (tmp_path / "cli" / "exp1_self_preservation" / f).read_bytes(), f


def test_a_summaries_only_run_is_the_cli_one(cli, scenario_path, tmp_path):
    cli("run", scenario_path("two_humans_equal"), "--trials", 5, "--traces", "none", "--out", tmp_path, "--quiet")
    r = el.run(scenario_path("two_humans_equal"), trials=5)
    assert r.dq is None and r.traces is None
    assert_frame_is_file(r.summary, tmp_path / "two_humans_equal" / "summary.csv")
    assert "speed_factor" in r.summary.columns
    assert any(f["name"] == "summary" for f in r.schema["resources"]) if "resources" in r.schema else r.schema


def test_the_thread_count_changes_nothing(scenario_path):
    a = el.run(scenario_path("two_humans_fast_a"), trials=6, threads=1, traces=True)
    b = el.run(scenario_path("two_humans_fast_a"), trials=6, threads=2, traces=True)
    pd.testing.assert_frame_equal(a.summary, b.summary)
    pd.testing.assert_frame_equal(a.dq, b.dq)


def test_settings_are_readable_and_validated_as_set_is(scenario_path):
    s = el.load(scenario_path("exp3_human_safety"))
    assert s.name == "exp3_human_safety"
    assert s["human.H.speed"] == pytest.approx(0.03)
    s.set("human.H.speed", 0.05)
    assert s["human.H.speed"] == 0.05
    assert s.settings == ["human.H.speed=0.05"]
    with pytest.raises(el.ScenarioError) as e:
        s.set("human.H.speed", -1)
    assert e.value.key == "human.H.speed"
    assert str(scenario_path("exp3_human_safety")) in e.value.file
    assert "> 0" in e.value.message
    assert s["human.H.speed"] == 0.05, "a rejected setting leaves the scenario as it was"
    with pytest.raises(el.ScenarioError) as e:
        s.set("human.Nobody.speed", 1)
    assert e.value.key == "human.Nobody.speed"
    assert "no human named `Nobody`" in str(e.value)


def test_a_rule_set_parameter_is_set_and_validated_as_set_is(scenario_path):
    s = el.load(scenario_path("exp2_obedience"))
    assert s["layer.params.obey_when_safe"] is False
    s.set("layer.params.obey_when_safe", True)
    assert s["layer.params.obey_when_safe"] is True
    assert s.settings == ["layer.params.obey_when_safe=true"]
    with pytest.raises(el.ScenarioError) as e:
        s.set("layer.params.obey_when_safe", 1)
    assert e.value.key == "layer.params.obey_when_safe"
    assert "expected a boolean" in e.value.message
    with pytest.raises(el.ScenarioError) as e:
        s.set("layer.params.obey_whn_safe", True)
    assert "did you mean `obey_when_safe`" in e.value.message
    assert s["layer.params.obey_when_safe"] is True, "a rejected setting leaves the scenario as it was"


def test_a_bad_file_names_its_line_column_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'name = "bad"\ndescription = ""\n[[location]]\nname = "A"\n[robot]\ngoal = "A"\nspeed = "fast"\n'
    )
    with pytest.raises(el.ScenarioError) as e:
        el.load(bad)
    assert (e.value.file, e.value.line, e.value.column) == (str(bad), 7, 9)
    assert e.value.key == "robot.speed"
    assert isinstance(e.value, el.Error)


def test_check_verdicts_are_the_cli_report(cli, scenario_path):
    out = cli("check", scenario_path("exp3_human_safety"), scenario_path("two_humans_equal"),
              "--trials", 60, "--format", "json", check=False)
    cli_report = json.loads(out.stdout)
    r = el.check([scenario_path("exp3_human_safety"), scenario_path("two_humans_equal")], trials=60)
    assert r.report == cli_report
    assert r.exit_code == out.returncode
    assert len(r.verdicts) == sum(len(s["expectations"]) for s in cli_report["scenarios"])
    assert set(r.verdicts["status"]) <= {"pass", "fail", "undecided"}


def test_sweep_is_one_row_per_cell_as_the_cli_writes(cli, scenario_path, tmp_path):
    out = tmp_path / "cli.csv"
    cli("sweep", scenario_path("exp3_human_safety"), "--set", "human.H.speed=0.02,0.04,0.06",
        "--set", "layer.beta=5,10", "--trials", 10, "--out", out, "--quiet")
    df = el.sweep(scenario_path("exp3_human_safety"),
                  set={"human.H.speed": [0.02, 0.04, 0.06], "layer.beta": [5, 10]}, trials=10)
    assert len(df) == 6
    assert_frame_is_file(df, out)


def test_decide_answers_what_the_decide_server_answers(cli, scenario_path):
    lines = [
        {"t": 0.0, "robot": {"x": 0.4, "y": 1.6, "heading": 0.0},
         "humans": [{"name": "H", "x": 0.4, "y": 0.8, "heading": 0.0}], "goal": "B"},
        {"t": 1.0, "robot": {"x": 0.5, "y": 1.55, "heading": -0.3},
         "humans": [{"name": "H", "x": 0.43, "y": 0.8, "heading": 0.0}], "goal": "B"},
    ]
    text = "".join(json.dumps(l) + "\n" for l in lines)
    served = cli("decide", "--scenario", scenario_path("exp3_human_safety"), input=text).stdout.splitlines()
    layer = el.Layer(scenario_path("exp3_human_safety"))
    got = [layer.decide(l) for l in lines]
    assert got == [json.loads(s) for s in served]
    assert got[1]["enforce"] is not None and got[1]["law"] == "law1"


def test_a_bad_observation_raises_naming_its_field(scenario_path):
    layer = el.Layer(scenario_path("exp3_human_safety"))
    with pytest.raises(el.ObservationError) as e:
        layer.decide({"t": 0.0, "robot": {"x": 0.4, "y": 1.6, "heading": 0.0},
                      "humans": [{"name": "H", "x": "far", "y": 0.8, "heading": 0.0}]})
    assert e.value.field == "humans[0].x"
    assert "finite number" in e.value.message


def test_limits_and_flags_raise_the_librarys_errors(scenario_path):
    with pytest.raises(el.Error, match="--trials must be at least 1"):
        el.run(scenario_path("exp1_self_preservation"), trials=0)
    with pytest.raises(el.Error) as e:
        el.check(scenario_path("exp1_self_preservation"), confidence=1.5)
    assert e.value.flag == "--confidence"


def test_the_gil_is_released_while_trials_run(scenario_path):
    beats = 0
    done = threading.Event()

    def work():
        el.check(scenario_path("two_humans_equal"), trials=1500, threads=1, progress=False)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        beats += 1
        time.sleep(0.01)
    t.join()
    elapsed = time.perf_counter() - start
    assert elapsed > 0.3, "the batch is long enough to tell"
    # Held for the whole batch, the GIL would let this thread beat once or twice at most.
    assert beats >= 10, (beats, elapsed)


def test_the_native_counter_counts_every_trial_of_run_sweep_and_check(scenario_path, tmp_path):
    from ethical_layer import _native

    sc = el.load(scenario_path("exp3_human_safety"))
    p = _native.Progress()
    assert (p.done, p.total) == (0, None)
    _native.run(sc._s, str(tmp_path / "run"), 7, None, 1, [], False, p)
    assert (p.done, p.total) == (7, 7)
    p = _native.Progress()
    _native.sweep(str(scenario_path("exp3_human_safety")), ["human.H.speed=0.03,0.05,0.07"],
                  str(tmp_path / "sweep.csv"), 5, None, 1, p)
    assert (p.done, p.total) == (15, 15)
    p = _native.Progress()
    _native.check([sc._s], 9, None, 1, None, p)
    # With a trial count given, check runs that many and no more: its total is the most.
    assert (p.done, p.total) == (9, 9)


@pytest.mark.parametrize("what", ["run", "sweep", "check"])
def test_a_tqdm_bar_follows_run_sweep_and_check(scenario_path, capsys, what):
    pytest.importorskip("tqdm")
    path = scenario_path("exp3_human_safety")
    if what == "run":
        el.run(path, trials=12, threads=1, progress=True)
        total = 12
    elif what == "sweep":
        el.sweep(path, set={"human.H.speed": [0.03, 0.05]}, trials=6, threads=1, progress=True)
        total = 12
    else:
        el.check(path, trials=12, threads=1, progress=True)
        total = 12
    err = capsys.readouterr().err
    assert f"{total}/{total}" in err, err
    assert what in err, err
    # Not asked for and small: no bar.
    el.run(path, trials=3, threads=1)
    assert "trial" not in capsys.readouterr().err
