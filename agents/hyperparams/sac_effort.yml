# SAC in effort mode (action_mode:effort: no PD law in the loop, RL from scratch), in
# rl-baselines3-zoo's format (keys: env ids). docs/agents_lessons.md.
PrismaticArm-v0: &sac
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - agents.wrappers.PrecisionBonus:
        weight: 1.0
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
  learning_rate: !!float 1e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 4
  gradient_steps: 2
  target_entropy: -9.0
  policy_kwargs: "dict(net_arch=[128, 128])"
PrismaticArm-IC3-0.00-v0: *sac
PrismaticArm-IC3-0.05-v0: *sac
PrismaticArm-IC3-0.10-v0: *sac
PrismaticArm-IC3-0.15-v0: *sac
PrismaticArm-RandomIC3-v0: *sac
