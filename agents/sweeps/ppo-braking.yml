# PPO in residual mode on the braking law (agents/hyperparams/ppo_braking.yml: BrakingActions at
# the braking law's settings (law-braking), which the network's zero output is; ppo_effort3.yml's
# large batches on the native vector env; ppo.yml's overshoot penalty; ErrorFeatures 0.05 and
# ObserveIC3; 5 s training episodes): 10M steps, validation every 1M. The law was chosen on the
# validation split (docs/agents_lessons.md); five seeds.
name: ppo-braking
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 1000000
eval_episodes: 100
grid:
  algo: [ppo]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2, 3, 4]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - conf: agents/hyperparams/ppo_braking.yml
    n_timesteps: 10000000
