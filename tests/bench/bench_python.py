"""The Python module's speed figures (docs/performance.md), in one run:

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_python.py

1. A trial flown by a Python callable pilot (called every control step) against the same
   trial flown by the equivalent timeline file: the callable's share of the timeline's speed.
2. The batched env: steps per second of VectorEnv(8) on the machine's cores against one Env
   flying the same eight trials in turn.
Each figure is the median of alternating rounds.
"""
import os
import statistics
import sys
import tempfile
import time

import numpy as np

import skystop

ROUNDS = int(os.environ.get("ROUNDS", "5"))


def go2(obs):
    return (2.0, 0.0, 0.0, 0.0) if obs.t >= 0.5 else (0.0, 0.0, 0.0, 0.0)


def fly(world, pilot):
    t0 = time.perf_counter()
    s = skystop.run(world, pilot=pilot, safety="on", seed=3, max_time=40)
    return s["time_s"] / (time.perf_counter() - t0), s


def callable_against_timeline(world):
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write("type: timeline\ncommands:\n  - {t: 0.0}\n  - {t: 0.5, forward: 2.0}\n")
        timeline = f.name
    try:
        fly(world, go2), fly(world, timeline)  # warm
        ratios, rt_c, rt_t = [], [], []
        for _ in range(ROUNDS):
            a, sa = fly(world, go2)
            b, sb = fly(world, timeline)
            assert {k: v for k, v in sa.items() if k not in ("pilot", "stops")} == \
                   {k: v for k, v in sb.items() if k not in ("pilot", "stops")}
            ratios.append(a / b)
            rt_c.append(a)
            rt_t.append(b)
        return statistics.median(rt_c), statistics.median(rt_t), statistics.median(ratios)
    finally:
        os.unlink(timeline)


def steps_per_second_one(world, seeds, steps=200):
    """Env flying each of the seeds in turn: the same trials as the batch below."""
    a = np.array([1.5, 0.0, 0.0, 10.0])
    elapsed = 0.0
    for seed in seeds:
        env = skystop.Env(world, frame_skip=10)
        env.reset(seed=seed)
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(a)
        elapsed += time.perf_counter() - t0
    return len(seeds) * steps * 10 / elapsed


def steps_per_second_batch(world, seeds, steps=200):
    env = skystop.VectorEnv(len(seeds), world, frame_skip=10)
    env.reset(seed=seeds[0])  # env i flies seeds[0] + i
    a = np.tile([1.5, 0.0, 0.0, 10.0], (len(seeds), 1))
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(a)
    return len(seeds) * steps * 10 / (time.perf_counter() - t0)


def batched(world):
    # The same eight trials both ways: trials differ in cost (seed 5 alone is 25 % cheaper
    # than the mean of 5-12), so one Env on one seed is not the batch's baseline.
    seeds = list(range(5, 13))
    one, eight = [], []
    for _ in range(ROUNDS):
        one.append(steps_per_second_one(world, seeds))
        eight.append(steps_per_second_batch(world, seeds))
    return statistics.median(one), statistics.median(eight)


def main():
    world = sys.argv[1] if len(sys.argv) > 1 else "forest"
    c, t, r = callable_against_timeline(world)
    print(f"{world}: callable pilot {c:.1f}x real time, timeline {t:.1f}x: the callable keeps {100 * r:.0f} %"
          f" (median of {ROUNDS} alternating rounds)")
    one, eight = batched(world)
    print(f"{world}: Env {one:,.0f} control steps/s, VectorEnv(8) on {os.cpu_count()} cores {eight:,.0f}:"
          f" {eight / one:.2f}x")


if __name__ == "__main__":
    main()
