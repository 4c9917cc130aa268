# PPO in effort mode, second design (exploration; agents/README.md "Exploration for effort mode").
PrismaticArm-v0: &ppo
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - agents.wrappers.PrecisionBonus:
        weight: 1.0
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
  n_steps: 512
  batch_size: 512
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, net_arch=dict(pi=[128, 128], vf=[128, 128]))"
PrismaticArm-IC3-0.00-v0: *ppo
PrismaticArm-IC3-0.05-v0: *ppo
PrismaticArm-IC3-0.10-v0: *ppo
PrismaticArm-IC3-0.15-v0: *ppo
PrismaticArm-RandomIC3-v0: *ppo
