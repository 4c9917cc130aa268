"""This checkout's env against another commit's, stepped alternately in one process.

    .venv/bin/python benchmarks/interleave.py [--base REV] [--n 4096] [--rounds 40]
    .venv/bin/python benchmarks/interleave.py --single [--base REV]   # the single env

``side_by_side.py`` alternates fresh processes, so a change of the machine's speed between them
(these machines change by a quarter within minutes) lands on one version. Here both versions live
in one process: each source tree (``REV``'s, from ``git archive``, default ``HEAD``, and this
checkout's ``src``) is copied to a folder in the temporary directory as a package of its own name
(``pa_base``, ``pa_this``: every ``prismatic_arm`` in its source renamed; ``REV``'s tree is
``side_by_side.py``'s export), both run on numba's first-use compilation (the same compiler for
both; a cache of their own, kept between runs), and a vector env of each (N sub-envs, one
thread, uniform random efforts) takes ``--steps`` steps in turn, the order alternating, for
``--rounds`` rounds; with ``--single``, the single env (``PrismaticArmEnv`` unwrapped, reset where
an episode ends) takes 50 times as many. Prints each version's minimum and median time per
env-step, and the median over rounds of the ratio of the two within a round: the figure to read,
since both times of a round share the machine's state.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _package(tree: Path, name: str, dest: Path) -> None:
    """Copy the package of source tree ``tree`` (holding ``prismatic_arm/``) to ``dest/name``,
    renamed."""
    target = dest / name
    shutil.rmtree(target, ignore_errors=True)
    shutil.copytree(
        tree / "prismatic_arm",
        target,
        ignore=shutil.ignore_patterns("__pycache__", "*.so"),
    )
    for path in target.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        path.write_text(re.sub(r"\bprismatic_arm\b", name, text), encoding="utf-8")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="HEAD", help="the commit to compare with (default HEAD)")
    ap.add_argument("--n", type=int, default=4096, help="sub-envs (default 4096)")
    ap.add_argument("--rounds", type=int, default=40, help="rounds (default 40)")
    ap.add_argument("--steps", type=int, default=10, help="steps per version and round")
    ap.add_argument("--single", action="store_true", help="the single env, not the vector env")
    args = ap.parse_args()
    from side_by_side import export  # beside this script (its folder is on sys.path)

    sha, base = export(args.base)
    rev = sha[:7]
    work = Path(tempfile.gettempdir()) / "prismatic_arm-interleave"
    work.mkdir(exist_ok=True)
    _package(base / "src", "pa_base", work)
    _package(ROOT / "src", "pa_this", work)
    # Both on numba's first-use compilation (neither package has a compiled module); the cache
    # is named after each one's sources, so it stays valid across runs.
    os.environ["PRISMATIC_ARM_KERNEL"] = "jit"
    os.environ["NUMBA_CACHE_DIR"] = str(work / "numba-cache")
    sys.path.insert(0, str(work))
    n = 1 if args.single else args.n
    steps = args.steps * (50 if args.single else 1)
    rng = np.random.default_rng(0)
    acts = [rng.uniform(-1.0, 1.0, (n, 3)) for _ in range(16)]
    if args.single:
        acts = [a[0].astype(np.float32) for a in acts]

    def run(env: Any, k: int) -> None:
        for i in range(k):
            out = env.step(acts[i % 16])
            if args.single and (out[2] or out[3]):
                env.reset()

    envs: dict[str, Any] = {}
    for label, name in (("base", "pa_base"), ("this", "pa_this")):
        if args.single:
            env = importlib.import_module(f"{name}.env").PrismaticArmEnv()
        else:
            env = importlib.import_module(f"{name}.vector").PrismaticArmVectorEnv(n)
        env.reset(seed=0)
        run(env, 30 * (50 if args.single else 1))  # compiles (first time), then warms up
        envs[label] = env
    times: dict[str, list[float]] = {label: [] for label in envs}
    order = list(envs)
    for r in range(args.rounds):
        for label in order if r % 2 == 0 else order[::-1]:
            t0 = time.perf_counter()
            run(envs[label], steps)
            times[label].append((time.perf_counter() - t0) / steps / n * 1e9)
    ratios = [t / b for t, b in zip(times["this"], times["base"], strict=True)]
    what = "single env, unwrapped" if args.single else f"vector env, N = {n}, one thread"
    print(f"{what}, uniform random efforts; ns per env-step")
    for label, title in (("base", f"base {rev}"), ("this", "this checkout")):
        ts = times[label]
        print(f"{title:16s} min {min(ts):7.1f}  median {statistics.median(ts):7.1f}")
    print(f"this / base, median over {args.rounds} rounds of the ratio within a round: "
          f"{statistics.median(ratios):.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
