# Exploration, not a tuned result (docs/agents_lessons.md): a small
# search around sac-scheduled3 on the validation split, seed 0, 15k steps, validation every
# 2500. hp0: the actor 3x slower (actor_lr_scale 0.001); hp1: 10x slower (0.0003); hp2: as
# sac-scheduled3 with ppo.yml's overshoot penalty in the reward (weights 0.2, 0.2, 0.5, horizon
# 0.05; ppo-scheduled3 has none); hp3: as sac-scheduled3 with less exploration noise (log-std
# -3.5, entropy target -12). The grid's entries hold what varies, the stage what they share.
name: sac-scheduled3-search
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 2500
eval_episodes: 100
grid:
  algo: [sac]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0]
  hyperparams:
    - {actor_lr_scale: 0.001, target_entropy: -6.0, actor_init: {mu_scale: 0.0, log_std: -2.3}, env_wrapper: &law [{agents.wrappers.GainActions: {offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2], i_c3_schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0], i_c3_lighter: [0.6, -0.3, 0.0, 0.8, -0.15, 0.0]}}, {agents.wrappers.ErrorFeatures: {horizon: 0.05}}, {agents.wrappers.ObserveIC3: {}}]}
    - {actor_lr_scale: 0.0003, target_entropy: -6.0, actor_init: {mu_scale: 0.0, log_std: -2.3}, env_wrapper: *law}
    - actor_lr_scale: 0.003
      target_entropy: -6.0
      actor_init: {mu_scale: 0.0, log_std: -2.3}
      env_wrapper:
        - agents.wrappers.GainActions: {offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2], i_c3_schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0], i_c3_lighter: [0.6, -0.3, 0.0, 0.8, -0.15, 0.0]}
        - agents.wrappers.OvershootPenalty: {weight: [0.2, 0.2, 0.5], horizon: 0.05}
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
        - agents.wrappers.ObserveIC3: {}
    - {actor_lr_scale: 0.003, target_entropy: -12.0, actor_init: {mu_scale: 0.0, log_std: -3.5}, env_wrapper: *law}
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/sac.yml
    n_timesteps: 15000
    hyperparams:
      learning_rate: 3.0e-4
      train_freq: 1
      gradient_steps: 1
      tau: 0.005
      learning_starts: 1000
      ent_coef: auto_0.01
