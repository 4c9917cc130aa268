r"""The settling task on the arm, as pure batch-first functions (Gymnasium's functional-env style).

Physics knows nothing of the task; this module knows nothing of Gymnasium. It defines, for a
batch of ``n`` arms (rows):

* the **initial state** and **target** (:func:`draw_initial`, drawn from a NumPy generator as
  the reset spec of :func:`make_reset_spec` says);
* the **observation** (:func:`observation_row`, :func:`observation_batch`), the **reward** and its
  named terms (:func:`reward_row`) and the **termination** rule (:func:`terminal`);
* the fused transition :func:`step_batch`: validate and clip the normalized actions, scale them to
  efforts, advance the kernel one control period (``integrate.control_step_trig``), then write the
  observation, the reward terms and the streaming episode metrics, all in one compiled call.

The single env (``env.py``) calls the batch functions with ``n = 1``; the vector env calls the same
row functions (``step_row``, ``step_row_from_block``, ``reset_row``, ``draw_initial_row``) from its
own compiled step, and ``observation_batch``.
Nothing here is written twice. The task's constants (control period, ranges, band, reward
constants) are :mod:`prismatic_arm.scenario`'s.

Arrays (float64 unless said), one row per arm:

* ``P`` (n, N_PARAMS) packed :class:`~prismatic_arm.params.ArmParams`;
* ``C`` (n, N_CONTROL) packed in-the-loop law (:func:`~prismatic_arm.law.pack_law`); its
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
from collections.abc import Collection
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm._jit import F4_2, F8, F8_2, entries, jit
from prismatic_arm._log1p import log1p
from prismatic_arm._sincos import sincos
from prismatic_arm.dynamics import C_Q1F, C_Q2F, C_Q3F, N_CONTROL, STATUS_OK, wrap_angle
from prismatic_arm.integrate import (
    B_C,
    B_MODE,
    B_OUT,
    B_STATUS,
    B_TRIG,
    B_U,
    B_X,
    E_ROWS,
    LANES,
    N_OUT,
    O_P_DEFINED,
    control_step_trig,
    fill_lane,
)
from prismatic_arm.metrics import N_ACC, accumulate_row
from prismatic_arm.params import N_PARAMS, P_IC3, P_M3, P_MU, P_MUS
from prismatic_arm.scenario import (
    ALIVE_BONUS,
    DT,
    E_REF,
    EFFORT_WEIGHT,
    PAPER_START,
    PAPER_TARGET,
    SETTLING_BAND,
    START_RANGE,
    TARGET_RANGE,
    VELOCITY_BOUNDS,
)
from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS as DEFAULT_EFFORT_LIMITS  # agents/

OBS_DIM = 11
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

# T: the task's rows of a block of lanes (after integrate's, E_ROWS), error_terms_block's.
T_ERR = E_ROWS  # (3) errors e of the lane's end state
T_R_ERROR = T_ERR + 3  # (1) the reward's error term
T_R_BAND = T_R_ERROR + 1  # (1) the reward's band term
T_ROWS = T_R_BAND + 1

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

# R: reset spec, what a reset draws and from where (make_reset_spec). The R_HOW_* entries and a
# reset's ``how`` codes say, for I_C3, the start state and the target, whether the reset draws
# it, writes the spec's fixed value, or keeps what the caller set (a reset option).
HOW_KEEP, HOW_FIXED, HOW_DRAW = 0.0, 1.0, 2.0
R_HOW_IC3, R_HOW_START, R_HOW_TARGET = 0, 1, 2
R_IC3 = 3  # fixed I_C3, kg·m²
R_IC3_LO, R_IC3_HI = 4, 5  # range of a drawn I_C3, kg·m²
R_X0 = 6  # (6) fixed start state
R_TGT = R_X0 + 6  # (3) fixed target
R_START_LO = R_TGT + 3  # (3) range of a drawn start (q1, q2, q3), at rest
R_START_HI = R_START_LO + 3
R_TARGET_LO = R_START_HI + 3  # (3) range of a drawn target
R_TARGET_HI = R_TARGET_LO + 3
# The arm's other drawn parameters (m3 kg, mu, mu_s): the reset's fourth ``how`` code, and the
# ranges they are drawn from (a fixed one as low = high).
R_HOW_ARM = R_TARGET_HI + 3
R_ARM_LO = R_HOW_ARM + 1  # (3)
R_ARM_HI = R_ARM_LO + 3  # (3)
N_RSPEC = R_ARM_HI + 3


# No reference counting (_nrt=False), as in integrate.py: the row functions only index and slice
# arrays they are given, and the refcount traffic of those slices cost as much as the task's own
# arithmetic. Nothing here allocates. Typed as Any for mypy.
_jit: Any = jit(fastmath=False, _nrt=False)
# Thin layers over the kernel, inlined by numba into their callers (see integrate.py: each
# compiled layer would optimize and generate the whole kernel again).
_jit_layer: Any = jit(fastmath=False, _nrt=False, inline="always")
# Inlined by LLVM where called: the functions that loops over lanes call (a call keeps a loop
# from being vectorized).
_jit_inline: Any = jit(fastmath=False, _nrt=False, forceinline=True)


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


def make_reset_spec(
    *,
    I_C3: float,
    I_C3_range: tuple[float, float] | None,
    start: str,
    target: str,
    arm_ranges: tuple[tuple[float, float], ...] | None = None,
) -> NDArray[np.float64]:
    """The reset spec ``R`` (N_RSPEC,) read by :func:`draw_initial_row`.

    ``I_C3`` [kg·m²] is used where ``I_C3_range`` (low, high) is None, else I_C3 is drawn from
    it; ``start`` / ``target`` in {"paper", "random"}: the paper's values, or uniform in
    ``START_RANGE`` (at rest) / ``TARGET_RANGE``; ``arm_ranges``: None, or the (low, high)
    ranges of m3 [kg], mu and mu_s drawn at every reset (low = high for a fixed one).
    """
    R = np.zeros(N_RSPEC)
    R[R_HOW_IC3] = HOW_FIXED if I_C3_range is None else HOW_DRAW
    R[R_HOW_START] = HOW_DRAW if start == "random" else HOW_FIXED
    R[R_HOW_TARGET] = HOW_DRAW if target == "random" else HOW_FIXED
    R[R_IC3] = I_C3
    if I_C3_range is not None:
        R[R_IC3_LO], R[R_IC3_HI] = I_C3_range
    R[R_X0 : R_X0 + 3] = PAPER_START
    R[R_TGT : R_TGT + 3] = PAPER_TARGET
    R[R_START_LO : R_START_LO + 3], R[R_START_HI : R_START_HI + 3] = np.array(START_RANGE).T
    R[R_TARGET_LO : R_TARGET_LO + 3], R[R_TARGET_HI : R_TARGET_HI + 3] = np.array(TARGET_RANGE).T
    R[R_HOW_ARM] = HOW_FIXED if arm_ranges is None else HOW_DRAW
    if arm_ranges is not None:
        R[R_ARM_LO : R_ARM_LO + 3], R[R_ARM_HI : R_ARM_HI + 3] = np.array(arm_ranges).T
    return R


def reset_how(R: NDArray[np.float64], options: Collection[str] = ()) -> NDArray[np.float64]:
    """The (4,) ``how`` codes of one reset for (I_C3, start, target, the arm's m3, mu, mu_s):
    the spec's, except ``HOW_KEEP`` for what ``options`` ("I_C3", "state", "target") set."""
    how = np.append(R[R_HOW_IC3 : R_HOW_TARGET + 1], R[R_HOW_ARM])
    for j, name in enumerate(("I_C3", "state", "target")):
        if name in options:
            how[j] = HOW_KEEP
    return how


def draw_count(how: NDArray[np.float64]) -> int:
    """Number of uniform draws a reset with these ``how`` codes consumes (I_C3: 1, start: 3,
    target: 3, arm: 3, each where drawn)."""
    drawn = [int(h == HOW_DRAW) for h in how]
    return drawn[0] + 3 * drawn[1] + 3 * drawn[2] + 3 * drawn[3]


def draw_initial(
    rng: np.random.Generator, R: NDArray[np.float64], how: NDArray[np.float64]
) -> tuple[float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(I_C3 kg·m², x0 (6,), target (3,), arm (3,): m3 kg, mu, mu_s) of one reset, drawn from
    ``rng`` as ``how`` says.

    Entries with ``HOW_KEEP`` come back as NaN (the caller sets them), and so does the arm
    where it is not drawn. The draws are ``rng.random(k)`` mapped to ``low + (high - low) u``,
    bit for bit what ``rng.uniform`` gives, in the order I_C3, start, target, arm; only what is
    random is drawn.
    """
    k = draw_count(how)
    u = rng.random(k) if k else _NO_DRAWS
    buf = np.full(N_PARAMS + N_CONTROL + 6, math.nan)  # p, c, x in one allocation
    entry.draw_initial_row(R, how, u, buf[:N_PARAMS], buf[N_PARAMS:-6], buf[-6:])
    c = N_PARAMS + C_Q1F
    arm = buf[[P_M3, P_MU, P_MUS]]
    return float(buf[P_IC3]), buf[-6:], buf[c : c + 3].copy(), arm


_NO_DRAWS = np.empty(0)


# ---- Compiled row functions (the single definitions) ----


@_jit
def draw_initial_row(R, how, u, p, c, x):  # type: ignore[no-untyped-def]
    """Initial conditions of one row into p (N_PARAMS,), c (N_CONTROL,) and x (6,).

    ``how`` (4,) codes for (I_C3, start, target, arm): ``HOW_DRAW`` maps the next uniforms of
    ``u`` to ``low + (high - low) u`` (numpy's ``uniform``), ``HOW_FIXED`` writes the spec's
    value (the arm's fixed m3, mu, mu_s are already in p), ``HOW_KEEP`` leaves what is there.
    Draws are consumed in the order I_C3, start, target, arm (m3, mu, mu_s); returns how many
    were.
    """
    j = 0
    if how[0] == HOW_DRAW:
        lo = R[R_IC3_LO]
        p[P_IC3] = lo + (R[R_IC3_HI] - lo) * u[j]
        j += 1
    elif how[0] == HOW_FIXED:
        p[P_IC3] = R[R_IC3]
    if how[1] == HOW_DRAW:
        for m in range(3):
            lo = R[R_START_LO + m]
            x[m] = lo + (R[R_START_HI + m] - lo) * u[j]
            x[3 + m] = 0.0
            j += 1
    elif how[1] == HOW_FIXED:
        for m in range(6):
            x[m] = R[R_X0 + m]
    if how[2] == HOW_DRAW:
        for m in range(3):
            lo = R[R_TARGET_LO + m]
            c[C_Q1F + m] = lo + (R[R_TARGET_HI + m] - lo) * u[j]
            j += 1
    elif how[2] == HOW_FIXED:
        for m in range(3):
            c[C_Q1F + m] = R[R_TGT + m]
    if how[3] == HOW_DRAW:
        p[P_M3] = R[R_ARM_LO] + (R[R_ARM_HI] - R[R_ARM_LO]) * u[j]
        p[P_MU] = R[R_ARM_LO + 1] + (R[R_ARM_HI + 1] - R[R_ARM_LO + 1]) * u[j + 1]
        p[P_MUS] = R[R_ARM_LO + 2] + (R[R_ARM_HI + 2] - R[R_ARM_LO + 2]) * u[j + 2]
        j += 3
    return j


@_jit_inline
def errors(q1, q2, q3, t1, t2, t3):  # type: ignore[no-untyped-def]
    """(wrap(q1 - t1), wrap(q2 - t2), q3 - t3): the errors of (q1, q2, q3) from the target."""
    return wrap_angle(q1 - t1), wrap_angle(q2 - t2), q3 - t3


@_jit
def errors_row(x, c, e):  # type: ignore[no-untyped-def]
    """e (3,) = (wrap(q1 - q1f), wrap(q2 - q2f), q3 - q3f) of state x (6,) and law row c."""
    e[0], e[1], e[2] = errors(x[0], x[1], x[2], c[C_Q1F], c[C_Q2F], c[C_Q3F])


@_jit_inline
def error_terms(e1, e2, e3, cfg):  # type: ignore[no-untyped-def]
    """The reward's error and band terms (r_error, r_band) of the errors (e1, e2, e3)."""
    s = 0.0
    inside = True
    for j, ej in enumerate((e1, e2, e3)):
        ae = abs(ej)
        b = cfg[CFG_BAND + j]
        s += log1p(ae / b) / cfg[CFG_LOGREF + j]
        inside = inside & (ae < b)
    return -s / 3.0, 1.0 if inside else 0.0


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
    s1, c1 = sincos(x[0])
    s2, c2 = sincos(x[1])
    observation_row_trig(c1, s1, c2, s2, x, e, cfg, ob)


@_jit
def observation_row_trig(c1, s1, c2, s2, x, e, cfg, ob):  # type: ignore[no-untyped-def]
    """:func:`observation_row` given (cos q1, sin q1, cos q2, sin q2) of x."""
    vals = (c1, s1, c2, s2, x[2], x[3], x[4], x[5], e[0], e[1], e[2])
    for j in range(OBS_DIM):
        ob[j] = _clip(vals[j], cfg[CFG_OBS_LO + j], cfg[CFG_OBS_HI + j])


@_jit
def reward_row(r_error, r_band, a1, a2, a3, terminated, cfg, y):  # type: ignore[no-untyped-def]
    """Write the reward terms and the reward into y (N_Y,), given the error and band terms
    (:func:`error_terms`) and the clipped action a."""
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


@_jit_layer
def step_row(p, c, x, s, a, y, ob, cfg):  # type: ignore[no-untyped-def]
    """One control period of one row (the transition of :func:`step_batch`); a (3,) finite."""
    a1, a2, a3, u1, u2, u3 = efforts_row(a, cfg)
    u = y[Y_U : Y_U + 3]
    u[0] = u1
    u[1] = u2
    u[2] = u3
    mode, status, c1, s1, c2, s2 = control_step_trig(
        p, c, x, s[S_MODE], u, cfg[CFG_DT], int(cfg[CFG_NSUB]), y[:N_OUT], True
    )
    e1, e2, e3 = errors(x[0], x[1], x[2], c[C_Q1F], c[C_Q2F], c[C_Q3F])
    r_error, r_band = error_terms(e1, e2, e3, cfg)
    terms = (e1, e2, e3, r_error, r_band)
    _finish_row(x, s, (a1, a2, a3), mode, status, (c1, s1, c2, s2), terms, y, ob, cfg)


@_jit
def efforts_row(a, cfg):  # type: ignore[no-untyped-def]
    """The clipped action (a1, a2, a3) and the efforts (u1, u2, u3) it commands."""
    a1 = _clip(a[0], -1.0, 1.0)
    a2 = _clip(a[1], -1.0, 1.0)
    a3 = _clip(a[2], -1.0, 1.0)
    return a1, a2, a3, a1 * cfg[CFG_SCALE], a2 * cfg[CFG_SCALE + 1], a3 * cfg[CFG_SCALE + 2]


@_jit
def fill_block_row(B, lane, p, c, x, s, a, cfg):  # type: ignore[no-untyped-def]
    """Put one row (params, law, state, mode, efforts of action a) into lane ``lane`` of B."""
    _a1, _a2, _a3, u1, u2, u3 = efforts_row(a, cfg)
    fill_lane(B, lane, p, c, x, s[S_MODE], u1, u2, u3)


@_jit
def error_terms_block(B, cfg):  # type: ignore[no-untyped-def]
    """The errors and the reward's error and band terms of every lane's state in B (a block
    stepped by ``integrate.speculate_block`` or ``locate_block``), into its task rows T_*: the
    task's part that runs in vector lanes (its logarithms are most of the task's work)."""
    L = LANES
    for i in range(L):
        e1, e2, e3 = errors(
            B[B_X * L + i], B[(B_X + 1) * L + i], B[(B_X + 2) * L + i],
            B[(B_C + C_Q1F) * L + i], B[(B_C + C_Q2F) * L + i], B[(B_C + C_Q3F) * L + i],
        )  # fmt: skip
        r_error, r_band = error_terms(e1, e2, e3, cfg)
        B[T_ERR * L + i] = e1
        B[(T_ERR + 1) * L + i] = e2
        B[(T_ERR + 2) * L + i] = e3
        B[T_R_ERROR * L + i] = r_error
        B[T_R_BAND * L + i] = r_band


@_jit
def block_outputs(Y, b0, count, B):  # type: ignore[no-untyped-def]
    """The kernel outputs and efforts (``y[:Y_ERR]``) of lanes 0..count-1 of a stepped block B
    into rows b0..b0+count-1 of Y (n, N_Y), a column-major view (each output's rows contiguous,
    as the vector env's output block is): one contiguous copy per output, in place of a strided
    store per row and output. A lane that is not valid gets its row written again by the step
    that takes it (:func:`step_row` or :func:`step_row_from_block`)."""
    L = LANES
    for j in range(N_OUT):
        for lane in range(count):
            Y[b0 + lane, j] = B[(B_OUT + j) * L + lane]
    for j in range(3):
        for lane in range(count):
            Y[b0 + lane, Y_U + j] = B[(B_U + j) * L + lane]


@_jit_layer
def step_row_from_block(x, s, a, y, ob, cfg, B, lane, copied):  # type: ignore[no-untyped-def]
    """:func:`step_row` for a row whose control period a vectorized block step
    (``integrate.speculate_block`` or ``locate_block``, then :func:`error_terms_block`) has
    stepped: lane ``lane`` of B is valid. ``copied``: its outputs and efforts are already in y
    (:func:`block_outputs`)."""
    L = LANES
    a1, a2, a3, u1, u2, u3 = efforts_row(a, cfg)
    for j in range(6):
        x[j] = B[(B_X + j) * L + lane]
    if not copied:
        y[Y_U] = u1
        y[Y_U + 1] = u2
        y[Y_U + 2] = u3
        for j in range(N_OUT):
            y[j] = B[(B_OUT + j) * L + lane]
    c1 = B[B_TRIG * L + lane]
    s1 = B[(B_TRIG + 1) * L + lane]
    c2 = B[(B_TRIG + 2) * L + lane]
    s2 = B[(B_TRIG + 3) * L + lane]
    status = int(B[B_STATUS * L + lane])
    trig = (c1, s1, c2, s2)
    terms = (
        B[T_ERR * L + lane], B[(T_ERR + 1) * L + lane], B[(T_ERR + 2) * L + lane],
        B[T_R_ERROR * L + lane], B[T_R_BAND * L + lane],
    )  # fmt: skip
    _finish_row(x, s, (a1, a2, a3), B[B_MODE * L + lane], status, trig, terms, y, ob, cfg)


@_jit
def _finish_row(x, s, a, mode, status, trig, terms, y, ob, cfg):  # type: ignore[no-untyped-def]
    """The task's part of a step, after the physics: observation, reward, metrics; a is the
    clipped action (a1, a2, a3), trig (cos q1, sin q1, cos q2, sin q2) of the new state, terms
    its errors and the reward's error and band terms (e1, e2, e3, r_error, r_band)."""
    a1, a2, a3 = a
    c1, s1, c2, s2 = trig
    e1, e2, e3, r_error, r_band = terms
    s[S_MODE] = mode
    e = y[Y_ERR : Y_ERR + 3]
    e[0] = e1
    e[1] = e2
    e[2] = e3
    observation_row_trig(c1, s1, c2, s2, x, e, cfg, ob)
    done = terminal(status)
    reward_row(r_error, r_band, a1, a2, a3, done, cfg, y)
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
        step_row(P[i], C[i], X[i], S[i], A[i], Y[i], obs[i], cfg)
    return -1


@_jit
def zero_undefined_outputs(y):  # type: ignore[no-untyped-def]
    """Replace by 0 the NaN kernel outputs of a step's row y (N_Y,) that has an undefined value
    (``y[O_P_DEFINED] != 1``), in place.

    The kernel writes NaN where a value is undefined (p where |N| <= 1e-12 N, every output of a
    step it undid); infos carry 0 there instead, with ``p_defined`` False and the status saying
    why, so that no library that rejects NaN in its buffers (Tianshou) stops on them. The one
    definition for the single env (on its info's copy of the row) and the vector env (in its
    compiled step).
    """
    if y[O_P_DEFINED] != 1.0:
        for j in range(Y_U):
            y[j] = 0.0 if math.isnan(y[j]) else y[j]


@_jit
def reset_row(c, x, s, e, ob, cfg):  # type: ignore[no-untyped-def]
    """Start an episode on one row from state x (6,) and the target in c: keeps the friction mode
    ``s[S_MODE]`` (the caller sets it), clears the rest of s, writes the initial errors to e (3,)
    and folds them into the metric accumulator, and writes the observation to ob."""
    for j in range(1, N_MEM):
        s[j] = 0.0
    errors_row(x, c, e)
    observation_row(x, e, cfg, ob)
    accumulate_row(s[S_ACC:], e, cfg[CFG_BAND : CFG_BAND + 3])


@_jit
def reset_batch(C, X, S, Y, obs, cfg):  # type: ignore[no-untyped-def]
    """Start an episode on every row from X and the targets in C (:func:`reset_row`); the initial
    errors go to ``Y[:, Y_ERR:]``, the observation to ``obs``."""
    for i in range(X.shape[0]):
        reset_row(C[i], X[i], S[i], Y[i, Y_ERR : Y_ERR + 3], obs[i], cfg)


@_jit
def observation_batch(X, C, cfg, obs, e):  # type: ignore[no-untyped-def]
    """obs (n, OBS_DIM) float32 for states X (n, 6) and the targets in C; e (3,) is scratch."""
    for i in range(X.shape[0]):
        errors_row(X[i], C[i], e)
        observation_row(X[i], e, cfg, obs[i])


#: The functions Python calls: compiled at install where current, else on first use
#: (:func:`prismatic_arm._jit.entries`).
entry = entries(
    globals(),
    step_batch=f"int64({F8_2}, {F8_2}, {F8_2}, {F8_2}, {F8_2}, {F8_2}, {F4_2}, {F8})",
    reset_batch=f"void({F8_2}, {F8_2}, {F8_2}, {F8_2}, {F4_2}, {F8})",
    draw_initial_row=f"int64({F8}, {F8}, {F8}, {F8}, {F8}, {F8})",
    observation_batch=f"void({F8_2}, {F8_2}, {F8}, {F4_2}, {F8})",
    zero_undefined_outputs=f"void({F8})",
)
