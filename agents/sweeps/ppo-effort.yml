# PPO in effort mode (no PD law in the loop: RL from scratch; agents/hyperparams/ppo_effort.yml)
# on the native vector env, trained on PrismaticArm-RandomIC3-v0, three seeds.
name: ppo-effort
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 200000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2]
env_kwargs: {action_mode: effort, max_episode_steps: 500}
stages:
  - {conf: agents/hyperparams/ppo_effort.yml, n_timesteps: 1000000}
