"""Where the time of a vector step goes, and the kernel against the machine: the profile section of
``results/speed.md``, written by ``speed.py``; run alone it prints its tables.

    .venv/bin/python benchmarks/speed_profile.py [--quick] [--n 4096]

At N = 4096 sub-envs, one thread, under uniform random efforts: the scalar kernel alone on the
env's own recorded states (with and without its end-of-step outputs), the vectorized block step
and the locate block on the same rows, the compiled step alone (``Engine.fused_step``) and the
whole env step; one right-hand side on independent and on chained states; and the machine's
throughput of the same kinds of work (multiply-adds, divisions, sin + cos, log1p), against which
the hand-counted estimate of the kernel's floating-point work is read. Every call into the env
goes through the engine's public hooks (:class:`prismatic_arm.engine.Engine`,
``engine.block_step``, ``engine.set_aside``, ``engine.locate_step``,
``integrate.right_hand_side``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

sys.path.insert(0, str(Path(__file__).resolve().parent))  # timing.py, loaded as a file or not
from timing import Case, measure, vector_case  # noqa: E402

import prismatic_arm  # noqa: E402, F401  (registers the ids)
from prismatic_arm import engine, integrate, task  # noqa: E402
from prismatic_arm.engine import output_block  # noqa: E402
from prismatic_arm.law import pack_law  # noqa: E402
from prismatic_arm.params import ArmParams  # noqa: E402
from prismatic_arm.scenario import PAPER_START  # noqa: E402
from prismatic_arm.vector import make_vec  # noqa: E402

ARM = "PrismaticArm-v0"
#: Sub-envs of the profile.
PROFILE_N = 4096

# An estimate of the floating-point work, counted by hand from the source of dynamics.py /
# integrate.py / task.py (not from the compiled code, whose count LLVM's optimizations change)
# for the default model (chain kinematics, Coulomb friction while sliding, no law in the loop):
# one right-hand side (_model ~79 + _accel ~80 adds/multiplies, 4 of them divisions) and two
# sin/cos pairs;
# one RK4 step = 4 right-hand sides + ~75 for the stage combinations; one env step adds the
# end-of-step outputs (a fifth right-hand side), the observation (two sin/cos pairs, 11 clips),
# the reward (3 log1p, ~20 flops) and the metrics (~15 compares).
FLOPS_PER_RHS = 160
DIVS_PER_RHS = 4
SINCOS_PER_RHS = 2
RK4_EXTRA_FLOPS = 75
FLOPS_PER_RK4 = 4 * FLOPS_PER_RHS + RK4_EXTRA_FLOPS
FLOPS_PER_ENV_STEP = FLOPS_PER_RK4 + FLOPS_PER_RHS + 20 + 15
SINCOS_PER_ENV_STEP = 5 * SINCOS_PER_RHS + 2
LOG1P_PER_ENV_STEP = 3


def _kernel_inputs(n: int, law: str, friction: str, rng: np.random.Generator) -> dict[str, Any]:
    p = ArmParams(I_C3=0.05, friction=friction)  # type: ignore[arg-type]
    P = np.tile(p.packed(), (n, 1))
    C = np.tile(pack_law(law), (n, 1))  # type: ignore[arg-type]
    X = np.tile(np.array([*PAPER_START, 0.0, 0.0, 0.0]), (n, 1))
    X[:, :3] += rng.uniform(-0.05, 0.05, (n, 3))
    X[:, 3:] = rng.uniform(-0.5, 0.5, (n, 3))
    modes = np.where(friction == "coulomb", np.sign(X[:, 5]), 1.0)
    return {"P": P, "C": C, "X": X, "modes": modes}


def fused_step(venv: Any, acts: list[NDArray[np.float64]]) -> Callable[[int], None]:
    """``run(k)``: k steps of ``venv``'s compiled step alone (``Engine.fused_step`` over every
    row, as the env calls it with one thread: kernel, task, autoreset; no action check, no
    Python infos), the actions cycling through ``acts``; the step's bundles are made once, its
    outputs fresh each step."""
    eng = venv.engine
    n = venv.num_envs
    _Y, _obs, ends = eng.outputs()

    def run(k: int) -> None:
        for j in range(k):
            Y = output_block(task.N_Y, n)
            obs = np.empty((n, task.OBS_DIM), dtype=np.float32)
            eng.fused_step(acts[j % len(acts)], Y, obs, ends)

    return run


def kernel_section(
    quick: bool, repeats: int, n: int = PROFILE_N
) -> tuple[list[dict[str, Any]], str]:
    """Where the time of a vector step at N = ``n`` goes (one thread), and the kernel against
    the machine: rows for ``speed.csv`` and the Markdown tables of ``speed.md``."""
    budget = 0.1 if quick else 0.3
    rng = np.random.default_rng(0)
    cases: list[Case] = []
    out = np.zeros((n, integrate.N_OUT))
    status = np.zeros(n, dtype=np.int64)

    def kernel_case(name: str, friction: str, law: str, u_scale: float, want: bool) -> Case:
        inp = _kernel_inputs(n, law, friction, rng)
        U = rng.uniform(-u_scale, u_scale, (n, 3)) * np.array(task.DEFAULT_EFFORT_LIMITS)
        X0, m0 = inp["X"].copy(), inp["modes"].copy()
        P, C = inp["P"], inp["C"]
        fn = integrate.step_batch

        def run(k: int) -> None:
            # Restart from the same states each call, so every call sees the same motion.
            X, m = X0.copy(), m0.copy()
            for _ in range(k):
                fn(P, C, X, m, U, task.DT, 1, out, status, want)

        return Case(name, run, n, budget)

    cases.append(kernel_case("RK4, no friction, no law", "none", "none", 0.1, False))
    cases.append(kernel_case("RK4, Coulomb sliding, no law", "coulomb", "none", 0.1, False))
    cases.append(kernel_case("RK4, Coulomb, exact law in the loop", "coulomb", "exact", 0.1, False))

    # The kernel alone on the env's own states and efforts: 16 steps of the vector env under
    # random efforts (recorded after 32 steps, so that episodes of every age are in the batch),
    # replayed. Its rows about to autoreset are stepped too (1 in 16).
    rec = make_vec(ARM, n)
    rec.reset(seed=1)
    rec.action_space.seed(1)
    rec_acts = [rec.action_space.sample() for _ in range(48)]
    for a in rec_acts[:32]:
        rec.step(a)
    eng = rec.engine
    scale = eng.resets.cfg[task.CFG_SCALE : task.CFG_SCALE + 3]
    P, C = eng.arm.P, eng.arm.C
    L = integrate.LANES
    recorded = []
    # The vectorized block step on the same rows (Engine.lane_blocks), every lane, valid or not
    # (the rows with an event inside the period are stepped again by the scalar path, not timed
    # here), and the locate block on the rows it leaves, gathered into full blocks as the env
    # gathers them, with the first RK4 step the block step took (engine.set_aside).
    filled, aside = [], []
    for a in rec_acts[32:]:
        u = np.clip(a.astype(np.float64), -1.0, 1.0) * scale
        X, m = eng.states, eng.arm.S[:, task.S_MODE].copy()
        recorded.append((X, m, u))
        blocks = eng.lane_blocks(u)
        filled.append(blocks)
        spec = blocks.copy()
        engine.block_step(spec)
        left = np.flatnonzero(spec[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L] != 1.0)
        located = eng.lane_blocks(u[left], left, m[left])
        engine.set_aside(spec, left, located)
        aside.append((located, left.size))
        rec.step(a)

    def replay_case(name: str, want: bool) -> Case:
        def run(k: int) -> None:
            for j in range(k):
                X, m, U = recorded[j % len(recorded)]
                integrate.step_batch(P, C, X.copy(), m.copy(), U, task.DT, 1, out, status, want)

        return Case(name, run, n, budget)

    cases.append(replay_case("RK4 on the env's states, random efforts (Coulomb events)", False))
    cases.append(replay_case("  + end-of-step outputs (N, p, ...)", True))

    valid_share = []
    # Each timed pass starts from the recorded inputs again: the rows a block step reads and
    # changes are put back (not the whole block, whose copy would be timed with it).
    changed = [
        slice(integrate.B_X * L, (integrate.B_X + 6) * L),
        slice(integrate.B_MODE * L, (integrate.B_MODE + 1) * L),
        slice(integrate.B_VALID * L, (integrate.B_VALID + 1) * L),
    ]
    work_rows = [*changed, slice(integrate.E_X0 * L, integrate.E_ROWS * L)]  # locate_block's

    def restored(
        j: int,
        sources: list[NDArray[np.float64]],
        work: list[NDArray[np.float64]],
        rows: list[slice],
    ) -> NDArray[np.float64]:
        blocks = work[j % len(work)]
        for r in rows:
            blocks[:, r] = sources[j % len(sources)][:, r]
        return blocks

    block_work = [blocks.copy() for blocks in filled]

    def block_run(k: int) -> None:
        for j in range(k):
            blocks = restored(j, filled, block_work, changed)
            engine.block_step(blocks)
            if len(valid_share) < len(filled):
                valid_share.append(
                    blocks[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L].mean()
                )

    cases.append(
        Case(
            "vectorized block step, same rows (every lane: first stage, break-away, RK4, outputs)",
            block_run,
            n,
            budget,
        )
    )

    # The locate block, timed per state of all n rows, so that it adds to the block step's
    # figure.
    locate_share = []
    sources = [located for located, _ in aside]
    locate_work = [located.copy() for located in sources]

    def locate_run(k: int) -> None:
        for j in range(k):
            used = aside[j % len(aside)][1]
            blocks = restored(j, sources, locate_work, work_rows)
            engine.locate_step(blocks)
            if len(locate_share) < len(aside) and used:
                valid = blocks[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L]
                locate_share.append(valid.ravel()[:used].mean())

    cases.append(
        Case("locate block on the rows the block step leaves (full blocks)", locate_run, n, budget)
    )

    # The task's fused step (kernel + outputs + observation + reward + metrics), same rows as
    # the env: the env at N = n under random efforts, resets included, minus its Python.
    venv = make_vec(ARM, n)
    venv.reset(seed=0)
    acts = [venv.action_space.sample().astype(np.float64) for _ in range(16)]
    fused = fused_step(venv, acts)
    cases.append(Case("fused compiled env step (task + kernel + autoreset)", fused, n, budget))
    whole = vector_case("whole vector env step (infos, fresh arrays)", make_vec(ARM, n), n, budget)
    cases.append(whole)
    calm = make_vec(ARM, n, friction="none")
    smooth_env = vector_case("whole vector env step, friction='none' (no events)", calm, n, budget)
    cases.append(smooth_env)
    # One right-hand side on its own: on independent states (throughput: nothing waits on a
    # previous result) and chained, each stage on the previous one's result as inside RK4
    # (latency). Equal costs mean the kernel is bound by the work itself, not by waiting.
    cases += _rhs_cases(n, budget, rng)
    # The machine: the same kinds of work in isolation.
    cases += _machine_cases(budget)
    measure(cases, repeats)
    rows: list[dict[str, Any]] = []
    lines = [
        f"| what (N = {n}, 1 thread) | ns per state per step |",
        "|---|---|",
    ]
    for c in cases:
        if c.name.startswith("machine:"):
            continue
        ns = 1e9 * c.sec_per_step
        rows.append({"section": "kernel", "case": c.name, "ns_per_state_step": ns})
        lines.append(f"| {c.name} | {ns:.0f} |")
    if valid_share:
        lines.append(
            f"| share of those lanes the block step leaves valid (no event inside the period) "
            f"| {100 * statistics.mean(valid_share):.0f} % |"
        )
        rows.append(
            {
                "section": "kernel",
                "case": "block step valid share",
                "share": statistics.mean(valid_share),
            }
        )
    if locate_share:
        lines.append(
            f"| share of the lanes it leaves that the locate block takes (one event located) "
            f"| {100 * statistics.mean(locate_share):.1f} % |"
        )
        rows.append(
            {
                "section": "kernel",
                "case": "locate block valid share",
                "share": statistics.mean(locate_share),
            }
        )
    ns_env = 1e9 * whole.sec_per_step
    machine = {c.name: 1e9 * c.sec_per_step for c in cases if c.name.startswith("machine:")}
    flop_ns = machine["machine: independent multiply-adds (per flop)"]
    sincos_ns = machine["machine: sin + cos of one angle (libm)"]
    log1p_ns = machine["machine: log1p (libm)"]
    div_ns = machine["machine: independent divisions (per division)"]
    smooth = next(r for r in rows if r["case"].startswith("RK4, Coulomb sliding"))
    events = next(r for r in rows if r["case"].startswith("RK4 on the env's states"))
    no_events = 1e9 * smooth_env.sec_per_step
    model_rk4 = FLOPS_PER_RK4 * flop_ns + 4 * SINCOS_PER_RHS * sincos_ns + 4 * DIVS_PER_RHS * div_ns
    model_env = (
        FLOPS_PER_ENV_STEP * flop_ns
        + SINCOS_PER_ENV_STEP * sincos_ns
        + 5 * DIVS_PER_RHS * div_ns
        + LOG1P_PER_ENV_STEP * log1p_ns
    )
    for name, ns in machine.items():
        rows.append({"section": "machine", "case": name, "ns": ns})
    work = [
        "",
        "| floating-point work (an estimate, counted by hand from the source) | per RK4 physics "
        "step | per env step (RK4 + outputs + task) |",
        "|---|---|---|",
        f"| adds/multiplies (hand count) | ~{FLOPS_PER_RK4} | ~{FLOPS_PER_ENV_STEP} |",
        f"| divisions | ~{4 * DIVS_PER_RHS} | ~{5 * DIVS_PER_RHS} |",
        f"| sin + cos pairs | {4 * SINCOS_PER_RHS} | {SINCOS_PER_ENV_STEP} |",
        f"| log1p | 0 | {LOG1P_PER_ENV_STEP} |",
        f"| that estimate at the machine's rates below, summed (no overlap) | {model_rk4:.0f} ns "
        f"| {model_env:.0f} ns |",
        f"| measured without events (smooth sliding RK4; env step, friction='none') "
        f"| {smooth['ns_per_state_step']:.0f} ns | {no_events:.0f} ns |",
        f"| measured with Coulomb events (random efforts; whole env step) "
        f"| {events['ns_per_state_step']:.0f} ns | {ns_env:.0f} ns |",
        "",
        "| the machine, same run | ns |",
        "|---|---|",
        *[f"| {k.removeprefix('machine: ')} | {v:.2f} |" for k, v in machine.items()],
    ]
    return rows, "\n".join(lines + work)


def _rhs_cases(n: int, budget: float, rng: np.random.Generator) -> list[Case]:
    inp = _kernel_inputs(n, "none", "coulomb", rng)
    P, X = inp["P"], inp["X"]
    C = inp["C"]
    out = np.empty((n, 3))
    accel = integrate.right_hand_side

    @numba.njit(cache=False, fastmath=False)
    def independent(P: Any, C: Any, X: Any, out: Any, reps: int) -> None:
        for _ in range(reps):
            for i in range(X.shape[0]):
                x = X[i]
                r = accel(P[i], C[i], x[0], x[1], x[2], x[3], x[4], x[5], 1.0, 0.1, 0.2, 0.3)
                out[i, 0] = r[0]
                out[i, 1] = r[1]
                out[i, 2] = r[2]

    @numba.njit(cache=False, fastmath=False)
    def chained(P: Any, C: Any, X: Any, out: Any, reps: int) -> None:
        for _ in range(reps):
            for i in range(X.shape[0]):
                x = X[i]
                x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
                for _s in range(4):
                    r = accel(P[i], C[i], x0, x1, x2, x3, x4, x5, 1.0, 0.1, 0.2, 0.3)
                    x0, x1, x2 = x0 + 1e-3 * x3, x1 + 1e-3 * x4, x2 + 1e-3 * x5
                    x3, x4, x5 = x3 + 1e-3 * r[0], x4 + 1e-3 * r[1], x5 + 1e-3 * r[2]
                out[i, 0] = x3
                out[i, 1] = x4
                out[i, 2] = x5

    return [
        Case(
            "one right-hand side, independent states",
            lambda k: independent(P, C, X, out, k),
            n,
            budget,
        ),
        Case(
            "one right-hand side, chained on the previous one's result",
            lambda k: chained(P, C, X, out, k),
            4 * n,
            budget,
        ),
    ]


def _machine_cases(budget: float) -> list[Case]:
    m = 1 << 16
    x = np.random.default_rng(1).uniform(0.1, 1.5, m)
    y = np.empty(m)

    @numba.njit(cache=False, fastmath=False)
    def madd(x: Any, y: Any, reps: int) -> None:  # 8 independent chains, 2 flops per link
        for _ in range(reps):
            for i in range(0, x.shape[0], 8):
                for j in range(8):
                    y[i + j] = x[i + j] * 1.000001 + 0.5

    @numba.njit(cache=False, fastmath=False)
    def divs(x: Any, y: Any, reps: int) -> None:
        for _ in range(reps):
            for i in range(x.shape[0]):
                y[i] = 1.0 / x[i]

    @numba.njit(cache=False, fastmath=False)
    def sincos(x: Any, y: Any, reps: int) -> None:
        for _ in range(reps):
            for i in range(x.shape[0]):
                y[i] = math.sin(x[i]) + math.cos(x[i])

    @numba.njit(cache=False, fastmath=False)
    def log1p(x: Any, y: Any, reps: int) -> None:
        for _ in range(reps):
            for i in range(x.shape[0]):
                y[i] = math.log1p(x[i])

    def case(name: str, fn: Any, per: int) -> Case:
        return Case(name, lambda k: fn(x, y, k), per, budget / 3)

    return [
        case("machine: independent multiply-adds (per flop)", madd, 2 * m),
        case("machine: independent divisions (per division)", divs, m),
        case("machine: sin + cos of one angle (libm)", sincos, m),
        case("machine: log1p (libm)", log1p, m),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter timings, fewer repeats")
    ap.add_argument("--n", type=int, default=PROFILE_N, help=f"sub-envs (default {PROFILE_N})")
    args = ap.parse_args()
    _rows, md = kernel_section(args.quick, 3 if args.quick else 7, args.n)
    print(md)


if __name__ == "__main__":
    main()
