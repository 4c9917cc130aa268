"""How long the first step takes in a fresh process, against MuJoCo's Reacher-v5 and CartPole-v1.

    .venv/bin/python benchmarks/compile_time.py            # Reacher-v5 needs the bench extra
    .venv/bin/python benchmarks/compile_time.py --quick    # CI: one round, Reacher-v5 if installed

Each figure comes from a fresh Python process, one after the other:

1. PrismaticArm with an empty numba cache (a new temporary ``NUMBA_CACHE_DIR``): the first step of
   ``gymnasium.make("PrismaticArm-v0")`` (make, reset, step), then the first step of a native
   vector env of 64 sub-envs (what numba compiles for it on top);
2. ``Reacher-v5`` and ``CartPole-v1``, the same make, reset and step, from cold;
3. PrismaticArm again in a process that finds the cache the first one filled.

Import times (gymnasium, and the package or MuJoCo) are given apart. Wall-clock seconds, and
the process's CPU seconds beside them (on a machine shared with other jobs the wall clock also
counts the time the process waited for a core). ``--rounds`` repeats the whole sequence and
reports medians. Exits non-zero if any process fails or prints no figures, or if a first step
exceeds ``--max-single`` / ``--max-vector`` seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ARM = """
import json, time
import numpy as np
w0, c0 = time.perf_counter(), time.process_time()
import gymnasium as gym
import prismatic_arm  # noqa: F401
from prismatic_arm.vector import PrismaticArmVectorEnv
w1, c1 = time.perf_counter(), time.process_time()
env = gym.make("PrismaticArm-v0")
env.reset(seed=0)
env.step(env.action_space.sample())
w2, c2 = time.perf_counter(), time.process_time()
venv = PrismaticArmVectorEnv(64)
venv.reset(seed=0)
venv.step(np.zeros((64, 3)))
w3, c3 = time.perf_counter(), time.process_time()
print(json.dumps({"import": [w1 - w0, c1 - c0], "single": [w2 - w1, c2 - c1],
                  "vector": [w3 - w2, c3 - c2]}))
"""

PEER = """
import json, time
w0, c0 = time.perf_counter(), time.process_time()
import gymnasium as gym
{extra_import}
w1, c1 = time.perf_counter(), time.process_time()
env = gym.make("{env_id}")
env.reset(seed=0)
env.step(env.action_space.sample())
w2, c2 = time.perf_counter(), time.process_time()
print(json.dumps({{"import": [w1 - w0, c1 - c0], "single": [w2 - w1, c2 - c1]}}))
"""


def _child(code: str, env: dict[str, str]) -> dict[str, list[float]]:
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        raise SystemExit(
            f"compile_time.py: a measured process failed (exit {proc.returncode}):\n"
            f"{proc.stderr[-3000:]}"
        )
    return json.loads(lines[-1])


def _has_mujoco() -> bool:
    probe = subprocess.run([sys.executable, "-c", "import mujoco"], capture_output=True)
    return probe.returncode == 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one round; Reacher-v5 only if installed")
    ap.add_argument("--rounds", type=int, default=None, help="repeats (default 3, 1 with --quick)")
    ap.add_argument("--max-single", type=float, default=None, help="fail above (s, wall)")
    ap.add_argument("--max-vector", type=float, default=None, help="fail above (s, wall)")
    args = ap.parse_args()
    rounds = args.rounds or (1 if args.quick else 3)
    peers = {"CartPole-v1": ""}
    if _has_mujoco():
        peers = {"Reacher-v5": "import mujoco", **peers}
    elif not args.quick:
        raise SystemExit(
            "compile_time.py: Reacher-v5 needs MuJoCo: pip install -e '.[bench]' (or --quick)"
        )
    else:
        print("Reacher-v5: MuJoCo is not installed (the bench extra); not measured")

    base = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    runs: dict[str, list[dict[str, list[float]]]] = {"cold": [], "warm": []}
    runs.update({p: [] for p in peers})
    for _ in range(rounds):
        with tempfile.TemporaryDirectory() as cache:
            env = dict(base, NUMBA_CACHE_DIR=cache)
            runs["cold"].append(_child(ARM, env))
            for peer, extra in peers.items():
                runs[peer].append(_child(PEER.format(env_id=peer, extra_import=extra), base))
            runs["warm"].append(_child(ARM, env))

    def med(label: str, key: str, i: int) -> float:
        return statistics.median(r[key][i] for r in runs[label])

    def fig(label: str, key: str) -> str:
        return f"{med(label, key, 0):.2f} s (CPU {med(label, key, 1):.2f} s)"

    print(f"medians of {rounds} round(s), wall clock (CPU of the process):")
    names = {"cold": "PrismaticArm, empty numba cache", "warm": "PrismaticArm, cache filled"}
    for label, name in names.items():
        print(
            f"{name}: import {fig(label, 'import')}, first single-env step {fig(label, 'single')},"
            f" first vector-env step {fig(label, 'vector')} more"
        )

    def total(label: str, i: int) -> float:
        return statistics.median(r["import"][i] + r["single"][i] for r in runs[label])

    cold = med("cold", "single", 0)
    print(
        f"PrismaticArm, empty cache, from the start of the process to its first step: "
        f"{total('cold', 0):.2f} s (CPU {total('cold', 1):.2f} s)"
    )
    for peer in peers:
        print(
            f"{peer}: import {fig(peer, 'import')}, first step {fig(peer, 'single')}, in all "
            f"{total(peer, 0):.2f} s; PrismaticArm's cold start (import and first step) is "
            f"{total('cold', 0) / total(peer, 0):.1f}x it ({total('cold', 1) / total(peer, 1):.1f}x"
            " in CPU)"
        )
    failed = []
    if args.max_single is not None and cold > args.max_single:
        failed.append(f"first single-env step {cold:.2f} s > {args.max_single} s")
    vector = med("cold", "vector", 0)
    if args.max_vector is not None and vector > args.max_vector:
        failed.append(f"first vector-env step {vector:.2f} s > {args.max_vector} s")
    if failed:
        raise SystemExit("compile_time.py: " + "; ".join(failed))


if __name__ == "__main__":
    main()
