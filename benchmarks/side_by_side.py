"""Throughput of this checkout against another commit, measured side by side in one run.

    .venv/bin/python benchmarks/side_by_side.py [--base REV] [--rounds 3]

Exports ``REV`` (default ``HEAD``) with ``git archive`` to a folder in the temporary directory
(kept, with its numba cache, for the next run) and, in alternating
fresh processes (base, this checkout, base, ...), measures with each version's own package on
``sys.path``, its numba cache warmed first: one env through ``gymnasium.make`` against
Pendulum-v1, and at N = 4096 with one thread under uniform random efforts the native vector env,
``SyncVectorEnv`` of the single env and CartPole-v1's native vector env. Prints the median over
rounds of each figure for both versions, and their ratio.

The export has no compiled kernel (``prismatic_arm._kernel`` is built at install, and git does not
hold it), so the base always runs on numba's first-use compilation of its source, while this
checkout runs on its install-compiled kernel where that is current. For a base from before the
kernel was compiled at install that is what the base ran anyway.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
import gymnasium as gym
import numpy as np
import prismatic_arm
from prismatic_arm.vector import make_vec

N = 4096

def best_rate(run, per, budget, repeats):
    run(3)
    t0 = time.perf_counter(); run(3); est = max((time.perf_counter() - t0) / 3, 1e-7)
    k = max(2, int(budget / est))
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter(); run(k); rates.append(k * per / (time.perf_counter() - t0))
    return rates

def single(env):
    env.action_space.seed(0)
    acts = [env.action_space.sample() for _ in range(20000)]
    env.reset(seed=0)
    st = {"i": 0}
    def run(k):
        i = st["i"]
        for _ in range(k):
            _, _, te, tr, _ = env.step(acts[i]); i = (i + 1) % len(acts)
            if te or tr:
                env.reset()
        st["i"] = i
    return run

def vector(env, n):
    env.action_space.seed(0)
    acts = [env.action_space.sample() for _ in range(16)]
    env.reset(seed=0)
    st = {"i": 0}
    def run(k):
        i = st["i"]
        for _ in range(k):
            env.step(acts[i]); i = (i + 1) % 16
        st["i"] = i
    return run

cases = {
    "arm make": (single(gym.make("PrismaticArm-v0")), 1, 0.4),
    "Pendulum-v1 make": (single(gym.make("Pendulum-v1")), 1, 0.4),
    "vector N=4096": (vector(make_vec("PrismaticArm-v0", N), N), N, 0.4),
    "SyncVectorEnv N=4096": (
        vector(gym.make_vec("PrismaticArm-v0", num_envs=N, vectorization_mode="sync"), N), N, 0.3
    ),
    "CartPole-v1 native N=4096": (
        vector(gym.make_vec("CartPole-v1", num_envs=N, vectorization_mode="vector_entry_point"), N),
        N, 0.4,
    ),
}
rates = {name: [] for name in cases}
for _ in range(5):  # interleaved, so that load falls on every case alike
    for name, (run, per, budget) in cases.items():
        rates[name] += best_rate(run, per, budget, 1)
print(json.dumps({"file": prismatic_arm.__file__, "rates": {k: max(v) for k, v in rates.items()}}))
"""


def _run(src: Path) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cwd = tempfile.gettempdir()
    out = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, cwd=cwd
    )
    if out.returncode != 0:
        raise SystemExit(f"measurement failed for {src}:\n{out.stderr}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    if not res["file"].startswith(str(src)):
        raise SystemExit(f"imported {res['file']}, not the version under {src}")
    return res["rates"]


def export(rev: str) -> tuple[str, Path]:
    """(the commit of ``rev``, a folder holding its tree from ``git archive``): kept between runs,
    keyed by the commit, with the numba cache its runs leave in it (only the first run compiles).
    ``interleave.py`` takes its source from here too."""
    sha = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", rev], capture_output=True, text=True, check=True
    ).stdout.strip()
    base = Path(tempfile.gettempdir()) / f"prismatic_arm-base-{sha[:12]}"
    if not (base / "src").is_dir():
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", sha], capture_output=True, check=True
        ).stdout
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(base, filter="data")
    return sha, base


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="HEAD", help="git revision to compare against")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    sha, base = export(args.base)
    versions = {f"base {args.base} ({sha[:7]})": base / "src", "this checkout": ROOT / "src"}
    results: dict[str, list[dict[str, float]]] = {k: [] for k in versions}
    for _ in range(args.rounds):
        for label, src in versions.items():
            results[label].append(_run(src))
    names = list(next(iter(results.values()))[0])
    med = {
        label: {n: statistics.median(r[n] for r in runs) for n in names}
        for label, runs in results.items()
    }
    (b, bm), (t, tm) = med.items()
    print(f"{'case':28s} {b:>16s} {t:>16s}  ratio")
    for n in names:
        print(f"{n:28s} {bm[n]:16,.0f} {tm[n]:16,.0f}  {tm[n] / bm[n]:5.2f}")
    for label, m in med.items():
        print(
            f"{label}: make / Pendulum-v1 {m['arm make'] / m['Pendulum-v1 make']:.2f}, "
            f"vector / Sync {m['vector N=4096'] / m['SyncVectorEnv N=4096']:.1f}, "
            f"vector / CartPole native {m['vector N=4096'] / m['CartPole-v1 native N=4096']:.3f}"
        )


if __name__ == "__main__":
    main()
