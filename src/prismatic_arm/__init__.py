"""A planar R-R-P robot arm with slider inertia, normal force and friction (Gymnasium env).

Importing the package registers the environment ids of :mod:`prismatic_arm.variants` with
Gymnasium (``PrismaticArm-v0`` and its I_C3 variants); the env itself loads on ``make``.
"""

from prismatic_arm.variants import VARIANT_IDS, register_envs

register_envs()


def kernel_status() -> str:
    """How this process runs the compiled kernel: ``"loaded"`` where the module compiled at
    install is used, otherwise the reason it is not (not built, stale, refused by
    ``PRISMATIC_ARM_KERNEL=jit``), in which case numba compiles on first use or loads its cache.

    Importing the kernel's loader imports numba, so it is loaded on this call, not at import.
    """
    from prismatic_arm import _jit

    return _jit.AOT_STATUS


__all__ = ["VARIANT_IDS", "kernel_status", "register_envs"]
