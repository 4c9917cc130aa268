"""NativeVecEnv: the native vector env as a Stable-Baselines3 VecEnv.

The reference is SB3's own ``DummyVecEnv`` over ``gymnasium.make`` envs: the adapter must return
what it returns (observations, rewards, dones, terminal observations, time-limit flags), and SB3's
algorithms and wrappers must run on it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor, VecNormalize

from prismatic_arm.env import INFO_KEYS, EpisodeMetrics
from prismatic_arm.sb3 import NativeVecEnv
from prismatic_arm.variants import MAX_EPISODE_STEPS
from prismatic_arm.vector import PrismaticArmVectorEnv


@pytest.fixture(autouse=True)
def _one_torch_thread() -> None:
    torch.set_num_threads(1)


def _dummy(vid: str, n: int, seed: int, **kwargs: Any) -> DummyVecEnv:
    steps = kwargs.pop("max_episode_steps", None)
    env = DummyVecEnv(
        [lambda: EpisodeMetrics(gym.make(vid, max_episode_steps=steps, **kwargs))] * n
    )
    env.seed(seed)
    return env


@pytest.mark.parametrize("vid", ["PrismaticArm-v0", "PrismaticArm-RandomIC3-v0"])
def test_native_vec_env_equals_dummy_vec_env(vid: str) -> None:
    kwargs: dict[str, Any] = {"start": "random", "target": "random", "max_episode_steps": 30}
    mine = NativeVecEnv(vid, num_envs=3, seed=11, **kwargs)
    ref = _dummy(vid, 3, 11, **kwargs)
    assert isinstance(mine, VecEnv)
    assert mine.observation_space == ref.observation_space
    assert mine.action_space == ref.action_space
    np.testing.assert_array_equal(mine.reset(), ref.reset())
    actions = np.random.default_rng(0).uniform(-1, 1, (300, 3, 3)).astype(np.float32)
    ends = truncations = 0
    for a in actions:
        o1, r1, d1, i1 = mine.step(a)
        o2, r2, d2, i2 = ref.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        assert r1.dtype == r2.dtype == np.float32
        np.testing.assert_array_equal(d1, d2)
        for k in np.flatnonzero(d2):
            np.testing.assert_array_equal(
                i1[k]["terminal_observation"], i2[k]["terminal_observation"]
            )
            assert i1[k]["TimeLimit.truncated"] == i2[k]["TimeLimit.truncated"]
            m1, m2 = i1[k]["episode_metrics"], i2[k]["episode_metrics"]
            assert m1.keys() == m2.keys()
            for key in m2:
                np.testing.assert_array_equal(m1[key], m2[key])
            truncations += int(i2[k]["TimeLimit.truncated"])
        for k in np.flatnonzero(~d2):
            assert "terminal_observation" not in i1[k]
            assert not i1[k].get("TimeLimit.truncated", False)
        ends += int(d2.sum())
    assert ends > 30 and truncations > 0


def test_reset_infos_seeds_and_options() -> None:
    env = NativeVecEnv("PrismaticArm-RandomIC3-v0", num_envs=2, seed=3, max_episode_steps=5)
    obs = env.reset()
    ref = gym.make("PrismaticArm-RandomIC3-v0")
    o, info = ref.reset(seed=4)
    assert tuple(env.reset_infos[0]) == INFO_KEYS == tuple(info)  # the single env's reset info
    np.testing.assert_array_equal(obs[1], o)
    assert env.reset_infos[1]["I_C3"] == info["I_C3"]
    for _ in range(5):
        *_, dones, _ = env.step(np.zeros((2, 3), dtype=np.float32))
    assert dones.all()
    assert env.reset_infos[0]["I_C3"] != 0.0
    state = np.array([0.3, 0.2, 0.05, 0.0, 0.0, 0.0])
    env.set_options({"state": state})
    env.reset()
    np.testing.assert_array_equal(env.get_attr("states")[0], np.stack([state, state]))
    env.set_options([{"state": state}, {}])
    with pytest.raises(ValueError, match="same reset options"):
        env.reset()


def test_get_set_attr_env_method_and_wrapped() -> None:
    env = NativeVecEnv("PrismaticArm-v0", num_envs=3)
    assert env.get_attr("max_episode_steps") == [MAX_EPISODE_STEPS] * 3
    assert env.get_attr("dt", indices=[1]) == [0.01]
    env.set_attr("max_episode_steps", 7)
    assert env.venv.max_episode_steps == 7  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="all at once"):
        env.set_attr("max_episode_steps", 7, indices=[0])
    assert env.env_method("nbytes")[0] == env.venv.nbytes()  # type: ignore[attr-defined]
    assert env.env_is_wrapped(gym.Wrapper) == [False] * 3
    assert env.render_mode is None and env.get_images() == [None] * 3


def test_vector_env_argument_must_autoreset_in_the_same_step() -> None:
    with pytest.raises(ValueError, match="same step"):
        NativeVecEnv(PrismaticArmVectorEnv(2))
    with pytest.raises(ValueError, match="env id"):
        NativeVecEnv(PrismaticArmVectorEnv(2, autoreset_mode="same_step"), num_envs=2)
    with pytest.raises(TypeError):
        NativeVecEnv(3)  # type: ignore[arg-type]
    env = NativeVecEnv(PrismaticArmVectorEnv(2, autoreset_mode="same_step"))
    assert env.reset().shape == (2, 11)


def test_ppo_trains_a_few_hundred_steps_under_vec_normalize_and_vec_monitor() -> None:
    env = VecNormalize(VecMonitor(NativeVecEnv("PrismaticArm-v0", num_envs=4, seed=0)))
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=2, seed=0, verbose=0)
    model.learn(total_timesteps=384)
    assert model.num_timesteps >= 384
    # Random efforts end episodes: VecMonitor saw them through the adapter's dones.
    assert model.ep_info_buffer is not None and len(model.ep_info_buffer) > 0


def test_sac_trains_a_few_hundred_steps_in_residual_mode() -> None:
    env = VecMonitor(
        NativeVecEnv(
            "PrismaticArm-RandomIC3-v0",
            num_envs=2,
            seed=1,
            action_mode="residual",
            max_episode_steps=20,
        )
    )
    model = SAC("MlpPolicy", env, learning_starts=64, batch_size=32, seed=0, verbose=0)
    model.learn(total_timesteps=300)
    assert model.num_timesteps >= 300
    assert model.replay_buffer is not None and model.replay_buffer.size() > 0
    # Truncations reach the replay buffer as time-outs, not terminations.
    assert model.replay_buffer.timeouts.any()
    assert len(model.ep_info_buffer) > 0
