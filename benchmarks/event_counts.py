"""How much work the kernel does per env step: RK4 steps and right-hand sides.

    .venv/bin/python benchmarks/event_counts.py [--n 256] [--steps 40] [--json]

Runs the vector env with numba disabled (plain Python, slow, so small) and counts the calls the
scalar integrator makes into its building blocks, per env step that stepped, for the workloads of
``speed.py`` (the vectorized block steps are switched off for the count). It explains the
timings: with Coulomb friction, every located stick/slip event costs several RK4 steps.
"""

from __future__ import annotations

import os

os.environ["NUMBA_DISABLE_JIT"] = "1"  # before numba is imported: the kernel runs as Python

import argparse  # noqa: E402
import json  # noqa: E402
from collections import Counter  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from timing import WORKLOADS  # noqa: E402  (this folder: the workloads of speed.py)

from prismatic_arm import engine, integrate  # noqa: E402
from prismatic_arm.vector import make_vec  # noqa: E402

COUNTS: Counter[str] = Counter()


def _counting(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn``, counting its calls under ``name``."""

    def wrapped(*args: Any) -> Any:
        COUNTS[name] += 1
        return fn(*args)

    return wrapped


def _instrument() -> None:
    # The vectorized block steps off (no block is stepped in lanes, so none is set aside for
    # locate_block either): what is counted is the scalar stepper's work, the physics each env
    # step needs (the block steps do it in vector lanes: speculate_block where no event occurs,
    # locate_block where one is located).
    engine.MIN_BLOCK_ROWS = 1 << 62
    integrate.instrument(_counting)


def count(n: int, steps: int, scale: float, **kwargs: Any) -> dict[str, float]:
    env = make_vec("PrismaticArm-v0", n, **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(10):  # episodes of mixed ages
        env.step(rng.uniform(-scale, scale, (n, 3)))
    COUNTS.clear()
    stepped = 0
    for _ in range(steps):
        stepped += int((~env.engine.pending).sum())
        env.step(rng.uniform(-scale, scale, (n, 3)))
    # Every right-hand side goes through the wrapped one (the RK4 stages too, uncompiled).
    return {"rk4_steps": COUNTS["rk4"] / stepped, "rhs": COUNTS["rhs"] / stepped}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    _instrument()
    results = {
        label: count(args.n, args.steps, scale, **kwargs) for label, kwargs, scale in WORKLOADS
    }
    if args.json:
        print(json.dumps(results))
        return
    print(f"{'workload':<58}{'RK4 steps':>10}{'RHS evals':>11}   per env step")
    for label, r in results.items():
        print(f"{label:<58}{r['rk4_steps']:>10.2f}{r['rhs']:>11.2f}")


if __name__ == "__main__":
    main()
