"""The registered environment variants, defined once: id -> ``make`` kwargs + one-line description.

``prismatic_arm/__init__.py`` registers every entry of :data:`VARIANTS` with Gymnasium (so
``import prismatic_arm`` is enough, and ``gymnasium.make("prismatic_arm:<id>")`` works from a fresh
process such as a ``SubprocVecEnv`` worker). ``envs/README.md`` documents them; a test checks that
it lists exactly these ids.

Every id draws the arm's start (at rest) and its target at every reset (``scenario.START_RANGE``,
``scenario.TARGET_RANGE``); pass :data:`PAPER_MANOEUVRE` for the paper's one manoeuvre.
``PrismaticArm-v0`` is the default model (chain kinematics, Coulomb friction, effort actions) with
I_C3 = 0 kg·m²: the paper's reference column and the common modelling assumption ("the slider's
inertia is negligible") whose effect the paper measures. It is the same env as
``PrismaticArm-IC3-0.00-v0``; the ``IC3`` ids make the Table 1 sweep explicit.
``PrismaticArm-RandomArm-v0`` draws the arm itself at every reset (:data:`RANDOM_ARM_RANGES`):
its I_C3, start and target are drawn first, as ``PrismaticArm-RandomIC3-v0`` draws them (episode
``k`` of a seed is the same on both), then the slider's mass and the friction coefficients.
Every ``ArmParams`` field is a ``make`` keyword of every id.

This module imports no compiled code: the entry point is a string, resolved by ``make``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import gymnasium

from prismatic_arm.scenario import MAX_EPISODE_STEPS

ENTRY_POINT = "prismatic_arm.env:PrismaticArmEnv"
#: ``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` builds this.
#: (Gymnasium refuses that mode for a spec with ``additional_wrappers``, which is why the ids add
#: none: ``prismatic_arm.env.EpisodeMetrics`` is applied by hand where it is wanted.)
VECTOR_ENTRY_POINT = "prismatic_arm.vector:PrismaticArmVectorEnv"
#: Env kwargs of the paper's manoeuvre, from q(0) = (π/6, π/4, 0.01 m) to (π/3, π/3, 0.1 m):
#: the registered ids draw start and target at every reset unless given these.
PAPER_MANOEUVRE: Mapping[str, str] = MappingProxyType({"start": "paper", "target": "paper"})
#: I_C3 of the paper's Table 1, kg·m².
PAPER_I_C3: tuple[float, ...] = (0.0, 0.05, 0.10, 0.15)
#: Range of I_C3 drawn at every reset by the RandomIC3 variant, kg·m².
RANDOM_I_C3_RANGE: tuple[float, float] = (0.0, 0.15)
#: The arm's parameters drawn at every reset by the RandomArm variant, each uniform in its
#: (low, high) range around the paper's value: the slider's mass ``m3`` (kg; the paper's 0.2
#: ± 25 %), its central inertia ``I_C3`` (kg·m²; Table 1's span), and the joint's kinetic and
#: static friction coefficients ``mu`` and ``mu_s`` (1; the paper's 0.5 for both, here up to
#: 0.15 below and above it, so that ``mu_s >= mu`` in every draw).
RANDOM_ARM_RANGES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"m3": (0.15, 0.25), "I_C3": RANDOM_I_C3_RANGE, "mu": (0.35, 0.5), "mu_s": (0.5, 0.65)}
)


@dataclass(frozen=True)
class Variant:
    """One registered id: its ``make`` kwargs and what it is."""

    id: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""


VARIANTS: tuple[Variant, ...] = (
    Variant(
        "PrismaticArm-v0",
        {"I_C3": 0.0},
        "Default model (chain kinematics, Coulomb friction, effort actions), I_C3 = 0 kg·m²: the "
        "paper's reference case, the usual 'negligible slider inertia' assumption.",
    ),
    *(
        Variant(
            f"PrismaticArm-IC3-{ic3:.2f}-v0",
            {"I_C3": ic3},
            f"Default model with I_C3 = {ic3:.2f} kg·m² (Table 1 column).",
        )
        for ic3 in PAPER_I_C3
    ),
    Variant(
        "PrismaticArm-RandomIC3-v0",
        {"I_C3": RANDOM_I_C3_RANGE},
        "Default model with I_C3 drawn uniformly from [0, 0.15] kg·m² at every reset, for "
        "policies that must work whatever the slider.",
    ),
    Variant(
        "PrismaticArm-RandomArm-v0",
        dict(RANDOM_ARM_RANGES),
        "Default model with the slider's mass m3 in [0.15, 0.25] kg, its I_C3 in [0, 0.15] "
        "kg·m² and the friction coefficients mu in [0.35, 0.5], mu_s in [0.5, 0.65] drawn "
        "uniformly at every reset, for policies that must survive a real arm's uncertainty.",
    ),
)

VARIANT_IDS: tuple[str, ...] = tuple(v.id for v in VARIANTS)


def register_envs() -> None:
    """Register every variant with Gymnasium; ids already registered are left as they are."""
    for v in VARIANTS:
        if v.id in gymnasium.registry:
            continue
        gymnasium.register(
            id=v.id,
            entry_point=ENTRY_POINT,
            max_episode_steps=MAX_EPISODE_STEPS,
            vector_entry_point=VECTOR_ENTRY_POINT,
            kwargs=dict(v.kwargs),
        )
