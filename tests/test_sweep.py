"""agents/sweep.py: a two-trial grid of a few hundred steps per trial on a local Ray, its results
table, and a resume that continues rather than restarts."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")
pytest.importorskip("ray.tune")

from agents import sweep  # noqa: E402

SMOKE = ROOT / "agents" / "sweeps" / "smoke.yml"


@pytest.fixture(scope="module")
def local_ray():  # type: ignore[no-untyped-def]
    """One local Ray of 2 CPUs for every sweep of this file (each sweep.main would otherwise
    start and stop its own: several seconds each).

    Its workers run at the driver's priority: Ray starts them at nice 15, and in the suite, with
    the other pytest worker busy on the second core, the trials then waited for it (82 s for
    this file beside one busy process, against 50 s at nice 0 and 41 s alone)."""
    import ray

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("RAY_worker_niceness", "0")  # read by the raylet that ray.init starts
        ray.init(num_cpus=2, include_dashboard=False, runtime_env=sweep.runtime_env())
    yield
    ray.shutdown()


@pytest.mark.parametrize("path", sorted((ROOT / "agents" / "sweeps").glob("*.yml")))
def test_committed_sweep_files_are_valid(path: Path) -> None:
    spec = sweep.load_sweep(path)
    for algo in spec["grid"]["algo"]:
        for stage in spec["stages"]:
            assert (
                Path(str(stage["conf"]).format(algo=algo)).exists()
                or (ROOT / str(stage["conf"]).format(algo=algo)).exists()
            )


def test_bad_sweep_files_are_refused(tmp_path: Path) -> None:
    spec = yaml.safe_load(SMOKE.read_text())
    for broken in ({**spec, "grid": {"algo": ["ppo"]}}, {**spec, "stages": []}, {**spec, "x": 1}):
        path = tmp_path / "bad.yml"
        path.write_text(yaml.safe_dump(broken))
        with pytest.raises(ValueError):
            sweep.load_sweep(path)


def test_a_later_stage_continues_the_final_model_or_the_best_checkpoint(tmp_path: Path) -> None:
    spec = yaml.safe_load(SMOKE.read_text())
    spec["stages"] = [spec["stages"][0], dict(spec["stages"][0]), dict(spec["stages"][0])]
    spec["stages"][2]["start"] = "best"
    path = tmp_path / "two.yml"
    path.write_text(yaml.safe_dump(spec))
    spec = sweep.load_sweep(path)
    config = {"algo": "ppo", "env": spec["grid"]["env"][0], "seed": 0, "hp_index": 0}
    starts = [
        sweep.stage_argv(spec, config, k, tmp_path / f"stage{k}", tmp_path / f"stage{k - 1}")
        for k in (1, 2)
    ]
    assert [a[a.index("--trained-agent") + 1] for a in starts] == [
        str(tmp_path / "stage0" / "model.zip"),
        str(tmp_path / "stage1" / "best_model.zip"),
    ]
    spec["stages"][2]["start"] = "first"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(ValueError, match="start is one of"):
        sweep.load_sweep(path)


def test_an_interrupted_sweep_resumes_from_its_checkpoints_then_reruns_nothing(
    tmp_path: Path, local_ray
) -> None:
    """One two-trial sweep through its life: stopped by an error after stage 0, resumed (each
    trial continues at stage 1 from its checkpoint), its table written; resumed once more when
    finished, it reruns nothing. (One sweep for all of it: each costs its trials' processes.)"""
    # Stage 1's hyperparameter file is missing: both trials stop with an error after stage 0.
    spec = yaml.safe_load(SMOKE.read_text())
    spec["storage"] = str(tmp_path / "sweeps")
    spec["name"] = "interrupted"
    conf = tmp_path / "stage1.yml"
    spec["stages"][1]["conf"] = str(conf)
    path = tmp_path / "interrupted.yml"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(SystemExit, match="errored"):
        sweep.main([str(path), "--num-cpus", "2"])
    experiment = tmp_path / "sweeps" / "interrupted"
    stage0 = sorted(experiment.glob("runs/*/stage0/model.zip"))
    assert len(stage0) == 2 and not list(experiment.glob("runs/*/stage1/model.zip"))
    before = [p.stat().st_mtime_ns for p in stage0]
    # With the file in place, --resume continues each trial at stage 1, not from scratch.
    conf.write_text((ROOT / "agents" / "hyperparams" / "ppo.yml").read_text())
    assert sweep.main([str(path), "--num-cpus", "2", "--resume"]) == experiment
    assert [p.stat().st_mtime_ns for p in stage0] == before
    with open(experiment / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["seed"], r["status"]) for r in rows] == [("0", "done"), ("1", "done")]
    for r in rows:
        assert 0.0 <= float(r["success"]) <= 1.0 and float(r["timesteps"]) == 256
        run = Path(r["run"])
        assert run.name == "stage1" and (run / "model.zip").is_file()
        assert (run.parent / "stage0" / "model.zip").is_file()
    assert "| ppo |" in (experiment / "results.md").read_text()
    # Resuming a finished sweep reruns nothing: the trials keep their results.
    done = {p: p.stat().st_mtime_ns for p in experiment.glob("runs/*/stage1/model.zip")}
    sweep.main([str(path), "--num-cpus", "2", "--resume"])
    assert {p: p.stat().st_mtime_ns for p in experiment.glob("runs/*/stage1/model.zip")} == done


def test_a_sweep_starts_its_own_ray_only_when_none_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    """The test above runs on one Ray (the fixture); from the command line, sweep.main starts a
    local Ray itself, with the runtime environment that lets the trials import agents/."""
    import ray

    calls: list[dict] = []

    class Started(Exception):
        pass

    def fake_init(**kwargs):  # type: ignore[no-untyped-def]
        calls.append(kwargs)
        raise Started

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", fake_init)
    with pytest.raises(Started):
        sweep.main([str(SMOKE), "--num-cpus", "2"])
    assert calls == [
        {"num_cpus": 2, "include_dashboard": False, "runtime_env": sweep.runtime_env()}
    ]
    assert str(ROOT) in calls[0]["runtime_env"]["env_vars"]["PYTHONPATH"]
    with pytest.raises(Started):
        sweep.main([str(SMOKE), "--address", "auto"])
    assert calls[1] == {"address": "auto", "runtime_env": sweep.runtime_env()}
