"""The paper's baseline controller as a policy: :class:`PDBaseline`.

The law (eq. 19, PD with gravity and friction compensation) is evaluated by the kernel and packed
by :mod:`prismatic_arm.law`. :class:`PDBaseline` turns it into a policy with Stable-Baselines3's
``predict`` interface, either as the env's continuous in-the-loop law (zero residual) or as a
sampled controller whose efforts are held over each control period, so that the baseline and a
trained agent go through the same evaluation code. It sits above the envs: it reads their
settings and parameters, and nothing below imports it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from prismatic_arm import dynamics
from prismatic_arm.dynamics import initial_mode
from prismatic_arm.env import PrismaticArmEnv
from prismatic_arm.law import Law, PDGains, pack_law
from prismatic_arm.task import OBS_DIM
from prismatic_arm.vector import PrismaticArmVectorEnv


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
        self._packed_for: Any = None  # the ArmParams that _packed holds (efforts)
        self._packed = np.empty(0)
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
        q1, q2, q3 = math.atan2(o[1], o[0]), math.atan2(o[3], o[2]), float(o[4])
        v1, v2, v3 = float(o[5]), float(o[6]), float(o[7])
        target = (q1 - float(o[8]), q2 - float(o[9]), q3 - float(o[10]))
        params = self.env.params
        if params is not self._packed_for:
            # The episode's arm (a new one where a reset draws I_C3), packed once.
            self._packed_for, self._packed = params, params.packed()
        # dynamics.forward_dynamics's right-hand side, for its efforts alone: the sampled
        # baseline evaluates it every control step, and the rest of forward_dynamics (p, N1,
        # N2, the record it returns) was most of the time of a step.
        mode = float(initial_mode(params, v3))
        C = pack_law(self.law, self.gains, target)
        out = dynamics.entry._accel(self._packed, C, q1, q2, q3, v1, v2, v3, mode, 0.0, 0.0, 0.0)
        return np.array(out[5:8])

    def _sampled_action(self, row: NDArray[np.float64]) -> NDArray[np.float32]:
        a = self.efforts(row) / self.env.effort_limits
        return np.clip(a, -1.0, 1.0).astype(np.float32)
