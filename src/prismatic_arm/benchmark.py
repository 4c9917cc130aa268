"""The baseline benchmark's runs: the paper's Table 1 in several settings, the baseline on every
registered variant, a sweep over the speed of the motion, and the bearing's runs. Their tables
(Markdown and CSV) and figures are written by :mod:`prismatic_arm.results`, every number in
their prose read off these runs.

Everything runs through the envs with the :class:`~prismatic_arm.controllers.PDBaseline` policy
(:func:`prismatic_arm.evaluation.evaluate`; the continuous variants through
:func:`prismatic_arm.protocol.run_baseline` on the vector env): there is no second simulator.

**Table 1** (:func:`run_table1`) is measured in the settings of :data:`SETTINGS`, each for the four
I_C3 of the paper (ids ``PrismaticArm-IC3-*-v0`` with ``make`` kwargs) and two horizons:

* the *paper horizon* ``PAPER_HORIZON_S = 16 s``: one on which the paper's 15.34 s holds (the
  I_C3 = 0.15 kg·m² response re-exits the band later, so a run this long reproduces the printed
  value: ``results/table1.md`` gives the re-exit time, read off the long run);
* the *long horizon* ``LONG_HORIZON_S = 40 s``: the long-horizon column of Table 1, where the
  I_C3 = 0.15 kg·m² response, past its re-exit, settles for good (ts2 = 18.45 s in the paper's
  setting). 40 s is more than twice the slowest settling time (19.45 s, any coordinate and
  setting); the settling times of a 40 s run equal those of a 200 s run (checked in the tests).

``e2max`` is the overshoot of q2 past q2f and ``ts2`` its settling time with e20 = 1e-3 rad, both
as ``metrics.py`` defines them and the env reports them.

**Variants** (:func:`run_variants`): the ``exact`` baseline on every id of
``variants.VARIANT_IDS`` in its default model (chain kinematics, Coulomb friction) and task
(start and target drawn at every reset), continuous (residual mode, zero residual) on the test
episodes of :mod:`prismatic_arm.protocol` (the episodes the trained agents are measured on) and
sampled (effort mode) on the first ``N_SAMPLED_EPISODES`` of them, on the default horizon.

**Speed sweep** (:func:`run_speed_sweep`): the default model with the continuous ``exact`` law and
gains scaled by a speed factor s, ``c_p -> s² c_p`` and ``c_d -> s c_d`` (:func:`speed_gains`).
With exact gravity and friction compensation, M(q) q̈ + c(q, v) = -s c_d v - s² c_p e is invariant
under t -> t / s, so the motion is the paper's run s times faster (joint speeds times s,
accelerations times s²) while gravity stays what it is. Measured per (s, I_C3):

* ``peak_offset``: max_t |p - q3| (m), the displacement of the joint reaction's application point
  from the slider's centre (eq. 20: p - q3 = I_C3 q̈2 / N);
* ``inertial_share``: max_t |I_C3 q̈2| / max_t |M_c12|, the part of the joint-A torque that goes
  into turning the slider (I_C3 q̈2 = N (p - q3) is the couple the prismatic joint transmits);
* ``settling_change``: the relative increase of the settling time (largest over coordinates)
  over the I_C3 = 0 run at the same s.

**The bearing** (:func:`run_bearing_manoeuvre`, :func:`run_bearing_lengths`,
:func:`run_bearing_speeds`; the model and its Painlevé map in :mod:`prismatic_arm.bearing`): the
``exact`` law, continuous, on the paper's manoeuvre under the chain reading: the manoeuvre for
the paper's four I_C3 with bearing and with Coulomb friction, the bearing's lengths
(``BEARING_LENGTHS``) for the four I_C3 (bearing friction), and the speeds at the largest I_C3
with bearing and with Coulomb friction.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from prismatic_arm import protocol
from prismatic_arm.controllers import PDBaseline
from prismatic_arm.evaluation import EpisodeRecord, evaluate
from prismatic_arm.law import Law, PDGains
from prismatic_arm.params import ArmParams
from prismatic_arm.protocol import Outcome
from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS, DT, SETTLING_BAND
from prismatic_arm.variants import PAPER_I_C3, PAPER_MANOEUVRE, VARIANT_IDS

Progress = Callable[[str], None]

#: Horizon on which the paper's Table 1 holds (its last cell needs a run ending before the
#: re-exit that results/table1.md reports), s.
PAPER_HORIZON_S = 16.0
#: Long horizon: over twice the slowest settling time; see the module docstring, s.
LONG_HORIZON_S = 40.0
#: Table 1 as printed in the paper: e2max [rad] and ts2 [s] for I_C3 = 0, 0.05, 0.10, 0.15 kg·m².
PAPER_E2MAX: tuple[str, ...] = ("≈0", "0.02", "0.049", "0.068")
PAPER_TS2: tuple[str, ...] = ("4.83", "7.42", "12.66", "15.34")
#: Test episodes of the sampled baseline per id (stepped in Python: slower than the vector env).
N_SAMPLED_EPISODES = 10
#: Speed factors of the sweep (log-spaced, 0.25 .. 8) and of its ``--quick`` version.
SPEEDS: tuple[float, ...] = tuple(2.0 ** (k / 2.0) for k in range(-4, 7))
QUICK_SPEEDS: tuple[float, ...] = (0.25, 1.0, 4.0, 8.0)
#: Speeds of the summary table at the top of ``speed_sweep.md`` (in both sweeps), and its I_C3.
SUMMARY_SPEEDS: tuple[float, ...] = (0.25, 1.0, 4.0, 8.0)
SUMMARY_I_C3 = 0.15
#: Horizon of a sweep run at s = 1 (s); a run at speed s lasts SWEEP_HORIZON_S / s.
SWEEP_HORIZON_S = 30.0
E20 = SETTLING_BAND[1]  # the paper's e20, rad: the band of q2's settling time


def table1_id(I_C3: float) -> str:
    """The registered id of a Table 1 column."""
    return f"PrismaticArm-IC3-{I_C3:.2f}-v0"


@dataclass(frozen=True)
class Setting:
    """A model (kinematic reading, friction) and a baseline (law, continuous or sampled)."""

    key: str
    label: str
    kinematics: str
    friction: str
    law: Law
    sampled: bool

    @property
    def control(self) -> str:
        return "sampled" if self.sampled else "continuous"

    def env_kwargs(self) -> dict[str, Any]:
        kw: dict[str, Any] = {"kinematics": self.kinematics, "friction": self.friction}
        kw.update(PAPER_MANOEUVRE)
        if self.sampled:
            kw["action_mode"] = "effort"
        else:
            kw.update(action_mode="residual", controller=self.law)
        return kw

    def policy(self, env: Any) -> PDBaseline:
        return PDBaseline(env, self.law, sampled=self.sampled)


PAPER = Setting(
    "paper",
    "the paper's setting: paper reading, paper friction, printed law, continuous",
    "paper",
    "paper",
    "paper",
    False,
)
SETTINGS: tuple[Setting, ...] = (
    PAPER,
    Setting(
        "paper-frictionless",
        "paper reading, no friction, exact law (the printed gravity terms), continuous",
        "paper",
        "none",
        "exact",
        False,
    ),
    Setting(
        "paper-sampled",
        "paper reading, paper friction, printed law, sampled (held 0.01 s)",
        "paper",
        "paper",
        "paper",
        True,
    ),
    Setting(
        "paper-frictionless-sampled",
        "paper reading, no friction, exact law, sampled (held 0.01 s)",
        "paper",
        "none",
        "exact",
        True,
    ),
    Setting(
        "chain",
        "physical model: chain reading, Coulomb friction, exact law, continuous",
        "chain",
        "coulomb",
        "exact",
        False,
    ),
    Setting(
        "chain-sampled",
        "chain reading, Coulomb friction, exact law, sampled (held 0.01 s)",
        "chain",
        "coulomb",
        "exact",
        True,
    ),
    Setting(
        "chain-printed-law",
        "chain reading, Coulomb friction, printed law, continuous",
        "chain",
        "coulomb",
        "paper",
        False,
    ),
)
SETTINGS_BY_KEY: dict[str, Setting] = {s.key: s for s in SETTINGS}


# ---- Table 1 ----


@dataclass
class Table1Cell:
    """One run of a Table 1 setting: a column (I_C3) on one horizon."""

    setting: Setting
    horizon_s: float
    I_C3: float
    episode: EpisodeRecord

    @property
    def e2max(self) -> float:
        """Overshoot of q2 past q2f, rad."""
        return float(self.episode.overshoot[1])

    @property
    def ts2(self) -> float:
        """Settling time of q2 (band 1e-3 rad), s; inf if not settled at the end."""
        return float(self.episode.settling_time[1])


def run_setting(
    setting: Setting, I_C3: float, horizon_s: float, record: bool = True
) -> EpisodeRecord:
    """One episode of ``setting`` on the Table 1 id for ``I_C3`` over ``horizon_s`` seconds."""
    res = evaluate(
        setting.policy,
        table1_id(I_C3),
        env_kwargs=setting.env_kwargs(),
        max_episode_steps=int(round(horizon_s / DT)),
        record=record,
    )
    return res.episodes[0]


def run_table1(
    settings: Sequence[Setting] = SETTINGS,
    horizons: Sequence[float] = (PAPER_HORIZON_S, LONG_HORIZON_S),
    progress: Progress | None = None,
) -> list[Table1Cell]:
    """Every (setting, horizon, I_C3) of Table 1."""
    cells = []
    for setting in settings:
        for horizon in horizons:
            for ic3 in PAPER_I_C3:
                ep = run_setting(setting, ic3, horizon)
                cell = Table1Cell(setting, horizon, ic3, ep)
                cells.append(cell)
                if progress:
                    progress(
                        f"table1  {setting.key:<27} {horizon:>4.0f} s  I_C3={ic3:.2f}  "
                        f"e2max={cell.e2max:.4f}  ts2={format_time(cell.ts2)}"
                        + (f"  ({end_reason(ep)})" if ep.terminated else "")
                    )
    return cells


def truncate(value: float, decimals: int) -> float:
    """``value`` truncated (towards zero) to ``decimals`` decimals, robust to float noise."""
    scale = 10.0**decimals
    return math.trunc(round(value * scale, 6)) / scale


def matches_printed(value: float, printed: str) -> bool:
    """Whether ``value`` agrees with a printed Table 1 entry to the printed digits.

    A printed number with d decimals is read as the value truncated to d decimals (the paper's
    0.068 for 0.0689 shows it truncates); "≈0" as a value that is 0.000 to the 3 decimals of the
    other overshoot entries.
    """
    if not math.isfinite(value):
        return False
    if printed == "≈0":
        return abs(value) < 5e-4
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(truncate(value, decimals) - float(printed)) < 1e-12


def format_time(x: float) -> str:
    return "not settled" if math.isinf(x) else f"{x:.2f}"


def end_reason(ep: EpisodeRecord) -> str:
    return f"ended at {ep.length * DT:.2f} s: {ep.termination}"


def find_cell(cells: Iterable[Table1Cell], key: str, horizon: float, ic3: float) -> Table1Cell:
    for c in cells:
        if c.setting.key == key and c.horizon_s == horizon and c.I_C3 == ic3:
            return c
    raise KeyError((key, horizon, ic3))


# ---- The baseline over every registered variant ----


@dataclass
class VariantResult:
    """The exact baseline on the test episodes of one registered id, continuous or sampled."""

    env_id: str
    control: str
    episodes: list[Outcome]


def run_variants(
    ids: Sequence[str] = VARIANT_IDS,
    n_episodes: int = protocol.N_EPISODES,
    n_sampled: int = N_SAMPLED_EPISODES,
    progress: Progress | None = None,
) -> list[VariantResult]:
    """The ``exact`` baseline on every id, on the first ``n_episodes`` episodes of the
    protocol's test split in continuous time (``protocol.run_baseline``), and on the first
    ``n_sampled`` of them sampled (efforts held over each step, through :func:`evaluate` on the
    same reset seeds)."""
    out = []
    for env_id in ids:
        cont = protocol.run_baseline(env_id, "test", n_episodes)
        out.append(VariantResult(env_id, "continuous", cont.episodes))
        seeds = protocol.split_seeds("test", n_sampled)
        res = evaluate(
            functools.partial(PDBaseline, law="exact", sampled=True),
            env_id,
            n_episodes=n_sampled,
            seed=seeds[0],
            env_kwargs={"action_mode": "effort"},
        )
        out.append(VariantResult(env_id, "sampled", [_outcome(env_id, e) for e in res.episodes]))
        if progress:
            for vr in out[-2:]:
                ts = [e.max_settling_time for e in vr.episodes]
                progress(
                    f"variant {env_id:<27} {vr.control:<10} episodes={len(ts)}  "
                    f"settled={np.mean([e.success for e in vr.episodes]):.0%}  "
                    f"max ts={format_time(max(ts))} s"
                )
    return out


def _outcome(env_id: str, e: EpisodeRecord) -> Outcome:
    """An :class:`EpisodeRecord` of :func:`evaluate` as a protocol :class:`Outcome` (no
    bang-bang bound; the final error from the recorded errors)."""
    final = protocol.final_error(e.errors[1:], e.terminated)  # errors[0]: at the reset
    effort = np.abs(e.efforts).max(axis=0) / np.asarray(DEFAULT_EFFORT_LIMITS)
    return Outcome(
        env_id=env_id,
        seed=e.seed,
        I_C3=e.I_C3,
        start=tuple(float(x) for x in e.q[0]),  # type: ignore[arg-type]
        target=tuple(float(x) for x in e.q[0] - e.errors[0]),  # type: ignore[arg-type]
        settling_time=tuple(float(x) for x in e.settling_time),  # type: ignore[arg-type]
        overshoot=tuple(float(x) for x in e.overshoot),  # type: ignore[arg-type]
        final_error=final,
        terminated=e.terminated,
        status=e.termination or "ok",
        return_=e.return_,
        length=e.length,
        max_effort=tuple(float(x) for x in effort),  # type: ignore[arg-type]
        t_bb=math.nan,
    )


# ---- The speed sweep ----


def speed_gains(s: float, base: PDGains | None = None) -> PDGains:
    """Gains for a motion ``s`` times faster: stiffness times s², damping times s."""
    b = base or PDGains()
    return PDGains(
        c1=b.c1 * s, c2=b.c2 * s * s, c3=b.c3 * s, c4=b.c4 * s * s, c5=b.c5 * s, c6=b.c6 * s * s
    )


@dataclass
class SweepPoint:
    """One run of the speed sweep."""

    s: float  # speed factor
    I_C3: float  # kg·m²
    peak_offset: float  # max |p - q3|, m
    peak_couple: float  # max |I_C3 q̈2| = max |N (p - q3)|, N·m
    peak_M12: float  # max |M_c12|, N·m
    peak_dq2: float  # max |q̇2|, rad/s
    overshoot_q2: float  # rad
    settling_time: np.ndarray = field(repr=False)  # (3,) s
    terminated: bool = False
    settling_change: float = math.nan  # relative to I_C3 = 0 at the same s (filled in later)

    @property
    def inertial_share(self) -> float:
        """max |I_C3 q̈2| / max |M_c12|."""
        return self.peak_couple / self.peak_M12

    @property
    def max_settling_time(self) -> float:
        return float(np.max(self.settling_time))


def run_speed_sweep(
    speeds: Sequence[float] = SPEEDS,
    ic3s: Sequence[float] = PAPER_I_C3,
    progress: Progress | None = None,
) -> list[SweepPoint]:
    """The default model (chain, Coulomb) with the continuous exact law and gains
    :func:`speed_gains` (s), for every s and I_C3; each run lasts ``SWEEP_HORIZON_S / s``."""
    points = []
    for s in speeds:
        gains = speed_gains(s)
        ref: SweepPoint | None = None
        for ic3 in ic3s:
            res = evaluate(
                lambda env: PDBaseline(env, "exact"),
                "PrismaticArm-v0",
                env_kwargs={
                    "action_mode": "residual",
                    "gains": gains,
                    "I_C3": ic3,
                    **PAPER_MANOEUVRE,
                },
                max_episode_steps=int(math.ceil(SWEEP_HORIZON_S / s / DT)),
            )
            ep = res.episodes[0]
            offset = np.abs(ep.p - ep.q[1:, 2])
            couple = np.abs(ep.N * (ep.p - ep.q[1:, 2]))
            pt = SweepPoint(
                s=s,
                I_C3=ic3,
                peak_offset=float(np.nanmax(offset)),
                peak_couple=float(np.nanmax(couple)),
                peak_M12=float(np.max(np.abs(ep.efforts[:, 1]))),
                peak_dq2=float(np.max(np.abs(ep.v[:, 1]))),
                overshoot_q2=float(ep.overshoot[1]),
                settling_time=ep.settling_time.copy(),
                terminated=ep.terminated,
            )
            if ic3 == 0.0:
                ref = pt
            if ref is not None:
                pt.settling_change = pt.max_settling_time / ref.max_settling_time - 1.0
            points.append(pt)
            if progress:
                progress(
                    f"sweep   s={s:<6.3g} I_C3={ic3:.2f}  peak|p-q3|={pt.peak_offset:.3g} m  "
                    f"inertial share={pt.inertial_share:.1%}  s*ts={s * pt.max_settling_time:.2f}"
                )
    return points


# ---- The bearing's runs ----

#: Bearing lengths of the bearing's length sweep, m (the default, 26 mm, among them).
BEARING_LENGTHS: tuple[float, ...] = (0.005, 0.010, 0.015, 0.020, 0.026, 0.040, 0.080)
#: Horizon of the bearing's manoeuvre and length runs, s: past the slowest settling time (19.4 s).
BEARING_HORIZON_S = 30.0


@dataclass
class BearingRun:
    """One run of the exact baseline on the paper's manoeuvre."""

    I_C3: float  # kg·m²
    friction: str  # "bearing" or "coulomb"
    bearing_length: float  # m
    speed: float  # speed factor s (1: the paper's gains)
    episode: EpisodeRecord

    @property
    def offset(self) -> NDArray[np.float64]:
        """|p - q3| at each step's end, m (NaN where p is undefined)."""
        return np.abs(self.episode.p - self.episode.q[1:, 2])

    @property
    def outside(self) -> NDArray[np.bool_]:
        """Steps whose reaction acts outside the bearing, |p - q3| > l/2 (N1, N2 opposite)."""
        c = self.episode.contact_forces
        return (c[:, 0] * c[:, 1]) < 0.0

    @property
    def friction_energy(self) -> float:
        """Energy lost to friction, J: the trapezoidal integral of |F dq3| over the step ends."""
        power = np.abs(self.episode.friction * self.episode.v[1:, 2])
        power = np.concatenate(([0.0], power))
        return float(np.trapezoid(power, self.episode.t))

    @property
    def peak_friction(self) -> float:
        return float(np.max(np.abs(self.episode.friction)))

    @property
    def peak_F23(self) -> float:
        """Largest |F_c23| the baseline applied, N."""
        return float(np.max(np.abs(self.episode.efforts[:, 2])))


def run_bearing(
    I_C3: float,
    friction: str = "bearing",
    bearing_length: float | None = None,
    speed: float = 1.0,
    gains: PDGains | None = None,
    horizon_s: float = BEARING_HORIZON_S,
) -> BearingRun:
    """The exact continuous baseline on the paper's manoeuvre (chain reading) for ``horizon_s``
    seconds; ``gains`` (default the paper's) for a run ``speed`` times faster."""
    ell = ArmParams().bearing_length if bearing_length is None else bearing_length
    kwargs: dict[str, Any] = {
        "I_C3": I_C3,
        "friction": friction,
        "bearing_length": ell,
        "action_mode": "residual",
        **PAPER_MANOEUVRE,
    }
    if gains is not None:
        kwargs["gains"] = gains
    res = evaluate(
        lambda env: PDBaseline(env, "exact"),
        "PrismaticArm-v0",
        env_kwargs=kwargs,
        max_episode_steps=int(math.ceil(horizon_s / speed / DT)),
    )
    return BearingRun(I_C3, friction, ell, speed, res.episodes[0])


def run_bearing_manoeuvre(
    ic3s: Sequence[float] = PAPER_I_C3, progress: Progress | None = None
) -> list[BearingRun]:
    """Bearing (default length) and Coulomb friction, for each I_C3."""
    runs = []
    for ic3 in ic3s:
        for friction in ("bearing", "coulomb"):
            r = run_bearing(ic3, friction)
            runs.append(r)
            if progress:
                progress(
                    f"bearing {friction:<8} I_C3={ic3:.2f}  max|p-q3|={np.nanmax(r.offset):.4f} m"
                    f"  outside {DT * r.outside.sum():.2f} s  W_fric={r.friction_energy:.4f} J"
                )
    return runs


def run_bearing_lengths(
    lengths: Sequence[float] = BEARING_LENGTHS,
    ic3s: Sequence[float] = PAPER_I_C3,
    progress: Progress | None = None,
) -> list[BearingRun]:
    """The bearing model at each length, for each I_C3."""
    runs = []
    for ell in lengths:
        for ic3 in ic3s:
            r = run_bearing(ic3, "bearing", ell)
            runs.append(r)
            if progress:
                progress(
                    f"bearing l={1e3 * ell:>4.0f} mm I_C3={ic3:.2f}  "
                    f"ts={r.episode.max_settling_time:.2f} s  W_fric={r.friction_energy:.4f} J"
                )
    return runs


def run_bearing_speeds(
    speeds: Sequence[float],
    gains_for: Callable[[float], PDGains],
    horizon_s: float,
    I_C3: float = max(PAPER_I_C3),
    progress: Progress | None = None,
) -> list[BearingRun]:
    """Bearing and Coulomb friction at each speed factor s with gains ``gains_for(s)``."""
    runs = []
    for s in speeds:
        for friction in ("bearing", "coulomb"):
            r = run_bearing(I_C3, friction, speed=s, gains=gains_for(s), horizon_s=horizon_s)
            runs.append(r)
            if progress:
                progress(
                    f"bearing {friction:<8} s={s:<6.3g} peak|F|={r.peak_friction:.3g} N  "
                    f"peak|F_c23|={r.peak_F23:.3g} N"
                )
    return runs
