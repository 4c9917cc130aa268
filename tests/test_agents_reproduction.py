"""The committed policies and laws reproduce their recorded test rows through the protocol.

Which results are exact on every machine, and which are not
-----------------------------------------------------------
**Exact, bit for bit, on every x86-64 processor:** the episodes (each reset seed's start, target
and I_C3), each episode's bang-bang bound, the baseline's rows, and every row of a law without a
network (the ``law-*`` rows of ``agents/results/``: controllers of ``prismatic_arm.controllers``).
The kernel is compiled without fast-math (no contraction into fused multiply-adds, no
reassociation) and calls no libm function (its own sin, cos and log1p: ``prismatic_arm._sincos``,
``prismatic_arm._log1p``), so it performs the same IEEE-754 operations in the same order wherever
it runs; the laws are float64 NumPy on the kernel's outputs. Checked: the law rows, recorded on
an AVX-512 machine, are reproduced bit for bit on an AVX2 machine without AVX-512.

**Not exact across processors:** the rows of a policy with a network. Torch's float32 products
take other SIMD kernels on another processor (another order of the sums), so the actions differ
in their last bits, and the closed loop carries that into the trajectory. On the machine that
recorded them the rows are reproduced exactly; on any other this test asks for what a
last-bit difference of the actions can change and no more:

* every settling time within one control step (:data:`STEP_TOLERANCE`), or never settled on
  both; the same status and termination, and the step a terminated episode ends on within one;
* each per-episode criterion (success, meets, on target, all) different on at most
  :data:`FLIPS` of the 100 episodes;
* the numbers the report prints (``agents/results/results.md``, ``results.csv`` at the digits
  ``agents.report.printed`` gives) unchanged, for the id and for the pooled "all four" row, with
  the reproduced episodes in place of the recorded ones.

Measured on an AVX2 machine against the AVX-512 recordings: the committed PPO policies and
``sac-scheduled3`` are within one step (most of them exact), with no criterion changed and every
printed number unchanged. The configurations whose closed loop is sensitive to the last bits
(``ppo-effort`` and ``sac-effort``, which leave the travel or never settle, and ``sac-larger``,
``sac-residual`` and ``td3-residual``) moved settling times by seconds, or the step an episode
ends on by two, and ``sac-residual`` changed printed shares: they are rows of the report, with
their per-episode files, and no committed weights.
"""

from __future__ import annotations

import csv
import functools
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")

from agents import common, report  # noqa: E402
from agents.policy import load_policy  # noqa: E402
from prismatic_arm import protocol  # noqa: E402
from prismatic_arm.scenario import DT  # noqa: E402

torch.set_num_threads(1)

POLICIES = sorted(p for p in (ROOT / "agents" / "policies").glob("*") if p.is_dir())
#: The fixed laws of the report: a package controller each (``agents.report.law_policy``).
LAWS = sorted(p for p in report.RESULTS.glob("law-*") if (p / "config.yml").is_file())
#: The id reproduced (one of the four, to keep the test short; its 100 test episodes run in one
#: batch as recorded: the network's float32 products depend in their last bits on the batch
#: size too).
ENV_ID = protocol.EVAL_IDS[1]
#: A settling time is a multiple of the control step: a last-bit difference of the actions that
#: moves the instant the error enters its band for good moves it by one step.
STEP_TOLERANCE = DT
#: Episodes (of 100) on which a criterion may differ. A settling time one step apart moves the
#: ratio to the baseline by at most 0.01 s over the baseline's settling time (about 0.2 % of it)
#: and the final error and overshoot by as little, so a criterion can change only on an episode
#: that sits on its edge: the committed policies' recorded rows hold at most two per id within
#: one step of the speed criterion. The printed numbers (below) must not change at all.
FLIPS = 2
CRITERIA = ("success", "meets", "on_target", "target")
SETTLING = ("settling_time_q1", "settling_time_q2", "settling_time_q3")
#: Columns fixed by the episode and the baseline alone (the report keeps them once, in
#: ``results/episodes.csv``): exact on every machine.
EPISODE_COLUMNS = report.EPISODE_COLUMNS


def recorded_path(path: Path) -> Path:
    """The recorded test rows of a committed policy or law: its report folder's
    ``seed<k>/eval_test.csv.gz`` (the seed of its ``config.yml``), or its own for a law (one
    run)."""
    if path in LAWS:
        return path / report.EVAL_FILE
    seed = common.load_config(path)["seed"]
    return report.RESULTS / path.name / f"seed{seed}" / report.EVAL_FILE


@functools.cache
def _recorded_results() -> dict[str, list[list[dict[str, Any]]]]:
    """``agents.report.load_results()``, read once per process."""
    return report.load_results()


@functools.cache
def _baseline(env_id: str, n_episodes: int) -> protocol.SplitResult:
    """The baseline on the first test episodes of ``env_id``, run once per process."""
    return protocol.run_baseline(env_id, "test", n_episodes)


Rows = list[dict[str, str]]


def reproduce(path: Path, env_id: str = ENV_ID) -> tuple[Rows, Rows]:
    """(reproduced, recorded) rows of ``env_id``'s test episodes, as the CSV holds them
    (strings)."""
    want = [r for r in report.read_evaluation(recorded_path(path)) if r["env_id"] == env_id]
    if path in LAWS:
        policy, env_kwargs = report.law_policy(path.name)
    else:
        policy = load_policy(path)
        env_kwargs = policy.env_kwargs
    base = _baseline(env_id, len(want))
    res = protocol.run_split(policy, env_id, "test", len(want), env_kwargs, name=path.name)
    got = [{k: str(v) for k, v in p.row().items()} for p in protocol.compare(res, base)]
    assert len(got) == len(want) == protocol.N_EPISODES
    return got, want


def printed_changes(label: str, seed_index: int, got: Rows, env_id: str = ENV_ID) -> list[str]:
    """The report's printed cells (``results.csv`` at the printed digits) of ``label`` on
    ``env_id`` and on "all" that change when ``got`` replaces the recorded rows of run
    ``seed_index``; only the metrics whose column changed are recomputed (the others are the
    recorded computation itself)."""
    runs = _recorded_results()[label]
    by_key = {(r["env_id"], r["seed"]): r for r in report.parse_rows(got)}
    new = [list(rows) for rows in runs]
    new[seed_index] = [by_key.get((r["env_id"], r["seed"]), r) for r in new[seed_index]]
    with open(report.RESULTS / "results.csv") as f:
        table = {(r["label"], r["env_id"]): r for r in csv.DictReader(f)}
    changes = []
    for scope in (env_id, "all"):
        want = table[(label, scope)]
        for name, (column, kind, _) in report.METRICS.items():
            old = [[r[column] for r in rows if scope in ("all", r["env_id"])] for rows in runs]
            now = [[r[column] for r in rows if scope in ("all", r["env_id"])] for rows in new]
            if old == now:
                continue
            matrix = np.array(now, dtype=np.float64)
            cell = report.printed(name, *report.interval({label: matrix}, kind)[label])
            was = report.printed(
                name, *(float(want[k]) for k in (name, f"{name}_low", f"{name}_high"))
            )
            if cell != was:
                changes.append(f"{scope} {name}: {was} -> {cell}")
    return changes


@pytest.mark.parametrize("path", POLICIES + LAWS, ids=[p.name for p in POLICIES + LAWS])
def test_committed_policy_reproduces_its_recorded_test_evaluation(path: Path) -> None:
    got, want = reproduce(path)
    for g, w in zip(got, want, strict=True):
        for key in EPISODE_COLUMNS:  # the episodes and the baseline: exact everywhere
            assert g[key] == w[key], (w["seed"], key)
    if path in LAWS:  # no network: every column exact everywhere
        assert got == [{k: w[k] for k in g} for g, w in zip(got, want, strict=True)]
        return
    for g, w in zip(got, want, strict=True):
        for key in ("status", "terminated"):
            assert g[key] == w[key], (w["seed"], key)
        # An episode that leaves the travel ends there: that step moves as a settling time does.
        assert abs(int(g["length"]) - int(w["length"])) <= 1, (w["seed"], "length")
        for key in SETTLING:
            a, b = float(g[key]), float(w[key])
            if math.isinf(a) or math.isinf(b):
                assert a == b, (w["seed"], key, b, a)
            else:  # k * DT in floating point: a few ulps off an exact multiple
                assert abs(a - b) <= STEP_TOLERANCE + 1e-9, (w["seed"], key, b, a)
    for key in CRITERIA:
        flipped = [w["seed"] for g, w in zip(got, want, strict=True) if g[key] != w[key]]
        assert len(flipped) <= FLIPS, (key, flipped)
    cfg = common.load_config(path)
    seeds = [p.parent.name for p in report.label_evaluations(report.RESULTS / path.name)]
    changes = printed_changes(path.name, seeds.index(f"seed{cfg['seed']}"), got)
    assert not changes, changes
