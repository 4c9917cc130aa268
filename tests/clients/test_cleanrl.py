"""The CleanRL-style PPO of ``cleanrl_ppo.py`` on ``gym.make_vec`` (the native vector env, with
Gymnasium's RecordEpisodeStatistics, ClipAction, NormalizeObservation and NormalizeReward)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from conftest import require

require("torch")
import cleanrl_ppo  # noqa: E402


def test_cleanrl_style_ppo_trains_and_episodes_end_as_the_env_reports() -> None:
    log = cleanrl_ppo.main(cleanrl_ppo.Args(total_timesteps=1024))
    assert len(log["loss"]) == 2 * 2 * 4  # iterations x epochs x minibatches
    assert np.all(np.isfinite(log["loss"])) and np.all(np.isfinite(log["raw_reward"]))
    # Gymnasium's RecordEpisodeStatistics and the env's own metrics saw the same episodes.
    assert len(log["episode_l"]) >= 8
    np.testing.assert_array_equal(log["episode_l"], log["metrics_length"])
    np.testing.assert_allclose(log["episode_r"], log["metrics_return"], rtol=1e-6, atol=1e-9)
    assert max(log["episode_l"]) <= cleanrl_ppo.Args().max_episode_steps


def test_the_script_runs_from_the_command_line() -> None:
    script = Path(cleanrl_ppo.__file__)
    proc = subprocess.run(
        [sys.executable, str(script), "--total-timesteps", "256", "--num-envs", "4"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "episodes, mean length" in proc.stdout
