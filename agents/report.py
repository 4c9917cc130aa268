"""The agents' results across seeds: interquartile means with stratified bootstrap confidence
intervals, performance profiles and learning curves, with ``rliable``.

From the repository root, with the ``sb3``, ``plot`` and ``stats`` extras::

    # 1. copy what the report needs from the run folders of one configuration (one label),
    #    and its best seed's policy (chosen on the validation split) to agents/policies/<label>/
    python agents/report.py collect ppo-residual runs/sweeps/ppo-residual/runs/*/stage1
    #    a fixed law (no network: a controller of prismatic_arm.controllers, named in
    #    agents/results/<label>/config.yml), evaluated on the test split, as one run
    python agents/report.py law law-scheduled3
    # 2. the tables and figures, from agents/results/ alone
    python agents/report.py

``collect`` needs each run folder to hold ``eval_test.csv`` (``agents/evaluate.py --split test
--write``) and ``best.yml`` / ``learning_curve.csv`` (``agents/train.py``); the folders of the
earlier stages of a run (``stage0`` beside ``stage1``) give the rest of its learning curve.

``collect`` writes each run's ``eval_test.csv`` to ``results/<label>/seed<k>/eval_test.csv.gz``
(:func:`write_evaluation`): the policy's own columns, gzip'd; the episodes' columns (start,
target, I_C3, bang-bang bound, the baseline's settling time), the same for every policy, are
kept once in ``results/episodes.csv``, and the derived ones (ratio, success, ...) are computed
again on reading (:func:`read_evaluation`, which gives ``agents/evaluate.py``'s rows back).

The report reads those rows (one per test episode and id, paired with the baseline's episode)
and writes ``agents/results/results.md`` (and
``results.csv``): per label and id, the interquartile mean (IQM) of the ratio of the settling
time to the baseline's on the same episode and of the multiple of the episode's bang-bang bound,
and the means of the shares of episodes that settle, meet the target (fast and no larger
overshoot), come to rest on the target and do all of it, each with a 95 % stratified bootstrap
confidence interval over seeds (``rliable.library.get_interval_estimates``; the strata are the
test episodes, the runs are the seeds). Settling times are censored at the horizon (an episode
that does not settle counts as settling at 30 s). ``performance_profile.png``: the share of
test episodes that settle in less than x times the baseline's settling time, per label (rliable's
``create_performance_profile``, with its bootstrap band); the baseline is the step at x = 1.
A label folder holding its own ``eval_test.csv.gz`` (no seeds: a fixed law, written by ``law``)
is one run. ``learning_curves.png``: the
validation share of episodes meeting the whole target against env steps, per label, median and
range over seeds.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import io
import json
import math
import shutil
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import yaml  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from agents.common import UserError, read_yaml, run_script  # noqa: E402
from prismatic_arm import protocol  # noqa: E402
from prismatic_arm.controllers import (  # noqa: E402
    BrakingController,
    BrakingLaw,
    GainSchedule,
    ScheduledController,
)

RESULTS = ROOT / "agents" / "results"
POLICIES = ROOT / "agents" / "policies"
#: The horizon at which unsettled episodes are censored, s.
HORIZON_S = 30.0
#: Metrics of the report: name -> (per-episode column, aggregate, lower is better).
METRICS: dict[str, tuple[str, str, bool]] = {
    "ratio": ("ratio", "iqm", True),
    "bb_multiple": ("bb_multiple_censored", "iqm", True),
    "success": ("success", "mean", False),
    "meets": ("meets", "mean", False),
    "on_target": ("on_target", "mean", False),
    "target": ("target", "mean", False),
}
BOOTSTRAP_REPS = 5000
#: A run's files copied to its ``results/<label>/seed<k>/`` (its test rows are written there as
#: :data:`EVAL_FILE`).
COPIED = ("eval_test.json", "best.yml", "config.yml", "learning_curve.csv")
#: A run's (or a fixed law's) test rows in ``results/``: the policy's own columns, gzip'd.
EVAL_FILE = "eval_test.csv.gz"
#: The episodes' own columns, the same for every policy (the protocol's test episodes and the
#: baseline's settling time on each): kept once, in ``results/episodes.csv``.
EPISODE_COLUMNS = (
    "env_id",
    "seed",
    "I_C3",
    *(f"{k}_{c}" for k in ("start", "target") for c in ("q1", "q2", "q3")),
    "t_bb",
    "baseline_max_settling_time",
)
EPISODES_FILE = "episodes.csv"
#: Columns of ``agents/evaluate.py``'s rows that follow from the others (restored on reading;
#: ``policy`` and ``split`` are the folder's).
DERIVED_COLUMNS = ("policy", "split", "max_settling_time", "success", "bb_multiple", "ratio")
#: What a committed policy folder holds besides its model and statistics: its config, moved
#: there from its ``results/<label>/seed<k>/`` (which keeps the run's other files: no file is
#: kept twice).
POLICY_FILES = ("config.yml",)
#: The package controllers a fixed law's ``config.yml`` may name (``controller``), with the
#: dataclass of their parameters (``law``).
CONTROLLERS = {
    "braking": (BrakingController, BrakingLaw),
    "scheduled": (ScheduledController, GainSchedule),
}


def read_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of an ``eval_<split>.csv`` (``agents/evaluate.py``'s) or of a
    :data:`EVAL_FILE` (:func:`read_evaluation`), parsed (:func:`parse_rows`)."""
    if path.name.endswith(".gz"):
        return parse_rows(read_evaluation(path))
    with open(path) as f:
        return parse_rows(csv.DictReader(f))


def _episodes_file(path: Path) -> Path:
    """The ``episodes.csv`` of the results folder that holds ``path``."""
    for folder in path.resolve().parents:
        if (folder / EPISODES_FILE).is_file():
            return folder / EPISODES_FILE
    raise UserError(f"{path}: no {EPISODES_FILE} in a folder above it")


def write_evaluation(rows: Sequence[dict[str, Any]], dest: Path, results: Path = RESULTS) -> None:
    """Write ``agents/evaluate.py``'s test rows to ``dest`` (a :data:`EVAL_FILE`): their
    episode columns must be those of ``results/episodes.csv`` (written from them where it is
    missing: every policy runs the same episodes); the rest, less the derived columns, as CSV,
    gzip'd without a timestamp (the same rows give the same bytes)."""
    episodes = results / EPISODES_FILE
    mine = [{k: str(r[k]) for k in EPISODE_COLUMNS} for r in rows]
    if episodes.is_file():
        with open(episodes) as f:
            known = {(r["env_id"], r["seed"]): r for r in csv.DictReader(f)}
        for r in mine:
            if known.get((r["env_id"], r["seed"])) != r:
                raise UserError(
                    f"{dest}: episode {r['env_id']} seed {r['seed']} is not the one of {episodes}"
                )
    else:
        results.mkdir(parents=True, exist_ok=True)
        with open(episodes, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(EPISODE_COLUMNS))
            w.writeheader()
            w.writerows(mine)
    drop = set(EPISODE_COLUMNS[2:]) | set(DERIVED_COLUMNS)
    columns = [k for k in rows[0] if k not in drop]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore")
    w.writeheader()
    w.writerows({k: str(r[k]) for k in columns} for r in rows)
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(gzip.compress(buf.getvalue().encode(), mtime=0))


def read_evaluation(path: Path) -> list[dict[str, str]]:
    """The rows of a :data:`EVAL_FILE` as ``agents/evaluate.py`` wrote them (strings, every
    column but ``policy`` and ``split``): joined with their episodes (``episodes.csv``), the
    derived columns computed again as ``prismatic_arm.protocol`` computes them."""
    with open(_episodes_file(path)) as f:
        episodes = {(r["env_id"], r["seed"]): r for r in csv.DictReader(f)}
    text = gzip.decompress(path.read_bytes()).decode()
    out = []
    for raw in csv.DictReader(io.StringIO(text)):
        ep = episodes[(raw["env_id"], raw["seed"])]
        settling = [float(raw[f"settling_time_{c}"]) for c in ("q1", "q2", "q3")]
        longest = max(settling)
        base = float(ep["baseline_max_settling_time"])
        success = all(math.isfinite(t) for t in settling) and raw["terminated"] == "False"
        row = {**ep, **raw}
        row["max_settling_time"] = str(longest)
        row["success"] = str(success)
        row["bb_multiple"] = str(longest / float(ep["t_bb"]))
        row["ratio"] = str(min(longest, HORIZON_S) / min(base, HORIZON_S))
        out.append(row)
    return out


def parse_rows(raw_rows: Any) -> list[dict[str, Any]]:
    """Rows of strings (as an ``eval_<split>.csv`` holds them) with numbers and booleans
    parsed and ``bb_multiple_censored`` added (settling time censored at the horizon over
    ``t_bb``)."""
    rows = []
    for raw in raw_rows:
        row: dict[str, Any] = {}
        for k, v in raw.items():
            if v in ("True", "False"):
                row[k] = v == "True"
            else:
                try:
                    row[k] = float(v)
                except ValueError:
                    row[k] = v
        ts = min(float(row["max_settling_time"]), HORIZON_S)
        row["bb_multiple_censored"] = ts / float(row["t_bb"])
        rows.append(row)
    return rows


def score_matrix(runs: Sequence[list[dict[str, Any]]], column: str) -> NDArray[np.float64]:
    """(n_runs, n_episodes) of ``column``; every run must hold the same (id, seed) episodes in
    the same order (the protocol's)."""
    keys = [(r["env_id"], r["seed"]) for r in runs[0]]
    for rows in runs[1:]:
        if [(r["env_id"], r["seed"]) for r in rows] != keys:
            raise ValueError("runs of one label must be evaluated on the same episodes")
    return np.array([[float(r[column]) for r in rows] for rows in runs])


def aggregate(kind: str) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """rliable's aggregate for ``kind`` ("iqm" or "mean"), as a function of a score matrix."""
    from rliable import metrics

    if kind == "iqm":
        return lambda x: np.array([metrics.aggregate_iqm(x)])
    return lambda x: np.array([metrics.aggregate_mean(x)])


def interval(
    matrices: dict[str, NDArray[np.float64]], kind: str, reps: int = BOOTSTRAP_REPS, seed: int = 0
) -> dict[str, tuple[float, float, float]]:
    """label -> (point, low, high): the aggregate and its 95 % stratified bootstrap interval
    (resampling runs within each episode) of rliable."""
    from rliable import library as rly

    # rliable 1.2's StratifiedBootstrap draws its indices from NumPy's global generator
    # (np.random.choice) whatever random_state says: seed that one, for reproducible intervals.
    np.random.seed(seed)  # noqa: NPY002  (the generator rliable uses)
    points, cis = rly.get_interval_estimates(
        matrices, aggregate(kind), reps=reps, random_state=np.random.RandomState(seed)
    )
    return {k: (float(points[k][0]), float(cis[k][0, 0]), float(cis[k][1, 0])) for k in matrices}


def load_results(results: Path = RESULTS) -> dict[str, list[list[dict[str, Any]]]]:
    """label -> one list of test rows per seed (:func:`label_evaluations`); a label folder that
    holds its evaluation itself (a fixed law, no network: no seeds, one run) gives one list."""
    out: dict[str, list[list[dict[str, Any]]]] = {}
    for label_dir in sorted(p for p in results.iterdir() if p.is_dir()):
        runs = label_evaluations(label_dir)
        if runs:
            out[label_dir.name] = [read_rows(p) for p in runs]
    return out


def label_evaluations(label_dir: Path) -> list[Path]:
    """The test evaluations of one label folder of ``results/``: ``seed*/`` :data:`EVAL_FILE`,
    or its own (a fixed law: one run), or the same as ``eval_test.csv`` (``agents/evaluate.py``'s
    rows); none for a folder that is no label."""
    for name in (EVAL_FILE, "eval_test.csv"):
        seeds = sorted(label_dir.glob(f"seed*/{name}"))
        if not seeds and (label_dir / name).is_file():
            seeds = [label_dir / name]
        if seeds:
            return seeds
    return []


def report_rows(
    data: dict[str, list[list[dict[str, Any]]]], reps: int = BOOTSTRAP_REPS
) -> list[dict[str, Any]]:
    """One row per label and id (and ``all``): seeds, episodes and every metric's point and
    interval."""
    ids = sorted({r["env_id"] for runs in data.values() for r in runs[0]})
    out = []
    for env_id in [*ids, "all"]:
        for label, runs in data.items():
            sub = [[r for r in rows if env_id in ("all", r["env_id"])] for rows in runs]
            row: dict[str, Any] = {
                "label": label,
                "env_id": env_id,
                "seeds": len(runs),
                "episodes": len(sub[0]),
            }
            for name, (column, kind, _) in METRICS.items():
                m = score_matrix(sub, column)
                point, lo, hi = interval({label: m}, kind, reps)[label]
                row.update({name: point, f"{name}_low": lo, f"{name}_high": hi})
            out.append(row)
    return out


def markdown(rows: list[dict[str, Any]]) -> str:
    head = [
        "# Trained agents against the baseline on the test episodes",
        "",
        "Generated by `python agents/report.py` from `agents/results/`. Test split of "
        "`prismatic_arm.protocol` (reset seeds 2,000,000 + k), every fixed-I_C3 id; every seed's "
        "policy chosen on the validation split only. Point [95 % stratified bootstrap CI over "
        "seeds]. ratio: IQM of the largest settling time over the baseline's on the same episode "
        "(censored at 30 s); × t_bb: IQM of the largest settling time over the episode's "
        "bang-bang bound; shares of episodes (means): settled; meets (settled in at most a "
        "quarter of the baseline's time, overshoot at most the baseline's or half a band); on "
        "target (final error at most a quarter band); all (meets and on target). `law-*` rows: a "
        "fixed law with no network, not trained (a controller of `prismatic_arm.controllers`), "
        "the law the matching networks modulate; one deterministic run, so its interval, which "
        "resamples seeds, is its point.",
        "",
        "| id | agent | seeds × episodes | ratio | × t_bb | settled | meets | on target | all |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    lines = list(head)
    for r in rows:
        cells = [f"`{r['env_id']}`" if r["env_id"] != "all" else "**all four**", r["label"]]
        cells.append(f"{r['seeds']} × {r['episodes']}")
        cells += [printed(name, r[name], r[name + "_low"], r[name + "_high"]) for name in METRICS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def printed(name: str, point: float, low: float, high: float) -> str:
    """A metric's cell of ``results.md``: ``point [low, high]`` at the digits the report prints
    (3 for the ratio, 2 for the rest)."""
    d = 3 if name == "ratio" else 2
    return f"{point:.{d}f} [{low:.{d}f}, {high:.{d}f}]"


def pooled_table(markdown_text: str) -> str:
    """The header and the "all four" rows of ``results.md``: the pooled table."""
    lines = [ln for ln in markdown_text.splitlines() if ln.startswith("|")]
    return "\n".join(lines[:2] + [ln for ln in lines[2:] if "**all four**" in ln])


def performance_profile(
    data: dict[str, list[list[dict[str, Any]]]], path: Path, reps: int = 2000
) -> None:
    """Share of test episodes whose settling time is at most x times the baseline's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import library as rly

    xs = np.logspace(-2, 0.5, 120)
    # rliable's profile is P(score > tau): with score = -ratio and tau = -x it is P(ratio < x).
    # An episode that did not settle never counts (its censored ratio would, past 30 s / the
    # baseline's time).
    scores = {
        k: np.where(score_matrix(runs, "success") > 0, -score_matrix(runs, "ratio"), -np.inf)
        for k, runs in data.items()
    }
    np.random.seed(0)  # noqa: NPY002  (see interval())
    profiles, cis = rly.create_performance_profile(scores, -xs, reps=reps)
    fig, ax = plt.subplots(figsize=(6, 4))
    colors = label_colors(data)
    for label in data:
        # The fixed laws (no network) dash-dotted.
        style = "-." if label.startswith("law-") else "-"
        ax.plot(xs, profiles[label], style, label=label, color=colors[label])
        ax.fill_between(xs, cis[label][0], cis[label][1], alpha=0.2, color=colors[label])
    ax.step([xs[0], 1.0, 1.0, xs[-1]], [0, 0, 1, 1], "k--", where="post", label="baseline")
    ax.set_xscale("log")
    ax.set_xlabel("x: settling time / baseline's on the same episode")
    ax.set_ylabel("share of test episodes settled with ratio < x")
    ax.axvline(0.25, color="grey", lw=0.8, ls=":")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def label_colors(labels: Any) -> dict[str, Any]:
    """One color per label, the same in every figure: matplotlib's 20-color qualitative map
    (the default cycle has 10, fewer than the labels), its ten dark colors first, then their
    light pairs, in the labels' sorted order."""
    import matplotlib

    cmap = matplotlib.colormaps["tab20"]
    order = [*range(0, 20, 2), *range(1, 20, 2)]
    return {label: cmap(order[k % 20]) for k, label in enumerate(sorted(labels))}


def learning_curves(results: Path, path: Path) -> None:
    """Validation share meeting the whole target and median ratio to the baseline, against env
    steps and against wall-clock minutes of training: median and range over seeds, per label
    (every stage of a run, steps and time accumulated: ``time_to_solve.run_curve``; the minutes
    panels leave out curves that record no time)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from agents.time_to_solve import run_curve

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    label_dirs = sorted(p for p in results.iterdir() if p.is_dir())
    # Every label's color as in the performance profile (the laws' too), not the sweeps folder.
    colors = label_colors([p.name for p in label_dirs if label_evaluations(p)])
    for label_dir in label_dirs:
        curves = [run_curve(d) for d in sorted(label_dir.glob("seed*"))]
        curves = [c for c in curves if c]
        for col, key, scale in ((0, "timesteps", 1.0), (1, "time_s", 60.0)):
            if not curves or not all(key in c[0] for c in curves):
                continue
            xs = [np.array([float(r[key]) / scale for r in c]) for c in curves]
            grid = np.geomspace(max(x[0] for x in xs), min(x[-1] for x in xs), 60)
            for row, name in ((0, "target"), (1, "median_ratio")):
                ys = np.array(
                    [
                        np.interp(grid, x, [float(r[name]) for r in c])
                        for x, c in zip(xs, curves, strict=True)
                    ]
                )
                ax, color = axes[row][col], colors[label_dir.name]
                ax.plot(grid, np.median(ys, axis=0), label=f"{label_dir.name} ({len(ys)})",
                        color=color)  # fmt: skip
                ax.fill_between(grid, ys.min(axis=0), ys.max(axis=0), alpha=0.2, color=color)
    for col, xlabel in ((0, "env steps (all stages)"), (1, "minutes of training (all stages)")):
        axes[0][col].set_ylabel("validation share meeting the whole target")
        axes[1][col].set_ylabel("validation median ratio to the baseline")
        axes[1][col].set_yscale("log")
        for row in (0, 1):
            axes[row][col].set_xscale("log")
            axes[row][col].set_xlabel(xlabel + ", from the first validation")
            axes[row][col].legend(fontsize=6)
    fig.suptitle("median and range over seeds", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def collect(label: str, runs: Sequence[Path], results: Path = RESULTS) -> Path:
    """Copy each run's report files to ``results/<label>/seed<k>/`` (with the learning curves
    of its earlier stages) and the best seed's policy, chosen on the validation split
    (``best.yml``: share meeting the whole target, then settled, then lowest median ratio),
    to ``agents/policies/<label>/``: its best model, statistics and config (:data:`POLICY_FILES`,
    moved there from its seed folder). Returns the chosen run."""
    if not runs:
        raise UserError("no run folders given")
    for run in runs:
        for name in ("config.yml", "best.yml", "best_model.zip", "eval_test.csv"):
            if not (run / name).is_file():
                raise UserError(f"{run}: no {name}; is it a run folder of agents/train.py?")
    dest = results / label
    if dest.exists():
        shutil.rmtree(dest)
    scored = []
    for run in runs:
        cfg = yaml.safe_load((run / "config.yml").read_text())
        seed_dir = dest / f"seed{cfg['seed']}"
        seed_dir.mkdir(parents=True)
        with open(run / "eval_test.csv") as f:
            write_evaluation(list(csv.DictReader(f)), seed_dir / EVAL_FILE, results)
        for name in COPIED:
            if (run / name).exists():
                shutil.copy2(run / name, seed_dir / name)
        for k, earlier in enumerate(sorted(run.parent.glob("stage*"))):
            if earlier.resolve() != run.resolve() and (earlier / "learning_curve.csv").exists():
                shutil.copy2(earlier / "learning_curve.csv", seed_dir / f"{k}-learning_curve.csv")
        best = yaml.safe_load((run / "best.yml").read_text())
        scored.append(((best["target"], best["success"], -best["median_ratio"]), run))
    chosen = max(scored, key=lambda s: s[0])[1]
    policy = POLICIES / label
    if policy.exists():
        shutil.rmtree(policy)
    policy.mkdir(parents=True)
    shutil.copy2(chosen / "best_model.zip", policy / "model.zip")
    if (chosen / "best_vecnormalize.pkl").exists():
        shutil.copy2(chosen / "best_vecnormalize.pkl", policy / "vecnormalize.pkl")
    seed = yaml.safe_load((chosen / "config.yml").read_text())["seed"]
    for name in POLICY_FILES:
        shutil.copy2(chosen / name, policy / name)
        (dest / f"seed{seed}" / name).unlink()
    return chosen


def law_policy(label: str, results: Path = RESULTS) -> tuple[Any, dict[str, Any]]:
    """(policy factory ``env -> controller``, env kwargs) of the fixed law ``label``: its
    ``results/<label>/config.yml`` names a controller of :data:`CONTROLLERS` and its ``law``
    parameters; :class:`~agents.common.UserError` where it does not."""
    path = results / label / "config.yml"
    cfg = read_yaml(path)
    if not isinstance(cfg, dict) or cfg.get("controller") not in CONTROLLERS:
        raise UserError(f"{path}: a fixed law names its controller, one of {sorted(CONTROLLERS)}")
    cls, params = CONTROLLERS[cfg["controller"]]
    try:
        law = params(**dict(cfg.get("law") or {}))
    except (TypeError, ValueError) as e:
        raise UserError(f"{path}: law: {e}") from e
    return (lambda env: cls(env, law)), dict(cfg.get("env_kwargs") or {})


def run_law(label: str, results: Path = RESULTS, n_episodes: int = protocol.N_EPISODES) -> Path:
    """Evaluate the fixed law ``label`` (:func:`law_policy`) on the test split of every id
    (``protocol.evaluate_ids``) and write ``results/<label>/`` :data:`EVAL_FILE` and
    ``eval_test.json``: one run, no seeds. Returns the rows' file."""
    factory, env_kwargs = law_policy(label, results)
    by_id = protocol.evaluate_ids(factory, "test", n_episodes, env_kwargs, name=label)
    rows = [{"policy": label, "split": "test", **p.row()} for v in by_id.values() for p in v]
    summaries = {k: protocol.summarize(v) for k, v in by_id.items()}
    summaries["all"] = protocol.summarize([p for v in by_id.values() for p in v])
    dest = results / label
    write_evaluation(rows, dest / EVAL_FILE, results)
    with open(dest / "eval_test.json", "w") as f:
        json.dump(summaries, f, indent=1, sort_keys=True)
    return dest / EVAL_FILE


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="command")
    c = sub.add_parser("collect", help="copy one label's run folders into agents/results/")
    c.add_argument("label")
    c.add_argument("runs", nargs="+", type=Path)
    law = sub.add_parser("law", help="evaluate a fixed law (results/<label>/config.yml)")
    law.add_argument("label")
    p.add_argument("--reps", type=int, default=BOOTSTRAP_REPS, help="bootstrap repetitions")
    p.add_argument("--debug", action="store_true", help="show the traceback of a user error")
    args = p.parse_args(argv)
    if args.command == "collect":
        chosen = collect(args.label, args.runs)
        print(f"{args.label}: {len(args.runs)} runs collected; policy from {chosen}")
        return
    if args.command == "law":
        print(f"{args.label}: {run_law(args.label)}")
        return
    data = load_results()
    rows = report_rows(data, args.reps)
    with open(RESULTS / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (RESULTS / "results.md").write_text(markdown(rows))
    performance_profile(data, RESULTS / "performance_profile.png")
    learning_curves(RESULTS, RESULTS / "learning_curves.png")
    print(markdown(rows))
    if any(not math.isfinite(r["ratio"]) for r in rows):
        raise SystemExit("a ratio is not finite")


if __name__ == "__main__":
    sys.exit(run_script(main))
