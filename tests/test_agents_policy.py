"""agents.policy and the committed policies: a model, its statistics and its config; only the data
the report uses; and the scripts' user errors, each one line on stderr and exit status 2."""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")

from agents import common, evaluate, report, sweep, train  # noqa: E402
from agents.policy import TrainedPolicy, load_policy  # noqa: E402
from agents.wrappers import Feature  # noqa: E402
from prismatic_arm.vector import make_vec  # noqa: E402

torch.set_num_threads(1)

POLICIES = sorted(p for p in (ROOT / "agents" / "policies").glob("*") if p.is_dir())
#: The policies the README's argument needs: RL from scratch in effort mode, the best residual
#: on the braking law and its predecessor, the best SAC, the gain-scheduled residual.
REPORTED = {"ppo-braking", "ppo-braking2", "ppo-effort4", "ppo-scheduled3", "sac-scheduled3"}
#: agents/ stays small: the committed policies and the per-episode results, in bytes.
AGENTS_BUDGET = 6_000_000


def _tracked(folder: str) -> list[Path]:
    out = subprocess.run(
        ["git", "ls-files", "-z", folder], cwd=ROOT, capture_output=True, check=True
    ).stdout
    return [ROOT / p for p in out.decode().split("\0") if p and (ROOT / p).is_file()]


# ---- The committed policies ----


def test_the_committed_policies_are_the_reported_ones_each_with_its_test_rows_once() -> None:
    assert {p.name for p in POLICIES} == REPORTED
    for p in POLICIES:
        cfg = common.load_config(p)
        assert cfg["env_id"] == "PrismaticArm-RandomIC3-v0", p
        assert (p / "model.zip").stat().st_size < 4_000_000  # SAC's 256x256 nets: 3.2 MB
        assert not list(p.glob("eval_*")), p  # the test rows live in results/ only
        assert (report.RESULTS / p.name / f"seed{cfg['seed']}" / report.EVAL_FILE).is_file()


def test_agents_is_small_and_holds_no_file_twice() -> None:
    files = _tracked("agents")
    if not files:
        pytest.skip("not a git checkout")
    assert sum(f.stat().st_size for f in files) < AGENTS_BUDGET
    seen: dict[str, Path] = {}
    for f in files:
        if f.stat().st_size < 1000:  # an empty __init__.py or a one-line config may repeat
            continue
        digest = hashlib.sha256(f.read_bytes()).hexdigest()
        assert digest not in seen, (f, seen.get(digest))
        seen[digest] = f


@pytest.mark.parametrize("path", POLICIES, ids=[p.name for p in POLICIES])
def test_a_committed_policy_is_its_model_statistics_and_config(path: Path) -> None:
    policy = load_policy(path)
    assert policy.vec_normalize is not None and not policy.vec_normalize.training
    env = policy.wrap_env(make_vec("PrismaticArm-IC3-0.05-v0", 2, **policy.env_kwargs))
    obs, _ = env.reset(seed=[0, 1])
    # The wrapped env's observation is the network's input before the saved statistics.
    assert obs.shape[1:] == policy.model.observation_space.shape
    x = policy.normalize(obs)
    np.testing.assert_array_equal(x, policy.vec_normalize.normalize_obs(obs).astype(np.float32))
    assert not np.allclose(x, obs)
    action, _ = policy.predict(obs)
    assert action.shape == (2, *policy.model.action_space.shape)
    env.step(action)  # the stack's action features take the network's action
    assert all(isinstance(f, Feature) for f in _features(env))


def _features(env: Any) -> list[Any]:
    out = []
    while isinstance(env, Feature):
        out.append(env)
        env = env.env
    return out


def test_a_policy_without_statistics_passes_observations_unchanged() -> None:
    policy = load_policy(ROOT / "agents" / "policies" / "ppo-braking2")
    raw = TrainedPolicy(policy.model, None, policy.config)
    obs = np.ones((1, policy.model.observation_space.shape[0]), dtype=np.float32)
    np.testing.assert_array_equal(raw.normalize(obs), obs)


# ---- User errors: one line, exit status 2 ----


def _policy_copy(tmp_path: Path, name: str = "ppo-braking2") -> Path:
    src = ROOT / "agents" / "policies" / name
    dest = tmp_path / name
    dest.mkdir()
    for f in src.iterdir():
        dest.joinpath(f.name).write_bytes(f.read_bytes())
    return dest


def _edit_config(folder: Path, old: str, new: str) -> None:
    cfg = folder / "config.yml"
    text = cfg.read_text()
    assert old in text
    cfg.write_text(text.replace(old, new, 1))


CASES = {
    "missing folder": (lambda p: p / "nothing", "no such policy folder"),
    "corrupt model": (
        lambda p: (p.joinpath("model.zip").write_bytes(b"not a zip"), p)[1],
        "model.zip is not a Stable-Baselines3 model",
    ),
    "unknown algo": (
        lambda p: (_edit_config(p, "algo: ppo", "algo: dqn"), p)[1],
        "unknown algo 'dqn'",
    ),
    "bad YAML": (
        lambda p: (p.joinpath("config.yml").write_text("algo: [ppo\n"), p)[1],
        "not valid YAML",
    ),
    "bad env_id": (
        lambda p: (_edit_config(p, "env_id: PrismaticArm-RandomIC3-v0", "env_id: Nope-v0"), p)[1],
        "env_id 'Nope-v0' is not a registered id",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_evaluate_ends_a_user_error_in_one_line_with_status_2(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    make, message = CASES[case]
    folder = make(_policy_copy(tmp_path))
    assert common.run_script(evaluate.main, [str(folder), "--episodes", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert "model.zip.zip" not in err[0]
    # --debug shows the traceback: the error propagates.
    with pytest.raises(common.UserError, match=message.split("'")[0]):
        common.run_script(evaluate.main, [str(folder), "--episodes", "1", "--debug"])


def test_the_other_scripts_end_user_errors_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.yml"
    bad.write_text("PrismaticArm-v0: {n_timesteps: [1\n")
    calls = [
        (train.main, ["--algo", "ppo", "--env", "PrismaticArm-v0", "--conf-file", str(bad)]),
        (train.main, ["--algo", "ppo", "--env", "PrismaticArm-v0", "-c", str(tmp_path / "no")]),
        (sweep.main, [str(bad)]),
        (sweep.main, [str(tmp_path / "missing.yml")]),
        (report.main, ["collect", "x", str(tmp_path / "no-run")]),
        (report.main, ["law", "law-nothing"]),
    ]
    for main, argv in calls:
        assert common.run_script(main, argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "error:" in err[0], (argv, err)


def test_a_script_exits_2_with_one_line_and_shows_the_traceback_with_debug(
    tmp_path: Path,
) -> None:
    script = [sys.executable, str(ROOT / "agents" / "evaluate.py"), str(tmp_path / "none")]
    out = subprocess.run(script, capture_output=True, text=True, cwd=tmp_path)
    lines = [ln for ln in out.stderr.splitlines() if "numba is compiling" not in ln]
    assert out.returncode == 2 and len(lines) == 1 and "no such policy folder" in lines[0]
    out = subprocess.run([*script, "--debug"], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 1 and "Traceback" in out.stderr
