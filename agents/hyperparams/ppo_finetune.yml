# PPO stage 2 of 2: continue a stage-1 model (ppo.yml) with the overshoot shaping that asks the
# arm to approach its target from one side and stop short of it (agents/wrappers.py,
# OvershootPenalty): python agents/train.py --algo ppo --conf-file agents/hyperparams/ppo_finetune.yml
# -i <stage-1 run>/model.zip ... (rl-baselines3-zoo: --trained-agent). Same format and keys as
# ppo.yml; the observation wrapper must be the stage-1 one.
PrismaticArm-v0: &ppo
  n_timesteps: !!float 4e5
  policy: 'MlpPolicy'
  n_envs: 16
  normalize: "dict(norm_obs=True, norm_reward=True)"
  env_wrapper:
    - agents.wrappers.OvershootPenalty:
        weight: [0.05, 0.2, 0.5]
        horizon: 0.05
        margin: [0.0, 0.3, 0.3]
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
PrismaticArm-RandomIC3-v0:
  <<: *ppo
  n_timesteps: !!float 4e5
  learning_rate: !!float 1e-4
