"""A trained model with its observation pipeline, behind Stable-Baselines3's ``predict``.

:class:`TrainedPolicy` is what ``prismatic_arm.evaluation.evaluate`` runs for a trained agent, so
that it is measured exactly as the PD baseline is: the registered env, its own observation, its
own metrics. ``predict`` applies, in the order training did, the observation wrappers named in the
run's ``env_wrapper`` (``agents.wrappers.ErrorFeatures``) and the saved ``VecNormalize``
statistics (``normalize_obs`` with the statistics frozen), then the model's deterministic
action. Reward-only wrappers (the training-time shaping) play no part at evaluation.
"""

from __future__ import annotations

import functools
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from agents.common import ALGOS, evaluation_env_kwargs, load_config, wrapper_specs
from agents.wrappers import error_features, gain_residual
from prismatic_arm import task

#: Observation transforms of the wrappers that change the observation (name -> function).
OBSERVATION_WRAPPERS: dict[str, Callable[[NDArray[Any]], NDArray[np.float32]]] = {
    "agents.wrappers.ErrorFeatures": error_features,
}
#: Wrappers that leave the observation alone (reward shaping, time limits).
#: Wrappers that turn the network's action into the env's (applied after the network).
ACTION_WRAPPERS = ("agents.wrappers.GainActions",)
OTHER_WRAPPERS = (
    "agents.wrappers.OvershootPenalty",
    "agents.wrappers.PrecisionBonus",
    "gymnasium.wrappers.TimeLimit",
)


def observation_pipeline(
    env_wrapper: Any,
) -> list[Callable[[NDArray[Any]], NDArray[np.float32]]]:
    """The observation transforms of a run's ``env_wrapper`` list, innermost first."""
    out = []
    for name, kwargs in wrapper_specs(env_wrapper):
        if name in OBSERVATION_WRAPPERS:
            out.append(functools.partial(OBSERVATION_WRAPPERS[name], **kwargs))
        elif name not in OTHER_WRAPPERS and name not in ACTION_WRAPPERS:
            raise ValueError(f"unknown wrapper {name!r}: is it an observation wrapper?")
    return out


class TrainedPolicy:
    """A model, its observation transforms and its ``VecNormalize`` statistics.

    ``model``: an SB3 model; ``transforms``: observation functions applied first, in order;
    ``vec_normalize``: the statistics saved with the model, or None; ``env_kwargs``: the env
    kwargs it was trained with (``action_mode``, ``residual_scale``, ...), which evaluation must
    pass to ``gymnasium.make``; ``name``: for tables.
    """

    def __init__(
        self,
        model: BaseAlgorithm,
        transforms: list[Callable[[NDArray[Any]], NDArray[np.float32]]] | None = None,
        vec_normalize: VecNormalize | None = None,
        env_kwargs: dict[str, Any] | None = None,
        name: str = "policy",
    ) -> None:
        self.model = model
        self.transforms = list(transforms or [])
        self.vec_normalize = vec_normalize
        self.env_kwargs = dict(env_kwargs or {})
        self.name = name
        #: Efforts at residual action ±1 when the network outputs gains (GainActions), else None.
        self.gain_scale: NDArray[np.float64] | None = None

    def use_gain_actions(self) -> None:
        """The network outputs the 6 gains of ``agents.wrappers.GainActions``; ``predict``
        turns them into the env's residual action, at the env kwargs' effort scale."""
        limits = np.asarray(
            self.env_kwargs.get("effort_limits", task.DEFAULT_EFFORT_LIMITS), dtype=np.float64
        )
        self.gain_scale = limits * float(self.env_kwargs.get("residual_scale", 1.0))

    def preprocess(self, observation: NDArray[Any]) -> NDArray[np.float32]:
        """The network's input for env observations (11,) or (n, 11)."""
        x = np.asarray(observation, dtype=np.float32)
        for f in self.transforms:
            x = f(x)
        if self.vec_normalize is not None:
            x = self.vec_normalize.normalize_obs(x)
        return np.asarray(x, dtype=np.float32)

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        action, state = self.model.predict(
            self.preprocess(observation),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        if self.gain_scale is not None:
            action = gain_residual(observation, action, self.gain_scale)
        return np.asarray(action, dtype=np.float32), state


def load_vec_normalize(path: str | Path) -> VecNormalize:
    """Saved ``VecNormalize`` statistics, frozen (``training = False``), without a venv:
    ``VecNormalize.save`` pickles the wrapper without its venv, and ``normalize_obs`` needs
    none."""
    with open(path, "rb") as f:
        vec_normalize = pickle.load(f)
    if not isinstance(vec_normalize, VecNormalize):
        raise TypeError(f"{path} does not hold VecNormalize statistics")
    vec_normalize.training = False
    vec_normalize.norm_reward = False
    return vec_normalize


def load_policy(
    run_dir: str | Path, model_file: str = "model.zip", stats_file: str = "vecnormalize.pkl"
) -> TrainedPolicy:
    """The policy of a run folder or committed policy folder (``config.yml``, ``model_file``,
    ``stats_file`` if the run normalized its observations)."""
    run = Path(run_dir)
    cfg = load_config(run)
    model = ALGOS[cfg["algo"]].load(run / model_file, device="cpu")
    vec_normalize = None
    stats = run / stats_file
    if stats.exists():
        vec_normalize = load_vec_normalize(stats)
    return make_policy(cfg, model, vec_normalize, name=run.name)


def make_policy(
    cfg: dict[str, Any],
    model: BaseAlgorithm,
    vec_normalize: VecNormalize | None,
    name: str = "policy",
) -> TrainedPolicy:
    """The :class:`TrainedPolicy` of a run's config (its wrappers and env kwargs) and model."""
    wrappers = cfg["hyperparams"].get("env_wrapper")
    policy = TrainedPolicy(
        model,
        observation_pipeline(wrappers),
        vec_normalize,
        evaluation_env_kwargs(cfg.get("env_kwargs", {})),
        name=name,
    )
    if any(n in ACTION_WRAPPERS for n, _ in wrapper_specs(wrappers)):
        policy.use_gain_actions()
    return policy
