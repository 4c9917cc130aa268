algo: ppo
env_id: PrismaticArm-RandomIC3-v0
seed: 2
n_timesteps: 150000
env_kwargs:
  action_mode: residual
  residual_scale: 0.35
  max_episode_steps: 500
trained_agent: null
hyperparams:
  n_timesteps: 150000
  policy: MlpPolicy
  n_envs: 16
  normalize: dict(norm_obs=True, norm_reward=True)
  env_wrapper:
  - agents.wrappers.GainActions:
      offset:
      - 0.0
      - 0.0
      - 0.0
      - 0.2
      - 0.2
      - 0.2
      i_c3_schedule:
      - 0.0
      - 1.0
      - 0.0
      - 0.0
      - 1.0
      - 0.0
      i_c3_lighter:
      - 0.6
      - -0.3
      - 0.0
      - 0.8
      - -0.15
      - 0.0
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  - agents.wrappers.ObserveIC3: {}
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 1.0e-05
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-2.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
hyperparams_file: agents/hyperparams/ppo.yml
vec_env: native
eval:
  freq: 10000
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: 'python agents/train.py --algo ppo --env PrismaticArm-RandomIC3-v0 --seed
  2 --conf-file agents/hyperparams/ppo.yml --eval-freq 10000 --eval-episodes
  100 --save-freq 0 --no-progress --out runs/sweeps/ppo-scheduled3/runs/ppo_PrismaticArm-RandomIC3-v0_2_hp0/stage0
  -n 150000 --vec-env native --hyperparams learning_rate:1e-05 ''policy_kwargs:''"''"''dict(log_std_init=-2.0,
  net_arch=dict(pi=[64, 64], vf=[64, 64]))''"''"'''' ''env_wrapper:[{''"''"''agents.wrappers.GainActions''"''"'':
  {''"''"''offset''"''"'': [0.0, 0.0, 0.0, 0.2, 0.2, 0.2], ''"''"''i_c3_schedule''"''"'':
  [0.0, 1.0, 0.0, 0.0, 1.0, 0.0], ''"''"''i_c3_lighter''"''"'': [0.6, -0.3, 0.0, 0.8,
  -0.15, 0.0]}}, {''"''"''agents.wrappers.ErrorFeatures''"''"'': {''"''"''horizon''"''"'':
  0.05}}, {''"''"''agents.wrappers.ObserveIC3''"''"'': {}}]'' --env-kwargs ''action_mode:''"''"''residual''"''"''''
  residual_scale:0.35 max_episode_steps:500'
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: e76b8b2051a350b47351ae91222be1f7e19ac7b4
wall_time_s: 234.3
steps_per_s: 640.2
