"""agents/: training scripts (smoke), committed policies, the shared evaluation path, reproduction.

The training tests run each algorithm for a few hundred steps from a copy of its committed
hyperparameter entry with tiny rollout/batch sizes; long runs belong to agents/README.md.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from numpy.typing import NDArray

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")

import prismatic_arm  # noqa: E402
from agents import common, train  # noqa: E402
from agents.policy import TrainedPolicy, load_policy  # noqa: E402
from agents.wrappers import (  # noqa: E402
    BrakingActions,
    EffortRatePenalty,
    ErrorFeatures,
    ErrorIntegral,
    GainActions,
    LastAction,
    MotionHistory,
    ObserveIC3,
    OvershootPenalty,
    TravelDirection,
    VecEnvWrapper,
    VecErrorFeatures,
    VecErrorIntegral,
    VecLastAction,
    VecMotionHistory,
    VecObserveIC3,
    VecTravelDirection,
    braking_residual,
    error_features,
    integrate_errors,
    q2_inertia,
    scheduled_offset,
)
from prismatic_arm import protocol  # noqa: E402
from prismatic_arm.bounds import bang_bang_bound  # noqa: E402
from prismatic_arm.controllers import PDBaseline  # noqa: E402
from prismatic_arm.evaluation import EpisodeRecord, evaluate  # noqa: E402
from prismatic_arm.params import ArmParams  # noqa: E402

torch.set_num_threads(1)

POLICIES = sorted(p for p in (ROOT / "agents" / "policies").glob("*") if p.is_dir())
HEADLINE = ROOT / "agents" / "policies" / "ppo-braking2"
#: The fixed gain laws (no network) the trained networks start from, evaluated as controllers.
LAWS = sorted(p for p in (ROOT / "agents" / "laws").glob("*") if p.is_dir())
ENV_KWARGS = ["action_mode:residual", "residual_scale:0.35", "max_episode_steps:100"]
#: Validation during the smoke runs: one episode per id, 200 steps.
SMOKE_EVAL = ["--eval-episodes", "1", "--eval-max-episode-steps", "200"]
#: Keys rl-baselines3-zoo reads itself (the rest go to the algorithm's constructor).
ZOO_KEYS = {
    "n_timesteps", "policy", "n_envs", "normalize", "env_wrapper", "frame_stack", "callback",
    "vec_env_wrapper", "noise_type", "noise_std", "monitor_kwargs",
}  # fmt: skip
TINY = {
    "ppo": {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1},
    "sac": {"learning_starts": 100, "batch_size": 32, "buffer_size": 1000},
    "td3": {"learning_starts": 100, "batch_size": 32, "buffer_size": 1000},
}


# ---- Hyperparameter files ----


@pytest.mark.parametrize("name", ["ppo", "ppo_effort", "ppo_effort2", "sac", "sac_effort", "td3"])
def test_hyperparameter_files_cover_every_id_with_zoo_keys_only(name: str) -> None:
    with open(common.HYPERPARAMS_DIR / f"{name}.yml") as f:
        table = yaml.safe_load(f)
    assert set(table) == set(prismatic_arm.VARIANT_IDS)
    algo = common.ALGOS[name.split("_")[0]]
    import inspect

    accepted = set(inspect.signature(algo.__init__).parameters) | ZOO_KEYS
    for env_id, entry in table.items():
        assert set(entry) <= accepted, (env_id, set(entry) - accepted)
        hp = common.preprocess(entry)
        assert hp.n_timesteps > 0 and "policy" in hp.algo_kwargs
        for wrapper, _ in hp.wrappers:
            common.import_name(wrapper)


def test_env_kwargs_parse_like_the_zoo() -> None:
    kw = common.parse_env_kwargs(["action_mode:residual", "residual_scale:0.4", "x:'a'"])
    assert kw == {"action_mode": "residual", "residual_scale": 0.4, "x": "a"}
    with pytest.raises(ValueError):
        common.parse_env_kwargs(["no_colon"])


# ---- Wrappers ----


def test_error_features_are_odd_increasing_and_resolve_the_band() -> None:
    obs = np.zeros(11, dtype=np.float32)
    values = []
    for e in (-0.5, -1e-3, -1e-4, 0.0, 1e-4, 1e-3, 0.5):
        obs[8:11] = e
        values.append(error_features(obs)[11:14])
    f = np.array(values)
    assert np.all(np.diff(f, axis=0) > 0)
    np.testing.assert_allclose(f, -f[::-1], rtol=0, atol=0)
    # At the band's edge b = 1e-3: log(2) / log(1 + e_ref/b), far from the float32 noise of e.
    np.testing.assert_allclose(f[5, :2], math.log(2) / math.log1p(0.5 * math.pi / 1e-3), 1e-6)


def test_error_features_wrapper_keeps_observations_in_its_space() -> None:
    env = ErrorFeatures(gym.make("PrismaticArm-v0"), horizon=0.05)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (17,) and env.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(200):
        obs, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            obs, _ = env.reset()


def test_travel_direction_is_the_first_errors_sign_in_every_pipeline() -> None:
    from prismatic_arm.sb3 import NativeVecEnv

    env = TravelDirection(ErrorFeatures(gym.make("PrismaticArm-RandomIC3-v0", max_episode_steps=5)))
    venv = VecTravelDirection(
        VecErrorFeatures(NativeVecEnv("PrismaticArm-RandomIC3-v0", 2, 3, max_episode_steps=5))
    )
    vobs = venv.reset()
    obs, info = env.reset(seed=3)  # sub-env 0 of the vector env resets with seed 3
    np.testing.assert_array_equal(obs, vobs[0])
    assert obs.shape == (17,) and env.observation_space.contains(obs)
    np.testing.assert_array_equal(obs[-3:], -np.sign(info["errors"]))
    zero = np.zeros((2, 3), dtype=np.float32)
    for _ in range(5):  # up to the automatic reset at step 5
        vobs, _, dones, infos = venv.step(zero)
        if dones[0]:
            terminal = infos[0]["terminal_observation"]
            np.testing.assert_array_equal(terminal[-3:], obs[-3:])  # the ended episode's
            np.testing.assert_array_equal(vobs[0, -3:], -np.sign(vobs[0, 8:11]))
            break
        obs, *_ = env.step(zero[0])
        np.testing.assert_array_equal(obs, vobs[0])
    assert dones[0]
    # The policy keeps one direction per row, set where an episode starts.
    policy = TrainedPolicy(None, [error_features])  # type: ignore[arg-type]
    policy.stateful = ["agents.wrappers.TravelDirection"]
    x = np.zeros((2, 11), dtype=np.float32)
    x[:, 8:11] = [[0.1, -0.1, 0.0], [-0.2, 0.2, 0.01]]
    first = policy.preprocess(x, np.ones(2, dtype=bool))[:, -3:]
    np.testing.assert_array_equal(first, [[-1, 1, 0], [1, -1, -1]])
    later = policy.preprocess(-x, np.array([False, True]))[:, -3:]
    np.testing.assert_array_equal(later, [[-1, 1, 0], [-1, 1, 1]])


class _Gains:
    """A "model" that returns given gains (``u``) and keeps the input it saw (``x``)."""

    u = np.zeros((2, 6), dtype=np.float32)
    x: np.ndarray

    def predict(self, x, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
        self.x = x
        return self.u, state


def _gain_model_policy(stateful: str) -> tuple[_Gains, TrainedPolicy]:
    """A gains model and the TrainedPolicy over it (error features, gain actions, one stateful
    wrapper), as the committed gain-action policies are loaded."""
    model = _Gains()
    policy = TrainedPolicy(
        model,  # type: ignore[arg-type]
        [lambda o: error_features(o, 0.05)],
        env_kwargs={"residual_scale": 0.35},
    )
    policy.stateful = [stateful]
    policy.use_gain_actions()
    return model, policy


def test_motion_history_is_the_same_in_training_and_in_the_policy() -> None:
    # The Gymnasium wrapper, the VecEnv wrapper (on the native vector env) and TrainedPolicy
    # give the network the same inputs, bit for bit, over an episode and its automatic reset,
    # with GainActions' offset of the gains.
    from agents.vec import VecGainActions
    from prismatic_arm.sb3 import NativeVecEnv
    from prismatic_arm.vector import make_vec

    vid = "PrismaticArm-RandomIC3-v0"
    kw = {"action_mode": "residual", "residual_scale": 0.35, "max_episode_steps": 8}
    offset = [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
    env = MotionHistory(ErrorFeatures(GainActions(gym.make(vid, **kw), offset), horizon=0.05))
    venv = VecMotionHistory(
        VecErrorFeatures(VecGainActions(NativeVecEnv(vid, 2, 3, **kw), offset), horizon=0.05),
    )

    model, policy = _gain_model_policy("agents.wrappers.MotionHistory")
    policy.gain_offset = np.array(offset)
    arm = make_vec(vid, 2, max_episode_steps=8, action_mode="residual", residual_scale=0.35)
    rng = np.random.default_rng(1)
    _step_three_ways((env, venv, arm), model, policy, lambda: rng.uniform(-1, 1, (2, 6)))


def _step_three_ways(envs, model, policy, draw, check=None):  # type: ignore[no-untyped-def]
    """Reset (seeds 3 and 4) and step a Gymnasium env, a 2-row VecEnv and ``policy`` on a 2-row
    vector env (``envs``), with 23 observations and six state features at the end, with the
    stub ``model``'s actions from ``draw()`` until row 0's episode ends (within 8 steps): the
    network's inputs through the policy are the VecEnv's and row 0's the Gymnasium env's, bit
    for bit, and every episode's first VecEnv observation ends with the six state features at
    0. ``check(obs_g, u)`` runs on each step before the end. Returns (obs_v, dones)."""
    env, venv, arm = envs
    obs_p, _ = arm.reset(seed=[3, 4])
    obs_g, _ = env.reset(seed=3)
    obs_v = venv.reset()
    assert obs_g.shape == (23,) and env.observation_space.contains(obs_g)
    np.testing.assert_array_equal(obs_g, obs_v[0])
    np.testing.assert_array_equal(obs_g[-6:], 0.0)
    start = np.ones(2, dtype=bool)
    for _ in range(8):
        model.u = np.asarray(draw(), dtype=np.float32)
        action, _ = policy.predict(obs_p, episode_start=start)
        start = np.zeros(2, dtype=bool)
        np.testing.assert_array_equal(model.x, obs_v)
        obs_g, *_ = env.step(model.u[0])
        obs_v, _, dones, infos = venv.step(model.u)
        obs_p, *_ = arm.step(action)
        if dones[0]:
            np.testing.assert_array_equal(infos[0]["terminal_observation"], obs_g)
            np.testing.assert_array_equal(obs_v[0, -6:], 0.0)
            return obs_v, dones
        np.testing.assert_array_equal(obs_g, obs_v[0])
        assert env.observation_space.contains(obs_g)
        if check is not None:
            check(obs_g, model.u[0])
    raise AssertionError("row 0's episode did not end")


@pytest.mark.parametrize("action_wrapper", ["GainActions", "BrakingActions"])
def test_i_c3_observation_and_schedule_are_the_same_in_training_and_in_the_policy(
    action_wrapper: str,
) -> None:
    # ObserveIC3 with GainActions' I_C3 schedule, or with BrakingActions (whose inertias depend
    # on I_C3 and on the episode's start and target): the Gymnasium wrappers, the VecEnv
    # wrappers (on the native vector env) and TrainedPolicy (given the reset info by
    # observe_reset) give the network the same inputs and the env the same residual, bit for
    # bit, over an episode and its automatic reset, where RandomIC3 draws a new I_C3.
    from agents.vec import VecBrakingActions, VecGainActions
    from prismatic_arm.sb3 import NativeVecEnv
    from prismatic_arm.vector import make_vec

    vid = "PrismaticArm-RandomIC3-v0"
    kw = {"action_mode": "residual", "residual_scale": 0.35, "max_episode_steps": 6}
    native = NativeVecEnv(vid, 2, 3, **kw)
    model, policy = _gain_model_policy("agents.wrappers.ObserveIC3")
    if action_wrapper == "GainActions":
        offset = [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
        sched = [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
        light = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
        inner = GainActions(gym.make(vid, **kw), offset, sched, light)
        actions: VecEnvWrapper = VecGainActions(native, offset, sched, light)
        policy.gain_offset = np.array(offset)
        policy.gain_schedule = np.array(sched)
        policy.gain_lighter = np.array(light)
    else:
        law = {"omega": [20.0, 30.0, 25.0], "zeta": 1.1, "fraction": 0.6}
        inner = BrakingActions(gym.make(vid, **kw), **law)
        actions = VecBrakingActions(native, **law)
        policy.use_braking_actions(**law)
    env = ObserveIC3(ErrorFeatures(inner, 0.05))
    venv = VecObserveIC3(VecErrorFeatures(actions, horizon=0.05))
    arm = make_vec(vid, 2, autoreset_mode="same_step", **kw)  # as the SB3 adapter resets
    obs_p, info_p = arm.reset(seed=[3, 4])
    with pytest.raises(RuntimeError, match="observe_reset"):
        policy.predict(obs_p)
    policy.observe_reset(info_p)
    obs_g, info_g = env.reset(seed=3)
    obs_v = venv.reset()
    assert obs_g.shape == (18,) and env.observation_space.contains(obs_g)
    assert obs_g[-1] == np.float32(info_g["I_C3"] / 0.15)
    np.testing.assert_array_equal(obs_g, obs_v[0])
    rng = np.random.default_rng(1)
    start = np.ones(2, dtype=bool)
    after = -1  # steps into the episodes after the automatic reset
    while after < 3:
        model.u = rng.uniform(-1, 1, (2, 6)).astype(np.float32)
        action, _ = policy.predict(obs_p, episode_start=start)
        np.testing.assert_array_equal(model.x, obs_v)
        if after < 0:  # the Gymnasium env plays row 0's first episode
            obs_g, _, term, trunc, info_g = env.step(model.u[0])
        obs_v, _, dones, infos = venv.step(model.u)
        obs_p, _, term_p, trunc_p, info_p = arm.step(action)
        start = term_p | trunc_p  # the vector env resets them in this step (same-step)
        if start.any():
            policy.observe_reset(info_p, rows=start)
        np.testing.assert_array_equal(arm.states, native.venv.states)  # the same residual
        if dones[0] and after < 0:
            np.testing.assert_array_equal(infos[0]["terminal_observation"], obs_g)
            new = native.reset_infos[0]["I_C3"]
            assert new != info_g["I_C3"] and obs_v[0, -1] == np.float32(new / 0.15)
            after = 0
        elif after < 0:
            np.testing.assert_array_equal(obs_g, obs_v[0])
        else:
            after += 1
    assert after == 3


def test_error_integral_integrates_near_the_target_only_and_saturates() -> None:
    # z += (dt / tau) e / (window b) where |e| <= window b, else nothing; clipped to [-1, 1].
    obs = np.zeros((3, 11), dtype=np.float32)
    obs[:, 8:11] = [[1e-3, -2e-3, 5e-4], [0.05, 0.0, -0.03], [1e-3, 1e-3, 1e-3]]
    z = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [0.998, -1.0, 0.5]], dtype=np.float32)
    got = integrate_errors(z, obs, tau=0.1, window=20.0)
    step = 0.01 / 0.1 / 20.0  # per band of error
    expected = [
        [step * 1.0, step * -2.0, step * 0.5],
        [0.3, -0.2, 0.1],  # 50 and 30 bands: outside the window, held
        [1.0, -1.0 + step, 0.5 + step],  # saturated at +1
    ]
    np.testing.assert_allclose(got, expected, rtol=1e-5, atol=1e-7)
    with pytest.raises(ValueError, match="tau and window"):
        ErrorIntegral(gym.make("PrismaticArm-v0"), tau=0.0)


class _Efforts(_Gains):
    """:class:`_Gains` for effort actions: given efforts (``u``, 3 per row)."""

    u = np.zeros((2, 3), dtype=np.float32)


def test_error_integral_and_last_action_are_the_same_in_training_and_in_the_policy() -> None:
    # Effort mode, ErrorFeatures then ErrorIntegral then LastAction: the Gymnasium wrappers, the
    # VecEnv wrappers (on the native vector env) and TrainedPolicy (built from the run's
    # env_wrapper list, as load_policy does) give the network the same inputs, bit for bit,
    # over an episode and its automatic reset, where both states start over.
    from agents.policy import make_policy
    from prismatic_arm.sb3 import NativeVecEnv
    from prismatic_arm.vector import make_vec

    vid = "PrismaticArm-RandomIC3-v0"
    kw = {"action_mode": "effort", "max_episode_steps": 6}
    tau, window = 0.02, 5000.0  # the integral moves by up to 0.5 per step: visible in a few
    env = LastAction(ErrorIntegral(ErrorFeatures(gym.make(vid, **kw), 0.05), tau, window))
    venv = VecLastAction(
        VecErrorIntegral(VecErrorFeatures(NativeVecEnv(vid, 2, 3, **kw), 0.05), tau, window)
    )
    wrappers = [
        {"agents.wrappers.ErrorFeatures": {"horizon": 0.05}},
        {"agents.wrappers.ErrorIntegral": {"tau": tau, "window": window}},
        "agents.wrappers.LastAction",
    ]
    model = _Efforts()
    cfg = {"hyperparams": {"env_wrapper": wrappers}, "env_kwargs": kw}
    policy = make_policy(cfg, model, None)  # type: ignore[arg-type]
    arm = make_vec(vid, 2, **kw)
    rng = np.random.default_rng(1)
    moved = []

    def check(obs_g, u):  # type: ignore[no-untyped-def]
        np.testing.assert_array_equal(obs_g[-3:], np.clip(u, -1, 1))  # LastAction clips
        moved.append(bool(np.any(np.abs(obs_g[-6:-3]) > 0.01)))

    obs_v, dones = _step_three_ways(
        (env, venv, arm), model, policy, lambda: rng.uniform(-1.5, 1.5, (2, 3)), check
    )
    assert any(moved)
    start = np.asarray(dones, dtype=bool)
    with pytest.raises(ValueError, match="after the action wrappers"):
        make_policy(
            {"hyperparams": {"env_wrapper": wrappers[::-1] + ["agents.wrappers.GainActions"]}},
            model,
            None,
        )  # type: ignore[arg-type]
    # The next episode's first input (the vector env's reset observation): both states at 0.
    np.testing.assert_array_equal(policy.preprocess(obs_v[:, :11], start)[0], obs_v[0])


def test_i_c3_schedule_scales_the_q2_gains_with_the_link_inertia() -> None:
    from agents.wrappers import GAIN_DECADES, Q2_INERTIA_REF

    offset = [0.0, 0.0, 0.0, 0.2, 0.2, 0.2]
    sched = [0.0, 1.0, 0.0, 0.0, 1.0, 0.0]
    i_ref = Q2_INERTIA_REF - float(q2_inertia(0.0))  # the I_C3 the reference gains are for
    np.testing.assert_allclose(scheduled_offset(offset, sched, i_ref), offset, atol=1e-15)
    got = scheduled_offset(offset, sched, np.array([0.0, 0.15]))
    assert got.shape == (2, 6)
    # kp2 and kd2 times J2 / J2_ref: 10 ** (GAIN_DECADES * offset change).
    ratio = 10.0 ** (GAIN_DECADES * (got - np.asarray(offset)))
    np.testing.assert_allclose(ratio[:, [1, 4]].T, [q2_inertia([0.0, 0.15]) / 0.05] * 2)
    np.testing.assert_array_equal(ratio[:, [0, 2, 3, 5]], 1.0)
    # i_c3_lighter: kp1 and kd1 follow J2 only where link 2 is lighter than the reference.
    lighter = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    both = scheduled_offset(offset, sched, np.array([0.0, 0.15]), lighter)
    ratio = 10.0 ** (GAIN_DECADES * (both - np.asarray(offset)))
    light = float(q2_inertia(0.0)) / 0.05
    np.testing.assert_allclose(ratio[0, [0, 3]], [light, light])
    np.testing.assert_allclose(ratio[1, [0, 3]], [1.0, 1.0])
    np.testing.assert_array_equal(both[:, [1, 4]], got[:, [1, 4]])


def _observation(q: Any, e: Any, de: Any) -> NDArray[np.float64]:
    """An env observation (11,) at configuration q, errors e and speeds de."""
    q = np.asarray(q, dtype=np.float64)
    trig = [np.cos(q[0]), np.sin(q[0]), np.cos(q[1]), np.sin(q[1])]
    return np.concatenate([trig, [q[2]], de, e])


def test_braking_law_is_pd_near_the_target_and_brakes_on_the_parabola_beyond() -> None:
    from agents.wrappers import BRAKING_DECADES, braking_inertia
    from prismatic_arm import dynamics

    scale = np.array([1.4, 0.525, 1.75])  # the residual's range at residual_scale 0.35
    J = np.array([0.06, 0.03, 0.2])
    omega, zeta, fraction = np.array([40.0, 45.0, 30.0]), np.array([1.0, 1.0, 1.4]), 0.7
    law = {"omega": omega, "zeta": zeta, "fraction": fraction}
    a = fraction * scale / J
    e_l = 2.0 * a * zeta**2 / omega**2

    def coupled(pd: NDArray[np.float64], m12: float) -> NDArray[np.float64]:
        # q2's effort gets M12 u1 / J1, q1's effort gets q2's (each within the range).
        out = pd + [0.0, m12 * np.clip(pd[0], -scale[0], scale[0]) / J[0], 0.0]
        out[0] += np.clip(out[1], -scale[1], scale[1])
        return np.clip(out / scale, -1.0, 1.0)

    # q1 - q2 = pi/2: M12 = 0, so q2 and q3 are each on their own (q1 still takes up q2's
    # effort, the reaction of M_c12 on link 1).
    q = [np.pi / 2, 0.0, 0.05]
    assert dynamics.mass_matrix(ArmParams(), q)[0, 1] == pytest.approx(0.0, abs=1e-17)
    zero = np.zeros(6)
    at_rest = braking_residual(_observation(q, [0, 0, 0], [0, 0, 0]), zero, scale, J, **law)
    np.testing.assert_array_equal(at_rest, 0.0)
    # Inside e_l: the PD law kp = J omega², kd = 2 zeta J omega.
    e, de = 0.05 * e_l, np.array([-0.002, 0.003, -0.001])
    pd = -J * omega**2 * e - 2.0 * zeta * J * omega * de
    assert np.all(np.abs(pd) < 0.5 * scale)  # no clipping in this check
    got = braking_residual(_observation(q, e, de), zero, scale, J, **law)
    np.testing.assert_allclose(got, coupled(pd, 0.0), rtol=1e-6)
    # At e_l the two pieces meet with the same slope (C¹): phi(e_l (1 ± h)) ~ e_l (1 ± h).
    # (A smaller deceleration, so that the effort at e_l, 2 fraction zeta² of the range, is
    # inside it.)
    soft = dict(law, fraction=0.2)
    soft_l = 2.0 * 0.2 * scale / J * zeta**2 / omega**2
    for side in (1.0 - 1e-6, 1.0 + 1e-6):
        y = braking_residual(_observation(q, side * soft_l, [0, 0, 0]), zero, scale, J, **soft)
        np.testing.assert_allclose(y[1:], (-J * omega**2 * side * soft_l / scale)[1:], rtol=1e-5)
    # Far away the effort vanishes on the braking parabola, shifted by omega e_l / (2 zeta):
    # de = -sign(e) (sqrt(2 a |e|) - omega e_l / (2 zeta)); faster than it, the law brakes.
    far = 40.0 * e_l
    on_curve = -(np.sqrt(2.0 * a * far) - omega * e_l / (2.0 * zeta))
    got = braking_residual(_observation(q, far, on_curve), zero, scale, J, **law)
    np.testing.assert_allclose(got[1:], 0.0, atol=1e-6)
    faster = braking_residual(_observation(q, far, 1.2 * on_curve), zero, scale, J, **law)
    assert np.all(faster[1:] > 0.0)  # braking: opposite to the motion
    # The network's action scales omega and zeta by 10^(BRAKING_DECADES u).
    u = np.array([1.0, -1.0, 0.5, -0.5, 1.0, 0.0])
    scaled = dict(law, omega=omega * 10 ** (BRAKING_DECADES * u[:3]))
    scaled["zeta"] = zeta * 10 ** (BRAKING_DECADES * u[3:])
    obs = _observation(q, 0.3 * e_l, de)
    np.testing.assert_array_equal(
        braking_residual(obs, u, scale, J, **law), braking_residual(obs, zero, scale, J, **scaled)
    )
    # With M12 != 0: the coupling as the docstring gives it.
    q = [0.4, 0.1, 0.05]
    m12 = dynamics.mass_matrix(ArmParams(), q)[0, 1]
    assert m12 > 0.005
    got = braking_residual(_observation(q, e, de), zero, scale, J, **law)
    np.testing.assert_allclose(got, coupled(pd, m12), rtol=1e-6)
    # The inertias: the largest of M's diagonal between the configuration and its target, as
    # the bang-bang bound finds them on its grid (the largest |q3| is at a corner).
    obs = _observation([0.3, -0.6, 0.02], [0.5, -0.4, -0.09], [0, 0, 0])
    for i_c3 in (0.0, 0.1):
        start = (0.3, -0.6, 0.02)
        bound = bang_bang_bound(i_c3, start, (-0.2, -0.2, 0.11), grid=5)
        np.testing.assert_allclose(braking_inertia(obs, i_c3), bound.inertia, rtol=1e-12)


def test_braking_actions_refuse_another_arm_and_bad_settings() -> None:
    from agents.wrappers import braking_settings

    env = BrakingActions(gym.make("PrismaticArm-v0", action_mode="residual", kinematics="paper"))
    with pytest.raises(ValueError, match="kinematics"):
        env.reset(seed=0)
    with pytest.raises(ValueError, match="> 0"):
        braking_settings(zeta=[1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="residual"):
        BrakingActions(gym.make("PrismaticArm-v0"))


def test_a_policy_that_uses_i_c3_gets_it_from_both_evaluation_paths() -> None:
    class Sees:  # records the I_C3 it was told; the zero residual (the baseline's law)
        def __init__(self) -> None:
            self.i_c3: list[float] = []

        def observe_reset(self, info):  # type: ignore[no-untyped-def]
            self.i_c3.extend(np.atleast_1d(info["I_C3"]).tolist())

        def predict(self, obs, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
            return np.zeros(np.shape(obs)[:-1] + (3,), dtype=np.float32), state

    vector = Sees()
    env_id = protocol.EVAL_IDS[2]
    kw = {"action_mode": "residual"}
    res = protocol.run_split(vector, env_id, "validation", 3, kw, max_episode_steps=20)
    base = protocol.run_baseline(env_id, "validation", 3, max_episode_steps=20, bounds=False)
    protocol.check_same_episodes(res, base)
    assert vector.i_c3 == [0.10] * 3
    single = Sees()
    evaluate(single, "PrismaticArm-RandomIC3-v0", 2, seed=5, env_kwargs=kw, max_episode_steps=5)
    drawn = [gym.make("PrismaticArm-RandomIC3-v0").reset(seed=s)[1]["I_C3"] for s in (5, 6)]
    assert single.i_c3 == drawn


def test_overshoot_penalty_is_zero_before_the_target_and_positive_past_it() -> None:
    env = OvershootPenalty(gym.make("PrismaticArm-v0", action_mode="residual"), weight=0.5)
    _, info = env.reset(seed=0)
    direction = -np.sign(info["errors"])
    zero = np.zeros(3)
    assert env.penalty(-direction * 1e-4, zero) == 0.0
    assert env.penalty(direction * 1e-9, zero) == pytest.approx(3 * 0.5)
    assert env.penalty(direction * 2e-3, zero) == pytest.approx(3 * 0.5 * (1 + 2))
    # The zero residual (the baseline) never crosses q3 in 2 s: shaped and env rewards agree.
    for _ in range(200):
        _, r, _, _, info = env.step(np.zeros(3, dtype=np.float32))
        assert r == info["env_reward"]


def test_overshoot_penalty_allowance_leaves_small_excursions_free() -> None:
    env = OvershootPenalty(
        gym.make("PrismaticArm-v0", action_mode="residual"), weight=0.5, allowance=0.25
    )
    _, info = env.reset(seed=0)
    direction = -np.sign(info["errors"])
    zero = np.zeros(3)
    # A resting point 0.2 band past the target (on target, within the criterion's half band)
    # costs nothing; past the allowance the penalty is graded from there.
    assert env.penalty(direction * 2e-4, zero) == 0.0
    assert env.penalty(direction * 2.25e-3, zero) == pytest.approx(3 * 0.5 * (1 + 2))
    with pytest.raises(ValueError):
        OvershootPenalty(gym.make("PrismaticArm-v0", action_mode="residual"), allowance=-0.1)


def test_effort_rate_penalty_charges_changes_of_the_effort_only() -> None:
    env = EffortRatePenalty(gym.make("PrismaticArm-v0", max_episode_steps=10), weight=0.1)
    env.reset(seed=0)
    _, r0, *_, info0 = env.step(np.array([0.3, 0.2, 0.4]))
    assert r0 == info0["env_reward"]  # the first step has nothing to change from
    _, r1, *_, info1 = env.step(np.array([0.3, 0.2, 0.4]))
    assert r1 == info1["env_reward"]  # the same effort again: free
    _, r2, *_, info2 = env.step(np.array([-0.9, 0.2, 3.0]))  # 3.0 acts as 1.0
    assert info2["env_reward"] - r2 == pytest.approx(0.1 * (1.2**2 + 0.6**2) / 3)
    env.reset(seed=1)  # a new episode starts over
    _, r3, *_, info3 = env.step(np.array([0.9, -0.9, 0.0]))
    assert r3 == info3["env_reward"]
    with pytest.raises(ValueError):
        EffortRatePenalty(gym.make("PrismaticArm-v0"), weight=-1.0)


def test_vec_effort_rate_penalty_is_the_gymnasium_wrappers_on_every_sub_env() -> None:
    # Over an episode and its automatic reset (where the penalty starts over), the VecEnv
    # wrapper on the native vector env charges what EffortRatePenalty charges on each sub-env.
    from agents.vec import VecEffortRatePenalty
    from prismatic_arm.sb3 import NativeVecEnv

    vid, kw = "PrismaticArm-RandomIC3-v0", {"action_mode": "effort", "max_episode_steps": 4}
    envs = [EffortRatePenalty(gym.make(vid, **kw), weight=0.1) for _ in range(2)]
    venv = VecEffortRatePenalty(NativeVecEnv(vid, 2, 3, **kw), weight=0.1)
    venv.reset()
    for i, env in enumerate(envs):
        env.reset(seed=3 + i)
    rng = np.random.default_rng(0)
    charged = 0
    for _ in range(7):
        a = rng.uniform(-1.5, 1.5, (2, 3)).astype(np.float32)
        _, rewards, dones, _ = venv.step(a)
        for i, env in enumerate(envs):
            _, r, term, trunc, info = env.step(a[i])
            assert rewards[i] == pytest.approx(r, rel=1e-6, abs=1e-6)  # float32 rewards
            charged += r != info["env_reward"]
            if term or trunc:
                assert dones[i]
                env.reset()
    assert charged >= 8  # every step but each episode's first was charged
    with pytest.raises(ValueError):
        VecEffortRatePenalty(NativeVecEnv(vid, 1, 0, **kw), weight=-1.0)


def test_lower_bound_matches_a_hand_computation() -> None:
    b = bang_bang_bound(0.15)  # the paper's manoeuvre
    p = ArmParams(I_C3=0.15)
    # q2: J = m2 L2^2/4 + I_C2 + I_C3 + m3 q3^2 at q3 = 0.1 m; holding g2 = b g cos q2 at pi/4.
    J2 = 0.25 * p.m2 * p.L2**2 + p.I_C2 + p.I_C3 + p.m3 * 0.1**2
    g2 = (0.5 * p.m2 * p.L2 + p.m3 * 0.1) * p.g * math.cos(math.pi / 4)
    t2 = 2 * math.sqrt((math.pi / 12) * J2 / (1.5 - g2))
    assert b.times[1] == pytest.approx(t2, rel=1e-12)
    assert b.t_bb == pytest.approx(t2, rel=1e-12)
    assert bang_bang_bound(0.0).t_bb < b.t_bb < 1.0


# ---- Training scripts (smoke) ----


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_training_script_runs_and_writes_its_run_folder(algo: str, tmp_path: Path) -> None:
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / f"{algo}.yml", "PrismaticArm-v0")
    raw.update(TINY[algo])
    conf = tmp_path / f"{algo}.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": raw}))
    run = tmp_path / "run"
    argv = ["--algo", algo, "--env", "PrismaticArm-v0", "--seed", "3", "-n", "300"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "200", *SMOKE_EVAL]
    argv += ["--save-freq", "200", "--no-progress", "--vec-env", "dummy"]
    train.main(argv + ["--env-kwargs", *ENV_KWARGS])
    for name in ("config.yml", "model.zip", "vecnormalize.pkl", "learning_curve.png", "best.yml"):
        assert (run / name).is_file(), name
    assert list((run / "checkpoints").glob("*.zip"))
    cfg = common.load_config(run)
    assert cfg["seed"] == 3 and cfg["env_kwargs"]["action_mode"] == "residual"
    assert cfg["eval"]["split"] == "validation" and cfg["steps_per_s"] > 0
    with open(run / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 2 and rows[0].keys() == set(train.CURVE_FIELDS)
    assert all(0.0 <= float(r["success"]) <= 1.0 for r in rows)
    assert all(math.isfinite(float(r["median_ratio"])) for r in rows)
    # The run folder is a policy: it loads and goes through the shared evaluation path.
    policy = load_policy(run)
    assert policy.env_kwargs == {"action_mode": "residual", "residual_scale": 0.35}
    assert policy.gain_scale is not None  # the network outputs gains (GainActions)
    res = evaluate(policy, "PrismaticArm-v0", env_kwargs=policy.env_kwargs, max_episode_steps=50)
    assert 0 < res.episodes[0].length <= 50


def test_training_refuses_seeds_of_the_held_out_episodes(tmp_path: Path) -> None:
    argv = ["--algo", "ppo", "--env", "PrismaticArm-v0", "--seed", str(999_990)]
    argv += ["--out", str(tmp_path / "run"), "--no-progress"]
    with pytest.raises(ValueError, match="training range"):
        train.main(argv + ["--env-kwargs", *ENV_KWARGS])


def test_ppo_trains_on_the_native_vector_env_and_resumes(tmp_path: Path) -> None:
    pytest.importorskip("prismatic_arm.sb3")
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "ppo.yml", "PrismaticArm-v0")
    raw.update(TINY["ppo"])
    conf = tmp_path / "ppo.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": raw}))
    run = tmp_path / "run"
    argv = ["--algo", "ppo", "--env", "PrismaticArm-v0", "-n", "256", "--conf-file", str(conf)]
    argv += ["--out", str(run), "--eval-freq", "128", *SMOKE_EVAL, "--save-freq", "0"]
    argv += ["--no-progress", "--vec-env", "native", "--env-kwargs", *ENV_KWARGS]
    reported: list[dict] = []
    train.main(argv, report=lambda row, _run: reported.append(row))
    assert common.load_config(run)["vec_env"] == "native"
    assert (run / "model.zip").is_file() and (run / "vecnormalize.pkl").is_file()
    assert list((run / "monitor").glob("*.monitor.csv"))
    assert [r["timesteps"] for r in reported] == [128, 256, 256]
    assert (run / "last" / "model.zip").is_file()
    # Resuming with a larger budget continues the step counter from the last evaluation.
    argv[argv.index("-n") + 1] = "512"
    train.main(argv, report=lambda row, _run: reported.append(row), resume=run)
    assert [r["timesteps"] for r in reported[3:]] == [384, 512, 512]
    with open(run / "learning_curve.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [128, 256, 256, 384, 512, 512]


def test_sac_trains_in_effort_mode_from_its_committed_entry(tmp_path: Path) -> None:
    # Effort mode: no law in the loop, the network's action is the three efforts; the entry's
    # low entropy target (the exploration noise below the settling band) reaches SAC.
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "sac_effort.yml", "PrismaticArm-v0")
    assert raw["target_entropy"] == -9.0
    raw.update(TINY["sac"])
    conf = tmp_path / "sac_effort.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": raw}))
    run = tmp_path / "run"
    argv = ["--algo", "sac", "--env", "PrismaticArm-v0", "--seed", "3", "-n", "300"]
    argv += ["--conf-file", str(conf), "--out", str(run), "--eval-freq", "200", *SMOKE_EVAL]
    argv += ["--save-freq", "0", "--no-progress", "--vec-env", "dummy"]
    train.main(argv + ["--env-kwargs", "action_mode:effort", "max_episode_steps:100"])
    policy = load_policy(run)
    assert policy.env_kwargs == {"action_mode": "effort"}
    assert policy.gain_scale is None  # the network's action is the efforts themselves
    assert float(policy.model.target_entropy) == -9.0
    res = evaluate(policy, "PrismaticArm-v0", env_kwargs=policy.env_kwargs, max_episode_steps=50)
    assert 0 < res.episodes[0].length <= 50


def test_sac_actor_init_starts_from_the_gain_law_and_round_trips(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # actor_init: the new actor's mean layer zeroed (deterministic action 0, the GainActions
    # law) and its log-std set; recorded in config.yml and not applied again on resume.
    # actor_lr_scale: the actor's rate a multiple of the critic's, on every start and resume.
    actor_init = {"mu_scale": 0.0, "log_std": -3.5}
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "sac.yml", "PrismaticArm-v0")
    raw.update(TINY["sac"])
    conf = tmp_path / "sac.yml"
    conf.write_text(yaml.safe_dump({"PrismaticArm-v0": raw}))
    inits: list[dict] = []
    scaled: list = []

    def counted_init(model, **kwargs):  # type: ignore[no-untyped-def]
        inits.append(kwargs)
        common.init_actor_output(model, **kwargs)

    def counted_scale(model, scale):  # type: ignore[no-untyped-def]
        scaled.append(model)
        common.scale_actor_learning_rate(model, scale)

    monkeypatch.setattr(train, "init_actor_output", counted_init)
    monkeypatch.setattr(train, "scale_actor_learning_rate", counted_scale)
    base = ["--algo", "sac", "--env", "PrismaticArm-v0", "--seed", "3", "--conf-file", str(conf)]
    base += ["--eval-freq", "200", *SMOKE_EVAL, "--save-freq", "0", "--no-progress"]
    base += ["--env-kwargs", *ENV_KWARGS]
    # Step 0 (no training): the policy is the law, with the chosen std.
    run0 = tmp_path / "step0"
    train.main(
        base + ["--out", str(run0), "-params", f"actor_init:{actor_init!r}", "n_timesteps:0"]
    )
    assert inits == [actor_init] and not scaled
    policy = load_policy(run0)
    obs = np.stack([policy.model.observation_space.sample() for _ in range(64)])
    action, _ = policy.model.predict(obs, deterministic=True)
    assert action.shape == (64, GainActions.ACTION_DIM) and np.abs(action).max() < 1e-6
    with torch.no_grad():
        mean, log_std, _ = policy.model.actor.get_action_dist_params(torch.as_tensor(obs))
    assert float(mean.abs().max()) < 1e-6
    assert torch.allclose(log_std, torch.full_like(log_std, -3.5))
    # Trained, then resumed: config.yml keeps the options, the resumed actor is the saved one
    # (not re-initialised) and trains at the scaled rate again.
    run = tmp_path / "run"
    argv = base + ["--out", str(run), "-n", "300", "-params", f"actor_init:{actor_init!r}"]
    argv += ["actor_lr_scale:0.01", "learning_rate:0.001"]
    train.main(argv)
    assert len(inits) == 2 and len(scaled) == 1
    model = scaled[-1]
    assert model.actor.optimizer.param_groups[0]["lr"] == pytest.approx(1e-5)
    assert model.critic.optimizer.param_groups[0]["lr"] == pytest.approx(1e-3)
    cfg = common.load_config(run)
    assert cfg["hyperparams"]["actor_init"] == actor_init
    hp = common.preprocess(cfg["hyperparams"])
    assert hp.actor_init == actor_init and hp.actor_lr_scale == 0.01
    assert "actor_init" not in hp.algo_kwargs and "actor_lr_scale" not in hp.algo_kwargs
    saved = common.ALGOS["sac"].load(run / "last" / "model.zip", device="cpu").actor
    assert float(saved.mu.weight.detach().abs().max()) > 0  # trained away from zero
    argv[argv.index("-n") + 1] = "400"
    train.main(argv, resume=run)
    assert len(inits) == 2 and len(scaled) == 2  # not re-initialised, rate scaled again
    assert scaled[-1].actor.optimizer.param_groups[0]["lr"] == pytest.approx(1e-5)
    assert common.load_config(run)["hyperparams"]["actor_lr_scale"] == 0.01
    with open(run / "learning_curve.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [200, 300, 400]


def test_actor_init_is_checked_and_sac_only() -> None:
    raw = common.read_hyperparams(common.HYPERPARAMS_DIR / "sac.yml", "PrismaticArm-v0")
    assert common.preprocess(raw).actor_init is None  # the zoo file keeps SB3's initialisation
    raw["actor_init"] = "dict(mu_scale=0.1)"
    assert common.preprocess(raw).actor_init == {"mu_scale": 0.1}
    raw["actor_init"] = {"scale": 0.0}
    with pytest.raises(ValueError, match="actor_init"):
        common.preprocess(raw)
    env = gym.make("PrismaticArm-v0", action_mode="residual")
    from stable_baselines3 import PPO

    ppo = PPO("MlpPolicy", env, n_steps=64, device="cpu")
    with pytest.raises(ValueError, match="SAC only"):
        common.init_actor_output(ppo, mu_scale=0.0)
    with pytest.raises(ValueError, match="SAC only"):
        common.scale_actor_learning_rate(ppo, 0.1)
    raw["actor_init"] = {"mu_scale": 0.0}
    raw["actor_lr_scale"] = 0.0
    with pytest.raises(ValueError, match="actor_lr_scale"):
        common.preprocess(raw)


# ---- Committed policies through the shared evaluation path ----


def test_there_are_committed_policies_with_test_evaluations() -> None:
    assert POLICIES, "no committed policies"
    for p in POLICIES:
        cfg = common.load_config(p)
        assert cfg["env_id"] == "PrismaticArm-RandomIC3-v0", p
        assert (p / "eval_test.csv").is_file() and (p / "eval_test.json").is_file(), p


@pytest.mark.parametrize("path", POLICIES, ids=[p.name for p in POLICIES])
def test_committed_policy_is_small_and_loads_with_its_normalization(path: Path) -> None:
    assert (path / "model.zip").stat().st_size < 4_000_000  # SAC's 256x256 nets: 3.2 MB
    policy = load_policy(path)
    assert policy.vec_normalize is not None and not policy.vec_normalize.training
    obs, info = gym.make("PrismaticArm-v0").reset(seed=0)
    policy.observe_reset(info)  # the episode's I_C3, for the policies that use it
    x = policy.preprocess(obs)
    # The network sees the normalized features, not the raw observation.
    assert x.shape == policy.model.observation_space.shape and not np.allclose(x[:11], obs)


def test_baseline_and_policy_evaluations_give_the_same_fields() -> None:
    policy = load_policy(HEADLINE)  # settles this episode, as the baseline does
    a = evaluate(policy, "PrismaticArm-v0", env_kwargs=policy.env_kwargs, max_episode_steps=300)
    b = evaluate(
        lambda env: PDBaseline(env, "exact"),
        "PrismaticArm-v0",
        env_kwargs={"action_mode": "residual"},
        max_episode_steps=300,
    )
    ea, eb = a.episodes[0], b.episodes[0]
    assert ea.q.shape[0] == ea.length + 1 and eb.q.shape[0] == eb.length + 1
    names = [f.name for f in dataclasses.fields(EpisodeRecord)]
    for name in names:
        va, vb = getattr(ea, name), getattr(eb, name)
        assert type(va) is type(vb), name
        if isinstance(va, np.ndarray):
            # Per-step arrays have each episode's own length (one may terminate early).
            assert va.shape[1:] == vb.shape[1:] and va.dtype == vb.dtype, name
    assert a.summary().keys() == b.summary().keys()
    assert a.to_rows()[0].keys() == b.to_rows()[0].keys()


def test_a_fixed_law_is_its_action_wrapper_with_the_network_at_zero() -> None:
    from agents.policy import ZeroGains
    from agents.wrappers import braking_inertia, braking_settings, effort_scale, gain_residual

    assert LAWS, "no committed laws"
    for law in LAWS:
        cfg = common.load_config(law)
        assert cfg["algo"] == "law" and not (law / "model.zip").exists(), law
        policy = load_policy(law)
        assert isinstance(policy.model, ZeroGains) and policy.vec_normalize is None
        assert policy.uses_i_c3 and policy.env_kwargs == {
            "action_mode": "residual",
            "residual_scale": 0.35,
        }
        ((name, kw),) = common.wrapper_specs(cfg["hyperparams"]["env_wrapper"])
        env = gym.make("PrismaticArm-RandomIC3-v0", **policy.env_kwargs)
        obs, info = env.reset(seed=3)
        policy.observe_reset(info)
        a, _ = policy.predict(obs[None])
        scale = effort_scale(env.unwrapped.settings)
        inner = gym.make("PrismaticArm-RandomIC3-v0", **policy.env_kwargs)
        wrapped: gym.Wrapper  # type: ignore[type-arg]
        if name == "agents.wrappers.GainActions":
            sched = (kw["offset"], kw["i_c3_schedule"], info["I_C3"], kw["i_c3_lighter"])
            want = gain_residual(obs, np.zeros(6), scale, scheduled_offset(*sched))
            wrapped = GainActions(inner, kw["offset"], kw["i_c3_schedule"], kw["i_c3_lighter"])
        else:
            assert name == "agents.wrappers.BrakingActions", name
            inertia = braking_inertia(obs, info["I_C3"])
            want = braking_residual(obs, np.zeros(6), scale, inertia, **braking_settings(**kw))
            wrapped = BrakingActions(inner, **kw)
        np.testing.assert_array_equal(a[0], want)
        # The same law as the training env's action wrapper with a zero action.
        wrapped.reset(seed=3)
        obs1, *_ = wrapped.step(np.zeros(6, dtype=np.float32))
        obs2, *_ = env.step(want)
        np.testing.assert_array_equal(obs1, obs2)
