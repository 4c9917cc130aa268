"""The command line: ``prismatic-arm`` (also ``python -m prismatic_arm``).

* ``prismatic-arm benchmark [--out DIR] [--quick] [--no-figures] [--quiet]``: Table 1 in every
  setting, the baseline on every registered variant, the speed sweep and the bearing study; writes
  the tables (Markdown and CSV) and the figures (PNG) to ``DIR`` (default ``results/``), with one
  progress line per run on stderr.
* ``prismatic-arm evaluate ID [--controller baseline|braking|scheduled] [--split S]
  [--episodes N] [--max-episode-steps T] [--law exact|paper] [--paper] [--kinematics K]
  [--friction F] [--env-kwarg KEY=VALUE ...]``: a controller on the protocol's episodes of one
  id (:func:`prismatic_arm.protocol.run_split`: the first N episodes of the split), each paired
  with the exact PD baseline on the same episode (:func:`prismatic_arm.protocol.compare`); the
  summary (:func:`prismatic_arm.protocol.summarize`) as JSON on stdout.

A user's error (an unknown id, a bad value, an unwritable folder, an env a controller refuses)
ends in one line on stderr and exit status 2; ``--debug`` (or ``PRISMATIC_ARM_DEBUG=1``) shows
its traceback instead. Any other exception is a fault of the program and raises.
"""

from __future__ import annotations

import argparse
import ast
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from prismatic_arm.params import FRICTION_MODELS, KINEMATICS

#: The environment variable that shows a user error's traceback (``1``), as ``--debug`` does.
DEBUG_ENV = "PRISMATIC_ARM_DEBUG"
#: The controllers ``evaluate`` runs (``--controller``).
CONTROLLER_NAMES: tuple[str, ...] = ("baseline", "braking", "scheduled")
#: Exit status of a user's error (bad usage), as argparse's own.
USAGE_ERROR = 2


class UsageError(Exception):
    """A user's error: what was wrong and what to do, in one line."""


class _Parser(argparse.ArgumentParser):
    """argparse, with its usage errors raised as :class:`UsageError` (one line, status 2)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{message} (see {self.prog} --help)")


def _progress(quiet: bool) -> Any:
    if quiet:
        return None

    def say(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    return say


def _writable_folder(out: str) -> Path:
    """``out`` as a folder this user can write (created if missing); ``UsageError`` else."""
    path = Path(out)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot create the folder ({exc.strerror})") from exc
    if not (path.is_dir() and os.access(path, os.W_OK | os.X_OK)):
        raise UsageError(f"--out {out}: not a folder this user can write")
    return path


def _benchmark(args: argparse.Namespace) -> int:
    out = _writable_folder(args.out)
    from prismatic_arm.results import run_benchmark

    run_benchmark(
        out=out, quick=args.quick, figures=not args.no_figures, progress=_progress(args.quiet)
    )
    return 0


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


def _env_kwarg(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` of ``--env-kwarg``: VALUE as a Python literal (a number, a tuple, None, a
    quoted string) or else as the string itself."""
    key, sep, value = text.partition("=")
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        return key, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        return key, value


def _episodes(text: str) -> int:
    from prismatic_arm.protocol import SPLITS

    most = min(end - first for first, end in SPLITS.values())
    try:
        n = int(text)
    except ValueError:
        n = 0
    if not 1 <= n <= most:
        raise argparse.ArgumentTypeError(f"must be an integer in [1, {most}], got {text!r}")
    return n


def _steps(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return n


def _controller_factory(name: str, law: str) -> Callable[[Any], Any]:
    from prismatic_arm.controllers import BrakingController, PDBaseline, ScheduledController

    # Functions of the env: each builds its controller on the env protocol.run_split makes.
    if name == "braking":
        return lambda env: BrakingController(env)
    if name == "scheduled":
        return lambda env: ScheduledController(env)
    return lambda env: PDBaseline(env, law)  # type: ignore[arg-type]


def _checked_env(env_id: str, kwargs: dict[str, Any], factory: Callable[[Any], Any]) -> None:
    """Raise ``UsageError`` for an id that is not a registered prismatic-arm id, for env kwargs
    its env refuses, or for an env the controller refuses (saying why)."""
    import gymnasium

    from prismatic_arm.variants import ENTRY_POINT, VARIANT_IDS
    from prismatic_arm.vector import make_vec

    try:
        spec = gymnasium.spec(env_id)
    except gymnasium.error.Error as exc:
        raise UsageError(
            f"unknown env id {env_id!r}; the ids are {', '.join(VARIANT_IDS)}"
        ) from exc
    if spec.entry_point != ENTRY_POINT:
        raise UsageError(
            f"{env_id} is not a prismatic-arm id; the ids are {', '.join(VARIANT_IDS)}"
        )
    from prismatic_arm.settings import SETTINGS_NAMES

    unknown = sorted(set(kwargs) - set(SETTINGS_NAMES))
    if unknown:
        raise UsageError(
            f"unknown make keyword(s) {', '.join(unknown)}; the env's are "
            f"{', '.join(SETTINGS_NAMES)}"
        )
    try:
        env = make_vec(env_id, 1, **kwargs)
    except ValueError as exc:
        raise UsageError(f"{env_id} with {kwargs}: {exc}") from exc
    try:
        factory(env)
    except ValueError as exc:
        raise UsageError(str(exc)) from exc
    finally:
        env.close()


def _evaluate(args: argparse.Namespace) -> int:
    from prismatic_arm import protocol
    from prismatic_arm.controllers import LAW_ENV_KWARGS
    from prismatic_arm.variants import PAPER_MANOEUVRE

    task: dict[str, Any] = dict(args.env_kwarg or [])
    if args.kinematics:
        task["kinematics"] = args.kinematics
    if args.friction:
        task["friction"] = args.friction
    if args.paper:
        task.update(PAPER_MANOEUVRE)
    if args.controller == "baseline":
        kw = {"action_mode": "residual", "controller": args.law, **task}
    else:
        kw = {**LAW_ENV_KWARGS, "controller": args.law, **task}
    baseline_kw = {**task, **protocol.BASELINE_ENV_KWARGS}
    factory = _controller_factory(args.controller, args.law)
    _checked_env(args.env_id, kw, factory)
    _checked_env(args.env_id, baseline_kw, _controller_factory("baseline", "exact"))

    # The paper's manoeuvre is one episode, whatever the seed: once unless asked for more.
    n_episodes = args.episodes or (1 if args.paper else protocol.N_EPISODES)
    run = {"split": args.split, "n_episodes": n_episodes}
    run["max_episode_steps"] = args.max_episode_steps
    baseline = protocol.run_split(
        _controller_factory("baseline", "exact"), args.env_id, env_kwargs=baseline_kw,
        name="baseline", **run,
    )  # fmt: skip
    if kw == baseline_kw:
        result = baseline
    else:
        result = protocol.run_split(
            factory, args.env_id, env_kwargs=kw, name=args.controller, **run
        )
    pairs = protocol.compare(result, baseline)
    summary = {k: _json_safe(v) for k, v in protocol.summarize(pairs).items()}
    base = protocol.summarize(protocol.compare(baseline, baseline))
    out = {
        "env_id": args.env_id,
        "controller": args.controller,
        "split": args.split,
        "env_kwargs": kw,
        **summary,
        "baseline_success": base["success"],
        "baseline_median_settling_time": _json_safe(base["median_settling_time"]),
    }
    print(json.dumps(out, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from prismatic_arm.protocol import N_EPISODES, SPLITS
    from prismatic_arm.settings import CONTROLLERS  # the laws an env runs in residual mode

    parser = _Parser(
        prog="prismatic-arm",
        description="The paper's PD baseline and the package's controllers on the prismatic-arm "
        "environments: Table 1, Fig. 3, the benchmark over every registered variant, and any "
        "controller on the evaluation protocol's episodes.",
    )
    parser.add_argument(
        "--debug",
        action="store_true",
        help=f"show the traceback of a user's error (also {DEBUG_ENV}=1)",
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
        help="evaluate a controller on the protocol's episodes of one id, paired with the "
        "baseline; its summary as JSON",
        description="Run a controller on the first N episodes of a split of the evaluation "
        "protocol on one id, each paired with the exact PD baseline on the same episode, and "
        "print the summary (shares of episodes and medians) as JSON.",
    )
    e.add_argument("env_id", help="a registered id, e.g. PrismaticArm-IC3-0.15-v0")
    e.add_argument(
        "--controller",
        choices=CONTROLLER_NAMES,
        default="baseline",
        help="baseline: the PD law in the loop (zero residual); braking, scheduled: the residual "
        "laws of prismatic_arm.controllers on it, with the env kwargs their defaults were "
        "chosen with (default: baseline)",
    )
    e.add_argument(
        "--law", choices=CONTROLLERS, default="exact", help="the in-the-loop law (default: exact)"
    )
    e.add_argument("--split", choices=tuple(SPLITS), default="test", help="default: test")
    e.add_argument(
        "--episodes",
        type=_episodes,
        default=None,
        help=f"the split's first N episodes (default {N_EPISODES}; 1 with --paper)",
    )
    e.add_argument("--max-episode-steps", type=_steps, default=None, help="horizon in steps")
    e.add_argument(
        "--paper",
        action="store_true",
        help="the paper's manoeuvre (start and target fixed) instead of drawn ones",
    )
    e.add_argument("--kinematics", choices=KINEMATICS, default=None)
    e.add_argument("--friction", choices=FRICTION_MODELS, default=None)
    e.add_argument(
        "--env-kwarg",
        type=_env_kwarg,
        action="append",
        metavar="KEY=VALUE",
        help="a make keyword of the env, e.g. m3=0.3 or 'I_C3=(0.0, 0.1)' (repeatable)",
    )
    e.set_defaults(func=_evaluate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``prismatic-arm``; returns the exit status (2: a user's error, in one
    line on stderr)."""
    words = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in words or os.environ.get(DEBUG_ENV, "") not in ("", "0")
    try:
        args = build_parser().parse_args(words)
        return int(args.func(args))
    except UsageError as exc:
        if debug:
            raise
        print(f"prismatic-arm: error: {exc}", file=sys.stderr)
        return USAGE_ERROR


if __name__ == "__main__":
    sys.exit(main())
