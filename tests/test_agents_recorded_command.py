"""The command a run's ``config.yml`` records names no folder of the machine it ran on.

``agents/sweep.py`` hands ``agents/train.py`` absolute ``--conf-file`` and ``--out`` paths (a Ray
trial's working directory is not the repository's); the recorded command names them relative to
the repository root, as it is run from there, so that a committed config holds no absolute path
(``tests/test_docs.py`` checks the committed ones).
"""

from __future__ import annotations

import shutil
import sys
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")

import torch  # noqa: E402

from agents import common, train  # noqa: E402

torch.set_num_threads(1)

#: The committed PPO entry with tiny rollouts: a smoke run of a few seconds.
TINY = ["n_envs:2", "n_steps:64", "batch_size:64", "n_epochs:1"]


def test_a_sweep_like_run_records_a_repository_relative_command() -> None:
    # As agents/sweep.py calls it: absolute paths inside the repository (runs/ is git-ignored).
    conf = ROOT / "agents" / "hyperparams" / "ppo.yml"
    run = ROOT / "runs" / f"test-recorded-command-{uuid.uuid4().hex[:8]}"
    argv = ["--algo", "ppo", "--env", "PrismaticArm-v0", "--seed", "0", "-n", "128"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "0", "--save-freq", "0"]
    argv += ["--no-progress", "-params", *TINY]
    argv += ["--env-kwargs", "action_mode:residual", "max_episode_steps:100"]
    try:
        train.main(argv)
        cfg = common.load_config(run)
    finally:
        shutil.rmtree(run, ignore_errors=True)
    command = cfg["command"]
    assert str(ROOT) not in command
    assert not [t for t in command.split() if t.startswith("/")], command
    assert f"--conf-file agents/hyperparams/ppo.yml --out runs/{run.name} " in command
    assert cfg["hyperparams_file"] == "agents/hyperparams/ppo.yml"
    # Run from the root, the recorded command names the same files.
    args = train.parse_args(command.split()[2:])
    assert (ROOT / args.conf_file).resolve() == conf.resolve()
    assert (ROOT / args.out).resolve() == run.resolve()


def test_every_spelling_of_a_path_option_is_made_relative() -> None:
    conf, model = ROOT / "agents" / "hyperparams" / "sac.yml", ROOT / "runs" / "a" / "model.zip"
    argv = ["--algo", "sac", f"--conf-file={conf}", f"-i{model}", "--tr", str(model)]
    argv += ["-c", str(conf), "--out", "/tmp/elsewhere", "--env-kwargs", "I_C3:0.1"]
    assert train.recorded_command(argv) == (
        "python agents/train.py --algo sac --conf-file=agents/hyperparams/sac.yml "
        "-iruns/a/model.zip --tr runs/a/model.zip -c agents/hyperparams/sac.yml "
        "--out /tmp/elsewhere --env-kwargs I_C3:0.1"  # outside the repository: kept as given
    )
    # Other options and their values are untouched, quoted as the shell needs.
    argv = ["--algo", "ppo", "-params", "actor_init:{'mu_scale': 0.0}"]
    assert train.recorded_command(argv) == (
        "python agents/train.py --algo ppo -params 'actor_init:{'\"'\"'mu_scale'\"'\"': 0.0}'"
    )
