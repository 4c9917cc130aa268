# SAC with one gradient step per env step, 256x256 networks, learning rate 3e-4 (SB3's own
# defaults for these, in place of sac.yml's zoo-style 64x64 / 1e-3 / 2 steps per 4): a first
# try at making SAC work, 80k steps; the issue's Optuna tuning is still to be done. Seeds 0 and 1
# ran as this sweep's trials; seed 2 later, alone, as agents/train.py with the trials' command
# (agents/README.md, "Train").
name: sac-larger
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 20000
eval_episodes: 100
grid:
  algo: [sac]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2]
  hyperparams:
    - {learning_rate: 3.0e-4, train_freq: 1, gradient_steps: 1, tau: 0.005, learning_starts: 5000, policy_kwargs: "dict(net_arch=[256, 256])"}
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - {conf: agents/hyperparams/sac.yml, n_timesteps: 80000}
