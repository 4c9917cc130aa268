"""Speed of PrismaticArm against its peers, all measured in one run on one machine.

    .venv/bin/python benchmarks/speed.py [--quick] [--out results]

Writes ``<out>/speed.md`` and ``<out>/speed.csv`` and prints the tables:

1. **One env**, through ``gymnasium.make`` (default wrappers) and unwrapped, in both action modes,
   against ``Pendulum-v1``, ``Acrobot-v1`` and MuJoCo's ``Reacher-v5`` (the ``bench`` extra):
   steps/s and ratios.
2. **The vector env** at N = 1, 64, 1024, 4096, 16384 against ``SyncVectorEnv`` of the same env
   and Gymnasium's native ``CartPole-v1`` vector env at the same N: env-steps/s and ratios, and
   its scaling from 1 to 2 threads.
3. **Other workloads** at N = 4096 (small random efforts, residual mode, the baseline, no
   friction), with the kernel's work per env step counted by ``event_counts.py``.
4. **Where the time goes** in one vector step at N = 4096 (kernel alone, kernel with its
   end-of-step outputs, the task's fused step, the whole env step), and **the kernel**: ns per
   physics step per state, with its floating-point work and the machine's measured throughput
   of that kind of work, so the figure can be read against what the machine can do.
5. **Memory per env** of the vector env: its arrays / N, cross-checked by tracemalloc.

``speed.md`` ends with the **summary** (:func:`summary_markdown`: the targets against this run,
where the time of a vector step goes), which the README quotes word for word.

Method: every case is warmed up (compilation, caches), then timed ``repeats`` times with the
cases interleaved round-robin, so that the load of a shared machine falls on all of them alike;
the tables give medians and ratios of medians. Actions are uniform random, pre-sampled (sampling
is not timed); sub-envs reset when their episodes end (random efforts soon drive the slider out
of its travel, which ends the episode). Wall-clock time; one thread unless said.
"""

from __future__ import annotations

import os

# BLAS threads that spin after a call would steal the second core from the 2-thread cases.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import csv  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import gymnasium as gym  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

import prismatic_arm  # noqa: E402, F401  (registers the ids)
from prismatic_arm import dynamics, integrate, task  # noqa: E402
from prismatic_arm.law import pack_law  # noqa: E402
from prismatic_arm.params import ArmParams  # noqa: E402
from prismatic_arm.scenario import PAPER_START  # noqa: E402
from prismatic_arm.vector import PrismaticArmVectorEnv, make_vec  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ARM = "PrismaticArm-v0"
VECTOR_NS = (1, 64, 1024, 4096, 16384)

# Floating-point work, counted by hand from dynamics.py / integrate.py / task.py for the default
# model (chain kinematics, Coulomb friction while sliding, no law in the loop): one right-hand
# side (_model ~79 + _accel ~80 adds/multiplies, 4 of them divisions) and two sin/cos pairs;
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


# ---- Timing harness ----


class Case:
    """A named benchmark: ``run(k)`` does k units of work (env-steps = k * per)."""

    def __init__(self, name: str, run: Callable[[int], None], per: int, budget: float) -> None:
        self.name = name
        self.run = run
        self.per = per
        self.budget = budget
        self.k = 1
        self.times: list[float] = []
        self.cpu: list[float] = []  # process CPU time / wall time of each timing

    def warm(self) -> None:
        self.run(2)
        t0 = time.perf_counter()
        self.run(3)
        est = max((time.perf_counter() - t0) / 3, 1e-7)
        self.k = max(2, int(self.budget / est))

    def time_once(self) -> None:
        c0 = time.process_time()
        t0 = time.perf_counter()
        self.run(self.k)
        wall = time.perf_counter() - t0
        self.times.append(wall / (self.k * self.per))
        self.cpu.append((time.process_time() - c0) / wall)

    @property
    def sec_per_step(self) -> float:
        return statistics.median(self.times)

    @property
    def rate(self) -> float:
        return 1.0 / self.sec_per_step

    @property
    def cpu_per_wall(self) -> float:
        """Cores busy on average (1 for one thread that ran all the time it was timed)."""
        return statistics.median(self.cpu)


def measure(cases: list[Case], repeats: int) -> None:
    for c in cases:
        c.warm()
    for _ in range(repeats):
        for c in cases:
            c.time_once()


def single_case(name: str, env: gym.Env, steps: int, budget: float, seed: int = 0) -> Case:
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    env.reset(seed=seed)
    state = {"i": 0}

    def run(k: int) -> None:
        i = state["i"]
        step = env.step
        for _ in range(k):
            _, _, terminated, truncated, _ = step(actions[i])
            i = (i + 1) % steps
            if terminated or truncated:
                env.reset()
        state["i"] = i

    return Case(name, run, 1, budget)


def vector_case(
    name: str, env: Any, n: int, budget: float, n_actions: int = 16, scale: float = 1.0
) -> Case:
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n_actions)]
    if scale != 1.0:
        actions = [scale * a for a in actions]
    env.reset(seed=0)
    state = {"i": 0}

    def run(k: int) -> None:
        i = state["i"]
        step = env.step
        for _ in range(k):
            step(actions[i])
            i = (i + 1) % n_actions
        state["i"] = i

    return Case(name, run, n, budget)


# ---- Sections ----


def single_env_section(quick: bool, repeats: int) -> tuple[list[dict[str, Any]], str]:
    budget = 0.15 if quick else 0.5
    peers = ["Pendulum-v1", "Acrobot-v1"]
    try:
        import mujoco  # noqa: F401

        gym.make("Reacher-v5").close()
        peers.append("Reacher-v5")
    except Exception as exc:  # the bench extra is optional
        print(f"Reacher-v5 skipped: {exc!r}", file=sys.stderr)
    cases: list[Case] = []
    for mode in ("effort", "residual"):
        made = gym.make(ARM, action_mode=mode)
        cases.append(single_case(f"{ARM} ({mode}), make", made, 20000, budget))
        raw = gym.make(ARM, action_mode=mode).unwrapped
        cases.append(single_case(f"{ARM} ({mode}), unwrapped", raw, 20000, budget))
    for peer in peers:
        cases.append(single_case(f"{peer}, make", gym.make(peer), 20000, budget))
        cases.append(single_case(f"{peer}, unwrapped", gym.make(peer).unwrapped, 20000, budget))
    measure(cases, repeats)
    by = {c.name: c for c in cases}
    rows = []
    for c in cases:
        wrap = c.name.rsplit(", ", 1)[1]
        row = {"section": "single", "case": c.name, "steps_per_s": c.rate}
        for peer in peers:
            row[f"vs {peer}"] = c.rate / by[f"{peer}, {wrap}"].rate
        rows.append(row)
    head = "| env | steps/s | " + " | ".join(f"× {p} (same wrapping)" for p in peers) + " |"
    lines = [head, "|" + "---|" * (2 + len(peers))]
    for r in rows:
        ratios = " | ".join(f"{r[f'vs {p}']:.2f}" for p in peers)
        lines.append(f"| {r['case']} | {r['steps_per_s']:,.0f} | {ratios} |")
    return rows, "\n".join(lines)


def vector_section(quick: bool, repeats: int) -> tuple[list[dict[str, Any]], str, dict[str, Case]]:
    budget = 0.1 if quick else 0.3
    cases: list[Case] = []
    for n in VECTOR_NS:
        cases.append(vector_case(f"native N={n}", make_vec(ARM, n), n, budget))
        cases.append(
            vector_case(f"native 2 threads N={n}", make_vec(ARM, n, num_threads=2), n, budget)
        )
        sync = gym.make_vec(ARM, num_envs=n, vectorization_mode="sync")
        cases.append(vector_case(f"SyncVectorEnv N={n}", sync, n, budget / 3))
        cart = gym.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")
        cases.append(vector_case(f"CartPole-v1 native N={n}", cart, n, budget))
    measure(cases, repeats)
    by = {c.name: c for c in cases}
    rows = []
    lines = [
        "| N | native env-steps/s | ns / env-step | × SyncVectorEnv | × CartPole-v1 native "
        "| 2 threads env-steps/s | 2 threads / 1 | cores busy, 2 threads "
        "| SyncVectorEnv env-steps/s | CartPole-v1 native env-steps/s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for n in VECTOR_NS:
        nat, two = by[f"native N={n}"], by[f"native 2 threads N={n}"]
        syn, cart = by[f"SyncVectorEnv N={n}"], by[f"CartPole-v1 native N={n}"]
        row = {
            "section": "vector",
            "case": f"N={n}",
            "steps_per_s": nat.rate,
            "ns_per_env_step": 1e9 * nat.sec_per_step,
            "vs SyncVectorEnv": nat.rate / syn.rate,
            "vs CartPole-v1 native": nat.rate / cart.rate,
            "two_threads_steps_per_s": two.rate,
            "two_over_one": two.rate / nat.rate,
            "two_threads_cores_busy": two.cpu_per_wall,
            "sync_steps_per_s": syn.rate,
            "cartpole_steps_per_s": cart.rate,
        }
        rows.append(row)
        lines.append(
            f"| {n} | {nat.rate:,.0f} | {1e9 * nat.sec_per_step:.0f} | "
            f"{row['vs SyncVectorEnv']:.1f} | {row['vs CartPole-v1 native']:.2f} | "
            f"{two.rate:,.0f} | {row['two_over_one']:.2f} | {two.cpu_per_wall:.2f} | "
            f"{syn.rate:,.0f} | {cart.rate:,.0f} |"
        )
    return rows, "\n".join(lines), by


WORKLOADS: tuple[tuple[str, dict[str, Any], float], ...] = (
    ("effort mode, uniform random actions (tables above)", {}, 1.0),
    ("effort mode, small random actions (x 0.1)", {}, 0.1),
    ("residual mode, uniform random residuals", {"action_mode": "residual"}, 1.0),
    ("residual mode, zero residual (the baseline controller)", {"action_mode": "residual"}, 0.0),
    ("effort mode, random actions, friction='none' (no events)", {"friction": "none"}, 1.0),
)


def workload_section(
    quick: bool, repeats: int
) -> tuple[list[dict[str, Any]], str, dict[str, Case]]:
    """The vector env at N = 4096, one thread, under other actions and settings: how much of its
    time the stick/slip events of random efforts take."""
    n = 4096
    budget = 0.1 if quick else 0.3
    cases = []
    for label, kwargs, scale in WORKLOADS:
        cases.append(vector_case(label, make_vec(ARM, n, **kwargs), n, budget, scale=scale))
    measure(cases, repeats)
    # The kernel's work per env step in each workload, counted with numba off (small batch).
    out = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "event_counts.py"), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    counts = list(json.loads(out.stdout).values())
    rows = []
    lines = [
        "| workload (N = 4096, 1 thread) | env-steps/s | ns / env-step "
        "| RK4 steps / env step | right-hand sides / env step |",
        "|---|---|---|---|---|",
    ]
    for c, k in zip(cases, counts, strict=True):
        rows.append(
            {
                "section": "workload",
                "case": c.name,
                "steps_per_s": c.rate,
                "rk4_per_env_step": k["rk4_steps"],
                "rhs_per_env_step": k["rhs"],
            }
        )
        lines.append(
            f"| {c.name} | {c.rate:,.0f} | {1e9 * c.sec_per_step:.0f} | {k['rk4_steps']:.2f} "
            f"| {k['rhs']:.2f} |"
        )
    return rows, "\n".join(lines), {c.name: c for c in cases}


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
    """``run(k)``: k steps of ``venv``'s compiled step alone (``vector.entry._step_chunk`` over
    every row, as the env calls it with one thread: kernel, task, autoreset; no action check, no
    Python infos), the actions cycling
    through ``acts``. It calls the vector env's private step as the env does;
    ``tests/test_benchmark_scripts.py`` checks that it still gives the env's states."""
    from prismatic_arm.vector import entry, output_block

    step_chunk = entry._step_chunk

    n = venv.num_envs
    # The env's own bundles for a one-thread next-step-autoreset step, made once (the env makes
    # fresh ones each step); the outputs are fresh each step below.
    _Y, _obs, resets, ends = venv._step_args(False)

    def run(k: int) -> None:
        for j in range(k):
            Y = output_block(task.N_Y, n)
            obs = np.empty((n, task.OBS_DIM), dtype=np.float32)
            step_chunk(
                0, n, tuple(venv._arm), tuple(resets), acts[j % len(acts)], Y.T, obs,
                tuple(ends), venv._B, 0,
            )  # fmt: skip

    return run


def kernel_section(quick: bool, repeats: int) -> tuple[list[dict[str, Any]], str]:
    n = 4096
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
    scale = rec._cfg[task.CFG_SCALE : task.CFG_SCALE + 3]
    recorded = []
    for a in rec_acts[32:]:
        u = np.clip(a.astype(np.float64), -1.0, 1.0) * scale
        recorded.append((rec._X.copy(), rec._S[:, task.S_MODE].copy(), u))
        rec.step(a)

    def replay_case(name: str, want: bool) -> Case:
        def run(k: int) -> None:
            for j in range(k):
                X, m, U = recorded[j % len(recorded)]
                integrate.step_batch(
                    rec._P, rec._C, X.copy(), m.copy(), U, task.DT, 1, out, status, want
                )

        return Case(name, run, n, budget)

    cases.append(replay_case("RK4 on the env's states, random efforts (Coulomb events)", False))
    cases.append(replay_case("  + end-of-step outputs (N, p, ...)", True))

    # The vectorized block step on the same recorded rows: every lane, valid or not (the rows
    # with an event inside the period are stepped again by the scalar path, not timed here).
    L = integrate.LANES
    filled = []
    for X, m, U in recorded:
        blocks = np.zeros((n // L, integrate.E_ROWS * L))
        for i in range(n):
            integrate.fill_lane(blocks[i // L], i % L, rec._P[i], rec._C[i], X[i], m[i], *U[i])
        filled.append(blocks)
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
            for b in range(blocks.shape[0]):
                integrate.speculate_block(blocks[b], task.DT, 1)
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

    # The locate block on the rows the block step leaves, gathered into full blocks as the env
    # gathers them, with the first RK4 step the block step took (integrate.locate_block: the
    # event located in vector lanes); timed per state of all n rows, so that it adds to the block
    # step's figure.
    aside = []
    for (X, m, U), blocks in zip(recorded, filled, strict=True):
        spec = blocks.copy()
        for b in range(spec.shape[0]):
            integrate.speculate_block(spec[b], task.DT, 1)
        left = np.flatnonzero(spec[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L] != 1.0)
        k = max(1, -(-left.size // L))
        located = np.zeros((k, integrate.E_ROWS * L))
        for j, i in enumerate(left):
            integrate.fill_lane(located[j // L], j % L, rec._P[i], rec._C[i], X[i], m[i], *U[i])
            integrate.take_first_step(located[j // L], j % L, spec[i // L], i % L)
        for j in range(left.size, k * L):
            integrate.copy_lane(located[j // L], 0, j % L)
        aside.append((located, left.size))
    locate_share = []
    sources = [located for located, _ in aside]
    locate_work = [located.copy() for located in sources]

    def locate_run(k: int) -> None:
        for j in range(k):
            used = aside[j % len(aside)][1]
            blocks = restored(j, sources, locate_work, work_rows)
            for b in range(blocks.shape[0]):
                integrate.locate_block(blocks[b], task.DT, 1)
            if len(locate_share) < len(aside) and used:
                valid = blocks[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L]
                locate_share.append(valid.ravel()[:used].mean())

    cases.append(
        Case("locate block on the rows the block step leaves (full blocks)", locate_run, n, budget)
    )

    # The task's fused step (kernel + outputs + observation + reward + metrics), same rows as
    # the env: the env at N = 4096 under random efforts, resets included, minus its Python.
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
        "| floating-point work | per RK4 physics step | per env step (RK4 + outputs + task) |",
        "|---|---|---|",
        f"| adds/multiplies (hand count) | ~{FLOPS_PER_RK4} | ~{FLOPS_PER_ENV_STEP} |",
        f"| divisions | ~{4 * DIVS_PER_RHS} | ~{5 * DIVS_PER_RHS} |",
        f"| sin + cos pairs | {4 * SINCOS_PER_RHS} | {SINCOS_PER_ENV_STEP} |",
        f"| log1p | 0 | {LOG1P_PER_ENV_STEP} |",
        f"| that work at the machine's rates below, summed (no overlap) | {model_rk4:.0f} ns "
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
    accel = dynamics._accel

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


def memory_section() -> tuple[list[dict[str, Any]], str]:
    rows = []
    lines = [
        "| N | kept arrays, bytes / env | allocated per step, bytes / env "
        "| tracemalloc at construction + reset, bytes / env |",
        "|---|---|---|---|",
    ]
    for kwargs, label in (({}, ""), ({"start": "random", "target": "random"}, ", random start")):
        for n in (1024, 16384):
            tracemalloc.start()
            base = tracemalloc.get_traced_memory()[0]
            env = PrismaticArmVectorEnv(n, **kwargs)  # type: ignore[arg-type]
            env.reset(seed=0)
            traced = tracemalloc.get_traced_memory()[0] - base
            tracemalloc.stop()
            nb = env.nbytes()
            row = {
                "section": "memory",
                "case": f"N={n}{label}",
                "kept_bytes_per_env": nb["kept"] / n,
                "per_step_bytes_per_env": nb["per_step"] / n,
                "tracemalloc_bytes_per_env": traced / n,
            }
            rows.append(row)
            lines.append(
                f"| {n}{label} | {nb['kept'] / n:.0f} | {nb['per_step'] / n:.0f} "
                f"| {traced / n:.0f} |"
            )
    return rows, "\n".join(lines)


# ---- Summary: the targets and where the time goes, from speed.csv ----

# The throughput targets of the speed and cold-start issues (N = 4096, one thread).
TARGET_MAKE_PENDULUM = 1.7  # one env through make, effort mode, × Pendulum-v1
TARGET_MAKE_REACHER = 4.0  # the same, × Reacher-v5
TARGET_VECTOR_RATE = 2_000_000  # env-steps/s
TARGET_VECTOR_CARTPOLE = 0.25  # × CartPole-v1's native vector env
TARGET_VECTOR_SYNC = 50.0  # × SyncVectorEnv of the single env
SUMMARY_N = 4096
BLOCK_RHS = 6  # right-hand sides per lane in the block step: first stage, break-away, RK4


def _missed(measured: float, target: float) -> str:
    if measured >= target:
        return "met"
    if measured >= target / 2:
        return f"missed by {100 * (1 - measured / target):.0f} %"
    return f"missed by {target / measured:.1f}×"


def summary_markdown(rows: list[dict[str, str]]) -> str:
    """The README's speed summary, from the rows of ``speed.csv`` (as written, strings): the
    targets against this run, where the time of a vector step goes, and the figures the prose
    quotes. ``tests/test_benchmark_scripts.py`` checks the README's copy against the committed
    CSV."""
    by = {(r["section"], r["case"]): r for r in rows}

    def num(section: str, case: str, key: str) -> float:
        return float(by[(section, case)][key])

    def mill(rate: float) -> str:
        return f"{rate / 1e6:.2f} million"

    make = ("single", f"{ARM} (effort), make")
    vs_pend = num(*make, "vs Pendulum-v1")
    has_reacher = by[make].get("vs Reacher-v5", "") != ""
    vs_reacher = num(*make, "vs Reacher-v5") if has_reacher else float("nan")
    residual = num("single", f"{ARM} (residual), make", "vs Pendulum-v1")
    vec = ("vector", f"N={SUMMARY_N}")
    rate = num(*vec, "steps_per_s")
    ns = num(*vec, "ns_per_env_step")
    sync = num(*vec, "vs SyncVectorEnv")
    cart = num(*vec, "vs CartPole-v1 native")
    work = {r["case"]: r for r in rows if r["section"] == "workload"}
    names = [label for label, _, _ in WORKLOADS]
    uniform, small, _, baseline, smooth = (work[n] for n in names)
    kern = {r["case"]: r for r in rows if r["section"] == "kernel"}

    def kns(prefix: str) -> float:
        return float(next(v for k, v in kern.items() if k.startswith(prefix))["ns_per_state_step"])

    scalar = kns("  + end-of-step outputs")
    block = kns("vectorized block step")
    fused = kns("fused compiled env step")
    whole = kns("whole vector env step (infos")
    calm = kns("whole vector env step, friction='none'")
    rhs_free, rhs_chain = (
        kns("one right-hand side, independent"),
        kns("one right-hand side, chained"),
    )
    valid = float(kern["block step valid share"]["share"])
    locate = kns("locate block")
    located = float(kern["locate block valid share"]["share"])
    two = {n: num("vector", f"N={n}", "two_over_one") for n in (1024, 4096, 16384)}
    busy = [num("vector", f"N={n}", "two_threads_cores_busy") for n in (1024, 4096, 16384)]
    reacher = f", {vs_reacher:.2f}×" if has_reacher else " (Reacher-v5 not installed)"
    make_ok = _missed(vs_pend, TARGET_MAKE_PENDULUM)
    if has_reacher and vs_reacher < TARGET_MAKE_REACHER:
        make_ok += "; Reacher-v5: " + _missed(vs_reacher, TARGET_MAKE_REACHER)
    sync_ns = ns * sync / 1e3
    cart_ns = ns * cart
    bound = "its work rather than by latency" if rhs_chain < 1.15 * rhs_free else "latency"
    lines = [
        f"**Against the targets** (N = {SUMMARY_N}, one thread, default settings and accuracy, "
        "random actions; `results/speed.csv` of the run above):",
        "",
        "| target | measured | |",
        "|---|---|---|",
        f"| one env through `make`, effort: ≥ {TARGET_MAKE_PENDULUM}× Pendulum-v1 and "
        f"≥ {TARGET_MAKE_REACHER:.0f}× Reacher-v5 | {vs_pend:.2f}×{reacher} | {make_ok} |",
        f"| one env through `make`, residual: ≥ 1× Pendulum-v1 | {residual:.2f}× "
        f"| {_missed(residual, 1.0)} |",
        f"| vector env: ≥ {TARGET_VECTOR_RATE:,} env-steps/s | {rate:,.0f} ({ns:.0f} ns) under "
        f"uniform random efforts; {mill(float(small['steps_per_s']))} under small random "
        f"efforts, {mill(float(baseline['steps_per_s']))} under the residual baseline "
        f"| {_missed(rate, TARGET_VECTOR_RATE)} under uniform random efforts |",
        f"| vector env: ≥ {TARGET_VECTOR_CARTPOLE}× CartPole-v1's native vector env "
        f"| {cart:.2f}× (CartPole: {cart_ns:.0f} ns per env-step, so the target is "
        f"{cart_ns / TARGET_VECTOR_CARTPOLE:.0f} ns) "
        f"| {_missed(cart, TARGET_VECTOR_CARTPOLE)} |",
        f"| vector env: ≥ {TARGET_VECTOR_SYNC:.0f}× `SyncVectorEnv` of this env | {sync:.0f}× "
        f"(Sync: {sync_ns:.0f} µs per env-step) | {_missed(sync, TARGET_VECTOR_SYNC)} |",
        f"| 1 → 2 threads | {two[4096]:.2f}× at N = 4096 ({two[1024]:.2f}×, {two[16384]:.2f}× at "
        f"1024, 16384), {min(busy):.2f}–{max(busy):.2f} cores busy | measured |",
        "",
        f"**Where the time goes** (N = {SUMMARY_N} under uniform random efforts, ns per "
        "env-step, the same run):",
        "",
        "| | ns |",
        "|---|---|",
        f"| the scalar kernel alone on the env's states (RK4, events located, outputs) "
        f"| {scalar:.0f} |",
        f"| the vectorized block step alone on the same rows, every lane ({BLOCK_RHS} "
        f"right-hand sides) | {block:.0f} |",
        f"| share of lanes it leaves valid (no event inside the period) | {100 * valid:.0f} % |",
        f"| the locate block alone on the rows it leaves, in full blocks | {locate:.0f} |",
        f"| share of those rows the locate block takes (one event located) | "
        f"{100 * located:.1f} % |",
        "| the fused compiled env step (block step, locate block, scalar step of the rows "
        f"left, task, autoreset) | {fused:.0f} |",
        f"| the whole vector env step (+ Python: infos, fresh arrays) | {whole:.0f} |",
        f'| the same env step with `friction="none"` (no stick/slip events) | {calm:.0f} |',
        "",
        f"One scalar right-hand side (M, c, g, N, the friction–N solve) costs {rhs_free:.0f} ns "
        f"on independent states and {rhs_chain:.0f} ns chained on the previous one's result as "
        f"inside RK4, so the scalar kernel is bound by {bound}; in vector lanes the same work "
        f"costs about {block / BLOCK_RHS:.0f} ns per right-hand side. In "
        f"{100 * (1 - valid):.0f} % of the lanes the slider stops or reverses inside the period; "
        "such a row costs the block step's lane plus a lane of the locate block, which "
        "locates the event as the scalar stepper does, in vector lanes, and takes "
        f"{100 * located:.1f} % of them (the others take the scalar step): under uniform "
        "random efforts an env step does "
        f"{float(uniform['rk4_per_env_step']):.2f} RK4 steps and "
        f"{float(uniform['rhs_per_env_step']):.1f} right-hand sides, against "
        f"{float(smooth['rk4_per_env_step']):.2f} and {float(smooth['rhs_per_env_step']):.1f} "
        f"without friction events. Under actions a policy is likelier to take the events are "
        f"rarer: {mill(float(small['steps_per_s']))} env-steps/s with small random efforts "
        f"(× 0.1), {mill(float(baseline['steps_per_s']))} with the residual baseline "
        f"({float(baseline['rk4_per_env_step']):.2f} RK4 steps per env step).",
    ]
    return "\n".join(lines) + "\n"


# ---- Main ----


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter timings, fewer repeats")
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    args = ap.parse_args()
    repeats = 3 if args.quick else 7
    started = time.strftime("%Y-%m-%d %H:%M:%S")
    load0 = os.getloadavg()

    single_rows, single_md = single_env_section(args.quick, repeats)
    print(single_md, "\n", flush=True)
    vector_rows, vector_md, _ = vector_section(args.quick, repeats)
    print(vector_md, "\n", flush=True)
    workload_rows, workload_md, _ = workload_section(args.quick, repeats)
    print(workload_md, "\n", flush=True)
    kernel_rows, kernel_md = kernel_section(args.quick, repeats)
    print(kernel_md, "\n", flush=True)
    memory_rows, memory_md = memory_section()
    print(memory_md, flush=True)
    load1 = os.getloadavg()

    machine = (
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; Python "
        f"{platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
        f"gymnasium {gym.__version__}; load average {load0[0]:.1f} at the start, "
        f"{load1[0]:.1f} at the end"
    )
    command = "python benchmarks/speed.py" + (" --quick" if args.quick else "")
    busy = max(r["two_threads_cores_busy"] for r in vector_rows)
    threads_note = (
        f"\nWith 2 threads at most {busy:.2f} cores were busy, so the 2-thread column does not "
        "measure scaling in this run: either the threaded step ran on one thread, or the second "
        "core was taken by other work (see the load average above).\n"
        if busy < 1.5
        else ""
    )
    md = f"""# Speed

Measured by `{command}` on {started} ({machine}). Medians of {repeats} interleaved repeats;
ratios are of medians from this run. Random actions; wall-clock time; one thread unless said.

## One env, steps/s

{single_md}

## Vector env, env-steps/s (PrismaticArm-v0, random efforts, autoreset)

{vector_md}
{threads_note}

## Vector env under other workloads

{workload_md}

## Where the time goes, and the kernel against the machine

{kernel_md}

## Memory per env of the vector env

{memory_md}
"""
    rows = single_rows + vector_rows + workload_rows + kernel_rows + memory_rows
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    # The CSV's cells, as csv.DictReader gives them back: the summary reads these, so that the
    # summary in results/speed.md can be checked against the committed CSV.
    cells = [
        {
            k: (f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k])) if k in r else ""
            for k in keys
        }
        for r in rows
    ]
    summary = summary_markdown(cells)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "speed.md").write_text(f"{md}\n## Summary\n\n{summary}")
    with open(args.out / "speed.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(cells)
    print(f"\n{summary}\nwrote {args.out / 'speed.md'} and {args.out / 'speed.csv'}")


if __name__ == "__main__":
    main()
