# The headline configuration of ppo-residual.yml (PPO, residual mode, gain actions, on
# PrismaticArm-RandomIC3-v0, 1M steps, five seeds) starting from a damped feedback law: the
# network's zero output means kd = 2 KD_REF (agents.wrappers.GainActions offset 0.2 on the
# three kd, kp = KP_REF as before), and a learning rate of 1e-4 instead of 3e-4, so that the
# policy stays near that law where it is good. Chosen in single-seed exploration on the
# validation split (docs/agents_lessons.md): the fixed law alone meets the target in
# 99 % of the validation episodes at I_C3 = 0.05, 0.10, 0.15 and 3 % at I_C3 = 0.
# Validation every 100k steps.
name: ppo-damped
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 100000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/ppo.yml
    n_timesteps: 1000000
    hyperparams:
      learning_rate: 1.0e-4
      env_wrapper:
        - agents.wrappers.GainActions: {offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]}
        - agents.wrappers.OvershootPenalty: {weight: [0.2, 0.2, 0.5], horizon: 0.05}
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
