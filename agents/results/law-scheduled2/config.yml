# A fixed gain law, no network, not trained (algo: law; agents.policy.ZeroGains): the law that
# the ppo-scheduled2 networks start from, i.e. their GainActions with the network's output held
# at 0. Evaluated as a controller, on the same test episodes as the baseline and the policies:
#   python agents/evaluate.py agents/laws/law-scheduled2 --split test --write
algo: law
env_id: PrismaticArm-RandomIC3-v0
env_kwargs: {action_mode: residual, residual_scale: 0.35}
hyperparams:
  env_wrapper:
    - agents.wrappers.GainActions:
        offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
        i_c3_schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
        i_c3_lighter: [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
