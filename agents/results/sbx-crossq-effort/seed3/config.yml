algo: sbx-crossq
env_id: PrismaticArm-RandomIC3-v0
seed: 3
n_timesteps: 2000000
env_kwargs:
  action_mode: effort
  max_episode_steps: 300
trained_agent: null
hyperparams:
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 16
  normalize: dict(norm_obs=True, norm_reward=False)
  env_wrapper:
  - agents.wrappers.PrecisionBonus:
      weight: 1.0
  - agents.wrappers.EffortRatePenalty:
      weight: 0.1
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  - agents.wrappers.LastAction
  learning_rate: 0.001
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  target_entropy: -6.0
  policy_kwargs: dict(net_arch=[256, 256])
hyperparams_file: agents/hyperparams/sbx-crossq_effort.yml
eval:
  freq: 250000
  split: validation
  ids:
  - PrismaticArm-IC3-0.00-v0
  - PrismaticArm-IC3-0.05-v0
  - PrismaticArm-IC3-0.10-v0
  - PrismaticArm-IC3-0.15-v0
  episodes_per_id: 100
  max_episode_steps: null
command: python agents/train.py --algo sbx-crossq --env PrismaticArm-RandomIC3-v0
  --seed 3 --conf-file agents/hyperparams/sbx-crossq_effort.yml --eval-freq 250000
  --eval-episodes 100 --save-freq 0 --no-progress --out runs/sweeps/sbx-crossq-effort/runs/sbx-crossq_PrismaticArm-RandomIC3-v0_3_hp0/stage0
  -n 2000000 --env-kwargs 'action_mode:'"'"'effort'"'"'' max_episode_steps:300
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: 2f839a7f276c34a7fdee0a5318a0102c51865d74
  sbx: 0.28.0
  jax: 0.10.2
wall_time_s: 2461.8
steps_per_s: 812.4
