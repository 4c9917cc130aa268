# PPO on the PrismaticArm ids, in rl-baselines3-zoo's format (keys: env ids), residual mode.
# Env kwargs are given on the command line (--env-kwargs), as in the zoo; the committed policies
# used action_mode:residual residual_scale:0.35 max_episode_steps:500 (agents/README.md).
# env_wrapper: the features (agents.wrappers), innermost first. GainActions makes the network's
# action 6 feedback gains (the residual -kp e - kd de/dt vanishes on the target at rest);
# ErrorFeatures adds log-scaled errors to the observation (the same stack wraps the env the
# policy is evaluated on); OvershootPenalty shapes the training reward only.
PrismaticArm-v0: &ppo
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - agents.wrappers.GainActions
    - agents.wrappers.OvershootPenalty:
        weight: [0.2, 0.2, 0.5]
        horizon: 0.05
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
PrismaticArm-IC3-0.00-v0: *ppo
PrismaticArm-IC3-0.05-v0: *ppo
PrismaticArm-IC3-0.10-v0: *ppo
PrismaticArm-IC3-0.15-v0: *ppo
PrismaticArm-RandomIC3-v0: *ppo
