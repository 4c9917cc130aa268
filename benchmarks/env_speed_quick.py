"""Steps per second of one env through ``gymnasium.make``, against Pendulum-v1, in one process.

    .venv/bin/python benchmarks/env_speed_quick.py [--steps 20000] [--repeats 5]

Each env gets the same number of steps of random actions (pre-sampled from its action space, so
sampling is not timed), resetting on episode end; the best of ``--repeats`` timings is kept for
each, interleaved so that machine load affects both alike. Prints steps/s and the ratio.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import prismatic_arm  # noqa: F401  (registers the ids)


def _time_env(env: gym.Env, actions: np.ndarray) -> float:
    env.reset(seed=0)
    n = len(actions)
    t0 = time.perf_counter()
    for i in range(n):
        _, _, terminated, truncated, _ = env.step(actions[i])
        if terminated or truncated:
            env.reset()
    return n / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    cases = {
        "Pendulum-v1": gym.make("Pendulum-v1"),
        "PrismaticArm-v0 (effort)": gym.make("PrismaticArm-v0"),
        "PrismaticArm-v0 (residual)": gym.make("PrismaticArm-v0", action_mode="residual"),
    }
    actions = {}
    for name, env in cases.items():
        env.action_space.seed(0)
        actions[name] = np.stack([env.action_space.sample() for _ in range(args.steps)])
        _time_env(env, actions[name][:200])  # warm up (compile / load caches)
    best = dict.fromkeys(cases, 0.0)
    for _ in range(args.repeats):
        for name, env in cases.items():
            best[name] = max(best[name], _time_env(env, actions[name]))
    ref = best["Pendulum-v1"]
    for name, sps in best.items():
        print(f"{name:28s} {sps:10.0f} steps/s   ratio to Pendulum-v1: {sps / ref:5.2f}")


if __name__ == "__main__":
    main()
