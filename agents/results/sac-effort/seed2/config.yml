algo: sac
env_id: PrismaticArm-RandomIC3-v0
seed: 2
n_timesteps: 100000
env_kwargs:
  action_mode: effort
  max_episode_steps: 1000
trained_agent: null
hyperparams:
  n_timesteps: 100000
  policy: MlpPolicy
  normalize: dict(norm_obs=True, norm_reward=False)
  env_wrapper:
  - agents.wrappers.PrecisionBonus:
      weight: 1.0
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 4
  gradient_steps: 2
  target_entropy: -9.0
  policy_kwargs: dict(net_arch=[128, 128])
hyperparams_file: agents/hyperparams/sac_effort.yml
vec_env: dummy
eval:
  freq: 25000
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: python agents/train.py --algo sac --env PrismaticArm-RandomIC3-v0 --seed
  2 --conf-file agents/hyperparams/sac_effort.yml --eval-freq 25000 --eval-episodes
  100 --save-freq 0 --no-progress --out runs/sac-effort/seed2 -n 100000 --vec-env
  dummy --env-kwargs action_mode:effort max_episode_steps:1000 -params target_entropy:-9.0
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: 03cb1c6600ed1b9d607c05979d6dac9e8f153fe1
wall_time_s: 725.8
steps_per_s: 137.8
