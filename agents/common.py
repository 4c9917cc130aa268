"""What the agents' scripts share: hyperparameter files in rl-baselines3-zoo's format, the
features they name, the run folder's config, and the scripts' handling of user errors.

The hyperparameter files (``agents/hyperparams/<algo>.yml``) are keyed by env id and hold the
zoo's keys. Their values are interpreted here as the zoo does: ``policy_kwargs`` and
``normalize`` are Python expressions in strings, ``lin_<x>`` is a linear schedule,
``noise_type`` / ``noise_std`` build the action noise of the off-policy algorithms, and
``n_envs``, ``n_timesteps`` and ``normalize`` are not passed to the algorithm. ``env_wrapper`` is
a list of ``agents.wrappers`` features (with optional kwargs), which wrap the native vector env
(``agents.wrappers.wrap``), not one env at a time as the zoo's gym wrappers do. Env kwargs come
from the command line (``--env-kwargs key:value``), as in the zoo. Two keys are ours, not the
zoo's: they are given only as overrides (``--hyperparams``, a sweep's ``hyperparams``), never in
the committed files, and are not passed to the algorithm: ``actor_init`` (SAC only), a mapping
``{mu_scale, log_std}`` that ``agents/train.py`` applies to a newly built actor
(:func:`init_actor_output`), and ``actor_lr_scale`` (SAC only), the actor's learning rate as a
multiple of ``learning_rate`` (:func:`scale_actor_learning_rate`; the critic and the entropy
coefficient keep ``learning_rate``).

A mistake of the user's (a missing folder or file, a corrupt model, bad YAML, an unknown
algorithm, id or feature) raises :class:`UserError`; :func:`run_script` prints its message on one
line and exits with status 2 (``--debug``, or ``PRISMATIC_ARM_DEBUG=1``: the traceback).
"""

from __future__ import annotations

import ast
import importlib
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise
from torch import nn

from prismatic_arm import VARIANT_IDS
from prismatic_arm.params import ArmParams

ROOT = Path(__file__).resolve().parents[1]
HYPERPARAMS_DIR = ROOT / "agents" / "hyperparams"
#: SB3's algorithms by ``--algo`` name.
ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}
#: sbx's (SB3's API on JAX, ``pip install -e ".[learners]"``) by ``--algo`` name: the class
#: name in ``sbx``. Imported when named (:func:`algo_class`), on one XLA CPU thread.
SBX_ALGOS: dict[str, str] = {"sbx-sac": "SAC", "sbx-tqc": "TQC", "sbx-crossq": "CrossQ"}
#: Every ``--algo`` name.
ALGO_NAMES: tuple[str, ...] = (*ALGOS, *SBX_ALGOS)
#: ``XLA_FLAGS`` of one XLA CPU thread, as torch gets one (read when jax is first imported).
XLA_ONE_THREAD = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
#: Env kwargs that shape training only: evaluation runs each evaluated id as registered, with its
#: horizon, its arm (every ``ArmParams`` field, I_C3 and its range included) and its draws of the
#: start and target.
TRAINING_ONLY_ENV_KWARGS: tuple[str, ...] = (
    "max_episode_steps",
    "start",
    "target",
    *(f.name for f in fields(ArmParams)),
)


class UserError(ValueError):
    """A mistake of the user's: a path, a file, a name or a value. The scripts print the message
    (what was wrong and what to do) on one line and exit with status 2."""


def algo_class(name: str) -> type[BaseAlgorithm]:
    """The algorithm class of an ``--algo`` name (:data:`ALGO_NAMES`); :class:`UserError` for an
    unknown name, or an sbx one where ``sbx-rl`` is not installed."""
    if name in ALGOS:
        return ALGOS[name]
    if name not in SBX_ALGOS:
        raise UserError(f"unknown algo {name!r}; one of {list(ALGO_NAMES)}")
    os.environ.setdefault("XLA_FLAGS", XLA_ONE_THREAD)
    try:
        import sbx
    except ImportError as e:
        raise UserError(f'algo {name!r} needs sbx-rl: pip install -e ".[learners]" ({e})') from e
    return getattr(sbx, SBX_ALGOS[name])  # type: ignore[no-any-return]


def read_yaml(path: str | Path) -> Any:
    """The content of the YAML file ``path``; :class:`UserError` where it is missing or not
    valid YAML."""
    p = Path(path)
    if not p.is_file():
        raise UserError(f"{p}: no such file")
    try:
        with open(p) as f:
            return yaml.safe_load(f)
    except yaml.YAMLError as e:
        where = getattr(e, "problem_mark", None)
        line = f" (line {where.line + 1})" if where is not None else ""
        raise UserError(f"{p}: not valid YAML{line}: fix the file or restore it") from e


def read_hyperparams(path: str | Path, env_id: str) -> dict[str, Any]:
    """The raw entry of ``env_id`` in the zoo-format YAML file ``path`` (a fresh dict)."""
    table = read_yaml(path)
    if not isinstance(table, dict) or env_id not in table:
        ids = list(table) if isinstance(table, dict) else []
        raise UserError(f"no hyperparameters for {env_id!r} in {path}; ids there: {ids}")
    return dict(table[env_id])


def parse_env_kwargs(items: Sequence[str]) -> dict[str, Any]:
    """``["key:value", ...]`` -> dict, as the zoo's ``--env-kwargs``: each value is a Python
    literal (``residual_scale:0.4``, ``action_mode:'residual'``) or else a plain string
    (``action_mode:residual``)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise ValueError(f"env kwargs must be key:value, got {item!r}")
        try:
            out[key] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            out[key] = value
    return out


def _schedule(value: Any) -> Any:
    """``lin_<x>``: linear from x to 0 over training (the zoo's syntax); numbers pass."""
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value.split("_", 1)[1])
        return lambda progress_remaining: progress_remaining * start
    return value


def import_name(name: str) -> Any:
    """``"package.module.Name"`` -> the object."""
    module, _, attr = name.rpartition(".")
    return getattr(importlib.import_module(module), attr)


def wrapper_specs(raw: Any) -> list[tuple[str, dict[str, Any]]]:
    """The zoo's ``env_wrapper`` value (a name, or a list of names / ``{name: kwargs}``) as
    ``[(name, kwargs), ...]``."""
    if raw is None:
        return []
    items = raw if isinstance(raw, list) else [raw]
    specs: list[tuple[str, dict[str, Any]]] = []
    for item in items:
        if isinstance(item, str):
            specs.append((item, {}))
        elif isinstance(item, dict) and len(item) == 1:
            ((name, kwargs),) = item.items()
            specs.append((name, dict(kwargs or {})))
        else:
            raise ValueError(f"invalid env_wrapper entry {item!r}")
    return specs


@dataclass
class Preprocessed:
    """A hyperparameter entry split into what goes where."""

    algo_kwargs: dict[str, Any]  # to the algorithm's constructor
    n_envs: int
    n_timesteps: int
    normalize_kwargs: dict[str, Any] | None  # VecNormalize kwargs, None: no normalization
    wrappers: list[tuple[str, dict[str, Any]]]  # env_wrapper entries
    actor_init: dict[str, float] | None = None  # init_actor_output's kwargs, None: SB3's init
    actor_lr_scale: float | None = None  # scale_actor_learning_rate's, None: the same rate


#: ``actor_init``'s keys (:func:`init_actor_output`; a key left out keeps SB3's initialisation).
ACTOR_INIT_KEYS = ("mu_scale", "log_std")


def init_actor_output(
    model: BaseAlgorithm, mu_scale: float = 1.0, log_std: float | None = None
) -> None:
    """Re-initialise the output layers of a new SAC actor, so that training starts from a chosen
    deterministic action and exploration noise.

    SB3's SAC actor ends in two linear layers on its last hidden layer: ``mu`` (the mean of the
    Gaussian before the tanh) and ``log_std``. ``mu_scale`` multiplies the weights and bias of
    ``mu`` and the weights of ``log_std`` (0: the mean is 0 and the log-std is constant for every
    observation; SB3's default initialisation gives means of order 0.1-0.5). ``log_std``, if
    given, sets the bias of the ``log_std`` layer (with ``mu_scale`` 0 the initial log-std of
    every action; SB3's default is about 0, a std of about 1 before the tanh).

    With gain actions (``GainActions``) the deterministic action tanh(0) = 0 is the wrapper's
    law (its ``offset``, scheduled), so ``mu_scale: 0`` makes the step-0 policy that law.
    """
    if not isinstance(model, SAC):
        raise ValueError(f"actor_init applies to SAC only, not {type(model).__name__}")
    actor = model.actor
    if not (isinstance(actor.mu, nn.Linear) and isinstance(actor.log_std, nn.Linear)):
        raise ValueError("actor_init needs SAC's plain Gaussian actor (no use_sde)")
    with torch.no_grad():
        actor.mu.weight.mul_(float(mu_scale))
        actor.mu.bias.mul_(float(mu_scale))
        actor.log_std.weight.mul_(float(mu_scale))
        if log_std is not None:
            actor.log_std.bias.fill_(float(log_std))


def scale_actor_learning_rate(model: BaseAlgorithm, scale: float) -> None:
    """Train a SAC model's actor at ``scale`` times its learning rate (schedule included); the
    critic and the entropy coefficient keep the rate itself.

    SB3's SAC has one learning rate for all three. Started from a good law (``actor_init``),
    the actor follows the action-gradient of a critic that is still fitting the returns' scale;
    a fast critic and a slow actor let the critic learn before the actor moves far. A training
    setting, not part of the saved model: ``agents/train.py`` applies it on every start, resume
    included (a step pre-hook on the actor's optimizer sets its rate before each step).
    """
    if not isinstance(model, SAC):
        raise ValueError(f"actor_lr_scale applies to SAC only, not {type(model).__name__}")

    def set_rate(optimizer: torch.optim.Optimizer, *_: Any) -> None:
        rate = float(model.lr_schedule(model._current_progress_remaining)) * float(scale)
        for group in optimizer.param_groups:
            group["lr"] = rate

    model.actor.optimizer.register_step_pre_hook(set_rate)


def preprocess(raw: dict[str, Any], n_actions: int = 3) -> Preprocessed:
    """Interpret a raw entry the way rl-baselines3-zoo's ExperimentManager does. ``n_actions``:
    the env's action size (3), unless a wrapper of the entry declares another (``ACTION_DIM``);
    the action noise has that size."""
    hp = dict(raw)
    n_envs = int(hp.pop("n_envs", 1))
    n_timesteps = int(float(hp.pop("n_timesteps")))
    normalize = hp.pop("normalize", False)
    normalize_kwargs: dict[str, Any] | None = None
    if isinstance(normalize, str):
        normalize_kwargs = dict(eval(normalize, {"__builtins__": {}}, {"dict": dict}))  # noqa: S307
    elif isinstance(normalize, dict):
        normalize_kwargs = dict(normalize)
    elif normalize:
        normalize_kwargs = {}
    if normalize_kwargs is not None and "gamma" in hp:
        normalize_kwargs["gamma"] = hp["gamma"]
    wrappers = wrapper_specs(hp.pop("env_wrapper", None))
    actor_init = hp.pop("actor_init", None)
    if isinstance(actor_init, str):
        actor_init = eval(actor_init, {"__builtins__": {}}, {"dict": dict})  # noqa: S307
    if actor_init is not None:
        if not isinstance(actor_init, dict) or set(actor_init) - set(ACTOR_INIT_KEYS):
            raise ValueError(f"actor_init is a mapping of {ACTOR_INIT_KEYS}, got {actor_init!r}")
        actor_init = {k: float(v) for k, v in actor_init.items()}
    actor_lr_scale = hp.pop("actor_lr_scale", None)
    if actor_lr_scale is not None:
        actor_lr_scale = float(actor_lr_scale)
        if not actor_lr_scale > 0:
            raise ValueError(f"actor_lr_scale must be positive, got {actor_lr_scale}")
    for name, _ in wrappers:  # a wrapper that changes the action (GainActions) says its size
        n_actions = int(getattr(import_name(name), "ACTION_DIM", n_actions))
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in hp:
            hp[key] = _schedule(hp[key])
    if isinstance(hp.get("policy_kwargs"), str):
        hp["policy_kwargs"] = eval(  # noqa: S307
            hp["policy_kwargs"], {"__builtins__": {}}, {"dict": dict, "nn": nn}
        )
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    noise_type = hp.pop("noise_type", None)
    noise_std = hp.pop("noise_std", None)
    if noise_type is not None:
        sigma = float(noise_std) * np.ones(n_actions)
        if "normal" in noise_type:
            hp["action_noise"] = NormalActionNoise(np.zeros(n_actions), sigma)
        elif "ornstein-uhlenbeck" in noise_type:
            hp["action_noise"] = OrnsteinUhlenbeckActionNoise(np.zeros(n_actions), sigma)
        else:
            raise ValueError(f"unknown noise_type {noise_type!r}")
    return Preprocessed(
        hp, n_envs, n_timesteps, normalize_kwargs, wrappers, actor_init, actor_lr_scale
    )


def evaluation_env_kwargs(env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The training env kwargs without the training-only ones (:data:`TRAINING_ONLY_ENV_KWARGS`):
    what the policy's interface needs (``action_mode``, the law in the loop, its scale)."""
    return {k: v for k, v in env_kwargs.items() if k not in TRAINING_ONLY_ENV_KWARGS}


def load_config(run_dir: str | Path) -> dict[str, Any]:
    """The ``config.yml`` of a run folder or committed policy; :class:`UserError` where the
    folder or the file is missing or the file is not a YAML mapping."""
    run = Path(run_dir)
    if not run.is_dir():
        raise UserError(f"{run}: no such folder (a run or policy folder holds config.yml)")
    cfg = read_yaml(run / "config.yml")
    if not isinstance(cfg, dict):
        raise UserError(f"{run / 'config.yml'}: not a mapping of config keys")
    return dict(cfg)


def check_config(cfg: dict[str, Any], path: str | Path) -> None:
    """:class:`UserError` unless the config ``cfg`` (read from ``path``) names a known
    algorithm, a registered env id and existing features."""
    from agents.wrappers import Feature

    for key in ("algo", "env_id", "hyperparams"):
        if key not in cfg:
            raise UserError(f"{path}: no {key!r} key; is this a config.yml of agents/train.py?")
    if cfg["algo"] not in ALGO_NAMES:
        raise UserError(f"{path}: unknown algo {cfg['algo']!r}; one of {list(ALGO_NAMES)}")
    if cfg["env_id"] not in VARIANT_IDS:
        raise UserError(
            f"{path}: env_id {cfg['env_id']!r} is not a registered id; one of {list(VARIANT_IDS)}"
        )
    for name, _ in wrapper_specs(cfg["hyperparams"].get("env_wrapper")):
        try:
            cls = import_name(name)
        except (ImportError, AttributeError, ValueError):
            cls = None
        if not (isinstance(cls, type) and issubclass(cls, Feature)):
            raise UserError(f"{path}: env_wrapper names {name!r}, not a feature of agents.wrappers")


def run_script(main: Callable[[list[str]], Any], argv: Sequence[str] | None = None) -> int:
    """Run a script's ``main(argv)``: 0 when it returns; where it raises :class:`UserError`,
    its message on one line of stderr and 2 (with ``--debug`` in ``argv`` or
    ``PRISMATIC_ARM_DEBUG=1`` in the environment, the exception propagates, with its
    traceback). Programming errors always propagate."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args or os.environ.get("PRISMATIC_ARM_DEBUG", "") not in ("", "0")
    try:
        main(args)
    except UserError as e:
        if debug:
            raise
        prog = Path(sys.argv[0]).name or "agents"
        print(f"{prog}: error: {e} (--debug shows the traceback)", file=sys.stderr)
        return 2
    return 0
