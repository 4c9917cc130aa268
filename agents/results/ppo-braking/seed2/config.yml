algo: ppo
env_id: PrismaticArm-RandomIC3-v0
seed: 2
n_timesteps: 10000000
env_kwargs:
  action_mode: residual
  residual_scale: 0.35
  max_episode_steps: 500
trained_agent: null
hyperparams:
  n_timesteps: 10000000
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
  - agents.wrappers.OvershootPenalty:
      weight:
      - 0.2
      - 0.2
      - 0.5
      horizon: 0.05
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  - agents.wrappers.ObserveIC3
  n_steps: 128
  batch_size: 4096
  n_epochs: 5
  learning_rate: lin_3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-2.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
hyperparams_file: agents/hyperparams/ppo_braking.yml
vec_env: native
eval:
  freq: 1000000
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: python agents/train.py --algo ppo --env PrismaticArm-RandomIC3-v0 --seed
  2 --conf-file agents/hyperparams/ppo_braking.yml --eval-freq 1000000
  --eval-episodes 100 --save-freq 0 --no-progress --out runs/sweeps/ppo-braking/runs/ppo_PrismaticArm-RandomIC3-v0_2_hp0/stage0
  -n 10000000 --vec-env native --env-kwargs 'action_mode:'"'"'residual'"'"'' residual_scale:0.35
  max_episode_steps:500
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: 41bb7beb4702359c429697e7869e527b3ed7e2b7
wall_time_s: 1670.1
steps_per_s: 5987.7
