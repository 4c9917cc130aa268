r"""The slider's bearing of finite length: where friction is unique (the Painlevé map), and what
the bearing does over the paper's manoeuvre, against its length and against the motion's speed.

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

**Runs** (:func:`run_manoeuvre`, :func:`run_lengths`, :func:`run_speeds`): the ``exact`` law,
continuous, on the paper's manoeuvre under the chain reading: the manoeuvre for the paper's four
I_C3 with bearing and with Coulomb friction, the bearing's lengths for the four I_C3 (bearing
friction), and the speeds at the largest I_C3 with bearing and with Coulomb friction.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm import dynamics
from prismatic_arm.controllers import PDBaseline
from prismatic_arm.evaluation import EpisodeRecord, evaluate
from prismatic_arm.law import PDGains
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS, DT
from prismatic_arm.variants import PAPER_I_C3, PAPER_MANOEUVRE

Progress = Callable[[str], None]

#: Bearing lengths of the length sweep, m (the default, 26 mm, among them).
LENGTHS: tuple[float, ...] = (0.005, 0.010, 0.015, 0.020, 0.026, 0.040, 0.080)
#: Horizon of the manoeuvre and length runs, s: past the slowest settling time (19.4 s).
HORIZON_S = 30.0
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


# ---- Runs ----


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


def run_one(
    I_C3: float,
    friction: str = "bearing",
    bearing_length: float | None = None,
    speed: float = 1.0,
    gains: PDGains | None = None,
    horizon_s: float = HORIZON_S,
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


def run_manoeuvre(
    ic3s: Sequence[float] = PAPER_I_C3, progress: Progress | None = None
) -> list[BearingRun]:
    """Bearing (default length) and Coulomb friction, for each I_C3."""
    runs = []
    for ic3 in ic3s:
        for friction in ("bearing", "coulomb"):
            r = run_one(ic3, friction)
            runs.append(r)
            if progress:
                progress(
                    f"bearing {friction:<8} I_C3={ic3:.2f}  max|p-q3|={np.nanmax(r.offset):.4f} m"
                    f"  outside {DT * r.outside.sum():.2f} s  W_fric={r.friction_energy:.4f} J"
                )
    return runs


def run_lengths(
    lengths: Sequence[float] = LENGTHS,
    ic3s: Sequence[float] = PAPER_I_C3,
    progress: Progress | None = None,
) -> list[BearingRun]:
    """The bearing model at each length, for each I_C3."""
    runs = []
    for ell in lengths:
        for ic3 in ic3s:
            r = run_one(ic3, "bearing", ell)
            runs.append(r)
            if progress:
                progress(
                    f"bearing l={1e3 * ell:>4.0f} mm I_C3={ic3:.2f}  "
                    f"ts={r.episode.max_settling_time:.2f} s  W_fric={r.friction_energy:.4f} J"
                )
    return runs


def run_speeds(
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
            r = run_one(I_C3, friction, speed=s, gains=gains_for(s), horizon_s=horizon_s)
            runs.append(r)
            if progress:
                progress(
                    f"bearing {friction:<8} s={s:<6.3g} peak|F|={r.peak_friction:.3g} N  "
                    f"peak|F_c23|={r.peak_F23:.3g} N"
                )
    return runs


def jam_speed(
    speed_rows: Sequence[dict[str, Any]], limit: float = DEFAULT_EFFORT_LIMITS[2]
) -> float:
    """The smallest speed factor whose bearing run needs |F_c23| above ``limit`` (the slider's
    actuator limit): from there the actuator cannot drive the slider through its bearing on this
    manoeuvre. NaN if no speed does. Reads :func:`speed_rows` (values may be the CSV's strings)."""
    over = [
        float(r["s"])
        for r in speed_rows
        if r["friction"] == "bearing" and float(r["peak_F23_N"]) > limit
    ]
    return min(over) if over else math.nan


def settling_changes_with_length(length_rows: Sequence[dict[str, Any]]) -> list[float]:
    """The I_C3 whose largest settling time differs between the bearing lengths of
    :func:`length_rows` (values may be the CSV's strings); empty if none does."""
    times: dict[float, set[float]] = {}
    for r in length_rows:
        times.setdefault(float(r["I_C3"]), set()).add(float(r["max_settling_time_s"]))
    return [ic3 for ic3, ts in sorted(times.items()) if len(ts) > 1]


# ---- Tables ----


def _pair(runs: Sequence[BearingRun], ic3: float) -> tuple[BearingRun, BearingRun]:
    b = next(r for r in runs if r.friction == "bearing" and r.I_C3 == ic3)
    c = next(r for r in runs if r.friction == "coulomb" and r.I_C3 == ic3)
    return b, c


def manoeuvre_rows(runs: Sequence[BearingRun]) -> list[dict[str, Any]]:
    rows = []
    for ic3 in sorted({r.I_C3 for r in runs}):
        b, c = _pair(runs, ic3)
        cf = b.episode.contact_forces
        rows.append(
            {
                "I_C3": ic3,
                "bearing_length_m": b.bearing_length,
                "max_offset_m": float(np.nanmax(b.offset)),
                "time_outside_s": DT * int(b.outside.sum()),
                "peak_friction_bearing_N": b.peak_friction,
                "peak_friction_coulomb_N": c.peak_friction,
                "min_N1_N": float(np.min(cf[:, 0])),
                "max_N2_N": float(np.max(cf[:, 1])),
                "friction_energy_bearing_J": b.friction_energy,
                "friction_energy_coulomb_J": c.friction_energy,
                "settling_time_bearing_s": b.episode.max_settling_time,
                "settling_time_coulomb_s": c.episode.max_settling_time,
                "peak_F23_bearing_N": b.peak_F23,
                "peak_F23_coulomb_N": c.peak_F23,
            }
        )
    return rows


def length_rows(runs: Sequence[BearingRun]) -> list[dict[str, Any]]:
    return [
        {
            "bearing_length_m": r.bearing_length,
            "I_C3": r.I_C3,
            "time_outside_s": DT * int(r.outside.sum()),
            "peak_friction_N": r.peak_friction,
            "friction_energy_J": r.friction_energy,
            "max_settling_time_s": r.episode.max_settling_time,
            "terminated": r.episode.terminated,
        }
        for r in runs
    ]


def speed_rows(runs: Sequence[BearingRun]) -> list[dict[str, Any]]:
    return [
        {
            "s": r.speed,
            "I_C3": r.I_C3,
            "friction": r.friction,
            "max_offset_m": float(np.nanmax(r.offset)),
            "peak_friction_N": r.peak_friction,
            "peak_F23_N": r.peak_F23,
            "friction_energy_J": r.friction_energy,
            "max_settling_time_s": r.episode.max_settling_time,
            "terminated": r.episode.terminated,
        }
        for r in runs
    ]


def painleve_rows(bounds: Sequence[PainleveBound], mu: float) -> list[dict[str, Any]]:
    return [
        {
            "I_C3": b.I_C3,
            "bearing_length_m": b.bearing_length,
            "max_kappa": b.kappa,
            "max_omega": b.omega,
            "mu_star": b.mu_star,
            "mu_star_coulomb": 1.0 / b.kappa,
            "length_star_m_at_mu": b.length_star(mu),
            "mu": mu,
        }
        for b in bounds
    ]


def _mm(x: float) -> str:
    return f"{1e3 * x:.1f}"


def bearing_markdown(
    manoeuvre: Sequence[BearingRun],
    lengths: Sequence[BearingRun],
    speeds: Sequence[BearingRun],
    bounds: Sequence[PainleveBound],
    limit: float = DEFAULT_EFFORT_LIMITS[2],
) -> str:
    """The whole ``bearing.md``; every number in it is computed from the runs given."""
    p = ArmParams()
    ell = p.bearing_length
    rows = manoeuvre_rows(manoeuvre)
    edge = [r["I_C3"] for r in rows if r["time_outside_s"] > 0.0]
    within = [r["I_C3"] for r in rows if r["time_outside_s"] == 0.0]
    lines = [
        "# Friction in a bearing of finite length",
        "",
        "Generated by `prismatic-arm benchmark` (`prismatic_arm.bearing`). The slider runs in"
        f" a bearing of length l (default {_mm(ell)} mm) and touches link 2 at its two ends, "
        "q3 ∓ l/2, with normal forces N1 + N2 = N and (l/2)(N2 − N1) = I_C3 q̈2. Friction is "
        "Coulomb's at each end: −μ(|N1| + |N2|) sign(q̇3) = −μ max(|N|, 2|I_C3 q̈2|/l) "
        "sign(q̇3). While the reaction acts within the bearing (|p − q3| ≤ l/2) that is plain"
        " Coulomb friction; outside it N1 and N2 have opposite signs and friction grows with "
        "the couple (the drawer effect). Runs: the `exact` law (continuous; it compensates "
        "the same friction while sliding and breaks the slider free with the same load), the "
        "paper's manoeuvre, chain reading, "
        f"μ = μ_s = {p.mu:g}, {HORIZON_S:g} s.",
        "",
        f"## The paper's manoeuvre, l = {_mm(ell)} mm",
        "",
        "The reaction leaves the bearing for I_C3 = "
        + (", ".join(f"{x:g}" for x in edge) or "none")
        + " kg·m² and stays within it for I_C3 = "
        + (", ".join(f"{x:g}" for x in within) or "none")
        + " (`results/fig_bearing.png`). Energy lost to friction: the trapezoidal integral of "
        "|F q̇3| over the 0.01 s step ends.",
        "",
        "| I_C3 [kg·m²] | max \\|p − q3\\| [mm] | l/2 [mm] | time outside [s] | "
        "peak \\|F\\| bearing / Coulomb [N] | min N1 [N] | max N2 [N] | "
        "friction energy bearing / Coulomb [J] | max settling bearing / Coulomb [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['I_C3']:g} | {_mm(r['max_offset_m'])} | {_mm(r['bearing_length_m'] / 2)} | "
            f"{r['time_outside_s']:.2f} | {r['peak_friction_bearing_N']:.4f} / "
            f"{r['peak_friction_coulomb_N']:.4f} | {r['min_N1_N']:.3f} | {r['max_N2_N']:.3f} | "
            f"{r['friction_energy_bearing_J']:.5f} / {r['friction_energy_coulomb_J']:.5f} | "
            f"{r['settling_time_bearing_s']:.2f} / {r['settling_time_coulomb_s']:.2f} |"
        )
    changed = settling_changes_with_length(length_rows(lengths))
    lines += [
        "",
        "## Against the bearing's length",
        "",
        "A shorter bearing is edge-loaded longer and loses more energy to friction. "
        + (
            "The settling time is the same at every length for every I_C3, to the 0.01 s grid: "
            "the `exact` law compensates the friction it meets while sliding and breaks the "
            "slider free with the same load, so the bearing costs the actuator effort and energy, "
            "not time."
            if not changed
            else "The settling time changes with the length for I_C3 = "
            + ", ".join(f"{ic3:g}" for ic3 in changed)
            + " kg·m²."
        ),
        "",
        "| l [mm] | I_C3 [kg·m²] | time outside [s] | peak \\|F\\| [N] | friction energy [J] | "
        "max settling [s] |",
        "|---|---|---|---|---|---|",
    ]
    for r in length_rows(lengths):
        ts = r["max_settling_time_s"]
        lines.append(
            f"| {_mm(r['bearing_length_m'])} | {r['I_C3']:g} | {r['time_outside_s']:.2f} | "
            f"{r['peak_friction_N']:.4f} | {r['friction_energy_J']:.5f} | "
            + (f"{ts:.2f}" if math.isfinite(ts) else "not settled")
            + (" (ended early)" if r["terminated"] else "")
            + " |"
        )
    jam = jam_speed(speed_rows(speeds), limit)
    ic3 = speeds[0].I_C3 if speeds else math.nan
    lines += [
        "",
        f"## Against the speed of the motion, I_C3 = {ic3:g} kg·m², l = {_mm(ell)} mm",
        "",
        "Gains scaled as in `results/speed_sweep.md` (the manoeuvre s times faster). The "
        f"slider's actuator limit is {limit:g} N; in residual mode the total effort is not "
        "clipped, so the table shows what the baseline would need. "
        + (
            f"From s = {jam:.3g} on, the bearing's friction makes the baseline need more than "
            f"{limit:g} N on the slider: there the actuator cannot drive it through its bearing."
            if math.isfinite(jam)
            else f"At no speed of the sweep does the baseline need more than {limit:g} N."
        ),
        "",
        "| s | max \\|p − q3\\| [mm] | peak \\|F\\| bearing / Coulomb [N] | "
        "peak \\|F_c23\\| bearing / Coulomb [N] | friction energy bearing / Coulomb [J] |",
        "|---|---|---|---|---|",
    ]
    for s in sorted({r.speed for r in speeds}):
        b = next(r for r in speeds if r.speed == s and r.friction == "bearing")
        c = next(r for r in speeds if r.speed == s and r.friction == "coulomb")
        lines.append(
            f"| {s:.3g} | {_mm(float(np.nanmax(b.offset)))} | {b.peak_friction:.3g} / "
            f"{c.peak_friction:.3g} | {b.peak_F23:.3g} / {c.peak_F23:.3g} | "
            f"{b.friction_energy:.4g} / {c.friction_energy:.4g} |"
        )
    lines += [
        "",
        "## Where friction is unique: the Painlevé map",
        "",
        "While the slider slides, N and 2M/l respond to the friction force F by N0 + κF and "
        "X0 + ωF, with κ and ω set by the configuration alone. Friction is unique at every state "
        "of a configuration where μ max(|κ|, |ω|) < 1, and nowhere unique (no or two consistent "
        "solutions: the kernel's `painleve_none` / `painleve_two`) where it is above 1 "
        "(`prismatic_arm.bearing`'s docstring gives the argument). ω = (2/l) I_C3 × "
        "(the response of q̈2 to F), so a shorter bearing or a larger I_C3 brings the Painlevé "
        "case closer. Bounds over the workspace (q1 − q2 over a full turn, q3 over its travel, "
        f"chain reading; the paper reading has κ = ω = 0), l = {_mm(ell)} mm:",
        "",
        "| I_C3 [kg·m²] | max \\|κ\\| | max \\|ω\\| | μ* (Painlevé from) | μ* of plain Coulomb | "
        f"l* at μ = {p.mu:g} [mm] (Painlevé below) |",
        "|---|---|---|---|---|---|",
    ]
    for r in painleve_rows(bounds, p.mu):
        lines.append(
            f"| {r['I_C3']:g} | {r['max_kappa']:.4f} | {r['max_omega']:.4f} | "
            f"{r['mu_star']:.3f} | {r['mu_star_coulomb']:.2f} | "
            f"{_mm(r['length_star_m_at_mu'])} |"
        )
    lines += [
        "",
        "l* scales with μ (l* = μ max|ω| l). The region applies to friction that nothing "
        "compensates (effort mode, the printed law): with the `exact` law in the loop, friction "
        "is compensated while sliding and there is nothing to solve. Tested in "
        "`tests/test_bearing.py` (detection inside the region, silence outside) and "
        "`tests/test_bearing_derivation.py` (the case count of an independent derivation).",
        "",
    ]
    return "\n".join(lines)


def summary_markdown(
    manoeuvre: Sequence[dict[str, Any]],
    lengths: Sequence[dict[str, Any]],
    speeds: Sequence[dict[str, Any]],
    painleve: Sequence[dict[str, Any]],
    limit: float = DEFAULT_EFFORT_LIMITS[2],
) -> str:
    """The paragraph on the bearing, from the rows of the four ``bearing_*.csv`` tables
    (values may be the CSV's strings): every number in it is read from them."""

    def f(row: dict[str, Any], key: str) -> float:
        return float(row[key])

    top = max(manoeuvre, key=lambda r: f(r, "I_C3"))
    ic3 = f(top, "I_C3")
    edge = [r for r in manoeuvre if f(r, "time_outside_s") > 0.0]
    shortest = min(f(r, "bearing_length_m") for r in lengths)
    short = next(r for r in lengths if f(r, "bearing_length_m") == shortest and f(r, "I_C3") == ic3)
    same_ts = not settling_changes_with_length(lengths)
    jam = jam_speed(speeds, limit)
    fastest = max(f(r, "s") for r in speeds)
    at_fast = {r["friction"]: r for r in speeds if f(r, "s") == fastest}
    pb = next(r for r in painleve if f(r, "I_C3") == ic3)
    parts = [
        f"With the default bearing (l = {_mm(f(top, 'bearing_length_m'))} mm) the paper's "
        "manoeuvre edge-loads it at I_C3 = "
        + " and ".join(f"{f(r, 'I_C3'):g} ({f(r, 'time_outside_s'):.2f} s)" for r in edge)
        + f" kg·m²; at I_C3 = {ic3:g} the peak friction is "
        f"{f(top, 'peak_friction_bearing_N'):.3f} N against "
        f"{f(top, 'peak_friction_coulomb_N'):.3f} N under Coulomb friction, and the energy "
        f"lost to friction {f(top, 'friction_energy_bearing_J'):.4f} J against "
        f"{f(top, 'friction_energy_coulomb_J'):.4f} J.",
        f"A {_mm(shortest)} mm bearing at the same I_C3 is edge-loaded for "
        f"{f(short, 'time_outside_s'):.2f} s, "
        f"with a peak friction of {f(short, 'peak_friction_N'):.2f} N and "
        f"{f(short, 'friction_energy_J'):.3f} J lost.",
        (
            "The settling times do not change with l: the `exact` law compensates the friction "
            "it meets."
            if same_ts
            else "The settling times change with l."
        ),
        (
            f"Run faster (the speed sweep's gains), the baseline needs more than the slider's "
            f"{limit:g} N actuator limit from s = {jam:.3g} on; at s = {fastest:.3g} the "
            f"friction peaks at {f(at_fast['bearing'], 'peak_friction_N'):.1f} N "
            f"(Coulomb: {f(at_fast['coulomb'], 'peak_friction_N'):.2f} N)."
            if math.isfinite(jam)
            else f"Up to s = {fastest:.3g} the baseline stays within {limit:g} N on the slider."
        ),
        f"Friction without compensation (effort mode) has a Painlevé case from μ = "
        f"{f(pb, 'mu_star'):.3f} at I_C3 = {ic3:g} kg·m² (plain Coulomb: "
        f"{f(pb, 'mu_star_coulomb'):.1f}), or at the default μ = {f(pb, 'mu'):g} for bearings "
        f"shorter than {_mm(f(pb, 'length_star_m_at_mu'))} mm; under the paper reading never.",
    ]
    return " ".join(parts)
