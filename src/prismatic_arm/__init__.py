"""A planar R-R-P robot arm with slider inertia, normal force and friction (Gymnasium env).

Importing the package registers the environment ids of :mod:`prismatic_arm.variants` with
Gymnasium (``PrismaticArm-v0`` and its I_C3 variants); the env itself loads on ``make``.
"""

from prismatic_arm.variants import VARIANT_IDS, register_envs

register_envs()

__all__ = ["VARIANT_IDS", "register_envs"]
