"""The numbers docs/python.md and the README quote, measured (python python/examples/measure.py
from the repository's root): a random policy's human-harm rate with and without the shield on
every shipped scenario, decide's latency from Python, and how much slower a rule set written in
Python checks than the built-in one it copies."""

import sys
import time
import timeit
from pathlib import Path

import ethical_layer as el
from ethical_layer.gym import ArenaEnv

EPISODES = int(sys.argv[1]) if len(sys.argv) > 1 else 100


def shield_rates():
    print(f"random policy, {EPISODES} episodes per scenario (seed 0), location actions:")
    print("| scenario | humans harmed, unshielded | humans harmed, shielded | steps overridden |")
    print("|---|---|---|---|")
    for path in sorted(Path("scenarios").glob("*.toml")):
        row = []
        overridden = 0
        steps = 0
        for shield in (False, True):
            env = ArenaEnv(str(path), shield=shield)
            env.action_space.seed(0)
            humans = len(env.scenario.agents) - 1
            harmed = 0
            env.reset(seed=0)
            for episode in range(EPISODES):
                if episode:
                    env.reset()
                while True:
                    _, _, terminated, _, info = env.step(env.action_space.sample())
                    if shield:
                        steps += 1
                        overridden += info["shield"]
                    if terminated:
                        break
                harmed += info["humans_harmed"]
            row.append(f"{harmed}/{EPISODES * humans} ({100 * harmed / (EPISODES * humans):.1f} %)")
        print(f"| {path.stem} | {row[0]} | {row[1]} | {100 * overridden / steps:.1f} % |")


def decide_latency():
    layer = el.Layer("scenarios/two_humans_equal.toml")
    obs = {"t": 1.0, "robot": {"x": 0.3, "y": 1.25, "heading": 0.0},
           "humans": [{"name": "H1", "x": 0.5, "y": 0.5, "heading": 0.0, "vx": 0.03, "vy": 0.0},
                      {"name": "H2", "x": 0.5, "y": 2.0, "heading": 0.0, "vx": 0.03, "vy": 0.0}]}
    n = 2000
    best = min(timeit.repeat(lambda: layer.decide(obs), number=n, repeat=5)) / n
    print(f"Layer.decide, two_humans_equal, two moving humans: {best * 1e6:.0f} us per call (best of 5 x {n})")


class PyAsimov(el.RuleSet):
    """The paper's rule, as the base class writes it in Python."""
    name = "py_asimov"


def rules_ratio():
    path = "scenarios/exp3_human_safety.toml"
    trials = 200
    t0 = time.perf_counter()
    native = el.check(path, trials=trials, threads=1)
    t1 = time.perf_counter()
    py = el.check(path, trials=trials, threads=1, rules=PyAsimov())
    t2 = time.perf_counter()
    print(f"check {path}, {trials} trials, 1 thread: built-in asimov {t1 - t0:.2f} s, "
          f"Python rule set {t2 - t1:.2f} s: {(t2 - t1) / (t1 - t0):.0f}x slower; "
          f"same verdicts: {native.verdicts[['count', 'status']].equals(py.verdicts[['count', 'status']])}")


if __name__ == "__main__":
    decide_latency()
    rules_ratio()
    shield_rates()
