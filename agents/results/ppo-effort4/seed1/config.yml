algo: ppo
env_id: PrismaticArm-RandomIC3-v0
seed: 1
n_timesteps: 3000000
env_kwargs:
  action_mode: effort
  max_episode_steps: 1000
trained_agent: runs/sweeps/ppo-effort4/runs/ppo_PrismaticArm-RandomIC3-v0_1_hp0/stage1/model.zip
hyperparams:
  n_timesteps: 3000000
  policy: MlpPolicy
  n_envs: 128
  normalize: dict(norm_obs=True, norm_reward=True)
  env_wrapper:
  - agents.wrappers.PrecisionBonus:
      weight: 1.0
  - agents.wrappers.EffortRatePenalty:
      weight: 0.1
  - agents.wrappers.PeakOvershootPenalty:
      weight: 1.0
      exceed: 30.0
      allowance: 0.3
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  - agents.wrappers.LastAction
  n_steps: 128
  batch_size: 4096
  n_epochs: 5
  learning_rate: lin_1e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-1.5, net_arch=dict(pi=[128, 128], vf=[128, 128]))
hyperparams_file: agents/hyperparams/ppo_effort4.yml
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
  1 --conf-file agents/hyperparams/ppo_effort4.yml --eval-freq 1000000 --eval-episodes
  100 --save-freq 0 --no-progress --out runs/sweeps/ppo-effort4/runs/ppo_PrismaticArm-RandomIC3-v0_1_hp0/stage2
  -n 3000000 --env-kwargs 'action_mode:'"'"'effort'"'"'' max_episode_steps:1000 --trained-agent
  runs/sweeps/ppo-effort4/runs/ppo_PrismaticArm-RandomIC3-v0_1_hp0/stage1/model.zip
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: b75da0c5ceec83a8d8c8a31f79b675ff642fe1f0
wall_time_s: 150.3
steps_per_s: 19957.1
