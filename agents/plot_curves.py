"""The learning-curve figure of the committed policies: ``agents/learning_curves.png``.

From the repository root: ``python agents/plot_curves.py``. For each policy in
``agents/policies/`` it joins the periodic evaluations of its training stages
(``stages/<k>-learning_curve.csv``, then its own ``learning_curve.csv``) on one axis of
cumulative env steps, and plots the evaluation return and the largest settling time over the
three coordinates (every point: ``prismatic_arm.evaluation.evaluate``, full 25 s horizon, on the
id the stage trained on). Vertical lines mark where a stage continued the previous one.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "agents" / "policies"


def stage_curves(policy: Path) -> list[list[dict[str, str]]]:
    """The evaluation rows of each training stage of a committed policy, in order."""
    files = sorted(policy.glob("stages/*-learning_curve.csv")) + [policy / "learning_curve.csv"]
    out = []
    for f in files:
        with open(f) as fh:
            out.append(list(csv.DictReader(fh)))
    return out


def main() -> Path:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for policy in sorted(p for p in POLICIES.iterdir() if p.is_dir()):
        offset = 0.0
        xs: list[float] = []
        ret: list[float] = []
        settle: list[float] = []
        for k, rows in enumerate(stage_curves(policy)):
            if k:
                for ax in (ax1, ax2):
                    ax.axvline(offset, color="0.8", lw=0.8, zorder=0)
            for r in rows:
                xs.append(offset + float(r["timesteps"]))
                ret.append(float(r["return_mean"]))
                s = float(r["max_settling_time"])
                settle.append(s if math.isfinite(s) else 25.0)
            offset = xs[-1]
        (line,) = ax1.plot(xs, ret, "o-", ms=3, label=policy.name)
        ax2.plot(xs, settle, "o-", ms=3, color=line.get_color(), label=policy.name)
    ax1.set_xlabel("cumulative env steps (all stages)")
    ax1.set_ylabel("evaluation return (2500 steps)")
    ax1.legend(fontsize=8)
    ax2.set_yscale("log")
    ax2.set_xlabel("cumulative env steps (all stages)")
    ax2.set_ylabel("max settling time [s] (25: not settled)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    out = ROOT / "agents" / "learning_curves.png"
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


if __name__ == "__main__":
    print(main())
