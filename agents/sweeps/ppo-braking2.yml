# ppo-braking's set-up (agents/hyperparams/ppo_braking.yml: PPO on the braking law of
# law-braking, ppo_effort3.yml's large batches on the native vector env) with
# ppo-scheduled3's choices for staying near the law: the env's reward alone (no overshoot
# penalty), learning rate 1e-5; 1M steps, validation every 200k. ppo-braking (the overshoot
# penalty, learning rate linear from 3e-4, 10M steps) moved away from the law, slower and with
# more overshoot at I_C3 = 0 (docs/agents_lessons.md); five seeds.
name: ppo-braking2
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 200000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/ppo_braking.yml
    n_timesteps: 1000000
    hyperparams:
      learning_rate: 1.0e-5
      env_wrapper:
        - agents.wrappers.BrakingActions:
            omega: [40.0, 45.0, 30.0]
            zeta: [1.0, 1.0, 1.4]
            fraction: [0.7, 0.7, 0.7]
        - agents.wrappers.ErrorFeatures: {horizon: 0.05}
        - agents.wrappers.ObserveIC3: {}
