# A two-trial grid of a few hundred steps per trial, for the tests and CI: PPO, one id, two seeds.
name: smoke
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 256
eval_episodes: 1
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1]
  hyperparams:
    - {n_envs: 2, n_steps: 64, batch_size: 64, n_epochs: 1}
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 100}
stages:
  - {conf: agents/hyperparams/ppo.yml, n_timesteps: 256}
  - {conf: agents/hyperparams/ppo.yml, n_timesteps: 256, hyperparams: {learning_rate: 1.0e-4}}
eval_max_episode_steps: 200
