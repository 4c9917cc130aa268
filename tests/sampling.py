"""Seeded sampling shared by the derivation tests: reproducible seeds and random arm states."""

from __future__ import annotations

import math

import numpy as np

from prismatic_arm.params import ArmParams


def stable_seed(keys: tuple) -> int:  # type: ignore[type-arg]
    """A seed from ``keys`` that is the same in every process (``hash`` of a str is salted)."""
    s = "|".join(map(str, keys))
    return sum((i + 1) * ord(c) for i, c in enumerate(s)) + 12345


def random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(q, v): angles over a full turn, q3 over the default travel, speeds up to 5 rad/s, 1 m/s."""
    q = np.array(
        [rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi), rng.uniform(0.0, 0.125)]
    )
    v = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-1, 1)])
    return q, v


def random_arm_params(rng: np.random.Generator, kinematics: str, **kw: object) -> ArmParams:
    """An arm with links, masses and inertias drawn from wide ranges (I_C3 in [0, 0.15]); ``kw``
    sets further parameters (or replaces drawn ones: the draws are made all the same, in one
    order, so that a given seed gives the same links whatever ``kw`` says)."""
    drawn: dict[str, object] = {
        "L1": rng.uniform(0.05, 0.5),
        "L2": rng.uniform(0.05, 0.5),
        "m1": rng.uniform(0.1, 5),
        "m2": rng.uniform(0.1, 5),
        "m3": rng.uniform(0.1, 5),
        "I_C1": rng.uniform(0, 0.2),
        "I_C2": rng.uniform(0, 0.2),
        "I_C3": rng.uniform(0, 0.15),
    }
    return ArmParams(**{**drawn, "kinematics": kinematics, **kw})  # type: ignore[arg-type]
