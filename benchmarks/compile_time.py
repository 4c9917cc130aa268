"""How long the first step takes when nothing is compiled yet: numba's compile time.

    .venv/bin/python benchmarks/compile_time.py

Runs, in a fresh process with an empty numba cache (a temporary ``NUMBA_CACHE_DIR``), the first
step of one env through ``gymnasium.make`` and then the first step of a native vector env, and
then the same again in a second process that finds the cache. Prints seconds.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

CHILD = """
import time
import numpy as np
t0 = time.perf_counter()
import gymnasium as gym
import prismatic_arm  # noqa: F401
from prismatic_arm.vector import PrismaticArmVectorEnv
t1 = time.perf_counter()
env = gym.make("PrismaticArm-v0")
env.reset(seed=0)
env.step(env.action_space.sample())
t2 = time.perf_counter()
venv = PrismaticArmVectorEnv(64)
venv.reset(seed=0)
venv.step(np.zeros((64, 3)))
t3 = time.perf_counter()
print(f"{t1 - t0:.1f} {t2 - t1:.1f} {t3 - t2:.1f}")
"""


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("empty cache", "cache filled by the run above"):
            out = subprocess.run(
                [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True
            ).stdout.split()
            imp, single, vector = (float(v) for v in out)
            print(
                f"{label}: import {imp:.1f} s, first single-env step {single:.1f} s, "
                f"first vector-env step {vector:.1f} s"
            )


if __name__ == "__main__":
    main()
