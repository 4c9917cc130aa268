# PPO in effort mode (no PD law in the loop, RL from scratch) with large batches on the native
# vector env, an effort-rate penalty and the last action observed (agents/hyperparams/
# ppo_effort3.yml): 10M steps, validation every 1M. Chosen on the validation split
# (docs/agents_lessons.md); seed 0 is that exploration's run
# ppo-c-nointegral (agents/train.py with this entry's hyperparameters), seeds 1 and 2 this grid.
name: ppo-effort3
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 1000000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [1, 2]
env_kwargs: {action_mode: effort, max_episode_steps: 1000}
stages:
  - conf: agents/hyperparams/ppo_effort3.yml
    n_timesteps: 10000000
