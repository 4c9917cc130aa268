"""``PrismaticArmVectorEnv``: N arms stepped by compiled code, on the single env's kernel.

A native Gymnasium :class:`~gymnasium.vector.VectorEnv` over an
:class:`~prismatic_arm.engine.Engine`, which owns the rows' arrays, their pre-drawn randomness,
the compiled step and its threads (one call a step, or with ``num_threads`` > 1 one GIL-free call
per chunk of at least ``engine.MIN_CHUNK_ROWS`` rows), and runs the single env's compiled row
functions: there is no second copy of the physics, the task or the reset draws. This class holds
what Gymnasium asks of a vector env: the spaces, the seeding, the reset options, the autoreset
modes, the infos and the sub-envs' attributes (``call``, ``get_attr``, ``set_attr``).

Seeding: ``reset(seed=s)`` seeds sub-env ``i`` with ``s + i`` (as ``SyncVectorEnv`` does), through
the same ``gymnasium.utils.seeding.np_random`` as the single env. Sub-env ``i`` then draws exactly
what ``PrismaticArmEnv`` reset with seed ``s + i`` draws, in the same order, so the vector env
equals ``SyncVectorEnv`` of the single env (and, for N = 1, the single env) step for step. Draws are
taken from each sub-env's generator in blocks ahead of use (``rng.random``, which is bit for bit
what ``rng.uniform`` maps from), so that resets inside the compiled step need no Python.

Making one: ``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` for
every registered id (the default mode of ``make_vec`` for these ids), ``PrismaticArmVectorEnv(
num_envs, **env_kwargs)``, or :func:`make_vec` (a registered id's kwargs and horizon, updated).
"""

from __future__ import annotations

import copy
import importlib
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from prismatic_arm import task
from prismatic_arm.dynamics import C_Q1F, C_Q3F
from prismatic_arm.engine import DRAW_BLOCK, Engine, output_block
from prismatic_arm.engine import entry as engine_entry
from prismatic_arm.env import (
    INFO_KEYS,
    STATUS_CODES,
    PrismaticArmEnv,
    check_action,
    check_reset_options,
    draw_arm,
)
from prismatic_arm.integrate import O_F23, O_FRICTION, O_M01, O_N, O_N1, O_N2, O_P
from prismatic_arm.params import P_IC3, ArmParams
from prismatic_arm.scenario import DT, MAX_EPISODE_STEPS
from prismatic_arm.settings import (
    SETTING_VIEWS,
    SETTINGS_NAMES,
    EnvSettings,
    check_integer,
    with_settings_signature,
)
from prismatic_arm.variants import ENTRY_POINT

AUTORESET_MODES: dict[str, AutoresetMode] = {
    "next_step": AutoresetMode.NEXT_STEP,
    "same_step": AutoresetMode.SAME_STEP,
    "disabled": AutoresetMode.DISABLED,
}

#: What ``step`` returns: observations, rewards, terminated, truncated, infos.
StepReturn = tuple[
    NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
]

_E = task.Y_ERR
_T = task.Y_R_ERROR


class PrismaticArmVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    r"""N independent copies of :class:`~prismatic_arm.env.PrismaticArmEnv`, stepped together.

    Every sub-env is the single env (same model, task, reward, spaces and kwargs; see its
    docstring), with Gymnasium's ``TimeLimit`` built in and autoreset.

    ## Arguments

    * `num_envs`: number of sub-envs N (>= 1).
    * `autoreset_mode`: `"next_step"` (default; Gymnasium's default: the step after a sub-env
      ends returns its reset observation, reward 0 and both flags false, ignoring its action),
      `"same_step"` (the ending step already returns the reset observation; the final one is in
      `infos["final_obs"]`, the final step's infos in `infos["final_info"]`) or `"disabled"`
      (no autoreset: a sub-env is reset only by `reset(options={"reset_mask": mask})`; stepping
      a sub-env whose episode terminated raises `RuntimeError`, as the single env does, while a
      truncated one may go on, as under Gymnasium's `TimeLimit`). An `AutoresetMode` is
      accepted too; `metadata["autoreset_mode"]` and `autoreset_mode` say which.
    * `max_episode_steps`: horizon (default `MAX_EPISODE_STEPS`, 3000); `truncated` is true on
      the step that reaches
      it (also when that step terminates, as Gymnasium's `TimeLimit` does).
    * `num_threads`: threads that step the rows (default 1; at most `os.cpu_count()`), each a
      contiguous chunk of them, in compiled code that runs without the GIL.
    * every keyword argument of the single env but `render_mode` (the fields of
      `prismatic_arm.settings.EnvSettings`, validated by the same code; `settings` holds them).
      An `I_C3` range is drawn per sub-env at every reset: `get_attr("params")` gives each
      sub-env's arm, with its episode's I_C3.
    * `render_mode`: None or `"rgb_array"` (`render()` returns one frame per sub-env).

    ## Spaces

    `single_action_space` / `single_observation_space` are the single env's;
    `action_space` / `observation_space` are them batched to (N, 3) and (N, 11).

    ## Step

    `step(actions)` takes an (N, 3) array of real numbers (bool, integer or float dtypes; strings,
    complex numbers and objects raise `ValueError`). Every action of a sub-env that steps must
    be finite, else `ValueError` names the sub-env and nothing changes. Returns fresh arrays:
    observations (N, 11) float32, rewards (N,) float64, terminated, truncated (N,) bool, infos.

    ## Infos

    The single env's keys (`prismatic_arm.env.INFO_KEYS`, same dtypes), each an array with one
    row per sub-env and a bool mask `_k` (Gymnasium's vector-info layout, what `SyncVectorEnv`
    of the single env gives): `"N"`, `"p"`, `"friction_force"`, `"N1"`, `"N2"`, `"reward_error"`,
    `"reward_band"`, `"reward_effort"`, `"reward_alive"`, `"I_C3"` (N,) float64,
    `"p_defined"`, `"stuck"` (N,) bool, `"status"` (N,) int8, `"efforts"`, `"errors"`,
    `"target"` (N, 3) float64. After `step` every mask is all true: a sub-env that stepped has
    its step's values, a sub-env reset in this step (autoreset) those of its reset (kernel
    outputs and reward terms 0, status 0). After `reset` the masks are true for the sub-envs
    reset. For the sub-envs whose episode ended in this step, `"episode_metrics"` (a dict of
    `"overshoot"` (N, 3), `"settling_time"` (N, 3) s, `"return"` (N,) float64, `"length"` (N,)
    int64, with their masks) — in next-step and disabled mode in `infos`, in same-step mode in
    `infos["final_info"]` together with the final step's values of every key. Arrays are fresh
    at every step: none is reused by a later step.

    ## Attributes of the sub-envs

    `get_attr(name)`, `call(name, *args, **kwargs)` and `set_attr(name, values)` as Gymnasium's
    vector envs have them, one value per sub-env: `get_attr("state")`, `("target")` and
    `("params")` differ between sub-envs; `call("render")` gives each sub-env's frame (None
    without a render mode), `call("episode_metrics")` each one's metrics so far; the single
    env's settings (`"action_space"`, `"observation_space"`, `"action_mode"`, `"dt"`, ...) are
    shared. `set_attr` sets an attribute of the user's own, one value for every sub-env; the
    env's own attributes, its settings and the arm's parameters (`"I_C3"`, `"friction"`, ...)
    are fixed at construction, as in the single env, and `set_attr` refuses them with
    `AttributeError` (make a new env with the setting; `reset(options={"I_C3": v})` sets the
    next episodes' I_C3).

    ## Seeding

    `reset(seed=s)` seeds sub-env `i` with `s + i` (a list of N seeds or None is accepted too;
    every seed a non-negative int); sub-env `i` then draws exactly what the single env reset
    with seed `s + i` draws (start and target by default; `start="paper", target="paper"` draws
    nothing).

    ## Reset options

    `"state"` ((6,) or (N, 6)), `"target"` ((3,) or (N, 3)), `"I_C3"` (number or (N,)): as for the
    single env, for every sub-env; what an option sets is not drawn. `"reset_mask"` ((N,) bool
    array with at least one true entry, as Gymnasium specifies) resets only those sub-envs; the
    others keep their state and observation (and a given seed seeds only the masked ones). The
    first reset resets every sub-env: a partial mask before it raises `ValueError`, as
    Gymnasium's `SyncVectorEnv` refuses to step a sub-env that was never reset.

    A refused call (a bad seed, option, mask or action) raises before anything changes.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["rgb_array"],
        "render_fps": round(1.0 / DT),
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    @with_settings_signature
    def __init__(
        self,
        num_envs: int,
        *,
        autoreset_mode: str | AutoresetMode = "next_step",
        max_episode_steps: int = MAX_EPISODE_STEPS,
        num_threads: int = 1,
        render_mode: str | None = None,
        **env_kwargs: Any,
    ) -> None:
        n = check_integer("num_envs", num_envs)
        mode = _check_autoreset_mode(autoreset_mode)
        horizon = check_integer("max_episode_steps", max_episode_steps)
        threads = check_integer("num_threads", num_threads, 1, os.cpu_count() or 1)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {tuple(self.metadata['render_modes'])}, "
                f"got {render_mode!r}"
            )
        settings = EnvSettings(**env_kwargs)

        self.num_envs = n
        self._settings = settings
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.max_episode_steps = horizon
        self.num_threads = threads
        self.render_mode = render_mode
        # No `params` of the vector env's own: the sub-envs' I_C3 differ where it is drawn
        # (get_attr("params") gives each one's). What the rows share (the friction model, the
        # travel, the links) is settings.params'.
        self.single_action_space = settings.single_action_space()
        self.single_observation_space = settings.single_observation_space()
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        #: The rows' arrays, draws, compiled step and threads.
        self.engine = Engine(n, settings, horizon, threads)
        how = self.engine.resets.how
        # Whether a reset draws I_C3 or the target (then the ended episode's are kept for
        # final_info in same-step mode).
        self._draws_task = bool(how[0] == task.HOW_DRAW or how[2] == task.HOW_DRAW)
        self._last_Y: NDArray[np.float64] | None = None
        self._running = False

    # ---- Gymnasium API ----

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        # Everything is validated before anything (the generators included) changes.
        n, engine = self.num_envs, self.engine
        mask: NDArray[np.bool_] | None = None
        if isinstance(options, Mapping) and "reset_mask" in options:
            options = dict(options)
            mask = _check_reset_mask(options.pop("reset_mask"), n, self._running)
        opts = _check_options(options, n, self.settings.params)
        seeds = _check_seed(seed, n)
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        rows = np.arange(n) if mask is None else np.flatnonzero(mask)
        if seeds is not None:
            engine.seed(rows.tolist(), [seeds[i] for i in rows.tolist()])
        modes = engine.set_rows(rows, opts)
        Y = output_block(task.N_Y, n)
        Y[:] = math.nan
        obs = np.empty((n, task.OBS_DIM), dtype=np.float32)
        if mask is not None:
            # The sub-envs not reset keep their observation (and their last outputs, drawn by
            # render()): computed from their state, as their last step computed it.
            engine.observations(obs)
            if self._last_Y is not None:
                Y[:, ~mask] = self._last_Y[:, ~mask]
        engine.reset(rows, task.reset_how(engine.resets.R, opts), modes, Y, obs)
        engine.reset_outputs(Y, rows)
        self._last_Y = Y
        self._running = True
        reset_now = np.ones(n, dtype=np.bool_) if mask is None else mask.copy()
        infos = _infos(Y, reset_now, engine.arm.P[:, P_IC3].copy(), engine.targets, _kinds(Y))
        return obs, infos

    def step(self, actions: NDArray[Any]) -> StepReturn:
        if not self._running:
            raise RuntimeError("call reset() before step()")
        n, engine = self.num_envs, self.engine
        A = check_action(actions, (n, 3), "actions", copy=False)  # read during the step only
        same = self.autoreset_mode == AutoresetMode.SAME_STEP
        disabled = self.autoreset_mode == AutoresetMode.DISABLED
        if disabled and engine.terminated.any():
            rows = np.flatnonzero(engine.terminated).tolist()
            raise RuntimeError(
                f"sub-envs {rows} have terminated and autoreset is disabled: reset them with "
                "reset(options={'reset_mask': mask}) before stepping them"
            )
        # The episodes' I_C3 and targets for the final infos of same-step mode: taken before
        # the step where its resets may draw new ones, else after it (they stay as they are).
        ended_task = None
        if same and self._draws_task:
            ended_task = (engine.arm.P[:, P_IC3].copy(), engine.targets)
        Y, obs, ends, (n_reset, n_ended, _) = engine.step(A, same)
        if disabled:
            # The compiled step marks ended rows for a next-step reset; here none comes.
            engine.pending[:] = False
            engine.terminated |= ends.term
        if same and n_ended and ended_task is None:
            ended_task = (engine.arm.P[:, P_IC3].copy(), engine.targets)
        final_task = ended_task if same and n_ended else None
        infos = _step_infos(engine, Y, ends, final_task, n_reset, n_ended)
        self._last_Y = Y
        return obs, Y[task.Y_REWARD], ends.term, ends.trunc, infos

    # ---- Attributes of the sub-envs (Gymnasium's call / get_attr / set_attr) ----

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """The attribute ``name`` of every sub-env, as the single env has it (one per sub-env).

        ``"state"`` (6,), ``"target"`` (3,) and ``"params"`` (:class:`ArmParams`) differ between
        sub-envs; ``"action_space"`` / ``"observation_space"`` are the single spaces;
        ``"metadata"`` the single env's; ``"target_mode"`` and the fields of
        :class:`~prismatic_arm.settings.EnvSettings` (``"action_mode"``, ``"n_substeps"``, ...) the
        shared settings; any other attribute of this vector env (``"dt"``, ``"render_mode"``,
        ``"settings"``, one set by :meth:`set_attr`) is shared. Raises ``AttributeError`` else.
        """
        n = self.num_envs
        P, C, X, _S = self.engine.arm
        if name == "state":
            return tuple(X[i].copy() for i in range(n))
        if name == "target":
            return tuple(C[i, C_Q1F : C_Q3F + 1].copy() for i in range(n))
        if name == "params":
            return tuple(self.settings.arm_of(row) for row in P)
        shared = {
            "action_space": self.single_action_space,
            "observation_space": self.single_observation_space,
            "metadata": PrismaticArmEnv.metadata,
        }
        if name in shared:
            return (shared[name],) * n
        if name in _SETTING_OF_VIEW:
            return (getattr(self.settings, _SETTING_OF_VIEW[name]),) * n
        if name.startswith("_") or not hasattr(self, name):
            raise AttributeError(
                f"the sub-envs of {type(self).__name__} have no attribute {name!r}"
            )
        return (getattr(self, name),) * n

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Call the method ``name`` of every sub-env; an attribute that is not a method gives
        its values (:meth:`get_attr`), as in Gymnasium's vector envs.

        Methods: ``"render"`` (each sub-env's frame, uint8 (H, W, 3), or None without a render
        mode) and ``"episode_metrics"`` (each sub-env's metrics of its episode so far).
        """
        n = self.num_envs
        if name in ("render", "episode_metrics"):
            if args or kwargs:
                raise TypeError(f"{name}() takes no arguments")
            if name == "episode_metrics":
                return tuple(self.engine.episode_metrics(i) for i in range(n))
            frames = self.render()
            return (None,) * n if frames is None else frames
        values = self.get_attr(name)
        if callable(values[0]) and not isinstance(values[0], type):
            raise AttributeError(
                f"{name!r} is not a method of the sub-envs: the sub-envs of "
                f"{type(self).__name__} are stepped together (call it on the vector env)"
            )
        return values

    def set_attr(self, name: str, values: list[Any] | tuple[Any, ...] | Any) -> None:
        """Set an attribute of the user's own on every sub-env (``values``: one value, or a list
        or tuple of ``num_envs`` equal values: the sub-envs share their attributes).

        The env's own attributes (its state, spaces and settings, and the arm's parameters)
        cannot be set this way: ``AttributeError`` says how to change them. They are fixed at
        construction, as in the single env, whose settings are read once.
        """
        _check_settable(type(self), name)
        n = self.num_envs
        if not isinstance(values, (list, tuple)):
            values = [values] * n
        if len(values) != n:
            raise ValueError(
                f"values must be one value or a list or tuple of {n} values, got {len(values)}"
            )
        first = values[0]
        if not all(_same(v, first) for v in values[1:]):
            raise ValueError(
                f"the sub-envs of {type(self).__name__} share their attributes: set {name!r} to "
                "one value for all of them"
            )
        setattr(self, name, first)

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the threads of the threaded step, if any."""
        self.engine.close()

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        if self.render_mode is None:
            return None
        if self._last_Y is None:
            raise RuntimeError("call reset() before render()")
        Y, (_P, C, X, S) = self._last_Y, self.engine.arm
        arms = self.get_attr("params")
        return tuple(
            draw_arm(arms[i], X[i], S[i, task.S_MODE], C[i], Y[:, i]) for i in range(self.num_envs)
        )

    # ---- Views and accounting ----

    @property
    def settings(self) -> EnvSettings:
        """The validated keyword arguments every sub-env was made with."""
        return self._settings

    @property
    def dt(self) -> float:
        """Control period, s (every sub-env's)."""
        return DT

    @property
    def states(self) -> NDArray[np.float64]:
        """A copy of the (N, 6) states (q1, q2, q3, dq1, dq2, dq3) in rad, rad, m, rad/s, m/s."""
        return self.engine.states

    @property
    def targets(self) -> NDArray[np.float64]:
        """A copy of the (N, 3) targets (q1f, q2f, q3f): rad, rad, m."""
        return self.engine.targets

    def nbytes(self) -> dict[str, int]:
        """Bytes of the arrays the env keeps between steps, and of those one step allocates
        (the engine's, :meth:`~prismatic_arm.engine.Engine.nbytes`, and the infos' masks)."""
        nb = self.engine.nbytes()
        return {"kept": nb["kept"], "per_step": nb["per_step"] + self.num_envs * len(INFO_KEYS)}


def _step_infos(
    engine: Engine,
    Y: NDArray[np.float64],
    ends: Any,
    ended_task: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    n_reset: int,
    n_ended: int,
) -> dict[str, Any]:
    """A step's infos from its outputs (Y, ``ends``: :meth:`Engine.step`): with the episode
    metrics of the rows that ended, and in same-step mode (``ended_task``: the ended episodes'
    I_C3 and targets, given where a row ended) the final observations and final infos, before
    the reset rows' outputs replace their final step's in Y."""
    ended = ends.ended
    kinds = (ends.p_defined, ends.stuck, ends.status)
    final_info: dict[str, Any] | None = None
    if ended_task is not None:
        final_info = _infos(Y.copy(), ended, *ended_task, tuple(a.copy() for a in kinds))
        final_info["errors"] = ends.final_err
    if ends.same_step and n_reset:
        # (The compiled step wrote them for the rows it reset in next-step mode; here they
        # come after the final step's values have been copied to final_info.)
        engine.reset_outputs(Y, np.flatnonzero(ends.reset_now))
        engine_entry._info_kinds(Y.T, *kinds)
    infos = _infos(Y, None, ends.ic3, ends.target, kinds)
    if not n_ended:
        return infos
    em: dict[str, Any] = {}
    for key, value in (
        ("overshoot", ends.m_over),
        ("settling_time", ends.m_settle),
        ("return", ends.m_ret),
        ("length", ends.m_len),
    ):
        em[key] = value
        em[f"_{key}"] = ended.copy()
    if final_info is not None:
        final_info["episode_metrics"] = em
        final_info["_episode_metrics"] = ended.copy()
        infos["final_obs"] = ends.final_obs
        infos["_final_obs"] = ended.copy()
        infos["final_info"] = final_info
        infos["_final_info"] = ended
    else:
        infos["episode_metrics"] = em
        infos["_episode_metrics"] = ended
    return infos


# ---- Checks of the user's input (each raises before anything changes) ----


def _check_autoreset_mode(value: Any) -> AutoresetMode:
    mode: AutoresetMode | None = None
    if isinstance(value, AutoresetMode):
        mode = value
    elif isinstance(value, str):
        mode = AUTORESET_MODES.get(value)
    if mode is None or mode not in AUTORESET_MODES.values():
        raise ValueError(f"autoreset_mode must be one of {tuple(AUTORESET_MODES)}, got {value!r}")
    return mode


def _check_seed(seed: Any, n: int) -> list[int | None] | None:
    """``reset``'s seed as one seed (a non-negative int, or None) per sub-env, or None."""
    if seed is None:
        return None
    out: list[int | None] | None = None
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        out = [int(seed) + i for i in range(n)]
    elif isinstance(seed, Sequence) and not isinstance(seed, str) and len(seed) == n:
        out = []
        for s in seed:
            if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer))):
                out = None
                break
            out.append(None if s is None else int(s))
    if out is None:
        raise ValueError(f"seed must be None, an int or a list of {n} ints or None, got {seed!r}")
    if any(s is not None and s < 0 for s in out):
        raise ValueError(f"seed must be >= 0 (every seed of a list too), got {seed!r}")
    return out


def _check_options(options: dict[str, Any] | None, n: int, params: ArmParams) -> dict[str, Any]:
    """Reset options validated by the single env's checks; "state" (N, 6), "target" (N, 3)
    and "I_C3" (N,) are checked row by row."""
    lo, hi = params.q3_min, params.q3_max
    if not isinstance(options, Mapping):
        return check_reset_options(options, lo, hi)  # None, or the error naming options
    opts = dict(options)
    per_row: dict[str, NDArray[np.float64]] = {}
    for name, ndim in (("state", 2), ("target", 2), ("I_C3", 1)):
        if name not in opts:
            continue
        try:
            v = np.asarray(opts[name])
        except (TypeError, ValueError):
            continue  # reported by the single env's check below
        # Real numbers only (strings of digits too are refused, by the check below).
        if v.dtype.kind in "biuf" and v.ndim == ndim and v.shape[0] == n:
            per_row[name] = np.array([check_reset_options({name: r}, lo, hi)[name] for r in v])
            del opts[name]
    checked = check_reset_options(opts, lo, hi)
    checked.update(per_row)
    return checked


def _check_reset_mask(mask: Any, n: int, running: bool) -> NDArray[np.bool_]:
    """``options["reset_mask"]``, validated as Gymnasium's vector envs do; before the first
    reset only an all-true one (every sub-env starts an episode at its first reset)."""
    if (
        not isinstance(mask, np.ndarray)
        or mask.shape != (n,)
        or mask.dtype != np.bool_
        or not mask.any()
    ):
        raise ValueError(
            f"options['reset_mask'] must be a numpy bool array of shape ({n},) with at least "
            f"one true entry, got {mask!r:.200}"
        )
    if not running and not mask.all():
        raise ValueError(
            "the first reset() resets every sub-env: options['reset_mask'] must be all true "
            f"(or left out) until then, got {mask!r:.200}"
        )
    return mask.copy()


def _check_settable(cls: type, name: str) -> None:
    """Refuse (``AttributeError``, saying how to change it) a ``set_attr`` of an attribute of
    the env itself: a setting, an arm parameter, its state or spaces, or a private name."""
    # The arm's parameters are settings too (EnvSettings declares every ArmParams field).
    if name in SETTINGS_NAMES or name == "params":
        if name == "params":
            how = "make a new env with the arm's settings as keywords (I_C3=..., friction=...)"
        else:
            how = f"make a new env with {name}=..."
        if name == "I_C3":
            how += ", or reset(options={'I_C3': value}) for the next episodes"
        raise AttributeError(
            f"{name!r} is a setting of the env, fixed at construction and read by the compiled "
            f"step: {how}"
        )
    if name.startswith("_") or name in _PROTECTED or hasattr(cls, name):
        raise AttributeError(f"{name!r} is an attribute of the env itself and cannot be set")


def make_vec(env_id: str, num_envs: int = 1, **kwargs: Any) -> PrismaticArmVectorEnv:
    """The vector env of a registered id: its ``make`` kwargs and horizon, updated by ``kwargs``.

    What ``gymnasium.make_vec(env_id, num_envs, vectorization_mode="vector_entry_point",
    **kwargs)`` builds (kwargs may hold ``max_episode_steps``, ``autoreset_mode``,
    ``num_threads`` and every env kwarg). ``env_id`` may carry a ``"module:"`` prefix to import.
    """
    if ":" in env_id:
        module, env_id = env_id.split(":", 1)
        importlib.import_module(module)
    spec = gymnasium.spec(env_id)
    if spec.entry_point != ENTRY_POINT:
        raise ValueError(f"{env_id} is not a prismatic-arm id (entry point {spec.entry_point!r})")
    merged = {**spec.kwargs, **kwargs}
    merged.setdefault("max_episode_steps", spec.max_episode_steps or MAX_EPISODE_STEPS)
    env = PrismaticArmVectorEnv(num_envs, **merged)
    env.spec = copy.deepcopy(spec)
    env.spec.kwargs = {**merged, "num_envs": num_envs}
    return env


#: The single env's read-only setting views (``target_mode`` and the others), by attribute name:
#: the setting each reads, which get_attr gives for every sub-env.
_SETTING_OF_VIEW = {attr: setting for setting, attr in SETTING_VIEWS.items()}
#: Instance attributes of the vector env that set_attr leaves alone.
_PROTECTED = frozenset(
    (
        "num_envs",
        "engine",
        "autoreset_mode",
        "max_episode_steps",
        "num_threads",
        "render_mode",
        "single_action_space",
        "single_observation_space",
        "action_space",
        "observation_space",
        "metadata",
        "spec",
        "state",
        "target",
        "target_mode",
    )
)


def _same(a: Any, b: Any) -> bool:
    """Whether two attribute values are the same (identical, or equal of the same type)."""
    if a is b:
        return True
    try:
        return type(a) is type(b) and bool(np.all(a == b))
    except Exception:
        return False


def _kinds(Y: NDArray[np.float64]) -> tuple[NDArray[Any], ...]:
    """The infos' (p_defined, stuck, status) of a (N_Y, n) output block, fresh (the compiled
    step writes them itself)."""
    n = Y.shape[1]
    kinds = (np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.bool_), np.empty(n, np.int8))
    engine_entry._info_kinds(Y.T, *kinds)
    return kinds


def _infos(
    Y: NDArray[np.float64],
    mask: NDArray[np.bool_] | None,
    I_C3: NDArray[np.float64],
    target: NDArray[np.float64],
    kinds: tuple[NDArray[Any], ...],
) -> dict[str, Any]:
    """The vector infos (``INFO_KEYS`` with their masks) of a (N_Y, n) output block whose NaN
    outputs are already 0, valid where ``mask`` (None: every row); ``I_C3`` (n,), ``target``
    (n, 3) and ``kinds`` (p_defined, stuck, status: :func:`_kinds`) fresh."""
    masks = np.empty((len(INFO_KEYS), Y.shape[1]), dtype=np.bool_)
    masks[:] = True if mask is None else mask  # one row (its own memory) per key
    p_defined, stuck, status = kinds
    values = {
        "N": Y[O_N],
        "p": Y[O_P],
        "p_defined": p_defined,
        "friction_force": Y[O_FRICTION],
        "N1": Y[O_N1],
        "N2": Y[O_N2],
        "stuck": stuck,
        "efforts": Y[O_M01 : O_F23 + 1].T,
        "errors": Y[_E : _E + 3].T,
        **{f"reward_{t}": Y[_T + j] for j, t in enumerate(task.REWARD_TERMS)},
        "status": status,
        "I_C3": I_C3,
        "target": target,
    }
    infos: dict[str, Any] = {}
    for j, key in enumerate(INFO_KEYS):
        infos[key] = values[key]
        infos[f"_{key}"] = masks[j]
    return infos


__all__ = ["AUTORESET_MODES", "DRAW_BLOCK", "STATUS_CODES", "PrismaticArmVectorEnv", "make_vec"]
