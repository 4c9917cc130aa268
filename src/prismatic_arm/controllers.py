"""The paper's PD-with-gravity-compensation law (eq. 19), packed for the compiled kernel.

The law itself is evaluated inside the kernel (``dynamics._law``), so that it can run at every
integration stage (the paper's continuous-time controller) with its friction compensation using
the same instant's normal force N. This module holds its gains and targets and packs them, and
:class:`PDBaseline` turns the law into a policy with Stable-Baselines3's ``predict`` interface,
either as the env's continuous in-the-loop law (zero residual) or as a sampled controller whose
efforts are held over each control period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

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
    forward_dynamics,
    initial_mode,
)

Law = Literal["paper", "exact", "none"]
LAWS: dict[str, int] = {"none": LAW_NONE, "paper": LAW_PAPER, "exact": LAW_EXACT}

#: The paper's desired final state (q1f, q2f, q3f) in rad, rad, m.
PAPER_TARGET = (math.pi / 3.0, math.pi / 3.0, 0.1)
#: Dead band of the exact law's break-away term, m: a tenth of the settling band (1e-3 m), so a
#: slider that sticks inside it is already settled.
BREAKAWAY_DEADBAND = 1e-4
#: The paper's initial state (q1, q2, q3) at rest, rad, rad, m.
PAPER_START = (math.pi / 6.0, math.pi / 4.0, 0.01)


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


class PDBaseline:
    """The paper's baseline (eq. 19, PD on q_i - q_if with gravity and friction compensation) as a
    policy with Stable-Baselines3's ``predict`` interface, so that it goes through the same
    evaluation code as a trained agent.

    ``env``: a :class:`~prismatic_arm.env.PrismaticArmEnv` or a ``gymnasium.make``'d one (its
    ``unwrapped`` is used). The policy reads the env's parameters at every call (they change at
    reset in the RandomIC3 variant), its effort limits, action mode and in-the-loop law.

    ``law``: ``"paper"`` (eq. 19 as printed, targets q_if) or ``"exact"`` (the same PD terms, the
    model's exact gravity g(q), exact friction compensation with |N| while sliding, and under
    stiction a break-away term mu_s |N| sign(PD force)); see ``dynamics._law``.

    ``sampled``:

    * ``False`` (continuous-time control, the paper's setting): the law runs inside the
      integrator at every RK4 stage. The env must be in ``action_mode="residual"`` with
      ``controller == law`` (and its ``gains`` equal to ``gains``); the policy returns the zero
      residual.
    * ``True`` (a sampled controller): the env must be in ``action_mode="effort"``. The policy
      rebuilds the state from the observation (q1 = atan2(sin q1, cos q1), q2 likewise, q3, the
      speeds, target q_f = q - e), takes the friction mode 0 (stuck) if dq3 == 0 else sign(dq3)
      under Coulomb friction, evaluates the law's total efforts at that instant with the kernel
      (including its N-dependent friction compensation), divides them by the effort limits and
      clips to [-1, 1]. The env holds them over the control period.

    ``gains``: the law's :class:`PDGains`; default the env's (``env.gains``, the paper's unless the
    env was made with others).

    A batch of observations ``(n, 11)`` gives actions ``(n, 3)``; every row is read with the env's
    parameters.
    """

    def __init__(
        self,
        env: Any,
        law: Law = "exact",
        sampled: bool = False,
        gains: PDGains | None = None,
    ) -> None:
        # env.py and task.py import this module: import them here, not at the top.
        from prismatic_arm.env import PrismaticArmEnv
        from prismatic_arm.task import OBS_DIM
        from prismatic_arm.vector import PrismaticArmVectorEnv

        arm = getattr(env, "unwrapped", env)
        if isinstance(arm, PrismaticArmVectorEnv):
            # The continuous-time law runs in every sub-env's integrator: the policy only needs
            # the settings, which the sub-envs share.
            if sampled:
                raise ValueError(
                    "a sampled PDBaseline reads one env's parameters: use it on a single env "
                    "(the vector env takes the continuous-time one, sampled=False)"
                )
            arm = arm.settings
        elif not isinstance(arm, PrismaticArmEnv):
            raise TypeError(
                "PDBaseline needs a PrismaticArmEnv (or a wrapper of one) or, continuous-time, "
                f"a PrismaticArmVectorEnv; got {env!r}"
            )
        if law not in ("paper", "exact"):
            raise ValueError(f"law must be 'paper' or 'exact', got {law!r}")
        if gains is not None and not isinstance(gains, PDGains):
            raise ValueError(f"gains must be a PDGains or None, got {gains!r}")
        self.env = arm
        self._obs_dim = OBS_DIM
        self.law: Law = law
        self.sampled = bool(sampled)
        self.gains = arm.gains if gains is None else gains
        if self.sampled:
            if arm.action_mode != "effort":
                raise ValueError(
                    "a sampled PDBaseline computes the efforts itself: the env must be in "
                    f"action_mode='effort', got action_mode={arm.action_mode!r}"
                )
        else:
            if arm.action_mode != "residual" or arm.controller != law:
                raise ValueError(
                    f"a continuous-time PDBaseline(law={law!r}) is the env's in-the-loop law: make "
                    f"the env with action_mode='residual', controller={law!r} (got "
                    f"action_mode={arm.action_mode!r}, controller={arm.controller!r}), or use "
                    "sampled=True with action_mode='effort'"
                )
            if self.gains != arm.gains:
                raise ValueError(
                    f"gains {self.gains} differ from the env's in-the-loop gains {arm.gains}: "
                    "make the env with gains=... instead"
                )

    def __repr__(self) -> str:
        return f"PDBaseline(law={self.law!r}, sampled={self.sampled}, gains={self.gains})"

    def predict(
        self,
        observation: NDArray[np.floating[Any]],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """(action, state): action (3,) or (n, 3) float32 for observation (11,) or (n, 11).

        The policy is deterministic and stateless: ``state`` comes back unchanged and
        ``episode_start`` and ``deterministic`` are ignored.
        """
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        batch = obs.reshape(1, -1) if single else obs
        if batch.ndim != 2 or batch.shape[1] != self._obs_dim:
            raise ValueError(f"observation must have shape (11,) or (n, 11), got {obs.shape}")
        if not self.sampled:
            actions = np.zeros((batch.shape[0], 3), dtype=np.float32)
        else:
            actions = np.stack([self._sampled_action(row) for row in batch])
        return (actions[0] if single else actions), state

    def efforts(self, observation: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """The law's total efforts (M_c01 N·m, M_c12 N·m, F_c23 N) at the state an observation
        (11,) describes, before scaling and clipping."""
        o = np.asarray(observation, dtype=np.float64)
        if o.shape != (self._obs_dim,):
            raise ValueError(f"observation must have shape (11,), got {o.shape}")
        q = np.array([math.atan2(o[1], o[0]), math.atan2(o[3], o[2]), o[4]])
        v = o[5:8]
        target = q - o[8:11]
        params = self.env.params
        d = forward_dynamics(
            params,
            q,
            v,
            mode=initial_mode(params, v[2]),
            control=pack_law(self.law, self.gains, target),
        )
        return d.efforts

    def _sampled_action(self, row: NDArray[np.float64]) -> NDArray[np.float32]:
        a = self.efforts(row) / self.env.effort_limits
        return np.clip(a, -1.0, 1.0).astype(np.float32)
