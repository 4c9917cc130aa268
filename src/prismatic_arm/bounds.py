"""A bang-bang bound on the settling time of a rest-to-rest manoeuvre under the actuator limits.

For each coordinate i alone (the other two held), the fastest rest-to-rest move over the
displacement ``d_i = |q_if - q_i(0)|`` under a constant inertia ``J_i`` and a constant net effort
``u_i`` is bang-bang, accelerating for half the time and braking for the other half:

    d_i = 2 * (1/2) (u_i / J_i) (t_i / 2)^2    =>    t_i = 2 sqrt(d_i J_i / u_i)

with, over the box of configurations between start and target (the motion of a monotone
response):

* ``J_i = max M_ii(q)``, the largest inertia of coordinate i with the others held
  (``dynamics.mass_matrix``; ``M22`` holds ``I_C3``);
* ``u_i = u_max,i - max |h_i(q)|``, the effort limit (4.0 N·m, 1.5 N·m, 5.0 N) less the
  largest static effort that actuator spends holding the arm against gravity:
  ``h = (g1 + g2, g2, g3)`` from ``dynamics.gravity_forces`` (M_c01 carries link 2 through the
  joint A, since ``Q1 = M_c01 - M_c12``).

The bound is ``t_bb = max_i t_i``. Friction (which only slows the slider), the centrifugal and
Coriolis terms and the coupling M12, M13 are left out, and the errors must still shrink from
the move's end to inside the band, so it is an optimistic (low) reference for any controller
of the decoupled joints, not a proof about the coupled arm; it is the yardstick the issue asks
every settling time to be reported against.

The evaluation protocol (:mod:`prismatic_arm.protocol`) computes it for every episode's own start,
target and arm (the I_C3, slider mass and the other parameters an id draws at reset) under the
env's effort limits. ``python -m prismatic_arm.bounds`` prints the table of the paper's manoeuvre
for every fixed I_C3 of Table 1.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from prismatic_arm import dynamics
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS, PAPER_START, PAPER_TARGET
from prismatic_arm.variants import PAPER_I_C3


@dataclass(frozen=True)
class BangBangBound:
    """The bound and its ingredients, per coordinate (q1, q2, q3)."""

    I_C3: float  #: kg·m²
    displacement: NDArray[np.float64]  #: d_i: rad, rad, m
    inertia: NDArray[np.float64]  #: J_i: kg·m², kg·m², kg
    holding: NDArray[np.float64]  #: max |h_i|: N·m, N·m, N
    net_effort: NDArray[np.float64]  #: u_i = u_max,i - max |h_i|: N·m, N·m, N
    times: NDArray[np.float64]  #: t_i, s

    @property
    def t_bb(self) -> float:
        """The bound, s: the slowest coordinate's bang-bang time."""
        return float(self.times.max())


def bang_bang_bound(
    I_C3: float,
    start: tuple[float, float, float] = PAPER_START,
    target: tuple[float, float, float] = PAPER_TARGET,
    effort_limits: tuple[float, float, float] = DEFAULT_EFFORT_LIMITS,
    grid: int = 21,
    arm: ArmParams | None = None,
) -> BangBangBound:
    """The bound from ``start`` to ``target`` for slider inertia ``I_C3`` [kg·m²] on ``arm``
    (its masses, lengths, inertias, g and kinematics; its ``I_C3`` is replaced by ``I_C3``),
    by default the paper's arm on the default (chain) kinematics.

    ``start``, ``target``: (q1, q2, q3) in rad, rad, m; ``effort_limits`` in N·m, N·m, N;
    ``grid``: samples per coordinate of the configuration box (the maxima are taken over it).
    """
    params = ArmParams(I_C3=I_C3) if arm is None else replace(arm, I_C3=I_C3)
    q0 = np.asarray(start, dtype=np.float64)
    qf = np.asarray(target, dtype=np.float64)
    axes = [np.linspace(min(a, b), max(a, b), grid) for a, b in zip(q0, qf, strict=True)]
    # One model evaluation per grid point gives both M's diagonal and g (what
    # dynamics.mass_matrix and dynamics.gravity_forces return, without their per-call packing).
    packed = params.packed()
    model = dynamics.entry._model
    rows = np.array(
        [model(packed, q1, q2, q3, 0.0, 0.0, 0.0) for q1, q2, q3 in itertools.product(*axes)]
    )
    M11, M22, M33 = rows[:, 0], rows[:, 3], rows[:, 4]
    g1, g2, g3 = rows[:, 8], rows[:, 9], rows[:, 10]
    inertia = np.array([M11.max(), M22.max(), M33.max()])
    holding = np.array([np.abs(g1 + g2).max(), np.abs(g2).max(), np.abs(g3).max()])
    net = np.asarray(effort_limits, dtype=np.float64) - holding
    if np.any(net <= 0.0):
        raise ValueError(f"an actuator cannot hold the arm against gravity: net effort {net}")
    d = np.abs(qf - q0)
    times = 2.0 * np.sqrt(d * inertia / net)
    return BangBangBound(float(I_C3), d, inertia, holding, net, times)


def main() -> None:
    print(
        "| I_C3 [kg·m²] | J (q1 kg·m², q2 kg·m², q3 kg) | net effort u_i (N·m, N·m, N) | "
        "t_i (q1, q2, q3) [s] | t_bb [s] |"
    )
    print("|---|---|---|---|---|")
    for ic3 in PAPER_I_C3:
        b = bang_bang_bound(ic3)
        print(
            f"| {ic3:.2f} | {_fmt(b.inertia)} | {_fmt(b.net_effort)} | {_fmt(b.times)} | "
            f"{b.t_bb:.3f} |"
        )


def _fmt(a: NDArray[np.float64]) -> str:
    return ", ".join(f"{x:.4g}" for x in a)


if __name__ == "__main__":
    main()
