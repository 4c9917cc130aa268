"""``PrismaticArmEnv``: the Gymnasium adapter over the task (``task.py``) and the kernel.

The env owns the mutable state (preallocated one-row arrays) and the random generator; the
transition, observation, reward and termination are the compiled batch functions of
:mod:`prismatic_arm.task`, called once per step with ``n = 1``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from numpy.typing import NDArray

from prismatic_arm import metrics, task
from prismatic_arm.dynamics import (
    C_Q1F,
    C_Q3F,
    N_CONTROL,
    STATUS_NAMES,
    STATUS_OK,
    forward_dynamics,
    initial_mode,
)
from prismatic_arm.integrate import (
    O_F23,
    O_FRICTION,
    O_M01,
    O_N,
    O_N1,
    O_N2,
    O_P,
    O_P_DEFINED,
    O_STUCK,
)
from prismatic_arm.law import pack_law
from prismatic_arm.params import (
    FRIC_COULOMB,
    N_PARAMS,
    P_FRIC,
    P_IC3,
    P_M3,
    P_MU,
    P_MUS,
    ArmParams,
    check_arm_number,
)
from prismatic_arm.render import FRAME_SIZE, HumanViewer, display_available, render_frame
from prismatic_arm.scenario import DT
from prismatic_arm.settings import (
    SETTING_DOCS,
    SETTING_VIEWS,
    EnvSettings,
    with_settings_signature,
)

RESET_OPTIONS: tuple[str, ...] = ("state", "target", "I_C3")

#: ``info["status"]`` (int8) of the env and the vector env: the kernel's status code of the step.
#: 0 ("ok") on every step that does not terminate and at every reset; any other code terminates
#: the episode and says why. :func:`status_name` decodes it.
STATUS_CODES: dict[int, str] = STATUS_NAMES

#: The info keys of every step and every reset, in this order (the vector env has the same keys,
#: each with its ``_key`` mask). ``"episode_metrics"`` comes in addition, at an episode's end.
INFO_KEYS: tuple[str, ...] = (
    "N",
    "p",
    "p_defined",
    "friction_force",
    "N1",
    "N2",
    "stuck",
    "efforts",
    "errors",
    *(f"reward_{t}" for t in task.REWARD_TERMS),
    "status",
    "I_C3",
    "target",
)

_E = task.Y_ERR
_T = task.Y_R_ERROR
_TWO_PI = 2.0 * math.pi
# NumPy scalars are immutable: one per code serves every step (Gymnasium's checker asks for fresh
# mutable objects only).
_STATUS_SCALARS: tuple[np.int8, ...] = tuple(np.int8(c) for c in range(len(STATUS_NAMES)))


def status_name(code: Any) -> str:
    """The name of an ``info["status"]`` code (an int, a NumPy integer or a 0-d array): "ok",
    "out_of_travel", "nonfinite", "painleve_none", "painleve_two", "singular" or "event_limit".

    For the vector env's (N,) array: ``[status_name(c) for c in infos["status"]]``.
    """
    try:
        key = int(code)
    except (TypeError, ValueError):
        raise ValueError(f"a status code is an integer, got {code!r}") from None
    if key != code or key not in STATUS_CODES:
        raise ValueError(f"unknown status code {code!r}; the codes are {STATUS_CODES}")
    return STATUS_CODES[key]


def termination_reason(info: Mapping[str, Any]) -> str | None:
    """The reason a single env's step terminated its episode (its status name), or None where
    ``info`` (of a step or a reset) says the episode goes on."""
    name = status_name(info["status"])
    return None if name == "ok" else name


def check_action(
    action: Any, shape: tuple[int, ...], name: str = "action", copy: bool = True
) -> NDArray[np.float64]:
    """A fresh C-contiguous float64 copy of ``action``, which must be an array (or nested
    sequence) of real numbers (a bool, integer or float dtype) of the given shape; with
    ``copy=False`` an array that already is one is returned itself (for a caller that only
    reads it during the call: the vector env's step).

    Raises ``ValueError`` for anything else: strings (even of digits), complex numbers (whose
    imaginary part would be lost), dicts, objects, ragged sequences, a wrong shape.
    Finiteness is checked by the compiled step.
    """
    if type(action) is np.ndarray and action.shape == shape and action.dtype.kind in "biuf":
        # The common case, without asarray's cost.
        return action.astype(np.float64, order="C", copy=copy)
    try:
        a = np.asarray(action)
    except (TypeError, ValueError):
        a = np.asarray(None)  # reported below
    if a.dtype.kind not in "biuf":
        raise ValueError(
            f"{name} must be an array of real numbers of shape {shape}, got "
            f"{type(action).__name__} of dtype {a.dtype}: {action!r:.200}"
        )
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {a.shape}")
    return np.array(a, dtype=np.float64, order="C")


def wrap_angles(v: NDArray[np.float64]) -> None:
    """Reduce v[0], v[1] (q1, q2, rad) to [-pi, pi) in place, exactly modulo the float 2*pi;
    angles already there are left bit for bit."""
    for j in (0, 1):
        a = float(v[j])
        if not -math.pi <= a < math.pi:
            r = math.remainder(a, _TWO_PI)  # exact, in [-pi, pi]
            v[j] = r - _TWO_PI if r >= math.pi else r


def check_i_c3_option(value: Any) -> float:
    """``options["I_C3"]`` of ``reset``, validated as ``ArmParams.I_C3`` is (a finite number in
    its valid range, kg·m²)."""
    return check_arm_number("I_C3", value, "options['I_C3']")


def check_state_option(
    name: str, value: Any, n: int, q3_min: float, q3_max: float
) -> NDArray[np.float64]:
    """``options[name]`` of ``reset`` ("state": n = 6, "target": n = 3), validated: n finite
    real numbers (as an action is: no strings, not even of digits) whose third (q3, m) lies in
    the travel [q3_min, q3_max]. The angles (q1, q2 of a state, q1f, q2f of a target) come back
    reduced to [-pi, pi) by one rule (:func:`wrap_angles`, exact for every finite angle): the
    kernel's sin/cos is accurate only for moderate angles (below about 1e6 rad), the motion
    depends on the state's angles modulo 2 pi, and the task's errors and the in-the-loop law
    read the difference of two angles wrapped to [-pi, pi), so a target of 1 + 2 pi rad is the
    target 1 rad."""
    try:
        v = check_action(value, (n,), name=f"options['{name}']")
    except ValueError:
        v = np.full(n + 1, math.nan)  # reported below
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ValueError(f"options['{name}'] must be {n} finite real numbers, got {value!r:.200}")
    q3 = v[2]
    if not q3_min <= q3 <= q3_max:
        raise ValueError(
            f"options['{name}'][2] (q3) must lie in the travel [{q3_min}, {q3_max}] m, got {q3!r}"
        )
    wrap_angles(v)
    return v


def check_reset_options(options: Any, q3_min: float, q3_max: float) -> dict[str, Any]:
    """A validated copy of ``reset``'s options: only ``RESET_OPTIONS`` keys; "state" (6 finite
    numbers), "target" (3) with q3 in the travel [q3_min, q3_max] m; "I_C3" >= 0 kg·m².
    Raises ``ValueError`` naming the first invalid one."""
    if options is not None and not isinstance(options, Mapping):
        raise ValueError(
            f"reset(options=...) must be None or a dict with keys among {RESET_OPTIONS}, got "
            f"{type(options).__name__}: {options!r:.200}"
        )
    opts = {} if options is None else dict(options)
    unknown = sorted(set(opts) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"unknown reset options {unknown}; valid: {RESET_OPTIONS}")
    if "I_C3" in opts:
        opts["I_C3"] = check_i_c3_option(opts["I_C3"])
    for name, n in (("state", 6), ("target", 3)):
        if name in opts:
            opts[name] = check_state_option(name, opts[name], n, q3_min, q3_max)
    return opts


class PrismaticArmEnv(gymnasium.Env[NDArray[np.float32], NDArray[np.float32]]):
    r"""
    ## Description

    The three-link planar R–R–P robot arm of "Dynamic Effect of Prismatic Joint Inertia on Planar
    Kinematic Chains" (Fig. 2): link 1 turns about the fixed joint O (absolute angle `q1`), link 2
    about the joint A at the tip of link 1 (absolute angle `q2`), and a slider (link 3, mass
    0.2 kg, central inertia `I_C3`) moves along link 2 (`q3 = |A C3|`). Link 2 presses on the
    slider with the normal force `N` applied at the point `p = q3 + I_C3 q̈2 / N` along link 2
    (eq. 20), and friction at the prismatic joint depends on `N`. The task: from a start at rest,
    settle at a target within the band `|e_i| < 1e-3` (rad, rad, m), `e = q − q_f`, and stay
    there. Start and target are drawn at every reset (as Reacher-v5 draws its target); the
    paper's manoeuvre, from `q(0) = (π/6, π/4, 0.01 m)` to `(π/3, π/3, 0.1 m)`, is
    `start="paper", target="paper"`.

    The physics (mass matrix, normal force, Coulomb friction with located stick/slip events,
    RK4) is the compiled kernel of `prismatic_arm.dynamics` / `prismatic_arm.integrate`; the
    task is `prismatic_arm.task`. Control period `dt = 0.01 s` (the paper's output grid).

    ## Action Space

    `Box(-1, 1, (3,), float32)`. Each component is clipped to [-1, 1] and scaled by
    `effort_limits`. An action is an array (or sequence) of real numbers of any bool, integer or
    float dtype; NaN or infinite components, any shape but `(3,)`, strings, complex numbers and
    other objects raise `ValueError` and leave the env unchanged.

    | Num | Action | Effort at ±1 (default) | Unit |
    |-----|--------|------------------------|------|
    | 0   | `M_c01`, torque on link 1 from the ground at O    | ±4.0 | N·m |
    | 1   | `M_c12`, torque on link 2 from link 1 at A        | ±1.5 | N·m |
    | 2   | `F_c23`, force on the slider from link 2 along it | ±5.0 | N   |

    * `action_mode="effort"`: the efforts `action * effort_limits` are held over the control step.
    * `action_mode="residual"`: `action * effort_limits * residual_scale` is added to the
      built-in PD law with gravity and friction compensation (`controller`, the paper's eq. 19
      with targets `q_if`), which the integrator evaluates at every stage (continuous-time
      control). A zero action reproduces the continuous-time baseline exactly. The total effort
      is not clipped.

    ## Observation Space

    `Box(low, high, (11,), float32)`; every value is clipped into its bounds, so observations
    always lie in the space. Errors are `e = q − q_f`, angular errors wrapped to [-π, π).

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0   | cos q1      | -1  | 1   | -     |
    | 1   | sin q1      | -1  | 1   | -     |
    | 2   | cos q2      | -1  | 1   | -     |
    | 3   | sin q2      | -1  | 1   | -     |
    | 4   | q3          | q3_min = 0 | q3_max = 0.125 | m |
    | 5   | q̇1          | -50 | 50  | rad/s |
    | 6   | q̇2          | -50 | 50  | rad/s |
    | 7   | q̇3          | -5  | 5   | m/s   |
    | 8   | e1 (wrapped) | -π | π   | rad   |
    | 9   | e2 (wrapped) | -π | π   | rad   |
    | 10  | e3          | -0.125 | 0.125 | m (± the travel length) |

    ## Rewards

    Per step, with band `b = (1e-3 rad, 1e-3 rad, 1e-3 m)`, reference errors
    `e_ref = (π/2 rad, π/2 rad, 0.1 m)` and the clipped normalized action `a` (the residual in
    residual mode):

    * `r_error = -(1/3) Σ_i log(1 + |e_i|/b_i) / log(1 + e_ref_i/b_i)`: about -1 one step
      response away, 0 on target; the log keeps a gradient all the way into the band.
    * `r_band = 1` if `|e_i| < b_i` for all i, else 0: for getting into, and staying in, the band.
    * `r_effort = -0.01 · mean_i(a_i²)`.
    * `r_alive = alive_bonus` on every step that does not end the episode, else 0. It exceeds
      the largest error plus effort penalty, so ending the episode early never pays.

    `reward = ((r_error + r_band) + r_effort) + r_alive`, computed in that order from the
    float64 terms returned in `info["reward_error"]`, `info["reward_band"]`,
    `info["reward_effort"]` and `info["reward_alive"]`, so the terms sum to the reward exactly.

    ## Starting State

    `start="random"` (default): `q1, q2 ~ U[0, π/2]`, `q3 ~ U[0.01, 0.1] m`, at rest;
    `start="paper"`: the paper's `q(0) = (π/6, π/4, 0.01 m)` at rest.
    `target="random"` (default): `q1f, q2f ~ U[π/6, π/2]`, `q3f ~ U[0.02, 0.1] m`;
    `target="paper"`: `(π/3, π/3, 0.1 m)` (`scenario.START_RANGE`, `scenario.TARGET_RANGE`).
    `I_C3`, `m3`, `mu` and `mu_s` given as a `(low, high)` range are drawn uniformly at every
    reset (`PrismaticArm-RandomArm-v0`); `env.unwrapped.params` is the episode's arm.
    Draws come from the env's `np_random`, seeded through `reset(seed=...)`, in the order I_C3
    (if random), start, target, then `(m3, mu, mu_s)` together where any of them is a range;
    only what is random is drawn. `reset(options=...)` (a dict) can
    set exactly `"state"` (6 finite values: rad, rad, m, rad/s, rad/s, m/s; q3 inside the
    travel; q1, q2 outside [-π, π) are reduced to it modulo 2π), `"target"` (3 values; q3f
    inside the travel; q1f, q2f reduced likewise) and `"I_C3"` (kg·m²); what an option sets
    is not drawn. At rest the slider starts stuck (Coulomb).

    ## Episode End

    * Termination: the slider leaves its travel `[q3_min, q3_max] = [0, 0.125] m`
      (`info["status"] == 1`, `"out_of_travel"`), or the physics fails: a Painlevé case of the
      friction/normal-force system (`"painleve_none"`, `"painleve_two"`), a singular system
      (`"singular"`), a non-finite state or solve (`"nonfinite"`), or stick/slip chatter
      beyond the event limit (`"event_limit"`); a failure inside the step undoes it.
    * Truncation: `max_episode_steps` (default 3000 steps = 30 s), through Gymnasium's
      `TimeLimit`.
    * After termination, `step` raises `RuntimeError` until `reset`; so does `step` before the
      first `reset`.

    ## Information

    Every step and every reset returns the same flat keys (`prismatic_arm.env.INFO_KEYS`), each a
    NumPy value of fixed shape and dtype, never NaN, so that every RL library can batch them:
    `"N"`, `"p"` (its application point from A, m; 0 with `"p_defined"` False where
    `|N| <= 1e-12 N`), `"friction_force"`, `"N1"`, `"N2"` (the bearing's contact forces),
    `"stuck"`, `"efforts"`, `"errors"`, the four `"reward_*"` terms, `"status"` (int8: 0 while
    the episode goes on, else the reason it ended; `prismatic_arm.env.termination_reason(info)`
    names it, `STATUS_CODES` is the table), `"I_C3"` and `"target"`. At a reset the kernel's
    outputs and the reward terms are 0. At the episode's end `"episode_metrics"` (overshoot,
    settling time, return, length; `prismatic_arm.metrics`) comes with termination; for
    truncation, wrap the env in `prismatic_arm.env.EpisodeMetrics` or call
    `env.unwrapped.episode_metrics()`. The vector env adds them on every episode end.

    ## Arguments

    ```python
    import gymnasium as gym
    import prismatic_arm  # registers the ids
    env = gym.make("PrismaticArm-v0", I_C3=0.05, action_mode="residual")
    ```

    Keyword arguments only: `render_mode` and the fields of `prismatic_arm.settings.EnvSettings`,
    which declares each one with its default and validates them (a `ValueError` names the first
    invalid one); `max_episode_steps` is `gymnasium.make`'s. The env's `settings` holds them;
    `params` (the episode's arm), `action_mode`, `controller`, `gains`, `effort_limits`,
    `residual_scale`, `n_substeps`, `alive_bonus`, `start` and `target_mode` (the setting
    `target`) are read-only views of them. `n_substeps=1` (the default) is accurate to 6e-9 rad
    over the paper's 20 s scenario against DOP853; under random residual efforts uniform in
    ±0.05 of the limits, 1 and 32 substeps agree to 2e-7 rad over 3 s, under ±0.3 of the limits
    to 5e-6 rad: pass more for violent motions.

    ## Version History

    A change that alters results (the dynamics, the task, the reward, the spaces or a default)
    bumps the version of every id it affects, and is listed here with what it changes; results
    are comparable only between runs of the same id and version.

    * v0: initial release.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": round(1.0 / DT),
    }

    @with_settings_signature
    def __init__(self, *, render_mode: str | None = None, **kwargs: Any) -> None:
        # The keyword arguments are EnvSettings' fields, declared and validated there once.
        settings = EnvSettings(**kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {tuple(self.metadata['render_modes'])}, "
                f"got {render_mode!r}"
            )
        self._settings = settings
        self.render_mode = render_mode
        # The episode's parameters: the settings' arm, with the episode's I_C3 (set at reset).
        self._params = settings.params

        self.action_space = settings.single_action_space()
        self.observation_space = settings.single_observation_space()
        self._cfg = settings.config()
        self._R = settings.reset_spec()
        self._how = task.reset_how(self._R)  # what a reset without options draws
        self._P = self._params.packed().reshape(1, N_PARAMS)
        x0 = self._R[task.R_X0 : task.R_X0 + 6].copy()
        tgt = self._R[task.R_TGT : task.R_TGT + 3].copy()
        # The law's row; reset only rewrites its target entries.
        self._C = pack_law(settings.law, settings.gains, target=tgt).reshape(1, N_CONTROL)  # type: ignore[arg-type]
        self._X = x0.reshape(1, 6)
        self._S = np.zeros((1, task.N_MEM))
        self._Y = np.zeros((1, task.N_Y))
        self._Y[0, O_P] = math.nan
        self._running = False
        self._not_running = "call reset() before step()"
        self._I_C3 = np.float64(self._params.I_C3)
        # "human": the window opens at the first frame; without a display, render() warns once
        # and shows nothing (so that the env can be made and checked headless).
        self._viewer: HumanViewer | None = None
        self._headless_warned = False

    # ---- Read-only views of the settings (set at construction, read by the kernel's rows) ----

    @property
    def settings(self) -> EnvSettings:
        """The validated keyword arguments the env was made with."""
        return self._settings

    @property
    def params(self) -> ArmParams:
        """The arm of the current episode: the settings' ``params`` with the episode's I_C3 (and
        its drawn m3, mu, mu_s where the settings give them as ranges)."""
        return self._params

    @property
    def dt(self) -> float:
        """Control period, s."""
        return DT

    # The settings that are not the arm's (those are ``params``'), one read-only property each
    # (``settings.SETTING_VIEWS``), are added below the class.

    # ---- Public views of the state ----

    @property
    def state(self) -> NDArray[np.float64]:
        """A copy of (q1, q2, q3, dq1, dq2, dq3) in rad, rad, m, rad/s, rad/s, m/s."""
        return self._X[0].copy()

    @property
    def target(self) -> NDArray[np.float64]:
        """A copy of the target (q1f, q2f, q3f) in rad, rad, m."""
        return self._C[0, C_Q1F : C_Q3F + 1].copy()

    # ---- Gymnasium API ----

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        # Validate the options before anything (the generator included) changes.
        opts = check_reset_options(options, self.params.q3_min, self.params.q3_max)
        super().reset(seed=seed)
        how = task.reset_how(self._R, opts) if opts else self._how
        I_C3, x0, tgt, arm = task.draw_initial(self.np_random, self._R, how)
        I_C3 = opts.get("I_C3", I_C3)
        x0 = opts.get("state", x0)
        tgt = opts.get("target", tgt)
        if how[3] == task.HOW_DRAW:  # the episode's arm: the drawn m3, mu, mu_s and its I_C3
            row = self._P[0].copy()
            row[P_IC3], row[[P_M3, P_MU, P_MUS]] = I_C3, arm
            self._params = self._settings.arm_of(row)
            self._P[0] = self._params.packed()
        elif I_C3 != self._params.I_C3:
            self._params = self._settings.params.replace(I_C3=I_C3)
            self._P[0] = self._params.packed()
        self._C[0, C_Q1F : C_Q3F + 1] = tgt
        self._X[0] = x0
        self._S[0, task.S_MODE] = initial_mode(self.params, x0[5])
        obs = np.empty((1, task.OBS_DIM), dtype=np.float32)
        task.entry.reset_batch(self._C, self._X, self._S, self._Y, obs, self._cfg)
        self._Y[0, : task.Y_ERR] = 0.0  # no step yet: no kernel outputs, no commanded efforts
        self._running = True
        self._I_C3 = np.float64(I_C3)  # the episode's, in every step's info
        stuck = self._S[0, task.S_MODE] == 0.0 and self._P[0, P_FRIC] == FRIC_COULOMB
        info = reset_info(self._Y[0, _E : _E + 3].copy(), float(I_C3), tgt.copy(), stuck)
        if self.render_mode == "human":
            self.render()
        return obs[0], info

    def step(
        self, action: NDArray[np.float32]
    ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        if not self._running:
            raise RuntimeError(self._not_running)
        a = check_action(action, (3,))
        obs = np.empty((1, task.OBS_DIM), dtype=np.float32)
        if (
            task.entry.step_batch(
                self._P, self._C, self._X, self._S, a.reshape(1, 3), self._Y, obs, self._cfg
            )
            >= 0
        ):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        y = self._Y[0].copy()  # fresh: the info's arrays are views of it
        if y[O_P_DEFINED] != 1.0:  # rare: the test here spares the call
            task.entry.zero_undefined_outputs(y)
        status = int(y[task.Y_STATUS])
        info: dict[str, Any] = {
            "N": y[O_N],
            "p": y[O_P],
            "p_defined": np.array(y[O_P_DEFINED] != 0.0),
            "friction_force": y[O_FRICTION],
            "N1": y[O_N1],
            "N2": y[O_N2],
            "stuck": np.array(y[O_STUCK] != 0.0),
            "efforts": y[O_M01 : O_F23 + 1],
            "errors": y[_E : _E + 3],
            "reward_error": y[_T],
            "reward_band": y[_T + 1],
            "reward_effort": y[_T + 2],
            "reward_alive": y[_T + 3],
            "status": _STATUS_SCALARS[status],
            "I_C3": self._I_C3,
            "target": self._C[0, C_Q1F : C_Q3F + 1].copy(),
        }
        terminated = bool(y[task.Y_TERMINATED] != 0.0)
        if terminated:
            self._running = False
            reason = STATUS_NAMES[status]
            self._not_running = f"the episode has terminated ({reason}); call reset() first"
            info["episode_metrics"] = self.episode_metrics()
        if self.render_mode == "human":
            self.render()
        return obs[0], float(y[task.Y_REWARD]), terminated, False, info

    def episode_metrics(self) -> dict[str, Any]:
        """Overshoot (3,), settling time (3,) s, return and length of the episode so far.

        Computed from the errors at t = 0, dt, ..., folded at every step (``metrics.py``).
        """
        overshoot = np.empty(3)
        settling = np.empty(3)
        metrics.entry.finalize(self._S[0, task.S_ACC :], DT, overshoot, settling)
        return {
            "overshoot": overshoot,
            "settling_time": settling,
            "return": np.float64(self._S[0, task.S_RETURN]),
            "length": np.int64(self._S[0, task.S_STEPS]),
        }

    def render(self) -> NDArray[np.uint8] | None:  # type: ignore[override]
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() was called without a render mode; pass render_mode='rgb_array' or "
                "'human' to the constructor (or gymnasium.make)."
            )
            return None
        frame = draw_arm(self.params, self._X[0], self._S[0, task.S_MODE], self._C[0], self._Y[0])
        if self.render_mode == "rgb_array":
            return frame
        if self._viewer is None:
            if not display_available():
                if not self._headless_warned:
                    self._headless_warned = True
                    gymnasium.logger.warn(
                        'render_mode="human" has no display here (neither DISPLAY nor '
                        "WAYLAND_DISPLAY is set): frames are not shown. Use "
                        'render_mode="rgb_array" to get them headless.'
                    )
                return None
            self._viewer = HumanViewer(self.metadata["render_fps"])
        self._viewer.show(frame)
        return None

    def close(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # ---- Helpers ----

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_viewer"] = None  # a window does not travel
        return state


def _setting_view(name: str, doc: str) -> property:
    """A read-only property of the env that reads the setting ``name``."""

    def get(self: PrismaticArmEnv) -> Any:
        return getattr(self.settings, name)

    return property(get, doc=f"The setting ``{name}`` (read-only): {doc}.")


for _name, _attr in SETTING_VIEWS.items():
    setattr(PrismaticArmEnv, _attr, _setting_view(_name, SETTING_DOCS[_name]))


def draw_arm(
    params: ArmParams,
    x: NDArray[np.float64],
    mode: float,
    control: NDArray[np.float64],
    y: NDArray[np.float64],
) -> NDArray[np.uint8]:
    """The frame of one (sub-)env: the arm at state ``x`` and the forces the kernel gives there
    (N at p, and under bearing friction the contact forces N1, N2) under the law ``control`` and
    the efforts commanded on the step that led here (``y[Y_U:]`` of its output row; zero right
    after a reset), in friction mode ``mode``. The single env and the vector env draw through it,
    after a step and after a reset alike."""
    d = forward_dynamics(
        params, x[:3], x[3:], y[task.Y_U : task.Y_U + 3], mode=int(mode), control=control
    )
    bearing = None
    if params.friction == "bearing":
        bearing = (params.bearing_length, float(d.contact_forces[0]), float(d.contact_forces[1]))
    return render_frame(
        x,
        L1=params.L1,
        L2=params.L2,
        q3_min=params.q3_min,
        q3_max=params.q3_max,
        N=d.N,
        p=d.p,
        target=control[C_Q1F : C_Q3F + 1],
        size=FRAME_SIZE,
        bearing=bearing,
    )


def reset_info(
    errors: NDArray[np.float64], I_C3: float, target: NDArray[np.float64], stuck: bool
) -> dict[str, Any]:
    """The info of a reset: the keys of a step (``INFO_KEYS``); no step has been taken, so the
    kernel outputs and reward terms are 0 (``p_defined`` False), the status 0 ("ok"), ``stuck``
    the friction state the episode starts in."""
    zero = np.float64(0.0)
    return {
        "N": zero,
        "p": zero,
        "p_defined": np.array(False),
        "friction_force": zero,
        "N1": zero,
        "N2": zero,
        "stuck": np.array(bool(stuck)),
        "efforts": np.zeros(3),
        "errors": errors,
        "reward_error": zero,
        "reward_band": zero,
        "reward_effort": zero,
        "reward_alive": np.float64(0.0),
        "status": np.int8(STATUS_OK),
        "I_C3": np.float64(I_C3),
        "target": target,
    }


class EpisodeMetrics(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):  # type: ignore[type-arg]
    """Adds ``info["episode_metrics"]`` on truncation (the env adds it itself on termination).

    The env cannot see the ``TimeLimit`` that truncates it, so this wrapper goes outside it. The
    registered ids do not add it (Gymnasium's ``make_vec(..., vectorization_mode=
    "vector_entry_point")`` refuses specs with additional wrappers): apply it by hand,
    ``EpisodeMetrics(gymnasium.make(id))``.
    """

    def __init__(self, env: gymnasium.Env) -> None:  # type: ignore[type-arg]
        gymnasium.utils.RecordConstructorArgs.__init__(self)
        gymnasium.Wrapper.__init__(self, env)
        if not isinstance(env.unwrapped, PrismaticArmEnv):
            raise TypeError(f"EpisodeMetrics wraps a PrismaticArmEnv, got {env.unwrapped!r}")
        self._arm: PrismaticArmEnv = env.unwrapped

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if truncated and "episode_metrics" not in info:
            info["episode_metrics"] = self._arm.episode_metrics()
        return obs, reward, terminated, truncated, info
