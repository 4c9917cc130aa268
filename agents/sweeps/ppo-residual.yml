# The headline configuration: PPO in residual mode with gain actions (agents/hyperparams/ppo.yml)
# on the native vector env, trained on PrismaticArm-RandomIC3-v0 (I_C3, start and target drawn
# at every reset), five seeds; validation every 100k steps on every fixed-I_C3 id.
name: ppo-residual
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
  - {conf: agents/hyperparams/ppo.yml, n_timesteps: 1000000}
