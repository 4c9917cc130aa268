"""agents.wrappers: each feature once, on the native vector env, the same stack for training and
for evaluation, its episode state right in every autoreset mode."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

pytest.importorskip("stable_baselines3")

from agents import common, train  # noqa: E402
from agents.policy import TrainedPolicy  # noqa: E402
from agents.wrappers import (  # noqa: E402
    BrakingActions,
    EffortRatePenalty,
    ErrorFeatures,
    Feature,
    GainActions,
    ObserveIC3,
    OvershootPenalty,
    PeakOvershootPenalty,
    PrecisionBonus,
    error_features,
    overshoot_penalty,
    wrap,
)
from prismatic_arm.controllers import (  # noqa: E402
    BrakingController,
    BrakingLaw,
    GainSchedule,
    ScheduledController,
)
from prismatic_arm.scenario import SETTLING_BAND  # noqa: E402
from prismatic_arm.vector import make_vec  # noqa: E402

RESIDUAL = {"action_mode": "residual", "residual_scale": 0.35}
#: A stack with every kind of feature: an action law, observation features with state, rewards.
STACK = [
    ("agents.wrappers.BrakingActions", {}),
    ("agents.wrappers.OvershootPenalty", {"weight": [0.2, 0.2, 0.5], "horizon": 0.05}),
    ("agents.wrappers.PrecisionBonus", {"weight": 1.0}),
    ("agents.wrappers.EffortRatePenalty", {"weight": 0.1}),
    ("agents.wrappers.PeakOvershootPenalty", {"weight": 1.0, "exceed": 5.0, "allowance": 0.3}),
    ("agents.wrappers.ErrorFeatures", {"horizon": 0.05}),
    ("agents.wrappers.ObserveIC3", {}),
    ("agents.wrappers.LastAction", {}),
]


def _stack(env: Any) -> list[Any]:
    """The features of a wrapped vector env, innermost first."""
    out = []
    while isinstance(env, Feature):
        out.append(env)
        env = env.env
    return out[::-1]


def _vec(n: int, mode: str = "next_step", steps: int = 3000, **kw: Any) -> Any:
    return make_vec(
        "PrismaticArm-RandomIC3-v0", n, autoreset_mode=mode, max_episode_steps=steps, **RESIDUAL
    )


# ---- One stack for training and evaluation ----


def test_training_and_evaluation_stacks_are_the_same_features_in_the_same_order(
    tmp_path: Path,
) -> None:
    cfg = common.load_config(ROOT / "agents" / "policies" / "ppo-braking2")
    specs = common.wrapper_specs(cfg["hyperparams"]["env_wrapper"])
    training = train.make_train_env(cfg["env_id"], 2, 0, dict(cfg["env_kwargs"]), specs, tmp_path)
    policy = TrainedPolicy(None, None, cfg)  # type: ignore[arg-type]
    evaluation = policy.wrap_env(_vec(2))
    a, b = _stack(training.venv.venv), _stack(evaluation)  # VecMonitor(NativeVecEnv(stack))
    assert (
        [type(f) for f in a] == [type(f) for f in b] == [BrakingActions, ErrorFeatures, ObserveIC3]
    )
    assert a[0].controller.law == b[0].controller.law == BrakingLaw(**specs[0][1])
    assert a[1].horizon == b[1].horizon == 0.05
    assert training.observation_space == evaluation.single_observation_space
    assert training.action_space == evaluation.single_action_space


def test_wrap_refuses_what_is_not_a_feature() -> None:
    with pytest.raises(ValueError, match="does not exist"):
        wrap(_vec(1), [("agents.wrappers.MotionHistory", {})])
    with pytest.raises(ValueError, match="not an agents.wrappers feature"):
        wrap(_vec(1), [("gymnasium.wrappers.TimeLimit", {})])
    with pytest.raises(ValueError, match="horizon"):
        wrap(_vec(1), [("agents.wrappers.ErrorFeatures", {"horizon": -1.0})])


# ---- Episode state in every autoreset mode, and for each row ----


def _run(env: Any, actions: np.ndarray) -> tuple[list[Any], list[Any], list[Any]]:
    obs, _ = env.reset(seed=[5, 6, 7][: env.num_envs])
    seen, rewards, finals = [obs], [], []
    for a in actions:
        obs, r, term, trunc, info = env.step(a[: env.num_envs])
        seen.append(obs)
        rewards.append(r)
        finals.append(info.get("final_obs"))
    return seen, rewards, finals


def test_features_restart_with_each_episode_in_same_step_and_next_step_mode() -> None:
    # Episodes of 4 steps: same-step mode returns the next episode's first observation in the
    # ending step (the ended one in final_obs), next-step mode returns it one step later; the
    # features of both must agree, row by row, with the episode state started over.
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (13, 3, 6)).astype(np.float32)
    same = wrap(_vec(3, "same_step", steps=4), STACK)
    nxt = wrap(_vec(3, "next_step", steps=4), STACK)
    s_obs, s_rew, s_final = _run(same, actions[:10])
    # next-step mode takes one step more per episode (the reset step): its actions are ignored
    n_actions = np.concatenate([np.insert(actions[k : k + 4], 4, 0.0, axis=0) for k in (0, 4)])
    n_obs, n_rew, _ = _run(nxt, np.concatenate([n_actions, actions[8:10]]))
    for k, t in ((4, 4), (8, 9)):  # the ending step of each episode
        np.testing.assert_array_equal(s_final[k - 1], n_obs[t])  # the ended episode's features
        np.testing.assert_array_equal(s_rew[k - 1], n_rew[t - 1])
        np.testing.assert_array_equal(s_obs[k], n_obs[t + 1])  # the next one's, restarted
    # In the next episode's first observation: zeros for LastAction, the new episode's I_C3.
    assert np.all(s_obs[4][:, -6:] == 0.0)
    assert not np.array_equal(s_obs[4][:, -7], s_obs[0][:, -7])


def test_a_row_of_a_batch_has_the_features_of_a_vector_env_of_one() -> None:
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (30, 3, 6)).astype(np.float32)
    batch_obs, batch_rew, _ = _run(wrap(_vec(3, steps=12), STACK), actions)
    for i, seed in enumerate((5, 6, 7)):
        one = wrap(_vec(1, steps=12), STACK)
        obs, _ = one.reset(seed=seed)
        np.testing.assert_array_equal(obs[0], batch_obs[0][i])
        for t, a in enumerate(actions):
            obs, r, *_ = one.step(a[i : i + 1])
            np.testing.assert_array_equal(obs[0], batch_obs[t + 1][i])
            assert r[0] == batch_rew[t][i]


# ---- Action features: the package's laws ----


def test_braking_actions_at_zero_are_the_package_s_braking_controller() -> None:
    env, ref = wrap(_vec(4), [("agents.wrappers.BrakingActions", {})]), _vec(4)
    controller = BrakingController(ref, BrakingLaw())
    a_obs, _ = env.reset(seed=[1, 2, 3, 4])
    b_obs, _ = ref.reset(seed=[1, 2, 3, 4])
    state, start = None, np.ones(4, dtype=np.bool_)
    for _ in range(60):
        action, state = controller.predict(b_obs, state, start)
        start = np.zeros(4, dtype=np.bool_)
        a_obs, *_ = env.step(np.zeros((4, 6), dtype=np.float32))
        b_obs, *_ = ref.step(action)
        np.testing.assert_array_equal(a_obs, b_obs)


def test_gain_actions_at_zero_are_the_package_s_scheduled_controller() -> None:
    kw = {"offset": 0.1, "i_c3_schedule": [0, 1, 0, 0, 1, 0], "i_c3_lighter": 0.0}
    env, ref = wrap(_vec(3), [("agents.wrappers.GainActions", kw)]), _vec(3)
    law = GainSchedule(offset=0.1, schedule=kw["i_c3_schedule"], lighter=0.0)
    controller = ScheduledController(ref, law)
    env.reset(seed=[1, 2, 3])
    b_obs, _ = ref.reset(seed=[1, 2, 3])
    state = None
    for _ in range(40):
        action, state = controller.predict(b_obs, state)
        a_obs, *_ = env.step(np.zeros((3, 6), dtype=np.float32))
        b_obs, *_ = ref.step(action)
        np.testing.assert_array_equal(a_obs, b_obs)
    assert env.single_action_space.shape == (GainActions.ACTION_DIM,)


# ---- Observation features ----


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


def test_observations_stay_in_the_stack_s_space() -> None:
    env = wrap(_vec(8, steps=50), STACK)
    obs, _ = env.reset(seed=list(range(8)))
    assert obs.shape == (8, 11 + 6 + 1 + 6) and env.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(120):
        obs, *_ = env.step(rng.uniform(-1, 1, (8, 6)).astype(np.float32))
        assert env.observation_space.contains(obs)


def test_observe_ic3_and_last_action_show_the_episode_s_i_c3_and_the_previous_action() -> None:
    env = wrap(_vec(2), [("agents.wrappers.ObserveIC3", {}), ("agents.wrappers.LastAction", {})])
    obs, info = env.reset(seed=[3, 4])
    np.testing.assert_array_equal(obs[:, 11], (info["I_C3"] / 0.15).astype(np.float32))
    assert np.all(obs[:, 12:] == 0.0)
    a = np.array([[0.5, -2.0, 0.1], [0.0, 0.3, 3.0]], dtype=np.float32)
    obs, *_ = env.step(a)
    np.testing.assert_array_equal(obs[:, 12:], np.clip(a, -1.0, 1.0))
    np.testing.assert_array_equal(obs[:, 11], (info["I_C3"] / 0.15).astype(np.float32))


# ---- Reward features ----


def test_overshoot_penalty_is_zero_before_the_target_and_positive_past_it() -> None:
    b = np.asarray(SETTLING_BAND)
    d = np.array([1.0, 1.0, 1.0])  # d = -sign(e(0)): started below the target, e = q - qf < 0
    w = np.array([0.05, 0.05, 0.05])
    no = np.zeros(3)
    short = overshoot_penalty(-3 * b, no, d, w, 0.0, no, 10.0)
    past = overshoot_penalty(np.array([2 * b[0], -3 * b[1], -3 * b[2]]), no, d, w, 0.0, no, 10.0)
    assert short == 0.0 and past == pytest.approx(0.05 * (1 + 2))
    # Looking ahead: short of the target but arriving within the horizon pays already.
    ahead = overshoot_penalty(-3 * b, np.array([1.0, 0, 0]), d, w, 0.05, no, 10.0)
    assert ahead > 0.0
    # The allowance (in bands) leaves excursions up to it free; a margin charges short of it.
    allow = overshoot_penalty(np.array([0.4 * b[0], 0, 0]), no, d, w, 0.0, -0.5 * np.ones(3), 10)
    margin = overshoot_penalty(np.array([-0.2 * b[0], 0, 0]), no, d, w, 0.0, 0.5 * np.ones(3), 10)
    assert allow == 0.0 and margin > 0.0


def test_peak_overshoot_penalty_sums_to_the_episode_s_overshoot_metric() -> None:
    # Over an episode the penalty is weight * (peak overshoot / band) plus `exceed` for each
    # coordinate past its allowance: checked against the env's own overshoot metric.
    weight, exceed, allowance = np.array([1.0, 2.0, 0.5]), np.array([7.0, 3.0, 11.0]), 0.3
    b = np.asarray(SETTLING_BAND)
    for mode in ("next_step", "same_step"):
        kw = {"action_mode": "effort", "autoreset_mode": mode, "max_episode_steps": 150}
        env = PeakOvershootPenalty(
            make_vec("PrismaticArm-RandomIC3-v0", 3, **kw), weight, exceed, allowance
        )
        ref = make_vec("PrismaticArm-RandomIC3-v0", 3, **kw)
        env.reset(seed=[3, 4, 5])
        _, info = ref.reset(seed=[3, 4, 5])
        rng = np.random.default_rng(4)
        charged, done, positive = np.zeros(3), np.zeros(3, dtype=np.bool_), 0
        for _ in range(150):
            # full effort towards the target, and noise: every coordinate crosses it
            a = np.clip(-0.8 * np.sign(info["errors"]) + rng.normal(0.0, 0.3, (3, 3)), -1, 1)
            _, r, term, trunc, info = env.step(a)
            _, r0, *_ = ref.step(a)
            charged += np.where(done, 0.0, r0 - r)
            ended = (term | trunc) & ~done
            if ended.any():
                ended_info = info["final_info"] if mode == "same_step" else info
                peak = np.asarray(ended_info["episode_metrics"]["overshoot"])[ended] / b
                expect = (weight * peak + np.where(peak > allowance, exceed, 0.0)).sum(axis=-1)
                np.testing.assert_allclose(charged[ended], expect, rtol=1e-9, atol=1e-9)
                positive += int(np.sum(expect > 0.0))
                done |= ended
            if done.all():
                break
        assert done.all() and positive == 3  # each episode overshoots: the sums are not 0


def test_reward_features_shape_the_reward_and_leave_the_env_s_return() -> None:
    base, env = _vec(2, steps=30), wrap(_vec(2, steps=30), STACK[1:4])
    base.reset(seed=[1, 2])
    env.reset(seed=[1, 2])
    rng = np.random.default_rng(2)
    shaped = 0
    for _ in range(30):
        a = rng.uniform(-1, 1, (2, 3))
        _, r0, *_, i0 = base.step(a)
        _, r1, *_, i1 = env.step(a)
        shaped += int(np.sum(r0 != r1))
        np.testing.assert_array_equal(i0["errors"], i1["errors"])  # the env itself unchanged
    assert shaped > 30  # every step after the first charges the random actions' changes
    em0, em1 = i0["episode_metrics"], i1["episode_metrics"]  # the ending step's (next-step)
    np.testing.assert_array_equal(em0["return"], em1["return"])  # the env's own return


def test_effort_rate_penalty_charges_changes_of_the_action_only_from_the_second_step() -> None:
    env = EffortRatePenalty(_vec(2), weight=0.1)
    ref = _vec(2)
    env.reset(seed=[1, 2])
    ref.reset(seed=[1, 2])
    a = np.array([[0.5, 0.0, 0.0], [0.0, 0.0, 0.0]])
    _, r, *_ = env.step(a)
    _, r0, *_ = ref.step(a)
    np.testing.assert_array_equal(r, r0)  # the first step of an episode: nothing to compare
    b = np.array([[-0.5, 0.0, 0.0], [0.0, 0.0, 0.0]])
    _, r, *_ = env.step(b)
    _, r0, *_ = ref.step(b)
    np.testing.assert_allclose(r0 - r, [0.1 * 1.0 / 3, 0.0], rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    ("cls", "kwargs", "name"),
    [
        (OvershootPenalty, {"weight": -1.0}, "weight"),
        (OvershootPenalty, {"horizon": -0.1}, "horizon"),
        (PeakOvershootPenalty, {"exceed": -1.0}, "exceed"),
        (PeakOvershootPenalty, {"allowance": [0.1, 0.2]}, "allowance"),
        (PrecisionBonus, {"weight": math.nan}, "weight"),
        (EffortRatePenalty, {"weight": -1.0}, "weight"),
        (BrakingActions, {"omega": -1.0}, "omega"),
        (GainActions, {"offset": 5.0}, "offset"),
    ],
)
def test_bad_settings_are_refused_naming_them(cls: type, kwargs: dict[str, Any], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        cls(_vec(1), **kwargs)
