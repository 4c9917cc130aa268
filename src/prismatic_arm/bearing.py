r"""The slider's bearing of finite length: where friction is unique (the Painlevé map).

The model is ``ArmParams(friction="bearing")`` (see :class:`~prismatic_arm.params.ArmParams`):
the slider touches link 2 along two lines at q3 -+ l/2 whose normal forces N1, N2 carry the
reaction N and its couple M = I_C3 q̈2 = N (p - q3), and Coulomb friction acts on each, so that
friction feels the load R = |N1| + |N2| = max(|N|, 2|M|/l).

**Painlevé map.** While the slider slides under given efforts, friction F along link 2 changes
the accelerations and with them N and 2M/l, both affinely: N = N0 + kappa F and
2M/l = X0 + omega F, with kappa and omega fixed by the configuration (the response of N and
2M/l to a unit force on the slider). Friction solves F = -mu sign(dq3) R(F), where R is convex
and piecewise linear in F with slopes +-kappa and +-omega. Hence exactly one solution for every
(N0, X0) while mu max(|kappa|, |omega|) < 1, and none or two (the Painlevé inconsistency or
indeterminacy) for every state with (N0, X0) != 0 where mu max(|kappa|, |omega|) > 1.
:func:`painleve_ratio` gives mu max(|kappa|, |omega|) at a configuration, from the kernel's own
mass matrix, normal force and contact forces; :func:`painleve_threshold` its bound over the
workspace. Under the paper reading kappa = omega = 0 (links 2 and 3 uncoupled from link 1): no
Painlevé case at all. With an in-the-loop law that compensates friction exactly while sliding
(the ``exact`` law, residual mode) there is nothing to solve and no Painlevé case either; it can
arise in effort mode and under the printed law.

What the bearing does over the paper's manoeuvre, against its length and against the motion's
speed, is measured by the benchmark's runs (:func:`prismatic_arm.benchmark.run_bearing_manoeuvre`
and beside it) and written up by :func:`prismatic_arm.results.bearing_markdown`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from prismatic_arm import dynamics
from prismatic_arm.params import ArmParams
from prismatic_arm.variants import PAPER_I_C3

#: Grid of the Painlevé bound: q1 - q2 over a full turn, q3 over its travel.
N_DELTA, N_Q3 = 361, 26


# ---- The Painlevé map ----


def painleve_coefficients(params: ArmParams, q: ArrayLike) -> tuple[float, float]:
    """(kappa, omega) at configuration q: the change of N and of 2M/l (= N2 - N1) per newton of
    force on the slider along link 2. omega is 0 unless ``params.friction == "bearing"``."""
    qa = np.asarray(q, dtype=np.float64)
    col = np.linalg.solve(dynamics.mass_matrix(params, qa), np.array([0.0, 0.0, 1.0]))
    z = np.zeros(3)
    kappa = dynamics.normal_force(params, qa, z, col) - dynamics.normal_force(params, qa, z, z)
    if params.friction != "bearing":
        return float(kappa), 0.0
    n1, n2 = dynamics.entry.contact_forces(params.packed(), 0.0, float(col[1]))
    return float(kappa), float(n2 - n1)


def painleve_ratio(params: ArmParams, q: ArrayLike) -> float:
    """mu max(|kappa|, |omega|) at q: friction is unique below 1, never unique above."""
    kappa, omega = painleve_coefficients(params, q)
    return params.mu * max(abs(kappa), abs(omega))


@dataclass(frozen=True)
class PainleveBound:
    """The largest |kappa| and |omega| over the workspace, and what they imply."""

    I_C3: float  # kg·m²
    bearing_length: float  # m
    kappa: float  # max |kappa| over the grid, 1/kg·(kg) = dimensionless per N: N per N
    omega: float  # max |omega|, N per N

    @property
    def mu_star(self) -> float:
        """The friction coefficient from which a Painlevé case exists somewhere."""
        return 1.0 / max(self.kappa, self.omega)

    def length_star(self, mu: float) -> float:
        """The bearing length (m) below which a Painlevé case exists somewhere at ``mu``
        (omega scales as 1/l); 0 if plain Coulomb friction is Painlevé-free at ``mu``."""
        if mu * self.kappa >= 1.0:
            return math.inf
        return mu * self.omega * self.bearing_length


def painleve_threshold(params: ArmParams) -> PainleveBound:
    """:class:`PainleveBound` of ``params`` on the grid q1 - q2 in [-pi, pi] (``N_DELTA``
    points) times q3 over its travel (``N_Q3``); kappa and omega depend on nothing else."""
    K = W = 0.0
    for delta in np.linspace(-math.pi, math.pi, N_DELTA):
        for q3 in np.linspace(params.q3_min, params.q3_max, N_Q3):
            kappa, omega = painleve_coefficients(params, (float(delta), 0.0, float(q3)))
            K = max(K, abs(kappa))
            W = max(W, abs(omega))
    return PainleveBound(params.I_C3, params.bearing_length, K, W)


def painleve_map(
    ic3s: Sequence[float] = PAPER_I_C3, kinematics: str = "chain"
) -> list[PainleveBound]:
    """:func:`painleve_threshold` of the bearing model at the default length for each I_C3."""
    return [
        painleve_threshold(ArmParams(I_C3=ic3, friction="bearing", kinematics=kinematics))  # type: ignore[arg-type]
        for ic3 in ic3s
    ]
