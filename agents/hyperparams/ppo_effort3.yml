# PPO in effort mode (action_mode:effort: no PD law in the loop, RL from scratch) with large
# batches on the native vector env (128 sub-envs x 128 steps per rollout, minibatches of 4096),
# in rl-baselines3-zoo's format (keys: env ids). EffortRatePenalty charges effort chatter and
# LastAction shows the policy the action that penalty compares with. docs/agents_lessons.md
# (ppo-c-nointegral: this file's entry as run; an integral of the error in the observation,
# tried there too, did not help).
PrismaticArm-v0: &ppo
  n_timesteps: !!float 1e7
  policy: 'MlpPolicy'
  n_envs: 128
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - agents.wrappers.PrecisionBonus:
        weight: 1.0
    - agents.wrappers.EffortRatePenalty:
        weight: 0.1
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
    - agents.wrappers.LastAction
  n_steps: 128
  batch_size: 4096
  n_epochs: 5
  learning_rate: lin_3e-4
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
