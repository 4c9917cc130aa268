"""The learner benchmark (benchmarks/learner_speed.py) as smoke tests, each candidate learner
training on the env, and agents/time_to_solve.py's figures recomputed from the committed files."""

from __future__ import annotations

import csv
import gzip
import importlib.util
import io
import math
import statistics
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")


def load_script(path: Path, name: str) -> ModuleType:
    """The script at ``path`` as a module called ``name``, registered in ``sys.modules`` (its
    dataclasses look their module up there)."""
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "agents" / "results"
speed = load_script(ROOT / "benchmarks" / "learner_speed.py", "learner_speed")
tts = load_script(ROOT / "agents" / "time_to_solve.py", "time_to_solve")

LIBRARY_MODULES = {
    "stable_baselines3": "stable_baselines3",
    "sb3_contrib": "sb3_contrib",
    "sbx-rl": "sbx",
}


def _needs(learner: object) -> None:
    pytest.importorskip(LIBRARY_MODULES[learner.library])  # type: ignore[attr-defined]


# ---- the benchmark ----


def test_quick_table_shape_and_rates(tmp_path: Path) -> None:
    """The quick run's table: a header, a rule and one row per learner measured, each with
    one finite positive rate per round, the baseline's ratio exactly 1."""
    out = tmp_path / "speed.md"
    chosen = ["SB3 PPO, DummyVecEnv", "SB3 SAC"]
    rates = speed.main(["--quick", "--out", str(out), *(f"--learner={c}" for c in chosen)])
    assert list(rates) == [speed.BASELINE, *chosen]
    for label, rounds in rates.items():
        assert len(rounds) == 1, label
        for got in rounds:
            assert math.isfinite(got["rate"]) and got["rate"] > 0, (label, got)
            assert got["steps"] >= speed.QUICK_STEPS, (label, got)
            assert got["rate"] == pytest.approx(got["steps"] / got["wall_s"], rel=1e-12)
    text = out.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ")]
    header, body = rows[0], rows[1:]
    assert header.startswith("| learner | round 0 steps/s | round 0 / SB3 PPO native")
    assert [r.split(" | ")[0].lstrip("| ") for r in body] == [speed.BASELINE, *chosen]
    for row in body:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert len(cells) == len(header.strip("|").split("|"))
        assert float(cells[1].replace(",", "")) > 0
    assert [c.strip() for c in body[0].strip("|").split("|")][2] == "1.000"
    assert "Versions: python" in text and "torch 2." in text


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(SystemExit):
        speed.main(["--steps", "0"])
    with pytest.raises(SystemExit):
        speed.main(["--rounds", "0"])
    with pytest.raises(SystemExit):
        speed.main(["--learner", "no such learner"])


def test_off_policy_keeps_the_files_gradient_steps_per_env_step() -> None:
    """The off-policy learners run on more sub-envs than ``sac_effort.yml`` names: the gradient
    steps per env step must stay the file's (2 every 4 env steps there)."""
    entry = speed.preprocess(speed.read_hyperparams(speed.OFF_POLICY_FILE, speed.ENV_ID))
    ratio = entry.algo_kwargs["gradient_steps"] / entry.algo_kwargs["train_freq"]
    sac = next(lr for lr in speed.LEARNERS if lr.label == "SB3 SAC")
    _, kwargs = speed.hyperparams(sac, quick=False)
    assert kwargs["n_envs"] == speed.OFF_POLICY_ENVS
    assert kwargs["gradient_steps"] / (kwargs["train_freq"] * kwargs["n_envs"]) == ratio


@pytest.mark.parametrize("learner", speed.LEARNERS, ids=lambda lr: lr.label)
def test_each_learner_trains_on_the_env(learner: object) -> None:
    """A few hundred env steps of each learner on the configuration's env (quick sizes): the
    steps are taken and the deterministic action on a fixed observation moves (the networks
    were updated)."""
    _needs(learner)
    import torch

    torch.set_num_threads(1)
    model = speed.build(learner, quick=True)
    obs = np.linspace(-1.0, 1.0, model.observation_space.shape[0], dtype=np.float32)
    before, _ = model.predict(obs, deterministic=True)
    model.learn(300, progress_bar=False)
    after, _ = model.predict(obs, deterministic=True)
    assert model.num_timesteps >= 300
    assert np.all(np.isfinite(after))
    assert not np.array_equal(before, after), "training left the policy unchanged"
    model.get_env().close()


# ---- time to solve, recomputed by a literal reading of the curves ----


def _literal_curves() -> dict[str, list[list[dict[str, str]]]]:
    """Each run's rows, its stages in order (``0-learning_curve.csv``, ..., then
    ``learning_curve.csv``), steps and seconds counted on from the previous stage's last row."""
    out: dict[str, list[list[dict[str, str]]]] = {}
    for last in sorted(RESULTS.glob("*/seed*/learning_curve.csv")):
        earlier = sorted(last.parent.glob("[0-9]-learning_curve.csv"))
        rows: list[dict[str, str]] = []
        steps, seconds = 0, 0.0
        for path in [*earlier, last]:
            lines = path.read_text().splitlines()
            names = lines[0].split(",")
            stage = [dict(zip(names, line.split(","), strict=True)) for line in lines[1:] if line]
            for row in stage:
                row["timesteps"] = str(steps + int(row["timesteps"]))
                if "time_s" in row:
                    row["time_s"] = str(seconds + float(row["time_s"]))
            rows += stage
            steps = int(rows[-1]["timesteps"])
            seconds = float(rows[-1].get("time_s", "0"))
        out.setdefault(last.parent.parent.name, []).append(rows)
    return out


def _first(rows: list[dict[str, str]], ok: object) -> dict[str, str] | None:
    for row in rows:
        if ok(row):  # type: ignore[operator]
            return row
    return None


def _md_rows(text: str, first_cell: str) -> dict[str, list[str]]:
    """The rows of the table of ``text`` whose header starts with ``first_cell``, by label."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(f"| {first_cell} |"))
    out = {}
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        out[cells[0]] = cells
    return out


def test_committed_page_is_current() -> None:
    assert tts.main(["--check"]) == 0


def test_a_run_s_stages_make_one_curve_on_from_each_other(tmp_path: Path) -> None:
    head = "timesteps,time_s,success,target_A"
    (tmp_path / "0-learning_curve.csv").write_text(f"{head}\n100,10.0,0.5,0.1\n200,21.5,0.9,0.2\n")
    (tmp_path / "learning_curve.csv").write_text(f"{head}\n100,12.0,0.96,0.97\n")
    rows = tts.run_curve(tmp_path)
    assert [r["timesteps"] for r in rows] == ["100", "200", "300"]
    assert [float(r["time_s"]) for r in rows] == [10.0, 21.5, 33.5]
    run = tts.run_of("x", tmp_path)
    assert run.settled == run.solved == tts.Crossing(300, 33.5)


def test_time_to_solve_recomputed_from_the_curves() -> None:
    table = _md_rows((RESULTS / "time_to_solve.md").read_text(), "configuration")
    curves = _literal_curves()
    assert curves, "no committed learning curves"
    for label, runs in curves.items():
        settled = [_first(r, lambda row: float(row["success"]) >= 0.95) for r in runs]
        whole = [
            _first(
                r,
                lambda row: all(
                    float(v) >= 0.95 for k, v in row.items() if k.startswith("target_")
                ),
            )
            for r in runs
        ]
        cells = table[label]
        assert cells[1] == str(len(runs))
        for offset, hits in ((3, settled), (6, whole)):
            got = [h for h in hits if h is not None]
            assert cells[offset] == f"{len(got)}/{len(runs)}", label
            if not got:
                assert cells[offset + 1] == cells[offset + 2] == "not reached"
                continue
            steps = [int(h["timesteps"]) for h in got]
            minutes = [float(h["time_s"]) / 60 for h in got]
            assert cells[offset + 1].split(" ")[0] == f"{statistics.median(steps):,.0f}"
            assert cells[offset + 2].split(" ")[0] == f"{statistics.median(minutes):.1f}"
            if min(steps) != max(steps):
                assert cells[offset + 1].endswith(f"({min(steps):,}–{max(steps):,})")


# ---- the law against the bound, recomputed from the test rows ----


def _literal_multiples(folder: Path) -> dict[tuple[str, str], float]:
    """max settling time / t_bb per (id, seed), read from the rows as committed."""
    if (folder / "eval_test.csv").is_file():
        rows = list(csv.DictReader(open(folder / "eval_test.csv", newline="")))
        bound = {(r["env_id"], r["seed"]): float(r["t_bb"]) for r in rows}
    else:
        text = gzip.decompress((folder / "eval_test.csv.gz").read_bytes()).decode()
        rows = list(csv.DictReader(io.StringIO(text)))
        with open(RESULTS / "episodes.csv", newline="") as f:
            bound = {(r["env_id"], r["seed"]): float(r["t_bb"]) for r in csv.DictReader(f)}
    out = {}
    for r in rows:
        t = max(
            float(r["settling_time_q1"]), float(r["settling_time_q2"]), float(r["settling_time_q3"])
        )
        out[(r["env_id"], r["seed"])] = t / bound[(r["env_id"], r["seed"])]
    return out


def test_law_against_the_bound_recomputed() -> None:
    """Quantiles (numpy), IQM (scipy's trim_mean, as rliable) and shares of the law's page
    table, from the rows."""
    from scipy.stats import trim_mean

    table = _md_rows((RESULTS / "time_to_solve.md").read_text(), "id")
    law = _literal_multiples(RESULTS / "law-braking")
    groups: dict[str, list[float]] = {"all ids": list(law.values())}
    for (env_id, _), m in law.items():
        groups.setdefault(env_id, []).append(m)
    assert set(table) == set(groups)
    for env_id, xs in groups.items():
        cells = table[env_id]
        assert cells[1] == str(len(xs))
        quantiles = np.quantile(xs, [0.05, 0.25, 0.5, 0.75, 0.95])
        assert cells[2:7] == [f"{q:.2f}" for q in quantiles], env_id
        assert cells[7] == f"{trim_mean(xs, 0.25):.2f}", env_id
        shares = [np.mean(np.asarray(xs) <= w) for w in (1.1, 1.25, 1.5)]
        assert cells[8:11] == [f"{s:.0%}" for s in shares], env_id


def test_residuals_paired_with_the_law() -> None:
    table = _md_rows((RESULTS / "time_to_solve.md").read_text(), "policy")
    law = _literal_multiples(RESULTS / "law-braking")
    labels = sorted({p.parent.name for p in RESULTS.glob("ppo-braking*/seed*")})
    assert sorted(table) == labels
    for label in labels:
        ratios = []
        for folder in sorted(RESULTS.glob(f"{label}/seed*")):
            for key, m in _literal_multiples(folder).items():
                ratios.append(m / law[key])
        cells = table[label]
        assert cells[2] == str(len(ratios))
        assert cells[4] == f"{np.median(ratios):.3f}"
        assert cells[5] == f"{np.mean(np.asarray(ratios) < 1):.0%}"
        assert cells[6] == f"{np.mean(np.asarray(ratios) > 1):.0%}"
