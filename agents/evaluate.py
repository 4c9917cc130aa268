"""Evaluate trained policies and the PD baseline on every registered variant, the same way.

From the repository root::

    python agents/evaluate.py agents/policies/*/ --n-episodes 5 --seed 0 --write

Every policy, and the baseline (``PDBaseline(env, "exact")``: the continuous-time exact PD +
gravity + friction-compensation law, the zero residual of ``action_mode="residual"``), runs
through ``prismatic_arm.evaluation.evaluate`` on each id of ``prismatic_arm.VARIANT_IDS``, with
its own env kwargs (a trained policy's are those it was trained with, without the training-only
``max_episode_steps``: the horizon is the registered 2500 steps). Episode ``k`` resets with
``seed + k`` for every policy, so the RandomIC3 episodes of a policy and of the baseline draw the
same I_C3.

Printed and (with ``--write``) written to each policy folder as ``eval.md`` (table),
``eval.csv`` (one row per episode) and ``eval.json`` (summaries, which the tests reproduce),
and to ``agents/results.md`` (all policies and the baseline): settling time and overshoot of
each coordinate, success rate, return, the settling time as a multiple of the bang-bang bound
(``agents/lower_bound.py``), the largest applied effort as a fraction of its limit, and whether
each episode meets the issue's target against the baseline's episode with the same seed:
settling time at most a quarter of the baseline's (largest over the three coordinates), no
larger overshoot on any coordinate, not terminated.
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

import prismatic_arm  # noqa: E402
from agents.lower_bound import bang_bang_bound  # noqa: E402
from agents.policy import load_policy  # noqa: E402
from prismatic_arm import task  # noqa: E402
from prismatic_arm.controllers import PDBaseline  # noqa: E402
from prismatic_arm.evaluation import COORDS, EpisodeRecord, EvaluationResult, evaluate  # noqa: E402

#: The baseline's env kwargs: residual mode with the exact in-the-loop law, zero residual.
BASELINE_ENV_KWARGS: dict[str, Any] = {"action_mode": "residual", "controller": "exact"}
#: Fraction of the baseline's settling time the target allows.
TARGET_FRACTION = 0.25
LIMITS = np.asarray(task.DEFAULT_EFFORT_LIMITS)


@functools.cache
def t_bb(I_C3: float) -> float:
    """The bang-bang bound [s] for slider inertia I_C3 [kg·m²]."""
    return bang_bang_bound(I_C3).t_bb


@dataclass
class Evaluated:
    """One policy's evaluation on every variant."""

    name: str
    env_kwargs: dict[str, Any]
    results: dict[str, EvaluationResult]


def evaluate_baseline(n_episodes: int, seed: int) -> Evaluated:
    results = {
        env_id: evaluate(
            lambda env: PDBaseline(env, law="exact", sampled=False),
            env_id,
            n_episodes=n_episodes,
            seed=seed,
            env_kwargs=BASELINE_ENV_KWARGS,
        )
        for env_id in prismatic_arm.VARIANT_IDS
    }
    return Evaluated("baseline", dict(BASELINE_ENV_KWARGS), results)


def evaluate_policy(path: Path, n_episodes: int, seed: int) -> Evaluated:
    policy = load_policy(path)
    results = {
        env_id: evaluate(
            policy, env_id, n_episodes=n_episodes, seed=seed, env_kwargs=policy.env_kwargs
        )
        for env_id in prismatic_arm.VARIANT_IDS
    }
    return Evaluated(policy.name, policy.env_kwargs, results)


def meets_target(ep: EpisodeRecord, base: EpisodeRecord) -> bool:
    """The issue's target for one episode against the baseline's episode with the same seed."""
    if ep.terminated or not ep.success or ep.I_C3 != base.I_C3:
        return False
    fast = ep.max_settling_time <= TARGET_FRACTION * base.max_settling_time
    return bool(fast and np.all(ep.overshoot <= base.overshoot))


def effort_fraction(ep: EpisodeRecord) -> NDArray[np.float64]:
    """The largest |applied effort| / limit per actuator over the episode's recorded steps
    (the efforts at the end of each control step)."""
    return np.asarray(np.abs(ep.efforts).max(axis=0) / LIMITS)


def summarize(ev: Evaluated, base: Evaluated) -> list[dict[str, Any]]:
    """One row per variant: means over the episodes, and the target check."""
    rows = []
    for env_id, res in ev.results.items():
        s = res.summary()
        eps = res.episodes
        beps = base.results[env_id].episodes
        row: dict[str, Any] = {"policy": ev.name, "env_id": env_id}
        row.update({k: s[k] for k in s})
        row["I_C3_mean"] = float(np.mean([e.I_C3 for e in eps]))
        row["t_bb_multiple"] = float(np.mean([e.max_settling_time / t_bb(e.I_C3) for e in eps]))
        row["target_settling_time"] = TARGET_FRACTION * float(
            np.mean([b.max_settling_time for b in beps])
        )
        frac = np.max([effort_fraction(e) for e in eps], axis=0)
        for j, name in enumerate(("M01", "M12", "F23")):
            row[f"effort_fraction_{name}"] = float(frac[j])
        row["meets_target"] = float(
            np.mean([meets_target(e, b) for e, b in zip(eps, beps, strict=True)])
        )
        rows.append(row)
    return rows


def _f(x: float, nd: int = 2) -> str:
    return f"{x:.{nd}f}" if math.isfinite(x) else "∞"


def _g(x: float) -> str:
    return "0" if x == 0.0 else f"{x:.2g}"


def markdown(rows: list[dict[str, Any]], base_rows: dict[str, dict[str, Any]]) -> str:
    head = (
        "| policy | variant | settling time q1, q2, q3 [s] | max [s] | target [s] | "
        "× t_bb | overshoot q1, q2, q3 (baseline) | success | return | max effort / limit | "
        "meets target |\n|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in rows:
        b = base_rows[r["env_id"]]
        settle = ", ".join(_f(r[f"settling_time_{c}"]) for c in COORDS)
        over = ", ".join(f"{_g(r[f'overshoot_{c}'])} ({_g(b[f'overshoot_{c}'])})" for c in COORDS)
        eff = ", ".join(f"{r[f'effort_fraction_{n}']:.2f}" for n in ("M01", "M12", "F23"))
        target = "—" if r["policy"] == "baseline" else _f(r["target_settling_time"])
        meets = "—" if r["policy"] == "baseline" else f"{r['meets_target']:.0%}"
        lines.append(
            f"| {r['policy']} | `{r['env_id']}` | {settle} | {_f(r['max_settling_time'])} | "
            f"{target} | {_f(r['t_bb_multiple'], 1)} | {over} | {r['success_rate']:.0%} | "
            f"{r['return_mean']:.1f} | {eff} | {meets} |"
        )
    return head + "\n".join(lines) + "\n"


def write_policy_files(
    path: Path, ev: Evaluated, rows: list[dict[str, Any]], md: str, n: int, seed: int
) -> None:
    with open(path / "eval.md", "w") as f:
        f.write(
            f"# Evaluation of `{ev.name}`\n\n`python agents/evaluate.py {path.relative_to(ROOT)} "
            f"--n-episodes {n} --seed {seed} --write`; env kwargs {ev.env_kwargs}.\n\n{md}"
        )
    episode_rows = [row for res in ev.results.values() for row in res.to_rows()]
    with open(path / "eval.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(episode_rows[0]))
        w.writeheader()
        w.writerows(episode_rows)
    record = {
        "n_episodes": n,
        "seed": seed,
        "env_kwargs": ev.env_kwargs,
        "summaries": {res.env_id: res.summary() for res in ev.results.values()},
        "rows": rows,
    }
    with open(path / "eval.json", "w") as f:
        json.dump(record, f, indent=1)


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("policies", nargs="*", help="run folders or agents/policies/<name>/")
    p.add_argument("--n-episodes", type=int, default=5, help="episodes per variant")
    p.add_argument("--seed", type=int, default=0, help="episode k resets with seed + k")
    p.add_argument(
        "--write", action="store_true", help="write eval.{md,csv,json} and agents/results.md"
    )
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    base = evaluate_baseline(args.n_episodes, args.seed)
    base_rows = summarize(base, base)
    by_id = {r["env_id"]: r for r in base_rows}
    all_rows = list(base_rows)
    for path in map(Path, args.policies):
        ev = evaluate_policy(path, args.n_episodes, args.seed)
        rows = summarize(ev, base)
        all_rows += rows
        if args.write:
            write_policy_files(
                path.resolve(), ev, rows, markdown(rows, by_id), args.n_episodes, args.seed
            )
    md = markdown(all_rows, by_id)
    print(md)
    if args.write and args.policies:
        with open(ROOT / "agents" / "results.md", "w") as f:
            f.write(
                "# Results: trained policies and the PD baseline on every variant\n\n"
                f"`python agents/evaluate.py {' '.join(args.policies)} --n-episodes "
                f"{args.n_episodes} --seed {args.seed} --write`\n\n{md}"
            )
    return md


if __name__ == "__main__":
    main()
