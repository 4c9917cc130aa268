"""The task's outputs at every step of settling episodes, against their closed forms.

Along episodes of the baseline law (residual mode, zero residual: the errors shrink through the
settling band and into it) and of random residuals, in the single env and the vector env, each
step's errors, observation and reward terms are recomputed from the state and the target with
NumPy and the module docstring's formulas (``prismatic_arm.task``), nothing of the kernel:

* errors ``(wrap(q1 - q1f), wrap(q2 - q2f), q3 - q3f)``, wrap to [-pi, pi) by ``math.remainder``;
* observation ``(cos q1, sin q1, cos q2, sin q2, q3, dq1, dq2, dq3, e1, e2, e3)``, clipped into the
  observation space, float32;
* ``r_error = -(1/3) sum_i log(1 + |e_i|/b_i) / log(1 + e_ref_i/b_i)``, ``r_band = 1`` iff
  ``|e_i| < b_i`` for every i, ``r_effort = -w mean_i(a_i^2)``, ``r_alive``, and the reward their
  sum.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import prismatic_arm
from prismatic_arm.scenario import ALIVE_BONUS, E_REF, EFFORT_WEIGHT, SETTLING_BAND
from prismatic_arm.vector import make_vec

_ = prismatic_arm  # registers the ids
BAND = np.asarray(SETTLING_BAND)
LOG_REF = np.log1p(np.asarray(E_REF) / BAND)
STEPS = 1500  # 15 s: the baseline settles every coordinate within it on these episodes
N_ENVS = 4
# cos/sin and the errors here are NumPy's, the kernel's its own: they agree to a few ulps of
# float64; the observation is float32, so one float32 ulp (6e-8 at 1) is the comparison's scale.
OBS_ATOL = 2e-7
# The reward's error term: the same logarithms to a few float64 ulps.
R_ATOL = 1e-12


def _wrap(a: np.ndarray) -> np.ndarray:
    r = np.vectorize(lambda v: math.remainder(v, 2.0 * math.pi))(a)
    return np.where(r >= math.pi, r - 2.0 * math.pi, r)


KEYS = ("errors", "reward_error", "reward_band", "reward_effort", "reward_alive")


class Record:
    """Rows of steps (state after it, target, action, observation, reward, terminated, infos),
    checked at once against the closed forms."""

    def __init__(self) -> None:
        self.rows: dict[str, list[Any]] = {
            k: [] for k in ("x", "t", "a", "obs", "r", "done", *KEYS)
        }

    def add(self, x, t, a, obs, r, done, info) -> None:  # type: ignore[no-untyped-def]
        for k, v in zip(("x", "t", "a", "obs", "r", "done"), (x, t, a, obs, r, done), strict=True):
            self.rows[k].append(np.asarray(v))
        for k in KEYS:
            self.rows[k].append(np.asarray(info[k]))

    def check(self, space: gym.spaces.Box) -> np.ndarray:
        """Assert every recorded step's task outputs; returns max_i |e_i| / b_i per step."""
        R = {k: np.array(v) for k, v in self.rows.items()}
        x, t = R["x"], R["t"]
        e = np.column_stack([_wrap(x[:, :2] - t[:, :2]), x[:, 2] - t[:, 2]])
        assert np.max(np.abs(R["errors"] - e)) <= 1e-12
        raw = np.column_stack(
            [np.cos(x[:, 0]), np.sin(x[:, 0]), np.cos(x[:, 1]), np.sin(x[:, 1]), x[:, 2:], e]
        )
        expected = np.clip(raw, space.low.astype(np.float64), space.high.astype(np.float64))
        assert R["obs"].dtype == np.float32
        assert np.max(np.abs(R["obs"] - expected)) <= OBS_ATOL
        ae = np.abs(e)
        r_error = -np.sum(np.log1p(ae / BAND) / LOG_REF, axis=1) / 3.0
        assert np.max(np.abs(R["reward_error"] - r_error)) <= R_ATOL
        np.testing.assert_array_equal(R["reward_band"], np.all(ae < BAND, axis=1).astype(float))
        a = np.clip(R["a"].astype(np.float64), -1.0, 1.0)
        r_effort = -EFFORT_WEIGHT * np.mean(a * a, axis=1)
        assert np.max(np.abs(R["reward_effort"] - r_effort)) <= 1e-15
        np.testing.assert_array_equal(R["reward_alive"], np.where(R["done"], 0.0, ALIVE_BONUS))
        terms = R["reward_error"] + R["reward_band"] + R["reward_effort"] + R["reward_alive"]
        assert np.max(np.abs(R["r"] - terms)) <= 1e-15
        return np.max(ae / BAND, axis=1)


def _actions(rng: np.random.Generator, shape: tuple[int, ...], scale: float) -> np.ndarray:
    return (rng.uniform(-1, 1, shape) * scale).astype(np.float32)


@pytest.mark.parametrize("scale", [0.0, 0.02], ids=["baseline", "random_residuals"])
def test_single_env_task_outputs_are_their_closed_forms(scale: float) -> None:
    env = gym.make("PrismaticArm-RandomIC3-v0", action_mode="residual").unwrapped
    rng = np.random.default_rng(1)
    rec = Record()
    for seed in range(2):
        env.reset(seed=seed)
        for _ in range(STEPS):
            action = _actions(rng, (3,), scale)
            obs, reward, terminated, _, info = env.step(action)
            rec.add(env.state, env.target, action, obs, reward, terminated, info)
            if terminated:
                break
    _assert_seen_band_edges(rec.check(env.observation_space), scale)


@pytest.mark.parametrize("scale", [0.0, 0.02], ids=["baseline", "random_residuals"])
def test_vector_env_task_outputs_are_their_closed_forms(scale: float) -> None:
    venv = make_vec("PrismaticArm-RandomIC3-v0", N_ENVS, action_mode="residual")
    rng = np.random.default_rng(2)
    venv.reset(seed=10)
    rec = Record()
    resetting = np.zeros(N_ENVS, dtype=bool)  # next-step autoreset: the step after an end resets
    for _ in range(STEPS):
        targets = venv.targets  # the episode's, before a same-step autoreset could change it
        actions = _actions(rng, (N_ENVS, 3), scale)
        obs, rewards, terms, truncs, infos = venv.step(actions)
        states = venv.states
        ended = terms | truncs
        for i in np.flatnonzero(~ended & ~resetting):  # an ended row: checked on its next episode
            info = {k: np.asarray(infos[k])[i] for k in KEYS}
            rec.add(states[i], targets[i], actions[i], obs[i], rewards[i], False, info)
        resetting = ended
    _assert_seen_band_edges(rec.check(venv.single_observation_space), scale)


def _assert_seen_band_edges(ratios: np.ndarray, scale: float) -> None:
    """Under the baseline the episodes pass the band's edge: steps just outside it (an error
    between b and 2 b, where a band of 2 b would pay) and steps inside it."""
    if scale == 0.0:
        assert np.count_nonzero((ratios >= 1.0) & (ratios < 2.0)) >= 3
        assert np.count_nonzero(ratios < 1.0) >= 100


def test_the_observation_space_is_the_documented_box() -> None:
    """cos/sin in [-1, 1], q3 in its travel, speeds within the velocity bounds, angular errors in
    [-pi, pi], the slider's error within +-travel (the env card's table)."""
    from prismatic_arm.scenario import VELOCITY_BOUNDS
    from prismatic_arm.task import observation_bounds

    space = gym.make("PrismaticArm-v0").observation_space
    for q3_min, q3_max in ((0.0, 0.125), (-0.05, 0.2)):
        if q3_min != 0.0:  # another travel: the task's bounds of it
            space = gym.spaces.Box(*observation_bounds(q3_min, q3_max), dtype=np.float32)
        travel = q3_max - q3_min
        vb = VELOCITY_BOUNDS
        high = np.array([1, 1, 1, 1, q3_max, *vb, math.pi, math.pi, travel], np.float32)
        low = np.array([-1, -1, -1, -1, q3_min, *(-np.asarray(vb)), -math.pi, -math.pi, -travel])
        np.testing.assert_array_equal(space.high, high)
        np.testing.assert_array_equal(space.low, low.astype(np.float32))
