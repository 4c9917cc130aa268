"""Training env-steps per second of each candidate learner on one configuration, in one run.

From the repository root, with the ``sb3`` and ``learners`` extras::

    python benchmarks/learner_speed.py             # 2 interleaved rounds of 16,384 env steps
    python benchmarks/learner_speed.py --quick     # tiny budgets and networks: a smoke run

The configuration is the headline from-scratch one, ``agents/hyperparams/ppo_effort3.yml``'s
``PrismaticArm-RandomIC3-v0`` entry in effort mode with 1000-step training episodes: its
features (``env_wrapper``, built by ``agents.wrappers.wrap``) and its ``VecNormalize`` are the
env of every learner. The algorithms' own hyperparameters are that entry's for PPO (128
sub-envs, rollouts of 128 steps) and ``agents/hyperparams/sac_effort.yml``'s for the off-policy
learners (2 gradient steps of 256 samples every 4 env steps, networks of 128 x 128; run on 16
sub-envs, 8 gradient steps every step of the 16, the same gradient steps per env step), each
passed the keys its class accepts (CrossQ has no target network: no ``tau``).

Learners: Stable-Baselines3's PPO on the native vector env (``prismatic_arm.sb3.NativeVecEnv``)
and on ``DummyVecEnv`` of single-row envs, SB3's SAC, sb3-contrib's TQC, and sbx's (SB3's API on
JAX) PPO, SAC, TQC and CrossQ where ``sbx`` imports. One process, one torch thread, one XLA CPU
thread. Each round builds every learner afresh, trains it for a warm-up (one rollout and update
for PPO; ``learning_starts`` plus 512 env steps, compiling and running the update, for the
off-policy ones), then times ``learn`` over ``--steps`` more env steps: the rate is env steps
over that wall time (env, features, normalization and updates together; the warm-up, JIT
compilation included, is reported beside it). Rounds interleave the learners, so a change in the
machine's load falls on all of them; the ratio to SB3's PPO on the native vector env is given per
round and its spread over rounds. Writes ``results/learner_speed.md`` (``--out``; ``--quick``
writes nothing unless given ``--out``).
"""

from __future__ import annotations

import argparse
import inspect
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import stable_baselines3 as sb3  # noqa: E402
import torch  # noqa: E402
from stable_baselines3.common.base_class import BaseAlgorithm  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize  # noqa: E402

from agents.common import (  # noqa: E402
    HYPERPARAMS_DIR,
    XLA_ONE_THREAD,
    preprocess,
    read_hyperparams,
)
from agents.wrappers import wrap  # noqa: E402
from prismatic_arm.sb3 import NativeVecEnv  # noqa: E402
from prismatic_arm.vector import make_vec  # noqa: E402

# One XLA CPU thread, as torch gets one: set before jax is imported (by sbx, when a learner is
# built).
os.environ.setdefault("XLA_FLAGS", XLA_ONE_THREAD)

ENV_ID = "PrismaticArm-RandomIC3-v0"
ENV_KWARGS: dict[str, Any] = {"action_mode": "effort", "max_episode_steps": 1000}
PPO_FILE = HYPERPARAMS_DIR / "ppo_effort3.yml"
OFF_POLICY_FILE = HYPERPARAMS_DIR / "sac_effort.yml"
#: Off-policy warm-up beyond ``learning_starts``: enough env steps for every update function to
#: be compiled and run (2 gradient steps every 4 env steps: 256 updates).
OFF_POLICY_WARMUP = 512
#: ``--quick``: the hyperparameters shrunk so that every learner trains in seconds.
QUICK_PPO = {"n_envs": 4, "n_steps": 32, "batch_size": 64, "n_epochs": 1}
QUICK_OFF_POLICY = {"n_envs": 4, "learning_starts": 64, "buffer_size": 2048, "batch_size": 32}
#: Sub-envs of the off-policy learners: the file's one sub-env would make the Python loop of
#: a step, not the learner, the cost measured; the file's gradient steps per env step are kept
#: (``gradient_steps`` scaled to this many env steps per update).
OFF_POLICY_ENVS = 16
QUICK_NET = [16, 16]
QUICK_STEPS = 256
OUT = ROOT / "results" / "learner_speed.md"


@dataclass(frozen=True)
class Learner:
    """One candidate: its label, library (the distribution that provides it), algorithm class
    (imported when built), whether it is on-policy (PPO's hyperparameter file, else the
    off-policy one) and the vector env it trains on (``"native"`` or ``"dummy"``)."""

    label: str
    library: str
    algo: Callable[[], type[BaseAlgorithm]]
    on_policy: bool
    vec_env: str = "native"


def _sbx(name: str) -> Callable[[], type[BaseAlgorithm]]:
    def load() -> type[BaseAlgorithm]:
        import sbx

        return getattr(sbx, name)  # type: ignore[no-any-return]

    return load


def _tqc() -> type[BaseAlgorithm]:
    from sb3_contrib import TQC

    return TQC  # type: ignore[no-any-return]


LEARNERS = (
    Learner("SB3 PPO, native vector env", "stable_baselines3", lambda: sb3.PPO, True),
    Learner("SB3 PPO, DummyVecEnv", "stable_baselines3", lambda: sb3.PPO, True, "dummy"),
    Learner("SB3 SAC", "stable_baselines3", lambda: sb3.SAC, False),
    Learner("sb3-contrib TQC", "sb3_contrib", _tqc, False),
    Learner("sbx PPO", "sbx-rl", _sbx("PPO"), True),
    Learner("sbx SAC", "sbx-rl", _sbx("SAC"), False),
    Learner("sbx TQC", "sbx-rl", _sbx("TQC"), False),
    Learner("sbx CrossQ", "sbx-rl", _sbx("CrossQ"), False),
)
BASELINE = LEARNERS[0].label


class OneRow(gym.Env):  # type: ignore[type-arg]
    """A single env for ``DummyVecEnv``: the configuration's feature stack over a vector env of
    one row without autoreset (``DummyVecEnv`` resets an ended env itself)."""

    def __init__(self, wrappers: list[tuple[str, dict[str, Any]]]) -> None:
        self.venv = wrap(make_vec(ENV_ID, 1, autoreset_mode="disabled", **ENV_KWARGS), wrappers)
        self.observation_space = self.venv.single_observation_space
        self.action_space = self.venv.single_action_space

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        obs, _ = self.venv.reset(seed=seed)
        return obs[0], {}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, _ = self.venv.step(np.asarray(action)[None])
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), {}


def replay_ratio(entry: Any) -> float:
    """Gradient steps per env step of an off-policy entry of one sub-env (``train_freq`` in
    env steps, an int)."""
    kwargs = entry.algo_kwargs
    if entry.n_envs != 1 or not isinstance(kwargs.get("train_freq", 1), int):
        raise ValueError(f"{OFF_POLICY_FILE}: expected one sub-env and an integer train_freq")
    return int(kwargs.get("gradient_steps", 1)) / int(kwargs.get("train_freq", 1))


def hyperparams(learner: Learner, quick: bool) -> tuple[Any, dict[str, Any]]:
    """The preprocessed entry whose env (features, normalization) every learner shares, and
    ``learner``'s algorithm keyword arguments (its family's entry, the keys its class takes)."""
    env_entry = preprocess(read_hyperparams(PPO_FILE, ENV_ID))
    path = PPO_FILE if learner.on_policy else OFF_POLICY_FILE
    algo_entry = preprocess(read_hyperparams(path, ENV_ID))
    kwargs = dict(algo_entry.algo_kwargs)
    n_envs = algo_entry.n_envs
    if not learner.on_policy:
        n_envs = OFF_POLICY_ENVS
    if quick:
        shrink = QUICK_PPO if learner.on_policy else QUICK_OFF_POLICY
        n_envs = int(shrink.get("n_envs", n_envs))
        kwargs.update({k: v for k, v in shrink.items() if k != "n_envs"})
        arch = kwargs.get("policy_kwargs", {}).get("net_arch")
        small: Any = dict(pi=QUICK_NET, vf=QUICK_NET) if isinstance(arch, dict) else QUICK_NET
        kwargs["policy_kwargs"] = {**kwargs.get("policy_kwargs", {}), "net_arch": small}
    if not learner.on_policy:
        per_update = replay_ratio(algo_entry) * n_envs
        if per_update != int(per_update):
            raise ValueError(f"{n_envs} sub-envs give a fractional gradient_steps {per_update}")
        kwargs["gradient_steps"] = int(per_update)
        kwargs["train_freq"] = 1
    accepted = inspect.signature(learner.algo().__init__).parameters
    kwargs = {k: v for k, v in kwargs.items() if k in accepted}
    return env_entry, {"n_envs": n_envs, **kwargs}


def build(learner: Learner, quick: bool, seed: int = 0) -> BaseAlgorithm:
    """A fresh model of ``learner`` on its env (the shared features and normalization)."""
    env_entry, kwargs = hyperparams(learner, quick)
    n_envs = kwargs.pop("n_envs")
    venv: VecEnv
    if learner.vec_env == "native":
        stack = wrap(
            make_vec(ENV_ID, n_envs, autoreset_mode="same_step", **ENV_KWARGS), env_entry.wrappers
        )
        venv = NativeVecEnv(stack, seed=seed)
    else:
        venv = DummyVecEnv([lambda: OneRow(env_entry.wrappers) for _ in range(n_envs)])
        venv.seed(seed)
    normalize = dict(env_entry.normalize_kwargs or {})
    if env_entry.normalize_kwargs is not None:
        venv = VecNormalize(venv, **normalize)
    return learner.algo()(env=venv, seed=seed, verbose=0, **kwargs)


def warmup_steps(model: BaseAlgorithm, learner: Learner) -> int:
    """Env steps of the warm-up: one rollout (PPO), or ``learning_starts`` and
    :data:`OFF_POLICY_WARMUP` more (the off-policy learners)."""
    if learner.on_policy:
        return int(model.n_steps * model.n_envs)  # type: ignore[attr-defined]
    return int(model.learning_starts) + OFF_POLICY_WARMUP  # type: ignore[attr-defined]


def measure(learner: Learner, steps: int, quick: bool) -> dict[str, float]:
    """Warm-up and timed training of a fresh ``learner``: steps and seconds of each."""
    model = build(learner, quick)
    start = time.perf_counter()
    model.learn(warmup_steps(model, learner), progress_bar=False)
    warm_s, warm_n = time.perf_counter() - start, model.num_timesteps
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False, progress_bar=False)
    wall = time.perf_counter() - start
    timed = model.num_timesteps - warm_n
    model.get_env().close()
    return {
        "warm_steps": warm_n,
        "warm_s": warm_s,
        "steps": timed,
        "wall_s": wall,
        "rate": timed / wall,
    }


def versions() -> dict[str, str]:
    """Versions of the interpreter and the libraries that train (absent ones say so)."""
    out = {"python": platform.python_version()}
    for dist in (
        "torch",
        "stable_baselines3",
        "sb3_contrib",
        "sbx-rl",
        "jax",
        "jaxlib",
        "flax",
        "gymnasium",
        "numpy",
        "numba",
    ):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    out["git commit"] = commit
    return out


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else the platform string."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.platform()


def available(learner: Learner) -> bool:
    try:
        learner.algo()
    except ImportError:
        return False
    return True


def table(rates: dict[str, list[dict[str, float]]]) -> list[str]:
    """The Markdown table: per learner, each round's rate and ratio to :data:`BASELINE`, the
    ratios' spread (largest over smallest) and the warm-up."""
    rounds = len(rates[BASELINE])
    head = ["learner"] + [f"round {r} steps/s" for r in range(rounds)]
    head += [f"round {r} / SB3 PPO native" for r in range(rounds)]
    head += ["ratio spread", "timed steps", "warm-up steps", "warm-up s (max)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, got in rates.items():
        ratios = [g["rate"] / b["rate"] for g, b in zip(got, rates[BASELINE], strict=True)]
        cells = [label] + [f"{g['rate']:,.0f}" for g in got] + [f"{x:.3f}" for x in ratios]
        cells += [
            f"{max(ratios) / min(ratios):.2f}",
            f"{int(got[0]['steps']):,}",
            f"{int(got[0]['warm_steps']):,}",
            f"{max(g['warm_s'] for g in got):.1f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def prime() -> None:
    """Load (or compile) the env's kernels before any learner is timed or warmed up."""
    venv = make_vec(ENV_ID, 2, autoreset_mode="same_step", **ENV_KWARGS)
    venv.reset(seed=0)
    venv.step(np.zeros((2, *venv.single_action_space.shape), dtype=np.float32))
    venv.close()


def run(
    steps: int, rounds: int, quick: bool, only: list[str] | None = None
) -> tuple[dict[str, list[dict[str, float]]], list[str]]:
    """Every available learner (those labelled in ``only``, where given), ``rounds``
    interleaved rounds; the results and the learners left out (their library does not
    import)."""
    torch.set_num_threads(1)
    start = time.perf_counter()
    prime()
    print(f"kernel ready in {time.perf_counter() - start:.1f} s (load or compile)", flush=True)
    chosen = [lr for lr in LEARNERS if only is None or lr.label in only]
    learners = [lr for lr in chosen if available(lr)]
    missing = [lr.label for lr in chosen if lr not in learners]
    rates: dict[str, list[dict[str, float]]] = {lr.label: [] for lr in learners}
    for r in range(rounds):
        for learner in learners:
            got = measure(learner, steps, quick)
            rates[learner.label].append(got)
            print(
                f"round {r}: {learner.label:<28} {got['rate']:>9,.0f} env steps/s "
                f"(warm-up {got['warm_s']:.1f} s)",
                flush=True,
            )
    return rates, missing


def main(argv: list[str] | None = None) -> dict[str, list[dict[str, float]]]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--steps", type=int, default=16_384, help="timed env steps per learner")
    p.add_argument("--rounds", type=int, default=2, help="interleaved rounds")
    p.add_argument("--quick", action="store_true", help=f"{QUICK_STEPS} steps, 1 round, tiny nets")
    p.add_argument("--out", type=Path, default=None, help="default: results/learner_speed.md")
    p.add_argument(
        "--learner",
        action="append",
        choices=[lr.label for lr in LEARNERS],
        default=None,
        help="measure only this learner (repeatable; default: all); the first listed learner, "
        "SB3 PPO on the native vector env, is always measured: the ratios are to it",
    )
    args = p.parse_args(argv)
    if args.steps < 1:
        p.error(f"--steps must be a positive number of env steps, got {args.steps}")
    if args.rounds < 1:
        p.error(f"--rounds must be at least 1, got {args.rounds}")
    steps, rounds = (QUICK_STEPS, 1) if args.quick else (args.steps, args.rounds)
    out = args.out if args.out is not None or args.quick else OUT
    started, load0 = time.strftime("%Y-%m-%d %H:%M:%S %Z"), os.getloadavg()[0]
    only = None if args.learner is None else [BASELINE, *args.learner]
    rates, missing = run(steps, rounds, args.quick, only)
    if out is None:
        return rates
    load1 = os.getloadavg()[0]
    spreads = {k: max(x) / min(x) for k, x in _ratios(rates).items() if k != BASELINE}
    worst = max(spreads, key=spreads.__getitem__) if spreads else BASELINE
    lines = [
        "# Learner throughput",
        "",
        f"Measured by `python benchmarks/learner_speed.py{' --quick' if args.quick else ''}` on "
        f"{started}, {platform.machine()} with {os.cpu_count()} CPUs ({cpu_name()}), "
        f"load average {load0:.1f} at the start and {load1:.1f} at the end "
        "(the machine is shared: other jobs ran beside this one).",
        "",
        f"Configuration: `{ENV_ID}`, effort mode, 1000-step training episodes, the features and "
        f"`VecNormalize` of `{PPO_FILE.relative_to(ROOT)}` for every learner; PPO with that "
        f"entry's hyperparameters, the off-policy learners with "
        f"`{OFF_POLICY_FILE.relative_to(ROOT)}`'s. {rounds} interleaved round(s); in each, every "
        f"learner is built afresh, warmed up (not timed) and timed over {steps:,} env steps. "
        "One process, one torch thread, one XLA CPU thread. Rates are env steps per second of "
        "`learn` (env, features, normalization and updates together).",
        "",
        *table(rates),
        "",
        f"Ratio spread: the largest over the smallest of a learner's per-round ratios to "
        f"{BASELINE}; the largest here is {spreads.get(worst, 1.0):.2f} ({worst}).",
        "",
        "Versions: " + ", ".join(f"{k} {v}" for k, v in versions().items()) + ".",
        "",
    ]
    if missing:
        lines.insert(-1, "Left out (library not importable): " + ", ".join(missing) + ".")
        lines.insert(-1, "")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {out}")
    return rates


def _ratios(rates: dict[str, list[dict[str, float]]]) -> dict[str, list[float]]:
    base = rates[BASELINE]
    return {
        k: [g["rate"] / b["rate"] for g, b in zip(v, base, strict=True)] for k, v in rates.items()
    }


if __name__ == "__main__":
    main()
