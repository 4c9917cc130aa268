"""The timing harness of the speed benchmarks (``speed.py``, ``speed_profile.py``): a case is a
function doing k units of work, warmed up, then timed ``repeats`` times, the cases interleaved
round-robin so that the load of a shared machine falls on all of them alike; and the workloads of
the vector env that ``speed.py`` and ``event_counts.py`` share."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym

#: The vector env's workloads at N = 4096: (label, make_vec kwargs, scale of the uniform random
#: actions). The first is the tables' (speed.py).
WORKLOADS: tuple[tuple[str, dict[str, Any], float], ...] = (
    ("effort mode, uniform random actions (tables above)", {}, 1.0),
    ("effort mode, small random actions (x 0.1)", {}, 0.1),
    ("residual mode, uniform random residuals", {"action_mode": "residual"}, 1.0),
    ("residual mode, zero residual (the baseline controller)", {"action_mode": "residual"}, 0.0),
    ("effort mode, random actions, friction='none' (no events)", {"friction": "none"}, 1.0),
)


class Case:
    """A named benchmark: ``run(k)`` does k units of work (env-steps = k * per)."""

    def __init__(self, name: str, run: Callable[[int], None], per: int, budget: float) -> None:
        self.name = name
        self.run = run
        self.per = per
        self.budget = budget
        self.k = 1
        self.times: list[float] = []
        self.cpu: list[float] = []  # process CPU time / wall time of each timing

    def warm(self) -> None:
        self.run(2)
        t0 = time.perf_counter()
        self.run(3)
        est = max((time.perf_counter() - t0) / 3, 1e-7)
        self.k = max(2, int(self.budget / est))

    def time_once(self) -> None:
        c0 = time.process_time()
        t0 = time.perf_counter()
        self.run(self.k)
        wall = time.perf_counter() - t0
        self.times.append(wall / (self.k * self.per))
        self.cpu.append((time.process_time() - c0) / wall)

    @property
    def sec_per_step(self) -> float:
        return statistics.median(self.times)

    @property
    def rate(self) -> float:
        return 1.0 / self.sec_per_step

    @property
    def cpu_per_wall(self) -> float:
        """Cores busy on average (1 for one thread that ran all the time it was timed)."""
        return statistics.median(self.cpu)


def measure(cases: list[Case], repeats: int) -> None:
    for c in cases:
        c.warm()
    for _ in range(repeats):
        for c in cases:
            c.time_once()


def single_case(name: str, env: gym.Env, steps: int, budget: float, seed: int = 0) -> Case:
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    env.reset(seed=seed)
    state = {"i": 0}

    def run(k: int) -> None:
        i = state["i"]
        step = env.step
        for _ in range(k):
            _, _, terminated, truncated, _ = step(actions[i])
            i = (i + 1) % steps
            if terminated or truncated:
                env.reset()
        state["i"] = i

    return Case(name, run, 1, budget)


def vector_case(
    name: str, env: Any, n: int, budget: float, n_actions: int = 16, scale: float = 1.0
) -> Case:
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n_actions)]
    if scale != 1.0:
        actions = [scale * a for a in actions]
    env.reset(seed=0)
    state = {"i": 0}

    def run(k: int) -> None:
        i = state["i"]
        step = env.step
        for _ in range(k):
            step(actions[i])
            i = (i + 1) % n_actions
        state["i"] = i

    return Case(name, run, n, budget)
