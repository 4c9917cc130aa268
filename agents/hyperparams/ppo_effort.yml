# PPO in effort mode (action_mode:effort: no PD law in the loop, RL from scratch), in
# rl-baselines3-zoo's format (keys: env ids). The network's action is the three efforts; it must
# learn gravity compensation itself. PrecisionBonus rewards resting on the target rather than at
# the band's edge; OvershootPenalty (light) and ErrorFeatures as in ppo.yml.
PrismaticArm-v0: &ppo
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - agents.wrappers.PrecisionBonus:
        weight: 1.0
    - agents.wrappers.OvershootPenalty:
        weight: [0.05, 0.05, 0.1]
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
