"""The engine under the vector env: N rows of one arm and task, their arrays, their pre-drawn
randomness, their outputs, the compiled step and its threads.

:class:`Engine` owns what stepping N rows takes, and nothing of Gymnasium's API (the spaces,
seeding rules, options, autoreset modes and infos are
:class:`~prismatic_arm.vector.PrismaticArmVectorEnv`'s): the rows' packed parameters, laws, states
and task states in the batch-first arrays of :mod:`prismatic_arm.task`, each row's generator and
its block of uniform draws, the output block a step writes, the compiled step over every row (one
call, or one GIL-free call per chunk of rows on Python threads) and the memory it keeps. A step
advances every row with the compiled row functions that the single env calls with ``n = 1``
(``task.step_row``, ``task.reset_row``, ``task.draw_initial_row``): there is no second copy of
the physics, the task or the reset draws. Autoresets, step counting and truncation run inside the
same compiled call, so a step does no per-row Python work.

Rows are stepped in blocks of ``integrate.LANES``: a block's rows first go through
``integrate.speculate_block``, a loop over lanes that LLVM vectorizes and that runs the same
kernel functions on the assumption that the control period holds no stick/slip event; the rows
where that fails (about one in six under uniform random efforts: the valid share in
``results/speed.md``) are set aside with the period's first RK4 step and go in full blocks
through ``integrate.locate_block``, which locates one event in vector lanes as the scalar stepper
does; the few it cannot take are stepped by the scalar ``task.step_row``. All three give the
same bits, so the choice never shows in the results. The rows of a block with fewer than
``MIN_BLOCK_ROWS`` stepping rows take the scalar path alone.

The compiled step's arguments travel in three bundles (:data:`ARM`, :data:`RESETS`,
:data:`ENDS`), each declared once as a :class:`Bundle` of :class:`Field`\\ s: its Python type
(a named tuple), its numba signature (given to :func:`prismatic_arm._jit.entries`, so to the
module compiled at install as well) and its allocation all come from that declaration.

Benchmarks and tests drive the engine through its public calls: :meth:`Engine.outputs` and
:meth:`Engine.fused_step` (the compiled step alone), :meth:`Engine.lane_blocks`,
:func:`block_step`, :func:`set_aside` and :func:`locate_step` (the vectorized block step and the
locate block on the engine's rows, as the compiled step runs them).
"""

from __future__ import annotations

import math
from collections import namedtuple
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from numpy.typing import NDArray

from prismatic_arm import integrate, metrics, task
from prismatic_arm._jit import B1, F4_2, F8, F8_2, F8_2A, I8, entries, jit
from prismatic_arm.dynamics import C_Q1F, C_Q3F, N_CONTROL, STATUS_OK, initial_mode
from prismatic_arm.integrate import O_P_DEFINED, O_STUCK
from prismatic_arm.law import pack_law
from prismatic_arm.params import FRIC_COULOMB, N_PARAMS, P_FRIC, P_IC3
from prismatic_arm.scenario import DT
from prismatic_arm.settings import EnvSettings

#: Resets' worth of uniform draws fetched at once from a row's generator. Each fetch is a
#: Python call per row, and under uniform random efforts an episode ends within a few dozen
#: steps: with few resets' worth per fetch the fetches would take a good part of a step. 64 cost
#: 6 x 8 x 48 = 2304 more bytes per env kept than 16.
DRAW_BLOCK = 64

#: A block of rows goes through the vectorized speculative step when at least this many of its
#: rows step; fewer, and the scalar path is cheaper than a block of integrate.LANES lanes
#: (a quarter of the lanes: a block step costs about as much as a third of its lanes stepped
#: one by one, the ratio of the block step's and the scalar kernel's times per row that
#: ``benchmarks/speed.py`` measures).
MIN_BLOCK_ROWS = 8

#: Fewest rows for a chunk of the threaded step: below it, handing a chunk to a thread costs
#: more than it saves (``benchmarks/speed.py``'s 2-thread column shows where a second thread
#: gains).
MIN_CHUNK_ROWS = 256

#: Padding of each row of :func:`output_block`, float64s: one cache line.
OUTPUT_PAD = 8

_E = task.Y_ERR
_T = task.Y_R_ERROR


# ---- The bundles, each declared once ----


def output_block(rows: int, n: int) -> NDArray[np.float64]:
    """A fresh (rows, n) float64 array for a step's outputs, each row (one output of the n rows)
    contiguous, rows OUTPUT_PAD apart beyond n. Unpadded, at n a power of two the rows lie a
    multiple of 4 KiB apart, so the step's stores of one row's outputs all fall in one set of
    the L1 cache, which the padding avoids."""
    return np.empty((rows, n + OUTPUT_PAD))[:, :n]


#: numba's scalar type names, with the numpy dtype of an array of each.
_DTYPES: dict[str, type[np.generic]] = {
    "float64": np.float64,
    "float32": np.float32,
    "int64": np.int64,
    "int8": np.int8,
    "boolean": np.bool_,
}


#: Names the generated allocator uses itself (:meth:`Bundle.allocate`).
_RESERVED = frozenset(
    ("sizes", "head", "n", "block", "flags", "np", "DTYPES", "output_block", "Bundle")
)


@dataclass(frozen=True)
class Field:
    """One member of a :class:`Bundle`.

    ``dtype`` is numba's name of its element type (a key of ``_DTYPES``). ``shape`` is () for
    a scalar, else the array's dimensions: sizes, or names that :meth:`Bundle.allocate` takes
    from its ``sizes`` (``"n"``: the rows). ``layout``: ``"C"`` (C-contiguous) or ``"A"`` (any
    strides). ``store`` says where :meth:`Bundle.allocate` puts it: ``"given"`` (passed in),
    ``"own"`` (an array of its own), ``"block"`` (float64 per row: rows of the step's output
    block, after its head, in declaration order; (n, k) as a transposed view, so layout
    ``"A"``) or ``"flags"`` (boolean per row: a row of one bool array shared by the flags).
    ``fill``: the value an allocated array starts with (a number, or a name of ``sizes``), or
    None for whatever memory it gets (the step writes every entry)."""

    name: str
    dtype: str
    shape: tuple[int | str, ...] = ()
    layout: str = "C"
    store: str = "own"
    fill: float | str | None = None

    @property
    def numba_type(self) -> str:
        """Its type in numba's signature notation (``float64[:, ::1]``, ``boolean``, ...)."""
        if not self.shape:
            return self.dtype
        dims = [":"] * len(self.shape)
        if self.layout == "C":
            dims[-1] = "::1"
        return f"{self.dtype}[{', '.join(dims)}]"


class Bundle:
    """A named tuple of scalars and arrays that Python passes to compiled code as one argument,
    declared once by its fields: :attr:`type` (the named tuple, which the compiled code builds
    from the plain tuple it is given: numba types a plain tuple in C, a named one in Python at
    a cost per bundle and call), :attr:`signature` (its numba type, as a plain tuple) and
    :meth:`allocate`."""

    def __init__(self, name: str, doc: str, fields: Sequence[Field]) -> None:
        self.name = name
        self.fields = tuple(fields)
        for f in self.fields:
            if f.dtype not in _DTYPES or f.layout not in ("C", "A"):
                raise ValueError(f"{name}.{f.name}: unknown dtype or layout")
            if f.store not in ("given", "own", "block", "flags"):
                raise ValueError(f"{name}.{f.name}: unknown store {f.store!r}")
            if f.store == "block" and (f.dtype != "float64" or f.shape[:1] != ("n",)):
                raise ValueError(f"{name}.{f.name}: a block field is float64 per row")
            if f.store == "block" and f.layout != ("C" if len(f.shape) == 1 else "A"):
                raise ValueError(f"{name}.{f.name}: a block field of (n, k) is a strided view")
            if f.store == "flags" and (f.dtype != "boolean" or f.shape != ("n",)):
                raise ValueError(f"{name}.{f.name}: a flag is one boolean per row")
            if not f.name.isidentifier() or f.name in _RESERVED:
                raise ValueError(f"{name}.{f.name}: not a name a field can have")
        self.type: Any = namedtuple(name, [f.name for f in self.fields], module=__name__)  # type: ignore[misc]
        self.type.__doc__ = doc
        self.signature = f"Tuple(({', '.join(f.numba_type for f in self.fields)}))"
        self.block_rows = sum(
            1 if len(f.shape) == 1 else int(f.shape[1]) for f in self.fields if f.store == "block"
        )
        self.allocator_source = self._allocator_source()
        namespace: dict[str, Any] = {
            "np": np,
            "DTYPES": _DTYPES,
            "output_block": output_block,
            "Bundle": self.type,
        }
        exec(self.allocator_source, namespace)
        self._allocate = namespace["allocate"]

    def shape(self, f: Field, sizes: Mapping[str, int]) -> tuple[int, ...]:
        """The field's shape with the names of ``sizes`` resolved."""
        return tuple(sizes[d] if isinstance(d, str) else d for d in f.shape)

    def allocate(
        self, sizes: Mapping[str, int], head: int = 0, **given: Any
    ) -> tuple[Any, NDArray[np.float64] | None]:
        """(the bundle, its output block or None): the fields of store ``"given"`` from
        ``given`` (by name), the others allocated as their fields say, with their shapes' names
        resolved by ``sizes``. The output block (:func:`output_block`: ``head`` rows for the
        caller, then the block fields' rows, of ``sizes["n"]`` columns) exists if ``head`` or a
        block field asks for it. It runs :attr:`allocator_source`, written from the fields once:
        a step allocates its outputs this way, and a loop over the fields at every step cost as
        much as the allocation itself at small N."""
        return self._allocate(sizes, head, **given)  # type: ignore[no-any-return]

    def _allocator_source(self) -> str:
        """The source of ``allocate(sizes, head, <the given fields>)``: the fields' values in
        declaration order, as :meth:`allocate` describes them."""

        def dims(f: Field) -> str:
            return (
                "("
                + "".join(f"sizes[{d!r}], " if isinstance(d, str) else f"{d}, " for d in f.shape)
                + ")"
            )

        given = [f.name for f in self.fields if f.store == "given"]
        lines = [
            f"def allocate(sizes, head, {', '.join(given)}):"
            if given
            else "def allocate(sizes, head):"
        ]
        lines.append("    n = sizes.get('n', 0)")
        has_block = any(f.store == "block" for f in self.fields)
        lines.append(
            f"    block = output_block(head + {self.block_rows}, n)"
            if has_block
            else "    block = output_block(head, n) if head else None"
        )
        values: list[str] = []
        row = 0
        n_flags = 0
        fills: list[tuple[int, int, float]] = []
        for f in self.fields:
            if f.store == "given":
                values.append(f.name)
            elif f.store == "block":
                rows = 1 if len(f.shape) == 1 else int(f.shape[1])
                view = (
                    f"block[head + {row}]"
                    if rows == 1 and len(f.shape) == 1
                    else (f"block[head + {row} : head + {row + rows}].T")
                )
                values.append(view)
                if f.fill is not None:
                    if fills and fills[-1][1] == row and fills[-1][2] == float(f.fill):
                        fills[-1] = (fills[-1][0], row + rows, float(f.fill))
                    else:
                        fills.append((row, row + rows, float(f.fill)))
                row += rows
            elif f.store == "flags":
                values.append(f"flags[{n_flags}]")
                n_flags += 1
            else:
                dtype = f"DTYPES[{f.dtype!r}]"
                if f.fill is None:
                    values.append(f"np.empty({dims(f)}, {dtype})")
                elif isinstance(f.fill, str):
                    values.append(f"np.full({dims(f)}, sizes[{f.fill!r}], {dtype})")
                elif f.fill == 0.0:
                    values.append(f"np.zeros({dims(f)}, {dtype})")
                else:
                    values.append(f"np.full({dims(f)}, {f.fill!r}, {dtype})")
        for first, end, value in fills:
            lines.append(f"    block[head + {first} : head + {end}] = {value!r}")
        if n_flags:
            lines.append(f"    flags = np.empty(({n_flags}, n), np.bool_)")
        lines.append("    return Bundle(")
        lines += [f"        {v}," for v in values]
        lines.append("    ), block")
        return "\n".join(lines) + "\n"


ARM = Bundle(
    "Arm",
    "The rows' packed parameters P (n, N_PARAMS), laws C (n, N_CONTROL), states X (n, 6) and "
    "task states S (n, N_MEM): every array a step reads and updates per row.",
    (
        Field("P", "float64", ("n", N_PARAMS), store="given"),
        Field("C", "float64", ("n", N_CONTROL), store="given"),
        Field("X", "float64", ("n", 6), store="given"),
        Field("S", "float64", ("n", task.N_MEM), fill=0.0),
    ),
)

RESETS = Bundle(
    "Resets",
    "What a reset draws from: the task config, the reset spec R and ``how``, the pre-drawn "
    "uniforms U (n, draws) with each row's read position ``ptr``, the initial friction mode, "
    "and ``low_at``: a row whose ``ptr`` passes it has fewer draws left than one reset takes.",
    (
        Field("cfg", "float64", (task.N_CFG,), store="given"),
        Field("R", "float64", (task.N_RSPEC,), store="given"),
        Field("how", "float64", ("how",), store="given"),  # task.reset_how's codes
        Field("U", "float64", ("n", "draws"), fill=0.0),
        Field("ptr", "int64", ("n",), fill="draws"),  # every row out of draws: none fetched yet
        Field("mode0", "float64", store="given"),
        Field("low_at", "int64", store="given"),
    ),
)

ENDS = Bundle(
    "Ends",
    "How the rows' episodes end: the autoreset mode and time limit in, ``pending`` (a row "
    "ended on the previous step, reset on this one) in and out, the step's flags, final "
    "observations and errors (same-step autoreset: ``n_final`` rows, else none) and episode "
    "metrics out; for the infos, each row's I_C3 and target after the step, ``ended`` "
    "(terminated or truncated), ``p_defined``, ``stuck`` and ``status`` (int8) of its outputs; "
    "``low`` (its draws ran low: refill them) and, per chunk of rows, ``counts`` (rows reset, "
    "rows ended, rows low).",
    (
        Field("same_step", "boolean", store="given"),
        Field("max_steps", "int64", store="given"),
        Field("pending", "boolean", ("n",), store="given"),
        Field("term", "boolean", ("n",), store="flags"),
        Field("trunc", "boolean", ("n",), store="flags"),
        Field("reset_now", "boolean", ("n",), store="flags"),
        Field("final_obs", "float32", ("n_final", task.OBS_DIM), fill=0.0),
        Field("final_err", "float64", ("n_final", 3), fill=0.0),
        Field("m_over", "float64", ("n", 3), "A", store="block", fill=0.0),
        Field("m_settle", "float64", ("n", 3), "A", store="block", fill=0.0),
        Field("m_ret", "float64", ("n",), store="block", fill=0.0),
        Field("m_len", "int64", ("n",), fill=0.0),
        Field("ic3", "float64", ("n",), store="block"),
        Field("target", "float64", ("n", 3), "A", store="block"),
        Field("ended", "boolean", ("n",), store="flags"),
        Field("p_defined", "boolean", ("n",), store="flags"),
        Field("stuck", "boolean", ("n",), store="flags"),
        Field("status", "int8", ("n",)),
        Field("low", "boolean", ("n",), store="flags"),
        Field("counts", "int64", ("chunks", 3)),
    ),
)

BUNDLES = (ARM, RESETS, ENDS)
#: The bundles' named tuples (module globals: the compiled code builds them, pickle finds them).
Arm = ARM.type
Resets = RESETS.type
Ends = ENDS.type


# ---- Compiled batch functions ----

# No reference counting (as in integrate.py and task.py): nothing compiled here allocates.
_jit: Any = jit(fastmath=False, _nrt=False)
# The per-row step, inlined by numba into _rows: a compiled layer of its own would optimize and
# generate the whole kernel once more (see integrate.py).
_jit_layer: Any = jit(fastmath=False, _nrt=False, inline="always")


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
    and ``resets`` come as plain tuples (see :class:`Bundle`)."""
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


@_jit
def _fill_lanes(rows, arm, U, modes, blocks):  # type: ignore[no-untyped-def]
    """Row ``rows[j]`` (its parameters, law and state from ``arm``, friction mode ``modes[j]``,
    efforts ``U[j]``) into lane j % LANES of block j // LANES of ``blocks``; the lanes past the
    last row copy the block's first lane."""
    P, C, X, _S = arm
    L = integrate.LANES
    for j in range(rows.shape[0]):
        i = rows[j]
        u = U[j]
        integrate.fill_lane(blocks[j // L], j % L, P[i], C[i], X[i], modes[j], u[0], u[1], u[2])
    for j in range(rows.shape[0], blocks.shape[0] * L):
        integrate.copy_lane(blocks[j // L], 0, j % L)


@_jit
def _block_pass(blocks, dt, n_sub, locate):  # type: ignore[no-untyped-def]
    """``integrate.locate_block`` (``locate``) or ``integrate.speculate_block`` of each block."""
    for b in range(blocks.shape[0]):
        if locate:
            integrate.locate_block(blocks[b], dt, n_sub)
        else:
            integrate.speculate_block(blocks[b], dt, n_sub)


@_jit
def _set_aside(left, blocks, located):  # type: ignore[no-untyped-def]
    """The first RK4 step of lane ``left[j]`` (a row index: block left[j] // LANES) of the block
    step's ``blocks`` into lane j of ``located``, as the compiled step sets rows aside; the lanes
    past the last row copy the first (padding, invalid)."""
    L = integrate.LANES
    for j in range(left.shape[0]):
        i = left[j]
        integrate.take_first_step(located[j // L], j % L, blocks[i // L], i % L)
    for j in range(left.shape[0], located.shape[0] * L):
        integrate.copy_lane(located[j // L], 0, j % L)


#: The functions Python calls: compiled at install where current, else on first use
#: (:func:`prismatic_arm._jit.entries`). The bundles' types are their declarations'.
entry = entries(
    globals(),
    _reset_rows=f"void({I8}, {ARM.signature}, {RESETS.signature}, {F8_2A}, {F4_2}, {F8})",
    _first_bad_action=f"int64({F8_2}, {B1}, boolean)",
    _reset_outputs=f"void({I8}, {F8_2}, {F8_2}, {F8_2A})",
    _info_kinds=f"void({F8_2A}, {B1}, {B1}, int8[::1])",
    _step_chunk=(
        f"void(int64, int64, {ARM.signature}, {RESETS.signature}, {F8_2}, {F8_2A}, {F4_2}, "
        f"{ENDS.signature}, {F8_2}, int64)"
    ),
)
#: The block steps' hooks for benchmarks and tests (:meth:`Engine.lane_blocks`,
#: :func:`block_step`, :func:`set_aside`, :func:`locate_step`): numba compiles them on their
#: first use (then cached), not at install: no env step calls them, so the install need not
#: compile them.
hooks = SimpleNamespace(_fill_lanes=_fill_lanes, _block_pass=_block_pass, _set_aside=_set_aside)


# ---- Allocation ----


def scratch(n_chunks: int = 1) -> NDArray[np.float64]:
    """The step's scratch for ``n_chunks`` chunks of rows: per chunk, the lanes of a speculative
    block and of two locate blocks (``task.T_ROWS`` rows of ``integrate.LANES`` each), and the
    rows in the locate blocks' lanes (:func:`_rows`)."""
    n = task.T_ROWS * integrate.LANES
    return np.zeros((n_chunks, 3 * n + 2 * integrate.LANES))


def chunks(n: int, k: int) -> list[tuple[int, int]]:
    """Rows 0..n-1 in at most k contiguous chunks of whole blocks of LANES rows and at least
    MIN_CHUNK_ROWS rows, one per thread of the threaded step (a block is never split: its rows
    are stepped together)."""
    n_blocks = (n + integrate.LANES - 1) // integrate.LANES
    k = max(1, min(k, n // MIN_CHUNK_ROWS))
    bounds = [min(n, ((c * n_blocks) // k) * integrate.LANES) for c in range(k + 1)]
    return [(bounds[c], bounds[c + 1]) for c in range(k)]


# ---- The engine ----


class Engine:
    """N rows of one :class:`~prismatic_arm.settings.EnvSettings`: their arrays, pre-drawn
    randomness, outputs, compiled step and threads.

    Attributes (the arrays are updated in place, never rebound):

    * ``arm`` (:data:`ARM`): P (n, N_PARAMS), C (n, N_CONTROL), X (n, 6), S (n, N_MEM).
    * ``resets`` (:data:`RESETS`): the task config, reset spec and draws of a reset without
      options; ``draws`` the uniforms one such reset takes.
    * ``pending`` (n,): rows whose episode ended on the last step, reset on the next one
      (next-step autoreset); ``terminated`` (n,): rows the user's disabled autoreset left
      terminated (maintained by the vector env).
    * ``chunks``: the rows' chunks, one per thread (:func:`chunks`).

    Row ``i`` draws its resets from ``seeding.np_random(seed)`` of the seed :meth:`seed` gave
    it (None: fresh entropy), ``DRAW_BLOCK`` resets' worth at a time, so that resets inside the
    compiled step need no Python.
    """

    def __init__(self, n: int, settings: EnvSettings, max_steps: int, num_threads: int = 1) -> None:
        self.n = n
        self.settings = settings
        self.max_steps = max_steps
        self.num_threads = num_threads
        R = settings.reset_spec()
        how = task.reset_how(R)
        self.draws = task.draw_count(how)
        width = DRAW_BLOCK * self.draws
        # Friction mode at rest: every autoreset starts at rest.
        self.mode0 = float(initial_mode(settings.params, 0.0))
        law = pack_law(settings.law, settings.gains, target=R[task.R_TGT : task.R_TGT + 3])  # type: ignore[arg-type]
        self.arm, _ = ARM.allocate(
            {"n": n},
            P=np.tile(settings.params.packed(), (n, 1)),
            C=np.tile(law, (n, 1)),
            X=np.tile(R[task.R_X0 : task.R_X0 + 6], (n, 1)),
        )
        self.resets, _ = RESETS.allocate(
            {"n": n, "draws": width},
            cfg=settings.config(),
            R=R,
            how=how,
            mode0=self.mode0,
            low_at=width - self.draws,  # a row read past it has fewer than `draws` draws left
        )
        self.pending = np.zeros(n, dtype=np.bool_)
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.chunks = chunks(n, num_threads) if num_threads > 1 else [(0, n)]
        self._serial = len(self.chunks) == 1
        # The step's bundles as plain tuples (see Bundle), made once: their arrays are updated
        # in place, never rebound.
        self._arm_args = tuple(self.arm)
        self._resets_args = tuple(self.resets)
        # The sizes of a step's Ends, next-step (False) and same-step (True) autoreset.
        self._sizes = {
            same: {"n": n, "n_final": n if same else 0, "chunks": len(self.chunks)}
            for same in (False, True)
        }
        self._seeds: list[int | None] = [None] * n
        self._gens: list[np.random.Generator | None] = [None] * n
        # Scratch of the vectorized block steps: one per chunk of rows.
        self.scratch = scratch(len(self.chunks))
        self._pool: ThreadPoolExecutor | None = None

    # ---- Randomness ----

    def seed(self, rows: Sequence[int], seeds: Sequence[int | None]) -> None:
        """Give row ``rows[j]`` a generator of seed ``seeds[j]`` (non-negative ints or None,
        checked by the caller), its unused draws dropped."""
        width = self.resets.U.shape[1]
        for i, s in zip(rows, seeds, strict=True):
            self._seeds[i] = s
            self._gens[i] = None
            self.resets.ptr[i] = width

    def refill(self, rows: NDArray[np.int64], k: int) -> None:
        """Top up the draw blocks of ``rows`` so that each holds at least k unused draws."""
        U, ptr, gens = self.resets.U, self.resets.ptr, self._gens
        width = U.shape[1]
        if k == 0 or width == 0:
            return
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

    # ---- Resets ----

    def reset(
        self,
        rows: NDArray[np.int64],
        how: NDArray[np.float64],
        modes: NDArray[np.float64],
        Y: NDArray[np.float64],
        obs: NDArray[np.float32],
    ) -> None:
        """Start an episode on ``rows``, drawing what ``how`` (``task.reset_how``) says and
        setting the rest from ``arm`` as it is; ``modes`` their friction modes. Their initial
        errors go to the output block Y (N_Y, n), their observations to ``obs`` (n, 11)."""
        self.refill(rows, task.draw_count(how))
        resets = self.resets._replace(how=how)
        entry._reset_rows(rows, tuple(self.arm), tuple(resets), Y.T, obs, modes)
        self.refill(rows, self.draws)
        self.pending[rows] = False
        self.terminated[rows] = False

    def set_rows(self, rows: NDArray[np.int64], opts: Mapping[str, Any]) -> NDArray[np.float64]:
        """Set on ``rows`` what checked reset options give (``"I_C3"``, ``"state"``,
        ``"target"``: one value for every row, or one per row of the engine); returns the rows'
        friction modes at the start of their episodes."""
        P, C, X, _S = self.arm
        if "I_C3" in opts:
            v = opts["I_C3"]
            P[rows, P_IC3] = v[rows] if np.ndim(v) else v
        if "target" in opts:
            v = opts["target"]
            C[rows, C_Q1F : C_Q3F + 1] = v[rows] if v.ndim == 2 else v
        if "state" not in opts:
            return np.full(rows.shape[0], self.mode0)
        v = opts["state"]
        X[rows] = v[rows] if v.ndim == 2 else v
        arm = self.settings.params  # the friction mode does not depend on I_C3
        return np.array([float(initial_mode(arm, v3)) for v3 in X[rows, 5]])

    def reset_outputs(self, Y: NDArray[np.float64], rows: NDArray[np.int64]) -> None:
        """Write the reset infos' values of ``rows`` into the output block Y (N_Y, n): kernel
        outputs and reward terms 0, status ok, stuck as the friction mode the episode starts in.
        The reward (of a same-step autoreset's final step) and the errors are left as they are."""
        if rows.size:
            entry._reset_outputs(rows.astype(np.int64, copy=False), self.arm.P, self.arm.S, Y.T)

    def observations(self, obs: NDArray[np.float32]) -> None:
        """Every row's observation of its state, into ``obs`` (n, 11)."""
        task.entry.observation_batch(self.arm.X, self.arm.C, self.resets.cfg, obs, np.empty(3))

    # ---- Steps ----

    def outputs(
        self, same_step: bool = False
    ) -> tuple[NDArray[np.float64], NDArray[np.float32], Any]:
        """Fresh (Y, obs, ends) for one step: the output block Y (N_Y, n) (every entry written
        by the step), the observations (n, 11) and :data:`ENDS` (autoreset ``same_step`` or
        next-step, this engine's horizon and ``pending``, one row of ``counts`` per chunk)."""
        n = self.n
        sizes = self._sizes[bool(same_step)]
        ends, block = ENDS.allocate(
            sizes, task.N_Y, same_step=same_step, max_steps=self.max_steps, pending=self.pending
        )
        obs = np.empty((n, task.OBS_DIM), dtype=np.float32)
        return block[: task.N_Y], obs, ends

    def fused_step(
        self, A: NDArray[np.float64], Y: NDArray[np.float64], obs: NDArray[np.float32], ends: Any
    ) -> None:
        """The compiled step of every row alone (kernel, task, autoreset; on this engine's
        threads): actions A (n, 3), every one of a row that steps finite (unchecked here),
        into (Y, obs, ends) of :meth:`outputs`. The draws are not refilled (:meth:`step` does)."""
        arm, resets = self._arm_args, self._resets_args
        if self._serial:
            entry._step_chunk(0, self.n, arm, resets, A, Y.T, obs, tuple(ends), self.scratch, 0)
            return
        args = (resets, A, Y.T, obs, tuple(ends))
        if self._pool is None:
            self._pool = ThreadPoolExecutor(self.num_threads - 1, "prismatic_arm")
        step, B = entry._step_chunk, self.scratch
        # This thread takes the first chunk. The chunks never split a block, so the rows give
        # the one-thread step's bits.
        futures = [
            self._pool.submit(step, lo, hi, arm, *args, B, c)
            for c, (lo, hi) in enumerate(self.chunks[1:], 1)
        ]
        lo, hi = self.chunks[0]
        step(lo, hi, arm, *args, B, 0)
        for future in futures:
            future.result()

    def step(
        self, A: NDArray[np.float64], same_step: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float32], Any, tuple[int, int, int]]:
        """One step of every row: (Y, obs, ends) of :meth:`outputs`, and the numbers of rows
        reset, ended and refilled. A row that steps with an action that is not finite raises
        ``ValueError`` naming it, before anything changes."""
        bad = entry._first_bad_action(A, self.pending, same_step)
        if bad >= 0:
            raise ValueError(f"actions[{bad}] must be finite, got {A[bad].tolist()}")
        Y, obs, ends = self.outputs(same_step)
        self.fused_step(A, Y, obs, ends)
        # Rows reset, ended and low on draws, summed over the chunks by the compiled step.
        counts = ends.counts[0] if ends.counts.shape[0] == 1 else ends.counts.sum(axis=0)
        n_reset, n_ended, n_low = counts.tolist()
        if n_low:
            self.refill(np.flatnonzero(ends.low), self.draws)
        return Y, obs, ends, (n_reset, n_ended, n_low)

    # ---- The block steps on the engine's rows (benchmarks and tests) ----

    def lane_blocks(
        self,
        U: NDArray[np.float64],
        rows: NDArray[np.int64] | None = None,
        modes: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Blocks (ceil(k / LANES), E_ROWS * LANES) of k rows (default every row, in order) for
        :func:`block_step`: their parameters, laws and states as they are, friction modes
        ``modes`` (k,) (default their task states') and efforts ``U`` (k, 3) (N·m, N·m, N: the
        action times the effort limits); the lanes past the last row copy the first."""
        rows = np.arange(self.n) if rows is None else np.asarray(rows, dtype=np.int64)
        if modes is None:
            modes = self.arm.S[rows, task.S_MODE]
        L = integrate.LANES
        blocks = np.zeros((max(1, -(-rows.size // L)), integrate.E_ROWS * L))
        U = np.ascontiguousarray(U, dtype=np.float64)
        hooks._fill_lanes(rows, tuple(self.arm), U, np.ascontiguousarray(modes), blocks)
        return blocks

    # ---- Views and accounting ----

    @property
    def states(self) -> NDArray[np.float64]:
        """A copy of the (n, 6) states."""
        return self.arm.X.copy()

    @property
    def targets(self) -> NDArray[np.float64]:
        """A copy of the (n, 3) targets."""
        return self.arm.C[:, C_Q1F : C_Q3F + 1].copy()

    def episode_metrics(self, i: int) -> dict[str, Any]:
        """Row i's metrics of its episode so far (``PrismaticArmEnv.episode_metrics``)."""
        overshoot = np.empty(3)
        settling = np.empty(3)
        S = self.arm.S
        metrics.entry.finalize(S[i, task.S_ACC :], DT, overshoot, settling)
        return {
            "overshoot": overshoot,
            "settling_time": settling,
            "return": np.float64(S[i, task.S_RETURN]),
            "length": np.int64(S[i, task.S_STEPS]),
        }

    def nbytes(self) -> dict[str, int]:
        """Bytes of the arrays kept between steps (the rows' arrays and draws, the flags, the
        scratch), and of those one step allocates (:meth:`outputs`, next-step autoreset),
        from the bundles' declarations."""
        per_row = [
            a
            for a, f in zip([*self.arm, *self.resets], [*ARM.fields, *RESETS.fields], strict=True)
            if f.shape[:1] == ("n",)
        ]
        kept = sum(a.nbytes for a in (*per_row, self.pending, self.terminated, self.scratch))
        step = sum(
            np.dtype(_DTYPES[f.dtype]).itemsize * math.prod(ENDS.shape(f, {"n": 1}))
            for f in ENDS.fields
            if f.store != "given" and f.shape[:1] == ("n",)
        )
        per_step = self.n * (8 * task.N_Y + 4 * task.OBS_DIM + step)
        return {"kept": kept, "per_step": per_step}

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_pool"] = None  # threads do not pickle; a copy starts its own on its first step
        return state

    def close(self) -> None:
        """Stop the threads of the threaded step, if any."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def block_step(blocks: NDArray[np.float64], n_sub: int = 1) -> None:
    """``integrate.speculate_block`` of every block of :meth:`Engine.lane_blocks`, in place:
    the vectorized step of one control period (``n_sub`` physics steps), each lane's B_VALID
    cleared where the period holds an event it cannot take."""
    hooks._block_pass(blocks, DT, n_sub, False)


def set_aside(
    stepped: NDArray[np.float64], left: NDArray[np.int64], located: NDArray[np.float64]
) -> None:
    """Into lane j of ``located`` (:meth:`Engine.lane_blocks` of the rows ``left``), the first
    RK4 step that the block step took of row ``left[j]`` (a row of ``stepped``: blocks after
    :func:`block_step`), as the compiled step sets aside the rows the block step leaves."""
    hooks._set_aside(left, stepped, located)


def locate_step(located: NDArray[np.float64], n_sub: int = 1) -> None:
    """``integrate.locate_block`` of every block of ``located`` (:func:`set_aside`), in place:
    one control period with one stick/slip event located in vector lanes, each lane's B_VALID
    cleared where the period needs more (those rows take the scalar step)."""
    hooks._block_pass(located, DT, n_sub, True)


__all__ = [
    "ARM",
    "BUNDLES",
    "DRAW_BLOCK",
    "ENDS",
    "MIN_BLOCK_ROWS",
    "MIN_CHUNK_ROWS",
    "RESETS",
    "Bundle",
    "Engine",
    "Field",
    "block_step",
    "chunks",
    "locate_step",
    "output_block",
    "scratch",
    "set_aside",
]
