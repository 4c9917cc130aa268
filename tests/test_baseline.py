"""The PD baseline (eq. 19) as a policy: interface, sampled efforts, statics, sag and break-away."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import prismatic_arm  # noqa: F401  (registers the ids)
from prismatic_arm import dynamics
from prismatic_arm.controllers import PDBaseline
from prismatic_arm.env import PrismaticArmEnv, termination_reason
from prismatic_arm.evaluation import evaluate
from prismatic_arm.law import PDGains, pack_law
from prismatic_arm.scenario import PAPER_START, PAPER_TARGET
from prismatic_arm.variants import PAPER_MANOEUVRE

ZERO = np.zeros(3, dtype=np.float32)


def _run(env: gym.Env, policy: PDBaseline, n: int, **reset_kw: object) -> list[dict]:
    obs, _ = env.reset(seed=0, **reset_kw)  # type: ignore[arg-type]
    infos = []
    for _ in range(n):
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        infos.append(info)
        assert not terminated
        if truncated:
            break
    return infos


# ---- Interface ----


@pytest.mark.parametrize("sampled", [False, True])
def test_predict_single_and_batched_shapes_and_dtype(sampled: bool) -> None:
    env = gym.make("PrismaticArm-IC3-0.05-v0", action_mode="effort" if sampled else "residual")
    pol = PDBaseline(env, "exact", sampled=sampled)
    obs, _ = env.reset(seed=0)
    a, state = pol.predict(obs, state=None, episode_start=None, deterministic=True)
    assert a.shape == (3,) and a.dtype == np.float32 and state is None
    batch = np.stack([obs, obs * 0.9, obs])
    b, state = pol.predict(batch, state="kept")
    assert b.shape == (3, 3) and b.dtype == np.float32 and state == "kept"
    for i in range(3):
        np.testing.assert_array_equal(b[i], pol.predict(batch[i])[0])
    if not sampled:
        np.testing.assert_array_equal(b, 0.0)
    for bad in (obs[:10], obs.reshape(1, 1, 11), np.zeros((2, 12))):
        with pytest.raises(ValueError):
            pol.predict(bad)


def test_bare_env_and_wrapped_env_are_both_accepted() -> None:
    bare = PrismaticArmEnv(action_mode="residual")
    assert PDBaseline(bare, "exact").env is bare
    wrapped = gym.make("PrismaticArm-v0", action_mode="residual")
    assert PDBaseline(wrapped, "exact").env is wrapped.unwrapped
    with pytest.raises(TypeError):
        PDBaseline(gym.make("Pendulum-v1"), "exact")


@pytest.mark.parametrize(
    ("kwargs", "law", "sampled", "match"),
    [
        ({"action_mode": "effort"}, "exact", False, "action_mode='residual'"),
        ({"action_mode": "residual", "controller": "exact"}, "paper", False, "controller='paper'"),
        ({"action_mode": "residual", "controller": "paper"}, "exact", False, "controller='exact'"),
        ({"action_mode": "residual"}, "exact", True, "action_mode='effort'"),
        ({"action_mode": "residual"}, "none", False, "law must be"),
    ],
)
def test_mismatched_env_raises_a_clear_value_error(
    kwargs: dict, law: str, sampled: bool, match: str
) -> None:
    env = gym.make("PrismaticArm-v0", **kwargs)
    with pytest.raises(ValueError, match=match):
        PDBaseline(env, law, sampled=sampled)  # type: ignore[arg-type]


def test_continuous_baseline_needs_the_envs_gains() -> None:
    fast = PDGains(c1=0.2, c2=0.4, c3=0.2, c4=0.4, c5=2.0, c6=4.0)
    env = gym.make("PrismaticArm-v0", action_mode="residual")
    with pytest.raises(ValueError, match="gains"):
        PDBaseline(env, "exact", gains=fast)
    env = gym.make("PrismaticArm-v0", action_mode="residual", gains=fast)
    assert PDBaseline(env, "exact").gains == fast  # defaults to the env's


# ---- The sampled controller reads the state from the observation ----


@pytest.mark.parametrize("law", ["paper", "exact"])
@pytest.mark.parametrize("vid", ["PrismaticArm-IC3-0.15-v0", "PrismaticArm-RandomIC3-v0"])
def test_sampled_efforts_are_the_kernels_at_the_true_state(law: str, vid: str) -> None:
    env = gym.make(vid, action_mode="effort")
    pol = PDBaseline(env, law, sampled=True)  # type: ignore[arg-type]
    arm = env.unwrapped
    obs, _ = env.reset(seed=3)  # a drawn start and target (and I_C3 for RandomIC3)
    ends = 0
    for k in range(120):
        x = arm.state
        mode = 0 if x[5] == 0.0 else int(np.sign(x[5]))
        d = dynamics.forward_dynamics(
            arm.params, x[:3], x[3:], mode=mode, control=pack_law(law, target=arm.target)
        )
        # The observation is float32: state and target come back to ~1e-7, efforts to ~1e-6.
        np.testing.assert_allclose(pol.efforts(obs), d.efforts, rtol=1e-5, atol=1e-6)
        expected = np.clip(d.efforts / arm.effort_limits, -1, 1)
        action, _ = pol.predict(obs)
        np.testing.assert_allclose(action, expected, rtol=1e-5, atol=1e-6)
        obs, _, terminated, _, info = env.step(action)
        if terminated:
            # Only the printed law fails: in the chain reading it lets link 1 sag, and from some
            # drawn starts the slider then slides off its rod. Go on in the next drawn episode.
            assert law == "paper" and termination_reason(info) == "out_of_travel", k
            ends += 1
            obs, _ = env.reset()
    assert ends <= 2


def test_sampled_law_includes_the_break_away_term_while_stuck() -> None:
    # At the paper's start, short of its target.
    env = gym.make("PrismaticArm-v0", action_mode="effort", **PAPER_MANOEUVRE)
    obs, _ = env.reset(seed=0)
    p = env.unwrapped.params
    d = dynamics.forward_dynamics(p, PAPER_START, (0, 0, 0), mode=0, control=pack_law("exact"))
    pd3 = -PDGains().c6 * (PAPER_START[2] - PAPER_TARGET[2])
    g3 = p.m3 * p.g * math.sin(PAPER_START[1])
    # F_c23 = PD + gravity + mu_s |N| sign(PD): the slider is pushed past its friction capacity.
    assert d.efforts[2] == pytest.approx(pd3 + g3 + p.mu_s * abs(d.N), rel=1e-12)
    eff = PDBaseline(env, "exact", sampled=True).efforts(obs)
    assert eff[2] == pytest.approx(d.efforts[2], rel=1e-6)


# ---- Statics, sag and break-away ----


@pytest.mark.parametrize("kinematics", ["chain", "paper"])
@pytest.mark.parametrize("friction", ["coulomb", "none"])
def test_exact_baseline_holds_a_static_pose_started_at_its_target(
    kinematics: str, friction: str
) -> None:
    q = np.array([0.9, 1.3, 0.06])
    opts = {"state": np.r_[q, 0.0, 0.0, 0.0], "target": q}
    env = gym.make(
        "PrismaticArm-IC3-0.10-v0",
        kinematics=kinematics,
        friction=friction,
        action_mode="residual",
        controller="exact",
    )
    _run(env, PDBaseline(env, "exact"), 300, options=opts)
    # Continuous law: exact gravity, zero PD, no break-away at zero PD force: bitwise still.
    np.testing.assert_array_equal(env.unwrapped.state, opts["state"])
    # Sampled from float32 observations: the state is known to ~1e-7, so it creeps by ~1e-7.
    env = gym.make(
        "PrismaticArm-IC3-0.10-v0", kinematics=kinematics, friction=friction, action_mode="effort"
    )
    _run(env, PDBaseline(env, "exact", sampled=True), 300, options=opts)
    assert np.max(np.abs(env.unwrapped.state - opts["state"])) < 1e-6


def test_exact_law_keeps_link_1_up_in_the_chain_reading_and_the_printed_law_sags() -> None:
    def run(law: str) -> np.ndarray:
        res = evaluate(
            lambda env: PDBaseline(env, law),  # type: ignore[arg-type]
            "PrismaticArm-IC3-0.05-v0",
            env_kwargs={
                "kinematics": "chain",
                "action_mode": "residual",
                "controller": law,
                **PAPER_MANOEUVRE,
            },
        )
        return res.episodes[0].q

    q = run("exact")
    # Link 1 rises from pi/6 to pi/3 without dipping below its start (it overshoots by 0.046).
    assert q[:, 0].min() >= PAPER_START[0] - 1e-12
    assert abs(q[-1, 0] - PAPER_TARGET[0]) < 1e-3
    q = run("paper")
    # The printed M_c01 misses g L1 (m2 + m3) cos q1 (~0.6 N·m): link 1 falls to about -78 deg.
    assert math.degrees(q[-1, 0]) == pytest.approx(-78.2, abs=1.0)


@pytest.mark.parametrize("sampled", [False, True])
def test_under_coulomb_break_away_starts_the_slider_and_the_printed_law_leaves_it_stuck(
    sampled: bool,
) -> None:
    # Paper reading: its printed gravity terms are exact, so friction is the only difference.
    def q3(law: str) -> np.ndarray:
        kw: dict = {"kinematics": "paper", "friction": "coulomb", **PAPER_MANOEUVRE}
        kw.update(
            {"action_mode": "effort"} if sampled else {"action_mode": "residual", "controller": law}
        )
        res = evaluate(
            lambda env: PDBaseline(env, law, sampled=sampled),  # type: ignore[arg-type]
            "PrismaticArm-IC3-0.05-v0",
            env_kwargs=kw,
            max_episode_steps=1500,
        )
        assert not res.episodes[0].terminated
        return res.episodes[0].q[:, 2]

    # PD force 0.09 N against a friction capacity of 0.69 N, and sign(dq3 = 0) = 0 adds nothing:
    # the printed law never moves the slider.
    assert np.all(q3("paper") == PAPER_START[2])
    moved = q3("exact")
    assert moved[1] > PAPER_START[2]  # the break-away term starts it in the first step
    assert abs(moved[-1] - PAPER_TARGET[2]) < 1e-3


def test_break_away_dead_band_ends_stick_slip_chatter_at_the_target() -> None:
    """Without the dead band the slider, stuck next to its target, was kicked free forever and
    the chain model with I_C3 = 0.15 hit the event limit at 47.3 s. With it, a 200 s run of the
    exact law ends in stiction inside the dead band, every step OK."""
    env = gym.make(
        "PrismaticArm-IC3-0.15-v0",
        action_mode="residual",
        max_episode_steps=20000,
        **PAPER_MANOEUVRE,
    )
    env.reset(seed=0)
    zero = np.zeros(3, dtype=np.float32)
    for _ in range(20000):
        _, _, terminated, truncated, info = env.step(zero)
        assert not terminated, info.get("termination")
        if truncated:
            break
    assert truncated and info["stuck"]
    e3 = info["errors"][2]
    assert 0.0 < abs(e3) <= 1e-4  # held by stiction inside the dead band, not exactly on target
    # Without the dead band the same run does chatter: the break-away fires on every sticking.
    C = pack_law("exact", breakaway_deadband=0.0)
    p = env.unwrapped.params
    x = env.unwrapped.state
    res = dynamics.forward_dynamics(p, x[:3], np.zeros(3), mode=0, control=C)
    assert res.slack < 0.0  # a stuck slider off target is pushed free
