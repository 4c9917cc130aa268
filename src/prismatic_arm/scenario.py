"""The task's constants, defined once: the paper's manoeuvre, the control period, the ranges a
reset draws from, the settling band, the reward's constants and the horizon.

Every other module reads them from here (``task.py`` for the compiled task, ``metrics.py`` for the
band, ``variants.py`` for the horizon, the env, the benchmark). This module imports nothing of the
package and no compiled code, so that anything may import it.
"""

from __future__ import annotations

import math

#: Control period, s: the paper's output grid.
DT = 0.01

#: The paper's initial state (q1, q2, q3) at rest, rad, rad, m.
PAPER_START: tuple[float, float, float] = (math.pi / 6.0, math.pi / 4.0, 0.01)
#: The paper's desired final state (q1f, q2f, q3f) in rad, rad, m.
PAPER_TARGET: tuple[float, float, float] = (math.pi / 3.0, math.pi / 3.0, 0.1)

#: Ranges of the randomized start (q1, q2, q3), at rest: rad, rad, m.
START_RANGE: tuple[tuple[float, float], ...] = ((0.0, math.pi / 2), (0.0, math.pi / 2), (0.01, 0.1))
#: Ranges of the randomized target (q1f, q2f, q3f): rad, rad, m.
TARGET_RANGE: tuple[tuple[float, float], ...] = (
    (math.pi / 6, math.pi / 2),
    (math.pi / 6, math.pi / 2),
    (0.02, 0.1),
)

#: The paper's settling band e_i0 = 1e-3 for every coordinate: rad, rad, m.
SETTLING_BAND: tuple[float, float, float] = (1e-3, 1e-3, 1e-3)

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

#: Default horizon: 3000 control steps of 0.01 s = 30 s. The slowest baseline (I_C3 = 0.15 kg·m²)
#: settles within about 24 s from drawn starts and targets (the largest over the test episodes is
#: in ``results/baseline_variants.md``; 19.4 s on the paper's manoeuvre), so a baseline episode
#: ends with several seconds at rest in the band, over which its final error is measured.
MAX_EPISODE_STEPS = 3000
