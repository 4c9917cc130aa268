# A fixed gain law, no network, not trained: prismatic_arm.controllers.ScheduledController with
# prismatic_arm.controllers.SCHEDULED2, the law the ppo-scheduled2 networks modulate
# (agents.wrappers.GainActions). Evaluated as a controller on the test episodes:
#   python agents/report.py law law-scheduled2
controller: scheduled
law:
  offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
  schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
  lighter: [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
env_kwargs: {action_mode: residual, residual_scale: 0.35}
