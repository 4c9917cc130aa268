"""The command line: ``prismatic-arm benchmark`` (also ``python -m prismatic_arm benchmark``).

* ``prismatic-arm benchmark [--out DIR] [--quick] [--no-figures] [--quiet]``: Table 1 in every
  setting, the baseline on every registered variant, the speed sweep and the bearing study; writes
  the tables
  (Markdown and CSV) and the figures (PNG) to ``DIR`` (default ``results/``), with one progress
  line per run on stderr.
* ``prismatic-arm evaluate ID [--law exact|paper] [--sampled] [--episodes N] [--seed S]
  [--max-episode-steps T] [--paper] [--kinematics K] [--friction F]``: the baseline on one id
  (drawn starts and targets, or with ``--paper`` the paper's manoeuvre), its summary as JSON on
  stdout.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

from prismatic_arm.params import FRICTION_MODELS, KINEMATICS


def _progress(quiet: bool) -> Any:
    if quiet:
        return None

    def say(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    return say


def _benchmark(args: argparse.Namespace) -> int:
    from prismatic_arm.results import run_benchmark

    run_benchmark(
        out=args.out, quick=args.quick, figures=not args.no_figures, progress=_progress(args.quiet)
    )
    return 0


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def _evaluate(args: argparse.Namespace) -> int:
    from prismatic_arm.controllers import PDBaseline
    from prismatic_arm.evaluation import evaluate
    from prismatic_arm.variants import PAPER_MANOEUVRE

    kw: dict[str, Any] = {"action_mode": "effort" if args.sampled else "residual"}
    if not args.sampled:
        kw["controller"] = args.law
    if args.kinematics:
        kw["kinematics"] = args.kinematics
    if args.friction:
        kw["friction"] = args.friction
    if args.paper:
        kw.update(PAPER_MANOEUVRE)
    res = evaluate(
        lambda env: PDBaseline(env, args.law, sampled=args.sampled),
        args.env_id,
        n_episodes=args.episodes,
        seed=args.seed,
        env_kwargs=kw,
        max_episode_steps=args.max_episode_steps,
        record=False,
    )
    summary = {k: _json_safe(v) for k, v in res.summary().items()}
    print(json.dumps({"env_id": args.env_id, "env_kwargs": kw, **summary}, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from prismatic_arm.settings import CONTROLLERS  # the laws an env runs in residual mode

    parser = argparse.ArgumentParser(
        prog="prismatic-arm",
        description="The paper's PD baseline on the prismatic-arm environments: Table 1, "
        "Fig. 3 and the benchmark over every registered variant.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    b = sub.add_parser(
        "benchmark",
        help="run the whole benchmark and write tables and figures",
        description="Table 1 in every setting, the baseline on every registered variant, the "
        "speed sweep and the bearing study; tables as Markdown and CSV, figures as PNG.",
    )
    b.add_argument("--out", default="results", help="output folder (default: results)")
    b.add_argument("--quick", action="store_true", help="fewer speed-sweep points")
    b.add_argument("--no-figures", action="store_true", help="write the tables only")
    b.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    b.set_defaults(func=_benchmark)

    e = sub.add_parser(
        "evaluate",
        help="evaluate the PD baseline on one id and print its summary as JSON",
        description="Evaluate the PD baseline on a registered id (episode k resets with seed + k).",
    )
    e.add_argument("env_id", help="a registered id, e.g. PrismaticArm-IC3-0.15-v0")
    e.add_argument("--law", choices=CONTROLLERS, default="exact", help="default: exact")
    e.add_argument(
        "--sampled",
        action="store_true",
        help="hold the law's efforts over each step (effort mode) instead of running it in the "
        "loop (residual mode)",
    )
    e.add_argument("--episodes", type=int, default=1, help="number of episodes (default 1)")
    e.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    e.add_argument("--max-episode-steps", type=int, default=None, help="horizon in steps")
    e.add_argument(
        "--paper",
        action="store_true",
        help="the paper's manoeuvre (start and target fixed) instead of drawn ones",
    )
    e.add_argument("--kinematics", choices=KINEMATICS, default=None)
    e.add_argument("--friction", choices=FRICTION_MODELS, default=None)
    e.set_defaults(func=_evaluate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``prismatic-arm``; returns the exit status."""
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
