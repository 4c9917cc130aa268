"""Evaluate trained policies against the PD baseline on the held-out episodes of the protocol.

From the repository root::

    python agents/evaluate.py runs/sweeps/ppo-residual/runs/*/stage1 --split test --write
    python agents/evaluate.py agents/policies/ppo-residual --split test --episodes 5

Every policy (a run folder or a committed policy folder: ``config.yml``, the model, its
``VecNormalize`` statistics) and the baseline (the continuous exact PD + gravity + friction
compensation law, the zero residual of ``action_mode="residual"``) run the same episodes of
``prismatic_arm.protocol``: the first ``--episodes`` episodes of ``--split`` on every id of
``protocol.EVAL_IDS``. Each policy runs on the env kwargs it was trained with (without the
training-only ``max_episode_steps``: the horizon is the registered 3000 steps), inside its
config's features, the stack it was trained on (``agents.policy.TrainedPolicy.wrap_env``).
``--model`` picks the model file of a run folder: ``best_model.zip`` (default; chosen on the
validation split during training, with ``best_vecnormalize.pkl``) or ``model.zip`` (the last).

Printed, and with ``--write`` written to each policy folder: ``eval_<split>.csv`` (one row per
episode and id, paired with the baseline's episode: settling times, overshoot, final error, the
ratio to the baseline, the bang-bang multiple, the target's criteria) and ``eval_<split>.json``
(the per-id and pooled summaries of ``protocol.summarize``). Use the test split once per
committed policy, after every choice is made.

A missing folder or file, a corrupt model, bad YAML or a config naming an unknown algorithm, id
or feature ends with one line on stderr and exit status 2 (``--debug``: the traceback).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import torch  # noqa: E402

from agents.common import UserError, run_script  # noqa: E402
from agents.policy import TrainedPolicy, load_policy  # noqa: E402
from prismatic_arm import protocol  # noqa: E402

#: The summary keys printed per id.
PRINTED = ("success", "meets", "on_target", "target", "median_ratio", "median_bb_multiple")


def model_files(run: Path, model: str) -> tuple[str, str]:
    """(model file, statistics file) of ``run`` for ``--model``: the best (validation) one where
    the run folder has it, else ``model.zip``."""
    if model == "best_model.zip" and (run / "best_model.zip").exists():
        return "best_model.zip", "best_vecnormalize.pkl"
    return "model.zip", "vecnormalize.pkl"


def load(run: Path, model: str) -> TrainedPolicy:
    """The policy of a run or policy folder, with ``--model``'s files."""
    model_file, stats = model_files(run, model)
    return load_policy(run, model_file, stats)


def evaluate_policy(
    policy: TrainedPolicy,
    split: str,
    n_episodes: int,
    baselines: dict[str, protocol.SplitResult] | None = None,
) -> tuple[list[dict[str, Any]], dict[str, dict[str, float]]]:
    """(rows, summaries) of ``policy`` on ``split``: one paired row per episode and id, and
    ``protocol.summarize`` per id and pooled (``"all"``). ``baselines``: the baseline's runs by
    id, reused where present and filled where missing (``protocol.evaluate_ids``)."""
    by_id = protocol.evaluate_ids(
        policy, split, n_episodes, policy.env_kwargs, baselines, name=policy.name
    )
    rows = [
        {"policy": policy.name, "split": split, **p.row()}
        for pairs in by_id.values()
        for p in pairs
    ]
    summaries = {env_id: protocol.summarize(pairs) for env_id, pairs in by_id.items()}
    summaries["all"] = protocol.summarize([p for pairs in by_id.values() for p in pairs])
    return rows, summaries


def write(run: Path, split: str, rows: list[dict[str, Any]], summaries: dict[str, Any]) -> None:
    with open(run / f"eval_{split}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(run / f"eval_{split}.json", "w") as f:
        json.dump(summaries, f, indent=1, sort_keys=True)


def main(argv: list[str] | None = None) -> dict[str, dict[str, dict[str, float]]]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("policies", nargs="+", help="run folders or agents/policies/<name>/")
    p.add_argument("--split", choices=tuple(protocol.SPLITS), default="validation")
    p.add_argument("--episodes", type=int, default=protocol.N_EPISODES, help="episodes per id")
    p.add_argument(
        "--model",
        choices=("best_model.zip", "model.zip"),
        default="best_model.zip",
        help="model of a run folder (default: the best on the validation split)",
    )
    p.add_argument("--write", action="store_true", help="write eval_<split>.{csv,json}")
    p.add_argument("--debug", action="store_true", help="show the traceback of a user error")
    args = p.parse_args(argv)
    if not 1 <= args.episodes <= protocol.SPLITS[args.split][1] - protocol.SPLITS[args.split][0]:
        raise UserError(f"--episodes must be between 1 and 1000, got {args.episodes}")
    torch.set_num_threads(1)
    policies = [load(Path(folder), args.model) for folder in args.policies]  # all, before any run
    baselines: dict[str, protocol.SplitResult] = {}  # run once, for every policy
    out = {}
    for folder, policy in zip(args.policies, policies, strict=True):
        run = Path(folder)
        rows, summaries = evaluate_policy(policy, args.split, args.episodes, baselines)
        out[str(run)] = summaries
        print(f"{run} ({args.split}, {args.episodes} episodes per id):")
        for env_id, s in summaries.items():
            print(f"  {env_id:<26} " + "  ".join(f"{k} {s[k]:.3f}" for k in PRINTED))
        if args.write:
            write(run, args.split, rows, summaries)
    return out


if __name__ == "__main__":
    sys.exit(run_script(main))
