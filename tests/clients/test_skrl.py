"""skrl: PPO with its ``SequentialTrainer`` on the native vector env, rendering on (not
headless: the trainer renders through ``env.call("render")``), same-step autoreset (skrl records
the step it is given as a transition: a next-step reset step would be recorded as one)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from conftest import HORIZON, require

require("skrl")
import torch  # noqa: E402
from skrl.agents.torch.ppo import PPO, PPO_CFG  # noqa: E402
from skrl.envs.wrappers.torch import wrap_env  # noqa: E402
from skrl.memories.torch import RandomMemory  # noqa: E402
from skrl.models.torch import DeterministicMixin, GaussianMixin, Model  # noqa: E402
from skrl.trainers.torch import SequentialTrainer  # noqa: E402

import prismatic_arm  # noqa: E402, F401

N_ENVS = 4
ROLLOUTS = 32
TIMESTEPS = 4 * ROLLOUTS  # 4 updates, 512 env steps


class Policy(GaussianMixin, Model):
    def __init__(self, observation_space: Any, action_space: Any, device: Any) -> None:
        Model.__init__(
            self, observation_space=observation_space, action_space=action_space, device=device
        )
        GaussianMixin.__init__(self, clip_actions=True)
        self.net = torch.nn.Sequential(
            torch.nn.Linear(self.num_observations, 32),
            torch.nn.Tanh(),
            torch.nn.Linear(32, self.num_actions),
        )
        self.log_std = torch.nn.Parameter(torch.full((self.num_actions,), -1.0))

    def compute(self, inputs: dict[str, Any], role: str = "") -> tuple[Any, dict[str, Any]]:
        return self.net(inputs["observations"]), {"log_std": self.log_std}


class Value(DeterministicMixin, Model):
    def __init__(self, observation_space: Any, action_space: Any, device: Any) -> None:
        Model.__init__(
            self, observation_space=observation_space, action_space=action_space, device=device
        )
        DeterministicMixin.__init__(self)
        self.net = torch.nn.Sequential(
            torch.nn.Linear(self.num_observations, 32), torch.nn.Tanh(), torch.nn.Linear(32, 1)
        )

    def compute(self, inputs: dict[str, Any], role: str = "") -> tuple[Any, dict[str, Any]]:
        return self.net(inputs["observations"]), {}


def test_ppo_with_the_sequential_trainer_rendering() -> None:
    torch.manual_seed(0)
    venv = gym.make_vec(
        "PrismaticArm-v0",
        num_envs=N_ENVS,
        autoreset_mode="same_step",
        max_episode_steps=HORIZON,
        render_mode="rgb_array",
    )
    # Record what the env returns and renders (instrumentation on the instance, not a wrapper).
    flags: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    frames: list[Any] = []
    step, render = venv.step, venv.render

    def recording_step(actions: Any) -> Any:
        out = step(actions)
        flags.append((out[1].copy(), out[2].copy(), out[3].copy()))
        return out

    def recording_render() -> Any:
        frames.append(render())
        return frames[-1]

    venv.step, venv.render = recording_step, recording_render  # type: ignore[method-assign]
    env = wrap_env(venv)
    assert env.num_envs == N_ENVS
    memory = RandomMemory(memory_size=ROLLOUTS, num_envs=env.num_envs, device=env.device)
    models = {
        "policy": Policy(env.observation_space, env.action_space, env.device),
        "value": Value(env.observation_space, env.action_space, env.device),
    }
    before = [p.detach().clone() for p in models["policy"].parameters()]
    cfg = PPO_CFG(rollouts=ROLLOUTS, learning_epochs=2, mini_batches=2, learning_rate=3e-4)
    agent = PPO(
        models=models,
        memory=memory,
        observation_space=env.observation_space,
        action_space=env.action_space,
        device=env.device,
        cfg=cfg,
    )
    trainer = SequentialTrainer(
        env=env,
        agents=agent,
        cfg={
            "timesteps": TIMESTEPS,
            "headless": False,
            "render_interval": 16,
            "disable_progressbar": True,
            "close_environment_at_exit": False,
        },
    )
    trainer.train()
    # Training ran: the policy moved.
    after = list(models["policy"].parameters())
    assert any(not torch.equal(b, a) for b, a in zip(before, after, strict=True))
    # Rendered through env.call("render"): one frame per sub-env, every 16 steps.
    assert len(frames) == TIMESTEPS // 16
    assert all(len(f) == N_ENVS and f[0].dtype == np.uint8 for f in frames)
    # The last rollout in skrl's memory is what the env returned, step for step.
    assert len(flags) == TIMESTEPS
    rewards = np.stack([f[0] for f in flags[-ROLLOUTS:]])
    terminated = np.stack([f[1] for f in flags[-ROLLOUTS:]])
    truncated = np.stack([f[2] for f in flags[-ROLLOUTS:]])
    mem = {n: memory.get_tensor_by_name(n).cpu().numpy() for n in ("rewards", "terminated")}
    assert np.all(np.isfinite(mem["rewards"]))
    np.testing.assert_allclose(mem["rewards"][..., 0], rewards, rtol=1e-6)
    np.testing.assert_array_equal(mem["terminated"][..., 0], terminated)
    mem_trunc = memory.get_tensor_by_name("truncated").cpu().numpy()[..., 0]
    np.testing.assert_array_equal(mem_trunc, truncated)
    all_ends = sum(int((f[1] | f[2]).sum()) for f in flags)
    assert all_ends >= N_ENVS
    venv.close()
