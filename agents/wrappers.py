"""Observation features and training-time reward shaping for the agents, as Gymnasium wrappers.

Both are named in the hyperparameter files (``env_wrapper``, the rl-baselines3-zoo key), so the
zoo and ``agents/train.py`` build the same training env. Evaluation never uses the shaping: a
trained policy is measured on the registered env through ``prismatic_arm.evaluation.evaluate``,
and :class:`agents.policy.TrainedPolicy` applies the observation features itself.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from prismatic_arm import task
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import DT, SETTLING_BAND

#: Index of the errors e1, e2, e3 in the env's observation.
ERR = slice(8, 11)
#: Index of the speeds dq1, dq2, dq3 (= de/dt) in the env's observation.
SPEED = slice(5, 8)
_BAND = np.asarray(SETTLING_BAND, dtype=np.float64)
_LOGREF = np.log1p(np.asarray(task.E_REF, dtype=np.float64) / _BAND)


def _log_scaled(e: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.sign(e) * np.log1p(np.abs(e) / _BAND) / _LOGREF


def error_features(obs: NDArray[np.floating], horizon: float = 0.0) -> NDArray[np.float32]:
    """obs (..., 11) -> (..., 14), or (..., 17) with ``horizon > 0``: the observation followed
    by log-scaled signed errors ``f(e_i)`` and, with a horizon [s], ``f(e_i + horizon de_i/dt)``,

        f(e_i) = sign(e_i) log(1 + |e_i|/b_i) / log(1 + e_ref_i/b_i),

    the shape of the env's ``r_error`` term: about +-1 one step response away, +-0.09 at the
    band's edge ``b_i = 1e-3``, with a slope of ~140 per rad (~1600 per m for e3) at the target.
    The raw errors reach the network as ~1e-3 of their spread, too small for a layer of 64 units
    to resolve the band. The extrapolated error is the quantity ``OvershootPenalty`` watches:
    where it crosses zero, the coordinate must brake.
    """
    o = np.asarray(obs, dtype=np.float32)
    e = o[..., ERR].astype(np.float64)
    parts = [o, _log_scaled(e).astype(np.float32)]
    if horizon > 0.0:
        ahead = e + horizon * o[..., SPEED].astype(np.float64)
        parts.append(_log_scaled(ahead).astype(np.float32))
    return np.concatenate(parts, axis=-1)


def _feature_space(space: spaces.Box, horizon: float) -> spaces.Box:
    # f is odd and increasing in each error; the extrapolated error's bounds add the speeds'.
    lo = error_features(space.low, 0.0)
    hi = error_features(space.high, 0.0)
    if horizon > 0.0:
        reach = space.high[ERR].astype(np.float64) + horizon * space.high[SPEED]
        lo = np.concatenate([lo, -_log_scaled(reach).astype(np.float32)])
        hi = np.concatenate([hi, _log_scaled(reach).astype(np.float32)])
    return spaces.Box(lo, hi, dtype=np.float32)


class ErrorFeatures(gym.ObservationWrapper):  # type: ignore[type-arg]
    """Appends :func:`error_features` to the observation (11 -> 14 float32 values, or 17 with
    ``horizon`` > 0 s)."""

    def __init__(self, env: gym.Env, horizon: float = 0.0) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        assert isinstance(env.observation_space, spaces.Box)
        self.horizon = float(horizon)
        self.observation_space = _feature_space(env.observation_space, self.horizon)

    def observation(self, observation: NDArray[np.float32]) -> NDArray[np.float32]:
        return error_features(observation, self.horizon)


class VecErrorFeatures(VecEnvWrapper):
    """:class:`ErrorFeatures` for a ``VecEnv`` (the native vector env of ``prismatic_arm.sb3``)."""

    def __init__(self, venv: VecEnv, horizon: float = 0.0) -> None:
        assert isinstance(venv.observation_space, spaces.Box)
        self.horizon = float(horizon)
        space = _feature_space(venv.observation_space, self.horizon)
        super().__init__(venv, observation_space=space)

    def reset(self) -> NDArray[np.float32]:
        return error_features(self.venv.reset(), self.horizon)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            if "terminal_observation" in info:
                info["terminal_observation"] = error_features(
                    info["terminal_observation"], self.horizon
                )
        return error_features(obs, self.horizon), rewards, dones, infos


def travel_direction(obs: NDArray[np.floating]) -> NDArray[np.float32]:
    """The direction of travel ``d_i = -sign(e_i)`` (-1, 0 or 1 per coordinate) of observations
    (..., >= 11) taken at the start of an episode: the side of the target the arm comes from,
    which :class:`OvershootPenalty` calls "short of" the target."""
    return (-np.sign(np.asarray(obs, dtype=np.float32)[..., ERR])).astype(np.float32)


def _append(obs: Any, values: Any) -> Any:
    """``obs`` (..., k) followed by ``values`` (..., m), float32: a stateful wrapper's features."""
    o = np.asarray(obs, dtype=np.float32)
    return np.concatenate([o, np.asarray(values, dtype=np.float32)], axis=-1)


def _appended_space(space: spaces.Box, low: Any, high: Any) -> spaces.Box:
    """``space`` with the bounds ``low``, ``high`` (m,) of a stateful wrapper's features
    appended (:func:`_append`)."""
    return spaces.Box(_append(space.low, low), _append(space.high, high), dtype=np.float32)


class TravelDirection(gym.Wrapper):  # type: ignore[type-arg]
    """Appends the episode's direction of travel (:func:`travel_direction` of its first
    observation: 3 values in {-1, 0, 1}, constant over the episode) to the observation.

    Which side of the target counts as "past" it (the overshoot of ``prismatic_arm.metrics``,
    what :class:`OvershootPenalty` charges) is fixed by the sign of each error at the start;
    once the arm is near its target at rest the observation no longer tells, so without this
    the penalty is not a function of what the policy sees. The wrapper has state (the
    direction): it must be the last of the observation wrappers, and
    ``agents.policy.TrainedPolicy`` keeps the same state per batch row, set on
    ``episode_start``."""

    def __init__(self, env: gym.Env) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        space = env.observation_space
        assert isinstance(space, spaces.Box)
        self.observation_space = _appended_space(space, -np.ones(3), np.ones(3))
        self._direction = np.zeros(3, dtype=np.float32)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._direction = travel_direction(obs)
        return _append(obs, self._direction), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return _append(obs, self._direction), reward, terminated, truncated, info


class VecTravelDirection(VecEnvWrapper):
    """:class:`TravelDirection` for a ``VecEnv``: each sub-env's direction is set from its
    first observation after every (auto-)reset; a terminal observation keeps its episode's."""

    def __init__(self, venv: VecEnv) -> None:
        space = venv.observation_space
        assert isinstance(space, spaces.Box)
        super().__init__(venv, observation_space=_appended_space(space, -np.ones(3), np.ones(3)))
        self._direction = np.zeros((venv.num_envs, 3), dtype=np.float32)

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._direction = travel_direction(obs)
        return _append(obs, self._direction)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            if dones[i]:
                if "terminal_observation" in info:
                    info["terminal_observation"] = _append(
                        info["terminal_observation"], self._direction[i]
                    )
                self._direction[i] = travel_direction(obs[i])
        return _append(obs, self._direction), rewards, dones, infos


#: I_C3 [kg·m²] that :func:`with_i_c3` maps to 1: the top of the RandomIC3 range.
I_C3_SCALE = 0.15


def with_i_c3(obs: NDArray[np.floating], i_c3: Any) -> NDArray[np.float32]:
    """``obs`` (..., k) followed by the episode's slider inertia ``I_C3 / I_C3_SCALE`` (..., 1):
    ``i_c3`` is one number or one per batch row."""
    o = np.asarray(obs, dtype=np.float32)
    v = np.asarray(i_c3, dtype=np.float64) / I_C3_SCALE
    col = np.broadcast_to(v.astype(np.float32)[..., None], o.shape[:-1] + (1,))
    return np.concatenate([o, col], axis=-1)


def _i_c3_space(space: spaces.Box) -> spaces.Box:
    return _appended_space(space, [0.0], [np.inf])


class ObserveIC3(gym.Wrapper):  # type: ignore[type-arg]
    """Appends the episode's slider inertia (:func:`with_i_c3`: ``I_C3 / 0.15 kg·m²``, from the
    reset's ``info["I_C3"]``, constant over the episode) to the observation.

    I_C3 is a known parameter of the arm (the four evaluation ids fix it; RandomIC3 draws it at
    every reset), which the env's observation does not show; it sets the inertia of link 2 and
    the slider about the q2 axis (11x over the RandomIC3 range) and so how hard the policy may
    brake. The wrapper has state (the episode's I_C3): it must be the last of the observation
    wrappers. At evaluation ``agents.policy.TrainedPolicy`` keeps the same state per batch row,
    from the reset info that ``prismatic_arm.protocol`` and ``prismatic_arm.evaluation`` hand to
    a policy's ``observe_reset``."""

    def __init__(self, env: gym.Env) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        assert isinstance(env.observation_space, spaces.Box)
        self.observation_space = _i_c3_space(env.observation_space)
        self._i_c3 = 0.0

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._i_c3 = float(info["I_C3"])
        return with_i_c3(obs, self._i_c3), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return with_i_c3(obs, self._i_c3), reward, terminated, truncated, info


class VecObserveIC3(VecEnvWrapper):
    """:class:`ObserveIC3` for a ``VecEnv`` whose innermost env is
    ``prismatic_arm.sb3.NativeVecEnv``: each sub-env's I_C3 is read from its ``reset_infos``
    after every (auto-)reset; a terminal observation keeps its episode's."""

    def __init__(self, venv: VecEnv) -> None:
        assert isinstance(venv.observation_space, spaces.Box)
        super().__init__(venv, observation_space=_i_c3_space(venv.observation_space))
        inner: Any = venv
        while isinstance(inner, VecEnvWrapper):
            inner = inner.venv
        if not hasattr(inner, "info_keys"):  # prismatic_arm.sb3.NativeVecEnv's
            raise TypeError(f"VecObserveIC3 needs the native vector env inside, got {inner!r}")
        self._native = inner
        self._i_c3 = np.zeros(venv.num_envs, dtype=np.float64)

    def _read(self, rows: Any) -> None:
        for i in rows:
            self._i_c3[i] = float(self._native.reset_infos[i]["I_C3"])

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._read(range(self.num_envs))
        return with_i_c3(obs, self._i_c3)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            if dones[i]:
                if "terminal_observation" in info:
                    info["terminal_observation"] = with_i_c3(
                        info["terminal_observation"], self._i_c3[i]
                    )
                self._read([i])
        return with_i_c3(obs, self._i_c3), rewards, dones, infos


def _history_space(space: spaces.Box) -> spaces.Box:
    # Speed changes over one step lie within twice the speed bounds; the residual in [-1, 1].
    reach = 2.0 * np.asarray(space.high, dtype=np.float32)[SPEED]
    one = np.ones(3, dtype=np.float32)
    return _appended_space(space, np.concatenate([-reach, -one]), np.concatenate([reach, one]))


def motion_history(
    obs: NDArray[np.floating], last_speeds: NDArray[np.floating], last_residual: NDArray[Any]
) -> NDArray[np.float32]:
    """``obs`` followed by the change of the speeds over the last step (``dq(t) - dq(t - dt)``,
    3) and the residual action applied on that step (3, in [-1, 1]); zeros on an episode's
    first observation (``last_speeds`` = its speeds, ``last_residual`` = 0)."""
    o = np.asarray(obs, dtype=np.float32)
    dv = o[..., SPEED] - np.asarray(last_speeds, dtype=np.float32)
    return np.concatenate([o, dv, np.asarray(last_residual, dtype=np.float32)], axis=-1)


class MotionHistory(gym.Wrapper):  # type: ignore[type-arg]
    """Appends :func:`motion_history` (6 values) to the observation: how the speeds answered
    the last residual action. The inertia of link 2 and the slider ranges over 11x across the
    RandomIC3 draws of I_C3 (0.0145 to 0.1645 kg·m²), which the observation does not show and
    which sets how far the arm runs on before it can stop; a speed change for a known effort
    shows it. The network's action is the gains of :class:`GainActions` (which must be the
    innermost wrapper): the residual is recomputed from them and the previous observation, as
    ``GainActions`` does. The wrapper has state: it must be the last of the observation
    wrappers; ``agents.policy.TrainedPolicy`` keeps the same state per batch row."""

    def __init__(self, env: gym.Env) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        assert isinstance(env.observation_space, spaces.Box)
        self.observation_space = _history_space(env.observation_space)
        self._scale = effort_scale(env.unwrapped)
        inner: Any = env
        while not isinstance(inner, GainActions):
            inner = inner.env  # AttributeError: no GainActions inside
        if is_scheduled(inner.i_c3_schedule, inner.i_c3_lighter):
            raise NotImplementedError("MotionHistory with GainActions' I_C3 schedule")
        self._offset = inner.offset
        self._obs = np.zeros(env.observation_space.shape, dtype=np.float32)
        self._residual = np.zeros(3, dtype=np.float32)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._obs = np.asarray(obs, dtype=np.float32)
        self._residual = np.zeros(3, dtype=np.float32)
        return motion_history(obs, self._obs[SPEED], self._residual), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        residual = gain_residual(self._obs[:11], np.asarray(action), self._scale, self._offset)
        obs, reward, terminated, truncated, info = self.env.step(action)
        out = motion_history(obs, self._obs[SPEED], residual)
        self._obs = np.asarray(obs, dtype=np.float32)
        return out, reward, terminated, truncated, info


class VecMotionHistory(VecEnvWrapper):
    """:class:`MotionHistory` for a ``VecEnv`` whose innermost env is the native vector env
    (its settings give the effort scale); reset per sub-env at every (auto-)reset."""

    def __init__(self, venv: VecEnv) -> None:
        assert isinstance(venv.observation_space, spaces.Box)
        super().__init__(venv, observation_space=_history_space(venv.observation_space))
        inner: Any = venv
        offset: Any = None
        while not hasattr(inner, "settings"):
            if offset is None and hasattr(inner, "offset"):
                offset = inner.offset  # agents.vec.VecGainActions
                if is_scheduled(inner.i_c3_schedule, inner.i_c3_lighter):
                    raise NotImplementedError("VecMotionHistory with an I_C3 schedule")
            inner = inner.venv
        self._scale = effort_scale(inner.settings)
        self._offset = np.zeros(6) if offset is None else offset
        n = venv.num_envs
        self._obs = np.zeros((n, *venv.observation_space.shape), dtype=np.float32)
        self._residual = np.zeros((n, 3), dtype=np.float32)
        self._actions = np.zeros((n, GainActions.ACTION_DIM), dtype=np.float32)

    def reset(self) -> NDArray[np.float32]:
        obs = np.asarray(self.venv.reset(), dtype=np.float32)
        self._obs = obs.copy()
        self._residual = np.zeros_like(self._residual)
        return motion_history(obs, obs[:, SPEED], self._residual)

    def step_async(self, actions: NDArray[Any]) -> None:
        self._actions = np.asarray(actions, dtype=np.float32)
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        obs = np.asarray(obs, dtype=np.float32)
        prev = self._obs
        residual = gain_residual(prev[:, :11], self._actions, self._scale, self._offset)
        out = motion_history(obs, prev[:, SPEED], residual)
        for i, info in enumerate(infos):
            if dones[i]:
                if "terminal_observation" in info:
                    info["terminal_observation"] = motion_history(
                        info["terminal_observation"], prev[i, SPEED], residual[i]
                    )
                out[i, -6:] = 0.0  # the next episode's first observation
        self._obs = obs.copy()
        return out, rewards, dones, infos


def integrate_errors(z: Any, obs: Any, tau: float, window: float) -> NDArray[np.float32]:
    """One control period of :class:`ErrorIntegral`'s state ``z`` (..., 3) after the
    observation ``obs`` (..., >= 11):

        z_i <- clip(z_i + (dt / tau) s_i, -1, 1),   s_i = e_i / (window b_i) if |e_i| <= window b_i,
                                                    else 0,

    with the errors ``e_i`` of the observation, the settling band ``b_i`` and the control
    period ``dt``: an integral of the error over the last ``tau`` seconds or so, in units of
    ``window`` bands, that integrates only near the target (conditional integration, so that the
    transient's large errors do not wind it up) and saturates at +-1."""
    e = np.asarray(obs, dtype=np.float32)[..., ERR].astype(np.float64)
    s = e / (window * _BAND)
    s = np.where(np.abs(s) <= 1.0, s, 0.0)
    out = np.clip(np.asarray(z, dtype=np.float64) + (DT / tau) * s, -1.0, 1.0)
    return out.astype(np.float32)


#: :class:`ErrorIntegral`'s default time scale (s) and window (bands).
INTEGRAL_TAU = 0.5
INTEGRAL_WINDOW = 20.0


def integral_settings(
    tau: float = INTEGRAL_TAU, window: float = INTEGRAL_WINDOW
) -> tuple[float, float]:
    """``(tau, window)`` of :class:`ErrorIntegral`, validated (both > 0), from its kwargs."""
    if not (tau > 0.0 and window > 0.0):
        raise ValueError(f"tau and window must be > 0, got {tau!r}, {window!r}")
    return float(tau), float(window)


class ErrorIntegral(gym.Wrapper):  # type: ignore[type-arg]
    """Appends :func:`integrate_errors`' state (3 values in [-1, 1], 0 on an episode's first
    observation) to the observation: what a memoryless policy lacks to cancel its own bias.

    In effort mode (no law in the loop) the network must output the gravity efforts at the
    target exactly; any error in them holds the arm off the target by that error over the
    stiffness the sampled loop allows (about ``KP_REF``: 10 N·m/rad on q1, so 0.01 N·m, 0.25 %
    of the range, is a band). A policy that adds ``k z`` to its efforts acts as an integral term
    and comes to rest where the error's integral stops changing, on the target. The wrapper has
    state: it must come after the observation wrappers; ``agents.policy.TrainedPolicy`` keeps the
    same state per batch row. ``tau`` in s, ``window`` in bands."""

    def __init__(
        self,
        env: gym.Env,  # type: ignore[type-arg]
        tau: float = INTEGRAL_TAU,
        window: float = INTEGRAL_WINDOW,
    ) -> None:
        super().__init__(env)
        assert isinstance(env.observation_space, spaces.Box)
        self.tau, self.window = integral_settings(tau, window)
        self.observation_space = _appended_space(env.observation_space, -np.ones(3), np.ones(3))
        self._z = np.zeros(3, dtype=np.float32)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._z = np.zeros(3, dtype=np.float32)
        return _append(obs, self._z), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._z = integrate_errors(self._z, obs, self.tau, self.window)
        return _append(obs, self._z), reward, terminated, truncated, info


class VecErrorIntegral(VecEnvWrapper):
    """:class:`ErrorIntegral` for a ``VecEnv``: each sub-env's state starts over at every
    (auto-)reset; a terminal observation carries its episode's last state."""

    def __init__(
        self, venv: VecEnv, tau: float = INTEGRAL_TAU, window: float = INTEGRAL_WINDOW
    ) -> None:
        assert isinstance(venv.observation_space, spaces.Box)
        self.tau, self.window = integral_settings(tau, window)
        space = _appended_space(venv.observation_space, -np.ones(3), np.ones(3))
        super().__init__(venv, observation_space=space)
        self._z = np.zeros((venv.num_envs, 3), dtype=np.float32)

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._z = np.zeros((self.num_envs, 3), dtype=np.float32)
        return _append(obs, self._z)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            if dones[i] and "terminal_observation" in info:
                last = info["terminal_observation"]
                z = integrate_errors(self._z[i], last, self.tau, self.window)
                info["terminal_observation"] = _append(last, z)
        self._z = integrate_errors(self._z, obs, self.tau, self.window)
        self._z[np.asarray(dones, dtype=np.bool_)] = 0.0
        return _append(obs, self._z), rewards, dones, infos


class LastAction(gym.Wrapper):  # type: ignore[type-arg]
    """Appends the action of the last step, clipped to [-1, 1] (the env's action size; zeros
    on an episode's first observation), to the observation: with a reward that charges the
    change of the action (:class:`EffortRatePenalty`) the reward is then a function of what the
    policy sees. The wrapper has state: it must come after the observation wrappers;
    ``agents.policy.TrainedPolicy`` keeps the same state per batch row."""

    def __init__(self, env: gym.Env) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        assert isinstance(env.observation_space, spaces.Box)
        assert isinstance(env.action_space, spaces.Box)
        n = int(np.prod(env.action_space.shape))
        self.observation_space = _appended_space(env.observation_space, -np.ones(n), np.ones(n))
        self._last = np.zeros(n, dtype=np.float32)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._last = np.zeros_like(self._last)
        return _append(obs, self._last), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float32).reshape(self._last.shape), -1.0, 1.0)
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._last = a
        return _append(obs, self._last), reward, terminated, truncated, info


class VecLastAction(VecEnvWrapper):
    """:class:`LastAction` for a ``VecEnv``: zeros after every (auto-)reset; a terminal
    observation carries its episode's last action."""

    def __init__(self, venv: VecEnv) -> None:
        assert isinstance(venv.observation_space, spaces.Box)
        assert isinstance(venv.action_space, spaces.Box)
        n = int(np.prod(venv.action_space.shape))
        space = _appended_space(venv.observation_space, -np.ones(n), np.ones(n))
        super().__init__(venv, observation_space=space)
        self._last = np.zeros((venv.num_envs, n), dtype=np.float32)

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._last = np.zeros_like(self._last)
        return _append(obs, self._last)

    def step_async(self, actions: NDArray[Any]) -> None:
        a = np.asarray(actions, dtype=np.float32).reshape(self._last.shape)
        self._last = np.clip(a, -1.0, 1.0)
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            if dones[i] and "terminal_observation" in info:
                info["terminal_observation"] = _append(info["terminal_observation"], self._last[i])
        self._last[np.asarray(dones, dtype=np.bool_)] = 0.0
        return _append(obs, self._last), rewards, dones, infos


class OvershootPenalty(gym.Wrapper):  # type: ignore[type-arg]
    """Training-time shaping against overshoot: ``reward - sum_i p_i`` with, per coordinate,

        p_i = w_i * (1 + min(o_i / b_i, cap))   if o_i > 0,   else 0,
        o_i = max(0, d_i (e_i + horizon * de_i/dt) + (margin_i - allowance_i) b_i),
        d_i = -sign(e_i(0))

    ``d_i`` is the direction of travel and ``o_i`` the excursion past the point ``margin_i b_i``
    short of the target of the error extrapolated ``horizon`` seconds ahead at the current speed;
    with ``horizon = 0`` and ``margin = 0`` it is the excursion whose episode maximum
    ``prismatic_arm.metrics`` reports as overshoot. A coordinate
    that starts on its target (``e_i(0) = 0``) is not penalized. Keeping ``e_i + horizon de_i/dt``
    on the start's side of the target makes the error shrink no faster than ``exp(-t/horizon)``,
    so it never crosses: the penalty asks for that, and pays before the crossing rather than
    after it. The env's reward does not see which side of the target the arm is on, and the
    issue's target asks for no more overshoot than the baseline's, which for q3 is none
    (I_C3 = 0) to 4e-5 m: the constant part makes any crossing cost ``w_i`` per step (more than
    the ~0.02 per step the log error term gains by sitting on the target rather than 0.3 b_i
    short of it), the linear part grades larger ones; the margin (a fraction of the band) keeps
    the arm's resting point that far on the start's side, so that small errors of the policy do
    not put it past the target (where stiction can then hold the slider). ``b_i`` is the
    settling band; ``weight``, ``margin`` and ``allowance`` are one number or one per coordinate
    (q1, q2, q3); ``horizon`` in s. The env's own reward is kept in ``info["env_reward"]``.

    ``allowance`` (in bands, the opposite of the margin) leaves excursions up to ``allowance_i
    b_i`` past the target unpenalized, as the target's criterion does (an overshoot of at most
    half a band, or the baseline's, passes): with ``allowance = 0`` a coordinate that comes to
    rest a hair past its target (0.1 band, inside the quarter band of "on target") pays ``w_i``
    on every remaining step of the episode, and which side is "past" depends on the sign of
    ``e_i(0)``, which the policy does not observe once the arm is at rest, so that constant part
    is noise to the policy; with an allowance it pays for the excursions the criterion counts.
    """

    def __init__(
        self,
        env: gym.Env,  # type: ignore[type-arg]
        weight: float | list[float] = 0.05,
        horizon: float = 0.0,
        margin: float | list[float] = 0.0,
        cap: float = 10.0,
        allowance: float | list[float] = 0.0,
    ) -> None:
        super().__init__(env)
        self.weight, self.horizon, self.margin, self.cap = penalty_settings(
            weight, horizon, margin, cap, allowance
        )
        self._direction = np.zeros(3)

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._direction = -np.sign(np.asarray(info["errors"], dtype=np.float64))
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["env_reward"] = float(reward)
        speeds = np.asarray(obs, dtype=np.float64)[SPEED]
        penalty = self.penalty(info["errors"], speeds)
        return obs, float(reward) - penalty, terminated, truncated, info

    def penalty(self, errors: NDArray[np.float64], speeds: NDArray[np.float64]) -> float:
        """The penalty for errors ``e`` (3,) and speeds ``de/dt`` (3,) after a step."""
        return overshoot_penalty(
            errors, speeds, self._direction, self.weight, self.horizon, self.margin, self.cap
        )


def penalty_settings(
    weight: float | list[float],
    horizon: float,
    margin: float | list[float],
    cap: float,
    allowance: float | list[float] = 0.0,
) -> tuple[NDArray[np.float64], float, NDArray[np.float64], float]:
    """(weight (3,), horizon, offset (3,), cap) of an overshoot penalty, validated (all >= 0):
    the offset is ``margin - allowance`` per coordinate, in bands."""
    w = np.broadcast_to(np.asarray(weight, dtype=np.float64), (3,)).copy()
    m = np.broadcast_to(np.asarray(margin, dtype=np.float64), (3,)).copy()
    a = np.broadcast_to(np.asarray(allowance, dtype=np.float64), (3,)).copy()
    if not (
        np.all(w >= 0.0) and np.all(m >= 0.0) and np.all(a >= 0.0) and cap >= 0.0 and horizon >= 0
    ):
        raise ValueError(
            f"weight, horizon, margin, cap and allowance must be >= 0, got {weight!r}, "
            f"{horizon!r}, {margin!r}, {cap!r}, {allowance!r}"
        )
    return w, float(horizon), m - a, float(cap)


def overshoot_penalty(
    errors: NDArray[np.float64],
    speeds: NDArray[np.float64],
    direction: NDArray[np.float64],
    weight: NDArray[np.float64],
    horizon: float,
    margin: NDArray[np.float64],
    cap: float,
) -> float:
    """``sum_i p_i`` of :class:`OvershootPenalty` for errors, speeds and directions of travel
    (3,) each; ``weight``, ``margin`` (3,: the margin less the allowance, in bands, as
    :func:`penalty_settings` returns it), ``horizon`` in s, ``cap``."""
    ahead = np.asarray(errors, dtype=np.float64) + horizon * np.asarray(speeds, dtype=np.float64)
    past = direction * ahead + np.where(direction != 0.0, margin * _BAND, 0.0)
    graded = 1.0 + np.minimum(past / _BAND, cap)
    return float(np.sum(np.where(past > 0.0, weight * graded, 0.0)))


class PrecisionBonus(gym.Wrapper):  # type: ignore[type-arg]
    """Training-time shaping for coming to rest *on* the target, not at the band's edge:
    ``reward + precision_bonus(e)`` with

        precision_bonus(e) = weight * (1/3) sum_i max(0, 1 - |e_i| / b_i),

    linear inside the settling band ``b_i`` and zero outside it. The env's reward changes by
    about 0.004 per step between resting 0.3 b_i short of a target and resting on it (its log
    error term), too little for the policy to learn to cancel its own small bias, which the
    paper's weak PD gains turn into a resting offset (0.1 N·m/rad: 1.6e-4 N·m of residual holds
    q1 a band off); with ``weight = 1`` the same difference is worth 0.1 per step per
    coordinate. The env's own reward is kept in ``info["env_reward"]`` (if not already there).
    """

    def __init__(self, env: gym.Env, weight: float = 1.0) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        if not weight >= 0.0:
            raise ValueError(f"weight must be >= 0, got {weight!r}")
        self.weight = float(weight)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        info.setdefault("env_reward", float(reward))
        bonus = precision_bonus(np.asarray(info["errors"], dtype=np.float64), self.weight)
        return obs, float(reward) + bonus, terminated, truncated, info


def precision_bonus(errors: NDArray[np.float64], weight: float) -> float:
    """:class:`PrecisionBonus`'s term for errors ``e`` (3,) in rad, rad, m."""
    inside = np.maximum(0.0, 1.0 - np.abs(errors) / _BAND)
    return float(weight * inside.mean())


class EffortRatePenalty(gym.Wrapper):  # type: ignore[type-arg]
    """Training-time shaping against effort chatter (effort mode): ``reward - weight * mean_i
    (a_i(t) - a_i(t - dt))^2`` on the clipped action, zero on an episode's first step. The env's
    effort term (``-0.01 mean_i a_i^2``) costs about 0.001 per step for a q1 effort that swings
    between -0.9 and +0.5 of its range on every step (the limit cycle of the SAC policies of
    the effort-mode exploration); with ``weight = 0.1`` that swing costs about 0.07 per step,
    while a smooth manoeuvre (changes of a few hundredths per step) costs almost nothing. The
    env's own reward is kept in ``info["env_reward"]`` (if not already there)."""

    def __init__(self, env: gym.Env, weight: float = 0.1) -> None:  # type: ignore[type-arg]
        super().__init__(env)
        if not weight >= 0.0:
            raise ValueError(f"weight must be >= 0, got {weight!r}")
        self.weight = float(weight)
        self._last: NDArray[np.float64] | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        self._last = None
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        obs, reward, terminated, truncated, info = self.env.step(action)
        info.setdefault("env_reward", float(reward))
        penalty = effort_rate_penalty(a, self._last, self.weight)
        self._last = a
        return obs, float(reward) - penalty, terminated, truncated, info


def effort_rate_penalty(
    action: NDArray[np.float64], last: NDArray[np.float64] | None, weight: float
) -> Any:
    """:class:`EffortRatePenalty`'s term for the clipped action (..., 3) after ``last`` (the
    same shape; None on an episode's first step): a float for one action, one per row for a
    batch."""
    if last is None:
        return 0.0
    return weight * np.mean((np.asarray(action) - np.asarray(last)) ** 2, axis=-1)


#: Reference gains of :func:`gain_residual` (``KP_REF``: N·m/rad, N·m/rad, N/m; ``KD_REF``:
#: N·m·s/rad, N·m·s/rad, N·s/m): ``J ω²`` and ``2 J ω`` at ω = 20 rad/s (0.2 rad per control
#: period of 0.01 s, well inside the stable range of a sampled PD) for the inertias J = 0.0245
#: kg·m² (q1), 0.05 kg·m² (q2; 0.0145 to 0.1645 over the registered I_C3) and 0.2 kg (q3).
KP_REF = np.array([10.0, 20.0, 80.0])
KD_REF = np.array([1.0, 2.0, 8.0])
#: The network's action u in [-1, 1] scales each gain by 10^(GAIN_DECADES u).
GAIN_DECADES = 1.5


def gain_residual(
    obs: NDArray[np.floating],
    u: NDArray[np.floating],
    effort_scale: NDArray[np.float64],
    offset: Any = 0.0,
) -> NDArray[np.float32]:
    """The env's residual action for the network's gains ``u`` (..., 6) at observation ``obs``
    (..., 11): efforts ``-kp e - kd de/dt`` per actuator and coordinate (M_c01 with q1, M_c12
    with q2, F_c23 with q3, as the paper's eq. 19 pairs them), with ``kp = KP_REF 10^(1.5 u[:3])``
    and ``kd = KD_REF 10^(1.5 u[3:])``, divided by ``effort_scale`` (the efforts at action ±1:
    N·m, N·m, N) and clipped to [-1, 1].

    The residual is state feedback with learned, state-dependent gains: it vanishes exactly at
    the target at rest, so the policy cannot hold the arm off its target with a bias (the PD law
    with exact gravity compensation has no steady-state error; an additive residual with a bias
    of 1e-4 of its range holds q1 0.16 band off it under the paper's gains).

    ``offset`` (6, or one number; default 0) is added to the clipped ``u``: the gains at the
    network's zero output, in the same units (``GainActions(offset=...)``).
    """
    o = np.asarray(obs, dtype=np.float64)
    w = np.clip(np.asarray(u, dtype=np.float64), -1.0, 1.0) + np.asarray(offset, dtype=np.float64)
    kp = KP_REF * 10.0 ** (GAIN_DECADES * w[..., :3])
    kd = KD_REF * 10.0 ** (GAIN_DECADES * w[..., 3:6])
    effort = -kp * o[..., ERR] - kd * o[..., SPEED]
    return np.clip(effort / effort_scale, -1.0, 1.0).astype(np.float32)


#: The q2 inertia the reference gains are for (``KP_REF[1] / 20²``), kg·m².
Q2_INERTIA_REF = 0.05


def q2_inertia(i_c3: Any, params: ArmParams | None = None) -> NDArray[np.float64]:
    """The inertia about joint 2 that does not move with the slider, ``m2 L2²/4 + I_C2 + I_C3``
    (``dynamics``' ``M22`` without its ``m3 q3²``), kg·m², for I_C3 (one or an array) and the
    arm's other parameters (default: the paper's arm)."""
    p = ArmParams() if params is None else params
    return 0.25 * p.m2 * p.L2 * p.L2 + p.I_C2 + np.asarray(i_c3, dtype=np.float64)


def is_scheduled(schedule: Any, lighter: Any = 0.0) -> bool:
    """Whether :func:`scheduled_offset` with these exponents depends on I_C3 at all."""
    return bool(np.any(np.asarray(schedule) != 0.0) or np.any(np.asarray(lighter) != 0.0))


def scheduled_offset(
    offset: Any, schedule: Any, i_c3: Any, lighter: Any = 0.0
) -> NDArray[np.float64]:
    """The gain offsets (..., 6) of :func:`gain_residual` for the episode's I_C3 (one, or one per
    batch row): ``offset + schedule d + lighter min(d, 0)`` with ``d = log10(J2 /
    Q2_INERTIA_REF) / GAIN_DECADES`` and ``J2 =`` :func:`q2_inertia`, i.e. each gain times
    ``(J2 / Q2_INERTIA_REF) ** schedule_k``, and times ``(J2 / Q2_INERTIA_REF) ** lighter_k``
    more where link 2 is lighter than the reference. With ``schedule`` 1 on kp2 and kd2 those two
    follow the link's inertia, so that q2's closed loop keeps the speed and damping of the
    reference for every slider."""
    d = np.asarray(np.log10(q2_inertia(i_c3) / Q2_INERTIA_REF) / GAIN_DECADES, dtype=np.float64)
    s, low = gain_offset(schedule), gain_offset(lighter)
    return gain_offset(offset) + s * d[..., None] + low * np.minimum(d, 0.0)[..., None]


def effort_scale(settings: Any) -> NDArray[np.float64]:
    """Efforts at residual action ±1 (N·m, N·m, N) of an env's (or vector env's) settings."""
    if settings.action_mode != "residual":
        raise ValueError("gain actions need action_mode='residual'")
    return np.asarray(settings.effort_limits, dtype=np.float64) * float(settings.residual_scale)


def gain_offset(offset: float | list[float]) -> NDArray[np.float64]:
    """The 6 offsets of :func:`gain_residual` (kp1..kp3, kd1..kd3, in units of the network's
    action: 1.5 decades each) from one number or six."""
    return np.broadcast_to(np.asarray(offset, dtype=np.float64), (6,)).copy()


class GainActions(gym.Wrapper):  # type: ignore[type-arg]
    """The policy's action is 6 gains in [-1, 1] (:func:`gain_residual`), turned into the env's
    residual action from the latest observation; ``offset`` (one number or six) shifts the
    gains the network's zero output means (``offset = 0.2`` on the kd: 2x ``KD_REF``), and
    ``i_c3_schedule`` and ``i_c3_lighter`` (one number or six each, default 0) scale them with
    the episode's I_C3 (read from the reset info; :func:`scheduled_offset`). Part of
    the policy, not of the task: ``agents.policy.TrainedPolicy`` applies the same map at
    evaluation."""

    #: The size of the action the policy sends (``agents.common.preprocess`` sizes noise by it).
    ACTION_DIM = 6

    def __init__(
        self,
        env: gym.Env,  # type: ignore[type-arg]
        offset: float | list[float] = 0.0,
        i_c3_schedule: float | list[float] = 0.0,
        i_c3_lighter: float | list[float] = 0.0,
    ) -> None:
        super().__init__(env)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.ACTION_DIM,), dtype=np.float32)
        self._scale = effort_scale(env.unwrapped)
        self.offset = gain_offset(offset)
        #: Exponents of the gains' I_C3 schedule (:func:`scheduled_offset`), 6 each.
        self.i_c3_schedule = gain_offset(i_c3_schedule)
        self.i_c3_lighter = gain_offset(i_c3_lighter)
        self._episode_offset = self.offset
        self._obs: NDArray[np.float32] | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._obs = np.asarray(obs, dtype=np.float32)
        self._episode_offset = scheduled_offset(
            self.offset, self.i_c3_schedule, info["I_C3"], self.i_c3_lighter
        )
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        a = gain_residual(self._obs, np.asarray(action), self._scale, self._episode_offset)
        obs, reward, terminated, truncated, info = self.env.step(a)
        self._obs = np.asarray(obs, dtype=np.float32)
        return obs, reward, terminated, truncated, info


# ---- A near-time-optimal law: braking curves on each coordinate ----
#
# The gain laws above are linear PD feedback with learned gains: fast from far away means high
# gains, and at the actuators' limits those overshoot, most where the arm is light (I_C3 = 0).
# The braking law is the proximate time-optimal servomechanism of servo control (Workman,
# Franklin and Powell): per coordinate, linear feedback ``kp e + kd de`` near the target and,
# beyond a switching error ``e_l``, the position term replaced by one that grows as sqrt(|e|),
# so that the law brakes on the parabola of constant deceleration ``a`` (the bang-bang
# trajectory) rather than along a straight line; and a static decoupling of q2 from q1
# (absolute angles: M_c12 acts on q1 too, and q1's acceleration drives q2 through M12).

#: The braking law's defaults (rad/s, -, -; per coordinate q1, q2, q3), chosen on the
#: validation split (agents/README.md, "Exploration for law-braking"). ``omega``: natural
#: frequency of the linear region (10 ms control period: omega dt <= 0.45); ``zeta``: its
#: damping ratio; ``fraction``: the deceleration ``a`` the braking curve assumes, as a fraction
#: of the residual's range over the coordinate's largest inertia.
BRAKING_OMEGA = (40.0, 45.0, 30.0)
BRAKING_ZETA = (1.0, 1.0, 1.4)
BRAKING_FRACTION = (0.7, 0.7, 0.7)
#: Decades of omega and zeta per unit of the network's action (``BrakingActions``).
BRAKING_DECADES = 0.5
#: The arm the law's inertias are computed for (the registered ids' arm, at each episode's I_C3).
_BRAKING_ARM = ArmParams()
_INERTIAL_FIELDS = ("L1", "L2", "m1", "m2", "m3", "I_C1", "I_C2", "kinematics", "q3_min", "q3_max")


def check_braking_arm(params: ArmParams) -> None:
    """The braking law's inertias are those of the registered ids' arm (any I_C3 and friction):
    raise ``ValueError`` for an env whose arm differs in any other parameter."""
    differ = [f for f in _INERTIAL_FIELDS if getattr(params, f) != getattr(_BRAKING_ARM, f)]
    if differ:
        raise ValueError(
            f"the braking law is for the registered ids' arm; this env's {differ} differ"
        )


def _configuration(o: NDArray[np.float64]) -> NDArray[np.float64]:
    """(q1, q2, q3) of observations (..., >= 11)."""
    return np.stack(
        [np.arctan2(o[..., 1], o[..., 0]), np.arctan2(o[..., 3], o[..., 2]), o[..., 4]], axis=-1
    )


def braking_inertia(obs: NDArray[np.floating], i_c3: Any) -> NDArray[np.float64]:
    """Each coordinate's largest inertia (M11, M22, M33 of ``prismatic_arm.dynamics``' mass
    matrix; kg·m², kg·m², kg) between the configuration of ``obs`` (..., 11) and its target
    (``q - e``), for the episode's I_C3 (one, or one per row): M11 and M33 are constant, M22
    grows with q3², so its largest value is at the end with the larger |q3|."""
    from prismatic_arm import dynamics  # the compiled kernel: imported where it is used

    o = np.asarray(obs, dtype=np.float64)
    q = _configuration(o)
    q3 = np.maximum(np.abs(q[..., 2]), np.abs(q[..., 2] - o[..., ERR][..., 2]))
    flat_q, flat_q3 = q.reshape(-1, 3), q3.reshape(-1)
    ic3 = np.broadcast_to(np.asarray(i_c3, dtype=np.float64), q3.shape).reshape(-1)
    out = np.empty((flat_q3.size, 3))
    for i in range(flat_q3.size):
        params = ArmParams(I_C3=float(ic3[i]))
        m = dynamics.mass_matrix(params, (flat_q[i, 0], flat_q[i, 1], flat_q3[i]))
        out[i] = np.diag(m)
    return out.reshape(q.shape)


def _coupling(o: NDArray[np.float64]) -> NDArray[np.float64]:
    """M12(q) of the mass matrix at each observation's configuration (kg·m²)."""
    from prismatic_arm import dynamics

    q = _configuration(o).reshape(-1, 3)
    packed = _BRAKING_ARM.packed()  # M12 does not depend on I_C3
    m12 = np.array([dynamics.entry._model(packed, *qi, 0.0, 0.0, 0.0)[1] for qi in q])
    return m12.reshape(o.shape[:-1])


def braking_residual(
    obs: NDArray[np.floating],
    u: NDArray[np.floating],
    effort_scale: NDArray[np.float64],
    inertia: NDArray[np.float64],
    omega: Any = BRAKING_OMEGA,
    zeta: Any = BRAKING_ZETA,
    fraction: Any = BRAKING_FRACTION,
) -> NDArray[np.float32]:
    """The env's residual action of the braking law at observation ``obs`` (..., 11), for the
    network's action ``u`` (..., 6; 0: the law as given) and the episode's ``inertia`` (...,
    3; :func:`braking_inertia`): efforts per coordinate

        e_ff = -kp phi(e) - kd de/dt,   kp = J omega²,  kd = 2 zeta J omega,
        phi(e) = e                              where |e| <= e_l,
                 sign(e) (2 sqrt(e_l |e|) - e_l)   beyond (C¹ at e_l),
        e_l = 2 a zeta² / omega²,  a = fraction * effort_scale / J,

    with ``omega`` and ``zeta`` times ``10^(BRAKING_DECADES u)`` (``u[:3]``, ``u[3:]``, clipped
    to [-1, 1]). Far from the target the effort vanishes on the curve ``de/dt = -sign(e)
    (sqrt(2 a |e|) - omega e_l / (2 zeta))``, the bang-bang braking parabola of deceleration
    ``a`` shifted by a constant: the law accelerates until the arm reaches it and brakes along
    it, and the linear region settles the last ``e_l``. Then q2's effort gets ``M12 u1 / J1``
    (q1's commanded acceleration through the inertial coupling) and q1's gets q2's effort (the
    reaction of M_c12 on link 1), each within the residual's range; all are divided by
    ``effort_scale`` (the efforts at residual action ±1) and clipped to [-1, 1]. It vanishes at
    the target at rest, as :func:`gain_residual` does.
    """
    o = np.asarray(obs, dtype=np.float64)
    w = np.clip(np.asarray(u, dtype=np.float64), -1.0, 1.0)
    scale = np.asarray(effort_scale, dtype=np.float64)
    J = np.asarray(inertia, dtype=np.float64)
    om = np.asarray(omega, dtype=np.float64) * 10.0 ** (BRAKING_DECADES * w[..., :3])
    ze = np.asarray(zeta, dtype=np.float64) * 10.0 ** (BRAKING_DECADES * w[..., 3:6])
    e, de = o[..., ERR], o[..., SPEED]
    a = np.asarray(fraction, dtype=np.float64) * scale / J
    e_l = 2.0 * a * ze * ze / (om * om)
    ae = np.abs(e)
    phi = np.where(ae <= e_l, e, np.sign(e) * (2.0 * np.sqrt(e_l * ae) - e_l))
    effort = -J * om * om * phi - 2.0 * ze * J * om * de
    u1 = np.clip(effort[..., 0], -scale[0], scale[0])
    effort[..., 1] += _coupling(o) * u1 / J[..., 0]
    effort[..., 0] += np.clip(effort[..., 1], -scale[1], scale[1])
    return np.clip(effort / scale, -1.0, 1.0).astype(np.float32)


def braking_settings(
    omega: Any = BRAKING_OMEGA, zeta: Any = BRAKING_ZETA, fraction: Any = BRAKING_FRACTION
) -> dict[str, NDArray[np.float64]]:
    """``BrakingActions``' keyword arguments (one number or three each), validated (all > 0)."""
    out = {
        k: np.broadcast_to(np.asarray(v, dtype=np.float64), (3,)).copy()
        for k, v in (("omega", omega), ("zeta", zeta), ("fraction", fraction))
    }
    if not all(np.all(np.isfinite(v) & (v > 0.0)) for v in out.values()):
        raise ValueError(
            f"omega, zeta and fraction must be > 0, got {omega!r}, {zeta!r}, {fraction!r}"
        )
    return out


class BrakingActions(gym.Wrapper):  # type: ignore[type-arg]
    """The policy's action is 6 numbers in [-1, 1] that scale the braking law's omega and zeta
    (:func:`braking_residual`; 0: the law of ``omega``, ``zeta``, ``fraction``, one number or
    three each), turned into the env's residual action from the latest observation and the
    episode's inertias (:func:`braking_inertia`, from the reset's observation and I_C3). Part of
    the policy, not of the task: ``agents.policy.TrainedPolicy`` applies the same map."""

    #: The size of the action the policy sends.
    ACTION_DIM = 6

    def __init__(
        self,
        env: gym.Env,  # type: ignore[type-arg]
        omega: Any = BRAKING_OMEGA,
        zeta: Any = BRAKING_ZETA,
        fraction: Any = BRAKING_FRACTION,
    ) -> None:
        super().__init__(env)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.ACTION_DIM,), dtype=np.float32)
        self._scale = effort_scale(env.unwrapped)
        self.settings = braking_settings(omega, zeta, fraction)
        self._obs: NDArray[np.float32] | None = None
        self._inertia: NDArray[np.float64] | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        check_braking_arm(self.env.unwrapped.params)
        self._obs = np.asarray(obs, dtype=np.float32)
        self._inertia = braking_inertia(self._obs, info["I_C3"])
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        if self._obs is None or self._inertia is None:
            raise RuntimeError("call reset() before step()")
        a = braking_residual(
            self._obs, np.asarray(action), self._scale, self._inertia, **self.settings
        )
        obs, reward, terminated, truncated, info = self.env.step(a)
        self._obs = np.asarray(obs, dtype=np.float32)
        return obs, reward, terminated, truncated, info
