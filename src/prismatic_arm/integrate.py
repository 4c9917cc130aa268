"""Fixed-step integration of the arm with located stick/slip events.

The physics step ``h = dt / n_substeps`` is separate from the control period ``dt``. Each physics
step is one classical Runge–Kutta (RK4) step of the smooth dynamics of the current friction mode.
Under Coulomb friction the mode changes at events that are located inside the step, on the RK4
map, to ``EVENT_TOL`` of the step, rather than stepped over:

* sliding (mode ±1): the event is ``mode * dq3 = 0``; the slider is then set to exactly rest and
  the stiction test decides whether it sticks or reverses;
* stuck (mode 0, ``dq3 = ddq3 = 0`` enforced): the event is ``mu_s |N| - |F| = 0``; the slider then
  breaks free in the direction of the force it was held against.

A sliding event, the common one, is found by Newton's method on the RK4 map, started from the
root of the step's dense output and using ``ddq3`` of each trial state as the derivative (about
2.7 RK4 steps per event); any trial outside the bracket, and every stiction event, goes to
Illinois regula falsi on the bracket (about 8 RK4 steps).

The ``paper`` friction model is integrated as printed (``sign(dq3)`` in every stage, no events):
it is discontinuous at ``dq3 = 0``, and the fixed-step solution chatters there.

All functions are compiled; the batch step runs every state of a batch in one call, with no
Python-level work per stage and no allocation in the inner loop.
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from prismatic_arm._jit import jit
from prismatic_arm.dynamics import (
    N_EPS,
    STATUS_EVENT_LIMIT,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_OUT_OF_TRAVEL,
    STATUS_PAINLEVE_NONE,
    _accel,
)
from prismatic_arm.params import FRIC_COULOMB, P_FRIC, P_IC3, P_Q3MAX, P_Q3MIN

# No reference counting (_nrt=False): nothing here allocates, and the refcount traffic of passing
# arrays between compiled functions cost as much as the arithmetic. Typed as Any for mypy.
_jit: Any = jit(fastmath=False, _nrt=False)

# Event location: stop when the bracket is below this fraction of the physics step.
EVENT_TOL = 1e-12
MAX_EVENTS = 16  # per physics step
MAX_ROOT_ITERS = 60
MAX_NEWTON_ITERS = 8

# Layout of the per-step output row.
O_N, O_P, O_P_DEFINED, O_FRICTION, O_STUCK, O_M01, O_M12, O_F23, O_A1, O_A2, O_A3 = range(11)
N_OUT = 11


@_jit
def _rk4(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3, h):  # type: ignore[no-untyped-def]
    """One RK4 step of length h in a fixed friction mode. Returns (x', status)."""
    a1, a2, a3, _, _, _, _, _, _, s1 = _accel(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3)
    n0, n1, n2, n3, n4, n5, st, _b, _c, _d = _rk4_from(
        P, C, x0, x1, x2, x3, x4, x5, a1, a2, a3, s1, mode, u1, u2, u3, h
    )
    return n0, n1, n2, n3, n4, n5, st


@_jit
def _rk4_from(P, C, x0, x1, x2, x3, x4, x5, a1, a2, a3, s1, mode, u1, u2, u3, h):  # type: ignore[no-untyped-def]  # noqa: E501
    """:func:`_rk4` given its first stage: the accelerations (a1, a2, a3) and status s1 at x.

    The event location takes several RK4 steps of different lengths from the same state in the
    same mode; their first stage is the same, and is computed once. Also returns the slider's
    acceleration at the other three stages, for the step's dense output (:func:`_dense_root`).
    """
    hh = 0.5 * h
    y0 = x0 + hh * x3
    y1 = x1 + hh * x4
    y2 = x2 + hh * x5
    y3 = x3 + hh * a1
    y4 = x4 + hh * a2
    y5 = x5 + hh * a3
    b1, b2, b3, _, _, _, _, _, _, s2 = _accel(P, C, y0, y1, y2, y3, y4, y5, mode, u1, u2, u3)
    z0 = x0 + hh * y3
    z1 = x1 + hh * y4
    z2 = x2 + hh * y5
    z3 = x3 + hh * b1
    z4 = x4 + hh * b2
    z5 = x5 + hh * b3
    c1, c2, c3, _, _, _, _, _, _, s3 = _accel(P, C, z0, z1, z2, z3, z4, z5, mode, u1, u2, u3)
    w0 = x0 + h * z3
    w1 = x1 + h * z4
    w2 = x2 + h * z5
    w3 = x3 + h * c1
    w4 = x4 + h * c2
    w5 = x5 + h * c3
    d1, d2, d3, _, _, _, _, _, _, s4 = _accel(P, C, w0, w1, w2, w3, w4, w5, mode, u1, u2, u3)
    h6 = h / 6.0
    n0 = x0 + h6 * (x3 + 2.0 * (y3 + z3) + w3)
    n1 = x1 + h6 * (x4 + 2.0 * (y4 + z4) + w4)
    n2 = x2 + h6 * (x5 + 2.0 * (y5 + z5) + w5)
    n3 = x3 + h6 * (a1 + 2.0 * (b1 + c1) + d1)
    n4 = x4 + h6 * (a2 + 2.0 * (b2 + c2) + d2)
    n5 = x5 + h6 * (a3 + 2.0 * (b3 + c3) + d3)
    st = max(max(s1, s2), max(s3, s4))
    return n0, n1, n2, n3, n4, n5, st, b3, c3, d3


@_jit
def _dense_root(g0, g1, k1, k2, k3, k4, sh):  # type: ignore[no-untyped-def]
    """First guess for a sliding event: the root in (0, 1) of the step's dense output.

    The RK4 step of length H has a continuous extension of order 3 (Hairer, Nørsett & Wanner,
    *Solving ODEs I*, II.6): dq3(θH) = dq3 + H (b1(θ) k1 + b2(θ) (k2 + k3) + b4(θ) k4) with the
    stage accelerations k of the slider, b1 = θ - 3θ²/2 + 2θ³/3, b2 = θ² - 2θ³/3 and
    b4 = -θ²/2 + 2θ³/3. With ``sh = mode * H`` the event function g = mode * dq3 is the cubic
    g0 + sh (c1 θ + c2 θ² + c3 θ³), g0 > 0 and g1 <= 0 its values at θ = 0 and 1. Safeguarded
    Newton on the cubic; no right-hand side is evaluated. Returns θ.
    """
    c1 = k1
    c2 = -1.5 * k1 + (k2 + k3) - 0.5 * k4
    c3 = (2.0 / 3.0) * (k1 - (k2 + k3) + k4)
    lo = 0.0
    hi = 1.0
    th = g0 / (g0 - g1)
    for _ in range(12):
        gt = g0 + sh * (th * (c1 + th * (c2 + th * c3)))
        if gt > 0.0:
            lo = th
        else:
            hi = th
        dg = sh * (c1 + th * (2.0 * c2 + th * 3.0 * c3))
        nxt = th - gt / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        if abs(nxt - th) <= 1e-15:
            return nxt
        th = nxt
    return th


@_jit
def _event(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3):  # type: ignore[no-untyped-def]
    """Event function: positive while the current friction mode holds."""
    if mode != 0:
        return mode * x5
    return _accel(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3)[8]


@_jit
def _holds(g, mode):  # type: ignore[no-untyped-def]
    """Whether the friction mode holds where the event function is g: sliding while g > 0,
    stuck while the slack g >= 0. At the state kept after an event it fails strictly, so the
    new mode is consistent there (at slack == 0 the slider's acceleration is zero up to
    round-off, and could point against the break-away direction)."""
    return g > 0.0 or (mode == 0.0 and g >= 0.0)


@_jit
def _advance(P, C, x, mode, u1, u2, u3, h):  # type: ignore[no-untyped-def]
    """Advance x (in place, shape (6,)) by h. Returns (mode, status)."""
    coulomb = P[P_FRIC] == FRIC_COULOMB
    if not coulomb:
        n0, n1, n2, n3, n4, n5, st = _rk4(
            P, C, x[0], x[1], x[2], x[3], x[4], x[5], mode, u1, u2, u3, h
        )
        if st >= STATUS_PAINLEVE_NONE:
            return mode, st
        x[0], x[1], x[2], x[3], x[4], x[5] = n0, n1, n2, n3, n4, n5
        return mode, STATUS_OK
    remaining = h
    for _ in range(MAX_EVENTS):
        x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
        # First RK4 stage at x in the mode that holds from x, shared by every RK4 step below.
        a1, a2, a3, _, F, _, _, _, slack, s1 = _accel(
            P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3
        )
        if mode == 0:
            if s1 >= STATUS_PAINLEVE_NONE:
                return mode, s1
            if slack < 0.0:
                # Break-away, opposite to the friction that could no longer hold the slider.
                mode = -1.0 if F > 0.0 else 1.0
                a1, a2, a3, _, _, _, _, _, slack, s1 = _accel(
                    P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3
                )
        n0, n1, n2, n3, n4, n5, st, k2, k3, k4 = _rk4_from(
            P, C, x0, x1, x2, x3, x4, x5, a1, a2, a3, s1, mode, u1, u2, u3, remaining
        )
        if st >= STATUS_PAINLEVE_NONE:
            return mode, st
        g_end = _event(P, C, n0, n1, n2, n3, n4, n5, mode, u1, u2, u3)
        if _holds(g_end, mode) or remaining == 0.0:
            x[0], x[1], x[2], x[3], x[4], x[5] = n0, n1, n2, n3, n4, n5
            return mode, STATUS_OK
        # An event lies in (0, remaining]: bracket [lo, hi], the mode holding at lo and failing
        # at hi; the state at hi is kept (it is where the step ends).
        lo = 0.0
        g_lo = slack  # the event function at x: _accel's slack is _event's value
        hi = remaining
        g_hi = g_end
        if not _holds(g_lo, mode):
            # Just left a transition (g = 0 at the start): find a point where the mode holds.
            probe = remaining
            found = False
            for _k in range(40):
                probe *= 0.5
                p0, p1, p2, p3, p4, p5, _s, _b, _c, _d = _rk4_from(
                    P, C, x0, x1, x2, x3, x4, x5, a1, a2, a3, s1, mode, u1, u2, u3, probe
                )
                gp = _event(P, C, p0, p1, p2, p3, p4, p5, mode, u1, u2, u3)
                if _holds(gp, mode):
                    lo = probe
                    g_lo = gp
                    found = True
                    break
            if not found:
                return mode, STATUS_EVENT_LIMIT
        located = False
        if mode != 0.0 and g_lo > 0.0:
            # Sliding to rest, the common event: Newton on the RK4 map from the dense output's
            # root, with g' = mode * ddq3 at each trial state; accepted once its correction is
            # below EVENT_TOL of the step. Any step outside the bracket hands over to Illinois.
            t = remaining * _dense_root(g_lo, g_end, a3, k2, k3, k4, mode * remaining)
            for _k in range(MAX_NEWTON_ITERS):
                if not (lo < t < hi):
                    break
                p0, p1, p2, p3, p4, p5, _s, _b, _c, _d = _rk4_from(
                    P, C, x0, x1, x2, x3, x4, x5, a1, a2, a3, s1, mode, u1, u2, u3, t
                )
                gt = mode * p5
                if gt > 0.0:
                    lo = t
                    g_lo = gt
                else:
                    hi = t
                    g_hi = gt
                    n0, n1, n2, n3, n4, n5 = p0, p1, p2, p3, p4, p5
                dg = mode * _accel(P, C, p0, p1, p2, p3, p4, p5, mode, u1, u2, u3)[2]
                if not dg < 0.0:
                    break  # not a simple crossing here: leave it to the bracketing method
                correction = -gt / dg
                if abs(correction) <= EVENT_TOL * h:
                    hi = t
                    n0, n1, n2, n3, n4, n5 = p0, p1, p2, p3, p4, p5
                    located = True
                    break
                t += correction
        side = 0
        for _k in range(MAX_ROOT_ITERS):
            if located or hi - lo <= EVENT_TOL * h:
                break
            t = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
            if not (lo < t < hi):
                t = 0.5 * (lo + hi)
            p0, p1, p2, p3, p4, p5, _s, _b, _c, _d = _rk4_from(
                P, C, x0, x1, x2, x3, x4, x5, a1, a2, a3, s1, mode, u1, u2, u3, t
            )
            gt = _event(P, C, p0, p1, p2, p3, p4, p5, mode, u1, u2, u3)
            if _holds(gt, mode):
                lo = t
                g_lo = gt
                if side == 1:
                    g_hi *= 0.5  # Illinois: halve the stale end
                side = 1
            else:
                hi = t
                g_hi = gt
                n0, n1, n2, n3, n4, n5 = p0, p1, p2, p3, p4, p5
                if side == -1:
                    g_lo *= 0.5
                side = -1
        x[0], x[1], x[2], x[3], x[4], x[5] = n0, n1, n2, n3, n4, n5
        remaining -= hi
        if remaining < 0.0:
            remaining = 0.0
        if mode != 0:
            x[5] = 0.0  # the slider has come to rest; the stiction test runs next
            mode = 0.0
        else:
            acc = _accel(P, C, x[0], x[1], x[2], x[3], x[4], x[5], 0.0, u1, u2, u3)
            mode = -1.0 if acc[4] > 0.0 else 1.0
    return mode, STATUS_EVENT_LIMIT


@_jit
def control_step(P, C, x, mode, u, dt, n_sub, out, want_out):  # type: ignore[no-untyped-def]
    """One control period on one state. x (6,) in place, u (3,), out (N_OUT,).

    On a physics failure (Painlevé case, singular system, non-finite state, stick/slip chatter
    beyond MAX_EVENTS in one physics step) the state and mode are restored to their values
    before the call, the status says why, and out holds NaN (p_defined 0, stuck as at the start).
    Out of travel is checked at the end of the period. Returns (mode, status).
    """
    r = control_step_trig(P, C, x, mode, u, dt, n_sub, out, want_out)
    return r[0], r[1]


@_jit
def control_step_trig(P, C, x, mode, u, dt, n_sub, out, want_out):  # type: ignore[no-untyped-def]
    """:func:`control_step`, also returning (cos q1, sin q1, cos q2, sin q2) of the final state
    (where ``want_out``; NaN otherwise): the end-of-step outputs evaluate them anyway, and the
    observation needs them. Returns (mode, status, cos q1, sin q1, cos q2, sin q2)."""
    s0, s1, s2, s3, s4, s5 = x[0], x[1], x[2], x[3], x[4], x[5]
    mode0 = mode
    h = dt / n_sub
    status = STATUS_OK
    for _ in range(n_sub):
        mode, st = _advance(P, C, x, mode, u[0], u[1], u[2], h)
        if st != STATUS_OK:
            status = st
            break
    finite = True
    for i in range(6):
        if not math.isfinite(x[i]):
            finite = False
    if status >= STATUS_PAINLEVE_NONE or not finite:
        x[0], x[1], x[2], x[3], x[4], x[5] = s0, s1, s2, s3, s4, s5
        trig = (math.nan, math.nan, math.nan, math.nan)
        if want_out:
            # The step was undone: no outputs of its end; stuck as at its (restored) start.
            for j in range(N_OUT):
                out[j] = math.nan
            out[O_P_DEFINED] = 0.0
            out[O_STUCK] = 1.0 if (P[P_FRIC] == FRIC_COULOMB and mode0 == 0) else 0.0
            trig = (math.cos(s0), math.sin(s0), math.cos(s1), math.sin(s1))
        if finite:
            return mode0, status, trig[0], trig[1], trig[2], trig[3]
        return mode0, STATUS_NONFINITE, trig[0], trig[1], trig[2], trig[3]
    trig = (math.nan, math.nan, math.nan, math.nan)
    if want_out:
        q1, q2, q3, v1, v2, v3 = x[0], x[1], x[2], x[3], x[4], x[5]
        a1, a2, a3, N, F, e1, e2, e3, _sl, st = _accel(
            P, C, q1, q2, q3, v1, v2, v3, mode, u[0], u[1], u[2]
        )
        # The same calls as in the inlined _model above: the compiler evaluates them once.
        trig = (math.cos(q1), math.sin(q1), math.cos(q2), math.sin(q2))
        out[0] = N
        if abs(N) > N_EPS:
            out[1] = q3 + P[P_IC3] * a2 / N
            out[2] = 1.0
        else:
            out[1] = math.nan
            out[2] = 0.0
        out[3] = F
        out[4] = 1.0 if (P[P_FRIC] == FRIC_COULOMB and mode == 0) else 0.0
        out[5] = e1
        out[6] = e2
        out[7] = e3
        out[8] = a1
        out[9] = a2
        out[10] = a3
        if st >= STATUS_PAINLEVE_NONE:
            status = st
    if status == STATUS_OK and (x[2] < P[P_Q3MIN] or x[2] > P[P_Q3MAX]):
        status = STATUS_OUT_OF_TRAVEL
    return mode, status, trig[0], trig[1], trig[2], trig[3]


#: Chunks of rows per parallel batch step (a compile-time constant: numba cannot cache a
#: function that asks for the thread count).
_N_CHUNKS = 64


@_jit
def _step_rows(lo, hi, P, C, X, modes, U, dt, n_sub, out, status, want_out):  # type: ignore[no-untyped-def]
    for i in range(lo, hi):
        m, st = control_step(P[i], C[i], X[i], modes[i], U[i], dt, n_sub, out[i], want_out)
        modes[i] = m
        status[i] = st


def _step_batch_py(P, C, X, modes, U, dt, n_sub, out, status, want_out):  # type: ignore[no-untyped-def]
    """Step every row of a batch: P (n, NP), C (n, NC), X (n, 6), modes (n,), U (n, 3)."""
    _step_rows(0, X.shape[0], P, C, X, modes, U, dt, n_sub, out, status, want_out)


def _step_batch_parallel_py(P, C, X, modes, U, dt, n_sub, out, status, want_out):  # type: ignore[no-untyped-def]
    """``step_batch`` on numba's threads.

    Rows go in _N_CHUNKS contiguous chunks (several per thread, for balance when events make rows
    slower) to a function without reference counting: slicing rows inside the parallel loop
    itself would update the arrays' shared reference counts from every thread at once, and that
    contention cancelled the second thread's gain entirely.
    """
    n = X.shape[0]
    n_chunks = min(n, _N_CHUNKS)
    for c in nb.prange(n_chunks):
        _step_rows(
            (c * n) // n_chunks,
            ((c + 1) * n) // n_chunks,
            P,
            C,
            X,
            modes,
            U,
            dt,
            n_sub,
            out,
            status,
            want_out,
        )


step_batch = jit(_nrt=False)(_step_batch_py)
step_batch_parallel = jit(parallel=True)(_step_batch_parallel_py)


def step(
    P: NDArray[np.float64],
    C: NDArray[np.float64],
    x: NDArray[np.float64],
    mode: float,
    u: NDArray[np.float64],
    dt: float,
    n_sub: int,
    out: NDArray[np.float64],
) -> tuple[float, int]:
    """One control period for one state (x is updated in place). Returns (mode, status)."""
    m, st = control_step(P, C, x, float(mode), u, float(dt), int(n_sub), out, True)
    return float(m), int(st)
