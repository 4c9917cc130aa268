"""The agents' observation, action and reward features, each written once, as Gymnasium vector
wrappers over the native vector env.

A hyperparameter entry names its features in ``env_wrapper`` (``agents.wrappers.ErrorFeatures``,
with keyword arguments), innermost first; :func:`wrap` builds that stack over a
:class:`~prismatic_arm.vector.PrismaticArmVectorEnv` (a vector env of one for single-env use).
The same function builds the training env (``agents/train.py``, under
``prismatic_arm.sb3.NativeVecEnv``) and the env a trained policy is evaluated and replayed on
(``agents.policy.TrainedPolicy.wrap_env``, which ``prismatic_arm.protocol.run_split`` calls), as
rl-baselines3-zoo's ``create_test_env`` rebuilds the training wrappers from the config: a feature
is computed in one place for both.

Every feature is a :class:`Feature`: one batched function of the rows' observations, actions or
rewards, and per-row episode state that starts over where a row's episode starts, in every
autoreset mode of the vector env (``"same_step"``: the rows that ended in the step, whose
``infos["final_obs"]`` get the ended episode's features; ``"next_step"``: the rows reset in the
step after their end, which get no shaping; ``"disabled"``: the rows of a masked reset).
Reward features change the reward only (the env's own return stays in its
``info["episode_metrics"]``, which the protocol reports).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper
from numpy.typing import NDArray

from agents.common import import_name
from prismatic_arm import task
from prismatic_arm.controllers import (
    ERR,
    SPEED,
    BrakingController,
    BrakingLaw,
    GainSchedule,
    ScheduledController,
)
from prismatic_arm.scenario import SETTLING_BAND
from prismatic_arm.task import OBS_DIM

_BAND = np.asarray(SETTLING_BAND, dtype=np.float64)
_LOGREF = np.log1p(np.asarray(task.E_REF, dtype=np.float64) / _BAND)
#: The scale of the I_C3 feature (:class:`ObserveIC3`), kg·m²: the largest registered I_C3.
I_C3_SCALE = 0.15


class Feature(VectorWrapper):
    """A feature of the agents' env: a vector wrapper with per-row episode state.

    Subclasses override what they change, each on the whole batch: :meth:`observe` (the
    observations (n, k) -> (n, k')), :meth:`act` (the policy's actions -> the inner env's),
    :meth:`reward` (the rewards (n,) after a step, from each row's observation and float64
    errors after it), :meth:`start` (the state of the rows whose episode starts, from their
    first observation and the reset's infos) and :meth:`stepped` (state after a step, from the
    policy's actions). :attr:`inner_obs` is the inner env's latest observation (n, k).
    """

    def __init__(self, env: VectorEnv) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        self._mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        #: Next-step autoreset: the rows that ended in the last step, reset in the next one.
        self._resetting = np.zeros(env.num_envs, dtype=np.bool_)
        self.inner_obs: NDArray[Any] | None = None

    # ---- what a feature changes (identity by default) ----

    def observe(self, obs: NDArray[Any]) -> NDArray[Any]:
        return obs

    def act(self, actions: NDArray[Any]) -> NDArray[Any]:
        return actions

    def reward(
        self, rewards: NDArray[Any], obs: NDArray[Any], errors: NDArray[np.float64]
    ) -> NDArray[Any]:
        return rewards

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        """The rows ``rows`` (n,) start an episode at ``obs`` (n, k), with the reset's ``info``."""

    def stepped(self, actions: NDArray[Any]) -> None:
        """A step was taken with the policy's ``actions``."""

    # ---- the vector env API ----

    def reset(
        self, *, seed: Any = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[Any], dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        rows = np.ones(self.num_envs, dtype=np.bool_)
        if options is not None and options.get("reset_mask") is not None:
            rows = np.asarray(options["reset_mask"], dtype=np.bool_).reshape(self.num_envs)
        self._resetting[rows] = False
        self.inner_obs = obs
        self.start(rows, obs, info)
        return self.observe(obs), info

    def step(self, actions: Any) -> tuple[NDArray[Any], Any, Any, Any, dict[str, Any]]:
        if self.inner_obs is None:
            raise RuntimeError("call reset() before step()")
        actions = np.asarray(actions)
        obs, rewards, terminated, truncated, info = self.env.step(self.act(actions))
        ended = np.asarray(terminated | truncated, dtype=np.bool_)
        errors = np.asarray(info["errors"], dtype=np.float64)
        if self._mode == AutoresetMode.SAME_STEP:
            started = ended
            after, after_errors = obs, errors
            if ended.any():  # the ended rows' last step: its observation and errors
                final = np.asarray(info["final_obs"])
                after = np.where(ended[:, None], final, obs)
                final_errors = np.asarray(info["final_info"]["errors"], dtype=np.float64)
                after_errors = np.where(ended[:, None], final_errors, errors)
            rewards = self.reward(rewards, after, after_errors)
        else:  # next-step (or no) autoreset: a row reset in this step gets no reward of ours
            started = self._resetting.copy()
            shaped = self.reward(rewards, obs, errors)
            rewards = np.where(started, rewards, shaped)
            if self._mode == AutoresetMode.NEXT_STEP:
                self._resetting = ended
            else:  # disabled: rows start only where reset() is told to reset them
                self._resetting = np.zeros_like(ended)
        self.stepped(actions)
        if self._mode == AutoresetMode.SAME_STEP and ended.any():
            info = {**info, "final_obs": self.observe(np.asarray(info["final_obs"]))}
        if started.any():
            self.start(started, obs, info)
        self.inner_obs = obs
        return self.observe(obs), rewards, terminated, truncated, info


def _appended(space: spaces.Box, low: Any, high: Any) -> spaces.Box:
    """``space`` with the bounds ``low``, ``high`` (m,) appended."""
    lo = np.concatenate([space.low, np.asarray(low, dtype=np.float32)])
    hi = np.concatenate([space.high, np.asarray(high, dtype=np.float32)])
    return spaces.Box(lo, hi, dtype=np.float32)


def _set_observation_space(wrapper: VectorWrapper, single: spaces.Box) -> None:
    from gymnasium.vector.utils import batch_space

    wrapper.single_observation_space = single
    wrapper.observation_space = batch_space(single, wrapper.num_envs)


def _set_action_space(wrapper: VectorWrapper, single: spaces.Box) -> None:
    from gymnasium.vector.utils import batch_space

    wrapper.single_action_space = single
    wrapper.action_space = batch_space(single, wrapper.num_envs)


# ---- Observation features ----


def _log_scaled(e: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.sign(e) * np.log1p(np.abs(e) / _BAND) / _LOGREF


def error_features(obs: NDArray[np.floating[Any]], horizon: float = 0.0) -> NDArray[np.float32]:
    """obs (..., k >= 11) -> (..., k + 3), or (..., k + 6) with ``horizon > 0``: the observation
    followed by log-scaled signed errors ``f(e_i)`` and, with a horizon [s], ``f(e_i + horizon
    de_i/dt)``,

        f(e_i) = sign(e_i) log(1 + |e_i|/b_i) / log(1 + e_ref_i/b_i),

    the shape of the env's ``r_error`` term: about +-1 one step response away, +-0.09 at the
    band's edge ``b_i = 1e-3``, with a slope of ~140 per rad (~1600 per m for e3) at the target.
    The raw errors reach the network as ~1e-3 of their spread, too small for a layer of 64 units
    to resolve the band. The extrapolated error is the quantity :class:`OvershootPenalty`
    watches: where it crosses zero, the coordinate must brake.
    """
    o = np.asarray(obs, dtype=np.float32)
    e = o[..., ERR].astype(np.float64)
    parts = [o, _log_scaled(e).astype(np.float32)]
    if horizon > 0.0:
        ahead = e + horizon * o[..., SPEED].astype(np.float64)
        parts.append(_log_scaled(ahead).astype(np.float32))
    return np.concatenate(parts, axis=-1)


class ErrorFeatures(Feature):
    """Appends :func:`error_features` to the observation (3 float32 values, or 6 with
    ``horizon`` > 0 s)."""

    def __init__(self, env: VectorEnv, horizon: float = 0.0) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        if not (np.isfinite(horizon) and horizon >= 0.0):
            raise ValueError(f"ErrorFeatures: horizon must be >= 0 s, got {horizon!r}")
        self.horizon = float(horizon)
        space = env.single_observation_space
        assert isinstance(space, spaces.Box)
        # f is odd and increasing in each error; the extrapolated error's bounds add the speeds'.
        lo, hi = error_features(space.low, 0.0), error_features(space.high, 0.0)
        if self.horizon > 0.0:
            reach = space.high[ERR].astype(np.float64) + self.horizon * space.high[SPEED]
            lo = np.concatenate([lo, -_log_scaled(reach).astype(np.float32)])
            hi = np.concatenate([hi, _log_scaled(reach).astype(np.float32)])
        _set_observation_space(self, spaces.Box(lo, hi, dtype=np.float32))

    def observe(self, obs: NDArray[Any]) -> NDArray[Any]:
        return error_features(obs, self.horizon)


def with_i_c3(obs: NDArray[np.floating[Any]], i_c3: Any) -> NDArray[np.float32]:
    """``obs`` (..., k) followed by the episode's slider inertia ``I_C3 / I_C3_SCALE`` (..., 1):
    ``i_c3`` is one number or one per batch row."""
    o = np.asarray(obs, dtype=np.float32)
    v = np.asarray(i_c3, dtype=np.float64) / I_C3_SCALE
    col = np.broadcast_to(v.astype(np.float32)[..., None], o.shape[:-1] + (1,))
    return np.concatenate([o, col], axis=-1)


class ObserveIC3(Feature):
    """Appends the episode's slider inertia (:func:`with_i_c3`: ``I_C3 / 0.15 kg·m²``, from the
    reset's ``info["I_C3"]``, constant over the episode) to the observation.

    I_C3 is a known parameter of the arm (the four evaluation ids fix it; RandomIC3 draws it at
    every reset), which the env's observation does not show; it sets the inertia of link 2 and
    the slider about the q2 axis (11x over the RandomIC3 range) and so how hard the policy may
    brake."""

    def __init__(self, env: VectorEnv) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        space = env.single_observation_space
        assert isinstance(space, spaces.Box)
        _set_observation_space(self, _appended(space, [0.0], [np.inf]))
        self._i_c3 = np.zeros(env.num_envs, dtype=np.float64)

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        self._i_c3[rows] = np.asarray(info["I_C3"], dtype=np.float64)[rows]

    def observe(self, obs: NDArray[Any]) -> NDArray[Any]:
        return with_i_c3(obs, self._i_c3)


class LastAction(Feature):
    """Appends the policy's action of the last step, clipped to [-1, 1] (zeros on an episode's
    first observation), to the observation: with a reward that charges the change of the action
    (:class:`EffortRatePenalty`) the reward is then a function of what the policy sees. It must
    come after the action features (it shows the policy's action, not the env's)."""

    def __init__(self, env: VectorEnv) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        space, act = env.single_observation_space, env.single_action_space
        assert isinstance(space, spaces.Box) and isinstance(act, spaces.Box)
        k = int(np.prod(act.shape))
        _set_observation_space(self, _appended(space, -np.ones(k), np.ones(k)))
        self._last = np.zeros((env.num_envs, k), dtype=np.float32)

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        self._last[rows] = 0.0

    def stepped(self, actions: NDArray[Any]) -> None:
        a = np.asarray(actions, dtype=np.float32).reshape(self._last.shape)
        self._last = np.clip(a, -1.0, 1.0)

    def observe(self, obs: NDArray[Any]) -> NDArray[Any]:
        o = np.asarray(obs, dtype=np.float32)
        return np.concatenate([o, self._last], axis=-1)


# ---- Action features: a residual law of the package, modulated by the policy ----


class _ResidualLaw(Feature):
    """The policy's action (n, 6) in [-1, 1] modulates one of the package's residual laws
    (``prismatic_arm.controllers``), whose residual action goes to the env: the law's
    ``episode_state`` is taken where each row's episode starts (its first observation and the
    episode's arm), its ``action`` at every step from the inner env's latest observation."""

    #: The size of the action the policy sends (``agents.common.preprocess`` sizes noise by it).
    ACTION_DIM = 6

    def __init__(self, env: VectorEnv, controller: Any) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        self.controller = controller
        box = spaces.Box(-1.0, 1.0, shape=(self.ACTION_DIM,), dtype=np.float32)
        _set_action_space(self, box)
        self._state: Any = None

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        params = self.controller.episode_params()
        fresh = self.controller.episode_state(obs[rows][:, :OBS_DIM], params[rows])
        if self._state is None or rows.all():
            self._state = fresh
            return
        values, packed = self._state.values.copy(), self._state.params.copy()
        values[rows], packed[rows] = fresh.values, fresh.params
        self._state = type(fresh)(packed, values)

    def act(self, actions: NDArray[Any]) -> NDArray[Any]:
        assert self.inner_obs is not None
        u = np.asarray(actions).reshape(self.num_envs, self.ACTION_DIM)
        return self.controller.action(self.inner_obs[:, :OBS_DIM], self._state, u)


class BrakingActions(_ResidualLaw):
    """The policy's action scales the braking law's ``omega`` and ``zeta``
    (``prismatic_arm.controllers.BrakingController``; 0: the law of ``omega``, ``zeta``,
    ``fraction``, one number or three each)."""

    def __init__(
        self,
        env: VectorEnv,  # type: ignore[type-arg]
        omega: Any = BrakingLaw.omega,
        zeta: Any = BrakingLaw.zeta,
        fraction: Any = BrakingLaw.fraction,
    ) -> None:
        law = BrakingLaw(omega=omega, zeta=zeta, fraction=fraction)
        super().__init__(env, BrakingController(env.unwrapped, law))


class GainActions(_ResidualLaw):
    """The policy's action is the exponents of six PD gains
    (``prismatic_arm.controllers.ScheduledController``: ``KP_REF``, ``KD_REF`` times
    ``10^(1.5 (u + offset + schedule d + lighter min(d, 0)))``, with ``d`` from the episode's
    inertia about joint 2): ``offset``, ``i_c3_schedule`` and ``i_c3_lighter`` are one number
    or six each (default 0)."""

    def __init__(
        self,
        env: VectorEnv,  # type: ignore[type-arg]
        offset: Any = 0.0,
        i_c3_schedule: Any = 0.0,
        i_c3_lighter: Any = 0.0,
    ) -> None:
        law = GainSchedule(offset=offset, schedule=i_c3_schedule, lighter=i_c3_lighter)
        super().__init__(env, ScheduledController(env.unwrapped, law))


# ---- Reward features (training-time shaping) ----


class _TravelDirection(Feature):
    """A reward feature that reads each coordinate's direction of travel ``d_i = -sign(e_i(0))``,
    recorded at every episode's start (``0`` for a coordinate that starts on its target)."""

    def __init__(self, env: VectorEnv) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        self._direction = np.zeros((env.num_envs, 3))

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        self._direction[rows] = -np.sign(np.asarray(info["errors"], dtype=np.float64)[rows])


class OvershootPenalty(_TravelDirection):
    """Training-time shaping against overshoot: ``reward - sum_i p_i`` with, per coordinate,

        p_i = w_i * (1 + min(o_i / b_i, cap))   if o_i > 0,   else 0,
        o_i = max(0, d_i (e_i + horizon * de_i/dt) + (margin_i - allowance_i) b_i),
        d_i = -sign(e_i(0))

    ``d_i`` is the direction of travel and ``o_i`` the excursion past the point ``margin_i b_i``
    short of the target of the error extrapolated ``horizon`` seconds ahead at the current speed;
    with ``horizon = 0`` and ``margin = 0`` it is the excursion whose episode maximum
    ``prismatic_arm.metrics`` reports as overshoot. A coordinate that starts on its target
    (``e_i(0) = 0``) is not penalized. Keeping ``e_i + horizon de_i/dt`` on the start's side of
    the target makes the error shrink no faster than ``exp(-t/horizon)``, so it never crosses:
    the penalty asks for that, and pays before the crossing rather than after it. The constant
    part makes any crossing cost ``w_i`` per step (more than the ~0.02 per step the log error
    term gains by sitting on the target rather than 0.3 b_i short of it), the linear part grades
    larger ones; the margin (a fraction of the band) keeps the arm's resting point that far on
    the start's side. ``allowance`` (in bands) leaves excursions up to ``allowance_i b_i`` past
    the target unpenalized, as the target's criterion does. ``b_i`` is the settling band;
    ``weight``, ``margin`` and ``allowance`` are one number or one per coordinate (q1, q2, q3);
    ``horizon`` in s.
    """

    def __init__(
        self,
        env: VectorEnv,  # type: ignore[type-arg]
        weight: Any = 0.05,
        horizon: float = 0.0,
        margin: Any = 0.0,
        cap: float = 10.0,
        allowance: Any = 0.0,
    ) -> None:
        super().__init__(env)
        w, m, a = (_three("OvershootPenalty", k, v) for k, v in
                   (("weight", weight), ("margin", margin), ("allowance", allowance)))  # fmt: skip
        for key, value in (("horizon", horizon), ("cap", cap)):
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"OvershootPenalty: {key} must be >= 0, got {value!r}")
        self.weight, self.horizon, self.offset, self.cap = w, float(horizon), m - a, float(cap)

    def reward(
        self, rewards: NDArray[Any], obs: NDArray[Any], errors: NDArray[np.float64]
    ) -> NDArray[Any]:
        return rewards - overshoot_penalty(
            errors,
            np.asarray(obs, dtype=np.float64)[:, SPEED],
            self._direction,
            self.weight,
            self.horizon,
            self.offset,
            self.cap,
        )


def _three(owner: str, name: str, value: Any) -> NDArray[np.float64]:
    """One number or three (>= 0) as (3,) float64; ``ValueError`` naming ``name`` otherwise."""
    try:
        v = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: {name} must be one number or three, got {value!r}") from None
    if not np.all(np.isfinite(v) & (v >= 0.0)):
        raise ValueError(f"{owner}: {name} must be >= 0, got {value!r}")
    return v


def overshoot_penalty(
    errors: NDArray[np.float64],
    speeds: NDArray[np.float64],
    direction: NDArray[np.float64],
    weight: NDArray[np.float64],
    horizon: float,
    offset: NDArray[np.float64],
    cap: float,
) -> NDArray[np.float64]:
    """``sum_i p_i`` of :class:`OvershootPenalty` (...,) for errors, speeds and directions of
    travel (..., 3); ``weight``, ``offset`` (3,: the margin less the allowance, in bands),
    ``horizon`` in s, ``cap``."""
    ahead = np.asarray(errors, dtype=np.float64) + horizon * np.asarray(speeds, dtype=np.float64)
    past = direction * ahead + np.where(direction != 0.0, offset * _BAND, 0.0)
    graded = 1.0 + np.minimum(past / _BAND, cap)
    return np.sum(np.where(past > 0.0, weight * graded, 0.0), axis=-1)


class PeakOvershootPenalty(_TravelDirection):
    """Training-time shaping on the episode's largest overshoot, the quantity the target's
    overshoot criterion reads: per coordinate, with ``o_i(t) = max(0, -sign(e_i(0)) e_i(t))``
    the excursion past the target and ``M_i(t) = max_{s<=t} o_i(s)`` its running maximum,

        reward - sum_i [ weight_i (M_i(t) - M_i(t-1)) / b_i
                         + exceed_i * 1(M_i(t) > allowance_i b_i >= M_i(t-1)) ]

    ``b_i`` the settling band. Over an episode the penalty sums to ``sum_i weight_i M_i / b_i``
    plus ``exceed_i`` for each coordinate whose overshoot passed ``allowance_i b_i``: a function
    of the episode's peak overshoot only, paid at the step that sets it. Unlike a per-step
    penalty it is bounded per episode, so ending an episode early never avoids it, and it
    charges an overshoot once, however slowly the arm returns. A coordinate that starts on its
    target (``e_i(0) = 0``) is not penalized. ``weight``, ``exceed`` and ``allowance`` (in
    bands) are one number or one per coordinate (q1, q2, q3)."""

    def __init__(
        self,
        env: VectorEnv,  # type: ignore[type-arg]
        weight: Any = 1.0,
        exceed: Any = 0.0,
        allowance: Any = 0.5,
    ) -> None:
        super().__init__(env)
        self.weight, self.exceed, self.allowance = (
            _three("PeakOvershootPenalty", k, v)
            for k, v in (("weight", weight), ("exceed", exceed), ("allowance", allowance))
        )
        self._peak = np.zeros((env.num_envs, 3))

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        super().start(rows, obs, info)
        self._peak[rows] = 0.0

    def reward(
        self, rewards: NDArray[Any], obs: NDArray[Any], errors: NDArray[np.float64]
    ) -> NDArray[Any]:
        past = np.maximum(0.0, self._direction * np.asarray(errors, dtype=np.float64)) / _BAND
        peak = np.maximum(self._peak, past)
        crossed = (peak > self.allowance) & (self._peak <= self.allowance)
        penalty = self.weight * (peak - self._peak) + np.where(crossed, self.exceed, 0.0)
        self._peak = peak
        return rewards - penalty.sum(axis=-1)


class PrecisionBonus(Feature):
    """Training-time shaping for coming to rest *on* the target, not at the band's edge:
    ``reward + weight * (1/3) sum_i max(0, 1 - |e_i| / b_i)``, linear inside the settling band
    ``b_i`` and zero outside it. The env's reward changes by about 0.004 per step between resting
    0.3 b_i short of a target and resting on it (its log error term), too little for the policy
    to learn to cancel its own small bias; with ``weight = 1`` the same difference is worth 0.1
    per step per coordinate."""

    def __init__(self, env: VectorEnv, weight: float = 1.0) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        if not (np.isfinite(weight) and weight >= 0.0):
            raise ValueError(f"PrecisionBonus: weight must be >= 0, got {weight!r}")
        self.weight = float(weight)

    def reward(
        self, rewards: NDArray[Any], obs: NDArray[Any], errors: NDArray[np.float64]
    ) -> NDArray[Any]:
        inside = np.maximum(0.0, 1.0 - np.abs(errors) / _BAND)
        return rewards + self.weight * inside.mean(axis=-1)


class EffortRatePenalty(Feature):
    """Training-time shaping against effort chatter (effort mode): ``reward - weight * mean_i
    (a_i(t) - a_i(t - dt))^2`` on the clipped action, zero on an episode's first step. The env's
    effort term (``-0.01 mean_i a_i^2``) costs about 0.001 per step for a q1 effort that swings
    between -0.9 and +0.5 of its range on every step; with ``weight = 0.1`` that swing costs about
    0.07 per step, while a smooth manoeuvre (changes of a few hundredths per step) costs almost
    nothing."""

    def __init__(self, env: VectorEnv, weight: float = 0.1) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        if not (np.isfinite(weight) and weight >= 0.0):
            raise ValueError(f"EffortRatePenalty: weight must be >= 0, got {weight!r}")
        self.weight = float(weight)
        act = env.single_action_space
        assert isinstance(act, spaces.Box)
        k = int(np.prod(act.shape))
        self._last = np.zeros((env.num_envs, k))
        self._now = np.zeros((env.num_envs, k))
        self._first = np.ones(env.num_envs, dtype=np.bool_)

    def start(self, rows: NDArray[np.bool_], obs: NDArray[Any], info: dict[str, Any]) -> None:
        self._first[rows] = True

    def act(self, actions: NDArray[Any]) -> NDArray[Any]:
        self._now = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0).reshape(
            self._last.shape
        )
        return actions

    def reward(
        self, rewards: NDArray[Any], obs: NDArray[Any], errors: NDArray[np.float64]
    ) -> NDArray[Any]:
        change = self.weight * np.mean((self._now - self._last) ** 2, axis=-1)
        return rewards - np.where(self._first, 0.0, change)

    def stepped(self, actions: NDArray[Any]) -> None:
        self._last = self._now.copy()
        self._first[:] = False


def wrap(env: VectorEnv, specs: list[tuple[str, dict[str, Any]]]) -> VectorEnv:  # type: ignore[type-arg]
    """``env`` inside the features of ``specs`` (``agents.common.wrapper_specs`` of an
    ``env_wrapper`` entry: ``[(name, kwargs), ...]``, innermost first). Each name must be a
    :class:`Feature` (``ValueError`` otherwise)."""
    for name, kwargs in specs:
        try:
            cls = import_name(name)
        except (ImportError, AttributeError, ValueError):
            raise ValueError(f"env_wrapper names {name!r}, which does not exist") from None
        if not (isinstance(cls, type) and issubclass(cls, Feature)):
            raise ValueError(f"env_wrapper names {name!r}, which is not an agents.wrappers feature")
        env = cls(env, **kwargs)
    return env
