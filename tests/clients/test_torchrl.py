"""TorchRL: ``GymEnv`` and ``GymWrapper`` on the single env and the native vector env (every
autoreset mode TorchRL accepts), ``check_env_specs``, the info read into the tensordict, and a
short PPO run with TorchRL's collector over the native vector env."""

from __future__ import annotations

import gymnasium as gym
import pytest
from conftest import HORIZON, require
from gymnasium.vector import AutoresetMode

require("torchrl")
import torch  # noqa: E402
from tensordict.nn import NormalParamExtractor, TensorDictModule  # noqa: E402
from torchrl.collectors import Collector  # noqa: E402
from torchrl.envs import GymEnv, GymWrapper, check_env_specs, default_info_dict_reader  # noqa: E402
from torchrl.modules import ProbabilisticActor, TanhNormal, ValueOperator  # noqa: E402
from torchrl.objectives import ClipPPOLoss  # noqa: E402
from torchrl.objectives.value import GAE  # noqa: E402

import prismatic_arm  # noqa: E402, F401
from prismatic_arm.env import INFO_KEYS  # noqa: E402

ID = "PrismaticArm-v0"


def _check_episodes(nxt: object, from_reset: bool = True) -> int:
    """terminated exactly where the env's status says so, truncation only at the horizon,
    finite rewards; returns the number of episode ends. ``from_reset``: the rows start with a
    reset (a collector's later batches continue episodes of the previous one)."""
    td = nxt  # the "next" sub-tensordict of a rollout, (..., T)
    terminated = td["terminated"].squeeze(-1)
    truncated = td["truncated"].squeeze(-1)
    assert torch.equal(terminated, td["status"] != 0)
    assert torch.isfinite(td["reward"]).all()
    reward = td["reward"].squeeze(-1).double()
    terms = ((td["reward_error"] + td["reward_band"]) + td["reward_effort"]) + td["reward_alive"]
    torch.testing.assert_close(reward, terms.double(), rtol=1e-6, atol=1e-6)  # float32 reward
    done = (terminated | truncated).reshape(-1, terminated.shape[-1]).numpy()
    trunc = truncated.reshape(-1, terminated.shape[-1]).numpy()
    for row, row_trunc in zip(done, trunc, strict=True):
        length, whole = 0, from_reset
        for d, t in zip(row, row_trunc, strict=True):
            length += 1
            assert length <= HORIZON
            if t and whole:
                assert length == HORIZON
            if d:
                length, whole = 0, True
    return int(done.sum())


def test_gymenv_single_env_specs_and_info() -> None:
    env = GymEnv(ID, max_episode_steps=HORIZON)
    check_env_specs(env)
    env = env.auto_register_info_dict()  # every info key, read at every step and reset
    check_env_specs(env)
    td = env.rollout(3 * HORIZON, break_when_any_done=False)
    nxt = td["next"]
    assert set(INFO_KEYS) <= set(nxt.keys())
    assert "episode_metrics" not in nxt.keys()  # end-only: TorchRL's reader leaves it out
    assert nxt["status"].dtype == torch.int8 and nxt["efforts"].shape == (3 * HORIZON, 3)
    assert _check_episodes(nxt) >= 2
    env.close()


@pytest.mark.parametrize("mode", ["disabled", "same_step"])
def test_gymwrapper_over_the_native_vector_env(mode: str) -> None:
    venv = gym.make_vec(ID, num_envs=4, autoreset_mode=mode, max_episode_steps=HORIZON)
    env = GymWrapper(venv)
    if mode == "disabled":  # TorchRL's preferred mode: it resets by reset_mask
        env = env.auto_register_info_dict()
    else:  # same-step: TorchRL registers its final-observation reader; add the info reader
        env.set_info_dict_reader(default_info_dict_reader())
    check_env_specs(env)
    td = env.rollout(3 * HORIZON, break_when_any_done=False)
    assert td.shape == (4, 3 * HORIZON)
    assert set(INFO_KEYS) <= set(td["next"].keys())
    assert _check_episodes(td["next"]) >= 4
    env.close()


def test_gymenv_with_num_envs_in_worker_processes() -> None:
    # TorchRL starts Gymnasium's AsyncVectorEnv with spawned workers, which have not imported
    # prismatic_arm: the "prismatic_arm:" prefix imports it there.
    env = GymEnv(f"prismatic_arm:{ID}", num_envs=2, max_episode_steps=HORIZON)
    try:
        check_env_specs(env)
        td = env.rollout(2 * HORIZON + 5, break_when_any_done=False)
        assert td.shape == (2, 2 * HORIZON + 5)
        assert torch.isfinite(td["next", "reward"]).all()
        assert td["next", "done"].sum() >= 2
    finally:
        env.close()


def test_ppo_with_a_collector_over_the_native_vector_env() -> None:
    torch.manual_seed(0)
    venv = gym.make_vec(ID, num_envs=8, autoreset_mode="disabled", max_episode_steps=HORIZON)
    env = GymWrapper(venv).auto_register_info_dict()
    n_obs = venv.single_observation_space.shape[0]
    actor_net = torch.nn.Sequential(
        torch.nn.Linear(n_obs, 32), torch.nn.Tanh(), torch.nn.Linear(32, 6), NormalParamExtractor()
    )
    actor = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"]),
        spec=env.action_spec,
        in_keys=["loc", "scale"],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=True,
    )
    value = ValueOperator(
        torch.nn.Sequential(torch.nn.Linear(n_obs, 32), torch.nn.Tanh(), torch.nn.Linear(32, 1)),
        in_keys=["observation"],
    )
    advantage = GAE(gamma=0.99, lmbda=0.95, value_network=value, average_gae=True)
    loss = ClipPPOLoss(actor, value)
    optim = torch.optim.Adam(loss.parameters(), lr=3e-4)
    before = [p.detach().clone() for p in loss.parameters()]
    collector = Collector(env, actor, frames_per_batch=256, total_frames=512)
    frames = ends = updates = 0
    for batch in collector:
        assert batch.shape == (8, 32)
        ends += _check_episodes(batch["next"], from_reset=False)
        with torch.no_grad():
            advantage(batch)
        for minibatch in batch.reshape(-1).split(64):
            out = loss(minibatch)
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            assert torch.isfinite(total)
            optim.zero_grad()
            total.backward()
            optim.step()
            updates += 1
        frames += batch.numel()
    collector.shutdown()
    assert frames == 512 and updates == 8 and ends >= 8
    assert any(not torch.equal(b, p) for b, p in zip(before, loss.parameters(), strict=True))
    assert venv.autoreset_mode == AutoresetMode.DISABLED
