"""A trained policy: a model, its normalization statistics and its config, behind
Stable-Baselines3's ``predict``.

The policy's features are not re-implemented here: :meth:`TrainedPolicy.wrap_env` builds the
config's ``env_wrapper`` stack (``agents.wrappers.wrap``) over the vector env it is run on, the
same stack ``agents/train.py`` trained it on, and ``prismatic_arm.protocol.run_split`` steps the
wrapped env. :meth:`TrainedPolicy.predict` applies the saved ``VecNormalize`` statistics to the
wrapped env's observations (``normalize_obs``, frozen) and returns the model's deterministic
action, which the stack's action features turn into the env's.
"""

from __future__ import annotations

import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.vector import VectorEnv
from numpy.typing import NDArray
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from agents.common import (
    UserError,
    algo_class,
    check_config,
    evaluation_env_kwargs,
    load_config,
    wrapper_specs,
)
from agents.wrappers import wrap


class TrainedPolicy:
    """A model, its ``VecNormalize`` statistics (or None) and the run's config (``config.yml``:
    ``hyperparams.env_wrapper``, the features; ``env_kwargs``, the env it was trained on, less
    the training-only ``max_episode_steps``); ``name``: for tables."""

    def __init__(
        self,
        model: BaseAlgorithm,
        vec_normalize: VecNormalize | None,
        config: dict[str, Any],
        name: str = "policy",
    ) -> None:
        self.model = model
        self.vec_normalize = vec_normalize
        self.config = config
        self.wrappers = wrapper_specs(config["hyperparams"].get("env_wrapper"))
        self.env_kwargs = evaluation_env_kwargs(config.get("env_kwargs", {}))
        self.name = name

    def wrap_env(self, env: VectorEnv) -> VectorEnv:  # type: ignore[type-arg]
        """``env`` (a native vector env made with :attr:`env_kwargs`) inside the policy's
        features, as in training."""
        return wrap(env, self.wrappers)

    def normalize(self, observation: NDArray[Any]) -> NDArray[np.float32]:
        """The network's input for observations of the wrapped env: the saved statistics
        applied (if any)."""
        x = np.asarray(observation, dtype=np.float32)
        if self.vec_normalize is None:
            return x
        return np.asarray(self.vec_normalize.normalize_obs(x), dtype=np.float32)

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[Any], Any]:
        """The model's action for observations of the wrapped env (:meth:`wrap_env`)."""
        return self.model.predict(
            self.normalize(observation),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )


def load_vec_normalize(path: str | Path) -> VecNormalize:
    """Saved ``VecNormalize`` statistics, frozen (``training = False``), without a venv:
    ``VecNormalize.save`` pickles the wrapper without its venv, and ``normalize_obs`` needs
    none. :class:`~agents.common.UserError` for a file that holds none."""
    try:
        with open(path, "rb") as f:
            vec_normalize = pickle.load(f)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError) as e:
        raise UserError(f"{path}: cannot read the normalization statistics ({e})") from e
    if not isinstance(vec_normalize, VecNormalize):
        raise UserError(f"{path} does not hold VecNormalize statistics")
    vec_normalize.training = False
    vec_normalize.norm_reward = False
    return vec_normalize


def load_model(path: Path, algo: str) -> BaseAlgorithm:
    """An SB3 model file of ``algo``; :class:`~agents.common.UserError` where it is missing or
    not a model saved by SB3."""
    if not path.is_file():
        raise UserError(f"{path}: no such model file")
    if not zipfile.is_zipfile(path):
        raise UserError(f"{path} is not a Stable-Baselines3 model (not a zip archive)")
    try:
        return algo_class(algo).load(path, device="cpu")
    except (KeyError, ValueError, RuntimeError, zipfile.BadZipFile, EOFError) as e:
        raise UserError(f"{path}: cannot load a {algo} model from it ({e})") from e


def load_policy(
    run_dir: str | Path, model_file: str = "model.zip", stats_file: str = "vecnormalize.pkl"
) -> TrainedPolicy:
    """The policy of a run folder or committed policy folder: ``config.yml``, ``model_file``,
    and ``stats_file`` if the run normalized its observations. A missing or bad file, or a
    config that names an unknown algorithm, id or feature, raises
    :class:`~agents.common.UserError` saying which."""
    run = Path(run_dir)
    if not run.is_dir():
        raise UserError(f"{run}: no such policy folder")
    cfg = load_config(run)
    check_config(cfg, run / "config.yml")
    model = load_model(run / model_file, cfg["algo"])
    stats = run / stats_file
    vec_normalize = load_vec_normalize(stats) if stats.exists() else None
    return TrainedPolicy(model, vec_normalize, cfg, name=run.name)


def make_policy(
    cfg: dict[str, Any],
    model: BaseAlgorithm,
    vec_normalize: VecNormalize | None,
    name: str = "policy",
) -> TrainedPolicy:
    """The :class:`TrainedPolicy` of a run's config and model (training's periodic
    validation)."""
    return TrainedPolicy(model, vec_normalize, cfg, name=name)
