r"""Dynamics of the paper's Fig. 2 arm: mass matrix, forces, normal force N, application point p.

This module is the physics kernel. Everything else (the integrator, the baseline controller's
gravity compensation, the single env, the vector env, the evaluation) calls the compiled functions
here; no equation of the arm is written anywhere else.

Model (sign conventions of the paper)::

          y
          ^            C3 (slider, on link 2, q3 = |A C3|)
          |           /
          |      A  o----- link 2, absolute angle q2
          |       /
          |  link 1, absolute angle q1
          | /
          O-----------------> x           gravity: -g along y

Generalized coordinates q = (q1, q2, q3) [rad, rad, m], speeds v = dq/dt. The equations of motion
are

    M(q) a + c(q, v) + g(q) = Q + e3 F,        Q = (M_c01 - M_c12, M_c12, F_c23)

where a = d²q/dt², F is every force along link 2 on the slider that depends on N (friction, and a
controller's friction compensation), and e3 = (0, 0, 1). With chain kinematics (delta = q1 - q2,
b = m2 L2/2 + m3 q3 the first moment of links 2 and 3 about A)::

    M11 = m1 L1²/4 + I_C1 + (m2 + m3) L1²        M22 = m2 L2²/4 + I_C2 + I_C3 + m3 q3²
    M12 = L1 b cos(delta)                         M33 = m3
    M13 = -m3 L1 sin(delta)                       M23 = 0
    c1  = L1 b sin(delta) v2² + 2 m3 L1 cos(delta) v2 v3
    c2  = -L1 b sin(delta) v1² + 2 m3 q3 v2 v3
    c3  = -m3 L1 cos(delta) v1² - m3 q3 v2²
    g1  = (m1 L1/2 + (m2 + m3) L1) g cos q1,   g2 = b g cos q2,   g3 = m3 g sin q2

The paper reading drops every L1 term of links 2 and 3 (M12 = M13 = 0, c1 = 0,
g1 = m1 g L1/2 cos q1).

The normal force N that link 2 exerts on the slider along j2 (eq. 17) is Newton's law for the
slider across the rod, the paper's eq. 27 for its auxiliary speed u4::

    N = m3 (a_C3 · j2) + m3 g cos q2 = k1 a1 + k2 a2 + n0
    k1 = m3 L1 cos(delta),  k2 = m3 q3,  n0 = m3 (-L1 sin(delta) v1² + 2 v2 v3 + g cos q2)

and the moment balance of the slider about C3 puts it at p = q3 + I_C3 a2 / N (eq. 20).

Because N depends on the accelerations and friction depends on N, the two are solved together:
with F = beta N the equations give N = N0 / (1 - kappa beta), kappa = k . M^-1 e3. For Coulomb
friction beta depends on the sign of N; both signs are tried and the consistent solution kept.
Bearing friction ("bearing", a bearing of length l) feels the load |N1| + |N2| = max(|N|, 2|M|/l)
of the bearing's two contacts, M = I_C3 a2 = N (p - q3) the couple they carry (N1, N2 from
:func:`contact_forces`); with X = 2M/l = X0 + omega F the four linear cases R = +-N, +-X are
tried (Coulomb friction is the case X = 0). When none or several are consistent (the Painlevé
paradox, mu max(|kappa|, |omega|) >= 1: ``prismatic_arm.bearing`` maps it) the kernel reports it
through its status instead of picking one.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm._jit import F8, F8_2, entries, jit
from prismatic_arm._sincos import sincos
from prismatic_arm.params import (
    FRIC_COULOMB,
    FRIC_PAPER,
    KIN_CHAIN,
    N_PARAMS,
    P_BEAR_W,
    P_FRIC,
    P_G,
    P_IC1,
    P_IC2,
    P_IC3,
    P_INV_ELL,
    P_KIN,
    P_L1,
    P_L2,
    P_M1,
    P_M2,
    P_M3,
    P_MU,
    P_MUS,
    STICTION_MODELS,
    ArmParams,
)

# ---- In-the-loop control laws (law.py packs them; controllers.py builds the baseline on them) ----
LAW_NONE, LAW_PAPER, LAW_EXACT = 0, 1, 2
C_LAW, C_C1, C_C2, C_C3, C_C4, C_C5, C_C6, C_Q1F, C_Q2F, C_Q3F, C_DEADBAND = range(11)
N_CONTROL = 11

# ---- Status codes returned by the kernel ----
STATUS_OK = 0
STATUS_OUT_OF_TRAVEL = 1  # q3 left [q3_min, q3_max]; the state is valid
STATUS_NONFINITE = 2  # the state (or the friction/normal-force solve) became non-finite; undone
STATUS_PAINLEVE_NONE = 3  # no consistent (N, friction) pair: Painlevé inconsistency
STATUS_PAINLEVE_TWO = 4  # two consistent pairs: Painlevé indeterminacy
STATUS_SINGULAR = 5  # the friction/normal-force system is singular
STATUS_EVENT_LIMIT = 6  # stick/slip chatter beyond MAX_EVENTS in a physics step; step undone
STATUS_NAMES = {
    STATUS_OK: "ok",
    STATUS_OUT_OF_TRAVEL: "out_of_travel",
    STATUS_NONFINITE: "nonfinite",
    STATUS_PAINLEVE_NONE: "painleve_none",
    STATUS_PAINLEVE_TWO: "painleve_two",
    STATUS_SINGULAR: "singular",
    STATUS_EVENT_LIMIT: "event_limit",
}

# Below this |N| [N] the application point p is undefined (the joint carries no normal force, or
# only a couple); p is then reported as NaN together with p_defined = False.
N_EPS = 1e-12

# Typed as Any: the compiled functions take scalars numba infers, not what mypy could check.
_jit: Any = jit(fastmath=False, _nrt=False)
_jit_inline: Any = jit(fastmath=False, _nrt=False, forceinline=True)


_TWO_PI = 2.0 * math.pi


@_jit_inline
def wrap_angle(a):  # type: ignore[no-untyped-def]
    """a wrapped to [-pi, pi) (exactly a where it already lies there); a select, not a branch,
    for loops over lanes. The one rule for the difference of two angles: the task's errors and
    the in-the-loop law's PD terms read it, so that the law turns a joint the short way to its
    target, as the error the reward measures says."""
    wrapped = a - _TWO_PI * math.floor((a + math.pi) / _TWO_PI)
    return a if (-math.pi <= a) & (a < math.pi) else wrapped


@_jit_inline
def _sign(x: float) -> float:
    """sign with sign(0) = 0, as the paper uses it."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@_jit_inline
def _load(N, X):  # type: ignore[no-untyped-def]
    """|N1| + |N2| = max(|N|, |X|) of a bearing with X = 2 M / l: the normal load that friction
    feels. |N| where X = 0 (Coulomb friction, a bearing of unbounded length)."""
    R = abs(N)
    x = abs(X)
    if x > R:
        R = x
    return R


@_jit_inline
def contact_forces(P, N, a2):  # type: ignore[no-untyped-def]
    """(N1, N2): the normal forces of link 2 on the slider along j2 at the bearing's two ends,
    q3 - l/2 and q3 + l/2, with N1 + N2 = N and (l/2)(N2 - N1) = M = I_C3 a2."""
    m = P[P_IC3] * a2 * P[P_INV_ELL]
    return 0.5 * N - m, 0.5 * N + m


@_jit_inline
def _model(P, q1, q2, q3, v1, v2, v3):  # type: ignore[no-untyped-def]
    """Entries of M(q), c(q, v), g(q) and the normal-force coefficients (k1, k2, n0)."""
    L1 = P[P_L1]
    L2 = P[P_L2]
    m1 = P[P_M1]
    m2 = P[P_M2]
    m3 = P[P_M3]
    g = P[P_G]
    s1, cq1 = sincos(q1)
    s2, cq2 = sincos(q2)
    b = 0.5 * m2 * L2 + m3 * q3
    M22 = 0.25 * m2 * L2 * L2 + P[P_IC2] + P[P_IC3] + m3 * q3 * q3
    M33 = m3
    g2 = b * g * cq2
    g3 = m3 * g * s2
    if P[P_KIN] == KIN_CHAIN:
        cd = cq1 * cq2 + s1 * s2  # cos(q1 - q2)
        sd = s1 * cq2 - cq1 * s2  # sin(q1 - q2)
        M11 = 0.25 * m1 * L1 * L1 + P[P_IC1] + (m2 + m3) * L1 * L1
        M12 = L1 * b * cd
        M13 = -m3 * L1 * sd
        c1 = L1 * b * sd * v2 * v2 + 2.0 * m3 * L1 * cd * v2 * v3
        c2 = -L1 * b * sd * v1 * v1 + 2.0 * m3 * q3 * v2 * v3
        c3 = -m3 * L1 * cd * v1 * v1 - m3 * q3 * v2 * v2
        g1 = (0.5 * m1 + m2 + m3) * L1 * g * cq1
        k1 = m3 * L1 * cd
        n0 = m3 * (-L1 * sd * v1 * v1 + 2.0 * v2 * v3 + g * cq2)
    else:
        M11 = 0.25 * m1 * L1 * L1 + P[P_IC1]
        M12 = 0.0
        M13 = 0.0
        c1 = 0.0
        c2 = 2.0 * m3 * q3 * v2 * v3
        c3 = -m3 * q3 * v2 * v2
        g1 = 0.5 * m1 * L1 * g * cq1
        k1 = 0.0
        n0 = m3 * (2.0 * v2 * v3 + g * cq2)
    k2 = m3 * q3
    return M11, M12, M13, M22, M33, c1, c2, c3, g1, g2, g3, k1, k2, n0


@_jit_inline
def _law(P, C, q1, q2, q3, v1, v2, v3, mode, g1, g2, g3):  # type: ignore[no-untyped-def]
    """In-the-loop control law: efforts (M_c01, M_c12, F_c23 without its N terms) and the
    coefficients (c_lin, c_abs) of its friction compensation c_lin N + c_abs |N| on F_c23.

    LAW_PAPER is eq. 19 with the targets q_if (the printed q_i0 is a typo) and its printed gravity
    and friction terms. LAW_EXACT uses the same PD terms, the model's exact gravity g(q), exact
    compensation of the model's friction while sliding, and under stiction a break-away term
    mu_s |N| sign(PD force) that makes the PD force alone decide whether the slider moves, except
    within the dead band |q3 - q3f| <= C_DEADBAND (m), where a stuck slider is left stuck: without
    it a slider stuck next to its target is kicked free, re-sticks, and chatters without end.
    """
    law = C[C_LAW]
    if law == LAW_NONE:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    pd1 = -(C[C_C1] * v1 + C[C_C2] * wrap_angle(q1 - C[C_Q1F]))
    pd2 = -(C[C_C3] * v2 + C[C_C4] * wrap_angle(q2 - C[C_Q2F]))
    pd3 = -(C[C_C5] * v3 + C[C_C6] * (q3 - C[C_Q3F]))
    mu = P[P_MU]
    fric = P[P_FRIC]
    if law == LAW_PAPER:
        m3 = P[P_M3]
        g = P[P_G]
        s1, cq1 = sincos(q1)
        s2, cq2 = sincos(q2)
        gb = (0.5 * P[P_M2] * P[P_L2] + q3 * m3) * g * cq2
        e1 = pd1 + 0.5 * P[P_L1] * P[P_M1] * g * cq1 + gb
        e2 = pd2 + gb
        e3 = pd3 + m3 * g * s2
        return e1, e2, e3, mu * _sign(v3), 0.0
    # LAW_EXACT: Q1 = M_c01 - M_c12 = g1 and Q2 = M_c12 = g2 hold the arm against gravity.
    c_lin = 0.0
    c_abs = 0.0
    if fric == FRIC_PAPER:
        c_lin = mu * _sign(v3)
    elif fric == FRIC_COULOMB:
        if mode != 0:
            c_abs = mu * mode
        else:
            if abs(q3 - C[C_Q3F]) > C[C_DEADBAND]:
                c_abs = P[P_MUS] * _sign(pd3)
    return pd1 + g1 + g2, pd2 + g2, pd3 + g3, c_lin, c_abs


@_jit_inline
def _accel(P, C, q1, q2, q3, v1, v2, v3, mode, u1, u2, u3):  # type: ignore[no-untyped-def]
    """Accelerations and joint forces at one state.

    ``mode`` is the slider's friction state under Coulomb friction: +1 / -1 sliding in that
    direction, 0 stuck (a3 = 0 enforced, the friction force is whatever holds it). (u1, u2, u3)
    are efforts (M_c01, M_c12, F_c23) added to the in-the-loop law.

    Returns (a1, a2, a3, N, F_fric, e1, e2, e3, slack, status) where e = applied efforts (F_c23
    with its N terms), F_fric the friction force on the slider along i2, and slack the distance
    to break-away while stuck (mu_s |N| - |F_fric|, negative means the slider breaks free).
    """
    M11, M12, M13, M22, M33, c1, c2, c3, g1, g2, g3, k1, k2, n0 = _model(P, q1, q2, q3, v1, v2, v3)
    e1, e2, e3, c_lin, c_abs = _law(P, C, q1, q2, q3, v1, v2, v3, mode, g1, g2, g3)
    e1 += u1
    e2 += u2
    e3 += u3
    r1 = e1 - e2 - c1 - g1
    r2 = e2 - c2 - g2
    r3 = e3 - c3 - g3
    fric = P[P_FRIC]
    mu = P[P_MU]
    status = STATUS_OK
    slack = 0.0
    # The bearing's 2 M / l = w I_C3 a2 (w = 2 / l, 0 unless friction = "bearing").
    wI = P[P_BEAR_W] * P[P_IC3]
    if fric == FRIC_COULOMB and mode == 0:
        det2 = M11 * M22 - M12 * M12
        a1 = (M22 * r1 - M12 * r2) / det2
        a2 = (M11 * r2 - M12 * r1) / det2
        a3 = 0.0
        N = k1 * a1 + k2 * a2 + n0
        R = _load(N, wI * a2)
        ctrl = c_lin * N + c_abs * R
        F_fric = M13 * a1 + M33 * a3 - r3 - ctrl
        slack = P[P_MUS] * R - abs(F_fric)
        return a1, a2, a3, N, F_fric, e1, e2, e3 + ctrl, slack, status
    if fric == FRIC_PAPER:
        c_lin -= mu * _sign(v3)
    elif fric == FRIC_COULOMB:
        c_abs -= mu * mode
    # M^-1 of the symmetric M with M23 = 0, by cofactors.
    inv_det = 1.0 / (M11 * M22 * M33 - M12 * M12 * M33 - M13 * M13 * M22)
    i11 = M22 * M33 * inv_det
    i12 = -M12 * M33 * inv_det
    i13 = -M13 * M22 * inv_det
    i22 = (M11 * M33 - M13 * M13) * inv_det
    i23 = M12 * M13 * inv_det
    i33 = (M11 * M22 - M12 * M12) * inv_det
    a01 = i11 * r1 + i12 * r2 + i13 * r3
    a02 = i12 * r1 + i22 * r2 + i23 * r3
    a03 = i13 * r1 + i23 * r2 + i33 * r3
    N0 = k1 * a01 + k2 * a02 + n0
    kappa = k1 * i13 + k2 * i23
    # The bearing's 2 M / l as X = W0 + omega F_all (both 0 unless friction = "bearing").
    W0 = wI * a02
    omega = wI * i23
    if c_abs == 0.0:
        d = 1.0 - kappa * c_lin
        if d == 0.0:
            status = STATUS_SINGULAR
            N = 0.0
        else:
            N = N0 / d
        F_all = c_lin * N
    elif (N0 == 0.0) & (W0 == 0.0):
        N = 0.0
        F_all = c_lin * N
    else:
        # F_all = c_lin N + c_abs R with R = max(|N|, |X|) = |N1| + |N2|: four linear cases,
        # R = +N, -N (the reaction within the bearing, |X| <= |N|) and R = +X, -X (outside it,
        # the couple edge-loads the bearing). Keep the consistent one(s). Under Coulomb friction
        # X = 0 and only the first two can hold.
        beta_p = c_lin + c_abs
        beta_m = c_lin - c_abs
        d_p = 1.0 - kappa * beta_p
        d_m = 1.0 - kappa * beta_m
        # Each case's test without its division: within the bearing N = N0 / d and
        # X = (W0 + beta D) / d; outside it F_all = num / e, X e = W0 + c_lin D and
        # N e = N0 -+ c_abs D, with D = omega N0 - kappa W0 (0 under Coulomb friction). Multiplied
        # by |d| or |e|, "N >= |X|" reads sign(d) N0 >= |W0 + beta D|, and "X > |N|" reads
        # sign(e) (W0 + c_lin D) > |N0 -+ c_abs D|.
        # `&`, not `and`: no short-circuit branches, so that a loop over rows can vectorize.
        D = omega * N0 - kappa * W0
        ok_p = (d_p != 0.0) & (math.copysign(1.0, d_p) * N0 >= abs(W0 + beta_p * D))
        ok_m = (d_m != 0.0) & (-math.copysign(1.0, d_m) * N0 >= abs(W0 + beta_m * D))
        e_p = 1.0 - c_lin * kappa - c_abs * omega
        e_m = 1.0 - c_lin * kappa + c_abs * omega
        A = W0 + c_lin * D
        ok_xp = (e_p != 0.0) & (math.copysign(1.0, e_p) * A > abs(N0 - c_abs * D))
        ok_xm = (e_m != 0.0) & (-math.copysign(1.0, e_m) * A > abs(N0 + c_abs * D))
        ok_x = ok_xp | ok_xm
        if (ok_p & (ok_m | ok_x)) | (ok_m & ok_x) | (ok_xp & ok_xm):
            status = STATUS_PAINLEVE_TWO
        if ok_p:
            N = N0 / d_p
            F_all = beta_p * N
        elif ok_m:
            N = N0 / d_m
            F_all = beta_m * N
        elif ok_xp:
            F_all = (c_lin * N0 + c_abs * W0) / e_p
            N = N0 + kappa * F_all
        elif ok_xm:
            F_all = (c_lin * N0 - c_abs * W0) / e_m
            N = N0 + kappa * F_all
        else:
            # No case is consistent; a non-finite N0, W0 or kappa (a blow-up) makes every test
            # false too, and is reported as such, not as a Painlevé case.
            finite = math.isfinite(N0) & math.isfinite(kappa) & math.isfinite(W0)
            status = STATUS_PAINLEVE_NONE if finite else STATUS_NONFINITE
            N = 0.0
            F_all = c_lin * N
    a1 = a01 + i13 * F_all
    a2 = a02 + i23 * F_all
    a3 = a03 + i33 * F_all
    # Split F_all into the model's friction and the controller's compensation, for reporting.
    if fric == FRIC_PAPER:
        F_fric = -mu * _sign(v3) * N
    elif fric == FRIC_COULOMB:
        F_fric = -mu * mode * _load(N, wI * a2)
    else:
        F_fric = 0.0
    slack = mode * v3
    return a1, a2, a3, N, F_fric, e1, e2, e3 + (F_all - F_fric), slack, status


# ---- Energies ----


@_jit
def _energies(P, q1, q2, q3, v1, v2, v3):  # type: ignore[no-untyped-def]
    """(kinetic, potential) energy in J; potential is zero at y = 0 for every body."""
    M11, M12, M13, M22, M33 = _model(P, q1, q2, q3, v1, v2, v3)[:5]
    T = 0.5 * (M11 * v1 * v1 + M22 * v2 * v2 + M33 * v3 * v3) + M12 * v1 * v2 + M13 * v1 * v3
    g = P[P_G]
    L1 = P[P_L1]
    s1 = sincos(q1)[0]
    s2 = sincos(q2)[0]
    V = P[P_M1] * g * 0.5 * L1 * s1
    V += P[P_M2] * g * 0.5 * P[P_L2] * s2 + P[P_M3] * g * q3 * s2
    if P[P_KIN] == KIN_CHAIN:
        V += (P[P_M2] + P[P_M3]) * g * L1 * s1
    return T, V


# ---- Python-level views of the kernel (tests, analysis, docs) ----


class Dynamics(NamedTuple):
    """Forward dynamics at one state (SI units)."""

    qdd: NDArray[np.float64]  # (3,) accelerations: rad/s², rad/s², m/s²
    N: float  # normal force of link 2 on the slider along j2, N
    p: float  # application point of N along link 2 from A, m (NaN where undefined)
    p_defined: bool  # False where |N| <= N_EPS
    friction_force: float  # friction on the slider along i2, N
    stuck: bool  # the slider is held by stiction
    efforts: NDArray[np.float64]  # (3,) applied M_c01 [N·m], M_c12 [N·m], F_c23 [N]
    slack: float  # while stuck: mu_s (|N1| + |N2|) - |friction|, N
    status: int  # STATUS_* code
    couple: float  # M = I_C3 qdd2 = N (p - q3): the couple of link 2 on the slider about C3, N·m
    contact_forces: NDArray[np.float64]  # (2,) N1, N2 at the bearing's ends q3 -+ l/2, N


def _as3(x: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {a.shape}")
    return a


def initial_mode(params: ArmParams, v3: float) -> int:
    """Friction mode for a state with slider speed v3: sign(v3), or 0 (stuck) at rest.

    Only Coulomb friction has modes; the other models ignore it (it is then 1).
    """
    if params.friction not in STICTION_MODELS or params.mu_s == 0.0:  # packed as frictionless
        return 1
    return int(entry._sign(float(v3)))


def application_point(I_C3: float, q3: float, qdd2: float, N: float) -> tuple[float, bool]:
    """p = q3 + I_C3 qdd2 / N (eq. 20), or (NaN, False) where |N| <= N_EPS."""
    if abs(N) <= N_EPS:
        return math.nan, False
    return float(q3 + I_C3 * qdd2 / N), True


def forward_dynamics(
    params: ArmParams,
    q: ArrayLike,
    v: ArrayLike,
    efforts: ArrayLike = (0.0, 0.0, 0.0),
    *,
    mode: int | None = None,
    control: NDArray[np.float64] | None = None,
) -> Dynamics:
    """Accelerations, N, p and friction at state (q, v) under efforts (M_c01, M_c12, F_c23).

    ``mode`` is the Coulomb friction state (+1, -1 sliding, 0 stuck); by default it follows
    sign(v3). ``control`` is a packed in-the-loop law (``law.pack_law``) whose efforts are added.
    """
    qa, va, ua = _as3(q, "q"), _as3(v, "v"), _as3(efforts, "efforts")
    P = params.packed()
    C = np.zeros(N_CONTROL) if control is None else np.ascontiguousarray(control, dtype=np.float64)
    m = initial_mode(params, va[2]) if mode is None else int(mode)
    a1, a2, a3, N, F, e1, e2, e3, slack, st = entry._accel(P, C, *qa, *va, float(m), *ua)
    p, p_ok = application_point(params.I_C3, qa[2], a2, N)
    stuck = bool(P[P_FRIC] == FRIC_COULOMB and m == 0)
    N1, N2 = entry.contact_forces(P, N, a2)
    return Dynamics(
        np.array([a1, a2, a3]),
        N,
        p,
        p_ok,
        F,
        stuck,
        np.array([e1, e2, e3]),
        slack,
        int(st),
        params.I_C3 * a2,
        np.array([N1, N2]),
    )


def mass_matrix(params: ArmParams, q: ArrayLike) -> NDArray[np.float64]:
    """M(q), (3, 3), in kg·m², kg·m, kg."""
    qa = _as3(q, "q")
    M11, M12, M13, M22, M33 = entry._model(params.packed(), *qa, 0.0, 0.0, 0.0)[:5]
    return np.array([[M11, M12, M13], [M12, M22, 0.0], [M13, 0.0, M33]])


@_jit
def mass_matrix_rows(P, q, out):  # type: ignore[no-untyped-def]
    """M(q) of each row i into out[i] (9,), row-major: the parameters P[i] (N_PARAMS,), or P[0]
    for every row where P has one row, at the configuration q[i] (3,)."""
    one = P.shape[0] == 1
    for i in range(q.shape[0]):
        Pi = P[0] if one else P[i]
        M11, M12, M13, M22, M33 = _model(Pi, q[i, 0], q[i, 1], q[i, 2], 0.0, 0.0, 0.0)[:5]
        o = out[i]
        o[0], o[1], o[2] = M11, M12, M13
        o[3], o[4], o[5] = M12, M22, 0.0
        o[6], o[7], o[8] = M13, 0.0, M33


def mass_matrices(P: ArmParams | ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """M(q) of a batch, (n, 3, 3) in kg·m², kg·m, kg: one compiled call over the rows.

    ``P``: an :class:`ArmParams` or packed parameters, (N_PARAMS,) or (1, N_PARAMS) for every
    row, or (n, N_PARAMS) one per row (``ArmParams.packed``); ``q``: configurations (n, 3) (or
    (3,), giving (1, 3, 3)). Each matrix is bit for bit :func:`mass_matrix` of its row.
    """
    packed = P.packed() if isinstance(P, ArmParams) else P
    rows = np.ascontiguousarray(np.atleast_2d(np.asarray(packed, dtype=np.float64)))
    qa = np.ascontiguousarray(np.atleast_2d(np.asarray(q, dtype=np.float64)))
    if qa.ndim != 2 or qa.shape[1] != 3:
        raise ValueError(f"q must have shape (3,) or (n, 3), got {np.shape(q)}")
    if rows.ndim != 2 or rows.shape[1] != N_PARAMS:
        raise ValueError(f"P must be ArmParams or packed rows (n, N_PARAMS), got {np.shape(P)}")
    if rows.shape[0] not in (1, qa.shape[0]):
        raise ValueError(f"P has {rows.shape[0]} rows for {qa.shape[0]} configurations")
    out = np.empty((qa.shape[0], 3, 3))
    entry.mass_matrix_rows(rows, qa, out.reshape(qa.shape[0], 9))
    return out


def bias_forces(params: ArmParams, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
    """Coriolis and centrifugal terms c(q, v) of M a + c + g = Q, (3,)."""
    out = entry._model(params.packed(), *_as3(q, "q"), *_as3(v, "v"))
    return np.array(out[5:8])


def gravity_forces(params: ArmParams, q: ArrayLike) -> NDArray[np.float64]:
    """Gravity terms g(q) of M a + c + g = Q, (3,): N·m, N·m, N."""
    out = entry._model(params.packed(), *_as3(q, "q"), 0.0, 0.0, 0.0)
    return np.array(out[8:11])


def generalized_forces(efforts: ArrayLike) -> NDArray[np.float64]:
    """Q = (M_c01 - M_c12, M_c12, F_c23) for absolute angles."""
    e = _as3(efforts, "efforts")
    return np.array([e[0] - e[1], e[1], e[2]])


def inverse_dynamics(
    params: ArmParams, q: ArrayLike, v: ArrayLike, qdd: ArrayLike
) -> NDArray[np.float64]:
    """Actuator efforts (M_c01, M_c12, F_c23) that give accelerations qdd without friction."""
    out = entry._model(params.packed(), *_as3(q, "q"), *_as3(v, "v"))
    M11, M12, M13, M22, M33, c1, c2, c3, g1, g2, g3 = out[:11]
    a = _as3(qdd, "qdd")
    Q1 = M11 * a[0] + M12 * a[1] + M13 * a[2] + c1 + g1
    Q2 = M12 * a[0] + M22 * a[1] + c2 + g2
    Q3 = M13 * a[0] + M33 * a[2] + c3 + g3
    return np.array([Q1 + Q2, Q2, Q3])


def normal_force(params: ArmParams, q: ArrayLike, v: ArrayLike, qdd: ArrayLike) -> float:
    """N = m3 (a_C3 · j2) + m3 g cos q2 for given accelerations qdd, N."""
    out = entry._model(params.packed(), *_as3(q, "q"), *_as3(v, "v"))
    k1, k2, n0 = out[11:14]
    a = _as3(qdd, "qdd")
    return float(k1 * a[0] + k2 * a[1] + n0)


def energies(params: ArmParams, q: ArrayLike, v: ArrayLike) -> tuple[float, float]:
    """(kinetic, potential) energy in J."""
    T, V = entry._energies(params.packed(), *_as3(q, "q"), *_as3(v, "v"))
    return float(T), float(V)


def energy_scale(params: ArmParams, q: ArrayLike, v: ArrayLike) -> float:
    """Initial kinetic energy plus sum of m g reach, J: the scale energy errors are read against."""
    T, _ = energies(params, q, v)
    p = params
    reach = p.m1 * p.L1 + p.m2 * (p.L1 + p.L2) + p.m3 * (p.L1 + max(abs(p.q3_min), abs(p.q3_max)))
    return T + p.g * reach


#: The functions Python calls: compiled at install where current, else on first use
#: (:func:`prismatic_arm._jit.entries`).
_REALS6 = ", ".join(["float64"] * 6)
_REALS9 = ", ".join(["float64"] * 9)
entry = entries(
    globals(),
    _accel=f"Tuple(({_REALS9}, int64))({F8}, {F8}, {_REALS6}, float64, float64, float64, float64)",
    _energies=f"UniTuple(float64, 2)({F8}, {_REALS6})",
    _model=f"UniTuple(float64, 14)({F8}, {_REALS6})",
    _sign="float64(float64)",
    contact_forces=f"UniTuple(float64, 2)({F8}, float64, float64)",
    mass_matrix_rows=f"void({F8_2}, {F8_2}, {F8_2})",
)
