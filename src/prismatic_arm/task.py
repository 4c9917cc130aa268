r"""The settling task on the arm, as pure batch-first functions (Gymnasium's functional-env style).

Physics knows nothing of the task; this module knows nothing of Gymnasium. It defines, for a
batch of ``n`` arms (rows):

* the **initial state** and **target** (:func:`initial_conditions`, drawn from a NumPy generator);
* the **observation** (:func:`observation_batch`), the **reward** and its named terms
  (:func:`reward_batch`) and the **termination** rule (:func:`terminal`);
* the fused transition :func:`step_batch`: validate and clip the normalized actions, scale them to
  efforts, advance the kernel one control period (``integrate.control_step``), then write the
  observation, the reward terms and the streaming episode metrics, all in one compiled call.

The single env (``env.py``) calls these with ``n = 1``; a vector env calls them with its batch.
Nothing here is written twice.

Arrays (float64 unless said), one row per arm:

* ``P`` (n, N_PARAMS) packed :class:`~prismatic_arm.params.ArmParams`;
* ``C`` (n, N_CONTROL) packed in-the-loop law (:func:`~prismatic_arm.controllers.pack_law`); its
  target entries ``C[:, C_Q1F:C_Q3F + 1]`` are the task's target (q1f, q2f, q3f) in *every* action
  mode (in effort mode the law is ``"none"`` and only the target is read);
* ``X`` (n, 6) state (q1, q2, q3, dq1, dq2, dq3) in rad, rad, m, rad/s, rad/s, m/s;
* ``S`` (n, N_MEM) episode memory: friction mode, step count, return, metric accumulator;
* ``A`` (n, 3) normalized actions (any float; clipped to [-1, 1] here);
* ``Y`` (n, N_Y) per-step outputs (kernel outputs, efforts, errors, reward terms, status);
* ``obs`` (n, OBS_DIM) float32 observations;
* ``cfg`` (N_CFG,) task constants from :func:`make_config`.

Reward, per step, with errors e (angles wrapped to [-pi, pi)), band b = (1e-3 rad, 1e-3 rad,
1e-3 m), reference errors e_ref = (pi/2 rad, pi/2 rad, 0.1 m) and the clipped action a::

    r_error       = -(1/3) sum_i log(1 + |e_i|/b_i) / log(1 + e_ref_i/b_i)
    r_band        = 1 if |e_i| < b_i for every i, else 0
    r_effort      = -w_effort mean_i(a_i^2)                      (w_effort = 0.01)
    r_alive       = alive_bonus on a step that does not end the episode, else 0
    reward        = ((r_error + r_band) + r_effort) + r_alive

alive_bonus (default ALIVE_BONUS = 1.1) bounds the error and effort penalties from above
(|r_error| <= 1.08 with wrapped angles and q3 in its travel, |r_effort| <= 0.01), so every step on
which the episode goes on is worth more than ending it: leaving the travel never pays.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm.controllers import PAPER_START, PAPER_TARGET
from prismatic_arm.dynamics import C_Q1F, C_Q2F, C_Q3F, STATUS_OK
from prismatic_arm.integrate import N_OUT, control_step
from prismatic_arm.metrics import N_ACC, SETTLING_BAND, accumulate_row

# ---- Task constants ----

#: Control period, s: the paper's output grid.
DT = 0.01
#: Default actuator limits (M_c01 N·m, M_c12 N·m, F_c23 N) that action = ±1 maps to. They are
#: about twice the largest effort of either baseline law (paper, exact) over the paper's scenario in
#: every registered I_C3 under both the paper/paper and chain/coulomb models (measured: 1.86 N·m,
#: 0.68 N·m, 2.33 N), and above the static holding effort anywhere in the workspace
#: (2.40 N·m, 0.74 N·m, 2.19 N).
DEFAULT_EFFORT_LIMITS: tuple[float, float, float] = (4.0, 1.5, 5.0)
#: Reference errors normalizing r_error (rad, rad, m): about one step response of the paper.
E_REF: tuple[float, float, float] = (math.pi / 2.0, math.pi / 2.0, 0.1)
#: Weight of the effort penalty r_effort.
EFFORT_WEIGHT = 0.01
#: Reward for every step that does not end the episode: above the largest error plus effort
#: penalty (1.08 + 0.01), so that terminating early (leaving the travel) never pays.
ALIVE_BONUS = 1.1
#: Velocity bounds of the observation (rad/s, rad/s, m/s); faster states are clipped.
VELOCITY_BOUNDS: tuple[float, float, float] = (50.0, 50.0, 5.0)
#: Ranges of the randomized start (q1, q2, q3), at rest: rad, rad, m.
START_RANGE: tuple[tuple[float, float], ...] = ((0.0, math.pi / 2), (0.0, math.pi / 2), (0.01, 0.1))
#: Ranges of the randomized target (q1f, q2f, q3f): rad, rad, m.
TARGET_RANGE: tuple[tuple[float, float], ...] = (
    (math.pi / 6, math.pi / 2),
    (math.pi / 6, math.pi / 2),
    (0.02, 0.1),
)

OBS_DIM = 11
OBS_NAMES: tuple[str, ...] = (
    "cos_q1",
    "sin_q1",
    "cos_q2",
    "sin_q2",
    "q3",
    "dq1",
    "dq2",
    "dq3",
    "e1",
    "e2",
    "e3",
)
REWARD_TERMS: tuple[str, ...] = ("error", "band", "effort", "alive")

# ---- Array layouts ----

# S: episode memory of one row.
S_MODE, S_STEPS, S_RETURN, S_ACC = 0, 1, 2, 3
N_MEM = S_ACC + N_ACC

# Y: outputs of one step of one row. Y[:N_OUT] is the kernel's output row (integrate.O_*).
Y_U = N_OUT  # (3) commanded efforts added to the law: clipped action * scale
Y_ERR = Y_U + 3  # (3) errors e after the step: rad (wrapped), rad (wrapped), m
Y_R_ERROR = Y_ERR + 3
Y_R_BAND = Y_R_ERROR + 1
Y_R_EFFORT = Y_R_BAND + 1
Y_R_ALIVE = Y_R_EFFORT + 1
Y_REWARD = Y_R_ALIVE + 1
Y_STATUS = Y_REWARD + 1  # dynamics.STATUS_* code
Y_TERMINATED = Y_STATUS + 1  # 1.0 where the step ends the episode
N_Y = Y_TERMINATED + 1

# cfg: task constants shared by every row.
CFG_DT = 0
CFG_NSUB = 1
CFG_SCALE = 2  # (3) effort per unit action: N·m, N·m, N
CFG_BAND = 5  # (3) settling band b
CFG_LOGREF = 8  # (3) log(1 + e_ref / b)
CFG_EFFORT_W = 11
CFG_ALIVE = 12
CFG_OBS_LO = 13  # (OBS_DIM)
CFG_OBS_HI = CFG_OBS_LO + OBS_DIM  # (OBS_DIM)
N_CFG = CFG_OBS_HI + OBS_DIM

_TWO_PI = 2.0 * math.pi

_jit = nb.njit(cache=True, fastmath=False, error_model="numpy")


# ---- Python-level constructors ----


def observation_bounds(
    q3_min: float, q3_max: float
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """(low, high), float32 (OBS_DIM,), of the observation for a slider travel [q3_min, q3_max] m.

    cos/sin in [-1, 1]; q3 in the travel; speeds within ``VELOCITY_BOUNDS``; wrapped angular
    errors in [-pi, pi]; e3 within +-(q3_max - q3_min), since targets lie inside the travel.
    """
    travel = q3_max - q3_min
    vb = VELOCITY_BOUNDS
    high = np.array(
        [1, 1, 1, 1, q3_max, vb[0], vb[1], vb[2], math.pi, math.pi, travel], dtype=np.float32
    )
    low = -high
    low[4] = q3_min
    return low, high


def make_config(
    *,
    n_substeps: int,
    effort_scale: ArrayLike,
    alive_bonus: float = ALIVE_BONUS,
    obs_low: NDArray[np.float32],
    obs_high: NDArray[np.float32],
    dt: float = DT,
    band: ArrayLike = SETTLING_BAND,
    e_ref: ArrayLike = E_REF,
    effort_weight: float = EFFORT_WEIGHT,
) -> NDArray[np.float64]:
    """The ``cfg`` vector (N_CFG,) read by the compiled task functions.

    ``effort_scale`` (3,) is the effort per unit of normalized action (N·m, N·m, N); the obs
    bounds are the float32 bounds of the observation space (kept exactly in float64 here, so that
    clipping then casting to float32 stays inside them).
    """
    cfg = np.zeros(N_CFG)
    cfg[CFG_DT] = dt
    cfg[CFG_NSUB] = n_substeps
    cfg[CFG_SCALE : CFG_SCALE + 3] = np.asarray(effort_scale, dtype=np.float64)
    b = np.asarray(band, dtype=np.float64)
    cfg[CFG_BAND : CFG_BAND + 3] = b
    cfg[CFG_LOGREF : CFG_LOGREF + 3] = np.log1p(np.asarray(e_ref, dtype=np.float64) / b)
    cfg[CFG_EFFORT_W] = effort_weight
    cfg[CFG_ALIVE] = alive_bonus
    cfg[CFG_OBS_LO : CFG_OBS_LO + OBS_DIM] = obs_low.astype(np.float64)
    cfg[CFG_OBS_HI : CFG_OBS_HI + OBS_DIM] = obs_high.astype(np.float64)
    return cfg


def initial_conditions(
    rng: np.random.Generator, start: str, target: str
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(x0 (6,), target (3,)) for ``start`` / ``target`` in {"paper", "random"}.

    "paper": the paper's q(0) = (pi/6, pi/4, 0.01 m) at rest and target (pi/3, pi/3, 0.1 m).
    "random": uniform in ``START_RANGE`` (at rest) and ``TARGET_RANGE``. The generator is drawn
    from only for what is random, start first, so the paper's scenario consumes no randomness.
    """
    x0 = np.zeros(6)
    if start == "random":
        lo, hi = np.array(START_RANGE).T
        x0[:3] = rng.uniform(lo, hi)
    else:
        x0[:3] = PAPER_START
    if target == "random":
        lo, hi = np.array(TARGET_RANGE).T
        tgt = rng.uniform(lo, hi)
    else:
        tgt = np.array(PAPER_TARGET, dtype=np.float64)
    return x0, tgt


# ---- Compiled row functions (the single definitions) ----


@_jit
def wrap_angle(a):  # type: ignore[no-untyped-def]
    """a wrapped to [-pi, pi) (exactly a where it already lies there)."""
    if -math.pi <= a < math.pi:
        return a
    return a - _TWO_PI * math.floor((a + math.pi) / _TWO_PI)


@_jit
def errors_row(x, c, e):  # type: ignore[no-untyped-def]
    """e (3,) = (wrap(q1 - q1f), wrap(q2 - q2f), q3 - q3f) of state x (6,) and law row c."""
    e[0] = wrap_angle(x[0] - c[C_Q1F])
    e[1] = wrap_angle(x[1] - c[C_Q2F])
    e[2] = x[2] - c[C_Q3F]


@_jit
def _clip(v, lo, hi):  # type: ignore[no-untyped-def]
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@_jit
def observation_row(x, e, cfg, ob):  # type: ignore[no-untyped-def]
    """ob (OBS_DIM,) float32 from state x (6,) and errors e (3,), clipped into the bounds."""
    vals = (
        math.cos(x[0]),
        math.sin(x[0]),
        math.cos(x[1]),
        math.sin(x[1]),
        x[2],
        x[3],
        x[4],
        x[5],
        e[0],
        e[1],
        e[2],
    )
    for j in range(OBS_DIM):
        ob[j] = _clip(vals[j], cfg[CFG_OBS_LO + j], cfg[CFG_OBS_HI + j])


@_jit
def reward_row(e, a1, a2, a3, terminated, cfg, y):  # type: ignore[no-untyped-def]
    """Write the reward terms and the reward into y (N_Y,) for errors e and clipped action a."""
    s = 0.0
    inside = True
    for j in range(3):
        ae = abs(e[j])
        b = cfg[CFG_BAND + j]
        s += math.log1p(ae / b) / cfg[CFG_LOGREF + j]
        if not ae < b:
            inside = False
    r_error = -s / 3.0
    r_band = 1.0 if inside else 0.0
    r_effort = -cfg[CFG_EFFORT_W] * ((a1 * a1 + a2 * a2 + a3 * a3) / 3.0)
    r_alive = 0.0 if terminated else cfg[CFG_ALIVE]
    y[Y_R_ERROR] = r_error
    y[Y_R_BAND] = r_band
    y[Y_R_EFFORT] = r_effort
    y[Y_R_ALIVE] = r_alive
    y[Y_REWARD] = ((r_error + r_band) + r_effort) + r_alive


@_jit
def terminal(status):  # type: ignore[no-untyped-def]
    """The episode ends on any status but OK: out of travel or a physics failure."""
    return status != STATUS_OK


@_jit
def _step_row(p, c, x, s, a, y, ob, cfg):  # type: ignore[no-untyped-def]
    a1 = _clip(a[0], -1.0, 1.0)
    a2 = _clip(a[1], -1.0, 1.0)
    a3 = _clip(a[2], -1.0, 1.0)
    u = y[Y_U : Y_U + 3]
    u[0] = a1 * cfg[CFG_SCALE]
    u[1] = a2 * cfg[CFG_SCALE + 1]
    u[2] = a3 * cfg[CFG_SCALE + 2]
    mode, status = control_step(
        p, c, x, s[S_MODE], u, cfg[CFG_DT], int(cfg[CFG_NSUB]), y[:N_OUT], True
    )
    s[S_MODE] = mode
    e = y[Y_ERR : Y_ERR + 3]
    errors_row(x, c, e)
    observation_row(x, e, cfg, ob)
    done = terminal(status)
    reward_row(e, a1, a2, a3, done, cfg, y)
    y[Y_STATUS] = status
    y[Y_TERMINATED] = 1.0 if done else 0.0
    s[S_STEPS] += 1.0
    s[S_RETURN] += y[Y_REWARD]
    accumulate_row(s[S_ACC:], e, cfg[CFG_BAND : CFG_BAND + 3])


# ---- Compiled batch functions ----


@_jit
def step_batch(P, C, X, S, A, Y, obs, cfg):  # type: ignore[no-untyped-def]
    """One control period for every row. Returns -1, or the first row whose action is not finite.

    Non-finite actions are checked before anything is written: when a row index is returned,
    no array has changed.
    """
    n = X.shape[0]
    for i in range(n):
        for j in range(3):
            if not math.isfinite(A[i, j]):
                return i
    for i in range(n):
        _step_row(P[i], C[i], X[i], S[i], A[i], Y[i], obs[i], cfg)
    return -1


@_jit
def reset_batch(C, X, S, Y, obs, cfg):  # type: ignore[no-untyped-def]
    """Start an episode on every row from X and the targets in C.

    Keeps the friction mode ``S[:, S_MODE]`` (the caller sets it), clears the rest of S, folds the
    initial errors into the metric accumulator, writes them to ``Y[:, Y_ERR:]`` and the
    observation to ``obs``.
    """
    for i in range(X.shape[0]):
        for j in range(1, N_MEM):
            S[i, j] = 0.0
        e = Y[i, Y_ERR : Y_ERR + 3]
        errors_row(X[i], C[i], e)
        observation_row(X[i], e, cfg, obs[i])
        accumulate_row(S[i, S_ACC:], e, cfg[CFG_BAND : CFG_BAND + 3])


@_jit
def observation_batch(X, C, cfg, obs):  # type: ignore[no-untyped-def]
    """obs (n, OBS_DIM) float32 for states X (n, 6) and the targets in C."""
    e = np.empty(3)
    for i in range(X.shape[0]):
        errors_row(X[i], C[i], e)
        observation_row(X[i], e, cfg, obs[i])


@_jit
def reward_batch(X, C, A, status, cfg, Y):  # type: ignore[no-untyped-def]
    """Reward terms and reward into Y for states X, targets in C, actions A (clipped here) and
    kernel statuses ``status`` (n,) int."""
    for i in range(X.shape[0]):
        e = Y[i, Y_ERR : Y_ERR + 3]
        errors_row(X[i], C[i], e)
        reward_row(
            e,
            _clip(A[i, 0], -1.0, 1.0),
            _clip(A[i, 1], -1.0, 1.0),
            _clip(A[i, 2], -1.0, 1.0),
            terminal(status[i]),
            cfg,
            Y[i],
        )
