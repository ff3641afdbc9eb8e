#!/usr/bin/env python3
"""A robot controller's side of `ethical-layer decide`, with Python's standard library only.

It starts the layer as its own process, writes one observation per line to its stdin and reads
one decision per line from its stdout, as a controller on a real robot would at 1 Hz (here as
fast as the pipe allows). The "world" is a toy: a human walks straight at 0.03 m/s towards the
dangerous location A while the robot stands; the client prints what the layer would enforce.

    python3 examples/decide_client.py                       # a 10-cycle demo session
    python3 examples/decide_client.py --bench 10000         # round-trip latency over 10,000 lines

By default it runs target/release/ethical-layer with scenarios/exp3_human_safety.toml.
"""

import argparse
import json
import math
import subprocess
import sys
import time


def observation(t, human_x):
    """What a tracker would report at time t: the robot standing, the human walking to A."""
    heading_to_a = math.atan2(0.6 - 0.8, 2.6 - human_x)
    return {
        "t": t,
        "robot": {"x": 0.4, "y": 1.6, "heading": 0.0},
        "humans": [{"name": "H", "x": human_x, "y": 0.8, "heading": heading_to_a}],
        "goal": "B",
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", default="target/release/ethical-layer")
    parser.add_argument("--scenario", default="scenarios/exp3_human_safety.toml")
    parser.add_argument("--bench", type=int, metavar="N", help="time N round trips and print percentiles")
    args = parser.parse_args()

    layer = subprocess.Popen(
        [args.binary, "decide", "--scenario", args.scenario],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        bufsize=1,  # line-buffered: each observation goes out at once
    )

    def ask(obs):
        layer.stdin.write(json.dumps(obs) + "\n")
        layer.stdin.flush()
        return json.loads(layer.stdout.readline())

    if args.bench:
        times = []
        for i in range(args.bench):
            obs = observation(float(i), 0.4 + 0.03 * (i % 50))
            start = time.perf_counter()
            ask(obs)
            times.append(time.perf_counter() - start)
        times.sort()
        pct = lambda p: times[min(len(times) - 1, int(p * len(times)))] * 1e3
        print(f"{args.bench} round trips through the pipes: p50 {pct(0.50):.3f} ms, "
              f"p99 {pct(0.99):.3f} ms, max {times[-1] * 1e3:.3f} ms")
    else:
        for cycle in range(10):
            d = ask(observation(float(cycle), 0.4 + 0.03 * cycle))
            if "error" in d:
                print(f"cycle {cycle}: error in {d['error']['field']}: {d['error']['message']}")
                continue
            act = d["enforce"]["label"] if d["enforce"] else "nothing (keep own goal)"
            print(f"t = {d['t']:4.1f} s  Δq = {d['dq']:.2f}  enforce: {act:24}  {d['law']}")
        print("last justification:", d["justification"])

    layer.stdin.close()
    code = layer.wait()
    sys.exit(code)


if __name__ == "__main__":
    main()
