algo: td3
env_id: PrismaticArm-v0
seed: 0
n_timesteps: 150000
env_kwargs:
  action_mode: residual
  residual_scale: 0.4
  max_episode_steps: 500
trained_agent: null
hyperparams:
  n_timesteps: 150000.0
  policy: MlpPolicy
  normalize: dict(norm_obs=True, norm_reward=False)
  env_wrapper:
  - agents.wrappers.OvershootPenalty:
      weight:
      - 0.0
      - 0.0
      - 0.05
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  noise_type: normal
  noise_std: 0.1
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 4
  gradient_steps: 2
  policy_kwargs: dict(net_arch=[64, 64])
hyperparams_file: agents/hyperparams/td3.yml
vec_env: dummy
eval:
  freq: 10000
  episodes: 1
  seed: 10000
command: python agents/train.py --algo td3 --env PrismaticArm-v0 --seed 0 --eval-freq
  10000 --eval-episodes 1 --no-progress --out runs/td3/v0 --env-kwargs action_mode:residual
  residual_scale:0.4 max_episode_steps:500
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: baa87882cbc7004553a5ad0733c77977ce6fab18
wall_time_s: 320.0
