# sbx's CrossQ (SB3's API on JAX; batch-renormalised critics, no target network) in effort
# mode (action_mode:effort: no PD law in the loop, RL from scratch): ppo_effort3.yml's shaping
# and features, 16 sub-envs of the native vector env and one gradient step per 8 env steps, so
# that a 2-core machine trains millions of steps in a session. In rl-baselines3-zoo's format
# (keys: env ids). docs/agents_lessons.md.
PrismaticArm-v0: &crossq
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - agents.wrappers.PrecisionBonus:
        weight: 1.0
    - agents.wrappers.EffortRatePenalty:
        weight: 0.1
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
    - agents.wrappers.LastAction
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  target_entropy: -6.0
  policy_kwargs: "dict(net_arch=[256, 256])"
PrismaticArm-IC3-0.00-v0: *crossq
PrismaticArm-IC3-0.05-v0: *crossq
PrismaticArm-IC3-0.10-v0: *crossq
PrismaticArm-IC3-0.15-v0: *crossq
PrismaticArm-RandomIC3-v0: *crossq
