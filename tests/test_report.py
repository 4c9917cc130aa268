"""agents/report.py: the rliable aggregation against hand computations on synthetic scores."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("rliable")

from agents import report  # noqa: E402


def test_iqm_is_the_quartile_trimmed_mean_over_runs_and_episodes() -> None:
    # 2 runs x 4 episodes: sorted values 1..8; the IQM drops the lowest and highest two.
    m = np.array([[1.0, 8.0, 3.0, 6.0], [5.0, 2.0, 7.0, 4.0]])
    point, lo, hi = report.interval({"a": m}, "iqm", reps=200)["a"]
    assert point == pytest.approx((3 + 4 + 5 + 6) / 4, abs=1e-12)
    assert point == pytest.approx(stats.trim_mean(m, 0.25, axis=None), abs=1e-12)
    assert lo <= point <= hi
    mean = report.interval({"a": m}, "mean", reps=200)["a"][0]
    assert mean == pytest.approx(4.5, abs=1e-12)


def test_identical_runs_give_a_degenerate_interval() -> None:
    # Resampling runs within an episode cannot change anything when every run scores the same.
    row = np.array([0.1, 0.2, 0.4, 0.3, 0.9, 0.05])
    m = np.vstack([row, row, row])
    point, lo, hi = report.interval({"a": m}, "iqm", reps=300)["a"]
    assert lo == pytest.approx(point, abs=1e-12) and hi == pytest.approx(point, abs=1e-12)


def test_interval_is_the_stratified_bootstrap_over_runs_within_episodes() -> None:
    # A hand-written stratified percentile bootstrap (resample the 5 runs, with replacement,
    # independently in each of the 8 episodes) gives the same 95 % interval of the mean to
    # Monte-Carlo precision.
    rng = np.random.default_rng(0)
    m = rng.normal(size=(5, 8)) + np.arange(8)
    point, lo, hi = report.interval({"a": m}, "mean", reps=20000, seed=1)["a"]
    reps = 20000
    idx = rng.integers(0, 5, size=(reps, 5, 8))
    boot = np.take_along_axis(np.broadcast_to(m, (reps, 5, 8)), idx, axis=1).mean(axis=(1, 2))
    h_lo, h_hi = np.percentile(boot, [2.5, 97.5])
    assert point == pytest.approx(m.mean(), abs=1e-12)
    assert lo == pytest.approx(h_lo, abs=0.02) and hi == pytest.approx(h_hi, abs=0.02)


def _eval_csv(path: Path, ratios: list[float], seeds: list[int]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = ["env_id", "seed", "ratio", "max_settling_time", "t_bb", "success", "meets"]
    fields += ["on_target", "target"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for s, r in zip(seeds, ratios, strict=True):
            w.writerow(
                {
                    "env_id": "PrismaticArm-IC3-0.00-v0",
                    "seed": s,
                    "ratio": r,
                    "max_settling_time": 10 * r if r < 3 else float("inf"),
                    "t_bb": 0.5,
                    "success": r < 3,
                    "meets": r <= 0.25,
                    "on_target": True,
                    "target": r <= 0.25,
                }
            )


def test_report_reads_every_seed_and_censors_unsettled_episodes(tmp_path: Path) -> None:
    _eval_csv(tmp_path / "x" / "seed0" / "eval_test.csv", [0.1, 0.2, 3.0, 0.3], [7, 8, 9, 10])
    _eval_csv(tmp_path / "x" / "seed1" / "eval_test.csv", [0.1, 0.1, 0.2, 0.2], [7, 8, 9, 10])
    data = report.load_results(tmp_path)
    assert list(data) == ["x"] and len(data["x"]) == 2
    # The unsettled episode's multiple is the horizon over t_bb, not inf.
    assert data["x"][0][2]["bb_multiple_censored"] == pytest.approx(30.0 / 0.5)
    rows = report.report_rows(data, reps=200)
    pooled = [r for r in rows if r["env_id"] == "all"][0]
    assert pooled["seeds"] == 2 and pooled["episodes"] == 4
    assert pooled["success"] == pytest.approx(7 / 8)
    assert pooled["ratio"] == pytest.approx(
        stats.trim_mean([0.1, 0.2, 3.0, 0.3, 0.1, 0.1, 0.2, 0.2], 0.25)
    )
    # Runs evaluated on other episodes are refused.
    _eval_csv(tmp_path / "x" / "seed2" / "eval_test.csv", [0.1] * 4, [1, 2, 3, 4])
    with pytest.raises(ValueError, match="same episodes"):
        report.report_rows(report.load_results(tmp_path), reps=10)


def test_a_fixed_law_is_one_run_without_seeds(tmp_path: Path) -> None:
    # results/<law>/eval_test.csv, written by `report.py law` (below), with no seed folders.
    results = tmp_path / "results"
    _eval_csv(results / "law-x" / "eval_test.csv", [0.1, 0.2, 0.3, 0.2], [7, 8, 9, 10])
    _eval_csv(results / "y" / "seed0" / "eval_test.csv", [0.1, 0.1, 0.2, 0.2], [7, 8, 9, 10])
    data = report.load_results(results)
    assert sorted(data) == ["law-x", "y"] and len(data["law-x"]) == 1
    pooled = [r for r in report.report_rows(data, reps=50) if r["env_id"] == "all"]
    law_row = [r for r in pooled if r["label"] == "law-x"][0]
    assert law_row["seeds"] == 1 and law_row["meets"] == pytest.approx(0.75)
    # One deterministic run: the interval, which resamples runs, is the point.
    assert law_row["meets_low"] == law_row["meets"] == law_row["meets_high"]


def test_a_fixed_law_is_a_package_controller_run_through_the_protocol(tmp_path: Path) -> None:
    from prismatic_arm import protocol
    from prismatic_arm.controllers import BrakingController, BrakingLaw

    law = tmp_path / "law-b"
    law.mkdir()
    (law / "config.yml").write_text(
        "controller: braking\nlaw: {omega: 30.0}\n"
        "env_kwargs: {action_mode: residual, residual_scale: 0.35}\n"
    )
    path = report.run_law("law-b", tmp_path, n_episodes=2)
    rows = report.read_evaluation(path)
    assert len(rows) == 2 * len(protocol.EVAL_IDS) and (law / "eval_test.json").is_file()
    assert (tmp_path / "episodes.csv").is_file()  # the episodes' columns, once
    direct = protocol.run_split(
        lambda env: BrakingController(env, BrakingLaw(omega=30.0)),
        protocol.EVAL_IDS[2],
        "test",
        2,
        {"action_mode": "residual", "residual_scale": 0.35},
    )
    got = [r for r in rows if r["env_id"] == protocol.EVAL_IDS[2]]
    assert [float(r["max_settling_time"]) for r in got] == [
        e.max_settling_time for e in direct.episodes
    ]
    (law / "config.yml").write_text("controller: pid\n")
    with pytest.raises(report.UserError, match="names its controller"):
        report.law_policy("law-b", tmp_path)
    (law / "config.yml").write_text("controller: braking\nlaw: {omega: -1}\n")
    with pytest.raises(report.UserError, match="omega"):
        report.law_policy("law-b", tmp_path)


def test_committed_report_is_what_the_committed_evaluations_give() -> None:
    # The points (IQM / means) are deterministic; the intervals come from a seeded bootstrap.
    results = ROOT / "agents" / "results"
    data = report.load_results(results)
    # The headline configuration (ppo-braking2) and the ones it replaced: five seeds each.
    headlines = ("ppo-braking2", "ppo-scheduled3", "ppo-scheduled2", "ppo-scheduled", "ppo-damped")
    for label in (*headlines, "ppo-braking"):
        assert label in data and len(data[label]) >= 5, label
    assert len(data["ppo-residual"]) >= 5
    # The fixed laws the networks start from: one run each, no seeds.
    for label in ("law-scheduled2", "law-scheduled3", "law-braking"):
        assert len(data[label]) == 1, label
    with open(results / "results.csv") as f:
        committed = list(csv.DictReader(f))
    for row in committed:
        runs = data[row["label"]]
        sub = [[r for r in rows if row["env_id"] in ("all", r["env_id"])] for rows in runs]
        assert int(row["seeds"]) == len(runs) and int(row["episodes"]) == len(sub[0])
        for name, (column, kind, _) in report.METRICS.items():
            m = report.score_matrix(sub, column)
            point = stats.trim_mean(m, 0.25, axis=None) if kind == "iqm" else m.mean()
            assert float(row[name]) == pytest.approx(point, rel=1e-12, abs=1e-15), name
            assert float(row[name + "_low"]) <= float(row[name]) <= float(row[name + "_high"])


def test_an_evaluation_is_stored_once_without_what_follows_from_the_rest(tmp_path: Path) -> None:
    # A committed evaluation read back as agents/evaluate.py's rows, written again: the same
    # bytes, the episodes' columns checked against results/episodes.csv.
    src = report.RESULTS / "ppo-braking2" / "seed4" / report.EVAL_FILE
    rows = report.read_evaluation(src)
    assert len(rows) == 400 and {"ratio", "success", "t_bb", "start_q1"} <= set(rows[0])
    results = tmp_path / "results"
    results.mkdir()
    episodes = (report.RESULTS / report.EPISODES_FILE).read_text()
    (results / report.EPISODES_FILE).write_text(episodes)
    dest = results / "x" / "seed4" / report.EVAL_FILE
    report.write_evaluation(rows, dest, results)
    assert dest.read_bytes() == src.read_bytes()
    rows[3] = {**rows[3], "t_bb": "1.0"}
    with pytest.raises(report.UserError, match="is not the one of"):
        report.write_evaluation(rows, dest, results)


def test_collect_keeps_each_file_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    rows = report.read_evaluation(report.RESULTS / "ppo-braking2" / "seed4" / report.EVAL_FILE)
    runs = []
    for seed, target in ((0, 0.5), (1, 0.9)):
        run = tmp_path / "runs" / f"r{seed}" / "stage0"
        run.mkdir(parents=True)
        (run / "config.yml").write_text(f"seed: {seed}\n")
        (run / "best.yml").write_text(f"target: {target}\nsuccess: 1.0\nmedian_ratio: 0.1\n")
        (run / "best_model.zip").write_bytes(b"model %d" % seed)
        (run / "learning_curve.csv").write_text("timesteps,target\n1,0.5\n")
        with open(run / "eval_test.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        runs.append(run)
    monkeypatch.setattr(report, "POLICIES", tmp_path / "policies")
    chosen = report.collect("lab", runs, tmp_path / "results")
    assert chosen == runs[1]  # the better validation target
    policy = tmp_path / "policies" / "lab"
    assert sorted(p.name for p in policy.iterdir()) == ["config.yml", "model.zip"]
    assert (policy / "model.zip").read_bytes() == b"model 1"
    seed1 = tmp_path / "results" / "lab" / "seed1"
    assert not (seed1 / "config.yml").exists() and (seed1 / "best.yml").is_file()
    assert report.read_evaluation(seed1 / report.EVAL_FILE)[5]["ratio"] == rows[5]["ratio"]
    with pytest.raises(report.UserError, match="run folder"):
        report.collect("lab", [tmp_path / "runs"], tmp_path / "results")
