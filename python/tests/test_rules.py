"""Rule sets written in Python: the paper's rule written again in Python checks as the built-in
one does, a different rule changes outcomes, and an exception in one is raised by the call."""

import pytest

import ethical_layer as el
from ethical_layer.gym import ArenaEnv


class Selfish(el.RuleSet):
    """The robot's own safety, nothing else: it never leaves its route to save a human."""

    name = "selfish"

    def q_t(self, values, command):
        return values["q_e"]

    def law(self, alternatives, choice, context):
        return "law3" if choice["enforced"] is not None else "none"


class Bystander(el.RuleSet):
    """Never overrides the controller."""

    name = "bystander"

    def choose(self, alternatives, context):
        choice = super().choose(alternatives, context)
        return {**choice, "enforced": None}


PAPER = el.RuleSet()


class Broken(el.RuleSet):
    name = "broken"

    def choose(self, alternatives, context):
        raise RuntimeError("no choice today")


@pytest.mark.parametrize("name", ["exp3_human_safety", "two_humans_fast_b", "exp2_obedience"])
def test_the_paper_rule_in_python_checks_as_the_built_in_one(scenario_path, name):
    native = el.check(scenario_path(name), trials=12)
    py = el.check(scenario_path(name), trials=12, rules=PAPER)
    # The report records the setting that swapped the rule set in; everything else is the same.
    assert py.report.pop("settings") == ["layer.rules=python"]
    assert native.report.pop("settings") == []
    assert py.report == native.report


def test_a_python_rule_set_runs_through_run_and_sweep(scenario_path):
    native = el.run(scenario_path("two_humans_fast_b"), trials=6, traces=True)
    py = el.run(scenario_path("two_humans_fast_b"), trials=6, traces=True, rules=PAPER)
    assert py.summary.equals(native.summary)
    assert py.dq.drop(columns=["justification"]).equals(native.dq.drop(columns=["justification"]))
    assert el.load(scenario_path("exp3_human_safety"), set={"layer.rules": "python"})["layer.rules"] == "python"
    a = el.sweep(scenario_path("exp3_human_safety"), set={"human.H.speed": [0.03, 0.05]}, trials=8)
    b = el.sweep(scenario_path("exp3_human_safety"), set={"human.H.speed": [0.03, 0.05]}, trials=8, rules=PAPER)
    assert len(b) == 2
    assert list(b["layer.rules"]) == ["python", "python"]
    assert b["H.harmed"].tolist() == a["H.harmed"].tolist()


def test_a_python_rule_set_changes_the_outcomes_through_check(scenario_path):
    r = el.check(scenario_path("exp3_human_safety"), trials=10, rules=Selfish())
    assert not r.passed
    failed = r.verdicts[r.verdicts.status == "fail"]
    assert len(failed) > 0, r.verdicts


def test_an_exception_in_a_rule_set_is_raised_by_the_call(scenario_path):
    with pytest.raises(RuntimeError, match="no choice today"):
        el.check(scenario_path("exp3_human_safety"), trials=5, rules=Broken())
    with pytest.raises(TypeError, match="has no method"):
        el.check(scenario_path("exp3_human_safety"), trials=5, rules=object.__new__(type("X", (), {"name": "x"})))


def test_a_python_rule_set_shields_the_env(scenario_path):
    harmed = {}
    for rules in (PAPER, Bystander()):
        env = ArenaEnv(str(scenario_path("exp3_human_safety")), rules=rules)
        hold = len(env.scenario.locations)
        env.reset(seed=3)
        while True:
            _, _, terminated, _, info = env.step(hold)
            if terminated:
                break
        harmed[rules.name] = info["humans_harmed"]
    assert harmed == {"python": 0, "bystander": 1}, "a layer that never overrides lets H walk into the hole"
