"""How long the first step takes in a fresh process, against MuJoCo's Reacher-v5 and CartPole-v1.

    .venv/bin/python benchmarks/compile_time.py            # Reacher-v5 needs the bench extra
    .venv/bin/python benchmarks/compile_time.py --quick    # CI: one round, without case 2

Each figure comes from a fresh Python process, one after the other, each with an empty numba
cache (a new temporary ``NUMBA_CACHE_DIR``) unless it says otherwise:

1. PrismaticArm with the kernel compiled at install (``prismatic_arm._kernel``, the default): the
   first step of ``gymnasium.make("PrismaticArm-v0")`` (make, reset, step), then the first step of
   a native vector env of 64 sub-envs, then the first step of one with ``num_threads=2`` and
   ``2 * engine.MIN_CHUNK_ROWS`` sub-envs, the fewest that step on two threads (the child checks
   that its step was split in two chunks);
2. PrismaticArm without it (``PRISMATIC_ARM_KERNEL=jit``: numba compiles on first use, as where
   the install had no C compiler), the same make, reset and steps, then again in a process that
   finds the cache the first one filled (left out by ``--quick``: it compiles for half a
   minute, and the suite's ``test_aot.py`` and ``test_cache.py`` already run that path);
3. ``Reacher-v5`` and ``CartPole-v1``, the same make, reset and step, from cold.

Import times (gymnasium, and the package or MuJoCo) are given apart. Wall-clock seconds, and
the process's CPU seconds beside them (on a machine shared with other jobs the wall clock also
counts the time the process waited for a core). ``--rounds`` repeats the whole sequence and
reports medians; without ``--quick`` the table goes to ``results/cold_start.md`` (``--out``).
``--quick`` is one round, Reacher-v5 only if MuJoCo is installed, and no case 2.
Exits non-zero if any process fails or prints no figures, if the first case did not run the
kernel compiled at install, or if its first step exceeds ``--max-single`` / ``--max-vector``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ARM = """
import json, time
import numpy as np
w0, c0 = time.perf_counter(), time.process_time()
import gymnasium as gym
import prismatic_arm
from prismatic_arm.engine import MIN_CHUNK_ROWS, chunks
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
n = 2 * MIN_CHUNK_ROWS
assert len(chunks(n, 2)) == 2, "the threaded case would step on one thread"
tenv = PrismaticArmVectorEnv(n, num_threads=2)
tenv.reset(seed=0)
tenv.step(np.zeros((n, 3)))
w4, c4 = time.perf_counter(), time.process_time()
print(json.dumps({"import": [w1 - w0, c1 - c0], "single": [w2 - w1, c2 - c1],
                  "vector": [w3 - w2, c3 - c2], "threads": [w4 - w3, c4 - c3],
                  "threads_n": n, "kernel": prismatic_arm.kernel_status()}))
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

STATUS = """
import json
import prismatic_arm
print(json.dumps({"kernel": prismatic_arm.kernel_status()}))
"""

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "results" / "cold_start.md"


Runs = dict[str, list[dict]]  # type: ignore[type-arg]  # label -> each round's figures


def _median(runs: Runs, label: str, key: str, i: int = 0) -> float:
    """Median over rounds of figure ``key`` of ``label``: wall clock (i = 0) or CPU (i = 1)."""
    return statistics.median(r[key][i] for r in runs[label])


def _total(runs: Runs, label: str, i: int = 0) -> float:
    """Median over rounds of import plus first step: the cold start compared with the peers."""
    return statistics.median(r["import"][i] + r["single"][i] for r in runs[label])


def _child(code: str, env: dict[str, str]) -> dict:  # type: ignore[type-arg]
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
    ap.add_argument(
        "--quick",
        action="store_true",
        help="one round; Reacher-v5 only if installed; no numba-on-first-use case",
    )
    ap.add_argument("--rounds", type=int, default=None, help="repeats (default 3, 1 with --quick)")
    ap.add_argument("--max-single", type=float, default=None, help="fail above (s, wall)")
    ap.add_argument("--max-vector", type=float, default=None, help="fail above (s, wall)")
    ap.add_argument("--out", type=Path, default=None, help=f"table (default {DEFAULT_OUT})")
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

    # PRISMATIC_ARM_KERNEL is passed on: set to jit, the first case fails (it is not the kernel
    # compiled at install) rather than measure something else under its name.
    base = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    # First, cheaply, whether the compiled kernel is there: else the first case would compile
    # everything on first use and only then say it measured the wrong thing.
    status = _child(STATUS, base)["kernel"]
    if status != "loaded":
        raise SystemExit(
            f"compile_time.py: the kernel compiled at install is not used ({status}): "
            "pip install -e . builds it (it needs a C compiler)"
        )
    jit = dict(base, PRISMATIC_ARM_KERNEL="jit")
    cases = ("aot",) if args.quick else ("aot", "jit", "warm")
    runs: Runs = {label: [] for label in cases}
    runs.update({p: [] for p in peers})
    for _ in range(rounds):
        with tempfile.TemporaryDirectory() as cache:
            runs["aot"].append(_child(ARM, dict(base, NUMBA_CACHE_DIR=cache)))
        if not args.quick:
            with tempfile.TemporaryDirectory() as cache:
                runs["jit"].append(_child(ARM, dict(jit, NUMBA_CACHE_DIR=cache)))
                runs["warm"].append(_child(ARM, dict(jit, NUMBA_CACHE_DIR=cache)))
        for peer, extra in peers.items():
            runs[peer].append(_child(PEER.format(env_id=peer, extra_import=extra), base))
    if any(r["kernel"] != "loaded" for r in runs["aot"]):
        raise SystemExit("compile_time.py: a measured process did not load the compiled kernel")

    def fig(label: str, key: str) -> str:
        return f"{_median(runs, label, key):.3f} s (CPU {_median(runs, label, key, 1):.3f} s)"

    def total(label: str, i: int) -> float:
        return _total(runs, label, i)

    names = {
        "aot": "PrismaticArm, kernel compiled at install, empty numba cache",
        "jit": "PrismaticArm, numba on first use (PRISMATIC_ARM_KERNEL=jit), empty numba cache",
        "warm": "PrismaticArm, numba on first use, cache filled",
    }
    names = {label: name for label, name in names.items() if label in runs}
    print(f"medians of {rounds} round(s), wall clock (CPU of the process):")
    for label, name in names.items():
        print(
            f"{name}: import {fig(label, 'import')}, first single-env step {fig(label, 'single')},"
            f" first vector-env step {fig(label, 'vector')} more, first threaded vector-env step "
            f"{fig(label, 'threads')} more"
        )
    ref = next(iter(peers))
    for label in [c for c in ("aot", "jit") if c in runs]:
        print(
            f"{names[label]}, from the start of the process to its first step: "
            f"{total(label, 0):.3f} s (CPU {total(label, 1):.3f} s)"
        )
    for peer in peers:
        print(
            f"{peer}: import {fig(peer, 'import')}, first step {fig(peer, 'single')}, in all "
            f"{total(peer, 0):.3f} s; PrismaticArm's cold start (import and first step) is "
            f"{total('aot', 0) / total(peer, 0):.1f}x it ({total('aot', 1) / total(peer, 1):.1f}x"
            " in CPU)"
            + (
                f", {total('jit', 0) / total(peer, 0):.1f}x without the kernel compiled at install"
                if "jit" in runs
                else ""
            )
        )
    if not args.quick or args.out is not None:
        out = args.out or DEFAULT_OUT
        out.write_text(_table(runs, names, peers, ref, rounds), encoding="utf-8")
        print(f"wrote {out}")
    failed = []
    single = _median(runs, "aot", "single")
    if args.max_single is not None and single > args.max_single:
        failed.append(f"first single-env step {single:.2f} s > {args.max_single} s")
    vector = _median(runs, "aot", "vector")
    if args.max_vector is not None and vector > args.max_vector:
        failed.append(f"first vector-env step {vector:.2f} s > {args.max_vector} s")
    if failed:
        raise SystemExit("compile_time.py: " + "; ".join(failed))


def _seconds(x: float) -> str:
    return f"{x * 1e3:.0f} ms" if x < 0.1 else f"{x:.2f} s"


def _table(runs, names, peers, ref, rounds):  # type: ignore[no-untyped-def]
    """The cold-start table of ``results/cold_start.md``: one row per kind of fresh process."""

    def cell(label: str, key: str) -> str:
        if key not in runs[label][0]:
            return ""
        wall, cpu = _median(runs, label, key), _median(runs, label, key, 1)
        if wall < 0.1:  # the CPU time in the wall clock's unit
            return f"{wall * 1e3:.0f} ms ({cpu * 1e3:.0f} ms)"
        return f"{wall:.2f} s ({cpu:.2f} s)"

    lines = [
        f"Cold start: each row from fresh processes, medians of {rounds} round(s); wall clock, "
        "the process's CPU time in brackets (`benchmarks/compile_time.py`).",
        "",
        "| fresh process | import | first step (make, reset, step) | first vector-env step "
        "(N = 64), on top | first threaded vector-env step (2 threads, "
        f"N = {runs['aot'][0]['threads_n']}), on top | import and first step, "
        f"× {ref} |",
        "|---|---|---|---|---|---|",
    ]
    labels = {
        **{k: f"`PrismaticArm-v0`, {v.split(', ', 1)[1]}" for k, v in names.items()},
        **{p: f"`{p}`" for p in peers},
    }
    for label, name in labels.items():
        ratio = _total(runs, label) / _total(runs, ref)
        lines.append(
            f"| {name} | {cell(label, 'import')} | {cell(label, 'single')} | "
            f"{cell(label, 'vector')} | {cell(label, 'threads')} | {ratio:.1f} |"
        )
    return "\n".join(lines) + "\n\n" + summary(runs, ref) + "\n"


#: The cold-start issue's targets: the first single-env step (s, and × the peer's cold
#: make-and-step) and the first vector-env step on top (s).
TARGET_SINGLE_S, TARGET_SINGLE_PEER, TARGET_VECTOR_S = 5.0, 10.0, 10.0


def summary(runs: Runs, ref: str) -> str:
    """The cold-start paragraph, from the same figures as the table (wall clock)."""

    def wall(label: str, key: str) -> float:
        return _median(runs, label, key)

    def verdict(ok: bool) -> str:
        return "met" if ok else "missed"

    def fig(label: str, key: str) -> str:
        return _seconds(wall(label, key))

    ratio = _total(runs, "aot") / _total(runs, ref)
    without = (
        f" Without it (numba compiling the same source on first use) the first step takes "
        f"{fig('jit', 'single')} and a vector env's {fig('jit', 'vector')} more."
        if "jit" in runs
        else ""
    )
    single_ok = wall("aot", "single") <= TARGET_SINGLE_S and ratio <= TARGET_SINGLE_PEER
    return (
        "With the kernel compiled at install, a fresh process with an empty numba cache compiles "
        f"nothing: its import takes {fig('aot', 'import')} (gymnasium's and numba's own), its "
        f"first step {fig('aot', 'single')} more, {ratio:.1f}× {ref}'s cold make-and-step; a "
        f"vector env's first step takes {fig('aot', 'vector')} more and a threaded one's "
        f"{fig('aot', 'threads')}.{without} Against the cold-start issue's targets, first "
        f"single-env step ≤ {TARGET_SINGLE_S:g} s and ≤ {TARGET_SINGLE_PEER:g}× {ref}'s: "
        f"{verdict(single_ok)}; first vector-env step ≤ {TARGET_VECTOR_S:g} s more: "
        f"{verdict(wall('aot', 'vector') <= TARGET_VECTOR_S)}."
    )


if __name__ == "__main__":
    main()
