# sbx's CrossQ in effort mode from scratch (no PD law in the loop; agents/hyperparams/
# sbx-crossq_effort.yml): 16 sub-envs of the native vector env, one gradient step per 8 env
# steps, 300-step training episodes, 2M steps, validation every 250k. Chosen on the validation
# split (docs/agents_lessons.md). Evaluation always uses the registered horizon.
name: sbx-crossq-effort
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 250000
eval_episodes: 100
grid:
  algo: [sbx-crossq]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: effort, max_episode_steps: 300}
stages:
  - conf: agents/hyperparams/sbx-crossq_effort.yml
    n_timesteps: 2000000
