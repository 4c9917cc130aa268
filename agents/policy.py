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
from agents.wrappers import (
    SPEED,
    BrakingActions,
    GainActions,
    braking_inertia,
    braking_residual,
    braking_settings,
    error_features,
    gain_offset,
    gain_residual,
    integral_settings,
    integrate_errors,
    is_scheduled,
    motion_history,
    scheduled_offset,
    travel_direction,
    with_i_c3,
)
from prismatic_arm import task

#: Observation transforms of the wrappers that change the observation (name -> function).
OBSERVATION_WRAPPERS: dict[str, Callable[[NDArray[Any]], NDArray[np.float32]]] = {
    "agents.wrappers.ErrorFeatures": error_features,
}
#: The observation wrappers with state (the episode's direction of travel; the last step's
#: speed change and residual), applied after the others, in their order: see
#: :meth:`TrainedPolicy.preprocess`.
DIRECTION_WRAPPER = "agents.wrappers.TravelDirection"
HISTORY_WRAPPER = "agents.wrappers.MotionHistory"
#: The episode's I_C3 (a known arm parameter, not in the env's observation): its state comes
#: from the reset info (:meth:`TrainedPolicy.observe_reset`).
I_C3_WRAPPER = "agents.wrappers.ObserveIC3"
#: The integral of the error near the target (its state: the integral, per row) and the last
#: action (the network's, clipped).
INTEGRAL_WRAPPER = "agents.wrappers.ErrorIntegral"
LAST_ACTION_WRAPPER = "agents.wrappers.LastAction"
STATEFUL_WRAPPERS = (
    DIRECTION_WRAPPER,
    HISTORY_WRAPPER,
    I_C3_WRAPPER,
    INTEGRAL_WRAPPER,
    LAST_ACTION_WRAPPER,
)
GAIN_ACTION_DIM = GainActions.ACTION_DIM
assert BrakingActions.ACTION_DIM == GAIN_ACTION_DIM
#: Wrappers that turn the network's action into the env's (applied after the network).
GAIN_WRAPPER = "agents.wrappers.GainActions"
BRAKING_WRAPPER = "agents.wrappers.BrakingActions"
ACTION_WRAPPERS = (GAIN_WRAPPER, BRAKING_WRAPPER)
#: Wrappers that leave the observation alone (reward shaping, time limits).
OTHER_WRAPPERS = (
    "agents.wrappers.EffortRatePenalty",
    "agents.wrappers.OvershootPenalty",
    "agents.wrappers.PrecisionBonus",
    "gymnasium.wrappers.TimeLimit",
)


def observation_pipeline(
    env_wrapper: Any,
) -> list[Callable[[NDArray[Any]], NDArray[np.float32]]]:
    """The observation transforms of a run's ``env_wrapper`` list, innermost first."""
    out = []
    specs = wrapper_specs(env_wrapper)
    names = [n for n, _ in specs]
    if LAST_ACTION_WRAPPER in names and any(
        n in ACTION_WRAPPERS for n in names[names.index(LAST_ACTION_WRAPPER) :]
    ):  # it would see the env's action, the policy keeps the network's
        raise ValueError(f"{LAST_ACTION_WRAPPER} must come after the action wrappers")
    for k, (name, kwargs) in enumerate(specs):
        if name in STATEFUL_WRAPPERS:
            if any(n in OBSERVATION_WRAPPERS for n, _ in specs[k + 1 :]):
                raise ValueError(f"{name} must come after the observation wrappers")
        elif name in OBSERVATION_WRAPPERS:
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
        #: Efforts at residual action ±1 when the network's action goes through an action
        #: wrapper (``GainActions``, ``BrakingActions``), else None.
        self.gain_scale: NDArray[np.float64] | None = None
        #: ``BrakingActions``' settings (``agents.wrappers.braking_settings``) when the network
        #: drives the braking law, else None; each batch row's inertias (set by
        #: :meth:`preprocess` where its episode starts).
        self.braking: dict[str, NDArray[np.float64]] | None = None
        self._inertia: NDArray[np.float64] | None = None
        #: GainActions' offset of the gains (6), with gain actions.
        self.gain_offset: NDArray[np.float64] = np.zeros(6)
        #: GainActions' I_C3 schedule of the gains (6 each: ``i_c3_schedule``,
        #: ``i_c3_lighter``; ``agents.wrappers.scheduled_offset``).
        self.gain_schedule: NDArray[np.float64] = np.zeros(6)
        self.gain_lighter: NDArray[np.float64] = np.zeros(6)
        #: The stateful observation wrappers (``STATEFUL_WRAPPERS``) in their order, and their
        #: state per batch row: the direction of travel (set where an episode starts), the last
        #: observation's speeds and the last residual action (set by :meth:`predict`).
        self.stateful: list[str] = []
        #: The keyword arguments of each stateful wrapper, by name (``ErrorIntegral``'s
        #: ``tau`` and ``window``).
        self.stateful_kwargs: dict[str, dict[str, Any]] = {}
        self._direction: NDArray[np.float32] | None = None
        #: ErrorIntegral's integral and LastAction's action per batch row.
        self._integral: NDArray[np.float32] | None = None
        self._last_action: NDArray[np.float32] | None = None
        self._speeds: NDArray[np.float32] | None = None
        self._residual: NDArray[np.float32] | None = None
        #: The I_C3 of each batch row's episode (kg·m²), from :meth:`observe_reset`.
        self._i_c3: NDArray[np.float64] | None = None

    def observe_reset(self, info: dict[str, Any], rows: Any = None) -> None:
        """Take the episode's I_C3 from a reset's ``info`` (a number for a single env, (n,) for
        a vector env) for the rows ``rows`` (default all), as ``agents.wrappers.ObserveIC3``
        and ``GainActions``' ``i_c3_schedule`` do in training. ``prismatic_arm.protocol`` and
        ``prismatic_arm.evaluation`` call it after every reset; a policy that uses neither
        ignores it."""
        if not self.uses_i_c3:
            return
        v = np.atleast_1d(np.asarray(info["I_C3"], dtype=np.float64))
        if rows is None or self._i_c3 is None or self._i_c3.shape != v.shape:
            self._i_c3 = v.copy()
        else:
            self._i_c3[rows] = v[rows]

    @property
    def uses_i_c3(self) -> bool:
        """Whether the policy needs each episode's I_C3 (:meth:`observe_reset`)."""
        return (
            I_C3_WRAPPER in self.stateful
            or self.braking is not None
            or is_scheduled(self.gain_schedule, self.gain_lighter)
        )

    def _episode_i_c3(self, batch: tuple[int, ...]) -> NDArray[np.float64]:
        if self._i_c3 is None or self._i_c3.size != int(np.prod(batch)):
            raise RuntimeError(
                "the policy uses I_C3: call observe_reset(reset info) after every reset"
            )
        return self._i_c3.reshape(batch)

    def use_gain_actions(self) -> None:
        """The network outputs the 6 gains of ``agents.wrappers.GainActions`` (or, after
        :meth:`use_braking_actions`, the 6 numbers of ``BrakingActions``); ``predict`` turns
        them into the env's residual action, at the env kwargs' effort scale."""
        limits = np.asarray(
            self.env_kwargs.get("effort_limits", task.DEFAULT_EFFORT_LIMITS), dtype=np.float64
        )
        self.gain_scale = limits * float(self.env_kwargs.get("residual_scale", 1.0))

    def use_braking_actions(self, **kwargs: Any) -> None:
        """The network drives ``agents.wrappers.BrakingActions`` with these keyword arguments:
        ``predict`` applies the braking law, with each episode's inertias from the observation
        where it starts and its I_C3 (:meth:`observe_reset`)."""
        self.use_gain_actions()
        self.braking = braking_settings(**kwargs)

    def preprocess(
        self, observation: NDArray[Any], episode_start: Any = None
    ) -> NDArray[np.float32]:
        """The network's input for env observations (11,) or (n, 11).

        With stateful wrappers (:attr:`stateful`: ``agents.wrappers.TravelDirection``,
        ``MotionHistory``, ``ObserveIC3``, ``ErrorIntegral``, ``LastAction``) the input ends
        with their features, in their order, from each row's
        state, which starts over where ``episode_start`` is true (and on the first call, or when
        the batch size changes); pass ``episode_start`` as ``prismatic_arm.protocol`` and
        ``prismatic_arm.evaluation`` do."""
        x = np.asarray(observation, dtype=np.float32)
        for f in self.transforms:
            x = f(x)
        now = np.asarray(observation, dtype=np.float32)
        rows: Any = None  # the rows where an episode starts
        if self._direction is None or self._direction.shape != now[..., :3].shape:
            rows = np.ones(now.shape[:-1], dtype=np.bool_)
            self._direction = np.zeros(now[..., :3].shape, dtype=np.float32)
            self._speeds = now[..., SPEED].copy()
            self._residual = np.zeros(now[..., :3].shape, dtype=np.float32)
            self._integral = np.zeros(now[..., :3].shape, dtype=np.float32)
            n_actions = GAIN_ACTION_DIM if self.gain_scale is not None else 3
            self._last_action = np.zeros(now.shape[:-1] + (n_actions,), dtype=np.float32)
            self._inertia = np.ones(now[..., :3].shape)
        elif episode_start is not None:
            rows = np.asarray(episode_start, dtype=np.bool_).reshape(now.shape[:-1])
        assert self._speeds is not None and self._residual is not None
        assert self._integral is not None and self._last_action is not None
        if INTEGRAL_WRAPPER in self.stateful:  # ErrorIntegral: one period more, after the step
            tau, window = integral_settings(**self.stateful_kwargs.get(INTEGRAL_WRAPPER, {}))
            self._integral = integrate_errors(self._integral, now, tau, window)
        if rows is not None:
            self._direction[rows] = travel_direction(now)[rows]
            self._speeds[rows] = now[..., SPEED][rows]
            self._residual[rows] = 0.0
            self._integral[rows] = 0.0
            self._last_action[rows] = 0.0
            if self.braking is not None and np.any(rows):  # BrakingActions: the new episodes'
                assert self._inertia is not None
                i_c3 = self._episode_i_c3(now.shape[:-1])
                self._inertia[rows] = braking_inertia(now[rows], i_c3[rows])
        for name in self.stateful:
            if name == DIRECTION_WRAPPER:
                x = np.concatenate([x, self._direction], axis=-1)
            elif name == I_C3_WRAPPER:
                x = with_i_c3(x, self._episode_i_c3(now.shape[:-1]))
            elif name == INTEGRAL_WRAPPER:
                x = np.concatenate([x, self._integral], axis=-1)
            elif name == LAST_ACTION_WRAPPER:
                x = np.concatenate([x, self._last_action], axis=-1)
            else:
                x = motion_history(x, self._speeds, self._residual)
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
            self.preprocess(observation, episode_start),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        if LAST_ACTION_WRAPPER in self.stateful:  # what LastAction shows on the next step
            self._last_action = np.clip(np.asarray(action, dtype=np.float32), -1.0, 1.0).reshape(
                np.asarray(observation).shape[:-1] + (-1,)
            )
        if self.braking is not None:  # the episodes' inertias: set by preprocess
            assert self.gain_scale is not None and self._inertia is not None
            obs = np.asarray(observation, dtype=np.float32)
            action = braking_residual(obs, action, self.gain_scale, self._inertia, **self.braking)
        elif self.gain_scale is not None:
            offset: Any = self.gain_offset
            if is_scheduled(self.gain_schedule, self.gain_lighter):
                i_c3 = self._episode_i_c3(np.asarray(observation).shape[:-1])
                offset = scheduled_offset(offset, self.gain_schedule, i_c3, self.gain_lighter)
            action = gain_residual(observation, action, self.gain_scale, offset)
        if HISTORY_WRAPPER in self.stateful:
            # What MotionHistory shows on the next step: these speeds, this residual.
            self._speeds = np.asarray(observation, dtype=np.float32)[..., SPEED].copy()
            self._residual = np.asarray(action, dtype=np.float32).copy()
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


#: The ``algo`` of a ``config.yml`` that names a fixed law (gain or braking), with no network
#: (:class:`ZeroGains`): a controller, evaluated as the trained policies are.
LAW = "law"


class ZeroGains:
    """A stand-in for the network of a gain-action policy that always outputs 0: with
    ``GainActions``' offset and I_C3 schedule (``agents.wrappers.scheduled_offset``) the policy
    is then the fixed gain law the trained networks start from, untrained (with ``BrakingActions``
    the braking law of its settings). SB3's ``predict``
    signature; one action of 6 zeros per observation row."""

    def predict(
        self,
        observation: NDArray[Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        shape = np.asarray(observation).shape[:-1] + (GAIN_ACTION_DIM,)
        return np.zeros(shape, dtype=np.float32), state


def load_policy(
    run_dir: str | Path, model_file: str = "model.zip", stats_file: str = "vecnormalize.pkl"
) -> TrainedPolicy:
    """The policy of a run folder or committed policy folder (``config.yml``, ``model_file``,
    ``stats_file`` if the run normalized its observations). A ``config.yml`` with ``algo:
    law`` (:data:`LAW`) is a fixed law: its ``GainActions`` or ``BrakingActions`` wrapper with
    :class:`ZeroGains` for the network, no model file, no statistics."""
    run = Path(run_dir)
    cfg = load_config(run)
    if cfg["algo"] == LAW:
        policy = make_policy(cfg, ZeroGains(), None, name=run.name)  # type: ignore[arg-type]
        if policy.gain_scale is None:
            raise ValueError(
                f"{run}: a law needs agents.wrappers.GainActions or agents.wrappers.BrakingActions"
            )
        return policy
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
    for n, kwargs in wrapper_specs(wrappers):
        if n == BRAKING_WRAPPER:
            policy.use_braking_actions(**kwargs)
        elif n == GAIN_WRAPPER:
            policy.use_gain_actions()
            policy.gain_offset = gain_offset(kwargs.get("offset", 0.0))
            policy.gain_schedule = gain_offset(kwargs.get("i_c3_schedule", 0.0))
            policy.gain_lighter = gain_offset(kwargs.get("i_c3_lighter", 0.0))
    specs = [(n, kw) for n, kw in wrapper_specs(wrappers) if n in STATEFUL_WRAPPERS]
    policy.stateful = [n for n, _ in specs]
    policy.stateful_kwargs = {n: kw for n, kw in specs}
    return policy
