# A fixed law, no network, not trained: prismatic_arm.controllers.BrakingController at the
# package's defaults (BrakingLaw), a proximate time-optimal servomechanism per coordinate (linear
# PD near the target, the bang-bang braking parabola beyond it) with q1 and q2 decoupled, on top
# of the env's PD + gravity + friction compensation law (residual mode). Chosen on the validation
# split (docs/agents_lessons.md); the law the ppo-braking networks
# modulate (agents.wrappers.BrakingActions). Evaluated as a controller on the test episodes:
#   python agents/report.py law law-braking
controller: braking
law: {omega: [40.0, 45.0, 30.0], zeta: [1.0, 1.0, 1.4], fraction: [0.7, 0.7, 0.7]}
env_kwargs: {action_mode: residual, residual_scale: 0.35}
