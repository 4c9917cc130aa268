"""Tianshou: SAC with its off-policy trainer on ``gym.make`` envs in each of its vector envs
(``DummyVectorEnv``, ``SubprocVectorEnv``, ``ShmemVectorEnv``). Its trainer stops with
``MalformedBufferError`` on any NaN or missing value in the replay buffer, the infos included."""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterator

import gymnasium as gym
import numpy as np
import pytest
from conftest import HORIZON, require

require("tianshou")
import torch  # noqa: E402
from tianshou.algorithm.modelfree.sac import SAC, SACPolicy  # noqa: E402
from tianshou.algorithm.optim import AdamOptimizerFactory  # noqa: E402
from tianshou.data import Collector, VectorReplayBuffer  # noqa: E402
from tianshou.env import DummyVectorEnv, ShmemVectorEnv, SubprocVectorEnv  # noqa: E402
from tianshou.trainer import OffPolicyTrainerParams  # noqa: E402
from tianshou.utils.net.common import Net  # noqa: E402
from tianshou.utils.net.continuous import (  # noqa: E402
    ContinuousActorProbabilistic,
    ContinuousCritic,
)

import prismatic_arm  # noqa: E402, F401
from prismatic_arm.env import INFO_KEYS  # noqa: E402

# Worker processes (Subproc, Shmem) import prismatic_arm through the id's prefix.
ID = "prismatic_arm:PrismaticArm-v0"
N_ENVS = 2
STEPS = 400


def _make() -> gym.Env:
    return gym.make(ID, max_episode_steps=HORIZON)


@pytest.fixture
def platform_start_method() -> Iterator[None]:
    """The platform's default start method for Tianshou's worker processes, as a Tianshou user
    has it: importing torchrl (tests/clients/test_torchrl.py, in the same pytest process) sets
    the process's default to spawn, and each spawned worker then imported Tianshou and compiled
    its numba functions again (20-23 s a test in the suite, against 2 s). Spawned workers of
    the env are tested in tests/test_env.py."""
    before = multiprocessing.get_start_method(allow_none=True)
    multiprocessing.set_start_method(None, force=True)
    try:
        yield
    finally:
        multiprocessing.set_start_method(before, force=True)


@pytest.mark.parametrize("venv_cls", [DummyVectorEnv, SubprocVectorEnv, ShmemVectorEnv])
@pytest.mark.usefixtures("platform_start_method")
def test_sac_trains_on_tianshous_vector_envs(venv_cls: type) -> None:
    torch.manual_seed(0)
    train_envs = venv_cls([_make for _ in range(N_ENVS)])
    test_envs = venv_cls([_make for _ in range(N_ENVS)])
    train_envs.seed(0)
    test_envs.seed(100)
    env = _make()
    obs_shape = env.observation_space.shape
    act_shape = env.action_space.shape
    actor = ContinuousActorProbabilistic(
        preprocess_net=Net(state_shape=obs_shape, hidden_sizes=(32,)),
        action_shape=act_shape,
        unbounded=True,
        conditioned_sigma=True,
    )
    critics = [
        ContinuousCritic(
            preprocess_net=Net(
                state_shape=obs_shape, action_shape=act_shape, hidden_sizes=(32,), concat=True
            )
        )
        for _ in range(2)
    ]
    policy = SACPolicy(actor=actor, action_space=env.action_space)
    algorithm = SAC(
        policy=policy,
        policy_optim=AdamOptimizerFactory(lr=1e-3),
        critic=critics[0],
        critic_optim=AdamOptimizerFactory(lr=1e-3),
        critic2=critics[1],
        critic2_optim=AdamOptimizerFactory(lr=1e-3),
    )
    buffer = VectorReplayBuffer(STEPS, N_ENVS)
    train_collector = Collector(algorithm, train_envs, buffer, exploration_noise=True)
    test_collector = Collector(algorithm, test_envs)
    train_collector.reset()
    train_collector.collect(n_step=64, random=True)
    before = [p.detach().clone() for p in actor.parameters()]
    result = algorithm.run_training(
        OffPolicyTrainerParams(
            training_collector=train_collector,
            test_collector=test_collector,
            max_epochs=2,
            epoch_num_steps=(STEPS - 64) // 2,
            collection_step_num_env_steps=8,
            test_step_num_episodes=N_ENVS,
            batch_size=32,
            update_step_num_gradient_steps_per_sample=0.25,
            show_progress=False,
            verbose=False,
        )
    )
    try:
        assert result.train_step >= STEPS - 64 and result.update_step > 0
        assert any(not torch.equal(b, a) for b, a in zip(before, actor.parameters(), strict=True))
        # The buffer: finite rewards, every info key on every row, episodes ended as the env
        # reported (terminated exactly where its status code is not ok).
        data = buffer[np.arange(len(buffer))]
        assert len(buffer) == STEPS and not buffer.hasnull()
        assert np.all(np.isfinite(data.rew))
        assert set(INFO_KEYS) <= set(data.info.keys())
        np.testing.assert_array_equal(data.terminated, data.info["status"] != 0)
        assert data.terminated.any()
        ends = data.terminated | data.truncated
        # The end-only episode_metrics: the env adds them where it terminates an episode (a
        # truncation is the TimeLimit's, which the env cannot see: there they need the
        # EpisodeMetrics wrapper), zero-filled by Tianshou on every other row.
        lengths = data.info["episode_metrics"]["length"]
        term = data.terminated
        assert np.all(lengths[term] >= 1) and np.all(lengths[~term] == 0)
        assert np.all(lengths[term] <= HORIZON)
        assert int(ends.sum()) >= result.train_episode > 0  # the buffer holds every step
    finally:
        train_envs.close()
        test_envs.close()
