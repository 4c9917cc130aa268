"""Episodes of one policy on one env, with their trajectories: the paper's manoeuvre (Table 1,
the figures) and single-episode checks.

:func:`evaluate` makes the env with ``gymnasium.make``, runs a policy with Stable-Baselines3's
``predict(obs, state=None, episode_start=None, deterministic=...) -> (action, state)`` interface
for ``n_episodes`` episodes, records each trajectory and reads its step-response metrics from the
env's own ``info["episode_metrics"]`` (:mod:`prismatic_arm.metrics`: overshoot past the target and
settling time, the first output time from which ``|e_i|`` stays below ``e_i0 = 1e-3`` to the end
of the run), so that the metrics are defined once. Every number on the held-out episodes (the
agents' results, the controllers' and the baseline's rows on the test split) is measured by
:func:`prismatic_arm.protocol.run_split` instead, on the vector env, from the same metrics; a
policy with its own features (``wrap_env``: ``agents.policy.TrainedPolicy``) runs there only.

Seeds: episode ``k`` (0-based) resets with ``seed=seed + k``, so a result is reproduced by its
``(env_id, env_kwargs, max_episode_steps, seed, n_episodes)`` and the policy. Every id draws its
start and target (RandomIC3 also its I_C3) at every reset, so the seed selects the episode; with
``variants.PAPER_MANOEUVRE`` a fixed-I_C3 id draws nothing. The held-out episodes on which
trained agents are compared with the baseline are :mod:`prismatic_arm.protocol`'s (vectorized;
the same episodes as this function's with the same reset seeds).

Example::

    from prismatic_arm.controllers import PDBaseline
    from prismatic_arm.evaluation import evaluate
    from prismatic_arm.variants import PAPER_MANOEUVRE

    res = evaluate(
        lambda env: PDBaseline(env, "exact"),
        "PrismaticArm-IC3-0.15-v0",
        env_kwargs={"action_mode": "residual", **PAPER_MANOEUVRE},
    )
    print(res.summary())
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import gymnasium
import numpy as np
from numpy.typing import NDArray

import prismatic_arm  # noqa: F401  (registers the ids)
from prismatic_arm.env import PrismaticArmEnv, termination_reason
from prismatic_arm.settings import check_integer

#: Names of the three coordinates in flat rows and summaries.
COORDS: tuple[str, str, str] = ("q1", "q2", "q3")


class Policy(Protocol):
    """Anything with Stable-Baselines3's ``predict``: an SB3 model, :class:`PDBaseline`, ..."""

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = ...,
    ) -> tuple[Any, Any]: ...


PolicyFactory = Callable[[gymnasium.Env], Policy]  # type: ignore[type-arg]


@dataclass
class EpisodeRecord:
    """One evaluated episode. T is its number of steps; output times are ``t = k dt``.

    Per-step arrays are empty (length 0) when :func:`evaluate` ran with ``record=False``.
    """

    t: NDArray[np.float64]  # (T+1,) output times, s
    q: NDArray[np.float64]  # (T+1, 3) q1, q2 [rad], q3 [m]
    v: NDArray[np.float64]  # (T+1, 3) speeds: rad/s, rad/s, m/s
    errors: NDArray[np.float64]  # (T+1, 3) e = q - q_f (angles wrapped): rad, rad, m
    N: NDArray[np.float64]  # (T,) normal force on the slider at each step's end, N
    p: NDArray[np.float64]  # (T,) application point of N from A, m (NaN where undefined)
    friction: NDArray[np.float64]  # (T,) friction force on the slider along link 2, N
    contact_forces: NDArray[np.float64]  # (T, 2) the bearing's N1, N2 (N1 + N2 = N), N
    efforts: NDArray[np.float64]  # (T, 3) applied M_c01 [N·m], M_c12 [N·m], F_c23 [N]
    rewards: NDArray[np.float64]  # (T,)
    overshoot: NDArray[np.float64]  # (3,) largest excursion past the target: rad, rad, m
    settling_time: NDArray[np.float64]  # (3,) s; inf where the episode ended outside the band
    return_: float  # sum of the rewards
    length: int  # T
    terminated: bool
    termination: str | None  # the env's reason, or None
    success: bool  # all three settled (finite settling time) and not terminated
    I_C3: float  # slider inertia of this episode, kg·m²
    seed: int = 0  # the reset seed of this episode

    @property
    def max_settling_time(self) -> float:
        """The largest settling time over the three coordinates, s."""
        return float(np.max(self.settling_time))

    def metric_columns(self) -> dict[str, float]:
        """``overshoot_q{1,2,3}`` then ``settling_time_q{1,2,3}`` (s), for CSV rows."""
        row = {f"overshoot_{name}": float(self.overshoot[j]) for j, name in enumerate(COORDS)}
        for j, name in enumerate(COORDS):
            row[f"settling_time_{name}"] = float(self.settling_time[j])
        return row


@dataclass
class EvaluationResult:
    """The episodes of one :func:`evaluate` call and how they were produced."""

    env_id: str
    env_kwargs: dict[str, Any]
    seed: int
    max_episode_steps: int | None
    dt: float
    episodes: list[EpisodeRecord] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        """Means over the episodes: ``overshoot_q{1,2,3}``, ``settling_time_q{1,2,3}`` (s),
        ``max_settling_time`` (s, the largest over coordinates, averaged), ``return_mean``,
        ``return_std``, ``success_rate``, ``length_mean``, ``n_episodes``. A mean that includes
        an unsettled episode is ``inf``."""
        eps = self.episodes
        if not eps:
            raise ValueError("no episodes to summarize")
        over = np.array([e.overshoot for e in eps])
        ts = np.array([e.settling_time for e in eps])
        ret = np.array([e.return_ for e in eps])
        out: dict[str, Any] = {"n_episodes": len(eps)}
        for j, name in enumerate(COORDS):
            out[f"overshoot_{name}"] = float(over[:, j].mean())
        for j, name in enumerate(COORDS):
            out[f"settling_time_{name}"] = float(ts[:, j].mean())
        out["max_settling_time"] = float(ts.max(axis=1).mean())
        out["return_mean"] = float(ret.mean())
        out["return_std"] = float(ret.std())
        out["success_rate"] = float(np.mean([e.success for e in eps]))
        out["length_mean"] = float(np.mean([e.length for e in eps]))
        return out

    def to_rows(self) -> list[dict[str, Any]]:
        """One flat dict per episode (for CSV): id, episode, seed, I_C3, metrics, outcome."""
        rows = []
        for k, e in enumerate(self.episodes):
            row: dict[str, Any] = {"env_id": self.env_id, "episode": k, "seed": e.seed}
            row["I_C3"] = e.I_C3
            row.update(e.metric_columns())
            row["max_settling_time"] = e.max_settling_time
            row["return"] = e.return_
            row["length"] = e.length
            row["terminated"] = e.terminated
            row["termination"] = e.termination or ""
            row["success"] = e.success
            rows.append(row)
        return rows


def _resolve_policy(policy: Policy | PolicyFactory, env: gymnasium.Env) -> Policy:  # type: ignore[type-arg]
    if hasattr(policy, "wrap_env"):
        raise TypeError(
            "this policy runs on its own features of the vector env (wrap_env): evaluate it "
            "with prismatic_arm.protocol.run_split"
        )
    if hasattr(policy, "predict") and not isinstance(policy, type):  # a class is a factory
        return policy  # type: ignore[return-value]
    if callable(policy):
        built = policy(env)
        if not hasattr(built, "predict"):
            raise TypeError(f"the policy factory returned {built!r}, which has no predict()")
        return built
    raise TypeError(f"policy must have predict() or be a callable env -> policy, got {policy!r}")


def evaluate(
    policy: Policy | PolicyFactory,
    env_id: str = "PrismaticArm-v0",
    n_episodes: int = 1,
    seed: int = 0,
    env_kwargs: Mapping[str, Any] | None = None,
    max_episode_steps: int | None = None,
    deterministic: bool = True,
    record: bool = True,
) -> EvaluationResult:
    """Run ``policy`` on ``env_id`` for ``n_episodes`` episodes and measure each.

    * ``policy``: anything with ``predict(obs, state=None, episode_start=None,
      deterministic=...) -> (action, state)`` (an SB3 model, :class:`PDBaseline`), or a callable
      ``env -> policy`` called once on the env made here (so a :class:`PDBaseline` can read it).
      A policy with ``observe_reset(info)`` gets each episode's reset info before its first
      ``predict``.
    * ``env_id``: a registered id (``prismatic_arm.VARIANT_IDS``); ``env_kwargs``: extra
      ``gymnasium.make`` kwargs (``action_mode``, ``kinematics``, ...); ``max_episode_steps``:
      the horizon in steps of 0.01 s (default: the id's, ``MAX_EPISODE_STEPS`` = 3000).
    * ``seed``: episode ``k`` resets with ``seed + k``.
    * ``deterministic``: passed to ``predict``.
    * ``record``: keep the per-step trajectory in each :class:`EpisodeRecord` (metrics are kept
      either way).
    """
    n_episodes = check_integer("n_episodes", n_episodes)
    kwargs = dict(env_kwargs or {})
    make_kw: dict[str, Any] = dict(kwargs)
    if max_episode_steps is not None:
        make_kw["max_episode_steps"] = int(max_episode_steps)
    env = gymnasium.make(env_id, **make_kw)
    arm = env.unwrapped
    if not isinstance(arm, PrismaticArmEnv):
        raise TypeError(f"{env_id!r} is not a PrismaticArmEnv")
    try:
        pol = _resolve_policy(policy, env)
        result = EvaluationResult(env_id, kwargs, int(seed), max_episode_steps, arm.dt)
        for k in range(n_episodes):
            episode = _run_episode(env, arm, pol, int(seed) + k, deterministic, record)
            result.episodes.append(episode)
    finally:
        env.close()
    return result


def _run_episode(
    env: gymnasium.Env,  # type: ignore[type-arg]
    arm: PrismaticArmEnv,
    policy: Policy,
    seed: int,
    deterministic: bool,
    record: bool,
) -> EpisodeRecord:
    obs, info = env.reset(seed=seed)
    observe = getattr(policy, "observe_reset", None)
    if observe is not None:  # a policy that takes the episode's parameters from its reset
        observe(info)
    I_C3 = float(info["I_C3"])
    xs = [arm.state] if record else []
    errs = [info["errors"]] if record else []
    per_step: list[tuple[float, float, float, float, float, float]] = []
    efforts: list[NDArray[np.float64]] = []
    state: Any = None
    episode_start = np.ones((1,), dtype=bool)
    terminated = truncated = False
    while not (terminated or truncated):
        action, state = policy.predict(
            obs, state=state, episode_start=episode_start, deterministic=deterministic
        )
        episode_start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        if record:
            xs.append(arm.state)
            errs.append(info["errors"])
            # info["p"] reads 0 where undefined (p_defined False); the record keeps NaN there.
            p = info["p"] if info["p_defined"] else math.nan
            per_step.append(
                (info["N"], p, info["friction_force"], float(reward), info["N1"], info["N2"])
            )
            efforts.append(info["efforts"])
    # On termination the env puts them in info; on truncation (by the TimeLimit, which the env
    # cannot see) they are read from the env directly: the same folded metrics.
    m = info["episode_metrics"] if "episode_metrics" in info else arm.episode_metrics()
    length = int(m["length"])
    settling = np.asarray(m["settling_time"], dtype=np.float64).copy()
    term = bool(terminated)
    X = np.array(xs, dtype=np.float64).reshape(-1, 6)
    S = np.array(per_step, dtype=np.float64).reshape(-1, 6)
    return EpisodeRecord(
        t=np.arange(X.shape[0], dtype=np.float64) * arm.dt,
        q=X[:, :3].copy(),
        v=X[:, 3:].copy(),
        errors=np.array(errs, dtype=np.float64).reshape(-1, 3),
        N=S[:, 0].copy(),
        p=S[:, 1].copy(),
        friction=S[:, 2].copy(),
        contact_forces=S[:, 4:6].copy(),
        efforts=np.array(efforts, dtype=np.float64).reshape(-1, 3),
        rewards=S[:, 3].copy(),
        overshoot=np.asarray(m["overshoot"], dtype=np.float64).copy(),
        settling_time=settling,
        return_=float(m["return"]),
        length=length,
        terminated=term,
        termination=termination_reason(info),
        success=bool(np.all(np.isfinite(settling)) and not term),
        I_C3=I_C3,
        seed=seed,
    )
