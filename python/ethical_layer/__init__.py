"""The Ethical Layer of Vanderelst & Winfield, from Python.

A thin face over the Rust library ``ethical-layer`` (no second implementation): scenarios load
and take settings through the validation ``--set`` goes through, runs write their run folders
with the library's own writers and come back as pandas DataFrames read from those very files,
``check`` and ``sweep`` are the library's, and ``Layer.decide`` answers the ``decide``
protocol's objects in-process. The GIL is released while trials run. See docs/python.md.

>>> import ethical_layer as el
>>> r = el.run("scenarios/exp3_human_safety.toml", trials=20)
>>> r.summary.groupby("agent").outcome.value_counts()
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import threading
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

from . import _native
from ._native import Error, ObservationError, ScenarioError

__all__ = [
    "Error",
    "ScenarioError",
    "ObservationError",
    "Scenario",
    "Run",
    "CheckResult",
    "Layer",
    "RuleSet",
    "load",
    "register_rules",
    "run",
    "check",
    "sweep",
    "__version__",
]

__version__ = _native.VERSION

PathLike = Union[str, "os.PathLike[str]"]


def _settings(set: Optional[Mapping[str, Any]]) -> list:
    if not set:
        return []
    if not isinstance(set, Mapping):
        raise TypeError("set: expected a mapping of key paths to values, e.g. {'layer.beta': 10}")
    out = []
    for key, value in set.items():
        if isinstance(value, tuple):
            value = list(value)
        out.append((str(key), json.dumps(value, allow_nan=False)))
    return out


class Scenario:
    """A validated scenario: a file with settings applied, each through ``--set``'s validation.

    ``scenario["human.H.speed"]`` (or ``scenario.get(...)``) reads any key of the resolved
    scenario (every default filled in, in the file's units); ``scenario.set(key, value)`` changes
    it, raising :class:`ScenarioError` (with ``file``, ``line``, ``column``, ``key``) and leaving
    the scenario unchanged when the value does not validate.
    """

    __slots__ = ("_s",)

    def __init__(self, native: "_native.Scenario"):
        self._s = native

    @property
    def name(self) -> str:
        return self._s.name

    @property
    def path(self) -> Path:
        return Path(self._s.path)

    @property
    def description(self) -> str:
        return self._s.description

    @property
    def settings(self) -> list:
        """The settings applied, as ``KEY=VALUE`` strings, in order."""
        return list(self._s.settings)

    @property
    def agents(self) -> list:
        """The agents' names, robot first."""
        return list(self._s.agents)

    @property
    def locations(self) -> list:
        """The locations' names, in file order."""
        return list(self._s.locations)

    @property
    def arena_size(self) -> tuple:
        """The arena's (width, height), metres."""
        return tuple(self._s.arena_size)

    def get(self, key: str) -> Any:
        """The value at a key path of the resolved scenario (``layer.beta``, ``human.H.speed``)."""
        return json.loads(self._s._get(key))

    __getitem__ = get

    def set(self, key: str, value: Any) -> "Scenario":
        """Sets ``key`` to ``value`` as ``--set key=value`` would; returns the scenario."""
        self._s._set(str(key), json.dumps(list(value) if isinstance(value, tuple) else value,
                                          allow_nan=False))
        return self

    def with_settings(self, set: Mapping[str, Any]) -> "Scenario":
        """A copy with more settings applied."""
        return Scenario(_native.with_settings(self._s, _settings(set)))

    def copy(self) -> "Scenario":
        return Scenario(_native.with_settings(self._s, []))

    def to_dict(self) -> dict:
        """The resolved scenario as nested dicts (the run folder's ``scenario.toml``)."""
        return json.loads(self._s._json())

    def toml(self) -> str:
        """The resolved scenario as TOML text."""
        return self._s.toml()

    def __repr__(self) -> str:
        return repr(self._s)


def load(path: PathLike, set: Optional[Mapping[str, Any]] = None) -> Scenario:
    """Loads and validates a scenario file, then applies ``set`` (key path -> value)."""
    return Scenario(_native.load(os.fspath(path), _settings(set)))


def _scenario(scenario: Union[Scenario, PathLike], set: Optional[Mapping[str, Any]]) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario.with_settings(set) if set else scenario
    return load(scenario, set)


def _read_csv(path: Path):
    import pandas as pd

    # The values must parse to the very floats the file's shortest representations name: pandas
    # 3 does so by default; before it, the C parser's default may be off in the last bit.
    kw = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    return pd.read_csv(path, low_memory=False, **kw)


class Run:
    """A run's outputs: ``summary`` (and ``dq``, ``alternatives``, ``traces`` when traces were
    asked for) as DataFrames with the values of the CSV files ``ethical-layer run`` writes for the same
    arguments, ``manifest`` and ``schema`` (the columns' types and units) as dicts, and ``folder`` when the run folder was kept."""

    def __init__(self, scenario: Scenario, folder: Path, traces: bool, keep: bool):
        self.scenario = scenario
        self.folder: Optional[Path] = folder if keep else None
        self.summary = _read_csv(folder / "summary.csv")
        self.dq = _read_csv(folder / "dq.csv") if traces else None
        self.alternatives = _read_csv(folder / "alternatives.csv") if traces else None
        self.traces = _read_csv(folder / "traces.csv") if traces else None
        with open(folder / "schema.json", encoding="utf-8") as f:
            self.schema = json.load(f)
        with open(folder / "manifest.json", encoding="utf-8") as f:
            self.manifest = json.load(f)

    def rates(self) -> "Any":
        """Each agent's outcomes as fractions of the trials (a DataFrame, agents as rows)."""
        t = self.summary.groupby("agent", sort=False)["outcome"].value_counts(normalize=True)
        return t.unstack(fill_value=0.0)

    def __repr__(self) -> str:
        n = self.summary["trial"].nunique() if len(self.summary) else 0
        return f"Run({self.scenario.name!r}, trials={n})"


def _tqdm():
    """tqdm's bar class (the notebook one where it applies), None where tqdm is not installed."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm


def _with_progress(work, total: Optional[int], progress: Optional[bool], label: str):
    """Runs ``work(counter)``, which releases the GIL and counts its trials on the native
    ``Progress`` it is given. With a bar wanted and tqdm installed, it runs in a thread while a
    bar follows the count: always with ``progress=True``, never with ``False``, and by default
    once the work is known to be 2,000 trials or more. ``total`` is the caller's estimate; the
    count's own total, set when the work starts, replaces it."""
    counter = _native.Progress()
    tqdm = None if progress is False else _tqdm()
    if tqdm is None:
        return work(counter)
    box: dict = {}

    def target():
        try:
            box["value"] = work(counter)
        except BaseException as e:  # handed back to the caller below
            box["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    bar, shown = None, 0
    try:
        while True:
            t.join(0.2)
            alive = t.is_alive()
            known = counter.total if counter.total is not None else total
            if bar is None and (progress or (known is not None and known >= 2000)):
                bar = tqdm(total=known, desc=label, unit="trial")
            if bar is not None:
                if known is not None and bar.total != known:
                    bar.total = known
                    bar.refresh()
                done = counter.done
                if done > shown:
                    bar.update(done - shown)
                    shown = done
            if not alive:
                break
    finally:
        if bar is not None:
            bar.close()
    if "error" in box:
        raise box["error"]
    return box["value"]


def _command_line(what: str, **kw) -> list:
    return ["python", f"ethical_layer.{what}"] + [f"{k}={v!r}" for k, v in kw.items() if v is not None]


def run(
    scenario: Union[Scenario, PathLike],
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    set: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    traces: bool = False,
    out: Optional[PathLike] = None,
    rules: Any = None,
    progress: Optional[bool] = None,
) -> Run:
    """Runs a scenario as ``ethical-layer run`` does and returns its outputs as DataFrames.

    ``trials``, ``seed``, ``set`` and ``threads`` are ``--trials``, ``--seed``, ``--set`` and
    ``--threads``; ``traces=True`` also reads ``traces.csv``. With ``out`` the run folder
    ``out/<name>/`` is written and kept (under the rules ``run --out`` follows: it never writes
    over a folder it did not write); without it, a temporary folder is used and removed.
    ``traces=False`` (the default) is the summaries-only run, ``run --traces none``: ``summary``
    alone, ``dq`` and ``alternatives`` None. ``rules``, a rule set written in Python, is
    registered and selected (``layer.rules``). ``progress`` shows a tqdm bar (default: for
    runs of 2,000 trials or more, where tqdm is installed).
    """
    set = _with_rules(set, rules)
    sc = _scenario(scenario, set)
    cl = _command_line("run", path=str(sc.path), trials=trials, seed=seed, set=set, threads=threads)
    tmp = None if out is not None else tempfile.mkdtemp(prefix="ethical-layer-")
    try:
        dest = os.fspath(out) if out is not None else tmp
        total = trials if trials is not None else int(json.loads(sc._s._get("run.trials")))
        folder = _with_progress(
            lambda counter: _native.run(sc._s, dest, trials, seed, threads or 0, cl, traces, counter),
            total,
            progress,
            "run",
        )
        return Run(sc, Path(folder), traces, keep=out is not None)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


class CheckResult:
    """A check's verdicts: ``verdicts`` (one row per expectation), ``report`` (the JSON report
    ``check --format json`` writes, as a dict), ``passed`` and ``exit_code`` (what ``check``
    would exit with)."""

    def __init__(self, report: dict):
        import pandas as pd

        self.report = report
        rows = []
        for s in report["scenarios"]:
            for m in s["expectations"]:
                rows.append(
                    {
                        "scenario": s["name"],
                        "seed": s["seed"],
                        "expectation": m["name"],
                        "range_lo": m["range"][0],
                        "range_hi": m["range"][1],
                        "count": m["count"],
                        "trials": m["trials"],
                        "rate": m["rate"],
                        "interval_lo": m["interval"][0],
                        "interval_hi": m["interval"][1],
                        "confidence": m["confidence"],
                        "status": m["status"],
                    }
                )
        self.verdicts = pd.DataFrame(rows)
        self.totals = report["totals"]
        self.exit_code = report["exit_code"]
        self.passed = self.exit_code == 0

    def __repr__(self) -> str:
        t = self.totals
        return f"CheckResult(passed={t['passed']}, failed={t['failed']}, undecided={t['undecided']})"


def check(
    scenarios: Union[Scenario, PathLike, Sequence[Union[Scenario, PathLike]]],
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    set: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    confidence: Optional[float] = None,
    rules: Any = None,
    progress: Optional[bool] = None,
) -> CheckResult:
    """Runs the scenarios (outcomes only) and tests their expectations, as ``ethical-layer
    check`` does; a folder stands for its ``*.toml`` files. ``rules``, a rule set written in
    Python (see :class:`RuleSet`), replaces each scenario's own. ``progress`` shows a tqdm bar
    (default: for long checks, where tqdm is installed)."""
    if isinstance(scenarios, (str, os.PathLike, Scenario)):
        scenarios = [scenarios]
    expanded: list = []
    for s in scenarios:
        if not isinstance(s, Scenario) and Path(s).is_dir():
            expanded.extend(sorted(Path(s).glob("*.toml")))
        else:
            expanded.append(s)
    set = _with_rules(set, rules)
    natives = [_scenario(s, set)._s for s in expanded]
    total = sum(trials if trials is not None else int(json.loads(n._get("run.trials"))) for n in natives)
    report = _with_progress(
        lambda counter: _native.check(natives, trials, seed, threads or 0, confidence, counter),
        total,
        progress,
        "check",
    )
    return CheckResult(json.loads(report))


def _toml_inline(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return json.dumps(v, allow_nan=False)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_inline(x) for x in v) + "]"
    raise TypeError(f"sweep value {v!r}: expected a number, a string, a boolean or a list of them")


def sweep(
    path: PathLike,
    set: Optional[Mapping[str, Union[Iterable[Any], str]]] = None,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    out: Optional[PathLike] = None,
    rules: Any = None,
    progress: Optional[bool] = None,
):
    """Runs a sweep as ``ethical-layer sweep`` does and returns its CSV as a DataFrame, one row
    per cell. ``set`` maps key paths to their values (a list, or a range ``"0.02:0.06:0.01"``).
    ``path`` is a scenario or a sweep file; with ``out`` the CSV is kept there. ``progress``
    shows a tqdm bar (default: for sweeps of 2,000 trials or more, where tqdm is installed)."""
    sets = []
    if rules is not None:
        sets.append(f"layer.rules={register_rules(rules)}")
    for key, values in (set or {}).items():
        if isinstance(values, str):
            sets.append(f"{key}={values}")
        else:
            sets.append(f"{key}=" + ",".join(_toml_inline(v) for v in values))
    tmp = None if out is not None else tempfile.mkdtemp(prefix="ethical-layer-sweep-")
    try:
        dest = os.fspath(out) if out is not None else os.path.join(tmp, "sweep.csv")
        _with_progress(
            lambda counter: _native.sweep(os.fspath(path), sets, dest, trials, seed, threads or 0, counter),
            None,
            progress,
            "sweep",
        )
        return _read_csv(Path(dest))
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


class Layer:
    """The Ethical Layer in-process: ``decide(observation)`` takes the ``decide`` protocol's
    observation object (a dict: ``t``, ``robot``, ``humans``, optionally ``command``, ``goal``,
    ``trial``, ``cycle``; docs/decide.md) and returns its decision object as a dict. The layer
    remembers the humans between calls, as a ``decide`` session does; a bad observation raises
    :class:`ObservationError` naming the field and changes nothing."""

    def __init__(self, scenario: Union[Scenario, PathLike], set: Optional[Mapping[str, Any]] = None,
                 rules: Any = None):
        self.scenario = _scenario(scenario, _with_rules(set, rules))
        self._session = _native.Session(self.scenario._s)

    def decide(self, observation: Mapping[str, Any]) -> dict:
        return json.loads(self.decide_json(json.dumps(observation)))

    def decide_json(self, line: str) -> str:
        """:meth:`decide` on JSON text (one protocol line), answering JSON text."""
        return self._session.decide(line)


class RuleSet:
    """A base for rule sets written in Python: as it stands, the paper's rule (``asimov`` at its
    default parameters, MODEL.md §5.5) written over again in Python; subclass it, set ``name``
    and override what differs. The layer calls the methods of the library's ``RuleSet`` trait:

    - ``q_t(values, command)``: the total of one predicted outcome, a number; ``values`` is a
      dict with ``q_e``, ``q_humans``, ``q_h`` and ``humans_in_danger``, ``command`` the
      location index of the order in force or None;
    - ``choose(alternatives, context)``: a mapping with ``dq``, ``best`` and ``enforced`` (an
      index or None); each alternative is a dict with its ``label``, target ``x`` and ``y``,
      ``kind`` and ``location``, ``robot_final``, ``humans_final`` and its values with ``q_t``;
      ``context`` has ``command``, ``goal``, ``dq_threshold``, ``danger_q`` and ``controller``
      (the controller's own action, scored like the alternatives);
    - ``law(alternatives, choice, context)``: "law1", "law2", "law3" or "none";
    - ``uses_threshold``: whether it enforces on Δq above the threshold (justifications then
      quote it).

    Register one with :func:`register_rules` (or pass it as ``rules=`` to ``run``, ``check``,
    ``sweep``, ``Layer`` and the env, which registers it). An exception raised in a method ends
    the run and is raised by the call that ran it.
    """

    name = "python"
    uses_threshold = True

    def q_t(self, values, command):
        # Equation 1: with no order and no human in danger the robot's own value counts too.
        if command is None and values["humans_in_danger"] == 0:
            return values["q_e"] + values["q_h"]
        return values["q_h"]

    def choose(self, alternatives, context):
        dq, best, enforced = _native.first_best_choice(
            [a["q_t"] for a in alternatives], context["dq_threshold"]
        )
        return {"dq": dq, "best": best, "enforced": enforced}

    def law(self, alternatives, choice, context):
        danger = any(a["humans_in_danger"] > 0 for a in alternatives)
        command = context["command"] is not None
        if choice["enforced"] is not None:
            return "law1" if danger or command else "law3"
        return "law2" if command else "none"


_registered: dict = {}


def register_rules(rules: Any) -> str:
    """Registers a rule set written in Python (an instance with the methods of :class:`RuleSet`)
    in the library's registry under its ``name``, for this session; a scenario then selects it
    with ``set={"layer.rules": name}`` in ``run``, ``check``, ``sweep``, ``Layer`` and the env.
    Registering the same object again is a no-op; another one under a taken name is an error.
    Returns the name."""
    name = getattr(rules, "name", None)
    if name in _registered:
        if _registered[name] is rules:
            return name
        raise ValueError(f"rule set `{name}` is already registered (by another object)")
    name = _native.register_rules(rules)
    _registered[name] = rules
    return name


def _with_rules(set: Optional[Mapping[str, Any]], rules: Any) -> Optional[Mapping[str, Any]]:
    if rules is None:
        return set
    return {**(set or {}), "layer.rules": register_rules(rules)}
