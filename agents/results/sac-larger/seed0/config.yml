algo: sac
env_id: PrismaticArm-RandomIC3-v0
seed: 0
n_timesteps: 80000
env_kwargs:
  action_mode: residual
  residual_scale: 0.35
  max_episode_steps: 500
trained_agent: null
hyperparams:
  n_timesteps: 80000
  policy: MlpPolicy
  normalize: dict(norm_obs=True, norm_reward=False)
  env_wrapper:
  - agents.wrappers.GainActions
  - agents.wrappers.OvershootPenalty:
      weight:
      - 0.2
      - 0.2
      - 0.5
      horizon: 0.05
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[256, 256])
hyperparams_file: agents/hyperparams/sac.yml
vec_env: dummy
eval:
  freq: 20000
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: python agents/train.py --algo sac --env PrismaticArm-RandomIC3-v0 --seed
  0 --conf-file agents/hyperparams/sac.yml --eval-freq 20000 --eval-episodes
  100 --save-freq 0 --no-progress --out runs/sweeps/sac-larger/runs/sac_PrismaticArm-RandomIC3-v0_0_hp0/stage0
  -n 80000 --hyperparams learning_rate:0.0003 train_freq:1 gradient_steps:1 tau:0.005
  learning_starts:5000 'policy_kwargs:'"'"'dict(net_arch=[256, 256])'"'"'' --env-kwargs
  'action_mode:'"'"'residual'"'"'' residual_scale:0.35 max_episode_steps:500
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: f86d134b676084d24dba66d498a4af471094a60f
wall_time_s: 1132.1
steps_per_s: 70.7
