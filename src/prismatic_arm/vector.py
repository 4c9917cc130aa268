"""``PrismaticArmVectorEnv``: N arms stepped by compiled code, on the single env's kernel: one
call a step, or with ``num_threads`` > 1 one GIL-free call per chunk of at least
``MIN_CHUNK_ROWS`` rows, on Python threads.

A native Gymnasium :class:`~gymnasium.vector.VectorEnv`. It holds one row per sub-env in the
batch-first arrays of :mod:`prismatic_arm.task` and advances all rows with the same compiled row
functions the single env calls with ``n = 1`` (``task.step_row``, ``task.reset_row``,
``task.draw_initial_row``):
there is no second copy of the physics, the task or the reset draws. Autoresets, step counting
and truncation run inside the same compiled call, so a step does no per-row Python work.

Rows are stepped in blocks of ``integrate.LANES``: a block's rows first go through
``integrate.speculate_block``, a loop over lanes that LLVM vectorizes and that runs the same
kernel functions on the assumption that the control period holds no stick/slip event; the rows
where that fails (about one in six under uniform random efforts: the valid share in
``results/speed.md``) are set aside with the period's first RK4 step and go in full blocks
through ``integrate.locate_block``, which locates one event in vector lanes as the scalar stepper
does; the few it cannot take are stepped by the scalar ``task.step_row``. All three give the
same bits, so the choice never shows in the results. The rows of a block with fewer than
``MIN_BLOCK_ROWS`` stepping rows take the scalar path alone.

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
from concurrent.futures import ThreadPoolExecutor
from typing import Any, NamedTuple

import gymnasium
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from prismatic_arm import integrate, metrics, task
from prismatic_arm._jit import B1, F4_2, F8, F8_2, F8_2A, I8, entries, jit
from prismatic_arm.dynamics import C_Q1F, C_Q3F, STATUS_OK, initial_mode
from prismatic_arm.env import (
    INFO_KEYS,
    STATUS_CODES,
    PrismaticArmEnv,
    check_action,
    check_reset_options,
    draw_arm,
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
from prismatic_arm.params import FRIC_COULOMB, P_FRIC, P_IC3
from prismatic_arm.scenario import DT, MAX_EPISODE_STEPS
from prismatic_arm.settings import EnvSettings, check_integer, with_settings_signature
from prismatic_arm.variants import ENTRY_POINT

AUTORESET_MODES: dict[str, AutoresetMode] = {
    "next_step": AutoresetMode.NEXT_STEP,
    "same_step": AutoresetMode.SAME_STEP,
    "disabled": AutoresetMode.DISABLED,
}

#: Resets' worth of uniform draws fetched at once from a sub-env's generator. Each fetch is a
#: Python call per sub-env, and under uniform random efforts an episode ends within a few dozen
#: steps: with few resets' worth per fetch the fetches would take a good part of a step. 64 cost
#: 6 x 8 x 48 = 2304 more bytes per env kept than 16.
DRAW_BLOCK = 64

_E = task.Y_ERR
_T = task.Y_R_ERROR

#: A block of rows goes through the vectorized speculative step when at least this many of its
#: rows step; fewer, and the scalar path is cheaper than a block of integrate.LANES lanes
#: (a quarter of the lanes: a block step costs about as much as a third of its lanes stepped
#: one by one, the ratio of the block step's and the scalar kernel's times per row that
#: ``benchmarks/speed.py`` measures).
MIN_BLOCK_ROWS = 8

# No reference counting (as in integrate.py and task.py): nothing compiled here allocates.
_jit: Any = jit(fastmath=False, _nrt=False)
# The per-row step, inlined by numba into _rows: a compiled layer of its own would optimize and
# generate the whole kernel once more (see integrate.py).
_jit_layer: Any = jit(fastmath=False, _nrt=False, inline="always")


# ---- Compiled batch functions ----
#
# Their arguments travel in three named bundles, so that no call passes two dozen arrays of the
# same types by position: the rows' arm (P, C, X, S), what a reset draws from, and how the rows'
# episodes end. Numba compiles a NamedTuple of arrays into a plain struct: no cost per access.
# From Python the entry points (_reset_rows, _step_chunk) take the bundles as
# plain tuples and name them again inside: numba's dispatcher types a NamedTuple argument in
# Python, at a cost per bundle and call that weighs on small steps, and a plain tuple in C.


class Arm(NamedTuple):
    """The rows' packed parameters P (n, N_PARAMS), laws C (n, N_CONTROL), states X (n, 6) and
    task states S (n, N_S): every array a step reads and updates per row."""

    P: NDArray[np.float64]
    C: NDArray[np.float64]
    X: NDArray[np.float64]
    S: NDArray[np.float64]


class Resets(NamedTuple):
    """What a reset draws from: the task config, the reset spec R and ``how``, the pre-drawn
    uniforms U (n, k) with each row's read position ``ptr``, the initial friction mode, and
    ``low_at``: a row whose ``ptr`` passes it has fewer draws left than one reset takes."""

    cfg: NDArray[np.float64]
    R: NDArray[np.float64]
    how: NDArray[np.float64]
    U: NDArray[np.float64]
    ptr: NDArray[np.int64]
    mode0: float
    low_at: int


class Ends(NamedTuple):
    """How the rows' episodes end: the autoreset mode and time limit in, ``pending`` (a row ended
    on the previous step, reset on this one) in and out, the step's flags, final observations
    and errors (same-step autoreset) and episode metrics out; for the infos, each row's I_C3
    and target after the step, ``ended`` (terminated or truncated), ``p_defined``, ``stuck``
    and ``status`` (int8) of its outputs; ``low`` (its draws ran low: refill them) and, per
    chunk of rows, ``counts`` (rows reset, rows ended, rows low)."""

    same_step: bool
    max_steps: int
    pending: NDArray[np.bool_]
    term: NDArray[np.bool_]
    trunc: NDArray[np.bool_]
    reset_now: NDArray[np.bool_]
    final_obs: NDArray[np.float32]
    final_err: NDArray[np.float64]
    m_over: NDArray[np.float64]
    m_settle: NDArray[np.float64]
    m_ret: NDArray[np.float64]
    m_len: NDArray[np.int64]
    ic3: NDArray[np.float64]
    target: NDArray[np.float64]
    ended: NDArray[np.bool_]
    p_defined: NDArray[np.bool_]
    stuck: NDArray[np.bool_]
    status: NDArray[np.int8]
    low: NDArray[np.bool_]
    counts: NDArray[np.int64]


@_jit
def _reset_one(i, arm, resets, e, obs, mode0):  # type: ignore[no-untyped-def]
    """Start an episode on row i: draw (or set) its initial conditions, then ``task.reset_row``;
    its initial errors go to ``e`` (3,)."""
    P, C, X, S = arm
    ptr = resets.ptr
    ptr[i] += task.draw_initial_row(resets.R, resets.how, resets.U[i, ptr[i] :], P[i], C[i], X[i])
    S[i, task.S_MODE] = mode0
    task.reset_row(C[i], X[i], S[i], e, obs[i], resets.cfg)


@_jit
def _reset_rows(rows, arm, resets, Y, obs, modes):  # type: ignore[no-untyped-def]
    """Reset the given rows (int array); ``modes`` (len(rows),) their friction modes. ``arm``
    and ``resets`` come as plain tuples (see above)."""
    arm, resets = Arm(*arm), Resets(*resets)
    for k in range(rows.shape[0]):
        i = rows[k]
        _reset_one(i, arm, resets, Y[i, task.Y_ERR : task.Y_ERR + 3], obs, modes[k])


@_jit
def _reset_outputs_row(P, S, y):  # type: ignore[no-untyped-def]
    """The outputs y (N_Y,) of a row reset in this step, whose parameters P (N_PARAMS,) and task
    state S (N_MEM,) are its new episode's: no kernel outputs and no commanded efforts, reward
    terms 0, status ok, ``stuck`` as the friction mode the episode starts in. The reward (of a
    same-step autoreset's final step) and the errors are left as they are."""
    for j in range(task.Y_ERR):
        y[j] = 0.0
    stuck = (S[task.S_MODE] == 0.0) & (P[P_FRIC] == FRIC_COULOMB)
    y[O_STUCK] = 1.0 if stuck else 0.0
    for j in range(_T, _T + len(task.REWARD_TERMS)):
        y[j] = 0.0
    y[task.Y_STATUS] = STATUS_OK


@_jit
def _reset_outputs(rows, P, S, Y):  # type: ignore[no-untyped-def]
    """:func:`_reset_outputs_row` of the given rows (int array) of Y (n, N_Y)."""
    for k in range(rows.shape[0]):
        i = rows[k]
        _reset_outputs_row(P[i], S[i], Y[i])


@_jit
def _info_kinds_row(i, y, p_defined, stuck, status):  # type: ignore[no-untyped-def]
    """The infos' boolean and integer values of row i's outputs y (N_Y,): p_defined, stuck,
    status (int8)."""
    p_defined[i] = y[O_P_DEFINED] != 0.0
    stuck[i] = y[O_STUCK] != 0.0
    status[i] = np.int8(y[task.Y_STATUS])


@_jit
def _info_kinds(Y, p_defined, stuck, status):  # type: ignore[no-untyped-def]
    """:func:`_info_kinds_row` of every row of Y (n, N_Y)."""
    for i in range(Y.shape[0]):
        _info_kinds_row(i, Y[i], p_defined, stuck, status)


@_jit
def _row_infos(i, P, C, y, resets, ends):  # type: ignore[no-untyped-def]
    """Row i's values for the infos after its step (I_C3, target, ended and the kinds of its
    outputs y), and whether its draws ran low."""
    ends.ic3[i] = P[i, P_IC3]
    for j in range(3):
        ends.target[i, j] = C[i, C_Q1F + j]
    ends.ended[i] = ends.term[i] | ends.trunc[i]
    _info_kinds_row(i, y, ends.p_defined, ends.stuck, ends.status)
    ends.low[i] = resets.ptr[i] > resets.low_at


@_jit_layer
def _row(i, arm, resets, A, Y, obs, ends, B, lane, copied):  # type: ignore[no-untyped-def]
    """One step of row i (its action A[i], outputs Y[i], observation obs[i]), from lane ``lane``
    of the block B where the vectorized step could take it, else by the scalar path; ``copied``:
    B's outputs are already in Y (``task.block_outputs``)."""
    P, C, X, S = arm
    y = Y[i]
    e = y[task.Y_ERR : task.Y_ERR + 3]
    if ends.pending[i] and not ends.same_step:
        # Next-step autoreset: this row ended on the previous step; its action is ignored.
        _reset_one(i, arm, resets, e, obs, resets.mode0)
        _reset_outputs_row(P[i], S[i], y)
        y[task.Y_REWARD] = 0.0
        y[task.Y_TERMINATED] = 0.0
        ends.pending[i] = False
        ends.term[i] = False
        ends.trunc[i] = False
        ends.reset_now[i] = True
        _row_infos(i, P, C, y, resets, ends)
        return
    if B[integrate.B_VALID * integrate.LANES + lane] == 1.0:
        task.step_row_from_block(X[i], S[i], A[i], y, obs[i], resets.cfg, B, lane, copied)
    else:
        task.step_row(P[i], C[i], X[i], S[i], A[i], y, obs[i], resets.cfg)
    task.zero_undefined_outputs(y)
    s = S[i]
    done = y[task.Y_TERMINATED] != 0.0
    # The time limit, as gymnasium's TimeLimit counts it (truncated also on a terminating step).
    late = s[task.S_STEPS] >= ends.max_steps
    ends.term[i] = done
    ends.trunc[i] = late
    ends.reset_now[i] = False
    if done or late:
        metrics.finalize(s[task.S_ACC :], resets.cfg[task.CFG_DT], ends.m_over[i], ends.m_settle[i])
        ends.m_ret[i] = s[task.S_RETURN]
        ends.m_len[i] = int(s[task.S_STEPS])
        if ends.same_step:
            for j in range(task.OBS_DIM):
                ends.final_obs[i, j] = obs[i, j]
            for j in range(3):
                ends.final_err[i, j] = y[task.Y_ERR + j]
            _reset_one(i, arm, resets, e, obs, resets.mode0)
            ends.reset_now[i] = True
        else:
            ends.pending[i] = True
    _row_infos(i, P, C, y, resets, ends)


@_jit
def _rows(lo, hi, arm, resets, A, Y, obs, ends, BB, chunk):  # type: ignore[no-untyped-def]
    """Rows lo..hi-1, in blocks of integrate.LANES, in scratch BB[chunk] (:func:`scratch`).

    A block's rows that step go through the vectorized speculative step first
    (``integrate.speculate_block``, in the block's lanes of the scratch). The rows it could not
    step (an event inside the period, about one in six under uniform random efforts) are set
    aside, with the period's first RK4 step the block step took, into the lanes of one of two
    locate blocks; each time one is full, it goes through ``integrate.locate_block``, which
    steps a period with one located event in vector lanes, and so does the last, partial one
    if it holds at least MIN_BLOCK_ROWS rows. Only the rows neither could step take the scalar
    path, as do all the rows of a block of fewer than MIN_BLOCK_ROWS stepping rows. Rows are
    independent (each its own state, draws and outputs), so the order changes no result.
    One loop over these units of work calls the row step, so that numba compiles it once.
    """
    P, C, X, S = arm
    cfg = resets.cfg
    pending = ends.pending
    same_step = ends.same_step
    L = integrate.LANES
    R = task.T_ROWS * L
    B = BB[chunk, :R]
    ids = BB[chunk, 3 * R :]  # the rows in the locate blocks' lanes, as float64 (exact)
    dt = cfg[task.CFG_DT]
    n_sub = int(cfg[task.CFG_NSUB])
    n_blocks = (hi - lo + L - 1) // L
    unit = 0
    cur = 0  # the locate block being filled,
    fill = 0  # its lanes in use,
    ready = -1  # and a full one to step, or -1
    while True:
        speculated = False
        b0 = 0
        q = -1
        count = 0
        if ready < 0 and unit >= n_blocks and fill > 0:
            # The last locate block, partial: padded and stepped as a full one, or with too few
            # rows for a block of LANES lanes, left to the scalar path (it is cheaper then).
            q = cur
            Bu = BB[chunk, (1 + q) * R : (2 + q) * R]
            count = fill
            fill = 0
            if count >= MIN_BLOCK_ROWS:
                for lane in range(count, L):
                    integrate.copy_lane(Bu, 0, lane)
                ready = q
            else:
                for lane in range(L):
                    Bu[integrate.B_VALID * L + lane] = 0.0
        if ready >= 0:
            # (One call of the locate block: numba and LLVM compile a call site each.)
            q = ready
            Bu = BB[chunk, (1 + q) * R : (2 + q) * R]
            integrate.locate_block(Bu, dt, n_sub)
            task.error_terms_block(Bu, cfg)
            count = L if count == 0 else count
            ready = -1
        elif q < 0 and unit < n_blocks:
            b0 = lo + unit * L
            count = min(b0 + L, hi) - b0
            stepping = 0
            for i in range(b0, b0 + count):
                if same_step or not pending[i]:
                    stepping += 1
            first = -1
            for lane in range(L):
                B[integrate.B_VALID * L + lane] = 0.0
            if stepping >= MIN_BLOCK_ROWS:
                for i in range(b0, b0 + count):
                    if same_step or not pending[i]:
                        task.fill_block_row(B, i - b0, P[i], C[i], X[i], S[i], A[i], cfg)
                        if first < 0:
                            first = i - b0
                for lane in range(L):
                    if B[integrate.B_VALID * L + lane] != 1.0:
                        integrate.copy_lane(B, first, lane)
                integrate.speculate_block(B, dt, n_sub)
                task.error_terms_block(B, cfg)
                task.block_outputs(Y, b0, count, B)
                speculated = n_sub == 1
            Bu = B
            unit += 1
        elif q < 0:
            break
        for lane in range(count):
            if q >= 0:
                i = int(ids[q * L + lane])
            else:
                i = b0 + lane
                if speculated and B[integrate.B_VALID * L + lane] != 1.0:
                    if same_step or not pending[i]:
                        # Set aside, with the block step's first RK4 step, for a locate block.
                        Q = BB[chunk, (1 + cur) * R : (2 + cur) * R]
                        task.fill_block_row(Q, fill, P[i], C[i], X[i], S[i], A[i], cfg)
                        integrate.take_first_step(Q, fill, B, lane)
                        ids[cur * L + fill] = i
                        fill += 1
                        if fill == L:
                            # (A block fills at most one: the other has room for the rest.)
                            ready = cur
                            cur = 1 - cur
                            fill = 0
                        continue
            _row(i, arm, resets, A, Y, obs, ends, Bu, lane, q < 0)
    n_reset = 0
    n_ended = 0
    n_low = 0
    for i in range(lo, hi):
        n_reset += ends.reset_now[i]
        n_ended += ends.ended[i]
        n_low += ends.low[i]
    ends.counts[chunk, 0] = n_reset
    ends.counts[chunk, 1] = n_ended
    ends.counts[chunk, 2] = n_low


#: Padding of each row of :func:`output_block`, float64s: one cache line.
OUTPUT_PAD = 8


def output_block(rows: int, n: int) -> NDArray[np.float64]:
    """A fresh (rows, n) float64 array for a step's outputs, each row (one output of the n rows)
    contiguous, rows OUTPUT_PAD apart beyond n. Unpadded, at n a power of two the rows lie a
    multiple of 4 KiB apart, so the step's stores of one row's outputs all fall in one set of
    the L1 cache, which the padding avoids."""
    return np.empty((rows, n + OUTPUT_PAD))[:, :n]


def scratch(n_chunks: int = 1) -> NDArray[np.float64]:
    """The step's scratch for ``n_chunks`` chunks of rows: per chunk, the lanes of a speculative
    block and of two locate blocks (``task.T_ROWS`` rows of ``integrate.LANES`` each), and the
    rows in the locate blocks' lanes (:func:`_rows`)."""
    n = task.T_ROWS * integrate.LANES
    return np.zeros((n_chunks, 3 * n + 2 * integrate.LANES))


#: Fewest rows for a chunk of the threaded step: below it, handing a chunk to a thread costs
#: more than it saves (``benchmarks/speed.py``'s 2-thread column shows where a second thread
#: gains).
MIN_CHUNK_ROWS = 256


def _chunks(n: int, k: int) -> list[tuple[int, int]]:
    """Rows 0..n-1 in at most k contiguous chunks of whole blocks of LANES rows and at least
    MIN_CHUNK_ROWS rows, one per thread of the threaded step (a block is never split: its rows
    are stepped together)."""
    n_blocks = (n + integrate.LANES - 1) // integrate.LANES
    k = max(1, min(k, n // MIN_CHUNK_ROWS))
    bounds = [min(n, ((c * n_blocks) // k) * integrate.LANES) for c in range(k + 1)]
    return [(bounds[c], bounds[c + 1]) for c in range(k)]


@_jit
def _first_bad_action(A, pending, same_step):  # type: ignore[no-untyped-def]
    """The first row that steps whose action is not finite, or -1."""
    for i in range(A.shape[0]):
        if same_step or not pending[i]:
            for j in range(3):
                if not math.isfinite(A[i, j]):
                    return i
    return -1


@jit(fastmath=False, _nrt=False, nogil=True)
def _step_chunk(lo, hi, arm, resets, A, Y, obs, ends, BB, chunk):  # type: ignore[no-untyped-def]
    """Rows lo..hi-1 of a step, in scratch BB[chunk], without the GIL (the actions already
    checked by :func:`_first_bad_action`): the whole step with one thread (rows 0..n-1, chunk
    0), or one thread's share of the threaded step. Each chunk's rows and scratch are its own,
    and the code holds no reference counts, so threads share nothing they write.

    It is the only compiled step: a second entry point for the one-thread step (as there was)
    compiled the whole kernel once more, at install and on first use (numba optimizes each
    entry point with everything it calls), for one call a step less."""
    _rows(lo, hi, Arm(*arm), Resets(*resets), A, Y, obs, Ends(*ends), BB, chunk)


_ARM = f"UniTuple({F8_2}, 4)"
_RESETS = f"Tuple(({F8}, {F8}, {F8}, {F8_2}, {I8}, float64, int64))"
_ENDS = (
    f"Tuple((boolean, int64, {B1}, {B1}, {B1}, {B1}, {F4_2}, {F8_2}, {F8_2A}, {F8_2A}, {F8}, {I8}, "
    f"{F8}, {F8_2A}, {B1}, {B1}, {B1}, int8[::1], {B1}, int64[:, ::1]))"
)
#: The functions Python calls: compiled at install where current, else on first use
#: (:func:`prismatic_arm._jit.entries`).
entry = entries(
    globals(),
    _reset_rows=f"void({I8}, {_ARM}, {_RESETS}, {F8_2A}, {F4_2}, {F8})",
    _first_bad_action=f"int64({F8_2}, {B1}, boolean)",
    _reset_outputs=f"void({I8}, {F8_2}, {F8_2}, {F8_2A})",
    _info_kinds=f"void({F8_2A}, {B1}, {B1}, int8[::1])",
    _step_chunk=(
        f"void(int64, int64, {_ARM}, {_RESETS}, {F8_2}, {F8_2A}, {F4_2}, {_ENDS}, {F8_2}, int64)"
    ),
)


# ---- The vector env ----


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
    shared. `set_attr` sets an attribute of the user's own, one value for every sub-env.

    ## Seeding

    `reset(seed=s)` seeds sub-env `i` with `s + i` (a list of N seeds or None is accepted too);
    sub-env `i` then draws exactly what the single env reset with seed `s + i` draws (start and
    target by default; `start="paper", target="paper"` draws nothing).

    ## Reset options

    `"state"` ((6,) or (N, 6)), `"target"` ((3,) or (N, 3)), `"I_C3"` (number or (N,)): as for the
    single env, for every sub-env; what an option sets is not drawn. `"reset_mask"` ((N,) bool
    array with at least one true entry, as Gymnasium specifies) resets only those sub-envs; the
    others keep their state and observation (and a given seed seeds only the masked ones).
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
        mode: AutoresetMode | None = None
        if isinstance(autoreset_mode, AutoresetMode):
            mode = autoreset_mode
        elif isinstance(autoreset_mode, str):
            mode = AUTORESET_MODES.get(autoreset_mode)
        if mode is None or mode not in AUTORESET_MODES.values():
            raise ValueError(
                f"autoreset_mode must be one of {tuple(AUTORESET_MODES)}, got {autoreset_mode!r}"
            )
        horizon = check_integer("max_episode_steps", max_episode_steps)
        max_threads = os.cpu_count() or 1
        threads = check_integer("num_threads", num_threads, 1, max_threads)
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

        self._cfg = settings.config()
        self._R = settings.reset_spec()
        self._how = task.reset_how(self._R)
        # Friction mode at rest: every autoreset starts at rest.
        self._mode0 = float(initial_mode(settings.params, 0.0))
        self._P = np.tile(settings.params.packed(), (n, 1))
        self._C = np.tile(
            pack_law(settings.law, settings.gains, target=self._R[task.R_TGT : task.R_TGT + 3]),  # type: ignore[arg-type]
            (n, 1),
        )
        self._X = np.tile(self._R[task.R_X0 : task.R_X0 + 6], (n, 1))
        self._S = np.zeros((n, task.N_MEM))
        self._pending = np.zeros(n, dtype=np.bool_)
        # Disabled autoreset: the sub-envs that terminated and were not reset since.
        self._ended = np.zeros(n, dtype=np.bool_)
        # Whether a reset draws I_C3 or the target (then the ended episode's are kept for
        # final_info in same-step mode).
        self._draws_task = bool(self._how[0] == task.HOW_DRAW or self._how[2] == task.HOW_DRAW)
        # Per-sub-env generators (created when first drawn from) and their blocks of draws.
        self._k = task.draw_count(self._how)
        width = DRAW_BLOCK * self._k
        self._U = np.zeros((n, width))
        self._ptr = np.full(n, width, dtype=np.int64)
        self._low_at = width - self._k  # a row read past it has fewer than k draws left
        self._seeds: list[int | None] = [None] * n
        self._gens: list[np.random.Generator | None] = [None] * n
        self._last_Y: NDArray[np.float64] | None = None
        self._running = False
        # Scratch of the vectorized block steps: one per chunk of rows (1 when serial).
        self._B = scratch()
        self._pool: ThreadPoolExecutor | None = None

    # ---- Gymnasium API ----

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        n = self.num_envs
        mask: NDArray[np.bool_] | None = None
        if isinstance(options, Mapping) and "reset_mask" in options:
            options = dict(options)
            mask = self._check_reset_mask(options.pop("reset_mask"))
        opts = self._check_options(options)
        seeds = self._check_seed(seed)
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        rows = np.arange(n) if mask is None else np.flatnonzero(mask)
        if seeds is not None:
            width = self._U.shape[1]
            for i in rows.tolist():
                self._seeds[i] = seeds[i]
                self._gens[i] = None
                self._ptr[i] = width
        how = task.reset_how(self._R, opts)
        self._refill(rows, task.draw_count(how))
        if "I_C3" in opts:
            v = opts["I_C3"]
            self._P[rows, P_IC3] = v[rows] if np.ndim(v) else v
        if "state" in opts:
            v = opts["state"]
            self._X[rows] = v[rows] if v.ndim == 2 else v
            arm = self.settings.params  # the friction mode does not depend on I_C3
            modes = np.array([float(initial_mode(arm, v3)) for v3 in self._X[rows, 5]])
        else:
            modes = np.full(rows.shape[0], self._mode0)
        if "target" in opts:
            v = opts["target"]
            self._C[rows, C_Q1F : C_Q3F + 1] = v[rows] if v.ndim == 2 else v
        Y = output_block(task.N_Y, n)
        Y[:] = math.nan
        obs = np.empty((n, task.OBS_DIM), dtype=np.float32)
        if mask is not None:
            # The sub-envs not reset keep their observation (and their last outputs, drawn by
            # render()): computed from their state, as their last step computed it.
            task.entry.observation_batch(self._X, self._C, self._cfg, obs, np.empty(3))
            if self._last_Y is not None:
                Y[:, ~mask] = self._last_Y[:, ~mask]
        resets = Resets(self._cfg, self._R, how, self._U, self._ptr, self._mode0, self._low_at)
        entry._reset_rows(rows, tuple(self._arm), tuple(resets), Y.T, obs, modes)
        self._refill(rows, self._k)
        self._pending[rows] = False
        self._ended[rows] = False
        reset_now = np.ones(n, dtype=np.bool_) if mask is None else mask.copy()
        self._set_reset_outputs(Y, rows)
        self._last_Y = Y
        self._running = True
        infos = _infos(Y, reset_now, self._P[:, P_IC3].copy(), self.targets, _kinds(Y))
        return obs, infos

    def step(
        self, actions: NDArray[Any]
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float64],
        NDArray[np.bool_],
        NDArray[np.bool_],
        dict[str, Any],
    ]:
        if not self._running:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        A = check_action(actions, (n, 3), "actions", copy=False)  # read during the step only
        same = self.autoreset_mode == AutoresetMode.SAME_STEP
        disabled = self.autoreset_mode == AutoresetMode.DISABLED
        if disabled and self._ended.any():
            rows = np.flatnonzero(self._ended).tolist()
            raise RuntimeError(
                f"sub-envs {rows} have terminated and autoreset is disabled: reset them with "
                "reset(options={'reset_mask': mask}) before stepping them"
            )
        if same and self._draws_task:
            ended_task = (self._P[:, P_IC3].copy(), self.targets)
        chunks = _chunks(n, self.num_threads) if self.num_threads > 1 else None
        Y, obs, resets, ends = self._step_args(same, 1 if chunks is None else len(chunks))
        term, trunc, reset_now, ended = ends.term, ends.trunc, ends.reset_now, ends.ended
        m_over, m_settle, m_ret, m_len = ends.m_over, ends.m_settle, ends.m_ret, ends.m_len
        final_obs, final_err = ends.final_obs, ends.final_err
        arm, bundles = tuple(self._arm), (tuple(resets), A, Y.T, obs, tuple(ends))
        bad = entry._first_bad_action(A, self._pending, same)
        if bad < 0:
            if chunks is not None and len(chunks) > 1:
                self._step_threads(arm, bundles, chunks)
            else:
                entry._step_chunk(0, n, arm, *bundles, self._B, 0)
        if bad >= 0:
            raise ValueError(f"actions[{bad}] must be finite, got {A[bad].tolist()}")
        # Rows reset, ended and low on draws, summed over the chunks by the compiled step.
        counts = ends.counts[0] if ends.counts.shape[0] == 1 else ends.counts.sum(axis=0)
        n_reset, n_ended, n_low = counts.tolist()
        if disabled:
            # The compiled step marks ended rows for a next-step reset; here none comes.
            self._pending[:] = False
            self._ended |= term
        if n_low:
            self._refill(np.flatnonzero(ends.low), self._k)
        kinds = (ends.p_defined, ends.stuck, ends.status)
        final_info: dict[str, Any] | None = None
        if same and n_ended:
            final_kinds = tuple(a.copy() for a in kinds)
            if self._draws_task:
                final_info = _infos(Y.copy(), ended, *ended_task, final_kinds)
            else:
                task_now = (self._P[:, P_IC3].copy(), self.targets)
                final_info = _infos(Y.copy(), ended, *task_now, final_kinds)
            final_info["errors"] = final_err
        if same and n_reset:
            # (The compiled step wrote them for the rows it reset in next-step mode; here they
            # come after the final step's values have been copied to final_info.)
            self._set_reset_outputs(Y, np.flatnonzero(reset_now))
            entry._info_kinds(Y.T, *kinds)
        self._last_Y = Y
        infos = _infos(Y, None, ends.ic3, ends.target, kinds)
        if n_ended:
            em = {
                "overshoot": m_over,
                "_overshoot": ended.copy(),
                "settling_time": m_settle,
                "_settling_time": ended.copy(),
                "return": m_ret,
                "_return": ended.copy(),
                "length": m_len,
                "_length": ended.copy(),
            }
            if final_info is not None:
                final_info["episode_metrics"] = em
                final_info["_episode_metrics"] = ended.copy()
                infos["final_obs"] = final_obs
                infos["_final_obs"] = ended.copy()
                infos["final_info"] = final_info
                infos["_final_info"] = ended
            else:
                infos["episode_metrics"] = em
                infos["_episode_metrics"] = ended
        return obs, Y[task.Y_REWARD], term, trunc, infos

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
        if name == "state":
            return tuple(self._X[i].copy() for i in range(n))
        if name == "target":
            return tuple(self._C[i, C_Q1F : C_Q3F + 1].copy() for i in range(n))
        if name == "params":
            return tuple(self.settings.arm_of(row) for row in self._P)
        if name == "action_space":
            return (self.single_action_space,) * n
        if name == "observation_space":
            return (self.single_observation_space,) * n
        if name == "metadata":
            return (PrismaticArmEnv.metadata,) * n
        if name == "target_mode":
            return (self.settings.target,) * n
        if name in _SETTINGS_FIELDS:
            return (getattr(self.settings, name),) * n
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
                return tuple(self._episode_metrics(i) for i in range(n))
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

        The env's own attributes (its state, settings and spaces) cannot be set this way
        (``AttributeError``): they are fixed at construction, as in the single env, whose
        settings are read once.
        """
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
        if (
            name.startswith("_")
            or name in _PROTECTED
            or name in _SETTINGS_FIELDS
            or (hasattr(type(self), name))
        ):
            raise AttributeError(f"{name!r} is an attribute of the env itself and cannot be set")
        setattr(self, name, first)

    def _step_args(
        self, same: bool, n_chunks: int = 1
    ) -> tuple[NDArray[np.float64], NDArray[np.float32], Resets, Ends]:
        """(Y, obs, resets, ends) for one compiled step in ``n_chunks`` chunks of rows: fresh
        output arrays (what the step returns are views of them), with ``same`` for same-step
        autoreset."""
        n = self.num_envs
        block = output_block(task.N_Y + 11, n)
        Y = block[: task.N_Y]  # every entry written by the step
        block[task.N_Y : task.N_Y + 7] = 0.0
        m_over = block[task.N_Y : task.N_Y + 3].T
        m_settle = block[task.N_Y + 3 : task.N_Y + 6].T
        m_ret = block[task.N_Y + 6]
        ic3 = block[task.N_Y + 7]  # written by the step, as are the targets
        target = block[task.N_Y + 8 : task.N_Y + 11].T
        m_len = np.zeros(n, dtype=np.int64)
        flags = np.empty((7, n), dtype=np.bool_)
        term, trunc, reset_now, ended, p_defined, stuck, low = flags
        status = np.empty(n, dtype=np.int8)
        obs = np.empty((n, task.OBS_DIM), dtype=np.float32)
        if same:
            final_obs = np.zeros((n, task.OBS_DIM), dtype=np.float32)
            final_err = np.zeros((n, 3))
        else:
            final_obs, final_err = _NO_FINAL_OBS, _NO_FINAL_ERR
        resets = Resets(
            self._cfg, self._R, self._how, self._U, self._ptr, self._mode0, self._low_at
        )
        ends = Ends(
            same, self.max_episode_steps, self._pending, term, trunc, reset_now, final_obs,
            final_err, m_over, m_settle, m_ret, m_len, ic3, target, ended, p_defined, stuck,
            status, low, np.empty((n_chunks, 3), dtype=np.int64),
        )  # fmt: skip
        return Y, obs, resets, ends

    def _step_threads(
        self, arm: tuple[Any, ...], bundles: tuple[Any, ...], chunks: list[tuple[int, int]]
    ) -> None:
        """Step the rows in the given contiguous chunks (:func:`_chunks`), one per thread
        (:func:`_step_chunk`, which runs without the GIL, in a pool of ``num_threads - 1``
        threads); this thread takes the first chunk. The chunks never split a block, so the rows
        give the one-thread step's bits."""
        if self._B.shape[0] < len(chunks):
            self._B = scratch(len(chunks))
        if self._pool is None:
            self._pool = ThreadPoolExecutor(self.num_threads - 1, "prismatic_arm")
        step, B = entry._step_chunk, self._B
        futures = [
            self._pool.submit(step, lo, hi, arm, *bundles, B, c)
            for c, (lo, hi) in enumerate(chunks[1:], 1)
        ]
        lo, hi = chunks[0]
        step(lo, hi, arm, *bundles, B, 0)
        for future in futures:
            future.result()

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_pool"] = None  # threads do not pickle; a copy starts its own on its first step
        return state

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the threads of the threaded step, if any."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        if self.render_mode is None:
            return None
        if self._last_Y is None:
            raise RuntimeError("call reset() before render()")
        Y = self._last_Y
        arms = self.get_attr("params")
        return tuple(
            draw_arm(arms[i], self._X[i], self._S[i, task.S_MODE], self._C[i], Y[:, i])
            for i in range(self.num_envs)
        )

    # ---- Views and accounting ----

    @property
    def _arm(self) -> Arm:
        """The rows' arrays as the compiled step takes them (built per call: never stale)."""
        return Arm(self._P, self._C, self._X, self._S)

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
        return self._X.copy()

    @property
    def targets(self) -> NDArray[np.float64]:
        """A copy of the (N, 3) targets (q1f, q2f, q3f): rad, rad, m."""
        return self._C[:, C_Q1F : C_Q3F + 1].copy()

    def nbytes(self) -> dict[str, int]:
        """Bytes of the arrays the env keeps between steps, and of those one step allocates."""
        kept = sum(
            a.nbytes
            for a in (
                self._P,
                self._C,
                self._X,
                self._S,
                self._pending,
                self._ended,
                self._U,
                self._ptr,
                self._B,
            )
        )
        n = self.num_envs
        # Y, obs, seven flags (the infos' p_defined and stuck among them), metrics; the infos'
        # masks, I_C3 and target, status
        per_step = n * (
            8 * task.N_Y + 4 * task.OBS_DIM + 7 + 8 * (3 + 3 + 1 + 1) + len(INFO_KEYS) + 8 * 4 + 1
        )
        return {"kept": kept, "per_step": per_step}

    # ---- Helpers ----

    def _check_seed(self, seed: Any) -> list[int | None] | None:
        n = self.num_envs
        if seed is None:
            return None
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            return [int(seed) + i for i in range(n)]
        if isinstance(seed, Sequence) and not isinstance(seed, str) and len(seed) == n:
            out: list[int | None] = []
            for s in seed:
                if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer))):
                    break
                out.append(None if s is None else int(s))
            else:
                return out
        raise ValueError(f"seed must be None, an int or a list of {n} ints or None, got {seed!r}")

    def _check_options(self, options: dict[str, Any] | None) -> dict[str, Any]:
        """Reset options validated by the single env's checks; "state" (N, 6), "target" (N, 3)
        and "I_C3" (N,) are checked row by row."""
        n = self.num_envs
        lo, hi = self.settings.params.q3_min, self.settings.params.q3_max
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

    def _check_reset_mask(self, mask: Any) -> NDArray[np.bool_]:
        """``options["reset_mask"]``, validated as Gymnasium's vector envs do."""
        n = self.num_envs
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
        return mask.copy()

    def _set_reset_outputs(self, Y: NDArray[np.float64], rows: NDArray[np.int64]) -> None:
        """Write the reset infos' values of ``rows`` into the output block Y (N_Y, n): kernel
        outputs and reward terms 0, status ok, stuck as the friction mode the episode starts in.
        The reward (of a same-step autoreset's final step) and the errors are left as they are."""
        if rows.size:
            entry._reset_outputs(rows.astype(np.int64, copy=False), self._P, self._S, Y.T)

    def _episode_metrics(self, i: int) -> dict[str, Any]:
        """Sub-env i's metrics of its episode so far (``PrismaticArmEnv.episode_metrics``)."""
        overshoot = np.empty(3)
        settling = np.empty(3)
        metrics.entry.finalize(self._S[i, task.S_ACC :], DT, overshoot, settling)
        return {
            "overshoot": overshoot,
            "settling_time": settling,
            "return": np.float64(self._S[i, task.S_RETURN]),
            "length": np.int64(self._S[i, task.S_STEPS]),
        }

    def _refill(self, rows: NDArray[np.int64], k: int) -> None:
        """Top up the draw blocks of ``rows`` so that each holds at least k unused draws."""
        width = self._U.shape[1]
        if k == 0 or width == 0:
            return
        U, ptr, gens = self._U, self._ptr, self._gens
        for i in rows[ptr[rows] > width - k].tolist():
            gen = gens[i]
            if gen is None:
                gen, _ = seeding.np_random(self._seeds[i])
                gens[i] = gen
            row = U[i]
            keep = width - int(ptr[i])
            row[:keep] = row[width - keep :]
            gen.random(out=row[keep:])  # what gen.random(width - keep) draws, in place
            ptr[i] = 0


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


_NO_FINAL_OBS = np.zeros((0, task.OBS_DIM), dtype=np.float32)
_NO_FINAL_ERR = np.zeros((0, 3))
#: EnvSettings fields that get_attr reads from the settings (the single env has them too).
_SETTINGS_FIELDS = (
    "action_mode",
    "controller",
    "gains",
    "effort_limits",
    "residual_scale",
    "n_substeps",
    "start",
    "alive_bonus",
)
#: Instance attributes of the vector env that set_attr leaves alone.
_PROTECTED = frozenset(
    (
        "num_envs",
        "settings",
        "autoreset_mode",
        "max_episode_steps",
        "num_threads",
        "render_mode",
        "params",
        "dt",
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
    """The infos' (p_defined, stuck, status) of a (N_Y, n) output block, fresh
    (:func:`_info_kinds`; the compiled step writes them itself)."""
    n = Y.shape[1]
    kinds = (np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.bool_), np.empty(n, np.int8))
    entry._info_kinds(Y.T, *kinds)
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


__all__ = ["AUTORESET_MODES", "STATUS_CODES", "PrismaticArmVectorEnv", "make_vec"]
