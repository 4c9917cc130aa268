"""The training wrappers on Stable-Baselines3 ``VecEnv``s, for the native vector env.

``prismatic_arm.sb3.NativeVecEnv`` steps every sub-env in one compiled call, so the per-env
Gymnasium wrappers of a hyperparameter entry's ``env_wrapper`` list cannot wrap it; this module
builds the same pipeline from ``VecEnvWrapper``s: ``VecMonitor`` (the env's own rewards),
:class:`VecOvershootPenalty`, :class:`VecPrecisionBonus`, :class:`VecEffortRatePenalty`,
:class:`agents.wrappers.VecErrorFeatures`,
:class:`agents.wrappers.VecTravelDirection`, :class:`agents.wrappers.VecMotionHistory`,
:class:`agents.wrappers.VecObserveIC3`, :class:`agents.wrappers.VecErrorIntegral`,
:class:`agents.wrappers.VecLastAction`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor

from agents.wrappers import (
    BRAKING_FRACTION,
    BRAKING_OMEGA,
    BRAKING_ZETA,
    ERR,
    SPEED,
    VecErrorFeatures,
    VecErrorIntegral,
    VecLastAction,
    VecMotionHistory,
    VecObserveIC3,
    VecTravelDirection,
    braking_inertia,
    braking_residual,
    braking_settings,
    check_braking_arm,
    effort_rate_penalty,
    effort_scale,
    gain_offset,
    gain_residual,
    is_scheduled,
    overshoot_penalty,
    penalty_settings,
    precision_bonus,
    scheduled_offset,
)


class VecOvershootPenalty(VecEnvWrapper):
    """:class:`agents.wrappers.OvershootPenalty` for every sub-env of a ``VecEnv``.

    The vector env's step infos do not carry the errors, so they are read from the
    observation (float32; the Gymnasium wrapper reads the float64 ``info["errors"]``): the
    errors and speeds after the step (the terminal observation where the episode ended), and the
    direction of travel from each episode's first observation.
    """

    def __init__(
        self,
        venv: VecEnv,
        weight: float | list[float] = 0.05,
        horizon: float = 0.0,
        margin: float | list[float] = 0.0,
        cap: float = 10.0,
        allowance: float | list[float] = 0.0,
    ) -> None:
        super().__init__(venv)
        self.weight, self.horizon, self.margin, self.cap = penalty_settings(
            weight, horizon, margin, cap, allowance
        )
        self._direction = np.zeros((venv.num_envs, 3))

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._direction = -np.sign(np.asarray(obs, dtype=np.float64)[:, ERR])
        return obs

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        rewards = np.asarray(rewards, dtype=np.float64).copy()
        for i in range(self.num_envs):
            last = infos[i]["terminal_observation"] if dones[i] else obs[i]
            x = np.asarray(last, dtype=np.float64)
            rewards[i] -= overshoot_penalty(
                x[ERR],
                x[SPEED],
                self._direction[i],
                self.weight,
                self.horizon,
                self.margin,
                self.cap,
            )
            if dones[i]:
                self._direction[i] = -np.sign(np.asarray(obs[i], dtype=np.float64)[ERR])
        return obs, rewards.astype(np.float32), dones, infos


class VecPrecisionBonus(VecEnvWrapper):
    """:class:`agents.wrappers.PrecisionBonus` for every sub-env of a ``VecEnv`` (errors read
    from the observation after the step, the terminal one where the episode ended)."""

    def __init__(self, venv: VecEnv, weight: float = 1.0) -> None:
        super().__init__(venv)
        if not weight >= 0.0:
            raise ValueError(f"weight must be >= 0, got {weight!r}")
        self.weight = float(weight)

    def reset(self) -> NDArray[np.float32]:
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        rewards = np.asarray(rewards, dtype=np.float64).copy()
        for i in range(self.num_envs):
            last = infos[i]["terminal_observation"] if dones[i] else obs[i]
            rewards[i] += precision_bonus(np.asarray(last, dtype=np.float64)[ERR], self.weight)
        return obs, rewards.astype(np.float32), dones, infos


class VecEffortRatePenalty(VecEnvWrapper):
    """:class:`agents.wrappers.EffortRatePenalty` for every sub-env of a ``VecEnv``: the change
    of each sub-env's clipped action since its last step, zero on an episode's first step."""

    def __init__(self, venv: VecEnv, weight: float = 0.1) -> None:
        super().__init__(venv)
        if not weight >= 0.0:
            raise ValueError(f"weight must be >= 0, got {weight!r}")
        self.weight = float(weight)
        assert isinstance(venv.action_space, spaces.Box)
        n = int(np.prod(venv.action_space.shape))
        self._last = np.zeros((venv.num_envs, n))
        self._now = np.zeros((venv.num_envs, n))
        self._first = np.ones(venv.num_envs, dtype=np.bool_)

    def reset(self) -> NDArray[np.float32]:
        self._first[:] = True
        return self.venv.reset()

    def step_async(self, actions: NDArray[Any]) -> None:
        self._now = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0).reshape(
            self._last.shape
        )
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        penalty = np.where(
            self._first, 0.0, effort_rate_penalty(self._now, self._last, self.weight)
        )
        rewards = np.asarray(rewards, dtype=np.float64) - penalty
        self._last = self._now.copy()
        self._first = np.asarray(dones, dtype=np.bool_).copy()
        return obs, rewards.astype(np.float32), dones, infos


def _settings_and_native(venv: VecEnv) -> tuple[Any, Any]:
    """The env settings of the innermost VecEnv that has them (the SB3 adapter of the native
    vector env) and the innermost VecEnv itself (whose ``reset_infos`` carry each sub-env's
    I_C3)."""
    inner: Any = venv
    while not hasattr(inner, "settings"):
        inner = inner.venv
    native: Any = venv
    while isinstance(native, VecEnvWrapper):
        native = native.venv
    return inner.settings, native


class VecGainActions(VecEnvWrapper):
    """:class:`agents.wrappers.GainActions` for every sub-env of a ``VecEnv`` whose innermost
    env is the native vector env (its settings give the effort scale, its ``reset_infos`` each
    sub-env's I_C3 for ``i_c3_schedule``)."""

    def __init__(
        self,
        venv: VecEnv,
        offset: float | list[float] = 0.0,
        i_c3_schedule: float | list[float] = 0.0,
        i_c3_lighter: float | list[float] = 0.0,
    ) -> None:
        super().__init__(venv, action_space=spaces.Box(-1.0, 1.0, shape=(6,), dtype=np.float32))
        self.offset = gain_offset(offset)
        self.i_c3_schedule = gain_offset(i_c3_schedule)
        self.i_c3_lighter = gain_offset(i_c3_lighter)
        settings, self._native = _settings_and_native(venv)
        self._scale = effort_scale(settings)
        self._offsets = np.broadcast_to(self.offset, (venv.num_envs, 6)).copy()
        self._obs: NDArray[np.float32] | None = None

    def _schedule(self, rows: Any) -> None:
        if is_scheduled(self.i_c3_schedule, self.i_c3_lighter):
            for i in rows:
                i_c3 = self._native.reset_infos[i]["I_C3"]
                self._offsets[i] = scheduled_offset(
                    self.offset, self.i_c3_schedule, i_c3, self.i_c3_lighter
                )

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._obs = np.asarray(obs, dtype=np.float32)
        self._schedule(range(self.num_envs))
        return obs

    def step_async(self, actions: NDArray[Any]) -> None:
        assert self._obs is not None, "call reset() before step()"
        self.venv.step_async(gain_residual(self._obs, actions, self._scale, self._offsets))

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._obs = np.asarray(obs, dtype=np.float32)
        self._schedule(np.flatnonzero(dones))
        return obs, rewards, dones, infos


class VecBrakingActions(VecEnvWrapper):
    """:class:`agents.wrappers.BrakingActions` for every sub-env of a ``VecEnv`` whose innermost
    env is the native vector env (its settings give the effort scale, its ``reset_infos`` each
    sub-env's I_C3; each row's inertias are taken where its episode starts)."""

    def __init__(
        self,
        venv: VecEnv,
        omega: Any = BRAKING_OMEGA,
        zeta: Any = BRAKING_ZETA,
        fraction: Any = BRAKING_FRACTION,
    ) -> None:
        super().__init__(venv, action_space=spaces.Box(-1.0, 1.0, shape=(6,), dtype=np.float32))
        self.settings = braking_settings(omega, zeta, fraction)
        settings, self._native = _settings_and_native(venv)
        self._scale = effort_scale(settings)
        check_braking_arm(settings.params)
        self._inertia = np.ones((venv.num_envs, 3))
        self._obs: NDArray[np.float32] | None = None

    def _episode_inertia(self, rows: NDArray[np.int64]) -> None:
        if rows.size:
            assert self._obs is not None
            i_c3 = np.array([self._native.reset_infos[i]["I_C3"] for i in rows], dtype=np.float64)
            self._inertia[rows] = braking_inertia(self._obs[rows], i_c3)

    def reset(self) -> NDArray[np.float32]:
        obs = self.venv.reset()
        self._obs = np.asarray(obs, dtype=np.float32)
        self._episode_inertia(np.arange(self.num_envs))
        return obs

    def step_async(self, actions: NDArray[Any]) -> None:
        assert self._obs is not None, "call reset() before step()"
        residual = braking_residual(self._obs, actions, self._scale, self._inertia, **self.settings)
        self.venv.step_async(residual)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._obs = np.asarray(obs, dtype=np.float32)
        self._episode_inertia(np.flatnonzero(dones))
        return obs, rewards, dones, infos


VEC_WRAPPERS = {
    "agents.wrappers.GainActions": VecGainActions,
    "agents.wrappers.BrakingActions": VecBrakingActions,
    "agents.wrappers.OvershootPenalty": VecOvershootPenalty,
    "agents.wrappers.PrecisionBonus": VecPrecisionBonus,
    "agents.wrappers.EffortRatePenalty": VecEffortRatePenalty,
    "agents.wrappers.ErrorFeatures": VecErrorFeatures,
    "agents.wrappers.TravelDirection": VecTravelDirection,
    "agents.wrappers.MotionHistory": VecMotionHistory,
    "agents.wrappers.ObserveIC3": VecObserveIC3,
    "agents.wrappers.ErrorIntegral": VecErrorIntegral,
    "agents.wrappers.LastAction": VecLastAction,
}


def make_native_env(
    env_id: str,
    n_envs: int,
    seed: int,
    env_kwargs: dict[str, Any],
    wrappers: list[tuple[str, dict[str, Any]]],
    monitor_dir: Path,
) -> VecEnv | None:
    """The native vector env with the entry's wrappers as ``VecEnvWrapper``s, or None where
    ``prismatic_arm.sb3`` is not available."""
    try:
        from prismatic_arm.sb3 import NativeVecEnv
    except ImportError:
        return None
    venv: VecEnv = NativeVecEnv(env_id, num_envs=n_envs, seed=seed, **env_kwargs)
    venv = VecMonitor(venv, str(Path(monitor_dir) / "native"))
    for name, kwargs in wrappers:
        if name not in VEC_WRAPPERS:
            raise ValueError(f"no VecEnv version of the wrapper {name!r}")
        venv = VEC_WRAPPERS[name](venv, **kwargs)
    return venv
