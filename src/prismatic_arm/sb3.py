"""``NativeVecEnv``: a Gymnasium vector env as a Stable-Baselines3 ``VecEnv``.

Stable-Baselines3 trains on its own ``VecEnv`` API (auto-reset in the step that ends an episode,
``dones = terminated | truncated``, one info dict per sub-env with ``"terminal_observation"`` and
``"TimeLimit.truncated"``), not on Gymnasium's ``VectorEnv``. This adapter runs a Gymnasium vector
env in same-step autoreset mode, which already resets in the ending step and returns the final
observations in ``infos["final_obs"]``, and translates its outputs; nothing is stepped one sub-env
at a time. It works under ``VecNormalize``, ``VecMonitor`` and SB3's algorithms.

Needs the ``sb3`` extra (``pip install prismatic-arm[sb3]``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from prismatic_arm.env import INFO_KEYS
from prismatic_arm.vector import make_vec

#: Reset infos of the vector env kept in ``reset_infos`` for the sub-envs reset in a step.
RESET_KEYS: tuple[str, ...] = INFO_KEYS


class NativeVecEnv(VecEnv):
    """Stable-Baselines3 ``VecEnv`` over a Gymnasium vector env with same-step autoreset.

    * ``env_id_or_vector_env``: a registered id (``"PrismaticArm-v0"``, or with a ``"module:"``
      prefix), built by :func:`prismatic_arm.vector.make_vec` with ``num_envs`` and ``kwargs``
      (env kwargs, ``max_episode_steps``, ``num_threads``) in same-step mode; or a Gymnasium
      ``VectorEnv`` whose ``metadata["autoreset_mode"]`` is ``AutoresetMode.SAME_STEP`` (then
      ``num_envs`` and ``kwargs`` must not be given).
    * ``seed``: seeds sub-env ``i`` with ``seed + i`` at the first ``reset()`` (SB3's
      ``VecEnv.seed``); None leaves the seeding to the vector env.

    ``step_wait`` returns observations (N, 11) float32, rewards (N,) float32, ``dones`` =
    terminated | truncated and a list of N info dicts. A sub-env that ended in the step has in
    its dict ``"terminal_observation"`` (its last observation; the returned one is already the
    reset one), ``"TimeLimit.truncated"`` (truncated and not terminated, as SB3 defines it) and
    the keys of ``infos["final_info"]`` given by ``info_keys`` for that sub-env; the others have
    empty dicts (``reset_infos`` holds the reset infos of the sub-envs reset in the step).
    ``info_keys`` (default ``("episode_metrics",)``) are the vector env's final-info keys copied
    for ended sub-envs (nested dicts become per-sub-env dicts).

    Attributes (``get_attr``) and methods (``env_method``) are those of the vector env, shared by
    every sub-env; ``set_attr`` sets them on it for all sub-envs at once.
    """

    def __init__(
        self,
        env_id_or_vector_env: str | VectorEnv,
        num_envs: int | None = None,
        seed: int | None = None,
        info_keys: Sequence[str] = ("episode_metrics",),
        **kwargs: Any,
    ) -> None:
        if isinstance(env_id_or_vector_env, str):
            venv: VectorEnv = make_vec(
                env_id_or_vector_env,
                1 if num_envs is None else num_envs,
                autoreset_mode="same_step",
                **kwargs,
            )
        elif isinstance(env_id_or_vector_env, VectorEnv):
            if num_envs is not None or kwargs:
                raise ValueError("pass num_envs and kwargs only with an env id, not a VectorEnv")
            venv = env_id_or_vector_env
            if venv.metadata.get("autoreset_mode") != AutoresetMode.SAME_STEP:
                raise ValueError(
                    "the vector env must autoreset in the same step "
                    f"(metadata['autoreset_mode'] is {venv.metadata.get('autoreset_mode')!r}); "
                    "make it with autoreset_mode='same_step'"
                )
        else:
            raise TypeError(
                f"expected an env id or a gymnasium VectorEnv, got {type(env_id_or_vector_env)}"
            )
        self.venv = venv
        self.info_keys = tuple(info_keys)
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions: NDArray[Any] | None = None
        if seed is not None:
            self.seed(seed)

    # ---- VecEnv API ----

    def reset(self) -> VecEnvObs:
        seeds: list[int | None] | None = None
        if any(s is not None for s in self._seeds):
            seeds = list(self._seeds)
        options: dict[str, Any] | None = None
        if any(self._options):
            first = self._options[0]
            if any(o.keys() != first.keys() for o in self._options) or any(
                not all(np.array_equal(o[k], first[k]) for k in first) for o in self._options
            ):
                raise ValueError("every sub-env must get the same reset options")
            options = first
        obs, infos = self.venv.reset(seed=seeds, options=options)  # type: ignore[arg-type]
        self.reset_infos = _per_env(infos, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        n = self.num_envs
        out: list[dict[str, Any]] = [{} for _ in range(n)]
        if dones.any():
            ended = np.flatnonzero(dones)
            final_obs = infos["final_obs"][ended]  # a fresh copy: row views of it are safe
            time_limit = (truncated & ~terminated)[ended].tolist()
            final_info = infos.get("final_info", {})
            extra = {k: _rows(final_info[k], ended) for k in self.info_keys if k in final_info}
            resets = {k: _rows(infos[k], ended) for k in RESET_KEYS if k in infos}
            for j, i in enumerate(ended.tolist()):
                d = out[i]
                d["terminal_observation"] = final_obs[j]
                d["TimeLimit.truncated"] = time_limit[j]
                for key, rows in extra.items():
                    d[key] = rows[j]
                self.reset_infos[i] = {key: rows[j] for key, rows in resets.items()}
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        frames = self.venv.render()
        if frames is None:
            return [None] * self.num_envs
        return [np.asarray(f) for f in frames]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if list(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError("the sub-envs share their attributes: set them for all at once")
        setattr(self.venv, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(
        self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


def _rows(value: Any, rows: NDArray[np.intp]) -> list[Any]:
    """The entries of a vector-info value (an array, or a dict of them with "_" masks) for the
    given sub-envs, one Python object (a float, an array or a dict) per row."""
    if isinstance(value, dict):
        cols = {k: _rows(v, rows) for k, v in value.items() if not k.startswith("_")}
        return [{k: c[j] for k, c in cols.items()} for j in range(len(rows))]
    picked = np.asarray(value)[rows]  # a fresh copy
    return list(picked) if picked.ndim > 1 else picked.tolist()


def _per_env(infos: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """Per-sub-env dicts of the masked top-level vector infos."""
    out: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, value in infos.items():
        if key.startswith("_") or key in ("final_obs", "final_info"):
            continue
        mask = infos.get(f"_{key}", np.ones(n, dtype=np.bool_))
        rows = np.flatnonzero(mask)
        for i, entry in zip(rows.tolist(), _rows(value, rows), strict=True):
            out[i][key] = entry
    return out


__all__ = ["NativeVecEnv"]
