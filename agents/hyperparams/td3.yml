# TD3 on the PrismaticArm ids, in rl-baselines3-zoo's format (keys: env ids).
# Env kwargs are given on the command line (--env-kwargs), as in the zoo; the committed policies
# used: action_mode:residual residual_scale:0.35 max_episode_steps:500 (agents/README.md);
# the wrappers are ppo.yml's (gain actions).
PrismaticArm-v0: &td3
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=False)"
  env_wrapper:
    - agents.wrappers.GainActions
    - agents.wrappers.OvershootPenalty:
        weight: [0.2, 0.2, 0.5]
        horizon: 0.05
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
  noise_type: 'normal'
  noise_std: 0.1
  learning_rate: !!float 1e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 4
  gradient_steps: 2
  policy_kwargs: "dict(net_arch=[64, 64])"
PrismaticArm-IC3-0.00-v0: *td3
PrismaticArm-IC3-0.05-v0: *td3
PrismaticArm-IC3-0.10-v0: *td3
PrismaticArm-IC3-0.15-v0: *td3
PrismaticArm-RandomIC3-v0: *td3
