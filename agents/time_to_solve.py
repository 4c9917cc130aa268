"""Time to a solved policy, from the committed learning curves, and how close the braking law
is to the bang-bang bound, from the committed test rows.

From the repository root::

    python agents/time_to_solve.py            # writes agents/results/time_to_solve.md
    python agents/time_to_solve.py --check    # exit 1 where the committed page is not current

**Time to solve.** Each run's ``learning_curve.csv`` (``agents/results/<label>/seed<k>/``,
with its earlier stages' ``<k>-learning_curve.csv``, :func:`run_curve`; a committed policy's
folder holds only its model, statistics and config) holds one row
per validation: the env steps trained (``timesteps``), the wall-clock seconds since training
started (``time_s``: training and the validations before it, on the machine of that run) and the
shares of the validation episodes pooled over the four fixed-I_C3 ids (``success``: settled) and
per id (``target_<id>``: settled, met the speed and overshoot criteria and rested on target). Per
run: the first validation with ``success`` >= 95 %, and the first with every id's
``target_<id>`` >= 95 % (the whole target on every id; it implies each of its three criteria at
>= 95 % per id). Per configuration: the median and range over its seeds of those steps and
seconds among the seeds that reached them, and how many did. A curve only resolves times to its
validation period: the true first crossing lies between the row before and the row reported.

**Residual on the law.** Each test episode's ``max_settling_time`` over its bang-bang bound
``t_bb`` (``prismatic_arm.protocol``: the time-optimal settling time of the episode's move, a
lower bound for any controller), for the braking law (``agents/results/law-braking/``) and the
residual policies on top of it (``agents/results/ppo-braking*/seed*/``), per id: quantiles, the
interquartile mean and the shares within 1.1, 1.25 and 1.5 times the bound; the most a residual
could gain on an episode (reaching the bound: ``1 - t_bb / T_law``); and what the residual
policies gained, episode by episode against the law (same id and reset seed).
"""

from __future__ import annotations

import argparse
import csv
import gzip
import io
import math
import statistics
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from prismatic_arm.scenario import DT  # noqa: E402

RESULTS = ROOT / "agents" / "results"
OUT = RESULTS / "time_to_solve.md"
#: The share of validation episodes that counts as reaching a criterion (the agents' target).
SOLVED = 0.95
#: Multiples of the bang-bang bound whose shares are reported.
WITHIN = (1.1, 1.25, 1.5)
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
#: The stretch target's cut of the law's settling time (its IQM multiple 10 % lower).
STRETCH_CUT = 0.10
LAW = "law-braking"
RESIDUAL_PREFIX = "ppo-braking"


# ---- time to solve ----


@dataclass(frozen=True)
class Crossing:
    """The first validation of a run at which a criterion held: its env steps and seconds
    (``None``: the curve records no time)."""

    steps: int
    time_s: float | None


@dataclass(frozen=True)
class Run:
    """One run's learning curve: its name, its rows, and the first crossing of each criterion
    (``None``: not reached)."""

    name: str
    rows: list[dict[str, str]]
    settled: Crossing | None
    solved: Crossing | None

    @property
    def timed(self) -> bool:
        return bool(self.rows) and "time_s" in self.rows[0]


def read_curve(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "timesteps" not in rows[0] or "success" not in rows[0]:
        raise ValueError(f"{path}: not a learning curve (no timesteps and success columns)")
    return rows


def run_curve(seed_dir: Path) -> list[dict[str, str]]:
    """A run's whole learning curve: its stages' curves in order (``<k>-learning_curve.csv``,
    then the last stage's ``learning_curve.csv``), each stage's ``timesteps`` and ``time_s``
    (counted from that stage's start) offset by the earlier stages' last row, so that both
    count from the start of the first stage. ``time_s`` is dropped unless every stage has it."""
    stages = [read_curve(f) for f in sorted(seed_dir.glob("*learning_curve.csv"))]
    if not stages:
        raise ValueError(f"{seed_dir}: no learning_curve.csv")
    timed = all("time_s" in rows[0] for rows in stages)
    out: list[dict[str, str]] = []
    steps = seconds = 0.0
    for rows in stages:
        for r in rows:
            row = {k: v for k, v in r.items() if timed or k != "time_s"}
            row["timesteps"] = str(int(steps + float(r["timesteps"])))
            if timed:
                row["time_s"] = f"{seconds + float(r['time_s']):.1f}"
            out.append(row)
        steps, seconds = float(out[-1]["timesteps"]), float(out[-1].get("time_s", 0.0))
    return out


def target_columns(rows: Sequence[dict[str, str]]) -> list[str]:
    return [k for k in rows[0] if k.startswith("target_")]


def first(rows: Iterable[dict[str, str]], columns: Sequence[str]) -> Crossing | None:
    """The first row whose every column in ``columns`` is >= :data:`SOLVED`."""
    for row in rows:
        if all(float(row[c]) >= SOLVED for c in columns):
            time_s = float(row["time_s"]) if "time_s" in row else None
            return Crossing(int(row["timesteps"]), time_s)
    return None


def run_of(name: str, seed_dir: Path) -> Run:
    rows = run_curve(seed_dir)
    ids = target_columns(rows)
    if not ids:
        raise ValueError(f"{seed_dir}: no target_<id> columns")
    return Run(name, rows, first(rows, ["success"]), first(rows, ids))


def collect_runs(results: Path = RESULTS) -> dict[str, list[Run]]:
    """Per configuration label, its runs (the seed folders' curves, every stage, sorted)."""
    configs: dict[str, list[Run]] = {}
    for path in sorted(results.glob("*/seed*/learning_curve.csv")):
        label = path.parent.parent.name
        configs.setdefault(label, []).append(run_of(f"{label}/{path.parent.name}", path.parent))
    return configs


def _spread(values: Sequence[float], fmt: str) -> str:
    if not values:
        return "not reached"
    mid = fmt.format(statistics.median(values))
    if min(values) == max(values):
        return mid
    return f"{mid} ({fmt.format(min(values))}–{fmt.format(max(values))})"


def summarize(runs: Sequence[Run], which: str) -> dict[str, str]:
    """The cells of one criterion (``"settled"`` or ``"solved"``) over ``runs``: seeds that
    reached it, median and range of the env steps and of the minutes."""
    got = [c for c in (getattr(r, which) for r in runs) if c is not None]
    minutes = [c.time_s / 60 for c in got if c.time_s is not None]
    timed = all(r.timed for r in runs)
    return {
        "reached": f"{len(got)}/{len(runs)}",
        "steps": _spread([c.steps for c in got], "{:,.0f}"),
        "minutes": _spread(minutes, "{:.1f}") if timed else "not recorded",
    }


def time_table(configs: dict[str, list[Run]]) -> list[str]:
    head = "| configuration | seeds | last validation, steps | "
    head += "≥ 95 % settled: seeds | steps | minutes | whole target: seeds | steps | minutes |"
    lines = [head, "|---|---|---|---|---|---|---|---|---|"]
    for label, runs in configs.items():
        last = _spread([int(r.rows[-1]["timesteps"]) for r in runs], "{:,.0f}")
        s, t = summarize(runs, "settled"), summarize(runs, "solved")
        cells = [label, str(len(runs)), last, s["reached"], s["steps"], s["minutes"]]
        cells += [t["reached"], t["steps"], t["minutes"]]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


# ---- residual on the law ----


def read_episodes(folder: Path, results: Path = RESULTS) -> dict[tuple[str, str], float]:
    """``(env_id, seed) -> max_settling_time / t_bb`` of the test rows in ``folder``: its
    ``eval_test.csv`` (``agents/evaluate.py``'s rows), or its ``eval_test.csv.gz`` (the policy's
    columns) joined with ``results/episodes.csv`` (each episode's ``t_bb``). A run that did not
    settle on every joint has an infinite multiple."""
    plain, packed = folder / "eval_test.csv", folder / "eval_test.csv.gz"
    if plain.is_file():
        with open(plain, newline="") as f:
            rows = list(csv.DictReader(f))
        bound = {(r["env_id"], r["seed"]): float(r["t_bb"]) for r in rows}
    elif packed.is_file():
        rows = list(csv.DictReader(io.StringIO(gzip.decompress(packed.read_bytes()).decode())))
        with open(results / "episodes.csv", newline="") as f:
            bound = {(r["env_id"], r["seed"]): float(r["t_bb"]) for r in csv.DictReader(f)}
    else:
        raise FileNotFoundError(f"{folder}: no eval_test.csv or eval_test.csv.gz")
    out = {}
    for r in rows:
        key = (r["env_id"], r["seed"])
        longest = max(float(r[f"settling_time_{c}"]) for c in ("q1", "q2", "q3"))
        out[key] = longest / bound[key]
    return out


def quantile(values: Sequence[float], q: float) -> float:
    """The ``q`` quantile by linear interpolation between order statistics (numpy's default,
    ``(n - 1) q``)."""
    xs = sorted(values)
    pos = (len(xs) - 1) * q
    lo = math.floor(pos)
    hi = min(lo + 1, len(xs) - 1)
    if xs[lo] == xs[hi]:
        return xs[lo]
    return xs[lo] + (xs[hi] - xs[lo]) * (pos - lo)


def iqm(values: Sequence[float]) -> float:
    """Interquartile mean: the mean of the middle half (rliable's: scipy's ``trim_mean`` at
    0.25, which drops ``floor(0.25 n)`` values at each end)."""
    xs = sorted(values)
    cut = int(0.25 * len(xs))
    mid = xs[cut : len(xs) - cut]
    return sum(mid) / len(mid)


def by_id(multiples: dict[tuple[str, str], float]) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {}
    for (env_id, _), m in sorted(multiples.items()):
        out.setdefault(env_id, []).append(m)
    out["all ids"] = [m for (_, _), m in sorted(multiples.items())]
    return out


def bound_table(groups: dict[str, list[float]]) -> list[str]:
    head = ["id", "episodes", *(f"q{round(q * 100):02d}" for q in QUANTILES), "IQM"]
    head += [f"≤ {w}× bound" for w in WITHIN]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for env_id, xs in groups.items():
        cells = [env_id, str(len(xs)), *(f"{quantile(xs, q):.2f}" for q in QUANTILES)]
        cells.append(f"{iqm(xs):.2f}")
        cells += [f"{sum(x <= w for x in xs) / len(xs):.0%}" for w in WITHIN]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def gain_lines(law: dict[tuple[str, str], float]) -> list[str]:
    """The most a residual can gain on each episode: reaching the bound cuts the settling time
    by ``1 - 1 / multiple``; and the IQM of the multiple if every episode reached it."""
    gains = [1 - 1 / m for m in law.values()]
    share = sum(g < STRETCH_CUT for g in gains) / len(gains)
    return [
        f"A residual that brought every episode down to its bound would cut the law's settling "
        f"time by {quantile(gains, 0.5):.0%} on the median episode (quartiles "
        f"{quantile(gains, 0.25):.0%}–{quantile(gains, 0.75):.0%}) and the law's IQM multiple "
        f"from {iqm(list(law.values())):.2f} to 1.00; on {share:.0%} of the episodes the law "
        f"is within {1 / (1 - STRETCH_CUT):.3f}× of the bound, where no controller can cut its "
        f"time by {STRETCH_CUT:.0%}.",
    ]


def residual_lines(
    law: dict[tuple[str, str], float],
    policies: dict[str, dict[str, dict[tuple[str, str], float]]],
) -> list[str]:
    """Per residual configuration (``label -> seed -> (id, reset seed) -> multiple``, seeds
    pooled): the paired ratio of its settling time to the
    law's on the same episode (the bound cancels), and the IQM of its multiple."""
    head = "| policy | seeds | paired episodes | IQM multiple | median policy / law | "
    head += "faster than the law | slower than the law |"
    lines = [head, "|---|---|---|---|---|---|---|"]
    for label, seeds in policies.items():
        ratios: list[float] = []
        multiples: list[float] = []
        for runs in seeds.values():
            for key, m in runs.items():
                multiples.append(m)
                ratios.append(m / law[key])
        cells = [label, str(len(seeds)), str(len(ratios)), f"{iqm(multiples):.2f}"]
        cells.append(f"{quantile(ratios, 0.5):.3f}")
        cells.append(f"{sum(r < 1 for r in ratios) / len(ratios):.0%}")
        cells.append(f"{sum(r > 1 for r in ratios) / len(ratios):.0%}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def residual_policies(
    results: Path = RESULTS,
) -> dict[str, dict[str, dict[tuple[str, str], float]]]:
    out: dict[str, dict[str, dict[tuple[str, str], float]]] = {}
    for folder in sorted(results.glob(f"{RESIDUAL_PREFIX}*/seed*")):
        label = folder.parent.name
        out.setdefault(label, {})[folder.name] = read_episodes(folder, results)
    return out


# ---- the page ----


def page(results: Path = RESULTS) -> str:
    configs = collect_runs(results)
    law = read_episodes(results / LAW, results)
    residuals = residual_policies(results)
    untimed = [k for k, runs in configs.items() if not all(r.timed for r in runs)]
    lines = [
        "# Time to a solved policy; the braking law against the bound",
        "",
        "Generated by `python agents/time_to_solve.py` from the committed learning curves and "
        "test rows.",
        "",
        "## Time to solve",
        "",
        "Per configuration, over its seeds: how many reached each criterion on validation, and "
        "the env steps and wall-clock minutes of training (validations included) at the first "
        "validation that showed it, median (range) over the seeds that reached it. "
        f"Settled: at least {SOLVED:.0%} of the validation episodes (four ids pooled) settle; "
        f"whole target: on every id, at least {SOLVED:.0%} of the episodes settle, meet the "
        "speed and overshoot criteria and rest on target. Times come from machines under "
        "different loads (runs shared the cores); a curve resolves a crossing only to its "
        "validation period.",
        "",
        *time_table(configs),
        "",
    ]
    if untimed:
        lines += ["Curves without a `time_s` column (steps only): " + ", ".join(untimed), ""]
    lines += [
        "## The braking law against the bang-bang bound",
        "",
        f"`{LAW}`'s test episodes: the longest joint's settling time over the episode's "
        "bang-bang bound (quantiles, interquartile mean, shares within a multiple of the "
        f"bound). Settling times are whole control periods of {DT} s.",
        "",
        *bound_table(by_id(law)),
        "",
        *gain_lines(law),
        "",
        "The residual policies on the law (every seed's test episodes, each paired with the "
        "law's run of the same episode; policy / law is the ratio of their settling times):",
        "",
        *residual_lines(law, residuals),
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--out", type=Path, default=OUT)
    p.add_argument("--check", action="store_true", help="compare with --out instead of writing")
    args = p.parse_args(argv)
    text = page()
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.is_file() else ""
        if current != text:
            print(f"{args.out} is not current: run python agents/time_to_solve.py")
            return 1
        return 0
    args.out.write_text(text, encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
