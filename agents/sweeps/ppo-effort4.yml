# PPO in effort mode from scratch (no PD law in the loop) on training episodes of 300 steps (3 s),
# so that more of the samples are approaches and arrivals: 10M steps of ppo_effort3.yml's large
# batches, shaping and features, then 4M steps with the peak-overshoot penalty added
# (ppo_effort4.yml), then 3M more of ppo_effort4.yml on 1000-step episodes, so that more of
# the samples are of the arm at rest; validation every 1M, five seeds. Chosen on the validation
# split (docs/agents_lessons.md). Evaluation always uses the registered horizon.
name: ppo-effort4
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 1000000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: effort, max_episode_steps: 300}
stages:
  - conf: agents/hyperparams/ppo_effort3.yml
    n_timesteps: 10000000
  - conf: agents/hyperparams/ppo_effort4.yml
    n_timesteps: 4000000
  - conf: agents/hyperparams/ppo_effort4.yml
    n_timesteps: 3000000
    env_kwargs: {max_episode_steps: 1000}
