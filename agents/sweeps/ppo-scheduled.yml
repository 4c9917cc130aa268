# ppo-damped's PPO (residual mode, gain actions from the damped law kd = 2 KD_REF) with the
# episode's I_C3 used twice: the law's q2 gains follow the q2 inertia (GainActions
# i_c3_schedule 1 on kp2 and kd2: kp2, kd2 times (m2 L2²/4 + I_C2 + I_C3) / 0.05 kg·m²) and the
# network observes I_C3 (ObserveIC3); overshoot penalty weights (1, 1, 1), learning rate 3e-5
# and log_std_init -2 so that PPO stays near that law. Chosen in single-seed exploration on the
# validation split (docs/agents_lessons.md): the scheduled law alone
# meets the target in 0.81 / 0.99 / 0.99 / 0.99 of the validation episodes at I_C3 = 0 / 0.05 /
# 0.10 / 0.15; PPO from it peaked at 100k steps and declined after, so 300k steps, validation
# every 50k.
name: ppo-scheduled
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 50000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/ppo.yml
    n_timesteps: 300000
    hyperparams:
      learning_rate: 3.0e-5
      policy_kwargs: "dict(log_std_init=-2.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
      env_wrapper:
        - agents.wrappers.GainActions:
            offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
            i_c3_schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
        - agents.wrappers.OvershootPenalty: {weight: [1.0, 1.0, 1.0], horizon: 0.05}
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
        - agents.wrappers.ObserveIC3: {}
