# SAC and TD3 in residual mode with gain actions (agents/hyperparams/{sac,td3}.yml, SB3's
# DummyVecEnv of one env, as the zoo), trained on PrismaticArm-RandomIC3-v0, three seeds each.
name: offpolicy-residual
storage: runs/sweeps
cpus_per_trial: 1
eval_freq: 20000
eval_episodes: 100
grid:
  algo: [sac, td3]
  env: [PrismaticArm-RandomIC3-v0]
  seed: [0, 1, 2]
env_kwargs: {action_mode: residual, residual_scale: 0.35, max_episode_steps: 500}
stages:
  - {conf: "agents/hyperparams/{algo}.yml", n_timesteps: 60000}
