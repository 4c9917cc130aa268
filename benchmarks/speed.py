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
   physics step per state, with an estimate of its floating-point work and the machine's
   measured throughput of that kind of work, so the figure can be read against what the
   machine can do (``speed_profile.py``, on the engine's public hooks).
5. **Memory per env** of the vector env: its arrays / N, cross-checked by tracemalloc.

``speed.md`` ends with the **summary** (``speed_summary.summary_markdown``: the targets against
this run, where the time of a vector step goes), which the documentation includes.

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
import platform  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import gymnasium as gym  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))  # its sibling modules, run or loaded
from speed_profile import kernel_section  # noqa: E402
from speed_summary import summary_markdown  # noqa: E402
from timing import WORKLOADS, Case, measure, single_case, vector_case  # noqa: E402

import prismatic_arm  # noqa: E402, F401  (registers the ids)
from prismatic_arm.vector import PrismaticArmVectorEnv, make_vec  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ARM = "PrismaticArm-v0"
VECTOR_NS = (1, 64, 1024, 4096, 16384)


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
