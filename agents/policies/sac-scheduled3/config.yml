algo: sac
env_id: PrismaticArm-RandomIC3-v0
seed: 2
n_timesteps: 30000
env_kwargs:
  action_mode: residual
  residual_scale: 0.35
  max_episode_steps: 500
trained_agent: null
hyperparams:
  n_timesteps: 30000
  policy: MlpPolicy
  normalize: dict(norm_obs=True, norm_reward=False)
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
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: dict(net_arch=[64, 64])
  actor_lr_scale: 0.003
  target_entropy: -6.0
  ent_coef: auto_0.01
  actor_init:
    mu_scale: 0.0
    log_std: -2.3
hyperparams_file: agents/hyperparams/sac.yml
vec_env: dummy
eval:
  freq: 2500
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: 'python agents/train.py --algo sac --env PrismaticArm-RandomIC3-v0 --seed
  2 --conf-file agents/hyperparams/sac.yml --eval-freq 2500 --eval-episodes
  100 --save-freq 0 --no-progress --out runs/sweeps/sac-scheduled3/runs/sac_PrismaticArm-RandomIC3-v0_2_hp0/stage0
  -n 30000 --hyperparams learning_rate:0.0003 actor_lr_scale:0.003 train_freq:1 gradient_steps:1
  tau:0.005 learning_starts:1000 target_entropy:-6.0 ''ent_coef:''"''"''auto_0.01''"''"''''
  ''actor_init:{''"''"''mu_scale''"''"'': 0.0, ''"''"''log_std''"''"'': -2.3}'' ''env_wrapper:[{''"''"''agents.wrappers.GainActions''"''"'':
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
  git_commit: bede24271511e90f64cfe511e8a3c33628038b42
wall_time_s: 551.8
steps_per_s: 54.4
