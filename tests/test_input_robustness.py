"""Bad input refused where it enters, before any state changes, and one rule for every angle.

Each refused call is made on one env while a twin, made and driven alike, is not called: both
then step on together, and every observation, reward, info and state must stay bit for bit the
same (the refused call changed nothing, the generator included).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence

import prismatic_arm
from prismatic_arm import dynamics, task
from prismatic_arm.env import PrismaticArmEnv, check_state_option, status_name, wrap_angles
from prismatic_arm.params import MAX_MAGNITUDE, MIN_MAGNITUDE, ArmParams, RPChainParams
from prismatic_arm.scenario import TARGET_RANGE
from prismatic_arm.settings import EnvSettings
from prismatic_arm.vector import make_vec

_ = prismatic_arm  # registers the ids
TWO_PI = 2.0 * math.pi
N_ENVS = 3


def _state(env: Any) -> np.ndarray:
    """The state (6,) of a single env, or the states (N, 6) of a vector env."""
    inner = env.unwrapped
    return inner.states if hasattr(inner, "states") else inner.state


def _target(env: Any) -> np.ndarray:
    """The target (3,) of a single env, or the targets (N, 3) of a vector env."""
    inner = env.unwrapped
    return inner.targets if hasattr(inner, "targets") else inner.target


def _same_steps(a: Any, b: Any, actions: np.ndarray) -> None:
    """Step a and b on the same actions: every output (and the state) bit for bit the same."""
    for act in actions:
        out_a, out_b = a.step(act), b.step(act)
        assert data_equivalence(out_a, out_b, exact=True)
        assert np.array_equal(_state(a), _state(b))


def _twins(vector: bool) -> tuple[Any, Any, np.ndarray]:
    """Two envs made and reset alike (single, or vector of N_ENVS), and actions for them."""
    rng = np.random.default_rng(7)
    if vector:
        envs = [make_vec("PrismaticArm-RandomIC3-v0", N_ENVS) for _ in range(2)]
        actions = rng.uniform(-0.3, 0.3, (8, N_ENVS, 3)).astype(np.float32)
    else:
        envs = [gym.make("PrismaticArm-RandomIC3-v0") for _ in range(2)]
        actions = rng.uniform(-0.3, 0.3, (8, 3)).astype(np.float32)
    for env in envs:
        env.reset(seed=3)
    return envs[0], envs[1], actions


def _refused(call: Callable[[], Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()


# ---- Reset options: strings of digits are not numbers ----

DIGIT_OPTIONS = [
    ({"state": ["0.1", "0.2", "0.05", "0", "0", "0"]}, r"options\['state'\]"),
    ({"state": np.array(["0.1", "0.2", "0.05", "0", "0", "0"])}, r"options\['state'\]"),
    ({"target": ("1", "1", "0.05")}, r"options\['target'\]"),
    ({"target": np.array(["1", "1", "0.05"])}, r"options\['target'\]"),
    ({"target": [1.0, "1", 0.05]}, r"options\['target'\]"),
    ({"I_C3": "0.1"}, r"options\['I_C3'\]"),
]


@pytest.mark.parametrize(("options", "match"), DIGIT_OPTIONS)
def test_single_env_refuses_reset_options_of_digit_strings_and_changes_nothing(
    options: dict[str, Any], match: str
) -> None:
    env, twin, actions = _twins(vector=False)
    _same_steps(env, twin, actions[:3])
    _refused(lambda: env.reset(seed=11, options=options), match)
    _same_steps(env, twin, actions[3:])


def _per_row(options: dict[str, Any]) -> dict[str, Any]:
    """The vector env's row-by-row form of an option: one row per sub-env."""
    ((name, value),) = options.items()
    if name == "I_C3":
        return {name: [value] * N_ENVS}
    return {name: np.stack([np.asarray(value, dtype=object)] * N_ENVS)}


@pytest.mark.parametrize(("options", "match"), DIGIT_OPTIONS)
@pytest.mark.parametrize("rows", [False, True], ids=["shared", "per_row"])
def test_vector_env_refuses_reset_options_of_digit_strings_and_changes_nothing(
    options: dict[str, Any], match: str, rows: bool
) -> None:
    venv, twin, actions = _twins(vector=True)
    _same_steps(venv, twin, actions[:3])
    opts = _per_row(options) if rows else options
    _refused(lambda: venv.reset(seed=11, options=opts), match)
    _same_steps(venv, twin, actions[3:])


def test_check_state_option_still_takes_every_real_dtype() -> None:
    for value in ([0, 1, 0.05], np.array([0.0, 1.0, 0.05], np.float32), (np.int64(1), 1, 0.05)):
        assert check_state_option("target", value, 3, 0.0, 0.125).dtype == np.float64


# ---- Angles: the target follows the state's rule ----


def test_target_angles_are_reduced_as_state_angles_are() -> None:
    """The same function (exact for every finite angle) reduces both, to [-pi, pi)."""
    env = gym.make("PrismaticArm-v0").unwrapped
    for angle in (1.0 + TWO_PI, -1.0 - 3 * TWO_PI, math.pi, 60.0, 1e15, -1e300, 3.0):
        expected = np.array([angle, angle, 0.05])
        wrap_angles(expected)
        assert -math.pi <= expected[0] < math.pi
        assert (
            expected[0] == math.remainder(angle, TWO_PI)
            or expected[0] == math.remainder(angle, TWO_PI) - TWO_PI
        )
        env.reset(
            seed=0, options={"target": (angle, angle, 0.05), "state": (angle, angle, 0.05, 0, 0, 0)}
        )
        assert np.array_equal(env.target, expected)
        assert np.array_equal(env.state[:2], expected[:2])


def test_the_task_draws_its_targets_inside_the_reduced_range() -> None:
    """The drawn targets need no reduction: their range lies inside [-pi, pi)."""
    for lo, hi in TARGET_RANGE[:2]:
        assert -math.pi <= lo <= hi < math.pi
    env = gym.make("PrismaticArm-RandomIC3-v0").unwrapped
    for seed in range(20):
        env.reset(seed=seed)
        t = env.target.copy()
        wrap_angles(t)
        assert np.array_equal(t, env.target)


@pytest.mark.parametrize("vector", [False, True], ids=["single", "vector"])
def test_a_target_one_turn_away_is_the_same_target(vector: bool) -> None:
    """Residual mode (the in-the-loop law): the target 1 + 2 pi rad does not turn the arm a full
    revolution; it steps within a few ulps of the target 1 rad (1 + 2 pi - 2 pi rounds to within
    one ulp of 1; a revolution would differ by radians)."""
    start = (0.5, 0.8, 0.05, 0.0, 0.0, 0.0)
    far = {"state": start, "target": (1.0 + TWO_PI, 1.0 - TWO_PI, 0.06)}
    near = {"state": start, "target": (1.0, 1.0, 0.06)}
    if vector:
        a, b = (make_vec("PrismaticArm-v0", 2, action_mode="residual") for _ in range(2))
        zero = np.zeros((2, 3), np.float32)
    else:
        a, b = (gym.make("PrismaticArm-v0", action_mode="residual") for _ in range(2))
        zero = np.zeros(3, np.float32)
    a.reset(seed=0, options=far)
    b.reset(seed=0, options=near)
    assert np.allclose(_target(a), _target(b), rtol=0, atol=1e-15)
    for _ in range(200):
        *_, info_a = a.step(zero)
        *_, info_b = b.step(zero)
        assert np.allclose(_state(a), _state(b), rtol=0, atol=1e-9)
        assert np.allclose(info_a["errors"], info_b["errors"], rtol=0, atol=1e-9)


def test_a_huge_target_angle_is_reduced_exactly_and_the_episode_goes_on() -> None:
    """1e15 rad: reduced exactly (math.remainder), so errors stay within [-pi, pi) and the arm
    settles on the reduced target, status "ok" throughout."""
    env = gym.make("PrismaticArm-v0", action_mode="residual").unwrapped
    q1f = math.remainder(1e15, TWO_PI)
    env.reset(seed=0, options={"state": (0.5, 0.8, 0.05, 0, 0, 0), "target": (1e15, 0.8, 0.05)})
    assert env.target[0] == q1f
    for _ in range(1000):
        *_, info = env.step(np.zeros(3, np.float32))
        assert status_name(info["status"]) == "ok"
        assert np.all(np.abs(info["errors"][:2]) <= math.pi)
    assert abs(info["errors"][0]) < 1e-3  # settled on the reduced target


@pytest.mark.parametrize("vector", [False, True], ids=["single", "vector"])
def test_the_law_turns_the_short_way_across_pi(vector: bool) -> None:
    """Start at q1 = 3 rad, target -3 rad: 0.28 rad away across pi, 6 rad the other way. The
    in-the-loop law reads the wrapped error, as the reward does: q1 rises through pi (the short
    way) and never goes down towards 0."""
    opts = {"state": (3.0, 0.8, 0.05, 0, 0, 0), "target": (-3.0, 0.8, 0.05)}
    if vector:
        env = make_vec("PrismaticArm-v0", 1, action_mode="residual")
        zero = np.zeros((1, 3), np.float32)
    else:
        env = gym.make("PrismaticArm-v0", action_mode="residual")
        zero = np.zeros(3, np.float32)
    env.reset(seed=0, options=opts)
    q1 = []
    for _ in range(300):
        env.step(zero)
        q1.append(np.atleast_2d(_state(env))[0, 0])
    q1 = np.array(q1)
    assert q1.min() > 2.9  # never the long way
    assert q1[-1] > math.pi  # through pi
    assert abs(dynamics.entry._sign(0.0)) == 0.0  # the kernel is importable (compiled)
    e = np.array([q1[-1] - (-3.0), 0.0, 0.0])
    wrap_angles(e)
    assert abs(e[0]) < 1e-2  # near the target, 2 pi - 6 rad on


# ---- Parameter magnitudes: every parameter the kernel divides by ----

# The fields of ArmParams that are lengths or masses (the kernel divides by det M and by l).
POSITIVE = ("L1", "L2", "m1", "m2", "m3", "bearing_length")
INERTIAS = ("I_C1", "I_C2", "I_C3")
SUBNORMAL = 5e-324


@pytest.mark.parametrize("name", POSITIVE)
@pytest.mark.parametrize("value", [SUBNORMAL, 1e-310, 1e-300, MIN_MAGNITUDE / 2, 2 * MAX_MAGNITUDE])
def test_lengths_and_masses_outside_their_range_are_refused_naming_it(
    name: str, value: float
) -> None:
    with pytest.raises(ValueError, match=rf"^{name} must be >= 1e-06 and <= 1e\+12 (m|kg), got"):
        ArmParams(**{name: value})


@pytest.mark.parametrize("name", INERTIAS)
def test_inertias_may_be_zero_but_not_huge(name: str) -> None:
    assert getattr(ArmParams(**{name: 0.0}), name) == 0.0
    assert getattr(ArmParams(**{name: SUBNORMAL}), name) == SUBNORMAL  # nothing divides by it
    with pytest.raises(ValueError, match=rf"^{name} must be >= 0 and <= 1e\+12 kg·m², got"):
        ArmParams(**{name: 1e300})


@pytest.mark.parametrize("name", POSITIVE)
def test_the_range_ends_are_valid_and_give_finite_physics(name: str) -> None:
    """At both ends of the range, under bearing friction, a sliding state's N, N1, N2 and
    accelerations are finite (a subnormal bearing length made them inf or NaN)."""
    for value in (MIN_MAGNITUDE, MAX_MAGNITUDE):
        params = ArmParams(friction="bearing", I_C3=0.1, **{name: value})
        d = dynamics.forward_dynamics(params, (0.3, 0.7, 0.05), (0.5, -1.0, 0.2), (0.1, 0.2, 0.3))
        assert np.all(np.isfinite(d.qdd)), (name, value, d)
        assert np.isfinite(d.N) and np.all(np.isfinite(d.contact_forces)), (name, value, d)


def test_rp_chain_params_name_their_own_parameter_and_range() -> None:
    with pytest.raises(ValueError, match=r"^bearing_length must be >= 1e-06 and <= 1e\+12 m"):
        RPChainParams(bearing_length=SUBNORMAL)
    with pytest.raises(ValueError, match=r"^L must be >= 1e-06"):
        RPChainParams(L=SUBNORMAL)
    with pytest.raises(ValueError, match=r"^m2 must be >= 1e-06"):
        RPChainParams(m2=1e300)


@pytest.mark.parametrize("friction", ["bearing", "coulomb", "none"])
def test_env_refuses_a_subnormal_bearing_length(friction: str) -> None:
    with pytest.raises(ValueError, match="bearing_length"):
        gym.make("PrismaticArm-v0", friction=friction, bearing_length=SUBNORMAL)
    with pytest.raises(ValueError, match="bearing_length"):
        make_vec("PrismaticArm-v0", 2, friction=friction, bearing_length=SUBNORMAL)


def test_the_settings_i_c3_range_follows_the_parameters_range() -> None:
    with pytest.raises(ValueError, match="I_C3"):
        EnvSettings(I_C3=(0.0, 1e300))
    with pytest.raises(ValueError, match="I_C3"):
        EnvSettings(I_C3=1e300)


@pytest.mark.parametrize("vector", [False, True], ids=["single", "vector"])
@pytest.mark.parametrize("value", [1e300, -1.0, math.nan, "0.1"])
def test_a_reset_i_c3_out_of_range_is_refused_before_anything_changes(
    vector: bool, value: Any
) -> None:
    """An I_C3 the arm refuses is refused by the reset's check, before the generator or the state
    move: the twin stays bit for bit the same."""
    env, twin, actions = _twins(vector)
    _same_steps(env, twin, actions[:3])
    _refused(lambda: env.reset(seed=5, options={"I_C3": value}), r"options\['I_C3'\]")
    _same_steps(env, twin, actions[3:])
    for e in (env, twin):
        e.reset(seed=5)
    _same_steps(env, twin, actions[:2])


def test_reset_row_functions_are_those_of_the_task() -> None:
    """The task's errors use the one wrap rule the law uses (dynamics.wrap_angle)."""
    assert task.wrap_angle is dynamics.wrap_angle


def test_every_refused_option_leaves_a_fresh_env_unstarted() -> None:
    """A refused first reset leaves the env as made: step still asks for a reset."""
    env = PrismaticArmEnv()
    with pytest.raises(ValueError):
        env.reset(options={"target": ("1", "1", "0.05")})
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3, np.float32))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"effort_limits": ("4", "1.5", "5")}, "effort_limits"),
        ({"effort_limits": np.array(["4", "1.5", "5"])}, "effort_limits"),
        ({"effort_limits": (4.0, SUBNORMAL, 5.0)}, r"effort_limits\[1\] must be >= 1e-06"),
        ({"effort_limits": (4.0, 1.5, 1e300)}, r"effort_limits\[2\] must be >= 1e-06"),
        ({"effort_limits": (4.0, 1.5, math.inf)}, r"effort_limits\[2\] must be finite"),
        ({"residual_scale": SUBNORMAL}, r"residual_scale must be >= 1e-06 and <= 1e\+12"),
        ({"residual_scale": "0.5"}, "residual_scale"),
    ],
)
def test_the_settings_the_controllers_divide_by_are_real_and_of_sane_magnitude(
    kwargs: dict[str, Any], match: str
) -> None:
    with pytest.raises(ValueError, match=match):
        EnvSettings(**kwargs)
    with pytest.raises(ValueError, match=match):
        gym.make("PrismaticArm-v0", **kwargs)


def test_effort_limits_of_any_real_dtype_are_taken() -> None:
    for value in ((4, 1.5, 5), np.array([4, 2, 5]), np.array([4.0, 1.5, 5.0], np.float32)):
        assert EnvSettings(effort_limits=value).effort_limits == tuple(float(v) for v in value)
