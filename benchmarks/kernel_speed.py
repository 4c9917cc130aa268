"""ns per physics step per state of the compiled kernel, single state and batched.

Usage: python benchmarks/kernel_speed.py [--n 4096] [--steps 100] [--substeps 1]

Prints the median over repeats of wall time per (state x physics step), for the direct-effort
case (no law in the loop) and the residual case (the exact PD law evaluated at every RK4 stage),
with one thread (step_batch) and with numba's threads (step_batch_parallel). Both are compiled by
numba on first use here, not at install (no entry point calls them); the vector env's threaded
step is another design (Python threads over the engine's compiled chunks, ``engine.Engine``). It
measures time only; the estimate of the work per step is in benchmarks/speed_profile.py.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from prismatic_arm import integrate as it
from prismatic_arm.law import pack_law
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import PAPER_START


def bench(n: int, steps: int, n_sub: int, law: str, parallel: bool, repeats: int = 5) -> float:
    p = ArmParams(I_C3=0.05)
    rng = np.random.default_rng(0)
    P = np.tile(p.packed(), (n, 1))
    C = np.tile(pack_law(law), (n, 1))
    X0 = np.tile(np.array([*PAPER_START, 0.0, 0.0, 0.0]), (n, 1))
    X0[:, :3] += rng.uniform(-0.05, 0.05, (n, 3))
    X0[:, 3:] = rng.uniform(-0.5, 0.5, (n, 3))  # sliding: every state exercises the N solve
    U = rng.uniform(-0.5, 0.5, (n, 3))
    modes = np.sign(X0[:, 5])
    out = np.zeros((n, it.N_OUT))
    status = np.zeros(n, dtype=np.int64)
    fn = it.step_batch_parallel if parallel else it.step_batch
    fn(P, C, X0.copy(), modes.copy(), U, 0.01, n_sub, out, status, False)  # compile / warm up
    times = []
    for _ in range(repeats):
        X = X0.copy()
        m = modes.copy()
        t0 = time.perf_counter()
        for _k in range(steps):
            fn(P, C, X, m, U, 0.01, n_sub, out, status, False)
        times.append(time.perf_counter() - t0)
    return float(np.median(times)) / (n * steps * n_sub) * 1e9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4096)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--substeps", type=int, default=1)
    args = ap.parse_args()
    print(f"numba threads available: {numba.config.NUMBA_NUM_THREADS}")
    print(f"{'case':<34}{'ns / physics step / state':>28}")
    for law in ("none", "exact"):
        single = bench(1, 20000, args.substeps, law, parallel=False)
        print(f"{'single state, law=' + law:<34}{single:>28.1f}")
        batched = bench(args.n, args.steps, args.substeps, law, parallel=False)
        print(f"{f'batch n={args.n}, 1 thread, law=' + law:<34}{batched:>28.1f}")
        par = bench(args.n, args.steps, args.substeps, law, parallel=True)
        print(f"{f'batch n={args.n}, threads, law=' + law:<34}{par:>28.1f}")


if __name__ == "__main__":
    main()
