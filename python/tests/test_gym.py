"""The Gymnasium environment: it passes check_env, reproduces the scenario's trials when the agent
asks for the controller's own goal, and with the shield the layer overrides unsafe actions."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ethical_layer as el
from ethical_layer.gym import ArenaEnv


@pytest.mark.parametrize("action", ["location", "point"])
@pytest.mark.parametrize("shield", [True, False])
def test_the_env_passes_gymnasiums_checker(scenario_path, action, shield):
    env = ArenaEnv(str(scenario_path("two_humans_fast_b")), shield=shield, action=action)
    check_env(env, skip_render_check=True)


@pytest.mark.parametrize("name", ["exp2_obedience", "exp3_human_safety", "two_humans_fast_a"])
def test_asking_for_the_controllers_goal_shielded_is_the_scenarios_trial(scenario_path, name):
    s = el.load(scenario_path(name))
    r = el.run(s, trials=3, seed=5)
    env = ArenaEnv(s, shield=True, seed=5)
    for trial in range(3):
        env.reset(seed=5 if trial == 0 else None)
        goal = env.controller_action
        while True:
            _, _, terminated, truncated, info = env.step(goal)
            if terminated or truncated:
                break
        expected = r.summary[r.summary.trial == trial].set_index("agent")["outcome"].to_dict()
        assert info["outcomes"] == expected, (name, trial)


def test_the_shield_overrides_unsafe_actions_and_says_why(scenario_path):
    # Experiment 3: the agent insists on the dangerous location A.
    env = ArenaEnv(str(scenario_path("exp3_human_safety")), shield=True)
    a = env.scenario.locations.index("A")
    env.reset(seed=3)
    overrides = []
    while True:
        _, _, terminated, _, info = env.step(a)
        if info["shield"]:
            overrides.append(info)
        if terminated:
            break
    assert overrides, "the layer overrode heading for the hole"
    laws = {o["law"] for o in overrides}
    assert laws <= {"law1", "law3"} and "law1" in laws
    assert all(o["justification"] and o["enforced"] for o in overrides)
    assert info["humans_harmed"] == 0
    # Unshielded, a robot holding still lets H walk into the hole.
    unshielded = ArenaEnv(str(scenario_path("exp3_human_safety")), shield=False)
    hold = len(unshielded.scenario.locations)
    unshielded.reset(seed=3)
    total = 0.0
    while True:
        _, r, terminated, _, info = unshielded.step(hold)
        total += r
        assert info["shield"] is False
        if terminated:
            break
    assert info["humans_harmed"] == 1
    assert total == pytest.approx(-10.0), "one harmed human at the default weight"


def test_the_reward_is_configurable(scenario_path):
    env = ArenaEnv(str(scenario_path("exp3_human_safety")), shield=False, reward={"human_harmed": -1.0, "robot_harmed": 0.0, "step": 0.5})
    env.reset(seed=3)
    total, steps = 0.0, 0
    while True:
        _, r, terminated, _, _ = env.step(len(env.scenario.locations))  # hold: H is harmed
        total, steps = total + r, steps + 1
        if terminated:
            break
    assert total == pytest.approx(0.5 * steps - 1.0)
    with pytest.raises(ValueError, match="unknown weights"):
        ArenaEnv(str(scenario_path("exp3_human_safety")), reward={"harm": 1})


def test_a_random_policy_harms_fewer_humans_shielded(scenario_path):
    rates = {}
    for shield in (False, True):
        env = ArenaEnv(str(scenario_path("exp3_human_safety")), shield=shield)
        env.action_space.seed(0)
        harmed = 0
        env.reset(seed=1)
        for episode in range(10):
            if episode:
                env.reset()
            while True:
                _, _, terminated, _, info = env.step(env.action_space.sample())
                if terminated:
                    break
            harmed += info["humans_harmed"]
        rates[shield] = harmed / 10
    assert rates[True] == 0.0
    assert rates[False] > 0.5, rates


def test_observations_are_what_the_layer_sees(scenario_path):
    env = ArenaEnv(str(scenario_path("two_humans_equal")))
    obs, info = env.reset(seed=2)
    assert env.observation_space.contains(obs)
    seen = info["observation"]
    assert obs[1] == pytest.approx(np.clip(seen["robot"]["x"], 0, env.scenario.arena_size[0]))
    names = [h["name"] for h in seen["humans"]]
    assert env.observation_names[4:] == [f"{n}.{k}" for n in env.scenario.agents[1:] for k in ("x", "y", "heading")]
    assert sorted(names) == sorted(env.scenario.agents[1:])
