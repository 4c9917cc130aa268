"""The benchmark's results: its runs (:mod:`prismatic_arm.benchmark`, the bearing's analysis
:mod:`prismatic_arm.bearing`) as Markdown tables and CSV rows under ``results/``, and its figures
(:mod:`prismatic_arm.figures`).

:func:`run_benchmark` runs everything and writes it (``prismatic-arm benchmark``). Every number in
the tables' prose is computed from the runs, none typed in.
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from prismatic_arm import protocol
from prismatic_arm.bearing import PainleveBound, painleve_map
from prismatic_arm.benchmark import (
    BEARING_HORIZON_S,
    E20,
    LONG_HORIZON_S,
    N_SAMPLED_EPISODES,
    PAPER,
    PAPER_E2MAX,
    PAPER_HORIZON_S,
    PAPER_TS2,
    QUICK_SPEEDS,
    SETTINGS,
    SPEEDS,
    SUMMARY_I_C3,
    SUMMARY_SPEEDS,
    SWEEP_HORIZON_S,
    BearingRun,
    Progress,
    Setting,
    SweepPoint,
    Table1Cell,
    VariantResult,
    end_reason,
    find_cell,
    format_time,
    matches_printed,
    run_bearing_lengths,
    run_bearing_manoeuvre,
    run_bearing_speeds,
    run_speed_sweep,
    run_table1,
    run_variants,
    speed_gains,
)
from prismatic_arm.evaluation import COORDS
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS, DT, MAX_EPISODE_STEPS
from prismatic_arm.variants import PAPER_I_C3

# ---- Table 1 ----


def _fmt_e(x: float) -> str:
    return f"{x:.4f}"


def _pair(a: str, b: str) -> str:
    return a if a == b else f"{a} / {b}"


def table1_rows(cells: Sequence[Table1Cell]) -> list[dict[str, Any]]:
    """Flat rows for ``table1.csv``: one per (setting, horizon, I_C3), every coordinate."""
    rows = []
    for c in cells:
        ep = c.episode
        k = PAPER_I_C3.index(c.I_C3)
        row: dict[str, Any] = {
            "setting": c.setting.key,
            "kinematics": c.setting.kinematics,
            "friction": c.setting.friction,
            "law": c.setting.law,
            "control": c.setting.control,
            "horizon_s": c.horizon_s,
            "I_C3": c.I_C3,
            "e2max": c.e2max,
            "ts2": c.ts2,
            "paper_e2max": PAPER_E2MAX[k],
            "paper_ts2": PAPER_TS2[k],
            "e2max_within_printed": matches_printed(c.e2max, PAPER_E2MAX[k]),
            "ts2_within_printed": matches_printed(c.ts2, PAPER_TS2[k]),
        }
        row.update(ep.metric_columns())
        row["return"] = ep.return_
        row["terminated"] = ep.terminated
        row["termination"] = ep.termination or ""
        row["end_time_s"] = round(ep.length * DT, 10)
        rows.append(row)
    return rows


def paper_table_markdown(cells: Sequence[Table1Cell]) -> str:
    """The paper's Table 1 beside the reproduction in its setting (both horizons)."""
    ph, lh = PAPER_HORIZON_S, LONG_HORIZON_S
    cols = [find_cell(cells, PAPER.key, ph, ic3) for ic3 in PAPER_I_C3]
    longs = [find_cell(cells, PAPER.key, lh, ic3) for ic3 in PAPER_I_C3]
    head = "| | " + " | ".join(f"I_C3 = {ic3:g}" for ic3 in PAPER_I_C3) + " kg·m² |"
    lines = [head, "|---" * (len(PAPER_I_C3) + 1) + "|"]

    def row(label: str, values: Iterable[str]) -> None:
        lines.append(f"| {label} | " + " | ".join(values) + " |")

    row("e2max [rad], paper (printed)", PAPER_E2MAX)
    row(
        f"e2max [rad], reproduced ({ph:g} s and {lh:g} s runs)",
        (_pair(_fmt_e(a.e2max), _fmt_e(b.e2max)) for a, b in zip(cols, longs, strict=True)),
    )
    row("ts2 [s], paper (printed)", PAPER_TS2)
    row(f"ts2 [s], reproduced, paper horizon ({ph:g} s)", (format_time(c.ts2) for c in cols))
    row(f"ts2 [s], reproduced, long horizon ({lh:g} s)", (format_time(c.ts2) for c in longs))
    ok = (
        matches_printed(c.e2max, PAPER_E2MAX[k]) and matches_printed(c.ts2, PAPER_TS2[k])
        for k, c in enumerate(cols)
    )
    row(f"within the printed digits ({ph:g} s run)", ("yes" if v else "**no**" for v in ok))
    return "\n".join(lines)


def settings_table_markdown(cells: Sequence[Table1Cell], settings: Sequence[Setting]) -> str:
    """e2max and ts2 of every setting; ts2 as "16 s run / 40 s run" where the two differ."""
    ph, lh = PAPER_HORIZON_S, LONG_HORIZON_S
    head = [f"e2max, {ic3:g}" for ic3 in PAPER_I_C3] + [f"ts2 [s], {ic3:g}" for ic3 in PAPER_I_C3]
    lines = [
        "| setting (I_C3 in kg·m²) | " + " | ".join(head) + " |",
        "|---" * (1 + len(head)) + "|",
    ]
    lines.append("| paper (printed) | " + " | ".join(PAPER_E2MAX + PAPER_TS2) + " |")
    for s in settings:
        es, ts = [], []
        for ic3 in PAPER_I_C3:
            a, b = find_cell(cells, s.key, ph, ic3), find_cell(cells, s.key, lh, ic3)
            if b.episode.terminated and not a.episode.terminated:
                es.append(_fmt_e(a.e2max))
                ts.append(f"{format_time(a.ts2)} / {format_time(b.ts2)} ({end_reason(b.episode)})")
            elif a.episode.terminated:
                es.append("—")
                ts.append(end_reason(a.episode))
            else:
                es.append(_pair(_fmt_e(a.e2max), _fmt_e(b.e2max)))
                ts.append(_pair(format_time(a.ts2), format_time(b.ts2)))
        lines.append(f"| `{s.key}` | " + " | ".join(es + ts) + " |")
    return "\n".join(lines)


def _reexit(cell_short: Table1Cell, cell_long: Table1Cell) -> tuple[float, float]:
    """(t, t_peak): when |e2| of the long run first rises back to the band's edge after the short
    run's settling time, and when it peaks after that, s (NaN if it never does)."""
    ep = cell_long.episode
    e2 = np.abs(ep.errors[:, 1])
    i0 = int(round(cell_short.ts2 / DT)) if math.isfinite(cell_short.ts2) else len(e2)
    out = np.nonzero(e2[i0:] >= E20)[0]
    if out.size == 0:
        return math.nan, math.nan
    return float(ep.t[i0 + out[0]]), float(ep.t[i0 + int(np.argmax(e2[i0:]))])


def _range(values: Sequence[float], fmt: str) -> str:
    """ "lo–hi" (or one value where they print the same), with typographic minus signs."""
    lo, hi = format(min(values), fmt), format(max(values), fmt)
    return (lo if lo == hi else f"{lo}–{hi}").replace("-", "−")


def _sci(x: float) -> str:
    """1e-3 rather than 0.001 or 1e-03."""
    mant, exp = f"{x:.0e}".split("e")
    return f"{mant}e{int(exp)}"


def _setting_notes(cells: Sequence[Table1Cell], used: Sequence[Setting]) -> list[str]:
    """Why each setting's numbers differ from the paper's, with the figures read off its runs."""
    lh = LONG_HORIZON_S
    keys = {s.key for s in used}
    notes = []
    if "paper-frictionless" in keys:
        notes.append(
            "* `paper-frictionless` equals the paper's setting: with the law in the loop the "
            "printed friction compensation +μN sign(q̇3) cancels the printed friction "
            "−μN sign(q̇3) at every instant, so μ has no effect on the printed results."
        )
    if "paper-sampled" in keys:
        eps = [find_cell(cells, "paper-sampled", lh, ic3).episode for ic3 in PAPER_I_C3]
        ended = [DT * e.length for e in eps if e.terminated]
        when = (
            f"within {_range(ended, '.2f')} s (the episodes terminate, "
            f"{', '.join(sorted({str(e.termination) for e in eps if e.terminated}))})"
            if len(ended) == len(eps)
            else f"in {len(ended)} of the {len(eps)} runs"
        )
        notes.append(
            "* `paper-sampled`: held over 0.01 s, the compensation μ N_k sign(q̇3_k) of the "
            "sample instant no longer cancels the model's −μ N sign(q̇3) inside the step; near "
            "q̇3 = 0 the discontinuous sign chatters, and the slider is driven out of its travel "
            f"{when}."
        )
    if "paper-frictionless-sampled" in keys and PAPER.key in keys:
        rises = [
            find_cell(cells, "paper-frictionless-sampled", lh, ic3).e2max
            / find_cell(cells, PAPER.key, lh, ic3).e2max
            - 1.0
            for ic3 in PAPER_I_C3
            if ic3 > 0.0
        ]
        notes.append(
            "* `paper-frictionless-sampled` is the sampled version of the paper's setting: "
            "holding the efforts over each 0.01 s step delays the feedback by about half a step "
            f"and raises the overshoot by {_range([100 * r for r in rises], '.1f')} % (I_C3 > 0). "
            "A real effect of sampling, not the paper's setting."
        )
    if "chain" in keys:
        notes.append(
            "* `chain`: with the joint A moving with link 1 (the physically consistent arm), link "
            "1's motion couples into link 2 and the slider: with I_C3 > 0, q2 overshoots more and "
            "settles later than in the paper's reading (with I_C3 = 0 it settles sooner); the "
            "exact law gives M_c01 its missing gravity term g L1 (m2 + m3) cos q1 and compensates "
            "Coulomb friction with |N| and a break-away term."
        )
    if "chain-printed-law" in keys:
        sag = [
            math.degrees(find_cell(cells, "chain-printed-law", lh, ic3).episode.q[-1, 0])
            for ic3 in PAPER_I_C3
        ]
        notes.append(
            "* `chain-printed-law`: eq. 19 as printed lacks that term; with the paper's small "
            f"gains link 1 sags (to q1 = {_range(sag, '.1f')}° at the end of the {lh:g} s run) "
            "and never reaches q1f, and the slider does not settle either; q2 still settles "
            "since its own gravity term is exact."
        )
    return notes


def table1_markdown(cells: Sequence[Table1Cell]) -> str:
    """The whole ``table1.md``; every number in its prose is read off ``cells``."""
    used = [s for s in SETTINGS if any(c.setting.key == s.key for c in cells)]
    ph, lh = PAPER_HORIZON_S, LONG_HORIZON_S
    p15 = find_cell(cells, PAPER.key, ph, 0.15)
    l15 = find_cell(cells, PAPER.key, lh, 0.15)
    t_out, t_peak = _reexit(p15, l15)
    parts = [
        "# Table 1 of the paper, reproduced through the env",
        "",
        "Generated by `prismatic-arm benchmark` (runs in `src/prismatic_arm/benchmark.py`, tables "
        "in `results.py`); every run goes through `gymnasium.make` and "
        "`prismatic_arm.evaluation.evaluate` with the `PDBaseline` policy. `e2max`: the largest "
        "overshoot of q2 past q2f = π/3 rad; `ts2`: the first output "
        f"time from which |e2| stays below {_sci(E20)} rad to the end of the run ({DT:g} s grid). "
        "Both from the env's `info['episode_metrics']` (`prismatic_arm.metrics`).",
        "",
        "## The paper's setting",
        "",
        "Paper reading of eq. 14, paper friction (eq. 17 with sign(0) = 0), eq. 19 as printed "
        "with targets q_if, evaluated inside the integrator at every RK4 stage (continuous time), "
        f"outputs every {DT:g} s. The paper horizon is a run of "
        f"{ph:g} s, the long horizon {lh:g} s.",
        "",
        paper_table_markdown(cells),
        "",
        f"* The last overshoot comes out {p15.e2max:.4f}; the paper prints "
        f"{PAPER_E2MAX[-1]}, a truncation (rounding would give {p15.e2max:.3f}).",
        f"* The last settling time depends on the horizon: |e2| of the I_C3 = 0.15 kg·m² run "
        f"rises back to {_sci(E20)} rad at {t_out:.2f} s (and peaks at {t_peak:.2f} s), so a run "
        f"ending before {t_out:.2f} s gives {format_time(p15.ts2)} s (the printed value) and a "
        f"long run {format_time(l15.ts2)} s. The paper's table was computed on a short horizon.",
        "",
        "## Every setting",
        "",
        f"ts2 reads `{ph:g} s run / {lh:g} s run` where the two horizons differ; `not settled`: "
        "|e2| is outside the band at the end of the run.",
        "",
        settings_table_markdown(cells, used),
        "",
        *(f"* `{s.key}`: {s.label}." for s in used),
        "",
        "Why the numbers differ from the paper's:",
        "",
        *_setting_notes(cells, used),
        "",
    ]
    return "\n".join(parts)


#: Settings whose long-horizon Table 1 runs the application-point table and figure show.

# ---- The application point of the joint reaction ----

#: Settings whose long-horizon Table 1 runs the application-point table and figure show.
APPLICATION_POINT_SETTINGS: tuple[str, ...] = ("paper", "chain")


def application_point_rows(cells: Sequence[Table1Cell]) -> list[dict[str, Any]]:
    """p - q3 (eq. 20) and N over the long-horizon runs of ``APPLICATION_POINT_SETTINGS``."""
    rows = []
    for key in APPLICATION_POINT_SETTINGS:
        for ic3 in PAPER_I_C3:
            ep = find_cell(cells, key, LONG_HORIZON_S, ic3).episode
            d = ep.p - ep.q[1:, 2]
            rows.append(
                {
                    "setting": key,
                    "I_C3": ic3,
                    "max_offset_mm": 1e3 * float(np.nanmax(d)),
                    "t_max_offset_s": float(ep.t[1 + int(np.nanargmax(d))]),
                    "min_offset_mm": 1e3 * float(np.nanmin(d)),
                    "N_first_step": float(ep.N[0]),
                    "N_min": float(np.min(ep.N)),
                    "N_end": float(ep.N[-1]),
                }
            )
    return rows


def application_point_markdown(cells: Sequence[Table1Cell]) -> str:
    """The whole ``application_point.md``."""
    lines = [
        "# The application point of the joint reaction",
        "",
        "Generated by `prismatic-arm benchmark` from the long-horizon "
        f"({LONG_HORIZON_S:g} s) Table 1 runs. p − q3 = I_C3 q̈2 / N (eq. 20): how far along link "
        "2 the normal force N of link 2 on the slider acts from the slider's centre; sampled at "
        "the end of each 0.01 s step (`results/fig_application_point.png`).",
        "",
        "| setting | I_C3 [kg·m²] | max (p − q3) [mm] | at t [s] | min (p − q3) [mm] | "
        "N after 0.01 s [N] | min N [N] | N at the end [N] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in application_point_rows(cells):
        lines.append(
            f"| `{r['setting']}` | {r['I_C3']:g} | {r['max_offset_mm']:.1f} | "
            f"{r['t_max_offset_s']:.2f} | {r['min_offset_mm']:.1f} | {r['N_first_step']:.3f} | "
            f"{r['N_min']:.3f} | {r['N_end']:.3f} |"
        )
    lines.append("")
    return "\n".join(lines)


# ---- The baseline over every registered variant ----


def variants_rows(results: Sequence[VariantResult]) -> list[dict[str, Any]]:
    """Per-episode rows for ``baseline_variants.csv``."""
    return [{"control": vr.control, **e.row()} for vr in results for e in vr.episodes]


def variants_markdown(results: Sequence[VariantResult]) -> str:
    """The whole ``baseline_variants.md``."""
    lines = [
        "# The baseline on every registered variant",
        "",
        "Generated by `prismatic-arm benchmark`. The `exact` law (PD of eq. 19 on q_i − q_if, "
        "exact gravity, Coulomb friction compensated with |N|, break-away under stiction) on "
        "every id of `prismatic_arm.VARIANT_IDS` in its default model (chain kinematics, Coulomb "
        f"friction), horizon ({MAX_EPISODE_STEPS} steps = {MAX_EPISODE_STEPS * DT:g} s) and "
        "task: start and target drawn at every reset. Episodes: the test split of "
        f"`prismatic_arm.protocol` (reset seeds {protocol.SPLITS['test'][0]:,} + k), the same "
        "episodes the trained agents are measured on. `continuous`: the law in the loop "
        "(residual mode, zero residual), the first "
        f"{protocol.N_EPISODES} episodes; `sampled`: its efforts held over each 0.01 s step "
        f"(effort mode, the actions an agent would send), the first {N_SAMPLED_EPISODES}. "
        "Settling times (band 1e-3) in s, over the largest of q1, q2, q3; overshoot in rad, "
        "rad, m; final error: mean |e_i| over the last second, in bands; × t_bb: settling time "
        "over the episode's own bang-bang bound (`prismatic_arm.bounds`).",
        "",
        "| id | control | episodes | I_C3 [kg·m²] | settled | settling time: median, max [s] "
        "| median overshoot q1, q2, q3 | largest final error [bands] | median × t_bb |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for vr in results:
        eps = vr.episodes
        ic3 = [e.I_C3 for e in eps]
        ic3_txt = f"{ic3[0]:.2f}" if min(ic3) == max(ic3) else f"{min(ic3):.3f} to {max(ic3):.3f}"
        ts = [e.max_settling_time for e in eps]
        over = np.median([e.overshoot for e in eps], axis=0)
        final = max(max(e.final_error_bands) for e in eps)
        bb = np.median([e.bb_multiple for e in eps])
        lines.append(
            f"| `{vr.env_id}` | {vr.control} | {len(eps)} | {ic3_txt} | "
            f"{np.mean([e.success for e in eps]):.0%} | {format_time(float(np.median(ts)))}, "
            f"{format_time(max(ts))} | {', '.join(f'{x:.2g}' for x in over)} | {final:.2f} | "
            + ("—" if math.isnan(bb) else f"{bb:.1f}")
            + " |"
        )
    lines.append("")
    return "\n".join(lines)


# ---- The speed sweep ----


def sweep_rows(points: Sequence[SweepPoint]) -> list[dict[str, Any]]:
    """Rows for ``speed_sweep.csv``."""
    rows = []
    for p in points:
        row: dict[str, Any] = {
            "s": p.s,
            "I_C3": p.I_C3,
            "peak_dq2_rad_s": p.peak_dq2,
            "peak_offset_m": p.peak_offset,
            "peak_couple_Nm": p.peak_couple,
            "peak_M12_Nm": p.peak_M12,
            "inertial_share": p.inertial_share,
            "overshoot_q2": p.overshoot_q2,
        }
        for j, name in enumerate(COORDS):
            row[f"settling_time_{name}"] = float(p.settling_time[j])
        row["max_settling_time"] = p.max_settling_time
        row["scaled_settling_time"] = p.s * p.max_settling_time
        row["settling_change"] = p.settling_change
        row["terminated"] = p.terminated
        rows.append(row)
    return rows


def sweep_summary_markdown(points: Sequence[SweepPoint]) -> str:
    """The sweep at ``SUMMARY_SPEEDS`` for I_C3 = ``SUMMARY_I_C3``, one column per speed."""
    by_s = {p.s: p for p in points if p.I_C3 == SUMMARY_I_C3}
    cols = [by_s[s] for s in SUMMARY_SPEEDS]
    lines = [
        "| s | " + " | ".join(f"{p.s:g}" for p in cols) + " |",
        "|---" * (1 + len(cols)) + "|",
        f"| peak \\|q̇2\\| [rad/s], I_C3 = {SUMMARY_I_C3:g} | "
        + " | ".join(f"{p.peak_dq2:.3g}" for p in cols)
        + " |",
        f"| peak \\|p − q3\\| [m], I_C3 = {SUMMARY_I_C3:g} | "
        + " | ".join(f"{p.peak_offset:.3g}" for p in cols)
        + " |",
        f"| inertial share of M_c12, I_C3 = {SUMMARY_I_C3:g} | "
        + " | ".join(f"{p.inertial_share:.1%}" for p in cols)
        + " |",
        f"| settling time, I_C3 = {SUMMARY_I_C3:g} vs 0 | "
        + " | ".join(f"{p.settling_change:+.0%}" for p in cols)
        + " |",
    ]
    return "\n".join(lines)


def sweep_markdown(points: Sequence[SweepPoint]) -> str:
    """The whole ``speed_sweep.md``."""
    L2 = ArmParams().L2
    lines = [
        "# The slider inertia's effect against the speed of the motion",
        "",
        "Generated by `prismatic-arm benchmark`. Default model (chain reading, Coulomb friction), "
        "the continuous `exact` law with gains scaled by the speed factor s (stiffness c2, c4, c6 "
        "times s², damping c1, c3, c5 times s): the paper's manoeuvre run s times faster, "
        f"{SWEEP_HORIZON_S:g}/s seconds long. `peak |p − q3|`: how far the joint reaction's "
        "application point moves from the slider's centre (eq. 20), against the length of link 2, "
        f"L2 = {L2:g} m. `inertial share`: max |I_C3 q̈2| / max |M_c12|, the part of the joint-A "
        "torque spent turning the slider. `ts change`: the increase of the largest settling time "
        "over the I_C3 = 0 run at the same s. `s·ts`: the settling time in the time of the s = 1 "
        "run.",
        "",
        sweep_summary_markdown(points),
        "",
        "Every run:",
        "",
        "| s | I_C3 [kg·m²] | peak \\|q̇2\\| [rad/s] | peak \\|p − q3\\| [m] | inertial share | "
        "e2 overshoot [rad] | max settling [s] | s·ts [s] | ts change |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for p in points:
        change = "—" if p.I_C3 == 0.0 else f"{p.settling_change:+.1%}"
        lines.append(
            f"| {p.s:.3g} | {p.I_C3:.2f} | {p.peak_dq2:.3g} | {p.peak_offset:.3g} | "
            f"{p.inertial_share:.1%} | {p.overshoot_q2:.4f} | {format_time(p.max_settling_time)} | "
            f"{p.s * p.max_settling_time:.2f} | {change} |"
        )
    lines.append("")
    return "\n".join(lines)


# ---- Writing everything ----


# ---- The bearing ----


def jam_speed(
    bearing_speed_rows: Sequence[dict[str, Any]], limit: float = DEFAULT_EFFORT_LIMITS[2]
) -> float:
    """The smallest speed factor whose bearing run needs |F_c23| above ``limit`` (the slider's
    actuator limit): from there the actuator cannot drive the slider through its bearing on this
    manoeuvre. NaN if no speed does. Reads :func:`bearing_speed_rows` (values may be the CSV's
    strings)."""
    over = [
        float(r["s"])
        for r in bearing_speed_rows
        if r["friction"] == "bearing" and float(r["peak_F23_N"]) > limit
    ]
    return min(over) if over else math.nan


def settling_changes_with_length(bearing_length_rows: Sequence[dict[str, Any]]) -> list[float]:
    """The I_C3 whose largest settling time differs between the bearing lengths of
    :func:`bearing_length_rows` (values may be the CSV's strings); empty if none does."""
    times: dict[float, set[float]] = {}
    for r in bearing_length_rows:
        times.setdefault(float(r["I_C3"]), set()).add(float(r["max_settling_time_s"]))
    return [ic3 for ic3, ts in sorted(times.items()) if len(ts) > 1]


def _bearing_pair(runs: Sequence[BearingRun], ic3: float) -> tuple[BearingRun, BearingRun]:
    b = next(r for r in runs if r.friction == "bearing" and r.I_C3 == ic3)
    c = next(r for r in runs if r.friction == "coulomb" and r.I_C3 == ic3)
    return b, c


def bearing_manoeuvre_rows(runs: Sequence[BearingRun]) -> list[dict[str, Any]]:
    rows = []
    for ic3 in sorted({r.I_C3 for r in runs}):
        b, c = _bearing_pair(runs, ic3)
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


def bearing_length_rows(runs: Sequence[BearingRun]) -> list[dict[str, Any]]:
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


def bearing_speed_rows(runs: Sequence[BearingRun]) -> list[dict[str, Any]]:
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
    rows = bearing_manoeuvre_rows(manoeuvre)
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
        f"μ = μ_s = {p.mu:g}, {BEARING_HORIZON_S:g} s.",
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
    changed = settling_changes_with_length(bearing_length_rows(lengths))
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
    for r in bearing_length_rows(lengths):
        ts = r["max_settling_time_s"]
        lines.append(
            f"| {_mm(r['bearing_length_m'])} | {r['I_C3']:g} | {r['time_outside_s']:.2f} | "
            f"{r['peak_friction_N']:.4f} | {r['friction_energy_J']:.5f} | "
            + (f"{ts:.2f}" if math.isfinite(ts) else "not settled")
            + (" (ended early)" if r["terminated"] else "")
            + " |"
        )
    jam = jam_speed(bearing_speed_rows(speeds), limit)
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


def bearing_summary_markdown(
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


# ---- Writing ----


def write_csv(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    """Rows (dicts with the same keys) as CSV; floats with repr precision, inf as "inf"."""
    if not rows:
        raise ValueError(f"no rows to write to {path}")
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def run_benchmark(
    out: Path | str = "results",
    quick: bool = False,
    figures: bool = True,
    progress: Progress | None = None,
) -> list[Path]:
    """Run the whole benchmark and write its tables (and figures) to ``out``. Returns the paths.

    ``quick``: fewer speed-sweep points (``QUICK_SPEEDS``); everything else is the same.
    ``figures``: also draw the PNGs (needs matplotlib; if it is missing, ``progress`` says so and
    the tables are still written).
    """
    say = progress or (lambda _msg: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    written: list[Path] = []

    def put(name: str, text: str | None = None, rows: Sequence[dict[str, Any]] = ()) -> None:
        path = out / name
        if text is not None:
            path.write_text(text, encoding="utf-8")
        else:
            write_csv(path, rows)
        written.append(path)
        say(f"wrote   {path}")

    cells = run_table1(progress=say)
    put("table1.md", table1_markdown(cells))
    put("table1.csv", rows=table1_rows(cells))
    put("application_point.md", application_point_markdown(cells))
    put("application_point.csv", rows=application_point_rows(cells))

    variants = run_variants(progress=say)
    put("baseline_variants.md", variants_markdown(variants))
    put("baseline_variants.csv", rows=variants_rows(variants))

    speeds = QUICK_SPEEDS if quick else SPEEDS
    sweep = run_speed_sweep(speeds, progress=say)
    put("speed_sweep.md", sweep_markdown(sweep))
    put("speed_sweep.csv", rows=sweep_rows(sweep))

    manoeuvre = run_bearing_manoeuvre(progress=say)
    lengths = run_bearing_lengths(progress=say)
    bearing_speeds = run_bearing_speeds(speeds, speed_gains, SWEEP_HORIZON_S, progress=say)
    bounds = painleve_map()
    put("bearing.md", bearing_markdown(manoeuvre, lengths, bearing_speeds, bounds))
    put("bearing_manoeuvre.csv", rows=bearing_manoeuvre_rows(manoeuvre))
    put("bearing_lengths.csv", rows=bearing_length_rows(lengths))
    put("bearing_speeds.csv", rows=bearing_speed_rows(bearing_speeds))
    put("bearing_painleve.csv", rows=painleve_rows(bounds, ArmParams().mu))

    if figures:
        written += write_figures(out, cells, sweep, manoeuvre, progress=say)
    say(f"done in {time.perf_counter() - t0:.1f} s")
    return written


def write_figures(
    out: Path,
    cells: Sequence[Table1Cell],
    sweep: Sequence[SweepPoint],
    manoeuvre: Sequence[BearingRun] = (),
    progress: Progress | None = None,
) -> list[Path]:
    """Draw ``fig3_q2.png``, ``fig_application_point.png``, ``fig_speed_sweep.png`` and (given
    the bearing's ``manoeuvre`` runs) ``fig_bearing.png`` into ``out`` from the runs of
    :func:`run_table1` (the ``paper`` and ``chain`` settings on both horizons),
    :func:`run_speed_sweep` and :func:`run_bearing_manoeuvre`. Without matplotlib,
    says so and draws nothing."""
    say = progress or (lambda _msg: None)
    try:
        from prismatic_arm import figures as figs

        figs.require_matplotlib()
    except ImportError as exc:
        say(f"figures skipped: {exc}")
        return []
    long_paper = [find_cell(cells, PAPER.key, LONG_HORIZON_S, ic3).episode for ic3 in PAPER_I_C3]
    short_paper = [find_cell(cells, PAPER.key, PAPER_HORIZON_S, ic3) for ic3 in PAPER_I_C3]
    long_chain = [find_cell(cells, "chain", LONG_HORIZON_S, ic3).episode for ic3 in PAPER_I_C3]
    written = []
    path = out / "fig3_q2.png"
    figs.fig3(long_paper, [c.ts2 for c in short_paper], short_horizon_s=PAPER_HORIZON_S, path=path)
    written.append(path)
    path = out / "fig_application_point.png"
    groups = [("paper's setting", long_paper), ("chain model, exact law", long_chain)]
    figs.application_point(groups, path=path)
    written.append(path)
    path = out / "fig_speed_sweep.png"
    figs.speed_sweep(sweep, L2=ArmParams().L2, path=path)
    written.append(path)
    if manoeuvre:
        path = out / "fig_bearing.png"
        figs.bearing(manoeuvre, path=path)
        written.append(path)
    for path in written:
        say(f"wrote   {path}")
    return written
