# A fixed gain law, no network, not trained: prismatic_arm.controllers.ScheduledController at the
# package's defaults (GainSchedule), the law the ppo-scheduled3 and sac-scheduled3 networks
# modulate (agents.wrappers.GainActions). Evaluated as a controller on the test episodes:
#   python agents/report.py law law-scheduled3
controller: scheduled
law:
  offset: [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
  schedule: [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
  lighter: [0.6, -0.3, 0.0, 0.8, -0.15, 0.0]
env_kwargs: {action_mode: residual, residual_scale: 0.35}
