# ppo-scheduled (agents/sweeps/ppo-scheduled.yml: PPO from the damped law with kp2, kd2 times
# J2 / 0.05 kg·m², J2 = m2 L2²/4 + I_C2 + I_C3, the network observing I_C3, penalty weights
# (1, 1, 1), learning rate 3e-5, log_std_init -2, 300k steps) with kp1 and kd1 times J2 / 0.05
# kg·m² too where link 2 is lighter than that (GainActions i_c3_lighter 1 on kp1, kd1: I_C3 <
# 0.0375 kg·m²). Chosen on the validation split (docs/agents_lessons.md): this law alone, no network, meets the target in 0.99 of the validation
# episodes of each of the four ids; ppo-scheduled's law (q2 alone) in 0.81 at I_C3 = 0, where
# PPO from it fell to 0.25-0.64 within 50k steps. Validation every 50k steps.
name: ppo-scheduled2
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
            i_c3_lighter: [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
        - agents.wrappers.OvershootPenalty: {weight: [1.0, 1.0, 1.0], horizon: 0.05}
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
        - agents.wrappers.ObserveIC3: {}
