"""Seeded sampling shared by the derivation tests: reproducible seeds and random arm states."""

from __future__ import annotations

import math

import numpy as np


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
