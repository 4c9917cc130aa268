"""Stable-Baselines3 agents for the PrismaticArm environments (scripts, hyperparameters, policies).

Not part of the installed package: ``prismatic_arm`` never imports this folder. The scripts
(``agents/train.py``, ``agents/evaluate.py``) put the repository root on ``sys.path`` so that
``agents.*`` imports work from any working directory.
"""
