r"""The paper's Fig. 1 R–P chain: a rod turning about O with a slider on it (eqs. 1–13).

::

      y
      ^        slider (link 2), r = |O C2|
      |      /
      |    /  rod (link 1), angle phi = theta from Ox
      |  /
      O--------> x          gravity: -g along y

Lagrange's equations in (r, theta, phi) with the constraint theta - phi = 0 give, with the
constraint couple N p that the rod puts on the slider (eqs. 11–13; with sympy's
``LagrangesMethod`` sign convention the multiplier of theta - phi = 0 is lambda = -N p),

    (I_O + I_C2 + m2 r²) phi'' + 2 m2 r r' phi' + (m1 L/2 + m2 r) g cos phi = M
    m2 r'' - m2 r phi'² + m2 g sin phi = F + F_f
    N = m2 (r phi'' + 2 r' phi') + m2 g cos phi,        p = r + I_C2 phi'' / N

These are exactly the equations of links 2 and 3 of the Fig. 2 arm under the ``paper`` reading,
so this module runs the same kernel through :meth:`RPChainParams.as_arm` instead of repeating
them: the rod is link 2, the slider link 3. Link 1 is not held at rest: under the ``paper``
reading it is decoupled from links 2 and 3 (M12 = M13 = 0, and no q1 or dq1 term in c2, c3, g2,
g3 or N), the efforts (M_c01, M_c12) = (M, M) give it Q1 = 0, and it swings as a free pendulum
under its own gravity g1 = m1 g L1/2 cos q1 from q1 = 0. Its motion never reaches phi, r, N or p,
and its coordinates are dropped from what this module returns.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm import dynamics, integrate
from prismatic_arm.law import pack_law
from prismatic_arm.params import RPChainParams


class RPDynamics(NamedTuple):
    """Forward dynamics of the R–P chain at one state (SI units)."""

    phi_dd: float  # rad/s²
    r_dd: float  # m/s²
    N: float  # normal force of the rod on the slider, N
    p: float  # application point of N from O, m (NaN where undefined)
    p_defined: bool
    friction_force: float  # on the slider along the rod, N
    stuck: bool
    status: int


def _arm_state(x: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (4,):
        raise ValueError(f"state must be (phi, r, dphi, dr), shape (4,), got {a.shape}")
    return np.array([0.0, a[0], a[1], 0.0, a[2], a[3]])


def forward_dynamics(
    params: RPChainParams,
    state: ArrayLike,
    M: float = 0.0,
    F: float = 0.0,
    *,
    mode: int | None = None,
) -> RPDynamics:
    """Accelerations, N and p at state (phi, r, dphi, dr) [rad, m, rad/s, m/s] under the rod
    torque M [N·m] and the slider force F [N]."""
    arm = params.as_arm()
    x = _arm_state(state)
    d = dynamics.forward_dynamics(arm, x[:3], x[3:], (M, M, F), mode=mode)
    return RPDynamics(
        float(d.qdd[1]), float(d.qdd[2]), d.N, d.p, d.p_defined, d.friction_force, d.stuck, d.status
    )


def simulate(
    params: RPChainParams,
    state: ArrayLike,
    T: float,
    dt: float = 0.01,
    M: float = 0.0,
    F: float = 0.0,
    n_substeps: int = 1,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Integrate from ``state`` for ``T`` s under constant M, F. Returns (t, X) with X rows
    (phi, r, dphi, dr, N, p); stops early (shorter arrays) on a non-OK kernel status."""
    arm = params.as_arm()
    P, C = arm.packed(), pack_law("none")
    x = _arm_state(state)
    mode = float(dynamics.initial_mode(arm, x[5]))
    u = np.array([M, M, F], dtype=np.float64)
    out = np.zeros(integrate.N_OUT)
    n = int(round(T / dt))
    rows = [np.concatenate([np.asarray(state, dtype=np.float64), [np.nan, np.nan]])]
    for _ in range(n):
        mode, st = integrate.step(P, C, x, mode, u, dt, n_substeps, out)
        if st != dynamics.STATUS_OK:
            break
        rows.append(np.array([x[1], x[2], x[4], x[5], out[integrate.O_N], out[integrate.O_P]]))
    X = np.array(rows, dtype=np.float64)
    return np.arange(len(X), dtype=np.float64) * dt, X
