"""Train PPO, SAC or TD3 (Stable-Baselines3's) or SAC, TQC or CrossQ (sbx's: SB3's API on JAX,
the ``learners`` extra) on a registered PrismaticArm id, with hyperparameters from a YAML file.

From the repository root::

    python agents/train.py --algo ppo --env PrismaticArm-v0 --seed 0 \\
        --env-kwargs action_mode:residual residual_scale:0.4 max_episode_steps:500

The hyperparameters are ``agents/hyperparams/<algo>.yml`` (rl-baselines3-zoo's format, keyed by
env id). Training runs on the native vector env (``n_envs`` sub-envs in one compiled step) inside
the entry's ``env_wrapper`` features (``agents.train.make_train_env``, the stack the policy is
evaluated on); ``--env-kwargs`` go to ``prismatic_arm.vector.make_vec`` (``max_episode_steps``
there shortens the training episodes and the arm's keywords, ``I_C3`` or its range among them,
set the training arms; evaluation always runs each id as registered, with its 3000-step horizon
and its arm: ``agents.common.TRAINING_ONLY_ENV_KWARGS``). The run folder
(``--out``, default ``runs/<algo>/<env>_<seed>``) receives:

* ``config.yml``: the resolved configuration (algorithm, env, seed, env kwargs, the
  hyperparameter entry as read, the command line, versions, wall time);
* ``model.zip`` (final), ``best_model.zip`` (best periodic evaluation), ``vecnormalize.pkl`` /
  ``best_vecnormalize.pkl`` when the entry normalizes, ``checkpoints/``;
* ``learning_curve.csv`` / ``learning_curve.png``: periodic evaluations on the validation
  episodes of ``prismatic_arm.protocol`` (every fixed-I_C3 id, paired with the baseline: shares
  settled, meeting the target, at rest on the target; median ratio to the baseline) and the
  training episodes' returns (``monitor.csv``); ``best.yml``: the best evaluation's row;
  ``last/``: the model at the latest evaluation (what a resumed run continues).

``actor_init`` (a hyperparameter override, SB3's SAC only, e.g.
``-params "actor_init:{'mu_scale': 0.0, 'log_std': -3.0}"``): the new actor's output layers
re-initialised by ``agents.common.init_actor_output`` (mean 0: with gain actions the step-0
policy is the ``GainActions`` law; a small initial std), not on ``--trained-agent`` or resume;
``actor_lr_scale`` (SB3's SAC only): the actor's learning rate as a multiple of ``learning_rate``
(``agents.common.scale_actor_learning_rate``), applied on resume too.

Seeds: ``--seed s`` seeds the algorithm (torch, numpy, the action sampling) and the training envs
(env ``i`` resets first with ``s + i``, inside ``prismatic_arm.protocol.TRAINING_SEEDS``); the
periodic evaluations run the protocol's validation episodes, never its test episodes. Torch runs on
one CPU thread (``--threads``): on a shared 2-core machine more threads made SB3 much slower.
"""

from __future__ import annotations

import argparse
import csv
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import stable_baselines3 as sb3  # noqa: E402
import torch  # noqa: E402
import yaml  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback  # noqa: E402
from stable_baselines3.common.utils import set_random_seed  # noqa: E402
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize  # noqa: E402

import prismatic_arm  # noqa: E402
from agents.common import (  # noqa: E402
    ALGO_NAMES,
    HYPERPARAMS_DIR,
    SBX_ALGOS,
    UserError,
    algo_class,
    init_actor_output,
    parse_env_kwargs,
    preprocess,
    read_hyperparams,
    run_script,
    scale_actor_learning_rate,
)
from agents.policy import make_policy  # noqa: E402
from agents.wrappers import wrap  # noqa: E402
from prismatic_arm import protocol  # noqa: E402
from prismatic_arm.sb3 import NativeVecEnv  # noqa: E402
from prismatic_arm.vector import make_vec  # noqa: E402

#: Pooled over the validation ids (``prismatic_arm.protocol.summarize``), then per id.
SUMMARY_FIELDS = (
    "success",
    "meets",
    "on_target",
    "target",
    "median_ratio",
    "median_settling_time",
    "median_bb_multiple",
    "max_effort",
)
CURVE_FIELDS = ["timesteps", "time_s", *SUMMARY_FIELDS] + [
    f"target_{env_id}" for env_id in protocol.EVAL_IDS
]


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--algo", required=True, choices=ALGO_NAMES, help="algorithm")
    p.add_argument("--env", required=True, choices=prismatic_arm.VARIANT_IDS, help="env id")
    p.add_argument("--seed", type=int, default=0, help="seed of the algorithm and envs")
    p.add_argument(
        "-n", "--n-timesteps", type=int, default=-1, help="override the file's n_timesteps"
    )
    p.add_argument(
        "-c",
        "--conf-file",
        dest="conf_file",
        default=None,
        help="hyperparameter YAML (default agents/hyperparams/<algo>.yml)",
    )
    p.add_argument(
        "--env-kwargs", nargs="*", default=[], help="gymnasium.make kwargs, key:value (zoo syntax)"
    )
    p.add_argument(
        "-params",
        "--hyperparams",
        nargs="*",
        default=[],
        help="override entries of the hyperparameter file, key:value (zoo syntax)",
    )
    p.add_argument(
        "-i",
        "--trained-agent",
        default="",
        help="continue training this model.zip (with the vecnormalize.pkl beside it), as the zoo",
    )
    p.add_argument("--out", default=None, help="run folder (default runs/<algo>/<env>_<seed>)")
    p.add_argument(
        "--eval-freq",
        type=int,
        default=100_000,
        help="validate every N env steps and at the end (<= 0: never)",
    )
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=protocol.N_EPISODES,
        help="validation episodes per id in each evaluation (prismatic_arm.protocol)",
    )
    p.add_argument(
        "--eval-max-episode-steps",
        type=int,
        default=None,
        help="horizon of the validation episodes (default: the registered one; shorter for smoke "
        "tests only)",
    )
    p.add_argument(
        "--save-freq", type=int, default=100_000, help="checkpoint every N env steps (<= 0: never)"
    )
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    p.add_argument("--debug", action="store_true", help="show the traceback of a user error")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p.parse_args(argv)


def make_train_env(
    env_id: str,
    n_envs: int,
    seed: int,
    env_kwargs: dict[str, Any],
    wrappers: list[tuple[str, dict[str, Any]]],
    monitor_dir: Path,
) -> VecEnv:
    """The training VecEnv (before normalization): the native vector env of ``n_envs``
    sub-envs (same-step autoreset; sub-env ``i`` first reset with ``seed + i``) inside the
    entry's features (``agents.wrappers.wrap``, the stack a trained policy is evaluated on), as
    Stable-Baselines3's ``VecEnv`` (``prismatic_arm.sb3.NativeVecEnv``), with ``VecMonitor``."""
    venv = make_vec(env_id, n_envs, autoreset_mode="same_step", **env_kwargs)
    stack = wrap(venv, wrappers)
    return VecMonitor(NativeVecEnv(stack, seed=seed), str(Path(monitor_dir) / "native"))


class PeriodicEvaluation(BaseCallback):
    """Every ``eval_freq`` env steps (and at the end), evaluate the current policy on the
    validation split of every id of ``prismatic_arm.protocol.EVAL_IDS`` (``n_episodes`` each,
    paired with the baseline on the same episodes), append a row to ``learning_curve.csv`` and
    keep the best model as ``best_model.zip``: most episodes meeting the whole target, then most
    settled, then the lowest median ratio to the baseline. The test split is never touched here.

    ``policy_config``: the run's ``{"hyperparams": entry, "env_kwargs": ...}``, from which the
    policy is built as ``agents.policy.load_policy`` builds it from ``config.yml``.
    ``report(row, run)``, if given, is called after each evaluation with the row (a dict of
    ``CURVE_FIELDS``) and the run folder (``agents/sweep.py`` reports to Ray Tune through it).
    """

    def __init__(
        self,
        run: Path,
        policy_config: dict[str, Any],
        eval_freq: int,
        n_episodes: int,
        report: Any = None,
        ids: tuple[str, ...] = protocol.EVAL_IDS,
        max_episode_steps: int | None = None,
    ) -> None:
        super().__init__()
        self.run = run
        self.policy_config = policy_config
        self.eval_freq = eval_freq
        self.n_episodes = n_episodes
        self.report = report
        self.ids = ids
        self.max_episode_steps = max_episode_steps
        self.t0 = time.perf_counter()
        self.next_eval = eval_freq
        self.best: tuple[float, float, float] | None = None
        self._baselines: dict[str, protocol.SplitResult] = {}
        self.curve = run / "learning_curve.csv"
        if not self.curve.exists():
            with open(self.curve, "w", newline="") as f:
                csv.writer(f).writerow(CURVE_FIELDS)

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.num_timesteps >= self.next_eval:
            self.next_eval += self.eval_freq
            self.evaluate_now()
        return True

    def _on_training_end(self) -> None:
        if self.eval_freq > 0:
            self.evaluate_now()

    def evaluate_now(self) -> dict[str, Any]:
        vn = self.model.get_vec_normalize_env()
        # The policy as it will be loaded: its wrappers' observation and action maps, its
        # evaluation env kwargs (agents.policy.make_policy, which load_policy uses too).
        policy = make_policy(self.policy_config, self.model, vn)
        by_id = protocol.evaluate_ids(
            policy,
            "validation",
            self.n_episodes,
            policy.env_kwargs,
            self._baselines,
            self.max_episode_steps,
            self.ids,
        )
        per_id = {f"target_{k}": protocol.summarize(v)["target"] for k, v in by_id.items()}
        pairs = [p for these in by_id.values() for p in these]
        s = protocol.summarize(pairs)
        row: dict[str, Any] = {
            "timesteps": self.num_timesteps,
            "time_s": round(time.perf_counter() - self.t0, 1),
        }
        row.update({k: s[k] for k in SUMMARY_FIELDS})
        row.update(per_id)
        with open(self.curve, "a", newline="") as f:
            csv.writer(f).writerow([row[k] for k in CURVE_FIELDS])
        print(
            f"[validation] {self.num_timesteps} steps: settled {s['success']:.0%}, meets "
            f"{s['meets']:.0%}, on target {s['on_target']:.0%}, whole target {s['target']:.0%}, "
            f"median ratio {s['median_ratio']:.3f}, median settling "
            f"{s['median_settling_time']:.2f} s ({s['median_bb_multiple']:.1f} t_bb)",
            flush=True,
        )
        score = (s["target"], s["success"], -s["median_ratio"])
        if self.best is None or score > self.best:
            self.best = score
            self.model.save(self.run / "best_model.zip")
            if vn is not None:
                vn.save(str(self.run / "best_vecnormalize.pkl"))
            with open(self.run / "best.yml", "w") as f:
                yaml.safe_dump({k: float(v) for k, v in row.items()}, f, sort_keys=False)
        if self.report is not None:
            self.report(row, self.run)
        return row


def plot_learning_curve(run: Path) -> None:
    """learning_curve.png: training episode returns (from the monitors) and the validation
    shares of each periodic evaluation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
    episodes: list[tuple[float, float, float]] = []  # (wall time, length, return)
    for m in sorted(run.glob("monitor/*.monitor.csv")):
        with open(m) as f:
            next(f)  # the monitor's JSON header
            episodes += [(float(r["t"]), float(r["l"]), float(r["r"])) for r in csv.DictReader(f)]
    if episodes:
        episodes.sort()
        steps = np.cumsum([e[1] for e in episodes])
        ax1.plot(steps, [e[2] for e in episodes], ".", ms=1, alpha=0.3, label="training episodes")
    with open(run / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["timesteps"]) for r in rows]
    ax1.set_xlabel("env steps")
    ax1.set_ylabel("training episode return (shaped)")
    ax1.legend(fontsize=8)
    for key, label in (
        ("success", "settled"),
        ("meets", "settled in <= 1/4 of the baseline's time, no larger overshoot"),
        ("on_target", "final error <= 1/4 band"),
        ("target", "all of these"),
    ):
        ax2.plot(t, [float(r[key]) for r in rows], "o-", ms=3, label=label)
    ax2.set_ylim(-0.02, 1.02)
    ax2.set_xlabel("env steps")
    ax2.set_ylabel("share of validation episodes")
    ax2.legend(fontsize=7)
    fig.suptitle(run.name, fontsize=9)
    fig.tight_layout()
    fig.savefig(run / "learning_curve.png", dpi=100)
    plt.close(fig)


def _relative(path: Path) -> str:
    """``path`` relative to the repository root where it lies inside it."""
    p = path.resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(path)


#: The options whose value is a path (``agents/sweep.py`` passes them absolute).
PATH_OPTIONS = ("-c", "--conf-file", "--out", "-i", "--trained-agent")


def _path_option(token: str) -> str | None:
    """The path option ``token`` names (exactly, or as argparse's unique prefix of a long one)."""
    if token in PATH_OPTIONS:
        return token
    if token.startswith("--") and len(token) > 2:
        named = [o for o in PATH_OPTIONS if o.startswith("--") and o.startswith(token)]
        return named[0] if len(named) == 1 else None
    return None


def recorded_command(argv: list[str]) -> str:
    """The command line ``argv`` as run from the repository root: each path option's value
    (:data:`PATH_OPTIONS`, as ``--out DIR``, ``--out=DIR`` or ``-cFILE``) relative to the root
    where it lies inside it, so that a recorded ``config.yml`` names no folder of the machine it
    ran on. Paths outside the repository are kept as given."""
    out: list[str] = []
    k = 0
    while k < len(argv):
        token = argv[k]
        name, eq, value = token.partition("=")
        if _path_option(token) is not None and k + 1 < len(argv):
            out += [token, _relative(Path(argv[k + 1]))]
            k += 1
        elif eq and _path_option(name) is not None:
            out.append(f"{name}={_relative(Path(value))}")
        elif token[:2] in ("-c", "-i") and len(token) > 2 and token[1] != "-":
            out.append(token[:2] + _relative(Path(token[2:])))
        else:
            out.append(token)
        k += 1
    return " ".join(["python", "agents/train.py"] + [shlex.quote(a) for a in out])


def _git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
        )
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str] | None = None, report: Any = None, resume: Path | None = None) -> Path:
    """Train as the command line ``argv`` says; returns the run folder.

    ``report(row, run)``: called after every validation (see :class:`PeriodicEvaluation`).
    ``resume``: a run folder to continue (its ``last/`` model, statistics and curve): the run
    trains the remaining steps of ``n_timesteps`` with the step counter carried on, as Ray Tune
    does on restoring an interrupted trial.
    """
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    conf = Path(args.conf_file) if args.conf_file else HYPERPARAMS_DIR / f"{args.algo}.yml"
    raw = read_hyperparams(conf, args.env)
    raw.update(parse_env_kwargs(args.hyperparams))
    if args.n_timesteps > 0:
        raw["n_timesteps"] = args.n_timesteps
    hp = preprocess(raw)
    protocol.check_training_seeds(args.seed, hp.n_envs)
    env_kwargs = parse_env_kwargs(args.env_kwargs)
    run = Path(args.out) if args.out else ROOT / "runs" / args.algo / f"{args.env}_{args.seed}"
    run.mkdir(parents=True, exist_ok=True)
    (run / "monitor").mkdir(exist_ok=True)

    set_random_seed(args.seed)
    try:
        venv = make_train_env(
            args.env, hp.n_envs, args.seed, env_kwargs, hp.wrappers, run / "monitor"
        )
    except ValueError as e:  # a bad env kwarg or feature setting
        raise UserError(f"the training env: {e}") from e
    start = None
    if resume is not None and (resume / "last" / "model.zip").exists():
        start = resume / "last" / "model.zip"
    elif args.trained_agent:
        start = Path(args.trained_agent)
        if not start.is_file():
            raise UserError(f"--trained-agent {start}: no such model file")
    if start is not None:
        # Continue training: the saved model and its normalization statistics, the entry's
        # hyperparameters for everything else (the zoo's --trained-agent).
        # The statistics saved beside it (best_vecnormalize.pkl beside best_model.zip).
        best = start.name == "best_model.zip"
        stats = start.with_name("best_vecnormalize.pkl" if best else "vecnormalize.pkl")
        if hp.normalize_kwargs is not None:
            venv = (
                VecNormalize.load(str(stats), venv)
                if stats.exists()
                else VecNormalize(venv, **hp.normalize_kwargs)
            )
            venv.training = True
            venv.norm_reward = bool(hp.normalize_kwargs.get("norm_reward", True))
        # The network (policy, policy_kwargs) is the saved one.
        kwargs = {k: v for k, v in hp.algo_kwargs.items() if k not in ("policy", "policy_kwargs")}
        model = algo_class(args.algo).load(
            start, env=venv, seed=args.seed, device="cpu", verbose=0, **kwargs
        )
    else:
        if hp.normalize_kwargs is not None:
            venv = VecNormalize(venv, **hp.normalize_kwargs)
        model = algo_class(args.algo)(
            env=venv, seed=args.seed, device="cpu", verbose=0, **hp.algo_kwargs
        )
        if hp.actor_init is not None:
            # A new actor only: a continued or resumed model keeps its trained layers.
            init_actor_output(model, **hp.actor_init)
    if hp.actor_lr_scale is not None:
        scale_actor_learning_rate(model, hp.actor_lr_scale)  # on resume too: not saved
    done_steps = int(model.num_timesteps) if resume is not None and start is not None else 0

    command = recorded_command(list(argv if argv is not None else sys.argv[1:]))
    config: dict[str, Any] = {
        "algo": args.algo,
        "env_id": args.env,
        "seed": args.seed,
        "n_timesteps": hp.n_timesteps,
        "env_kwargs": env_kwargs,
        "trained_agent": _relative(Path(args.trained_agent)) if args.trained_agent else None,
        "hyperparams": raw,
        "hyperparams_file": _relative(conf),
        "eval": {
            "freq": args.eval_freq,
            "split": "validation",
            "ids": list(protocol.EVAL_IDS),
            "episodes_per_id": args.eval_episodes,
            "max_episode_steps": args.eval_max_episode_steps,
        },
        "command": command,
        "versions": {
            "python": platform.python_version(),
            "torch": str(torch.__version__),
            "stable_baselines3": sb3.__version__,
            "gymnasium": gym.__version__,
            "numpy": np.__version__,
            "git_commit": _git_commit(),
        },
    }
    if args.algo in SBX_ALGOS:
        import jax
        import sbx

        config["versions"].update(sbx=sbx.__version__, jax=jax.__version__)
    with open(run / "config.yml", "w") as f:
        yaml.safe_dump(config, f, sort_keys=False)

    def save_last(row: dict[str, Any], run: Path) -> None:
        # The state a resumed run continues from, written before it is reported.
        last = run / "last"
        last.mkdir(exist_ok=True)
        model.save(last / "model.zip")
        vn = model.get_vec_normalize_env()
        if vn is not None:
            vn.save(str(last / "vecnormalize.pkl"))
        if report is not None:
            report(row, run)

    evaluation = PeriodicEvaluation(
        run,
        {"hyperparams": raw, "env_kwargs": env_kwargs},
        args.eval_freq,
        args.eval_episodes,
        save_last,
        max_episode_steps=args.eval_max_episode_steps,
    )
    evaluation.next_eval = done_steps + args.eval_freq
    callbacks: list[BaseCallback] = [evaluation]
    if args.save_freq > 0:
        callbacks.append(
            CheckpointCallback(
                max(args.save_freq // hp.n_envs, 1),
                str(run / "checkpoints"),
                name_prefix="model",
                save_vecnormalize=True,
            )
        )
    t0 = time.perf_counter()
    model.learn(
        max(hp.n_timesteps - done_steps, 0),
        callback=callbacks,
        progress_bar=not args.no_progress,
        reset_num_timesteps=done_steps == 0,
    )
    wall = time.perf_counter() - t0
    model.save(run / "model.zip")
    if hp.normalize_kwargs is not None:
        venv.save(str(run / "vecnormalize.pkl"))  # type: ignore[attr-defined]
    venv.close()
    config["wall_time_s"] = round(wall, 1)
    config["steps_per_s"] = round((hp.n_timesteps - done_steps) / wall, 1)
    with open(run / "config.yml", "w") as f:
        yaml.safe_dump(config, f, sort_keys=False)
    plot_learning_curve(run)
    print(f"trained {hp.n_timesteps} steps in {wall:.0f} s -> {run}")
    return run


if __name__ == "__main__":
    sys.exit(run_script(main))
