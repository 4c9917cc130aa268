"""A single-file PPO in CleanRL's style (``ppo_continuous_action.py``) on ``gym.make_vec``.

Reads top to bottom: arguments, the vector env with Gymnasium's own vector wrappers, the agent,
the rollout and the update. The native vector env autoresets on the next step (Gymnasium's
default): the step after an episode's end returns the reset observation and ignores its action,
so that step is masked out of the loss and the advantage recursion.

    python tests/clients/cleanrl_ppo.py --total-timesteps 2048 --num-envs 8
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.distributions.normal import Normal

import prismatic_arm  # noqa: F401  (registers the ids)


@dataclass
class Args:
    env_id: str = "PrismaticArm-v0"
    total_timesteps: int = 1024
    num_envs: int = 8
    num_steps: int = 64
    max_episode_steps: int = 40
    learning_rate: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    num_minibatches: int = 4
    update_epochs: int = 2
    clip_coef: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    seed: int = 1


def make_env(args: Args) -> gym.vector.VectorEnv:
    envs = gym.make_vec(
        args.env_id, num_envs=args.num_envs, max_episode_steps=args.max_episode_steps
    )
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    envs = gym.wrappers.vector.ClipAction(envs)
    envs = gym.wrappers.vector.NormalizeObservation(envs)
    envs = gym.wrappers.vector.NormalizeReward(envs, gamma=args.gamma)
    return envs


def layer_init(layer: nn.Linear, std: float = np.sqrt(2), bias_const: float = 0.0) -> nn.Linear:
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias_const)
    return layer


class Agent(nn.Module):
    def __init__(self, n_obs: int, n_act: int) -> None:
        super().__init__()
        self.critic = nn.Sequential(
            layer_init(nn.Linear(n_obs, 64)), nn.Tanh(), layer_init(nn.Linear(64, 1), std=1.0)
        )
        self.actor_mean = nn.Sequential(
            layer_init(nn.Linear(n_obs, 64)), nn.Tanh(), layer_init(nn.Linear(64, n_act), 0.01)
        )
        self.actor_logstd = nn.Parameter(torch.zeros(1, n_act))

    def get_value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x)

    def get_action_and_value(
        self, x: torch.Tensor, action: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        mean = self.actor_mean(x)
        probs = Normal(mean, self.actor_logstd.expand_as(mean).exp())
        if action is None:
            action = probs.sample()
        return action, probs.log_prob(action).sum(1), probs.entropy().sum(1), self.critic(x)


def main(args: Args) -> dict[str, list[float]]:
    """Train; returns what happened (episode ends as the env and as Gymnasium's wrapper
    reported them, losses, raw rewards)."""
    torch.manual_seed(args.seed)
    envs = make_env(args)
    n_obs = envs.single_observation_space.shape[0]
    n_act = envs.single_action_space.shape[0]
    agent = Agent(n_obs, n_act)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)
    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    iterations = args.total_timesteps // batch_size

    obs = torch.zeros((args.num_steps, args.num_envs, n_obs))
    actions = torch.zeros((args.num_steps, args.num_envs, n_act))
    logprobs = torch.zeros((args.num_steps, args.num_envs))
    rewards = torch.zeros((args.num_steps, args.num_envs))
    dones = torch.zeros((args.num_steps, args.num_envs))
    valid = torch.zeros((args.num_steps, args.num_envs))  # 0 on next-step reset steps
    values = torch.zeros((args.num_steps, args.num_envs))
    log: dict[str, list[float]] = {
        "episode_l": [],
        "episode_r": [],
        "metrics_length": [],
        "metrics_return": [],
        "loss": [],
        "raw_reward": [],
    }

    next_obs_np, _ = envs.reset(seed=args.seed)
    next_obs = torch.tensor(next_obs_np, dtype=torch.float32)
    next_done = torch.zeros(args.num_envs)
    autoreset = np.zeros(args.num_envs, dtype=bool)
    start = time.time()
    for _ in range(iterations):
        for step in range(args.num_steps):
            obs[step] = next_obs
            dones[step] = next_done
            valid[step] = torch.tensor(~autoreset, dtype=torch.float32)
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs)
                values[step] = value.flatten()
            actions[step] = action
            logprobs[step] = logprob
            next_obs_np, reward, terminations, truncations, infos = envs.step(action.numpy())
            autoreset = np.logical_or(terminations, truncations)
            next_done = torch.tensor(autoreset, dtype=torch.float32)
            rewards[step] = torch.tensor(reward, dtype=torch.float32)
            next_obs = torch.tensor(next_obs_np, dtype=torch.float32)
            log["raw_reward"].extend(infos["reward_error"] + infos["reward_band"])
            if "episode" in infos:
                ended = np.flatnonzero(infos["_episode"])
                log["episode_l"].extend(infos["episode"]["l"][ended].tolist())
                log["episode_r"].extend(infos["episode"]["r"][ended].tolist())
                m = infos["episode_metrics"]
                log["metrics_length"].extend(m["length"][ended].tolist())
                log["metrics_return"].extend(m["return"][ended].tolist())

        with torch.no_grad():
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards)
            lastgaelam = torch.zeros(args.num_envs)
            for t in reversed(range(args.num_steps)):
                if t == args.num_steps - 1:
                    nextnonterminal = 1.0 - next_done
                    nextvalues = next_value
                else:
                    nextnonterminal = 1.0 - dones[t + 1]
                    nextvalues = values[t + 1]
                delta = rewards[t] + args.gamma * nextvalues * nextnonterminal - values[t]
                lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
                lastgaelam = lastgaelam * valid[t]  # a reset step starts the recursion anew
                advantages[t] = lastgaelam
            returns = advantages + values

        b_obs = obs.reshape((-1, n_obs))
        b_actions = actions.reshape((-1, n_act))
        b_logprobs = logprobs.reshape(-1)
        b_advantages = advantages.reshape(-1)
        b_returns = returns.reshape(-1)
        b_valid = valid.reshape(-1)
        b_inds = np.arange(batch_size)
        for _epoch in range(args.update_epochs):
            np.random.default_rng(args.seed + _epoch).shuffle(b_inds)
            for lo in range(0, batch_size, minibatch_size):
                mb = b_inds[lo : lo + minibatch_size]
                w = b_valid[mb]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(
                    b_obs[mb], b_actions[mb]
                )
                ratio = (newlogprob - b_logprobs[mb]).exp()
                mb_adv = b_advantages[mb]
                mb_adv = (mb_adv - mb_adv.mean()) / (mb_adv.std() + 1e-8)
                pg_loss = torch.max(
                    -mb_adv * ratio,
                    -mb_adv * torch.clamp(ratio, 1 - args.clip_coef, 1 + args.clip_coef),
                )
                v_loss = 0.5 * (newvalue.view(-1) - b_returns[mb]) ** 2
                per_sample = pg_loss - args.ent_coef * entropy + args.vf_coef * v_loss
                loss = (per_sample * w).sum() / w.sum().clamp(min=1.0)
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
                log["loss"].append(loss.item())
    envs.close()
    log["seconds"] = [time.time() - start]
    return log


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    for name, default in vars(Args()).items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=type(default), default=default)
    result = main(Args(**vars(parser.parse_args())))
    print(
        f"{len(result['episode_l'])} episodes, mean length {np.mean(result['episode_l']):.1f}, "
        f"last loss {result['loss'][-1]:.4f}, {result['seconds'][0]:.1f} s"
    )
