# PPO in residual mode on the braking law (agents.wrappers.BrakingActions: the network's action
# scales each coordinate's omega and zeta around the braking law (law-braking), which its zero output
# is), with ppo_effort3.yml's large batches on the native vector env (128 sub-envs x 128 steps
# per rollout, minibatches of 4096, 5 epochs), ppo.yml's overshoot penalty, the error features
# and the episode's I_C3 observed; initial log-std -2. In rl-baselines3-zoo's format (keys: env
# ids). docs/agents_lessons.md.
PrismaticArm-v0: &ppo
  n_timesteps: !!float 1e7
  policy: 'MlpPolicy'
  n_envs: 128
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - agents.wrappers.BrakingActions:
        omega: [40.0, 45.0, 30.0]
        zeta: [1.0, 1.0, 1.4]
        fraction: [0.7, 0.7, 0.7]
    - agents.wrappers.OvershootPenalty:
        weight: [0.2, 0.2, 0.5]
        horizon: 0.05
    - agents.wrappers.ErrorFeatures:
        horizon: 0.05
    - agents.wrappers.ObserveIC3
  n_steps: 128
  batch_size: 4096
  n_epochs: 5
  learning_rate: lin_3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))"
PrismaticArm-IC3-0.00-v0: *ppo
PrismaticArm-IC3-0.05-v0: *ppo
PrismaticArm-IC3-0.10-v0: *ppo
PrismaticArm-IC3-0.15-v0: *ppo
PrismaticArm-RandomIC3-v0: *ppo
