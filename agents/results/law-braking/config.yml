# A fixed law, no network, not trained (algo: law; agents.policy.ZeroGains): the braking law of
# agents.wrappers.BrakingActions at its defaults (BRAKING_OMEGA, BRAKING_ZETA, BRAKING_FRACTION),
# i.e. a proximate time-optimal servomechanism per coordinate (linear PD near the target, the
# bang-bang braking parabola beyond it) with q1 and q2 decoupled, on top of the env's PD +
# gravity + friction compensation law (residual mode). Chosen on the validation split
# (agents/README.md, "Exploration for law-braking"); the law the ppo-braking networks start
# from. Evaluated as a controller, on the same test episodes as the baseline and the policies:
#   python agents/evaluate.py agents/laws/law-braking --split test --write
algo: law
env_id: PrismaticArm-RandomIC3-v0
env_kwargs: {action_mode: residual, residual_scale: 0.35}
hyperparams:
  env_wrapper:
    - agents.wrappers.BrakingActions:
        omega: [40.0, 45.0, 30.0]
        zeta: [1.0, 1.0, 1.4]
        fraction: [0.7, 0.7, 0.7]
