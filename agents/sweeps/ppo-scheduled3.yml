# ppo-scheduled2's set-up from a law with margin at I_C3 = 0: where link 2 is lighter than the
# reference (I_C3 < 0.0375 kg·m²) the law is faster (GainActions i_c3_lighter 0.6, -0.3 on kp1,
# kp2 and 0.8, -0.15 on kd1, kd2, instead of 1 on kp1 and kd1: at I_C3 = 0 its ratio to the
# baseline's settling time is 0.17-0.20 in 80 % of the validation episodes, ppo-scheduled2's law
# 0.22-0.24, with 0.25 the criterion); unchanged where link 2 is heavier. Without the overshoot
# penalty (the env's reward alone), learning rate 1e-5 (3e-5 for ppo-scheduled2), validation
# every 10k steps, 150k steps. Chosen on the validation split (docs/agents_lessons.md). The law alone: law-scheduled3.
name: ppo-scheduled3
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 10000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/ppo.yml
    n_timesteps: 150000
    hyperparams:
      learning_rate: 1.0e-5
      policy_kwargs: "dict(log_std_init=-2.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
      env_wrapper:
        - agents.wrappers.GainActions:
            offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
            i_c3_schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
            i_c3_lighter: [0.6, -0.3, 0.0, 0.8, -0.15, 0.0]
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
        - agents.wrappers.ObserveIC3: {}
