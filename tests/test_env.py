"""PrismaticArm-v0 and its variants: registration, Gymnasium/SB3 conformance, task semantics.

Every conformance property is checked over every registered id (``VARIANT_IDS``).
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
import math
import pickle
import re
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.utils.passive_env_checker import env_render_passive_checker
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import prismatic_arm
from prismatic_arm import dynamics, integrate, metrics, task
from prismatic_arm.env import (
    INFO_KEYS,
    EpisodeMetrics,
    PrismaticArmEnv,
    status_name,
    termination_reason,
)
from prismatic_arm.law import pack_law
from prismatic_arm.params import ArmParams
from prismatic_arm.render import display_available
from prismatic_arm.scenario import PAPER_START, PAPER_TARGET
from prismatic_arm.settings import SETTINGS_NAMES, EnvSettings
from prismatic_arm.variants import (
    MAX_EPISODE_STEPS,
    PAPER_I_C3,
    PAPER_MANOEUVRE,
    RANDOM_I_C3_RANGE,
    VARIANTS,
)

ROOT = Path(__file__).resolve().parents[1]
IDS = prismatic_arm.VARIANT_IDS
ZERO = np.zeros(3, dtype=np.float32)


def _rollout(env: gym.Env, seed: int, n: int, actions: np.ndarray, **reset_kw: Any) -> list:
    """(obs, reward, terminated, truncated, info) of n steps, resetting on episode end."""
    out: list = [env.reset(seed=seed, **reset_kw)]
    for k in range(n):
        step = env.step(actions[k])
        out.append(step)
        if step[2] or step[3]:
            out.append(env.reset())
    return out


def _actions(n: int, seed: int, scale: float = 1.0) -> np.ndarray:
    return (np.random.default_rng(seed).uniform(-1, 1, (n, 3)) * scale).astype(np.float32)


# ---- Registration ----


def test_every_variant_is_registered_once_with_the_string_entry_point() -> None:
    assert len(set(IDS)) == len(IDS) == 7
    assert "PrismaticArm-v0" in IDS and "PrismaticArm-RandomIC3-v0" in IDS
    assert "PrismaticArm-RandomArm-v0" in IDS
    for ic3 in PAPER_I_C3:
        assert f"PrismaticArm-IC3-{ic3:.2f}-v0" in IDS
    for vid in IDS:
        spec = gym.spec(vid)
        assert spec.entry_point == "prismatic_arm.env:PrismaticArmEnv"
        assert spec.max_episode_steps == MAX_EPISODE_STEPS
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # re-registering would warn "Overriding environment"
        prismatic_arm.register_envs()


@pytest.mark.parametrize("vid", IDS)
def test_make_with_and_without_module_prefix(vid: str) -> None:
    for name in (vid, f"prismatic_arm:{vid}"):
        env = gym.make(name)
        assert isinstance(env.unwrapped, PrismaticArmEnv)
        assert env.spec is not None and env.spec.max_episode_steps == MAX_EPISODE_STEPS
        env.close()


def test_default_id_is_the_i_c3_zero_default_model() -> None:
    env = gym.make("PrismaticArm-v0").unwrapped
    assert env.params == ArmParams(I_C3=0.0, kinematics="chain", friction="coulomb")
    assert env.action_mode == "effort"


def test_envs_readme_lists_exactly_the_registered_ids() -> None:
    text = (ROOT / "envs" / "README.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"`(PrismaticArm(?:-[\w.]+)*?-v\d+)`", text))
    assert listed == set(IDS)
    for v in VARIANTS:
        assert v.description, v.id


def test_docstring_states_the_coded_defaults() -> None:
    doc = PrismaticArmEnv.__doc__ or ""
    for header in (
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ):
        assert header in doc
    for lim in task.DEFAULT_EFFORT_LIMITS:
        assert f"±{lim:.1f}" in doc
    assert f"{MAX_EPISODE_STEPS} steps" in doc
    # Start and target: the coded defaults (the env's and the vector env's, one validation).
    settings_sig = inspect.signature(EnvSettings).parameters
    for name in ("start", "target"):
        default = settings_sig[name].default
        assert default == "random"
        assert f'`{name}="{default}"` (default)' in doc
    assert f"{task.EFFORT_WEIGHT}" in doc
    for v in task.VELOCITY_BOUNDS:
        assert f"| {-v:g}" in doc and f"| {v:g}" in doc
    assert f"q3_max = {ArmParams().q3_max}" in doc


def test_settings_are_read_only_views_on_the_env() -> None:
    env = PrismaticArmEnv(action_mode="residual", residual_scale=0.5, n_substeps=2, alive_bonus=2.0)
    s = env.settings
    assert (env.action_mode, env.residual_scale, env.n_substeps, env.alive_bonus) == (
        "residual",
        0.5,
        2,
        2.0,
    )
    assert env.effort_limits is s.effort_limits == (4.0, 1.5, 5.0)
    assert (env.start, env.target_mode, env.controller, env.gains) == (
        s.start,
        s.target,
        s.controller,
        s.gains,
    )
    for name in (
        "settings",
        "params",
        "dt",
        "action_mode",
        "controller",
        "gains",
        "effort_limits",
        "residual_scale",
        "n_substeps",
        "alive_bonus",
        "start",
        "target_mode",
    ):
        with pytest.raises(AttributeError):
            setattr(env, name, getattr(env, name))
    with pytest.raises(TypeError):  # a tuple: nothing (PDBaseline's divisor) can change in place
        env.effort_limits[0] = 1.0  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.alive_bonus = 5.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        PrismaticArmEnv(0.05)  # type: ignore[misc]  # keyword arguments only


def test_settings_normalize_and_compare() -> None:
    a = EnvSettings(I_C3=[0, 0.15], gains={"c1": 0.2}, effort_limits=np.array([4, 1.5, 5]))  # type: ignore[arg-type]
    assert a.I_C3 == (0.0, 0.15) and a.I_C3_range == (0.0, 0.15) and a.params.I_C3 == 0.0
    assert a.gains == dataclasses.replace(EnvSettings().gains, c1=0.2)
    assert a.effort_limits == (4.0, 1.5, 5.0) and all(type(v) is float for v in a.effort_limits)
    assert EnvSettings(I_C3=np.float64(0.05)).I_C3 == 0.05 and EnvSettings().I_C3_range is None
    assert EnvSettings(n_substeps=np.int64(3)).n_substeps == 3
    assert EnvSettings(start="paper") == EnvSettings(start="paper") != EnvSettings()
    assert tuple(f.name for f in dataclasses.fields(EnvSettings) if f.init) == SETTINGS_NAMES


def test_bearing_length_reaches_the_arm() -> None:
    default = ArmParams().bearing_length
    assert PrismaticArmEnv().params.bearing_length == default
    env = PrismaticArmEnv(I_C3=0.1, friction="bearing", bearing_length=0.04)
    assert env.params == ArmParams(I_C3=0.1, friction="bearing", bearing_length=0.04)
    np.testing.assert_array_equal(env._P[0], env.params.packed())
    env.reset(seed=0)
    env.step(ZERO)
    assert env.params.bearing_length == 0.04  # a reset keeps it (RandomIC3 replaces I_C3 only)
    rand = PrismaticArmEnv(I_C3=(0.0, 0.15), bearing_length=0.05)
    rand.reset(seed=0)
    assert rand.params.bearing_length == 0.05 and rand.params.I_C3 > 0.0
    for bad in (0.0, -0.01, math.nan, "long", True):
        with pytest.raises(ValueError, match="bearing_length"):
            PrismaticArmEnv(bearing_length=bad)


# ---- Gymnasium and SB3 checkers ----


@pytest.mark.parametrize("action_mode", ["effort", "residual"])
@pytest.mark.parametrize("vid", IDS)
def test_gymnasium_check_env_without_warnings(vid: str, action_mode: str) -> None:
    env = gym.make(vid, action_mode=action_mode)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # Default arguments: every render mode, "human" too (headless, it warns once).
        check_env(env.unwrapped)
        rgb = gym.make(vid, action_mode=action_mode, render_mode="rgb_array")
        rgb.reset(seed=0)
        frame = env_render_passive_checker(rgb.unwrapped)
    messages = [str(w.message) for w in caught]
    headless = [] if display_available() else [m for m in messages if "no display" in m]
    assert len(headless) == (0 if display_available() else 1)
    assert [m for m in messages if m not in headless] == []
    assert frame is not None and frame.dtype == np.uint8


@pytest.mark.parametrize("vid", IDS)
def test_sb3_check_env_without_warnings(vid: str) -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(gym.make(vid), warn=True)
    assert [str(w.message) for w in caught] == []


# ---- Determinism, copies ----


@pytest.mark.parametrize("vid", IDS)
def test_same_seed_gives_bit_identical_rollouts(vid: str) -> None:
    for seed in (0, 1, 2):
        actions = _actions(200, seed)
        kw = dict(PAPER_MANOEUVRE) if seed == 2 else {}  # drawn by default; seed 2: the paper's
        a = _rollout(gym.make(vid, **kw), seed, 200, actions)
        b = _rollout(gym.make(vid, **kw), seed, 200, actions)
        assert data_equivalence(a, b, exact=True)


@pytest.mark.parametrize("vid", IDS)
def test_reset_with_seed_restores_everything(vid: str) -> None:
    env = gym.make(vid, action_mode="residual")
    actions = _actions(60, 5, scale=0.3)
    first = _rollout(env, 7, 60, actions)
    # Leave the env mid-episode (slider state, friction mode, metrics all changed), then repeat.
    # A drawn episode may leave the travel: go on in the next one (unseeded, so the generator
    # moves on too, and the seeded reset must restore it).
    for k in range(37):
        if any(env.step(actions[k])[2:4]):
            env.reset()
    again = _rollout(env, 7, 60, actions)
    assert data_equivalence(first, again, exact=True)


@pytest.mark.parametrize("vid", IDS)
def test_pickle_and_deepcopy_round_trips(vid: str) -> None:
    env = gym.make(vid, render_mode="rgb_array")
    env.reset(seed=3)
    for a in _actions(5, 3, scale=0.2):
        env.step(a)
    a = _actions(1, 9, scale=0.2)[0]
    for twin in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        np.testing.assert_array_equal(twin.unwrapped.state, env.unwrapped.state)
        ref = copy.deepcopy(env)
        assert data_equivalence(twin.step(a), ref.step(a), exact=True)
        np.testing.assert_array_equal(twin.render(), ref.render())
    assert data_equivalence(pickle.loads(pickle.dumps(env)).step(a), env.step(a), exact=True)


# ---- Spaces, reward, truncation ----


@pytest.mark.parametrize("vid", IDS)
def test_observations_in_space_and_reward_is_the_sum_of_its_terms(vid: str) -> None:
    env = gym.make(vid, start="random", target="random")
    space = env.observation_space
    obs, info = env.reset(seed=11)
    assert obs in space and obs.dtype == np.float32
    for a in _actions(400, 11):
        obs, reward, terminated, truncated, info = env.step(a)
        assert obs in space and obs.dtype == np.float32
        assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
        assert (
            reward
            == ((info["reward_error"] + info["reward_band"]) + info["reward_effort"])
            + info["reward_alive"]
        )
        assert tuple(k for k in info if k != "episode_metrics") == INFO_KEYS
        if terminated or truncated:
            obs, info = env.reset()


def test_alive_bonus_exceeds_the_largest_penalty() -> None:
    """With the worst errors a non-terminal step can have (wrapped angles at pi, |e3| the whole
    travel) and full actions, the reward is still positive: ending early never pays."""
    env = gym.make("PrismaticArm-v0").unwrapped
    cfg = env._cfg
    y = np.zeros(task.N_Y)
    worst = np.array([-np.pi, -np.pi, env.params.q3_max - env.params.q3_min])
    r_error, r_band = task.error_terms(*worst, cfg)
    task.reward_row(r_error, r_band, 1.0, -1.0, 1.0, False, cfg, y)
    assert y[task.Y_R_ERROR] < -1.07  # the bound is nearly reached: the check is not slack
    assert y[task.Y_REWARD] > 0.0


def test_reward_terms_follow_the_documented_formula() -> None:
    env = gym.make("PrismaticArm-v0", alive_bonus=3.0)
    env.reset(seed=0)
    a = np.array([0.5, -2.0, 0.25], dtype=np.float32)
    _, reward, terminated, _, info = env.step(a)
    e = info["errors"]
    b = np.array(metrics.SETTLING_BAND)
    ref = np.array(task.E_REF)
    expected_error = -np.sum(np.log1p(np.abs(e) / b) / np.log1p(ref / b)) / 3.0
    ac = np.clip(a.astype(np.float64), -1, 1)
    assert info["reward_error"] == pytest.approx(expected_error, rel=1e-12)
    assert info["reward_band"] == 0.0
    assert info["reward_effort"] == pytest.approx(-0.01 * np.mean(ac**2), rel=1e-12)
    assert info["reward_alive"] == (0.0 if terminated else 3.0)
    # Held on target by the built-in law, the band term pays 1 and the error term is near 0.
    env = gym.make("PrismaticArm-v0", action_mode="residual")
    env.reset(options={"state": np.r_[PAPER_TARGET, 0.0, 0.0, 0.0], "target": PAPER_TARGET})
    _, reward, _, _, info = env.step(ZERO)
    assert info["reward_band"] == 1.0
    assert -0.1 < info["reward_error"] <= 0.0


@pytest.mark.parametrize("vid", IDS)
def test_truncation_exactly_at_max_episode_steps(vid: str) -> None:
    env = EpisodeMetrics(gym.make(vid, action_mode="residual", max_episode_steps=7))
    env.reset(seed=0)
    for k in range(1, 8):
        _, _, terminated, truncated, info = env.step(ZERO)
        assert not terminated
        assert truncated == (k == 7)
        assert ("episode_metrics" in info) == (k == 7)
    m = info["episode_metrics"]
    assert m["length"] == 7 and m["overshoot"].shape == (3,) and m["settling_time"].shape == (3,)


def test_default_horizon_lets_every_baseline_settle() -> None:
    for vid in IDS:
        env = EpisodeMetrics(gym.make(vid, action_mode="residual"))
        env.reset(seed=0)
        rewards = []
        n = 0
        while True:
            _, r, terminated, truncated, info = env.step(ZERO)
            rewards.append(r)
            n += 1
            if terminated or truncated:
                break
        assert truncated and not terminated and n == MAX_EPISODE_STEPS
        m = info["episode_metrics"]
        assert np.all(m["settling_time"] < 0.9 * MAX_EPISODE_STEPS * env.unwrapped.dt), vid
        assert m["return"] == sum(rewards)  # the same sequential float64 sum
        assert m["length"] == MAX_EPISODE_STEPS
        assert info["reward_band"] == 1.0


# ---- Bad input ----


def _snapshot(env: gym.Env) -> tuple:
    u = env.unwrapped
    return (u.state, u._S.copy(), u._Y.copy(), copy.deepcopy(u.np_random.bit_generator.state))


@pytest.mark.parametrize("vid", IDS)
def test_bad_actions_raise_and_change_nothing(vid: str) -> None:
    env = gym.make(vid)
    env.reset(seed=0)
    env.step(np.array([0.1, 0.1, 0.1], dtype=np.float32))
    twin = copy.deepcopy(env)
    before = _snapshot(env)
    bad: list[Any] = [np.zeros(2), np.zeros(4), np.zeros((1, 3)), 0.5, np.float32(0.5), [], "abc"]
    for j in range(3):
        for v in (math.nan, math.inf, -math.inf):
            a = np.zeros(3, dtype=np.float32)
            a[j] = v
            bad.append(a)
    for a in bad:
        with pytest.raises(ValueError):
            env.step(a)
        after = _snapshot(env)
        np.testing.assert_array_equal(after[0], before[0])
        np.testing.assert_array_equal(after[1], before[1])
        np.testing.assert_array_equal(after[2], before[2])
        assert after[3] == before[3]
    a = np.array([0.2, -0.1, 0.05], dtype=np.float32)
    assert data_equivalence(env.step(a), twin.step(a), exact=True)


@pytest.mark.parametrize("vid", IDS)
def test_out_of_range_actions_act_as_clipped(vid: str) -> None:
    env = gym.make(vid, action_mode="residual")
    env.reset(seed=1)
    for big in (100.0, 1e308, -100.0, -1e308):
        a = np.array([big, -big, big], dtype=np.float64)
        twin = copy.deepcopy(env)
        got = env.step(a)
        ref = twin.step(np.clip(a, -1.0, 1.0))
        assert data_equivalence(got, ref, exact=True)
        assert math.isfinite(got[1])
        if got[2]:
            env.reset(seed=1)


def test_step_before_reset_and_after_termination_raise() -> None:
    raw = PrismaticArmEnv()
    with pytest.raises(RuntimeError, match="reset"):
        raw.step(ZERO)
    with pytest.raises(gym.error.ResetNeeded):
        gym.make("PrismaticArm-v0").step(ZERO)
    env = gym.make("PrismaticArm-v0")
    env.reset(seed=0)
    push = np.array([0.0, 0.0, 1.0], dtype=np.float32)  # full slider force: leaves the travel
    for _ in range(200):
        _, _, terminated, _, info = env.step(push)
        if terminated:
            break
    assert terminated and termination_reason(info) == "out_of_travel"
    assert info["status"] == dynamics.STATUS_OUT_OF_TRAVEL and status_name(info["status"]) == (
        "out_of_travel"
    )
    assert "episode_metrics" in info
    assert env.unwrapped.state[2] > env.unwrapped.params.q3_max
    for _ in range(2):
        with pytest.raises(RuntimeError, match="terminated"):
            env.step(ZERO)
    obs, _ = env.reset(seed=0)
    assert obs in env.observation_space
    env.step(ZERO)


def test_forced_blow_up_ends_visibly_and_reset_recovers() -> None:
    env = gym.make("PrismaticArm-v0", effort_limits=(1e12, 1e12, 1e12), n_substeps=1)
    obs0, _ = env.reset(seed=0)
    x0, target0 = env.unwrapped.state, env.unwrapped.target
    np.testing.assert_array_equal(x0[3:], 0.0)
    _, reward, terminated, _, info = env.step(np.ones(3, dtype=np.float32))
    assert terminated and termination_reason(info) in dynamics.STATUS_NAMES.values()
    assert termination_reason(info) != "ok"
    assert math.isfinite(reward)
    obs, _ = env.reset(seed=0)
    assert np.all(np.isfinite(obs))
    # The same drawn start (at rest) and target as before the blow-up.
    np.testing.assert_array_equal(obs, obs0)
    np.testing.assert_array_equal(env.unwrapped.state, x0)
    np.testing.assert_array_equal(env.unwrapped.target, target0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"I_C3": -0.1}, "I_C3"),
        ({"I_C3": math.nan}, "I_C3"),
        ({"I_C3": (0.2, 0.1)}, "I_C3"),
        ({"I_C3": (0.0, 0.1, 0.2)}, "I_C3"),
        ({"kinematics": "spline"}, "kinematics"),
        ({"friction": "viscous"}, "friction"),
        ({"action_mode": "torque"}, "action_mode"),
        ({"controller": "lqr"}, "controller"),
        ({"controller": "none"}, "controller"),
        ({"effort_limits": (1.0, 0.0, 1.0)}, "effort_limits"),
        ({"effort_limits": (1.0, 1.0)}, "effort_limits"),
        ({"effort_limits": (1.0, math.inf, 1.0)}, "effort_limits"),
        ({"residual_scale": 0.0}, "residual_scale"),
        ({"n_substeps": 0}, "n_substeps"),
        ({"n_substeps": 1.5}, "n_substeps"),
        ({"start": "anywhere"}, "start"),
        ({"target": "moon"}, "target"),
        ({"alive_bonus": -1.0}, "alive_bonus"),
        ({"render_mode": "ansi"}, "render_mode"),
    ],
)
def test_invalid_kwargs_raise_naming_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        PrismaticArmEnv(**kwargs)


def test_invalid_reset_options_raise_and_change_nothing() -> None:
    env = gym.make("PrismaticArm-RandomIC3-v0", start="random")
    env.reset(seed=0)
    env.step(ZERO)
    before = _snapshot(env)
    for opts in (
        {"state": np.zeros(5)},
        {"state": np.r_[0.0, 0.0, 0.2, 0.0, 0.0, 0.0]},
        {"target": (0.0, 0.0, math.nan)},
        {"target": (0.0, 0.0, -0.01)},
        {"target": "abc"},
        {"I_C3": -1.0},
        {"speed": 1.0},
    ):
        with pytest.raises(ValueError):
            env.reset(seed=1, options=opts)
        after = _snapshot(env)
        for x, y in zip(before[:3], after[:3], strict=True):
            np.testing.assert_array_equal(x, y)
        assert after[3] == before[3]
    env.step(ZERO)  # still mid-episode


# ---- Task semantics ----


def _draws_i_c3(vid: str) -> bool:
    """Whether ``vid`` draws I_C3 at every reset (a (low, high) range: RandomIC3)."""
    return isinstance(gym.spec(vid).kwargs["I_C3"], tuple)


def _draws_arm(vid: str) -> bool:
    """Whether ``vid`` draws the rest of its arm (m3, mu, mu_s) at every reset: RandomArm."""
    return any(isinstance(v, tuple) for k, v in gym.spec(vid).kwargs.items() if k != "I_C3")


def _draws(vid: str) -> int:
    """Uniforms one default reset of ``vid`` draws: I_C3 (if drawn), start (3), target (3),
    the arm's m3, mu, mu_s (3, if drawn)."""
    return int(_draws_i_c3(vid)) + 3 + 3 + 3 * int(_draws_arm(vid))


@pytest.mark.parametrize("vid", IDS)
def test_start_and_target_are_drawn_by_default_and_paper_manoeuvre_is_the_papers(
    vid: str,
) -> None:
    env = gym.make(vid)
    starts, targets = set(), set()
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        x, tgt = env.unwrapped.state, env.unwrapped.target
        # Start (at rest) and target are the documented uniforms, drawn after I_C3 (if drawn)
        # and before the rest of the arm (if drawn).
        first = int(_draws_i_c3(vid))
        u = seeding.np_random(seed)[0].random(_draws(vid))[first : first + 6]
        lo, hi = np.array(task.START_RANGE).T
        np.testing.assert_array_equal(x[:3], lo + (hi - lo) * u[:3])
        lo, hi = np.array(task.TARGET_RANGE).T
        np.testing.assert_array_equal(tgt, lo + (hi - lo) * u[3:])
        for i, (lo_i, hi_i) in enumerate(task.START_RANGE):
            assert lo_i <= x[i] <= hi_i
        for i, (lo_i, hi_i) in enumerate(task.TARGET_RANGE):
            assert lo_i <= tgt[i] <= hi_i
        np.testing.assert_array_equal(x[3:], 0.0)
        np.testing.assert_array_equal(info["target"], tgt)
        np.testing.assert_array_equal(info["errors"], x[:3] - tgt)
        assert obs[4] == np.float32(x[2])
        starts.add(tuple(x[:3]))
        targets.add(tuple(tgt))
    assert len(starts) == len(targets) == 20  # different seeds, different starts and targets
    # The same seed gives the same start and target, whatever came before.
    first = env.reset(seed=7)
    state, target = env.unwrapped.state, env.unwrapped.target
    env.reset(seed=8)
    env.reset()
    assert data_equivalence(env.reset(seed=7), first, exact=True)
    np.testing.assert_array_equal(env.unwrapped.state, state)
    np.testing.assert_array_equal(env.unwrapped.target, target)
    # PAPER_MANOEUVRE: the paper's start and target, exactly.
    env = gym.make(vid, **PAPER_MANOEUVRE)
    obs, info = env.reset(seed=123)
    np.testing.assert_array_equal(env.unwrapped.state, np.r_[PAPER_START, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(env.unwrapped.target, PAPER_TARGET)
    np.testing.assert_array_equal(info["target"], PAPER_TARGET)
    np.testing.assert_array_equal(info["errors"], np.subtract(PAPER_START, PAPER_TARGET))
    assert obs[4] == np.float32(PAPER_START[2])


@pytest.mark.parametrize("vid", IDS)
def test_registered_ids_draw_by_default_and_paper_manoeuvre_consumes_no_randomness(
    vid: str,
) -> None:
    random_ic3 = _draws_i_c3(vid)
    # The ids register no start or target: the env's defaults, which draw both.
    spec = gym.spec(vid)
    assert "start" not in spec.kwargs and "target" not in spec.kwargs
    env = gym.make(vid)
    assert env.unwrapped.start == "random" and env.unwrapped.target_mode == "random"
    for seed in (0, 1, 2_000_000):
        env.reset(seed=seed)
        ref = seeding.np_random(seed)[0]
        ref.random(_draws(vid))
        assert env.unwrapped.np_random.bit_generator.state == ref.bit_generator.state
    # With PAPER_MANOEUVRE: the same reset whatever the seed, and the generator untouched
    # (RandomIC3 draws its I_C3 only).
    env = gym.make(vid, **PAPER_MANOEUVRE)
    assert env.unwrapped.start == "paper" and env.unwrapped.target_mode == "paper"
    obs0, info0 = env.reset(seed=0)
    ic3s = set()
    for reset_seed in (0, 1, 2_000_000, None):
        obs, info = env.reset(seed=reset_seed)
        np.testing.assert_array_equal(obs, obs0)
        np.testing.assert_array_equal(info["errors"], info0["errors"])
        np.testing.assert_array_equal(info["target"], PAPER_TARGET)
        np.testing.assert_array_equal(env.unwrapped.state, np.r_[PAPER_START, 0.0, 0.0, 0.0])
        np.testing.assert_array_equal(env.unwrapped.target, PAPER_TARGET)
        ic3s.add(info["I_C3"])
        if reset_seed is not None:
            ref = seeding.np_random(reset_seed)[0]
            if random_ic3:
                ref.random(1 + 3 * int(_draws_arm(vid)))
            assert env.unwrapped.np_random.bit_generator.state == ref.bit_generator.state
    assert len(ic3s) == (4 if random_ic3 else 1)
    if not random_ic3:  # nor does an unseeded reset move it
        before = copy.deepcopy(env.unwrapped.np_random.bit_generator.state)
        assert data_equivalence(env.reset(), (obs0, info0), exact=True)
        assert env.unwrapped.np_random.bit_generator.state == before


def test_random_start_target_and_i_c3_stay_in_their_ranges() -> None:
    env = gym.make("PrismaticArm-RandomIC3-v0", start="random", target="random")
    seen = set()
    for seed in range(40):
        _, info = env.reset(seed=seed)
        u = env.unwrapped
        x, tgt = u.state, u.target
        assert RANDOM_I_C3_RANGE[0] <= info["I_C3"] <= RANDOM_I_C3_RANGE[1]
        assert u.params.I_C3 == info["I_C3"] == u._P[0, 7]
        seen.add(info["I_C3"])
        for i, (lo, hi) in enumerate(task.START_RANGE):
            assert lo <= x[i] <= hi
        for i, (lo, hi) in enumerate(task.TARGET_RANGE):
            assert lo <= tgt[i] <= hi
        np.testing.assert_array_equal(x[3:], 0.0)
    assert len(seen) == 40
    # Fixed variants never draw I_C3.
    fixed = gym.make("PrismaticArm-IC3-0.10-v0")
    assert fixed.reset(seed=0)[1]["I_C3"] == 0.10


def test_reset_options_set_state_target_and_i_c3_exactly() -> None:
    env = gym.make("PrismaticArm-RandomIC3-v0", start="random", target="random")
    x0 = np.array([0.3, -0.2, 0.05, 0.1, 0.0, -0.02])
    tgt = np.array([0.5, 0.4, 0.07])
    _, info = env.reset(seed=0, options={"state": x0, "target": tgt, "I_C3": 0.123})
    np.testing.assert_array_equal(env.unwrapped.state, x0)
    np.testing.assert_array_equal(env.unwrapped.target, tgt)
    assert env.unwrapped.params.I_C3 == 0.123 == info["I_C3"]


def test_effort_mode_applies_clipped_action_times_limits() -> None:
    env = gym.make("PrismaticArm-v0", effort_limits=(2.0, 1.0, 3.0))
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.5, -3.0, 0.25], dtype=np.float32))
    np.testing.assert_array_equal(info["efforts"], [1.0, -1.0, 0.75])


def _baseline_loop(
    params: ArmParams,
    law: str,
    n: int,
    start: Any = PAPER_START,
    target: Any = PAPER_TARGET,
    until_failure: bool = False,
) -> tuple[np.ndarray, np.ndarray, int]:
    """States and end-of-step efforts of the continuous-time baseline from ``start`` (at rest)
    to ``target`` (default: the paper's manoeuvre), straight on the kernel, and the last step's
    status. Every step must be OK, unless ``until_failure``: then the loop ends with the first
    step that is not."""
    P = params.packed()
    C = pack_law(law, target=np.asarray(target, dtype=np.float64))  # type: ignore[arg-type]
    x = np.array([*start, 0.0, 0.0, 0.0])
    mode = float(dynamics.initial_mode(params, 0.0))
    out = np.zeros(integrate.N_OUT)
    xs = np.empty((n, 6))
    efforts = np.empty((n, 3))
    for k in range(n):
        mode, status = integrate.step(P, C, x, mode, np.zeros(3), 0.01, 1, out)
        xs[k] = x
        efforts[k] = out[integrate.O_M01 : integrate.O_F23 + 1]
        if status != dynamics.STATUS_OK:
            assert until_failure, dynamics.STATUS_NAMES[status]
            return xs[: k + 1], efforts[: k + 1], status
    return xs, efforts, dynamics.STATUS_OK


@pytest.mark.parametrize("controller", ["exact", "paper"])
@pytest.mark.parametrize("vid", [v for v in IDS if "Random" not in v])
def test_zero_residual_reproduces_the_continuous_baseline_bitwise(
    vid: str, controller: str
) -> None:
    n = 600
    env = gym.make(vid, action_mode="residual", controller=controller)
    env.reset(seed=0)  # a drawn start (at rest) and target
    arm = env.unwrapped
    xs, efforts, status = _baseline_loop(
        arm.params, controller, n, arm.state[:3], arm.target, until_failure=True
    )
    # (The printed law sags in the chain reading; from some starts its slider then chatters past
    # the event limit: the env must end the episode on the same step, with the same status.)
    for k in range(len(xs)):
        _, _, terminated, _, info = env.step(ZERO)
        np.testing.assert_array_equal(arm.state, xs[k])
        failed = status != dynamics.STATUS_OK and k == len(xs) - 1
        # A failed step reports no outputs: 0, never NaN (the kernel's are NaN there).
        np.testing.assert_array_equal(info["efforts"], np.zeros(3) if failed else efforts[k])
        assert terminated == failed, k
    if status != dynamics.STATUS_OK:
        assert controller == "paper"
        assert termination_reason(info) == dynamics.STATUS_NAMES[status]


def test_table1_cross_check_through_episode_metrics() -> None:
    # The paper's setting: its kinematic reading, friction and controller, continuous-time law.
    env = gym.make(
        "PrismaticArm-IC3-0.05-v0",
        kinematics="paper",
        friction="paper",
        controller="paper",
        action_mode="residual",
        **PAPER_MANOEUVRE,
    )
    env.reset(seed=0)
    truncated = False
    while not truncated:
        _, _, terminated, truncated, info = env.step(ZERO)
        assert not terminated
    m = env.unwrapped.episode_metrics()  # truncation: the TimeLimit ended it, ask the env
    assert m["overshoot"][1] == pytest.approx(0.0207, abs=1e-4)  # Table 1: e2max = 0.02
    assert m["settling_time"][1] == pytest.approx(7.42, abs=1e-9)  # Table 1: ts2 = 7.42 s


def test_default_effort_limits_contain_every_baseline() -> None:
    limits = np.array(task.DEFAULT_EFFORT_LIMITS)
    ic3s = sorted(
        {float(v.kwargs["I_C3"]) for v in VARIANTS if "Random" not in v.id} | set(RANDOM_I_C3_RANGE)
    )
    worst = np.zeros(3)
    models: tuple[tuple[Any, Any], ...] = (("paper", "paper"), ("chain", "coulomb"))
    laws: tuple[Any, ...] = ("paper", "exact")
    for kinematics, friction in models:
        for law in laws:
            for ic3 in ic3s:
                p = ArmParams(I_C3=ic3, kinematics=kinematics, friction=friction)
                d0 = dynamics.forward_dynamics(
                    p, PAPER_START, (0.0, 0.0, 0.0), mode=0, control=pack_law(law)
                )
                _, efforts, _ = _baseline_loop(p, law, MAX_EPISODE_STEPS)
                worst = np.maximum(worst, np.abs(np.vstack([efforts, d0.efforts])).max(axis=0))
    assert np.all(worst <= limits), worst
    # The documented margin: the limits are about twice the worst baseline effort.
    assert np.all(worst >= 0.4 * limits), worst


def test_batch_rows_equal_single_rows() -> None:
    """The task functions are batch-first: three rows in one call equal three one-row calls."""
    envs = [gym.make(v, start="random", target="random").unwrapped for v in IDS[1:4]]
    for i, e in enumerate(envs):
        e.reset(seed=i)
    P = np.vstack([e._P for e in envs])
    C = np.vstack([e._C for e in envs])
    X = np.vstack([e._X for e in envs])
    S = np.vstack([e._S for e in envs])
    A = _actions(3, 0).astype(np.float64)
    Y = np.zeros((3, task.N_Y))
    obs = np.empty((3, task.OBS_DIM), dtype=np.float32)
    assert task.step_batch(P, C, X, S, A, Y, obs, envs[0]._cfg) == -1
    for i, e in enumerate(envs):
        o, r, *_ = e.step(A[i])
        np.testing.assert_array_equal(obs[i], o)
        np.testing.assert_array_equal(X[i], e._X[0])
        np.testing.assert_array_equal(S[i], e._S[0])
        assert Y[i, task.Y_REWARD] == r
    A[1, 2] = math.nan
    assert task.step_batch(P, C, X, S, A, Y, obs, envs[0]._cfg) == 1


# ---- Property test ----


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    vid=st.sampled_from(IDS),
    action_mode=st.sampled_from(["effort", "residual"]),
    randomize=st.booleans(),
    seed=st.integers(0, 2**31 - 1),
    actions=st.lists(
        st.lists(st.floats(-1e6, 1e6, allow_nan=False, width=32), min_size=3, max_size=3),
        min_size=1,
        max_size=40,
    ),
)
def test_random_actions_never_give_non_finite_observations(
    vid: str, action_mode: str, randomize: bool, seed: int, actions: list[list[float]]
) -> None:
    kw = {} if randomize else dict(PAPER_MANOEUVRE)  # drawn by default
    env = gym.make(vid, action_mode=action_mode, **kw)
    obs, _ = env.reset(seed=seed)
    space = env.observation_space
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array(a, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and obs in space
        assert math.isfinite(reward)
        assert np.all(np.isfinite(info["errors"])) and np.all(np.isfinite(info["efforts"]))
        if terminated or truncated:
            obs, _ = env.reset()
            assert obs in space


# ---- Worker processes ----


def test_make_inside_a_fresh_subprocvecenv_worker() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # "spawn": a fresh interpreter that has not imported prismatic_arm; the module prefix does.
    venv = make_vec_env(
        "prismatic_arm:PrismaticArm-RandomIC3-v0",
        n_envs=1,
        seed=0,
        vec_env_cls=SubprocVecEnv,
        vec_env_kwargs={"start_method": "spawn"},
    )
    try:
        obs = venv.reset()
        assert obs.shape == (1, task.OBS_DIM)
        for _ in range(5):
            obs, rewards, dones, infos = venv.step(np.zeros((1, 3), dtype=np.float32))
        assert np.all(np.isfinite(obs)) and "N" in infos[0]
    finally:
        venv.close()


def test_plain_id_in_spawned_workers_of_a_training_script(tmp_path: Path) -> None:
    """A script that imports prismatic_arm: its spawn workers re-import it, so plain ids work."""
    script = tmp_path / "train.py"
    script.write_text(
        "import numpy as np\n"
        "import prismatic_arm  # noqa: F401\n"
        "from stable_baselines3.common.env_util import make_vec_env\n"
        "from stable_baselines3.common.vec_env import SubprocVecEnv\n"
        "if __name__ == '__main__':\n"
        "    venv = make_vec_env('PrismaticArm-v0', n_envs=1, vec_env_cls=SubprocVecEnv,\n"
        "                        vec_env_kwargs={'start_method': 'spawn'})\n"
        "    venv.reset()\n"
        "    obs, *_ = venv.step(np.zeros((1, 3), dtype=np.float32))\n"
        "    venv.close()\n"
        "    print('ok', obs.shape)\n",
        encoding="utf-8",
    )
    proc = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=180, cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    assert "ok (1, 11)" in proc.stdout


# ---- Info layout: what every RL library can batch ----


def _layout(info: dict[str, Any]) -> list[tuple[str, str, tuple[int, ...]]]:
    """(key, dtype, shape) of every info value but the end-only episode metrics."""
    out = []
    for key, value in info.items():
        if key == "episode_metrics":
            continue
        assert isinstance(value, (np.ndarray, np.generic)), (key, type(value))
        out.append((key, value.dtype.str, value.shape))
    return out


@pytest.mark.parametrize("vid", IDS)
def test_every_step_and_reset_has_the_same_flat_numeric_finite_info(vid: str) -> None:
    env = EpisodeMetrics(gym.make(vid, start="random", target="random", max_episode_steps=60))
    obs, info = env.reset(seed=5)
    layout = _layout(info)
    assert [k for k, _, _ in layout] == list(INFO_KEYS)
    assert dict((k, (d, s)) for k, d, s in layout)["status"] == (np.dtype(np.int8).str, ())
    ends = 0
    for a in _actions(300, 5):
        obs, reward, terminated, truncated, info = env.step(a)
        assert _layout(info) == layout
        assert all(np.all(np.isfinite(v)) for k, v in info.items() if k != "episode_metrics")
        assert terminated == (info["status"] != 0)
        if terminated or truncated:
            ends += 1
            m = info["episode_metrics"]
            assert {k: type(v) for k, v in m.items()} == {
                "overshoot": np.ndarray,
                "settling_time": np.ndarray,
                "return": np.float64,
                "length": np.int64,
            }
            obs, info = env.reset()
            assert _layout(info) == layout
            assert info["status"] == 0 and not info["p_defined"] and info["N"] == 0.0
    assert ends >= 3


def test_status_codes_decode_and_name_the_termination() -> None:
    assert [status_name(c) for c in range(7)] == [dynamics.STATUS_NAMES[c] for c in range(7)]
    assert status_name(np.int8(1)) == "out_of_travel" == status_name(np.array(1))
    for bad in (7, -1, 1.5, "ok", None):
        with pytest.raises(ValueError, match="status code"):
            status_name(bad)
    env = gym.make("PrismaticArm-v0")
    _, info = env.reset(seed=0)
    assert termination_reason(info) is None


def test_an_undone_step_reports_zero_outputs_not_nan() -> None:
    env = gym.make("PrismaticArm-v0")
    env.reset(seed=0, options={"state": [0.5, 0.8, 0.05, 1e5, 0.0, 0.0]})  # blows up at once
    _, reward, terminated, _, info = env.step(ZERO)
    assert terminated and info["status"] == dynamics.STATUS_NONFINITE
    assert not info["p_defined"]
    for key in ("N", "p", "friction_force"):
        assert info[key] == 0.0, key
    assert np.all(np.isfinite(info["efforts"])) and np.all(np.isfinite(info["errors"]))
    assert math.isfinite(reward)
    assert np.isnan(env.unwrapped._Y[0, integrate.O_P])  # the kernel's own row keeps its NaN


def test_a_blow_up_terminates_as_nonfinite_not_as_painleve() -> None:
    # At the default parameters, 1e5 rad/s overflows the right-hand side within the first
    # step; the sliding solve used to call its NaN inputs a Painlevé inconsistency.
    for action_mode in ("effort", "residual"):
        env = gym.make("PrismaticArm-v0", action_mode=action_mode)
        env.reset(seed=0, options={"state": [0.5, 0.8, 0.05, 1e5, 0.0, 0.0]})
        for _ in range(5):
            _, _, terminated, _, info = env.step(ZERO)
            if terminated:
                break
        assert terminated
        assert termination_reason(info) in ("nonfinite", "out_of_travel"), action_mode
    env = gym.make("PrismaticArm-v0")
    env.reset(seed=0, options={"state": [0.5, 0.8, 0.05, 1e5, 0.0, 0.0]})
    _, _, terminated, _, info = env.step(ZERO)
    assert terminated and termination_reason(info) == "nonfinite"
    # The solve itself: a non-finite input while sliding is reported as such.
    P = ArmParams().packed()
    out = dynamics._accel(P, np.zeros(11), 0.3, 1.2, math.inf, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0)
    assert out[-1] == dynamics.STATUS_NONFINITE


# ---- Inputs as strict as the spaces say ----


@pytest.mark.parametrize(
    "action",
    [
        ["0.5", "0", "0"],
        np.array(["0.5", "0", "0"]),
        np.array([b"1", b"0", b"0"]),
        "0.5 0 0",
        np.array([0.5 + 1e-3j, 0.0, 0.0]),
        [0.5 + 0j, 0.0, 0.0],
        {"M_c01": 0.5, "M_c12": 0.0, "F_c23": 0.0},
        {0: 0.5, 1: 0.0, 2: 0.0},
        None,
        [[0.5], [0.0, 0.0], 0.0],
        [object(), 0.0, 0.0],
        np.array([0.5, 0.0, 0.0], dtype=object),
    ],
)
def test_actions_that_are_not_real_numbers_raise_valueerror(action: Any) -> None:
    env = gym.make("PrismaticArm-v0")
    env.reset(seed=0)
    before = _snapshot(env)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning: nothing is cast silently
        with pytest.raises(ValueError, match="action"):
            env.step(action)
    after = _snapshot(env)
    np.testing.assert_array_equal(after[0], before[0])
    np.testing.assert_array_equal(after[1], before[1])


def test_integer_and_bool_actions_step_as_their_float_values() -> None:
    env = gym.make("PrismaticArm-v0")
    for a in (np.array([1, 0, -1]), [1, 0, -1], np.array([True, False, False]), (1, 0, 0)):
        env.reset(seed=0)
        twin = copy.deepcopy(env)
        assert data_equivalence(env.step(a), twin.step(np.asarray(a, dtype=np.float32)), exact=True)


def test_check_action_gives_a_fresh_c_contiguous_float64_copy() -> None:
    # The fast path for arrays of the right shape and the general path for everything else:
    # both give the same values as a fresh float64 copy, never a view of the caller's array.
    from prismatic_arm.env import check_action

    base = np.arange(12, dtype=np.float32).reshape(4, 3) / 7
    cases = [
        (np.array([0.25, -1.0, 3.0], dtype=np.float32), (3,)),
        (np.array([1, 0, -1], dtype=np.int16), (3,)),
        (np.array([True, False, True]), (3,)),
        (np.asfortranarray(base), (4, 3)),  # Fortran order in, C order out
        (base[::-1], (4, 3)),  # a strided view
        (base.astype(np.float64), (4, 3)),  # float64 already: still a copy
        (np.ma.masked_array(base), (4, 3)),  # an ndarray subclass: the general path
        ([0.5, 0.0, -0.5], (3,)),
    ]
    for action, shape in cases:
        a = check_action(action, shape)
        assert type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous
        assert a.shape == shape
        np.testing.assert_array_equal(a, np.asarray(action, dtype=np.float64))
        if isinstance(action, np.ndarray):
            assert not np.shares_memory(a, action)
    with pytest.raises(ValueError, match="shape"):
        check_action(np.zeros(4, dtype=np.float32), (3,))
    with pytest.raises(ValueError, match="real numbers"):
        check_action(np.zeros(3, dtype=np.complex64), (3,))


@pytest.mark.parametrize("options", [[("state", [0.1] * 6)], "state", 3, ["I_C3"], (1, 2)])
def test_reset_options_that_are_not_a_dict_raise_naming_options(options: Any) -> None:
    env = gym.make("PrismaticArm-v0")
    with pytest.raises(ValueError, match=r"options"):
        env.reset(options=options)


@pytest.mark.parametrize("q1", [7.0, -4.0, 1e6 + 0.25, 1e15, -1e50, 1.7e308])
def test_reset_state_angles_are_reduced_to_minus_pi_pi(q1: float) -> None:
    env = gym.make("PrismaticArm-v0", action_mode="residual")
    env.reset(seed=0, options={"state": [q1, q1, 0.05, 0.0, 0.0, 0.0]})
    wrapped = env.unwrapped.state[:2]
    assert np.all((-math.pi <= wrapped) & (wrapped < math.pi))
    assert math.isclose(math.remainder(q1, 2 * math.pi), wrapped[0], abs_tol=1e-15) or (
        math.isclose(abs(wrapped[0]), math.pi)
    )
    # The same motion as a reset at the reduced angles, and correct physics (status ok).
    twin = gym.make("PrismaticArm-v0", action_mode="residual")
    twin.reset(seed=0, options={"state": [*wrapped, 0.05, 0.0, 0.0, 0.0]})
    for _ in range(50):
        a, b = env.step(ZERO), twin.step(ZERO)
        assert data_equivalence(a, b, exact=True)
        assert a[4]["status"] == 0
    # Angles already inside are kept bit for bit.
    env.reset(options={"state": [-math.pi, 3.0, 0.05, 0.0, 0.0, 0.0]})
    np.testing.assert_array_equal(env.unwrapped.state[:2], [-math.pi, 3.0])


def test_alive_bonus_is_bounded_so_that_returns_stay_finite() -> None:
    for bad in (1e308, 1e6 * (1 + 1e-12), math.inf):
        with pytest.raises(ValueError, match="alive_bonus"):
            gym.make("PrismaticArm-v0", alive_bonus=bad)
    env = EpisodeMetrics(
        gym.make("PrismaticArm-v0", action_mode="residual", alive_bonus=1e6, max_episode_steps=20)
    )
    env.reset(seed=0)
    for _ in range(20):
        _, reward, terminated, truncated, info = env.step(ZERO)
    assert truncated and math.isfinite(info["episode_metrics"]["return"])


# The seeds of the substep claim: 200 episodes per scale take about 5 s (one process, 2 cores).
SUBSTEP_SEEDS = 200


@pytest.mark.parametrize(("scale", "bound"), [(0.05, 2e-7), (0.3, 5e-6)])
def test_one_and_32_substeps_agree_as_the_docstring_says(scale: float, bound: float) -> None:
    """Residual mode, random residuals uniform in +-scale of the limits, 3 s (or until the slider
    leaves its travel), SUBSTEP_SEEDS seeds: max |q_1 - q_32| over q1, q2 (rad). Measured over
    200 seeds: 1.08e-7 at 0.05 and 3.33e-6 at 0.3 (over the first 10: 8.6e-8 and 3.2e-6), so
    the docstring's bounds hold with room for seeds beyond these."""
    envs = {n: gym.make("PrismaticArm-v0", action_mode="residual", n_substeps=n) for n in (1, 32)}
    worst = 0.0
    for seed in range(SUBSTEP_SEEDS):
        qs = []
        for n_sub in (1, 32):
            env = envs[n_sub]
            env.reset(seed=seed)
            rng = np.random.default_rng(seed)
            q = []
            for _ in range(300):
                a = (rng.uniform(-1, 1, 3) * scale).astype(np.float32)
                _, _, terminated, _, _ = env.step(a)
                q.append(env.unwrapped.state[:2])
                if terminated:
                    break
            qs.append(np.array(q))
        k = min(len(qs[0]), len(qs[1]))
        worst = max(worst, float(np.abs(qs[0][:k] - qs[1][:k]).max()))
    assert worst < bound
    assert worst > bound / 20  # the figure is measured, not a loose bound
    assert f"{bound:.0e}".replace("e-0", "e-") in (PrismaticArmEnv.__doc__ or "")


def test_gymnasiums_wrappers_run_on_the_env_and_see_the_same_episodes() -> None:
    env = gym.make("PrismaticArm-v0", max_episode_steps=30)
    env = gym.wrappers.RecordEpisodeStatistics(env)
    env = gym.wrappers.ClipAction(env)
    env = gym.wrappers.NormalizeObservation(env)
    env = gym.wrappers.NormalizeReward(env)
    env.reset(seed=0)
    ends = 0
    for a in _actions(200, 0, scale=2.0):
        obs, reward, terminated, truncated, info = env.step(a)
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
        if terminated or truncated:
            m = info.get("episode_metrics", env.unwrapped.episode_metrics())
            assert info["episode"]["l"] == m["length"]
            assert info["episode"]["r"] == pytest.approx(float(m["return"]), rel=1e-6)
            ends += 1
            env.reset()
    assert ends >= 5


def test_constructors_show_the_settings_as_their_signature() -> None:
    """Both envs take the settings as keyword arguments; help() and editors see them."""
    import dataclasses
    import inspect

    from prismatic_arm.settings import EnvSettings
    from prismatic_arm.vector import PrismaticArmVectorEnv

    names = [f.name for f in dataclasses.fields(EnvSettings) if f.init]
    for cls in (PrismaticArmEnv, PrismaticArmVectorEnv):
        params = inspect.signature(cls).parameters
        assert [n for n in params if n in names] == names
        assert params["bearing_length"].default == 0.026
        assert params["bearing_length"].kind is inspect.Parameter.KEYWORD_ONLY
