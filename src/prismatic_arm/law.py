"""The paper's PD-with-gravity-compensation law (eq. 19), packed for the compiled kernel.

The law itself is evaluated inside the kernel (``dynamics._law``), so that it can run at every
integration stage (the paper's continuous-time controller) with its friction compensation using
the same instant's normal force N. This module holds its gains and targets and packs them into the
kernel's control row (layout ``dynamics.C_*``), as ``params.py`` packs the parameters. The policy
built on the law is :class:`prismatic_arm.controllers.PDBaseline`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from prismatic_arm.dynamics import (
    C_C1,
    C_DEADBAND,
    C_LAW,
    C_Q1F,
    C_Q3F,
    LAW_EXACT,
    LAW_NONE,
    LAW_PAPER,
    N_CONTROL,
)
from prismatic_arm.scenario import PAPER_TARGET

Law = Literal["paper", "exact", "none"]
LAWS: dict[str, int] = {"none": LAW_NONE, "paper": LAW_PAPER, "exact": LAW_EXACT}

#: Dead band of the exact law's break-away term, m: a tenth of the settling band (1e-3 m), so a
#: slider that sticks inside it is already settled.
BREAKAWAY_DEADBAND = 1e-4


@dataclass(frozen=True)
class PDGains:
    """Gains of eq. 19: M_c01 uses (c1 on dq1, c2 on e1), M_c12 (c3, c4), F_c23 (c5, c6).

    Units: c1, c3 in N·m·s/rad; c2, c4 in N·m/rad; c5 in N·s/m; c6 in N/m. Defaults are the
    paper's c1 = c2 = c3 = c4 = 0.1 and c5 = c6 = 1.
    """

    c1: float = 0.1
    c2: float = 0.1
    c3: float = 0.1
    c4: float = 0.1
    c5: float = 1.0
    c6: float = 1.0

    def __post_init__(self) -> None:
        for name in ("c1", "c2", "c3", "c4", "c5", "c6"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        return (self.c1, self.c2, self.c3, self.c4, self.c5, self.c6)


def pack_law(
    law: Law,
    gains: PDGains | None = None,
    target: tuple[float, float, float] | NDArray[np.float64] = PAPER_TARGET,
    breakaway_deadband: float = BREAKAWAY_DEADBAND,
) -> NDArray[np.float64]:
    """The control vector (length ``N_CONTROL``) that makes the kernel evaluate ``law``.

    ``law``: ``"paper"`` (eq. 19 as printed, with PD on q_i - q_if), ``"exact"`` (same PD terms,
    exact gravity for the model's kinematics, exact friction compensation with a break-away term
    under stiction) or ``"none"``. ``target``: (q1f, q2f, q3f) in rad, rad, m.
    ``breakaway_deadband`` (m, exact law only): no break-away for a slider stuck within it of q3f.
    """
    if not (math.isfinite(breakaway_deadband) and breakaway_deadband >= 0.0):
        raise ValueError(
            f"breakaway_deadband must be finite and >= 0 m, got {breakaway_deadband!r}"
        )
    if law not in LAWS:
        raise ValueError(f"law must be one of {tuple(LAWS)}, got {law!r}")
    t = np.asarray(target, dtype=np.float64)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise ValueError(f"target must be 3 finite numbers (rad, rad, m), got {target!r}")
    C = np.zeros(N_CONTROL, dtype=np.float64)
    C[C_LAW] = LAWS[law]
    C[C_C1 : C_C1 + 6] = (gains or PDGains()).as_tuple()
    C[C_Q1F : C_Q3F + 1] = t
    C[C_DEADBAND] = breakaway_deadband
    return C
