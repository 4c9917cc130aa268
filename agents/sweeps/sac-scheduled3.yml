# SAC in ppo-scheduled3's set-up (PrismaticArm-RandomIC3-v0, residual mode, residual_scale 0.35,
# 5 s training episodes; GainActions with law-scheduled3's offset and I_C3 schedule,
# ErrorFeatures 0.05, ObserveIC3; the env's reward alone, no overshoot penalty), started from
# that law. actor_init (agents.common.init_actor_output) zeroes the new actor's mean layer, so
# that its deterministic action at step 0 is 0, i.e. the law itself, and sets its log-std to
# -2.3 (a std of 0.1 before the tanh: x1.4 on a gain, against about x30 with SB3's ~1); the
# entropy target -6 is about that std on the 6 actions, the entropy coefficient starts at 0.01
# (SB3's 1 would outweigh the reward, about 1 per step). The critic and the entropy coefficient
# learn at SB3's 3e-4, the actor at 0.003 of it (actor_lr_scale: 9e-7; with one rate for both,
# 3e-5, the untrained critic's action-gradient drove the mean to the bounds within 500 updates).
# One gradient step per env step, tau 0.005 (SB3's defaults); 1000 warm-up steps (uniform random
# actions, no update); validation every 2500 steps, 30k steps. Chosen from the pilots on the
# validation split (docs/agents_lessons.md).
name: sac-scheduled3
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 2500
eval_episodes: 100
grid:
  algo: [sac]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/sac.yml
    n_timesteps: 30000
    hyperparams:
      learning_rate: 3.0e-4
      actor_lr_scale: 0.003
      train_freq: 1
      gradient_steps: 1
      tau: 0.005
      learning_starts: 1000
      target_entropy: -6.0
      ent_coef: auto_0.01
      actor_init: {mu_scale: 0.0, log_std: -2.3}
      env_wrapper:
        - agents.wrappers.GainActions:
            offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
            i_c3_schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
            i_c3_lighter: [0.6, -0.3, 0.0, 0.8, -0.15, 0.0]
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
        - agents.wrappers.ObserveIC3: {}
