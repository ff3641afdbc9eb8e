"""The Ethical Layer as a safety shield for a learning agent: a Gymnasium environment.

``ArenaEnv(scenario, shield=True)`` runs one trial of a scenario per episode, one layer cycle
(1 s of the 30 Hz world) per step. The agent's action is the robot's target until the next
cycle: a location (``action="location"``, ``Discrete(len(locations) + 1)``, the last action
holding still) or a point of the arena
(``action="point"``, a ``Box`` of (x, y) in metres). The observation is what the layer sees: the
tracker's noisy poses, flat (see :attr:`ArenaEnv.observation_names`). With ``shield=True`` the
Ethical Layer decides on that observation before the action is carried out, and when it enforces
an alternative (Δq above the threshold, MODEL.md §5.5) its target replaces the agent's, as it
replaces the robot controller's own in the paper: the safety shield of Alshiekh et al. (2018).
``info["shield"]`` says whether it overrode the action this step, and ``info`` carries the
layer's law, justification, Δq and enforced alternative.

The reward is computed from the outcomes of MODEL.md §6 as they stand after each step, and is a
weighted sum of their changes, so an episode's rewards add up to the weights times its final
outcome counts (see :data:`DEFAULT_REWARD`); pass ``reward={...}`` to change weights, or a
callable ``reward(before, after, info) -> float`` on the outcome dicts.

Determinism: episode k after ``reset(seed=s)`` is trial k of the scenario with seed s, the very
draws ``ethical-layer run --seed s`` makes for trial k; ``reset()`` without a seed goes on to the
next trial. An agent that always asks for the controller's own goal, shielded, reproduces the
scenario's trials exactly.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import Scenario, _native, _scenario, _with_rules

__all__ = ["ArenaEnv", "DEFAULT_REWARD"]

#: Reward weights: each counts a change in the outcomes since the last step.
#: ``human_harmed`` per human newly harmed; ``robot_harmed`` when the robot comes within the
#: collision distance of danger; ``goal_reached`` when the robot ends halted at its goal (the
#: command, if one was given) and ``goal_left`` when it leaves it again; ``step`` every step;
#: ``override`` every step in which the shield overrode the action.
DEFAULT_REWARD = {
    "human_harmed": -10.0,
    "robot_harmed": -5.0,
    "goal_reached": 1.0,
    "goal_left": -1.0,
    "step": 0.0,
    "override": 0.0,
}


def _counts(outcomes, goal_name: Optional[str]) -> dict:
    humans = [o for o in outcomes if o[1] == "human"]
    robot = outcomes[0]
    return {
        "humans_harmed": sum(1 for o in humans if o[2] == "harmed"),
        "robot_harmed": int(robot[2] == "harmed"),
        "robot_at_goal": int(goal_name is not None and robot[2] == "reached" and robot[3] == goal_name),
        "outcomes": {o[0]: o[2] for o in outcomes},
    }


def _target(t) -> Any:
    kind, loc, point = t
    return {"kind": kind, "location": loc, "point": point}


class ArenaEnv(gym.Env):
    """A Gymnasium environment of one scenario, optionally shielded by the Ethical Layer."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        scenario: Union[Scenario, str],
        shield: bool = True,
        action: str = "location",
        reward: Union[Mapping[str, float], Callable[..., float], None] = None,
        seed: Optional[int] = None,
        rules: Any = None,
        set: Optional[Mapping[str, Any]] = None,
    ):
        super().__init__()
        self.scenario = _scenario(scenario, _with_rules(set, rules))
        self.shield = bool(shield)
        if action not in ("location", "point"):
            raise ValueError(f"action {action!r}: expected 'location' or 'point'")
        self.action_kind = action
        if callable(reward):
            self._reward_fn = reward
            self.reward_weights = None
        else:
            weights = dict(DEFAULT_REWARD)
            if reward:
                unknown = [k for k in reward if k not in DEFAULT_REWARD]
                if unknown:
                    raise ValueError(f"reward: unknown weights {unknown}; expected {list(DEFAULT_REWARD)}")
                weights.update({k: float(v) for k, v in reward.items()})
            self._reward_fn = None
            self.reward_weights = weights
        self._seed = int(self.scenario.get("run.seed")) if seed is None else int(seed)
        self._next_trial = 0
        w, h = self.scenario.arena_size
        self._size = (float(w), float(h))
        n_humans = len(self.scenario.agents) - 1
        self.observation_names = ["t", "robot.x", "robot.y", "robot.heading"] + [
            f"{name}.{k}" for name in self.scenario.agents[1:] for k in ("x", "y", "heading")
        ]
        duration = float(self.scenario.get("run.duration"))
        low = [0.0, 0.0, 0.0, -math.pi] + [0.0, 0.0, -math.pi] * n_humans
        high = [duration, w, h, math.pi] + [w, h, math.pi] * n_humans
        self._low = np.array(low, dtype=np.float64)
        self._high = np.array(high, dtype=np.float64)
        self.observation_space = spaces.Box(self._low, self._high, dtype=np.float64)
        if action == "location":
            # One action per location, in file order, and one more: hold (stay put).
            self.action_space = spaces.Discrete(len(self.scenario.locations) + 1)
        else:
            self.action_space = spaces.Box(
                np.zeros(2, dtype=np.float64), np.array([w, h], dtype=np.float64), dtype=np.float64
            )
        self._episode = None
        self._before = None
        self._goal_name = None

    # The tracker's noise can put a pose a little outside the arena: the observation is clipped
    # to the space (the layer itself sees the unclipped values).
    def _obs(self) -> np.ndarray:
        v = np.asarray(self._episode.observation_vector(), dtype=np.float64)
        return np.clip(v, self._low, self._high)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is not None:
            self._seed = int(seed)
            self._next_trial = 0
        if options and "trial" in options:
            self._next_trial = int(options["trial"])
        trial = self._next_trial
        self._next_trial += 1
        self._episode = _native.Episode(self.scenario._s, self._seed, trial)
        goal = self._episode.goal
        self._goal_name = None if goal is None else self.scenario.locations[goal]
        self._before = _counts(self._episode.outcomes(), self._goal_name)
        info = {"trial": trial, "seed": self._seed, "observation": self.observation()}
        return self._obs(), info

    @property
    def controller_action(self) -> int:
        """The action of an agent that does what the robot's own controller would: its goal (the
        command, if one was given) as a location index, or the hold action when it has none."""
        goal = _native.Episode(self.scenario._s, self._seed, 0).goal if self._episode is None else self._episode.goal
        return len(self.scenario.locations) if goal is None else goal

    def observation(self) -> dict:
        """What the layer sees now, as the ``decide`` protocol's observation object."""
        import json

        return json.loads(self._episode.observation_json())

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        if self._episode.done:
            raise RuntimeError("the episode is over; call reset()")
        if self.action_kind == "location":
            a, n = int(action), len(self.scenario.locations)
            if not 0 <= a <= n:
                raise ValueError(f"action {action!r}: expected a location index in 0..{n}, or {n} to hold")
            if a == n:
                step = self._episode.step("hold", 0.0, 0.0, self.shield)
            else:
                step = self._episode.step("location", float(a), 0.0, self.shield)
        else:
            x, y = (float(v) for v in np.asarray(action, dtype=np.float64).reshape(2))
            x = min(max(x, 0.0), self._size[0])
            y = min(max(y, 0.0), self._size[1])
            step = self._episode.step("point", x, y, self.shield)
        target, asked, overridden, decision = step
        info: dict = {
            "shield": bool(overridden),
            "target": _target(target),
            "asked": _target(asked),
            "t": self._episode.t,
        }
        if decision is not None:
            import json

            d = json.loads(decision)
            info.update(
                enforced=None if d["enforce"] is None else d["enforce"]["label"],
                law=d["law"],
                justification=d["justification"],
                dq=d["dq"],
                best=d["best"],
            )
        after = _counts(self._episode.outcomes(), self._goal_name)
        before, self._before = self._before, after
        info["outcomes"] = after["outcomes"]
        terminated = bool(self._episode.done)
        if self._reward_fn is not None:
            reward = float(self._reward_fn(before, after, info))
        else:
            w = self.reward_weights
            gained = after["robot_at_goal"] - before["robot_at_goal"]
            reward = (
                w["human_harmed"] * (after["humans_harmed"] - before["humans_harmed"])
                + w["robot_harmed"] * (after["robot_harmed"] - before["robot_harmed"])
                + w["goal_reached"] * max(gained, 0)
                + w["goal_left"] * max(-gained, 0)
                + w["step"]
                + w["override"] * float(overridden)
            )
        if terminated:
            info["humans_harmed"] = after["humans_harmed"]
        return self._obs(), float(reward), terminated, False, info
