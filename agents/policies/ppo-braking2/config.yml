algo: ppo
env_id: PrismaticArm-RandomIC3-v0
seed: 4
n_timesteps: 1000000
env_kwargs:
  action_mode: residual
  residual_scale: 0.35
  max_episode_steps: 500
trained_agent: null
hyperparams:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 128
  normalize: dict(norm_obs=True, norm_reward=True)
  env_wrapper:
  - agents.wrappers.BrakingActions:
      omega:
      - 40.0
      - 45.0
      - 30.0
      zeta:
      - 1.0
      - 1.0
      - 1.4
      fraction:
      - 0.7
      - 0.7
      - 0.7
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  - agents.wrappers.ObserveIC3: {}
  n_steps: 128
  batch_size: 4096
  n_epochs: 5
  learning_rate: 1.0e-05
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-2.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
hyperparams_file: agents/hyperparams/ppo_braking.yml
vec_env: native
eval:
  freq: 200000
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: 'python agents/train.py --algo ppo --env PrismaticArm-RandomIC3-v0 --seed
  4 --conf-file agents/hyperparams/ppo_braking.yml --eval-freq 200000 --eval-episodes
  100 --save-freq 0 --no-progress --out runs/sweeps/ppo-braking2/runs/ppo_PrismaticArm-RandomIC3-v0_4_hp0/stage0
  -n 1000000 --vec-env native --hyperparams learning_rate:1e-05 ''env_wrapper:[{''"''"''agents.wrappers.BrakingActions''"''"'':
  {''"''"''omega''"''"'': [40.0, 45.0, 30.0], ''"''"''zeta''"''"'': [1.0, 1.0, 1.4],
  ''"''"''fraction''"''"'': [0.7, 0.7, 0.7]}}, {''"''"''agents.wrappers.ErrorFeatures''"''"'':
  {''"''"''horizon''"''"'': 0.05}}, {''"''"''agents.wrappers.ObserveIC3''"''"'': {}}]''
  --env-kwargs ''action_mode:''"''"''residual''"''"'''' residual_scale:0.35 max_episode_steps:500'
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: 7d65c57f443521d7ba235a4179e50d5ea8c2c205
wall_time_s: 367.0
steps_per_s: 2725.0
