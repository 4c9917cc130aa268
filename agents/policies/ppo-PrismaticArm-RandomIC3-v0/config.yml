algo: ppo
env_id: PrismaticArm-RandomIC3-v0
seed: 0
n_timesteps: 400000
env_kwargs:
  action_mode: residual
  residual_scale: 0.4
  max_episode_steps: 500
trained_agent: runs/ppo/v0_stage2/model.zip
hyperparams:
  n_timesteps: 400000.0
  policy: MlpPolicy
  n_envs: 16
  normalize: dict(norm_obs=True, norm_reward=True)
  env_wrapper:
  - agents.wrappers.OvershootPenalty:
      weight:
      - 0.05
      - 0.2
      - 0.5
      horizon: 0.05
      margin:
      - 0.0
      - 0.3
      - 0.3
  - agents.wrappers.ErrorFeatures:
      horizon: 0.05
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0001
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
hyperparams_file: agents/hyperparams/ppo_finetune.yml
vec_env: dummy
eval:
  freq: 100000
  episodes: 3
  seed: 10000
command: python agents/train.py --algo ppo --env PrismaticArm-RandomIC3-v0 --seed
  0 --eval-freq 100000 --eval-episodes 3 --no-progress --conf-file agents/hyperparams/ppo_finetune.yml
  -i runs/ppo/v0_stage2/model.zip --out runs/ppo/random_stage3 --env-kwargs action_mode:residual
  residual_scale:0.4 max_episode_steps:500
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  git_commit: baa87882cbc7004553a5ad0733c77977ce6fab18
wall_time_s: 82.9
selected_checkpoint: checkpoints/model_300000_steps.zip
selection_note: model.zip and vecnormalize.pkl are this run's checkpoint at 300000 steps (with
  its VecNormalize statistics); the final model (401408 steps) stops 1.07e-3 rad short of the
  q1 and q2 targets at I_C3 = 0, just outside the band (agents/README.md).
