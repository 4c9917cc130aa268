# PPO in effort mode (action_mode:effort: no PD law in the loop, RL from scratch), the second
# stage of agents/sweeps/ppo-effort4.yml: ppo_effort3.yml's batches and features, continuing a
# ppo_effort3.yml policy, with agents.wrappers.PeakOvershootPenalty added to the shaping (the
# overshoot criterion of the target, charged on each episode's peak overshoot: 1 per band and 30
# once past 0.3 band, per coordinate) and a lower learning rate. In rl-baselines3-zoo's format
# (keys: env ids); docs/agents_lessons.md.
PrismaticArm-v0: &ppo
  n_timesteps: !!float 4e6
  policy: 'MlpPolicy'
  n_envs: 128
  normalize: "dict(norm_obs=True, norm_reward=True)"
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
  policy_kwargs: "dict(log_std_init=-1.5, net_arch=dict(pi=[128, 128], vf=[128, 128]))"
PrismaticArm-IC3-0.00-v0: *ppo
PrismaticArm-IC3-0.05-v0: *ppo
PrismaticArm-IC3-0.10-v0: *ppo
PrismaticArm-IC3-0.15-v0: *ppo
PrismaticArm-RandomIC3-v0: *ppo
