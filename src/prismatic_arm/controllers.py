"""Controllers as policies with Stable-Baselines3's ``predict``: the paper's baseline
(:class:`PDBaseline`) and two laws on top of it, :class:`BrakingController` and
:class:`ScheduledController`.

The baseline law (eq. 19, PD with gravity and friction compensation) is evaluated by the kernel
and packed by :mod:`prismatic_arm.law`. :class:`PDBaseline` turns it into a policy, either as the
env's continuous in-the-loop law (zero residual) or as a sampled controller whose efforts are
held over each control period, so that the baseline and a trained agent go through the same
evaluation code.

The two laws are residual actions (``action_mode="residual"``) on top of the exact in-the-loop
law, which holds the arm against gravity and friction; they replace its slow PD terms by fast
feedback per coordinate (M_c01 with q1, M_c12 with q2, F_c23 with q3, as eq. 19 pairs them):

* :class:`BrakingController` (parameters :class:`BrakingLaw`): a proximate time-optimal
  servomechanism per coordinate (linear PD near the target, the bang-bang braking parabola
  beyond it), its gains from each episode's inertias, with q2 decoupled from q1;
* :class:`ScheduledController` (parameters :class:`GainSchedule`): PD with fixed reference gains
  scaled with each episode's inertias.

Both take the inertias of each episode's own arm (``ArmParams``, the I_C3 and, where the id
draws it, the rest of the arm) from the kernel's mass matrix (:func:`dynamics.mass_matrices`, one
compiled call over the rows), so they run on every arm an env accepts. The controllers sit above
the envs: they read their settings and parameters, and nothing below imports them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from prismatic_arm import dynamics
from prismatic_arm.dynamics import initial_mode
from prismatic_arm.env import PrismaticArmEnv
from prismatic_arm.law import Law, PDGains, pack_law
from prismatic_arm.params import ArmParams, check_number
from prismatic_arm.scenario import DT
from prismatic_arm.task import OBS_DIM
from prismatic_arm.vector import PrismaticArmVectorEnv


def _observation_batch(obs: NDArray[Any]) -> tuple[NDArray[Any], bool]:
    """``(batch (n, 11), single)`` for an observation (11,) or a batch (n, 11) of them; a
    ``ValueError`` for any other shape. ``single``: the caller returns one action."""
    single = obs.ndim == 1
    batch = obs.reshape(1, -1) if single else obs
    if batch.ndim != 2 or batch.shape[1] != OBS_DIM:
        raise ValueError(f"observation must have shape (11,) or (n, 11), got {obs.shape}")
    return batch, single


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
        batch, single = _observation_batch(np.asarray(observation, dtype=np.float64))
        if not self.sampled:
            actions = np.zeros((batch.shape[0], 3), dtype=np.float32)
        else:
            actions = np.stack([self._sampled_action(row) for row in batch])
        return (actions[0] if single else actions), state

    def efforts(self, observation: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """The law's total efforts (M_c01 N·m, M_c12 N·m, F_c23 N) at the state an observation
        (11,) describes, before scaling and clipping."""
        o = np.asarray(observation, dtype=np.float64)
        if o.shape != (OBS_DIM,):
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


# ---- Laws on top of the in-the-loop law (residual mode) ----

#: The env kwargs the residual laws' defaults were chosen with (the ``env_kwargs`` of
#: ``agents/results/law-*/config.yml``): residual actions on the exact law, the residual's range
#: 0.35 of the effort limits.
LAW_ENV_KWARGS: Mapping[str, Any] = MappingProxyType(
    {"action_mode": "residual", "residual_scale": 0.35}
)

#: Index of the speeds dq1, dq2, dq3 (= de/dt) and of the errors e1, e2, e3 in the observation.
SPEED = slice(5, 8)
ERR = slice(8, 11)


def _triple(name: str, value: Any, unit: str, low: float, high: float) -> tuple[float, ...]:
    """One number or three as a tuple of three floats in (low, high]; ``ValueError`` naming
    ``name`` otherwise."""
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be one number or three, in {unit}, got {value!r}") from None
    if not (np.all(np.isfinite(arr)) and np.all(arr > low) and np.all(arr <= high)):
        raise ValueError(f"{name} must lie in ({low:g}, {high:g}] {unit}, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _six(name: str, value: Any, low: float, high: float) -> tuple[float, ...]:
    """One number or six as a tuple of six floats in [low, high]; ``ValueError`` naming ``name``
    otherwise."""
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=np.float64), (6,))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be one number or six, got {value!r}") from None
    if not (np.all(np.isfinite(arr)) and np.all(arr >= low) and np.all(arr <= high)):
        raise ValueError(f"{name} must lie in [{low:g}, {high:g}], got {value!r}")
    return tuple(float(x) for x in arr)


def sampled_radius(omega: float, zeta: float, dt: float = DT) -> float:
    """The spectral radius of the PD loop ``J e'' = -J omega² e - 2 zeta J omega e'`` sampled
    every ``dt`` (s) with its effort held over the period: the loop is stable where it is below
    1. (``J`` cancels.)"""
    A = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([[0.5 * dt * dt], [dt]])
    K = np.array([[omega * omega, 2.0 * zeta * omega]])
    return float(np.max(np.abs(np.linalg.eigvals(A - B @ K))))


@dataclass(frozen=True)
class BrakingLaw:
    """Parameters of :class:`BrakingController`, per coordinate (q1, q2, q3) where three.

    The defaults are the committed law's (``agents/results/law-braking``), chosen on the protocol's
    validation split (the documentation's "What was tried for the agents"). Each field takes one
    number or three; construction validates them, raising ``ValueError`` naming the first
    invalid one.

    * ``omega`` (rad/s, > 0) and ``zeta`` (1, in (0, 10]): natural frequency and damping ratio
      of the linear region. The law is sampled (its effort held over the control period ``dt =
      0.01 s``), so each coordinate's pair must give a stable sampled loop on its inertia: the
      closed loop of ``J e'' = effort`` with the effort held (:func:`sampled_radius`) must have a
      spectral radius below 1 (with ``zeta = 1`` that is ``omega dt < 1``).
    * ``fraction`` (1, in (0, 1]): the deceleration ``a`` the braking curve assumes, as a share
      of the residual's range over the coordinate's largest inertia; above 1 it would assume a
      deceleration the residual cannot give.
    * ``decades`` (in [0, 2]): decades of ``omega`` and ``zeta`` per unit of a modulation ``u``
      (:meth:`BrakingController.action`; a network's action in residual policies).
    """

    omega: tuple[float, float, float] = (40.0, 45.0, 30.0)
    zeta: tuple[float, float, float] = (1.0, 1.0, 1.4)
    fraction: tuple[float, float, float] = (0.7, 0.7, 0.7)
    decades: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "omega", _triple("omega", self.omega, "rad/s", 0.0, math.inf))
        object.__setattr__(self, "zeta", _triple("zeta", self.zeta, "(1)", 0.0, 10.0))
        for k, (w, z) in enumerate(zip(self.omega, self.zeta, strict=True)):
            rho = sampled_radius(w, z)
            if not rho < 1.0:
                raise ValueError(
                    f"omega and zeta of q{k + 1} ({w:g} rad/s, {z:g}) make the linear region "
                    f"unstable when sampled every {DT:g} s (spectral radius {rho:.3g} >= 1)"
                )
        object.__setattr__(self, "fraction", _triple("fraction", self.fraction, "(1)", 0.0, 1.0))
        d = check_number("decades", self.decades, "decades", 0.0, False)
        if d > 2.0:
            raise ValueError(f"decades must lie in [0, 2], got {self.decades!r}")
        object.__setattr__(self, "decades", d)


#: Reference gains of :class:`GainSchedule` (``KP_REF``: N·m/rad, N·m/rad, N/m; ``KD_REF``:
#: N·m·s/rad, N·m·s/rad, N·s/m): ``J ω²`` and ``2 J ω`` at ω = 20 rad/s (0.2 rad per control
#: period, well inside the stable range of a sampled PD law), rounded, for the paper's arm:
#: J = 0.0245 kg·m² (q1), 0.05 kg·m² (q2, :data:`Q2_INERTIA_REF`) and 0.2 kg (q3).
KP_REF = (10.0, 20.0, 80.0)
KD_REF = (1.0, 2.0, 8.0)
#: The inertia about joint 2 that the q2 reference gains are for (``KP_REF[1] / 20²``), kg·m².
Q2_INERTIA_REF = 0.05


@dataclass(frozen=True)
class GainSchedule:
    """Parameters of :class:`ScheduledController`: six gains (kp1, kp2, kp3, kd1, kd2, kd3) as
    exponents ``w`` of ``10^(decades w)`` times :data:`KP_REF`, :data:`KD_REF`.

    With ``d = log10(J2 / Q2_INERTIA_REF) / decades``, ``J2`` the episode's inertia about joint 2
    that does not move with the slider (``M22`` at ``q3 = 0``), the gains' exponents are
    ``offset + schedule d + lighter min(d, 0)``: each gain times ``(J2 / 0.05 kg·m²) **
    schedule_k``, and ``** lighter_k`` more where link 2 is lighter than the reference. The q1
    and q3 gains are also scaled by ``M11`` and ``M33`` over the paper arm's (1 on the
    registered ids), so that each loop keeps its speed on another arm.

    The defaults are the committed law ``agents/results/law-scheduled3`` (``lighter`` of
    :data:`SCHEDULED2`: ``agents/results/law-scheduled2``), chosen on the protocol's validation
    split (the documentation's "What was tried for the agents"). Each field takes one number or
    six; construction validates them, raising ``ValueError`` naming the first invalid one.

    * ``offset`` (decades / ``decades``, in [-2, 2]): the gains' exponents on the reference arm.
    * ``schedule``, ``lighter`` (1, in [-2, 2]): exponents of ``J2 / Q2_INERTIA_REF``.
    * ``decades`` (in (0, 3]): decades of gain per unit of exponent (and of a modulation ``u``,
      :meth:`ScheduledController.action`).
    """

    offset: tuple[float, ...] = (0.0, 0.0, 0.0, 0.2, 0.2, 0.2)
    schedule: tuple[float, ...] = (0.0, 1.0, 0.0, 0.0, 1.0, 0.0)
    lighter: tuple[float, ...] = (0.6, -0.3, 0.0, 0.8, -0.15, 0.0)
    decades: float = 1.5

    def __post_init__(self) -> None:
        for name in ("offset", "schedule", "lighter"):
            object.__setattr__(self, name, _six(name, getattr(self, name), -2.0, 2.0))
        d = check_number("decades", self.decades, "decades", 0.0, True)
        if d > 3.0:
            raise ValueError(f"decades must lie in (0, 3], got {self.decades!r}")
        object.__setattr__(self, "decades", d)


#: ``agents/results/law-scheduled2``: the schedule whose q1 gains follow J2 only where link 2 is
#: lighter than the reference.
SCHEDULED2 = GainSchedule(lighter=(1.0, 0.0, 0.0, 1.0, 0.0, 0.0))


def _target_env(env: Any) -> Any:
    """The PrismaticArmEnv or PrismaticArmVectorEnv under wrappers (Gymnasium's ``unwrapped``,
    Stable-Baselines3's ``venv``)."""
    arm = env
    for _ in range(64):
        if isinstance(arm, (PrismaticArmEnv, PrismaticArmVectorEnv)):
            return arm
        inner = getattr(arm, "unwrapped", arm)
        if inner is arm:
            inner = getattr(arm, "venv", arm)
        if inner is arm:
            break
        arm = inner
    raise TypeError(
        "a controller needs a PrismaticArmEnv or a PrismaticArmVectorEnv (or a wrapper of one), "
        f"got {env!r}"
    )


def check_residual_law(settings: Any, law: str) -> None:
    """Raise ``ValueError`` unless an env with these settings (``EnvSettings``) meets what the
    residual laws assume: residual actions on top of an in-the-loop law that holds the arm
    against gravity exactly (the exact law, or the paper's law under the paper's kinematics,
    for which its printed gravity terms are the model's)."""
    if settings.action_mode != "residual":
        raise ValueError(
            f"the {law} law is a residual on top of the in-the-loop law, which holds the arm "
            "against gravity and friction: make the env with action_mode='residual' (got "
            f"action_mode={settings.action_mode!r})"
        )
    if settings.controller == "paper" and settings.params.kinematics != "paper":
        raise ValueError(
            f"the {law} law assumes the in-the-loop law compensates gravity exactly; the paper's "
            "law (eq. 19 as printed) does not under kinematics='chain': make the env with "
            "controller='exact'"
        )


class EpisodeState(NamedTuple):
    """What a residual law keeps of each episode (one row per observation of the batch): the
    packed arm ``params`` (n, N_PARAMS) the episode runs on and the law's ``values`` for it (the
    braking law's inertias (n, 3), the gain schedule's exponents (n, 6))."""

    params: NDArray[np.float64]
    values: NDArray[np.float64]


class _ResidualController:
    """What the residual laws share: the env, its residual's range, the batch and the per-episode
    state of :meth:`predict`."""

    _name = "residual"

    def __init__(self, env: Any) -> None:
        self.env = _target_env(env)
        settings = self.env.settings
        check_residual_law(settings, self._name)
        #: Efforts at residual action ±1 (N·m, N·m, N).
        self.effort_scale = np.asarray(settings.effort_limits, dtype=np.float64) * float(
            settings.residual_scale
        )

    def episode_params(self) -> NDArray[np.float64]:
        """The packed parameters (n, N_PARAMS) of each (sub-)env's current episode: its arm
        with the episode's I_C3 (and the rest of the arm, where the id draws it)."""
        if isinstance(self.env, PrismaticArmVectorEnv):
            return np.stack([p.packed() for p in self.env.get_attr("params")])
        return self.env.params.packed().reshape(1, -1)

    def episode_values(
        self, observation: NDArray[np.float64], params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        raise NotImplementedError

    def episode_state(
        self, observation: NDArray[np.floating[Any]], params: ArmParams | NDArray[np.float64]
    ) -> EpisodeState:
        """The :class:`EpisodeState` of episodes that start at ``observation`` (n, 11) on the
        arms ``params`` (an ``ArmParams``, or packed rows: 1 for every row, or n)."""
        o = np.asarray(observation, dtype=np.float64).reshape(-1, OBS_DIM)
        packed = params.packed() if isinstance(params, ArmParams) else params
        rows = np.atleast_2d(np.asarray(packed, dtype=np.float64))
        rows = np.ascontiguousarray(np.broadcast_to(rows, (o.shape[0], rows.shape[1])))
        return EpisodeState(rows, self.episode_values(o, rows))

    def action(
        self,
        observation: NDArray[np.floating[Any]],
        state: EpisodeState,
        u: NDArray[np.floating[Any]] | None = None,
    ) -> NDArray[np.float32]:
        raise NotImplementedError

    def predict(
        self,
        observation: NDArray[np.floating[Any]],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], EpisodeState]:
        """(action, state): the residual action (3,) or (n, 3) float32 for observation (11,) or
        (n, 11), and the episodes' :class:`EpisodeState` (one row per observation).

        Pass the returned ``state`` back on the next call, with ``episode_start`` true for the
        rows whose observation is the first of an episode (as Stable-Baselines3's
        ``evaluate_policy`` and :func:`prismatic_arm.protocol.run_split` do): those rows read
        their episode's arm from the env then. With ``state`` None (or of another batch size)
        every row starts an episode. ``deterministic`` is ignored: the law is deterministic.
        """
        batch, single = _observation_batch(np.asarray(observation))
        n = batch.shape[0]
        if not isinstance(state, EpisodeState) or state.values.shape[0] != n:
            state = self.episode_state(batch, self._params_for(n))
        elif episode_start is not None:
            rows = np.asarray(episode_start, dtype=np.bool_).reshape(n)
            if rows.any():
                fresh = self.episode_state(batch[rows], self._params_for(n)[rows])
                params, values = state.params.copy(), state.values.copy()
                params[rows], values[rows] = fresh
                state = EpisodeState(params, values)
        actions = self.action(batch, state)
        return (actions[0] if single else actions), state

    def _params_for(self, n: int) -> NDArray[np.float64]:
        params = self.episode_params()
        if params.shape[0] not in (1, n):
            raise ValueError(f"{n} observations for an env of {params.shape[0]} sub-envs")
        return np.ascontiguousarray(np.broadcast_to(params, (n, params.shape[1])))


def configuration(observation: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
    """(q1, q2, q3) (..., 3) of observations (..., 11): rad, rad, m."""
    o = np.asarray(observation, dtype=np.float64)
    return np.stack(
        [np.arctan2(o[..., 1], o[..., 0]), np.arctan2(o[..., 3], o[..., 2]), o[..., 4]], axis=-1
    )


def braking_inertia(
    observation: NDArray[np.floating[Any]], params: ArmParams | NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each coordinate's largest inertia between the configuration of each observation (n, 11)
    and its target (``q - e``): ``M11``, ``M22``, ``M33`` (kg·m², kg·m², kg; (n, 3)) of the
    kernel's mass matrix for each row's arm ``params`` (an ``ArmParams``, or packed rows (1 or
    n, N_PARAMS)). ``M11`` and ``M33`` do not depend on the configuration and ``M22`` grows
    with ``q3²``, so the largest is at the end with the larger ``|q3|``."""
    o = np.asarray(observation, dtype=np.float64).reshape(-1, OBS_DIM)
    q = configuration(o)
    q[:, 2] = np.maximum(np.abs(q[:, 2]), np.abs(q[:, 2] - o[:, ERR][:, 2]))
    M = dynamics.mass_matrices(params, q)
    return np.ascontiguousarray(np.diagonal(M, axis1=1, axis2=2))


class BrakingController(_ResidualController):
    """The braking law as a policy with Stable-Baselines3's ``predict``: a proximate
    time-optimal servomechanism per coordinate (Workman, Franklin and Powell) as the residual
    action on top of the env's exact in-the-loop law (``action_mode="residual"``).

    Per coordinate, with the episode's largest inertia ``J`` (:func:`braking_inertia`, from the
    episode's first observation and arm), the residual's range ``s`` (efforts at residual ±1)
    and the :class:`BrakingLaw` ``omega``, ``zeta``, ``fraction``::

        effort = -kp phi(e) - kd de/dt,   kp = J omega²,  kd = 2 zeta J omega,
        phi(e) = e                               where |e| <= e_l,
                 sign(e) (2 sqrt(e_l |e|) - e_l)    beyond (C¹ at e_l),
        e_l = 2 a zeta² / omega²,  a = fraction s / J.

    Far from the target the effort vanishes on the curve ``de/dt = -sign(e) (sqrt(2 a |e|) -
    omega e_l / (2 zeta))``, the bang-bang braking parabola of deceleration ``a`` shifted by a
    constant: the law accelerates until the arm reaches it and brakes along it, and the linear
    region settles the last ``e_l``. Then q2's effort gets ``M12 u1 / J1`` (q1's commanded
    acceleration through the inertial coupling, ``M12`` of the kernel at the observation) and
    q1's gets q2's effort (the reaction of M_c12 on link 1), each within the residual's range;
    all are divided by ``s`` and clipped to [-1, 1]. At the target at rest it is zero.

    * ``env``: a :class:`~prismatic_arm.env.PrismaticArmEnv` or a
      :class:`~prismatic_arm.vector.PrismaticArmVectorEnv` (or a wrapper of either) made with
      ``action_mode="residual"`` and the exact law (``ValueError`` otherwise, naming the
      assumption that fails). Any arm: the inertias are the episode's, read from the env at
      each episode's start.
    * ``law``: the :class:`BrakingLaw` (default: the committed law's parameters).

    ``predict`` takes one observation (11,) or a batch (n, 11) (one row per sub-env of a vector
    env); its state (:class:`EpisodeState`) holds each row's arm and inertias (n, 3). For a
    residual policy on top of the law, :meth:`episode_state` and :meth:`action` (with a
    modulation ``u``) are the same law as functions of the observations.
    """

    _name = "braking"

    def __init__(self, env: Any, law: BrakingLaw | None = None) -> None:
        if law is not None and not isinstance(law, BrakingLaw):
            raise ValueError(f"law must be a BrakingLaw or None, got {law!r}")
        super().__init__(env)
        self.law = BrakingLaw() if law is None else law

    def __repr__(self) -> str:
        return f"BrakingController(law={self.law})"

    def episode_values(
        self, observation: NDArray[np.float64], params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The inertias (n, 3) of episodes that start at ``observation`` (n, 11) on the arms
        ``params`` (n, N_PARAMS): :func:`braking_inertia`."""
        return braking_inertia(observation, params)

    def action(
        self,
        observation: NDArray[np.floating[Any]],
        state: EpisodeState,
        u: NDArray[np.floating[Any]] | None = None,
    ) -> NDArray[np.float32]:
        """The residual action (n, 3) float32 at observations (n, 11) of the episodes
        ``state`` (:meth:`episode_state`: their arms and inertias), with ``omega`` and ``zeta``
        times ``10^(decades u)`` (``u`` (n, 6): ``u[:, :3]`` on omega, ``u[:, 3:]`` on zeta,
        clipped to [-1, 1]; None: the law as given)."""
        law = self.law
        o = np.asarray(observation, dtype=np.float64).reshape(-1, OBS_DIM)
        scale = self.effort_scale
        J = np.asarray(state.values, dtype=np.float64)
        om = np.asarray(law.omega, dtype=np.float64)
        ze = np.asarray(law.zeta, dtype=np.float64)
        if u is not None:
            w = np.clip(np.asarray(u, dtype=np.float64), -1.0, 1.0)
            om = om * 10.0 ** (law.decades * w[..., :3])
            ze = ze * 10.0 ** (law.decades * w[..., 3:6])
        e, de = o[..., ERR], o[..., SPEED]
        a = np.asarray(law.fraction, dtype=np.float64) * scale / J
        e_l = 2.0 * a * ze * ze / (om * om)
        ae = np.abs(e)
        phi = np.where(ae <= e_l, e, np.sign(e) * (2.0 * np.sqrt(e_l * ae) - e_l))
        effort = -J * om * om * phi - 2.0 * ze * J * om * de
        u1 = np.clip(effort[..., 0], -scale[0], scale[0])
        # M12 at the observation's configuration, for the episode's arm.
        m12 = dynamics.mass_matrices(state.params, configuration(o))[:, 0, 1]
        effort[..., 1] += m12 * u1 / J[..., 0]
        effort[..., 0] += np.clip(effort[..., 1], -scale[1], scale[1])
        return np.clip(effort / scale, -1.0, 1.0).astype(np.float32)


def q2_inertia(params: ArmParams | NDArray[np.float64]) -> NDArray[np.float64]:
    """The inertia about joint 2 that does not move with the slider, ``M22`` at ``q3 = 0``
    (``m2 L2²/4 + I_C2 + I_C3``, kg·m²), of each arm (an ``ArmParams`` or packed rows)."""
    P = params.packed() if isinstance(params, ArmParams) else params
    rows = np.atleast_2d(np.asarray(P, dtype=np.float64))
    return dynamics.mass_matrices(rows, np.zeros((rows.shape[0], 3)))[:, 1, 1]


class ScheduledController(_ResidualController):
    """The gain-scheduled PD law as a policy with Stable-Baselines3's ``predict``: the residual
    action on top of the env's exact in-the-loop law (``action_mode="residual"``)

        effort_k = -kp_k e_k - kd_k de_k/dt   (M_c01 with q1, M_c12 with q2, F_c23 with q3),

    with each episode's gains from its arm (:class:`GainSchedule`), divided by the residual's
    range and clipped to [-1, 1]. It vanishes at the target at rest, so it cannot hold the arm
    off its target with a bias.

    * ``env``: as for :class:`BrakingController`.
    * ``schedule``: the :class:`GainSchedule` (default: the committed ``law-scheduled3``).

    ``predict`` takes one observation (11,) or a batch (n, 11); its state
    (:class:`EpisodeState`) holds each row's arm and gain exponents (n, 6), set at each
    episode's start from the env's arm.
    """

    _name = "scheduled"

    def __init__(self, env: Any, schedule: GainSchedule | None = None) -> None:
        if schedule is not None and not isinstance(schedule, GainSchedule):
            raise ValueError(f"schedule must be a GainSchedule or None, got {schedule!r}")
        super().__init__(env)
        self.schedule = GainSchedule() if schedule is None else schedule
        paper = dynamics.mass_matrices(ArmParams(), np.zeros((1, 3)))[0]
        self._reference = (paper[0, 0], paper[2, 2])

    def __repr__(self) -> str:
        return f"ScheduledController(schedule={self.schedule})"

    def episode_values(
        self, observation: NDArray[np.float64], params: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The gain exponents (n, 6) of episodes on the arms ``params`` (n, N_PARAMS)."""
        s = self.schedule
        M = dynamics.mass_matrices(params, np.zeros((params.shape[0], 3)))
        d = np.log10(M[:, 1, 1] / Q2_INERTIA_REF) / s.decades
        w = (
            np.asarray(s.offset)
            + np.asarray(s.schedule) * d[:, None]
            + np.asarray(s.lighter) * np.minimum(d, 0.0)[:, None]
        )
        # q1 and q3 gains follow M11 and M33 (the exponent adds 0 where they are the paper's).
        for k, j in ((0, 0), (2, 2)):
            shift = np.log10(M[:, j, j] / self._reference[0 if j == 0 else 1]) / s.decades
            w[:, k] = w[:, k] + shift
            w[:, k + 3] = w[:, k + 3] + shift
        return w

    def action(
        self,
        observation: NDArray[np.floating[Any]],
        state: EpisodeState,
        u: NDArray[np.floating[Any]] | None = None,
    ) -> NDArray[np.float32]:
        """The residual action (n, 3) float32 at observations (n, 11) of the episodes ``state``
        (:meth:`episode_state`: their gain exponents), plus a modulation ``u`` (n, 6; clipped
        to [-1, 1], in the same units; None: the law as given)."""
        s = self.schedule
        o = np.asarray(observation, dtype=np.float64).reshape(-1, OBS_DIM)
        w = np.clip(np.zeros(6) if u is None else np.asarray(u, dtype=np.float64), -1.0, 1.0)
        w = w + np.asarray(state.values, dtype=np.float64)
        kp = np.asarray(KP_REF) * 10.0 ** (s.decades * w[..., :3])
        kd = np.asarray(KD_REF) * 10.0 ** (s.decades * w[..., 3:6])
        effort = -kp * o[..., ERR] - kd * o[..., SPEED]
        return np.clip(effort / self.effort_scale, -1.0, 1.0).astype(np.float32)
