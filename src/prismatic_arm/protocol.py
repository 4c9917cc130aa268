"""The evaluation protocol: the held-out episodes every results table is measured on, and what is
measured on each.

A policy that is trained, selected and evaluated on the same episodes has learned those
episodes, not a controller. So the episodes are split by reset seed into disjoint ranges:

| split | reset seeds | used for |
|---|---|---|
| training | ``[0, 1_000_000)`` | training runs: algorithm seed ``s``, env seeds ``s + i`` |
| validation | ``[1_000_000, 1_001_000)`` | choosing checkpoints and hyperparameters only |
| test | ``[2_000_000, 2_001_000)`` | the reported numbers: once per committed policy |

Episode ``k`` of a split resets with seed ``first + k`` (``split_seeds``); a split has
:data:`N_EPISODES` = 100 episodes per id unless asked for more (at most 1000). Every registered id
draws its start and target (and RandomIC3 its I_C3) at every reset, so episode ``k`` of a split
is the same start and target on every fixed-I_C3 id, and the baseline and every policy see
exactly the same episodes (:func:`check_same_episodes`). A training env seeded ``s + i`` draws its
episodes from its own generator; reset seeds in the validation and test ranges are never used by
training (:func:`check_training_seeds`, which ``agents/train.py`` calls).

Per episode (:class:`Outcome`): the settling time and overshoot of each coordinate (the env's own
metrics, :mod:`prismatic_arm.metrics`), the final error (mean ``|e_i|`` over the episode's last
second, also in bands), success (all three settled, not terminated), the largest applied effort
over its limit, and the bang-bang bound ``t_bb`` for the episode's own start, target and arm (I_C3
and whatever else the id draws) under the env's effort limits
(:mod:`prismatic_arm.bounds`). Against the baseline on the same episode (:func:`compare`): the
ratio of the largest settling times and the criteria of the agents' target.

Episodes run as the sub-envs of one :class:`~prismatic_arm.vector.PrismaticArmVectorEnv` (sub-env
``i`` is the single env reset with seed ``seeds[i]``, bit for bit), with the policy's ``predict``
called on the batch of observations.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm.bounds import bang_bang_bound
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import DT, MAX_EPISODE_STEPS, SETTLING_BAND
from prismatic_arm.settings import check_integer
from prismatic_arm.variants import PAPER_I_C3

#: Reset seeds of each split: [first, end).
TRAINING_SEEDS: tuple[int, int] = (0, 1_000_000)
SPLITS: dict[str, tuple[int, int]] = {
    "validation": (1_000_000, 1_001_000),
    "test": (2_000_000, 2_001_000),
}
#: Episodes per split and id in every results table.
N_EPISODES = 100
#: The ids the agents' target is stated on: the four fixed I_C3 of Table 1.
EVAL_IDS: tuple[str, ...] = tuple(f"PrismaticArm-IC3-{ic3:.2f}-v0" for ic3 in PAPER_I_C3)
#: The final error is the mean |e_i| over the episode's last second.
FINAL_WINDOW_S = 1.0
#: Samples per coordinate of the configuration box in the per-episode bang-bang bound (the
#: maxima of inertia and holding effort are taken over it; 11 gives the bound of the 21-sample
#: grid of the bounds table to 1e-3 relative on the paper's manoeuvre, in an eighth of the time).
BOUND_GRID = 11
#: Criteria of the agents' target (issue "agents that control the arm"): settling time at most
#: this share of the baseline's on the same episode ...
SPEEDUP_SHARE = 0.25
#: ... with an overshoot no larger than the baseline's or this many bands, whichever is larger ...
OVERSHOOT_ALLOWANCE_BANDS = 0.5
#: ... and a final error of at most this many bands.
FINAL_ERROR_BANDS = 0.25
#: The baseline's env kwargs: the exact law in the loop with a zero residual (continuous time).
BASELINE_ENV_KWARGS: Mapping[str, str] = {"action_mode": "residual", "controller": "exact"}

_BAND = np.asarray(SETTLING_BAND, dtype=np.float64)


def split_seeds(split: str, n_episodes: int = N_EPISODES) -> list[int]:
    """The reset seeds of the first ``n_episodes`` episodes of ``split`` ("validation", "test")."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {tuple(SPLITS)}, got {split!r}")
    first, end = SPLITS[split]
    n_episodes = check_integer("n_episodes", n_episodes, 1, end - first)
    return list(range(first, first + n_episodes))


def check_training_seeds(seed: int, n_envs: int) -> None:
    """Raise ``ValueError`` unless a training run with algorithm seed ``seed`` and ``n_envs``
    envs seeded ``seed + i`` stays inside :data:`TRAINING_SEEDS` (so off every held-out split)."""
    first, end = TRAINING_SEEDS
    if not (first <= seed and seed + n_envs <= end):
        raise ValueError(
            f"training seeds {seed} .. {seed + n_envs - 1} leave the training range "
            f"[{first}, {end}): the validation and test episodes use {SPLITS}"
        )


def final_error(after_step_errors: ArrayLike, terminated: bool) -> tuple[float, float, float]:
    """The final error of one episode: mean |e_i| (rad, rad, m) over its last
    :data:`FINAL_WINDOW_S`, from its errors after each step ``(length, 3)``; inf where the
    episode terminated or is shorter than the window."""
    e = np.asarray(after_step_errors, dtype=np.float64)
    window = int(round(FINAL_WINDOW_S / DT))
    if terminated or e.shape[0] < window:
        return (math.inf, math.inf, math.inf)
    m = np.abs(e[-window:]).mean(axis=0)
    return (float(m[0]), float(m[1]), float(m[2]))


@functools.lru_cache(maxsize=65536)
def _t_bb(
    arm: ArmParams,
    start: tuple[float, ...],
    target: tuple[float, ...],
    effort_limits: tuple[float, ...],
) -> float:
    return bang_bang_bound(
        arm.I_C3,
        start,  # type: ignore[arg-type]
        target,  # type: ignore[arg-type]
        effort_limits,  # type: ignore[arg-type]
        grid=BOUND_GRID,
        arm=arm,
    ).t_bb


@dataclass(frozen=True)
class Outcome:
    """One evaluated episode. Units: rad, rad, m for the coordinates; s for times."""

    env_id: str
    seed: int  #: reset seed
    I_C3: float  #: kg·m²
    start: tuple[float, float, float]  #: q(0), at rest
    target: tuple[float, float, float]  #: q_f
    settling_time: tuple[float, float, float]  #: inf where not settled at the end
    overshoot: tuple[float, float, float]
    final_error: tuple[float, float, float]  #: mean |e_i| over the last second; inf if terminated
    terminated: bool
    status: str  #: the last step's status name ("ok", "out_of_travel", ...)
    return_: float
    length: int  #: steps
    max_effort: tuple[float, float, float]  #: largest |applied effort| / its limit
    t_bb: float  #: bang-bang bound for this start, target and arm, s (NaN if not computed)

    @property
    def success(self) -> bool:
        """All three coordinates settled (finite settling time) and not terminated."""
        return bool(all(math.isfinite(t) for t in self.settling_time) and not self.terminated)

    @property
    def max_settling_time(self) -> float:
        """The largest settling time over q1, q2, q3, s (inf if one did not settle)."""
        return float(max(self.settling_time))

    @property
    def final_error_bands(self) -> tuple[float, float, float]:
        """The final error in units of the settling band."""
        return tuple(float(e / b) for e, b in zip(self.final_error, _BAND, strict=True))  # type: ignore[return-value]

    @property
    def bb_multiple(self) -> float:
        """Largest settling time over the bang-bang bound (inf if not settled)."""
        return self.max_settling_time / self.t_bb

    def row(self) -> dict[str, Any]:
        """A flat dict for CSV."""
        out: dict[str, Any] = {"env_id": self.env_id, "seed": self.seed, "I_C3": self.I_C3}
        for name, values in (
            ("start", self.start),
            ("target", self.target),
            ("settling_time", self.settling_time),
            ("overshoot", self.overshoot),
            ("final_error", self.final_error),
            ("max_effort", self.max_effort),
        ):
            for j, c in enumerate(("q1", "q2", "q3")):
                out[f"{name}_{c}"] = values[j]
        out.update(
            max_settling_time=self.max_settling_time,
            success=self.success,
            terminated=self.terminated,
            status=self.status,
            t_bb=self.t_bb,
            bb_multiple=self.bb_multiple,
            return_=self.return_,
            length=self.length,
        )
        return out


@dataclass
class SplitResult:
    """The episodes of one policy on one split of one id."""

    name: str  #: the policy's name
    env_id: str
    split: str
    env_kwargs: dict[str, Any]
    max_episode_steps: int
    episodes: list[Outcome] = field(default_factory=list)

    @property
    def seeds(self) -> list[int]:
        return [e.seed for e in self.episodes]

    def rows(self) -> list[dict[str, Any]]:
        return [{"policy": self.name, "split": self.split, **e.row()} for e in self.episodes]


PolicyLike = Any  # anything with SB3's predict(obs, state, episode_start, deterministic)


def run_split(
    policy: PolicyLike | Callable[[Any], PolicyLike],
    env_id: str,
    split: str = "validation",
    n_episodes: int = N_EPISODES,
    env_kwargs: Mapping[str, Any] | None = None,
    max_episode_steps: int | None = None,
    deterministic: bool = True,
    name: str = "policy",
    bounds: bool = True,
) -> SplitResult:
    """Run ``policy`` on the first ``n_episodes`` episodes of ``split`` of ``env_id``.

    * ``policy``: anything with ``predict(obs, state=None, episode_start=None,
      deterministic=...) -> (action, state)`` that accepts a batch ``(n, 11)`` of observations
      (an SB3 model, ``agents.policy.TrainedPolicy``,
      :class:`~prismatic_arm.controllers.PDBaseline`), or a callable ``env -> policy`` called
      once on the vector env made here (a class, such as
      :class:`~prismatic_arm.controllers.BrakingController`, is one). A policy with
      ``observe_reset(info)`` gets the reset's info (its ``"I_C3"`` (n,), ...) before its first
      ``predict``: one episode per row here. A
      policy with ``wrap_env(venv)`` (``agents.policy.TrainedPolicy``: its observation and
      action features, as in training) is run on the env that returns: its ``predict`` sees
      that env's observations and its actions go through it; the metrics are the vector env's.
    * ``env_kwargs``: ``make`` kwargs of the policy's env (``action_mode``, ``residual_scale``,
      ...); ``max_episode_steps``: the horizon (default the id's, 3000 = 30 s).
    * ``bounds``: compute each episode's bang-bang bound (cached per start, target, arm and
      effort limits).
    """
    from prismatic_arm.vector import STATUS_CODES, make_vec

    seeds = split_seeds(split, n_episodes)
    kw = dict(env_kwargs or {})
    horizon = MAX_EPISODE_STEPS if max_episode_steps is None else int(max_episode_steps)
    n = len(seeds)
    # A class is a factory, as in evaluation.evaluate: its predict is an unbound function.
    factory = isinstance(policy, type) or not hasattr(policy, "predict")
    if factory and not callable(policy):
        raise TypeError(
            f"policy must have predict() or be a callable env -> policy, got {policy!r}"
        )
    venv = make_vec(env_id, n, max_episode_steps=horizon, **kw)
    try:
        pol = policy(venv) if factory else policy  # type: ignore[operator]
        if not hasattr(pol, "predict"):
            raise TypeError(
                f"the policy factory {policy!r} returned {pol!r}, which has no predict()"
            )
        wrap_env = getattr(pol, "wrap_env", None)
        env = venv if wrap_env is None else wrap_env(venv)
        limits = np.asarray(venv.settings.effort_limits, dtype=np.float64)
        obs, info = env.reset(seed=seeds)
        observe = getattr(pol, "observe_reset", None)
        if observe is not None:  # a policy that takes the episode's parameters from its reset
            observe(info)
        start = venv.states[:, :3]
        target = venv.targets
        ic3 = np.asarray(info["I_C3"], dtype=np.float64)
        # Each episode's own arm (an id may draw I_C3, m3, mu, mu_s at reset), for its bound.
        arms = venv.get_attr("params") if bounds else None
        bound_limits = tuple(float(x) for x in limits)
        errors = np.full((horizon, n, 3), np.nan)
        max_effort = np.zeros((n, 3))
        done = np.zeros(n, dtype=np.bool_)
        metrics: dict[str, NDArray[Any]] = {
            "settling_time": np.full((n, 3), np.inf),
            "overshoot": np.full((n, 3), np.nan),
            "return": np.full(n, np.nan),
            "length": np.zeros(n, dtype=np.int64),
        }
        terminated = np.zeros(n, dtype=np.bool_)
        status = np.zeros(n, dtype=np.int64)
        state: Any = None
        episode_start = np.ones(n, dtype=np.bool_)
        t = 0
        while not done.all():
            action, state = pol.predict(
                obs, state=state, episode_start=episode_start, deterministic=deterministic
            )
            episode_start = np.zeros(n, dtype=np.bool_)
            obs, _, term, trunc, info = env.step(np.asarray(action, dtype=np.float64))
            live = ~done
            errors[t, live] = info["errors"][live]
            stepped = live & info["_efforts"]
            max_effort[stepped] = np.maximum(
                max_effort[stepped], np.abs(info["efforts"][stepped]) / limits
            )
            ended = (term | trunc) & live
            if ended.any():
                em = info["episode_metrics"]
                for key, arr in metrics.items():
                    arr[ended] = em[key][ended]
                terminated[ended] = term[ended]
                status[ended] = info["status"][ended]
                done |= ended
            t += 1
    finally:
        venv.close()
    result = SplitResult(name, env_id, split, kw, horizon)
    for i in range(n):
        length = int(metrics["length"][i])
        final = final_error(errors[:length, i], bool(terminated[i]))
        s0 = tuple(float(x) for x in start[i])
        tg = tuple(float(x) for x in target[i])
        result.episodes.append(
            Outcome(
                env_id=env_id,
                seed=seeds[i],
                I_C3=float(ic3[i]),
                start=s0,  # type: ignore[arg-type]
                target=tg,  # type: ignore[arg-type]
                settling_time=tuple(float(x) for x in metrics["settling_time"][i]),  # type: ignore[arg-type]
                overshoot=tuple(float(x) for x in metrics["overshoot"][i]),  # type: ignore[arg-type]
                final_error=final,
                terminated=bool(terminated[i]),
                status=STATUS_CODES[int(status[i])],
                return_=float(metrics["return"][i]),
                length=length,
                max_effort=tuple(float(x) for x in max_effort[i]),  # type: ignore[arg-type]
                t_bb=_t_bb(arms[i], s0, tg, bound_limits) if arms is not None else math.nan,
            )
        )
    return result


def run_baseline(
    env_id: str,
    split: str = "validation",
    n_episodes: int = N_EPISODES,
    max_episode_steps: int | None = None,
    bounds: bool = True,
) -> SplitResult:
    """The continuous exact PD baseline (the law in the loop, zero residual) on a split."""
    from prismatic_arm.controllers import PDBaseline

    return run_split(
        lambda env: PDBaseline(env, "exact"),
        env_id,
        split,
        n_episodes,
        env_kwargs=BASELINE_ENV_KWARGS,
        max_episode_steps=max_episode_steps,
        name="baseline",
        bounds=bounds,
    )


def check_same_episodes(a: SplitResult, b: SplitResult) -> None:
    """Raise ``ValueError`` unless ``a`` and ``b`` ran the same episodes: same id, split, seeds,
    and bit for bit the same initial states, targets and I_C3."""
    if (a.env_id, a.split, a.seeds) != (b.env_id, b.split, b.seeds):
        raise ValueError(
            f"different episodes: {a.env_id}/{a.split} ({len(a.episodes)}) vs "
            f"{b.env_id}/{b.split} ({len(b.episodes)})"
        )
    for x, y in zip(a.episodes, b.episodes, strict=True):
        if (x.start, x.target, x.I_C3) != (y.start, y.target, y.I_C3):
            raise ValueError(f"episode with seed {x.seed} starts differently in {a.name}, {b.name}")


@dataclass(frozen=True)
class Paired:
    """A policy's episode against the baseline's on the same episode."""

    policy: Outcome
    baseline: Outcome
    horizon_s: float  #: the episode horizon, s: an unsettled episode counts as settling there

    @property
    def ratio(self) -> float:
        """Largest settling time over the baseline's, each censored at the horizon."""
        mine = min(self.policy.max_settling_time, self.horizon_s)
        theirs = min(self.baseline.max_settling_time, self.horizon_s)
        return mine / theirs

    @property
    def fast(self) -> bool:
        """Settled, in at most :data:`SPEEDUP_SHARE` of the baseline's settling time."""
        return self.policy.success and self.ratio <= SPEEDUP_SHARE

    @property
    def overshoot_ok(self) -> bool:
        """Every overshoot at most the baseline's or half a band, whichever is larger."""
        allow = np.maximum(np.asarray(self.baseline.overshoot), OVERSHOOT_ALLOWANCE_BANDS * _BAND)
        return bool(np.all(np.asarray(self.policy.overshoot) <= allow))

    @property
    def meets(self) -> bool:
        """The target's per-episode criterion: fast and no larger overshoot."""
        return self.fast and self.overshoot_ok

    @property
    def on_target(self) -> bool:
        """At rest on the target: every final error at most :data:`FINAL_ERROR_BANDS` bands."""
        return bool(np.all(np.asarray(self.policy.final_error_bands) <= FINAL_ERROR_BANDS))

    @property
    def target(self) -> bool:
        """Every criterion of the agents' target on this episode: :attr:`meets` and
        :attr:`on_target`."""
        return self.meets and self.on_target

    def row(self) -> dict[str, Any]:
        return {
            **self.policy.row(),
            "baseline_max_settling_time": self.baseline.max_settling_time,
            "ratio": self.ratio,
            "fast": self.fast,
            "overshoot_ok": self.overshoot_ok,
            "meets": self.meets,
            "on_target": self.on_target,
            "target": self.target,
        }


def compare(policy: SplitResult, baseline: SplitResult) -> list[Paired]:
    """Pair each episode of ``policy`` with the baseline's on the same episode."""
    check_same_episodes(policy, baseline)
    horizon = policy.max_episode_steps * DT
    return [Paired(p, b, horizon) for p, b in zip(policy.episodes, baseline.episodes, strict=True)]


def evaluate_ids(
    policy: PolicyLike,
    split: str,
    n_episodes: int = N_EPISODES,
    env_kwargs: Mapping[str, Any] | None = None,
    baselines: dict[str, SplitResult] | None = None,
    max_episode_steps: int | None = None,
    ids: Sequence[str] = EVAL_IDS,
    name: str = "policy",
) -> dict[str, list[Paired]]:
    """``policy`` on the first ``n_episodes`` episodes of ``split`` of every id in ``ids``, each
    episode paired with the baseline's on it: ``{id: [Paired, ...]}``. ``baselines`` caches the
    baseline's runs by id (filled here where missing): the same episodes every time."""
    cache = {} if baselines is None else baselines
    out: dict[str, list[Paired]] = {}
    for env_id in ids:
        res = run_split(policy, env_id, split, n_episodes, env_kwargs, max_episode_steps, name=name)
        if env_id not in cache:
            cache[env_id] = run_baseline(env_id, split, n_episodes, max_episode_steps)
        out[env_id] = compare(res, cache[env_id])
    return out


def summarize(pairs: Sequence[Paired]) -> dict[str, float]:
    """Shares and medians over paired episodes: ``success``, ``meets``, ``fast``,
    ``overshoot_ok``, ``on_target``, ``target`` (shares of episodes, see :class:`Paired`),
    ``median_ratio``, ``median_bb_multiple``, ``median_settling_time`` (s), ``max_effort`` (the
    largest over episodes and actuators)."""
    if not pairs:
        raise ValueError("no episodes to summarize")
    return {
        "episodes": float(len(pairs)),
        "success": float(np.mean([p.policy.success for p in pairs])),
        "meets": float(np.mean([p.meets for p in pairs])),
        "fast": float(np.mean([p.fast for p in pairs])),
        "overshoot_ok": float(np.mean([p.overshoot_ok for p in pairs])),
        "on_target": float(np.mean([p.on_target for p in pairs])),
        "target": float(np.mean([p.target for p in pairs])),
        "median_ratio": float(np.median([p.ratio for p in pairs])),
        "median_settling_time": float(np.median([p.policy.max_settling_time for p in pairs])),
        "median_bb_multiple": float(np.median([p.policy.bb_multiple for p in pairs])),
        "max_effort": float(max(max(p.policy.max_effort) for p in pairs)),
    }
