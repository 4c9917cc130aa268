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
root of the step's dense output and using ``ddq3`` of each trial state as the derivative (a few
RK4 steps per event, fewer than the regula falsi it replaced); any trial outside the bracket, and
every stiction event, goes to Illinois regula falsi on the bracket.

The ``paper`` friction model is integrated as printed (``sign(dq3)`` in every stage, no events):
it is discontinuous at ``dq3 = 0``, and the fixed-step solution chatters there.

All functions are compiled; the batch step runs every state of a batch in one call, with no
Python-level work per stage and no allocation in the inner loop. ``speculate_block`` is the
vectorized event-free step of a block of rows that the vector env runs first, and
``locate_block`` the vectorized step with one located event that it runs on the rows the first
left (see there).
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np
from numpy.typing import NDArray

from prismatic_arm._jit import F8, entries, jit
from prismatic_arm._sincos import sincos
from prismatic_arm.dynamics import (
    N_CONTROL,
    N_EPS,
    STATUS_EVENT_LIMIT,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_OUT_OF_TRAVEL,
    _accel,
    contact_forces,
)
from prismatic_arm.params import FRIC_COULOMB, N_PARAMS, P_FRIC, P_IC3, P_Q3MAX, P_Q3MIN

# Statuses from STATUS_NONFINITE up are failures of a physics step (the right-hand side never
# returns STATUS_OUT_OF_TRAVEL, which is checked at the end of a control period).

# No reference counting (_nrt=False): nothing here allocates, and the refcount traffic of passing
# arrays between compiled functions cost as much as the arithmetic. Typed as Any for mypy.
#
# Compile time: numba optimizes and generates machine code for each compiled function together
# with everything it calls, so every layer of calls above the kernel pays for the whole kernel
# again. Small functions of the right-hand side are inlined by LLVM (_jit_inline: forceinline,
# LLVM's alwaysinline; numba's own inline="always" re-typed every inlined copy, and made the first
# step take minutes); thin layers with one or two callers are inlined by numba before typing
# (_jit_layer: inline="always"), so that they are no layer of their own.
_jit: Any = jit(fastmath=False, _nrt=False)
_jit_inline: Any = jit(fastmath=False, _nrt=False, forceinline=True)
_jit_layer: Any = jit(fastmath=False, _nrt=False, inline="always")

# Event location: stop when the bracket is below this fraction of the physics step.
EVENT_TOL = 1e-12
# Stick/slip events located in one physics step before the step is undone as chatter
# (STATUS_EVENT_LIMIT): a slider that stops, sticks and breaks free again more often than this
# within one step is a model artefact (the break-away dead band ended the one case that did it).
MAX_EVENTS = 16
# Iterations of the bracketing method: bisection alone takes the bracket from a whole step to
# EVENT_TOL in log2(1 / EVENT_TOL) = 40 halvings; the rest is room for Illinois steps that shrink
# it less. Unconverged, the event is placed at the bracket's end past the root (hi), so the new
# mode always starts on its own side.
MAX_ROOT_ITERS = 60
# Newton steps from the dense output's root before the bracketing method takes over: Newton
# converges quadratically from that start (a few steps when it works), so more steps than this
# mean it is not converging.
MAX_NEWTON_ITERS = 8
# Safeguarded Newton iterations on the dense output's cubic (_dense_root).
DENSE_ROOT_ITERS = 12

# Layout of the per-step output row.
O_N, O_P, O_P_DEFINED, O_FRICTION, O_STUCK, O_M01, O_M12, O_F23, O_A1, O_A2, O_A3 = range(11)
O_N1, O_N2 = 11, 12  # the bearing's contact forces (dynamics.contact_forces)
N_OUT = 13


@_jit
def _rk4(P, C, x, mode, u, h):  # type: ignore[no-untyped-def]
    """One RK4 step of length h in a fixed friction mode from the state x (a 6-tuple) under the
    efforts u (a 3-tuple). Returns (x', status)."""
    x0, x1, x2, x3, x4, x5 = x
    u1, u2, u3 = u
    a1, a2, a3, _, _, _, _, _, _, s1 = _accel(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3)
    n0, n1, n2, n3, n4, n5, st, _b, _c, _d = _rk4_from(P, C, x, (a1, a2, a3), s1, mode, u, h)
    return n0, n1, n2, n3, n4, n5, st


@_jit
def _rk4_from(P, C, x, a, s1, mode, u, h):  # type: ignore[no-untyped-def]
    """:func:`_rk4_body` as a function of its own (the scalar stepper calls it from several
    places; inlining each would multiply its compile time)."""
    return _rk4_body(P, C, x, a, s1, mode, u, h)


@_jit_inline
def _rk4_body(P, C, x, a, s1, mode, u, h):  # type: ignore[no-untyped-def]
    """:func:`_rk4` given its first stage: the accelerations a = (a1, a2, a3) and status s1 at
    x. State, accelerations and efforts travel as tuples (of scalars: LLVM keeps them in
    registers, and the vectorized block step's lanes stay vectorized).

    The event location takes several RK4 steps of different lengths from the same state in the
    same mode; their first stage is the same, and is computed once. Also returns the slider's
    acceleration at the other three stages, for the step's dense output (:func:`_dense_root`).
    """
    x0, x1, x2, x3, x4, x5 = x
    a1, a2, a3 = a
    u1, u2, u3 = u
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
    c1, c2, c3 = _dense_cubic(k1, k2, k3, k4)
    lo = 0.0
    hi = 1.0
    th = g0 / (g0 - g1)
    for _ in range(DENSE_ROOT_ITERS):
        lo, hi, nxt = _dense_root_pass(g0, sh, c1, c2, c3, th, lo, hi)
        if abs(nxt - th) <= 1e-15:
            return nxt
        th = nxt
    return th


@_jit_inline
def _dense_cubic(k1, k2, k3, k4):  # type: ignore[no-untyped-def]
    """The coefficients (c1, c2, c3) of :func:`_dense_root`'s cubic from the slider's stage
    accelerations k1..k4."""
    return k1, -1.5 * k1 + (k2 + k3) - 0.5 * k4, (2.0 / 3.0) * (k1 - (k2 + k3) + k4)


@_jit_inline
def _dense_root_pass(g0, sh, c1, c2, c3, th, lo, hi):  # type: ignore[no-untyped-def]
    """One safeguarded Newton iteration of :func:`_dense_root` from th in the bracket [lo, hi]:
    (lo, hi, next iterate). Selects rather than branches, for the lanes of locate_block."""
    gt = g0 + sh * (th * (c1 + th * (c2 + th * c3)))
    pos = gt > 0.0
    lo = th if pos else lo
    hi = hi if pos else th
    dg = sh * (c1 + th * (2.0 * c2 + th * 3.0 * c3))
    nxt = th - gt / dg if dg != 0.0 else 0.5 * (lo + hi)
    nxt = nxt if (lo < nxt) & (nxt < hi) else 0.5 * (lo + hi)
    return lo, hi, nxt


@_jit
def _accel_at(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3):  # type: ignore[no-untyped-def]
    """``dynamics._accel`` as a call, for the event location's occasional right-hand sides: each
    inlined copy costs compile time in every function above it (see the note on _jit_layer)."""
    return _accel(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3)


@_jit
def _event(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3):  # type: ignore[no-untyped-def]
    """Event function: positive while the current friction mode holds."""
    if mode != 0:
        return mode * x5
    return _accel_at(P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3)[8]


@_jit_inline
def _holds(g, mode):  # type: ignore[no-untyped-def]
    """Whether the friction mode holds where the event function is g: sliding while g > 0,
    stuck while the slack g >= 0. At the state kept after an event it fails strictly, so the
    new mode is consistent there (at slack == 0 the slider's acceleration is zero up to
    round-off, and could point against the break-away direction). No short-circuit operators,
    so that loops over rows can vectorize."""
    return (g > 0.0) | ((mode == 0.0) & (g >= 0.0))


@_jit
def _advance(P, C, x, mode, u1, u2, u3, h):  # type: ignore[no-untyped-def]
    """Advance x (in place, shape (6,)) by h. Returns (mode, status).

    Without Coulomb friction this is one RK4 step (:func:`_rk4`): the first pass of the loop,
    which accepts its end without looking for events.
    """
    coulomb = P[P_FRIC] == FRIC_COULOMB
    remaining = h
    for _ in range(MAX_EVENTS):
        x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
        # First RK4 stage at x in the mode that holds from x, shared by every RK4 step below.
        a1, a2, a3, _, F, _, _, _, slack, s1 = _accel(
            P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3
        )
        if coulomb and mode == 0:
            if s1 >= STATUS_NONFINITE:
                return mode, s1
            if slack < 0.0:
                # Break-away, opposite to the friction that could no longer hold the slider.
                mode = -1.0 if F > 0.0 else 1.0
                a1, a2, a3, _, _, _, _, _, slack, s1 = _accel_at(
                    P, C, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3
                )
        n0, n1, n2, n3, n4, n5, st, k2, k3, k4 = _rk4_from(
            P, C, (x0, x1, x2, x3, x4, x5), (a1, a2, a3), s1, mode, (u1, u2, u3), remaining
        )
        if st >= STATUS_NONFINITE:
            return mode, st
        if not coulomb:
            x[0], x[1], x[2], x[3], x[4], x[5] = n0, n1, n2, n3, n4, n5
            return mode, STATUS_OK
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
                    P, C, (x0, x1, x2, x3, x4, x5), (a1, a2, a3), s1, mode, (u1, u2, u3), probe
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
                    P, C, (x0, x1, x2, x3, x4, x5), (a1, a2, a3), s1, mode, (u1, u2, u3), t
                )
                gt = mode * p5
                if gt > 0.0:
                    lo = t
                    g_lo = gt
                else:
                    hi = t
                    g_hi = gt
                    n0, n1, n2, n3, n4, n5 = p0, p1, p2, p3, p4, p5
                dg = mode * _accel_at(P, C, p0, p1, p2, p3, p4, p5, mode, u1, u2, u3)[2]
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
                P, C, (x0, x1, x2, x3, x4, x5), (a1, a2, a3), s1, mode, (u1, u2, u3), t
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
            acc = _accel_at(P, C, x[0], x[1], x[2], x[3], x[4], x[5], 0.0, u1, u2, u3)
            mode = -1.0 if acc[4] > 0.0 else 1.0
    return mode, STATUS_EVENT_LIMIT


@_jit_inline
def _outputs(P, q3, mode, a1, a2, a3, N, F, e1, e2, e3):  # type: ignore[no-untyped-def]
    """The per-step output row (O_* layout) from the end-of-step right-hand side."""
    defined = abs(N) > N_EPS
    p = q3 + P[P_IC3] * a2 / N if defined else math.nan
    stuck = 1.0 if (P[P_FRIC] == FRIC_COULOMB) & (mode == 0.0) else 0.0
    N1, N2 = contact_forces(P, N, a2)
    return N, p, 1.0 if defined else 0.0, F, stuck, e1, e2, e3, a1, a2, a3, N1, N2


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


@_jit_layer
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
    if status >= STATUS_NONFINITE or not finite:
        x[0], x[1], x[2], x[3], x[4], x[5] = s0, s1, s2, s3, s4, s5
        trig = (math.nan, math.nan, math.nan, math.nan)
        if want_out:
            # The step was undone: no outputs of its end; stuck as at its (restored) start.
            for j in range(N_OUT):
                out[j] = math.nan
            out[O_P_DEFINED] = 0.0
            out[O_STUCK] = 1.0 if (P[P_FRIC] == FRIC_COULOMB and mode0 == 0) else 0.0
            sa, ca = sincos(s0)
            sb, cb = sincos(s1)
            trig = (ca, sa, cb, sb)
        if finite:
            return mode0, status, trig[0], trig[1], trig[2], trig[3]
        return mode0, STATUS_NONFINITE, trig[0], trig[1], trig[2], trig[3]
    trig = (math.nan, math.nan, math.nan, math.nan)
    if want_out:
        q1, q2, q3, v1, v2, v3 = x[0], x[1], x[2], x[3], x[4], x[5]
        a1, a2, a3, N, F, e1, e2, e3, _sl, st = _accel(
            P, C, q1, q2, q3, v1, v2, v3, mode, u[0], u[1], u[2]
        )
        # The same as in the inlined _model above: the compiler evaluates them once.
        sa, ca = sincos(q1)
        sb, cb = sincos(q2)
        trig = (ca, sa, cb, sb)
        o = _outputs(P, q3, mode, a1, a2, a3, N, F, e1, e2, e3)
        for j in range(N_OUT):
            out[j] = o[j]
        if st >= STATUS_NONFINITE:
            status = st
    if status == STATUS_OK and (x[2] < P[P_Q3MIN] or x[2] > P[P_Q3MAX]):
        status = STATUS_OUT_OF_TRAVEL
    return mode, status, trig[0], trig[1], trig[2], trig[3]


# ---- The vectorized speculative step of a block of rows ----
#
# A batch of rows is stepped LANES at a time by one loop over lanes that LLVM vectorizes (AVX2 or
# AVX-512: 4 lanes of doubles). The lanes' inputs and results lie in one scratch vector B, row r of
# the block layout at B[r * LANES : (r + 1) * LANES]; one array with offsets fixed at compile
# time is what lets LLVM prove that the loop's loads and stores do not overlap. The loop runs
# the very functions of the scalar stepper (_accel, _rk4_body, _outputs, sincos), so a lane's
# result has the bits the scalar stepper gives. It is speculative: it assumes the control period
# has no stick/slip event inside it and no failure (a stuck slider breaking free at its start
# is no event: the new efforts decide it there), and clears the lane's B_VALID where that does
# not hold; those rows go through locate_block (one located event, in lanes), and the rows that
# one leaves are stepped again by control_step_trig. The period's first RK4 step is the same in
# both (_first_step): the block step keeps it in the first-step rows below, and locate_block
# starts from them (take_first_step gathers them with the rows).

#: Lanes of a block. 32 rather than 64: a block's scratch (T_ROWS rows of LANES doubles) then
#: takes 24 KiB, not 48, beside the rows' arrays in the L1 cache.
LANES = 32
B_X = 0  # (6) state in, the state at the end of the period out
B_P = B_X + 6  # (N_PARAMS) packed parameters
B_C = B_P + N_PARAMS  # (N_CONTROL) packed in-the-loop law
B_MODE = B_C + N_CONTROL  # (1) friction mode: in, and out (a break-away at the start)
B_U = B_MODE + 1  # (3) efforts added to the law
B_OUT = B_U + 3  # (N_OUT) outputs at the end of the period, O_* layout
B_TRIG = B_OUT + N_OUT  # (4) cos q1, sin q1, cos q2, sin q2 at the end
B_STATUS = B_TRIG + 4  # (1) STATUS_OK or STATUS_OUT_OF_TRAVEL
B_VALID = B_STATUS + 1  # (1) 1.0 in, 0.0 out where the lane must be stepped by the scalar path
B_ROWS = B_VALID + 1
# The event block's work rows (locate_block), after the rows above: its lanes carry these from
# one of its loops over lanes to the next. The first-step rows (E_A, E_S1, E_GLO, E_GHI, E_C1..
# E_C3, E_STATE; B_MODE) hold the period's first RK4 step (_put_first_step), with E_X0 its
# start and E_N its end.
E_X0 = B_ROWS  # (6) the state at the start of the period
E_A = E_X0 + 6  # (3) first-stage accelerations, in the mode after a break-away
E_S1 = E_A + 3  # (1) first-stage status
E_LO = E_S1 + 1  # (1) the event's bracket [lo, hi], lo where the mode holds
E_HI = E_LO + 1  # (1)
E_GLO = E_HI + 1  # (1) the event function at lo and at hi (first step: at 0 and h)
E_GHI = E_GLO + 1  # (1)
E_T = E_GHI + 1  # (1) Newton's trial time
E_N = E_T + 1  # (6) the state kept at hi (the RK4 map from the start over hi)
E_STATE = E_N + 6  # (1) E_* below (first step: E_SCALAR where it failed, else E_DONE)
# The dense output's root (_dense_root's iterates, one pass over the lanes per iteration): the
# cubic's coefficients c1..c3 (of the first step), its value g0 at 0 and scale sh, the iterate
# and its bracket, the result where converged, and 1.0 while iterating.
E_C1 = E_STATE + 1
E_C2 = E_C1 + 1
E_C3 = E_C2 + 1
E_G0 = E_C3 + 1
E_SH = E_G0 + 1
E_TH = E_SH + 1
E_THLO = E_TH + 1
E_THHI = E_THLO + 1
E_RES = E_THHI + 1
E_GOING = E_RES + 1
E_ROWS = E_GOING + 1
E_DONE, E_LOCATING, E_LOCATED, E_BRACKETED, E_SCALAR = 0.0, 1.0, 2.0, 3.0, -1.0


@_jit_inline
def _lane_get6(B, row, i):  # type: ignore[no-untyped-def]
    """Rows row .. row + 5 of lane i, as a 6-tuple (a state)."""
    L = LANES
    return (
        B[row * L + i], B[(row + 1) * L + i], B[(row + 2) * L + i],
        B[(row + 3) * L + i], B[(row + 4) * L + i], B[(row + 5) * L + i],
    )  # fmt: skip


@_jit_inline
def _lane_x(B, i):  # type: ignore[no-untyped-def]
    """Lane i's state (q1, q2, q3, dq1, dq2, dq3)."""
    return _lane_get6(B, B_X, i)


@_jit_inline
def _lane_p(B, i):  # type: ignore[no-untyped-def]
    """Lane i's packed parameters, as a tuple (N_PARAMS = 17 entries)."""
    L = LANES
    return (
        B[(B_P + 0) * L + i], B[(B_P + 1) * L + i], B[(B_P + 2) * L + i],
        B[(B_P + 3) * L + i], B[(B_P + 4) * L + i], B[(B_P + 5) * L + i],
        B[(B_P + 6) * L + i], B[(B_P + 7) * L + i], B[(B_P + 8) * L + i],
        B[(B_P + 9) * L + i], B[(B_P + 10) * L + i], B[(B_P + 11) * L + i],
        B[(B_P + 12) * L + i], B[(B_P + 13) * L + i], B[(B_P + 14) * L + i],
        B[(B_P + 15) * L + i], B[(B_P + 16) * L + i],
    )  # fmt: skip


@_jit_inline
def _lane_c(B, i):  # type: ignore[no-untyped-def]
    """Lane i's packed law, as a tuple (N_CONTROL = 11 entries)."""
    L = LANES
    return (
        B[(B_C + 0) * L + i], B[(B_C + 1) * L + i], B[(B_C + 2) * L + i],
        B[(B_C + 3) * L + i], B[(B_C + 4) * L + i], B[(B_C + 5) * L + i],
        B[(B_C + 6) * L + i], B[(B_C + 7) * L + i], B[(B_C + 8) * L + i],
        B[(B_C + 9) * L + i], B[(B_C + 10) * L + i],
    )  # fmt: skip


@_jit_inline
def _lane_inputs(B, i):  # type: ignore[no-untyped-def]
    """Lane i's packed parameters and law (tuples), friction mode and efforts (u1, u2, u3)."""
    L = LANES
    u = (B[B_U * L + i], B[(B_U + 1) * L + i], B[(B_U + 2) * L + i])
    return _lane_p(B, i), _lane_c(B, i), B[B_MODE * L + i], u


@_jit_inline
def _lane_put6(B, row, i, v):  # type: ignore[no-untyped-def]
    """Write the 6-tuple v into rows row .. row + 5 of lane i (a state)."""
    L = LANES
    v0, v1, v2, v3, v4, v5 = v
    B[row * L + i] = v0
    B[(row + 1) * L + i] = v1
    B[(row + 2) * L + i] = v2
    B[(row + 3) * L + i] = v3
    B[(row + 4) * L + i] = v4
    B[(row + 5) * L + i] = v5


@_jit_inline
def _select6(cond, a, b):  # type: ignore[no-untyped-def]
    """The 6-tuple a where cond, else b: six selects (no branch, so the lane loop vectorizes)."""
    a0, a1, a2, a3, a4, a5 = a
    b0, b1, b2, b3, b4, b5 = b
    return (
        a0 if cond else b0, a1 if cond else b1, a2 if cond else b2,
        a3 if cond else b3, a4 if cond else b4, a5 if cond else b5,
    )  # fmt: skip


@_jit
def fill_lane(B, i, P, C, x, mode, u1, u2, u3):  # type: ignore[no-untyped-def]
    """Put one row's inputs into lane i of the block B, and mark the lane valid."""
    L = LANES
    for j in range(6):
        B[(B_X + j) * L + i] = x[j]
    for j in range(N_PARAMS):
        B[(B_P + j) * L + i] = P[j]
    for j in range(N_CONTROL):
        B[(B_C + j) * L + i] = C[j]
    B[B_MODE * L + i] = mode
    B[B_U * L + i] = u1
    B[(B_U + 1) * L + i] = u2
    B[(B_U + 2) * L + i] = u3
    B[B_VALID * L + i] = 1.0


@_jit
def copy_lane(B, src, dst):  # type: ignore[no-untyped-def]
    """Copy lane src into lane dst, invalid (padding: finite where src is, never read back)."""
    L = LANES
    for r in range(E_ROWS):
        B[r * L + dst] = B[r * L + src]
    B[B_VALID * L + dst] = 0.0


@_jit
def take_first_step(B, dst, src_block, src):  # type: ignore[no-untyped-def]
    """Into lane dst of B, whose inputs fill_lane has put there (the state at the period's
    start included), the first-step rows of lane src of ``src_block`` after speculate_block:
    the friction mode after a break-away, the first RK4 step, and its end state (n_sub == 1:
    the block step's state out), for locate_block."""
    L = LANES
    B[B_MODE * L + dst] = src_block[B_MODE * L + src]
    for r in (E_A, E_A + 1, E_A + 2, E_S1, E_GLO, E_GHI, E_C1, E_C2, E_C3, E_STATE):
        B[r * L + dst] = src_block[r * L + src]
    for j in range(6):
        B[(E_X0 + j) * L + dst] = B[(B_X + j) * L + dst]
        B[(E_N + j) * L + dst] = src_block[(B_X + j) * L + src]


@_jit
def _finish_block(B):  # type: ignore[no-untyped-def]
    """The end of a block's control period, for every lane: the outputs, trig and status at the
    state in B_X (in the mode of B_MODE), and B_VALID cleared where that state is not finite,
    the mode does not hold there, or the right-hand side failed."""
    L = LANES
    for i in range(L):
        p = _lane_p(B, i)
        c = _lane_c(B, i)
        mode = B[B_MODE * L + i]
        q1, q2, q3, v1, v2, v3 = _lane_x(B, i)
        a1, a2, a3, N, F, e1, e2, e3, slack, st = _accel(
            p, c, q1, q2, q3, v1, v2, v3, mode, B[B_U * L + i], B[(B_U + 1) * L + i],
            B[(B_U + 2) * L + i],
        )  # fmt: skip
        coulomb = p[P_FRIC] == FRIC_COULOMB
        finite = (
            math.isfinite(q1) & math.isfinite(q2) & math.isfinite(q3)
            & math.isfinite(v1) & math.isfinite(v2) & math.isfinite(v3)
        )  # fmt: skip
        ok = finite & (not (coulomb & (not _holds(slack, mode)))) & (st < STATUS_NONFINITE)
        o = _outputs(p, q3, mode, a1, a2, a3, N, F, e1, e2, e3)
        B[B_OUT * L + i] = o[0]
        B[(B_OUT + 1) * L + i] = o[1]
        B[(B_OUT + 2) * L + i] = o[2]
        B[(B_OUT + 3) * L + i] = o[3]
        B[(B_OUT + 4) * L + i] = o[4]
        B[(B_OUT + 5) * L + i] = o[5]
        B[(B_OUT + 6) * L + i] = o[6]
        B[(B_OUT + 7) * L + i] = o[7]
        B[(B_OUT + 8) * L + i] = o[8]
        B[(B_OUT + 9) * L + i] = o[9]
        B[(B_OUT + 10) * L + i] = o[10]
        B[(B_OUT + 11) * L + i] = o[11]
        B[(B_OUT + 12) * L + i] = o[12]
        sa, ca = sincos(q1)
        sb, cb = sincos(q2)
        B[B_TRIG * L + i] = ca
        B[(B_TRIG + 1) * L + i] = sa
        B[(B_TRIG + 2) * L + i] = cb
        B[(B_TRIG + 3) * L + i] = sb
        out_of_travel = (q3 < p[P_Q3MIN]) | (q3 > p[P_Q3MAX])
        B[B_STATUS * L + i] = float(STATUS_OUT_OF_TRAVEL) if out_of_travel else float(STATUS_OK)
        B[B_VALID * L + i] = B[B_VALID * L + i] if ok else 0.0


@_jit_inline
def _break_away(p, c, x, mode, u, a, F, slack, s1, allowed):  # type: ignore[no-untyped-def]
    """As in _advance: a stuck slider that the efforts break free (``allowed``: stuck, and its
    first stage did not fail; slack < 0) slides from the start, in the direction of the force it
    was held against. Returns (mode, (a1, a2, a3), slack, status) of the first stage in the mode
    that holds, with selects rather than branches, for loops over lanes."""
    x0, x1, x2, x3, x4, x5 = x
    u1, u2, u3 = u
    brk = allowed & (slack < 0.0)
    new_mode = (-1.0 if F > 0.0 else 1.0) if brk else mode
    b1, b2, b3, _, _, _, _, _, t_slack, t1 = _accel(
        p, c, x0, x1, x2, x3, x4, x5, new_mode, u1, u2, u3
    )
    a1, a2, a3 = a
    return (
        new_mode,
        (b1 if brk else a1, b2 if brk else a2, b3 if brk else a3),
        t_slack if brk else slack,
        t1 if brk else s1,
    )


@_jit_inline
def _stage(p, c, x, mode, u):  # type: ignore[no-untyped-def]
    """The first RK4 stage at x (a 6-tuple) in ``mode`` under efforts u: ((a1, a2, a3), F, slack,
    status, failed, coulomb); ``failed`` where a stuck slider's right-hand side failed there
    (_advance returns then)."""
    x0, x1, x2, x3, x4, x5 = x
    u1, u2, u3 = u
    a1, a2, a3, _, F, _, _, _, slack, s1 = _accel(p, c, x0, x1, x2, x3, x4, x5, mode, u1, u2, u3)
    coulomb = p[P_FRIC] == FRIC_COULOMB
    failed = coulomb & (mode == 0.0) & (s1 >= STATUS_NONFINITE)
    return (a1, a2, a3), F, slack, s1, failed, coulomb


@_jit_inline
def _first_stage(p, c, x, mode, u):  # type: ignore[no-untyped-def]
    """:func:`_stage` as _advance takes it, in the mode that holds from x (a stuck slider breaking
    free: :func:`_break_away`). Returns (mode, (a1, a2, a3), slack, status, failed, coulomb)."""
    a, F, slack, s1, failed, coulomb = _stage(p, c, x, mode, u)
    stuck = coulomb & (mode == 0.0)
    mode, a, slack, s1 = _break_away(p, c, x, mode, u, a, F, slack, s1, stuck & (not failed))
    return mode, a, slack, s1, failed, coulomb


@_jit_inline
def _first_step(p, c, x, mode, u, h):  # type: ignore[no-untyped-def]
    """The period's first RK4 step from x (a 6-tuple) over h, as _advance takes it: the first
    stage in the mode that holds (:func:`_first_stage`), then the rest of RK4. Returns (mode,
    (a1, a2, a3), slack, status of the first stage, fails, coulomb, the end state (6-tuple),
    (k2, k3, k4) of dq3); ``fails`` where a stage's right-hand side failed."""
    mode, a, slack, s1, fails, coulomb = _first_stage(p, c, x, mode, u)
    n0, n1, n2, n3, n4, n5, st, k2, k3, k4 = _rk4_body(p, c, x, a, s1, mode, u, h)
    fails = fails | (st >= STATUS_NONFINITE)
    return mode, a, slack, s1, fails, coulomb, (n0, n1, n2, n3, n4, n5), (k2, k3, k4)


@_jit_inline
def _put_first_step(B, i, mode, a, slack, s1, fails, n5, k):  # type: ignore[no-untyped-def]
    """Write lane i's first step (:func:`_first_step`) into its first-step rows: the mode, the
    first stage, the event function at the step's two ends (the stuck slider's slack at the
    start, mode * dq3 at the end), the cubic of the step's dense output (_dense_root's), and
    E_SCALAR where the step failed."""
    L = LANES
    a1, a2, a3 = a
    k2, k3, k4 = k
    B[B_MODE * L + i] = mode
    B[E_A * L + i] = a1
    B[(E_A + 1) * L + i] = a2
    B[(E_A + 2) * L + i] = a3
    B[E_S1 * L + i] = s1
    B[E_GLO * L + i] = slack
    B[E_GHI * L + i] = mode * n5
    c1, c2, c3 = _dense_cubic(a3, k2, k3, k4)
    B[E_C1 * L + i] = c1
    B[E_C2 * L + i] = c2
    B[E_C3 * L + i] = c3
    B[E_STATE * L + i] = E_SCALAR if fails else E_DONE


@_jit
def speculate_block(B, dt, n_sub):  # type: ignore[no-untyped-def]
    """One event-free control period of every lane of B (E_ROWS rows of LANES: see the block
    layout above); the period's first RK4 step stays in the first-step rows."""
    L = LANES
    h = dt / n_sub
    # The first physics step. A stuck slider that the new efforts break free slides from the
    # period's start.
    for i in range(L):
        p, c, mode, u = _lane_inputs(B, i)
        mode, a, slack, s1, fails, _, n, k = _first_step(p, c, _lane_x(B, i), mode, u, h)
        _put_first_step(B, i, mode, a, slack, s1, fails, n[5], k)
        _lane_put6(B, B_X, i, n)
        B[B_VALID * L + i] = 0.0 if fails else B[B_VALID * L + i]
    for _k in range(1, n_sub):
        for i in range(L):
            p, c, mode, u = _lane_inputs(B, i)
            x = _lane_x(B, i)
            a, _, slack, s1, failed, coulomb = _stage(p, c, x, mode, u)
            # The mode must hold at the end of the previous physics step (_event there).
            ok = (not failed) & (not (coulomb & (not _holds(slack, mode))))
            n0, n1, n2, n3, n4, n5, st, _b, _c, _d = _rk4_body(p, c, x, a, s1, mode, u, h)
            ok = ok & (st < STATUS_NONFINITE)
            _lane_put6(B, B_X, i, (n0, n1, n2, n3, n4, n5))
            B[B_VALID * L + i] = B[B_VALID * L + i] if ok else 0.0
    _finish_block(B)


@_jit
def locate_block(B, dt, n_sub):  # type: ignore[no-untyped-def]
    """One control period of every lane of B with at most one stick/slip event inside it: the
    slider sliding to rest, located as :func:`_advance` locates it (Newton on the RK4 map from
    the dense output's root), then at rest, breaking free or reversing for the rest of the
    period. The same functions and operations as :func:`_advance`, lane by lane, so a lane's
    result has the bits of the scalar stepper; loops over lanes that LLVM vectorizes, with
    selects in place of branches (Newton's passes run while any lane still iterates).

    The vector env runs it on the rows that :func:`speculate_block` could not take, gathered
    into full blocks with the period's first RK4 step that the block step took
    (:func:`take_first_step`: the first-step rows, E_X0 and E_N, which it starts from). A lane
    is left to the scalar path (B_VALID cleared) where its period needs more than this: the
    bracketing method, a stuck slider's event, a second event, a failure, or more than one
    physics step (``n_sub`` > 1: every lane).
    """
    L = LANES
    h = dt / n_sub
    if n_sub != 1:
        for i in range(L):
            B[B_VALID * L + i] = 0.0
        return
    # From the period's first (and, without an event, only) RK4 step, as _advance's first pass.
    for i in range(L):
        mode = B[B_MODE * L + i]
        coulomb = B[(B_P + P_FRIC) * L + i] == FRIC_COULOMB
        slack = B[E_GLO * L + i]
        # Sliding: the event function at the end is mode * dq3 (a stuck slider's is its slack
        # there, which _finish_block checks on the end state, as for speculate_block's lanes).
        g_end = B[E_GHI * L + i]
        sliding_event = coulomb & (mode != 0.0) & (not _holds(g_end, mode))
        # The mode must hold at the start (else _advance probes for a point where it does), and
        # Newton needs a strictly positive start.
        newton = sliding_event & _holds(slack, mode) & (slack > 0.0)
        fails = B[E_STATE * L + i] == E_SCALAR
        to_scalar = fails | (sliding_event & (not newton))
        # _dense_root's start: the cubic of the step's dense output (in E_C1..E_C3), and its
        # secant root.
        B[E_G0 * L + i] = slack
        B[E_SH * L + i] = mode * h
        B[E_TH * L + i] = slack / (slack - g_end)
        B[E_THLO * L + i] = 0.0
        B[E_THHI * L + i] = 1.0
        B[E_RES * L + i] = 0.0
        B[E_GOING * L + i] = 1.0
        B[E_LO * L + i] = 0.0
        B[E_HI * L + i] = h
        state = E_LOCATING if newton else E_DONE
        B[E_STATE * L + i] = E_SCALAR if to_scalar else state
    # _dense_root, a pass over the lanes per iteration: every pass runs (a dozen, of a few
    # flops), and a lane's iterate is frozen from the pass where the scalar function returns,
    # so each lane gets its bits.
    for _k in range(DENSE_ROOT_ITERS):
        for i in range(L):
            th = B[E_TH * L + i]
            lo = B[E_THLO * L + i]
            hi = B[E_THHI * L + i]
            going = B[E_GOING * L + i] == 1.0
            new_lo, new_hi, nxt = _dense_root_pass(
                B[E_G0 * L + i], B[E_SH * L + i], B[E_C1 * L + i], B[E_C2 * L + i],
                B[E_C3 * L + i], th, lo, hi,
            )  # fmt: skip
            conv = abs(nxt - th) <= 1e-15
            B[E_THLO * L + i] = new_lo if going else lo
            B[E_THHI * L + i] = new_hi if going else hi
            B[E_RES * L + i] = nxt if going & conv else B[E_RES * L + i]
            B[E_TH * L + i] = nxt if going & (not conv) else th
            B[E_GOING * L + i] = 0.0 if conv else B[E_GOING * L + i]
    for i in range(L):
        going = B[E_GOING * L + i] == 1.0
        B[E_T * L + i] = h * (B[E_TH * L + i] if going else B[E_RES * L + i])
    # Newton on the RK4 map, as _advance: a pass per iteration, while any lane still iterates.
    for _k in range(MAX_NEWTON_ITERS):
        iterating = False
        for i in range(L):
            iterating = iterating | (B[E_STATE * L + i] == E_LOCATING)
        if not iterating:
            break
        for i in range(L):
            p, c, mode, (u1, u2, u3) = _lane_inputs(B, i)
            x = _lane_get6(B, E_X0, i)
            a = (B[E_A * L + i], B[(E_A + 1) * L + i], B[(E_A + 2) * L + i])
            s1 = B[E_S1 * L + i]
            lo = B[E_LO * L + i]
            hi = B[E_HI * L + i]
            t = B[E_T * L + i]
            state = B[E_STATE * L + i]
            locating = state == E_LOCATING
            inside = (lo < t) & (t < hi)
            act = locating & inside
            p0, p1, p2, p3, p4, p5, _s, _b, _c, _d = _rk4_body(
                p, c, x, a, s1, mode, (u1, u2, u3), t
            )
            gt = mode * p5
            pos = gt > 0.0
            dg = mode * _accel(p, c, p0, p1, p2, p3, p4, p5, mode, u1, u2, u3)[2]
            simple = dg < 0.0
            correction = -gt / dg
            conv = act & simple & (abs(correction) <= EVENT_TOL * h)
            keep = (act & (not pos)) | conv  # the trial becomes the kept end of the bracket
            B[E_LO * L + i] = t if act & pos else lo
            B[E_GLO * L + i] = gt if act & pos else B[E_GLO * L + i]
            B[E_HI * L + i] = t if keep else hi
            B[E_GHI * L + i] = gt if act & (not pos) else B[E_GHI * L + i]
            trial = (p0, p1, p2, p3, p4, p5)
            _lane_put6(B, E_N, i, _select6(keep, trial, _lane_get6(B, E_N, i)))
            B[E_T * L + i] = t + correction if act & simple & (not conv) else t
            # Out of the bracket, or no simple crossing: _advance leaves it to the bracketing
            # method, which stops at once where the bracket is already below EVENT_TOL.
            left = locating & ((not inside) | (act & (not simple)))
            new_state = E_LOCATED if conv else (E_BRACKETED if left else state)
            B[E_STATE * L + i] = new_state
    # The rest of the period, from the event (the second pass of _advance's loop).
    for i in range(L):
        p, c, mode, (u1, u2, u3) = _lane_inputs(B, i)
        state = B[E_STATE * L + i]
        lo = B[E_LO * L + i]
        hi = B[E_HI * L + i]
        # Unconverged after MAX_NEWTON_ITERS, or handed over: the bracketing method's first
        # test accepts the bracket's end hi where the bracket is below EVENT_TOL.
        tight = hi - lo <= EVENT_TOL * h
        unfinished = (state == E_LOCATING) | (state == E_BRACKETED)
        located = (state == E_LOCATED) | (unfinished & tight)
        to_scalar = (state == E_SCALAR) | (unfinished & (not tight))
        n0, n1, n2, n3, n4, n5 = _lane_get6(B, E_N, i)
        remaining = h - hi
        remaining = 0.0 if remaining < 0.0 else remaining
        # At rest (mode 0, dq3 = 0), then the stiction test of the new first stage.
        rest = (n0, n1, n2, n3, n4, 0.0)
        m1, (r1, r2, r3), _, s1, fails, _ = _first_stage(p, c, rest, 0.0, (u1, u2, u3))
        w0, w1, w2, w3, w4, w5, st, _b, _c, _d = _rk4_body(
            p, c, rest, (r1, r2, r3), s1, m1, (u1, u2, u3), remaining
        )
        fails = fails | (st >= STATUS_NONFINITE)
        # A slider that slides again must not stop again within the period (a second event);
        # one that stays stuck is checked at the end by _finish_block.
        again = (m1 != 0.0) & (not _holds(m1 * w5, m1)) & (remaining != 0.0)
        to_scalar = to_scalar | (located & (fails | again))
        end = _select6(located, (w0, w1, w2, w3, w4, w5), (n0, n1, n2, n3, n4, n5))
        _lane_put6(B, B_X, i, end)
        B[B_MODE * L + i] = m1 if located else mode
        B[B_VALID * L + i] = 0.0 if to_scalar else B[B_VALID * L + i]
    _finish_block(B)


# ---- Hooks for benchmarks ----

#: The right-hand side that the integrator steps (``dynamics._accel``: the accelerations, N,
#: the friction force and the stiction slack of one state, from its packed parameters, law,
#: state, friction mode and efforts), for compiled code outside the package that times it.
right_hand_side = _accel

#: The scalar integrator's building blocks that :func:`instrument` wraps, by the names it gives
#: them: the right-hand side, the RK4 step, the event function.
_BLOCKS = {"rhs": "_accel", "rk4": "_rk4_from", "event_fn": "_event"}


def instrument(wrap: Any) -> None:
    """Replace each of the scalar integrator's building blocks ``fn`` (named ``"rhs"``,
    ``"rk4"``, ``"event_fn"``) by ``wrap(name, fn)``, which the integrator then calls: to count
    the work a step does. Only where the kernel runs as Python (``NUMBA_DISABLE_JIT=1``, set
    before numba is imported) does every call go through the wrapper; compiled code has bound
    the originals already (``benchmarks/event_counts.py``)."""
    namespace = globals()
    for name, attr in _BLOCKS.items():
        namespace[attr] = wrap(name, namespace[attr])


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
    m, st = entry.control_step(P, C, x, float(mode), u, float(dt), int(n_sub), out, True)
    return float(m), int(st)


#: The functions Python calls: compiled at install where current, else on first use
#: (:func:`prismatic_arm._jit.entries`).
entry = entries(
    globals(),
    control_step=(
        f"Tuple((float64, int64))({F8}, {F8}, {F8}, float64, {F8}, float64, int64, {F8}, boolean)"
    ),
)
