"""The benchmark's figures as PNG files: the paper's Fig. 3 and the abstract's claims.

Drawn with matplotlib's object API on the Agg canvas (no pyplot, no display, no global backend
change). matplotlib is the optional ``plot`` extra: :func:`require_matplotlib` raises an
``ImportError`` that says how to install it.

* :func:`fig3`: q2(t) for the four I_C3 of Table 1 (the paper's Fig. 3 a–d).
* :func:`application_point`: the application point p(t) of the joint reaction against the
  slider's centre q3(t), their difference, and the normal force N(t), for each I_C3.
* :func:`speed_sweep`: the slider inertia's effect against the speed of the motion.
* :func:`bearing`: bearing friction against Coulomb friction on the paper's manoeuvre.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from prismatic_arm.evaluation import EpisodeRecord
from prismatic_arm.scenario import PAPER_TARGET


class SweepPoint(Protocol):
    """What :func:`speed_sweep` reads of one run of the speed sweep (``benchmark.SweepPoint``;
    described here so that this module does not import the benchmark, which imports it)."""

    @property
    def s(self) -> float: ...  # speed factor
    @property
    def I_C3(self) -> float: ...  # kg·m²
    @property
    def peak_offset(self) -> float: ...  # max |p - q3|, m
    @property
    def inertial_share(self) -> float: ...  # max |I_C3 q̈2| / max |M_c12|
    @property
    def settling_change(self) -> float: ...  # relative to I_C3 = 0 at the same s


if TYPE_CHECKING:
    from prismatic_arm.benchmark import BearingRun

_COLORS = ("#1f5fa8", "#2a9d5c", "#e08a1e", "#c0392b")
_DPI = 110


def require_matplotlib() -> None:
    """Raise ImportError with an installation hint if matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:
        raise ImportError(
            "matplotlib is not installed, so no figures were drawn; install the plot extra "
            "(pip install -e '.[plot]', or run bash scripts/benchmark.sh)"
        ) from exc


def _figure(width: float, height: float) -> Any:
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Any, path: Path | str) -> None:
    # No "Software" entry, so the file depends only on what is drawn.
    fig.savefig(Path(path), dpi=_DPI, metadata={"Software": None})


def fig3(
    episodes: Sequence[EpisodeRecord],
    ts2_short: Sequence[float],
    short_horizon_s: float,
    path: Path | str,
    t_max: float = 25.0,
) -> None:
    """q2(t) of the four Table 1 runs (long horizon), one panel each, as in the paper's Fig. 3.

    ``ts2_short``: the settling times of q2 on the paper's short horizon (``short_horizon_s``),
    marked where they differ from the long run's.
    """
    fig = _figure(10.0, 6.5)
    axes = fig.subplots(2, 2, sharex=True, sharey=True).ravel()
    q2f = PAPER_TARGET[1]
    for k, (ax, ep) in enumerate(zip(axes, episodes, strict=True)):
        keep = ep.t <= t_max
        ax.plot(ep.t[keep], ep.q[keep, 1], color=_COLORS[k], lw=1.6, label="q2(t)")
        ax.axhline(q2f, color="0.3", ls="--", lw=0.9, label="q2f = π/3")
        ts_long = float(ep.settling_time[1])
        ax.axvline(ts_long, color="0.5", ls=":", lw=1.0)
        text = f"e2max = {ep.overshoot[1]:.4f} rad\nts2 = {ts_long:.2f} s"
        if not math.isclose(ts2_short[k], ts_long):
            ax.axvline(ts2_short[k], color="0.7", ls=":", lw=1.0)
            text = (
                f"e2max = {ep.overshoot[1]:.4f} rad\nts2 = {ts2_short[k]:.2f} s "
                f"({short_horizon_s:g} s run)\nts2 = {ts_long:.2f} s (long run)"
            )
        ax.text(0.97, 0.05, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=9)
        ax.set_title(f"{'abcd'[k]}. I_C3 = {ep.I_C3:g} kg·m²", fontsize=10, loc="left")
        ax.grid(alpha=0.3)
    for ax in axes[2:]:
        ax.set_xlabel("t [s]")
    for ax in axes[::2]:
        ax.set_ylabel("q2 [rad]")
    axes[0].legend(loc="center right", fontsize=9)
    fig.suptitle(
        "Fig. 3 reproduced: response of q2 (paper's setting: paper reading, paper friction, "
        "printed law in the loop)",
        fontsize=11,
    )
    _save(fig, path)


def application_point(
    groups: Sequence[tuple[str, Sequence[EpisodeRecord]]],
    path: Path | str,
    t_max: float = 25.0,
) -> None:
    """For each group (a setting; one run per I_C3): p(t) and q3(t), p - q3, and N(t)."""
    fig = _figure(13.0, 3.4 * len(groups))
    axes = fig.subplots(len(groups), 3, sharex=True, squeeze=False)
    for row, (title, episodes) in enumerate(groups):
        ax_p, ax_d, ax_n = axes[row]
        for k, ep in enumerate(episodes):
            t = ep.t[1:]
            keep = t <= t_max
            c = _COLORS[k % len(_COLORS)]
            lab = f"I_C3 = {ep.I_C3:g}"
            q3 = ep.q[1:, 2]
            ax_p.plot(t[keep], ep.p[keep], color=c, lw=1.3, label=f"p, {lab}")
            if k == 0:
                ax_p.plot(t[keep], q3[keep], color="0.2", lw=1.0, ls="--", label="q3 (I_C3 = 0)")
            ax_d.plot(t[keep], 1e3 * (ep.p - q3)[keep], color=c, lw=1.3, label=lab)
            ax_n.plot(t[keep], ep.N[keep], color=c, lw=1.3, label=lab)
        ax_p.set_ylabel("p, q3 [m]")
        ax_d.set_ylabel("p − q3 [mm]")
        ax_n.set_ylabel("N [N]")
        ax_p.set_title(f"{title}: application point p and slider q3", fontsize=10, loc="left")
        ax_d.set_title("p − q3 = I_C3 q̈2 / N (eq. 20)", fontsize=10, loc="left")
        ax_n.set_title("normal force N on the slider", fontsize=10, loc="left")
        for ax in axes[row]:
            ax.grid(alpha=0.3)
        ax_p.legend(fontsize=8, loc="lower right")
        ax_d.legend(fontsize=8, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    _save(fig, path)


def speed_sweep(points: Sequence[SweepPoint], L2: float, path: Path | str) -> None:
    """Peak |p - q3|, the inertial share of the joint-A torque and the settling-time change
    against the speed factor s, one line per I_C3 > 0."""
    fig = _figure(14.0, 4.2)
    ax_a, ax_b, ax_c = fig.subplots(1, 3)
    ic3s = sorted({p.I_C3 for p in points if p.I_C3 > 0.0})
    for k, ic3 in enumerate(ic3s):
        pts = sorted((p for p in points if p.I_C3 == ic3), key=lambda p: p.s)
        s = np.array([p.s for p in pts])
        c = _COLORS[(k + 1) % len(_COLORS)]
        lab = f"I_C3 = {ic3:g} kg·m²"
        ax_a.loglog(s, [p.peak_offset for p in pts], "o-", color=c, label=lab)
        ax_b.loglog(s, [100.0 * p.inertial_share for p in pts], "o-", color=c, label=lab)
        ax_c.semilogx(s, [100.0 * p.settling_change for p in pts], "o-", color=c, label=lab)
    ax_a.axhline(L2, color="0.3", ls="--", lw=1.0, label=f"L2 = {L2:g} m, the length of link 2")
    ax_a.set_ylabel("peak |p − q3| [m]")
    ax_a.set_title("a. application point of N off the slider's centre", fontsize=10, loc="left")
    ax_b.set_ylabel("max |I_C3 q̈2| / max |M_c12| [%]")
    ax_b.set_title("b. share of the joint-A torque turning the slider", fontsize=10, loc="left")
    ax_c.set_ylabel("settling time vs I_C3 = 0 [%]")
    ax_c.set_title("c. increase of the settling time", fontsize=10, loc="left")
    ax_c.set_ylim(bottom=0.0)
    from matplotlib.ticker import FuncFormatter, NullFormatter

    speeds = [p.s for p in points]
    ticks = [2.0**k for k in range(-6, 7) if min(speeds) <= 2.0**k <= max(speeds)]
    for ax in (ax_a, ax_b, ax_c):
        ax.set_xlabel("speed factor s (gains c_p·s², c_d·s)")
        ax.grid(alpha=0.3, which="both")
        ax.set_xticks(ticks)
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _pos: f"{x:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax_a.legend(fontsize=8, loc="upper left")
    fig.suptitle(
        "The slider inertia against the speed of the motion (chain model, exact law, the "
        "paper's manoeuvre s times faster)",
        fontsize=11,
    )
    _save(fig, path)


def bearing(runs: Sequence[BearingRun], path: Path | str, t_max: float = 1.0) -> None:
    """The paper's manoeuvre with bearing friction, per I_C3: |p - q3| against l/2, the contact
    forces N1 and N2, and the friction force beside Coulomb's, over the first ``t_max`` s."""
    fig = _figure(14.0, 4.2)
    ax_a, ax_b, ax_c = fig.subplots(1, 3, sharex=True)
    ic3s = sorted({r.I_C3 for r in runs})
    ell = 0.0
    for k, ic3 in enumerate(ic3s):
        b = next(r for r in runs if r.I_C3 == ic3 and r.friction == "bearing")
        c = next(r for r in runs if r.I_C3 == ic3 and r.friction == "coulomb")
        ell = b.bearing_length
        t = b.episode.t[1:]
        keep = t <= t_max
        col = _COLORS[k % len(_COLORS)]
        lab = f"I_C3 = {ic3:g}"
        ax_a.plot(t[keep], 1e3 * b.offset[keep], color=col, lw=1.3, label=lab)
        cf = b.episode.contact_forces
        ax_b.plot(t[keep], cf[keep, 0], color=col, lw=1.3, label=f"N1, {lab}")
        ax_b.plot(t[keep], cf[keep, 1], color=col, lw=1.3, ls="--", label=f"N2, {lab}")
        ax_c.plot(t[keep], b.episode.friction[keep], color=col, lw=1.3, label=f"bearing, {lab}")
        ax_c.plot(t[keep], c.episode.friction[keep], color=col, lw=0.9, ls=":")
    ax_a.axhline(1e3 * ell / 2, color="0.3", ls="--", lw=1.0, label=f"l/2 = {1e3 * ell / 2:g} mm")
    ax_a.set_ylabel("|p − q3| [mm]")
    ax_a.set_title("a. the reaction's offset against the bearing", fontsize=10, loc="left")
    ax_b.set_ylabel("N1 (solid), N2 (dashed) [N]")
    ax_b.set_title("b. contact forces at the bearing's ends", fontsize=10, loc="left")
    ax_c.set_ylabel("friction force [N]")
    ax_c.set_title("c. friction: bearing (solid), Coulomb (dotted)", fontsize=10, loc="left")
    for ax in (ax_a, ax_b, ax_c):
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    ax_a.legend(fontsize=8)
    ax_b.legend(fontsize=7, ncol=2)
    fig.suptitle(
        "Bearing friction over the start of the paper's manoeuvre (chain model, exact law)",
        fontsize=11,
    )
    _save(fig, path)
