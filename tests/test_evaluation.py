"""The evaluation path: metrics on hand-made signals, recorded trajectories, seeds, summaries,
and the same code for the baseline, a dummy recurrent policy and a Stable-Baselines3 model."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import prismatic_arm  # noqa: F401  (registers the ids)
from prismatic_arm import metrics
from prismatic_arm.controllers import PDBaseline
from prismatic_arm.evaluation import EpisodeRecord, EvaluationResult, evaluate

DT = 0.01
B = 1e-3  # the settling band e_i0


def _three(sig: np.ndarray) -> np.ndarray:
    """The same signal on all three coordinates, (K, 3)."""
    return np.repeat(sig[:, None], 3, axis=1)


# ---- The metric functions on hand-made signals ----


def test_overdamped_signal_has_no_overshoot_and_settles_where_it_enters_the_band() -> None:
    t = np.arange(1000) * DT
    e = -0.2 * np.exp(-t)  # from below, never crosses: |e| < 1e-3 from t > ln(200) = 5.298 s
    over, ts = metrics.response_metrics(_three(e), DT)
    np.testing.assert_array_equal(over, 0.0)
    np.testing.assert_allclose(ts, 5.30, atol=1e-12)


def test_ringing_signal_overshoot_is_its_first_peak_and_settles_after_the_last_exit() -> None:
    t = np.arange(3000) * DT
    wd, sigma = 2.0 * math.pi, 0.5  # period 1 s, envelope 0.1 exp(-t/2)
    e = -0.1 * np.exp(-sigma * t) * np.cos(wd * t)
    over, ts = metrics.response_metrics(_three(e), DT)
    # The first excursion past the target (e > 0) peaks near t = 0.5 s at about 0.1 exp(-0.25)
    # (a little earlier and higher: the decay shifts the peak by atan(sigma / wd) / wd).
    first_peak = np.max(e[(t > 0.25) & (t < 0.75)])
    np.testing.assert_allclose(over, first_peak, rtol=0, atol=0)
    assert first_peak == pytest.approx(0.1 * math.exp(-0.25), rel=5e-3)
    # The envelope crosses 1e-3 at 2 ln(100) = 9.21 s; the last sample outside lies before it.
    last_out = np.flatnonzero(np.abs(e) >= B)[-1]
    np.testing.assert_allclose(ts, (last_out + 1) * DT, atol=1e-12)
    assert 8.5 < ts[0] <= 9.22


def test_leaving_and_reentering_the_band_resets_the_settling_time() -> None:
    e = np.full(1000, 5e-4)
    e[:100] = np.linspace(-0.05, -2e-3, 100)  # approach from below: inside from t = 1.00 s
    e[400:450] = 3e-3  # leaves the band at 4.00 s, back inside from 4.50 s
    _, ts = metrics.response_metrics(_three(e), DT)
    np.testing.assert_allclose(ts, 4.50, atol=1e-12)
    e[-1] = -2e-3  # outside again at the very end: not settled
    over, ts = metrics.response_metrics(_three(e), DT)
    assert np.all(np.isinf(ts))
    np.testing.assert_allclose(over, 3e-3, atol=0)  # largest excursion past the target


# ---- evaluate() ----


def _baseline_result(**kw: Any) -> EvaluationResult:
    return evaluate(
        lambda env: PDBaseline(env, "exact"),
        "PrismaticArm-IC3-0.05-v0",
        env_kwargs={"action_mode": "residual"},
        **kw,
    )


def test_record_has_the_documented_shapes_and_is_consistent() -> None:
    res = _baseline_result(max_episode_steps=400)
    assert isinstance(res, EvaluationResult) and res.dt == DT
    (ep,) = res.episodes
    assert isinstance(ep, EpisodeRecord)
    T = ep.length
    assert T == 400 and not ep.terminated and ep.termination is None
    assert ep.t.shape == (T + 1,) and ep.q.shape == ep.v.shape == ep.errors.shape == (T + 1, 3)
    for arr in (ep.N, ep.p, ep.friction, ep.rewards):
        assert arr.shape == (T,)
    assert ep.efforts.shape == (T, 3)
    np.testing.assert_allclose(ep.t, np.arange(T + 1) * DT, rtol=0, atol=1e-12)
    # The episode's start and target: the ones the id draws with the episode's reset seed.
    ref = gym.make("PrismaticArm-IC3-0.05-v0")
    _, info = ref.reset(seed=ep.seed)
    np.testing.assert_array_equal(ep.q[0], ref.unwrapped.state[:3])
    np.testing.assert_array_equal(ep.v[0], 0.0)
    np.testing.assert_allclose(ep.errors, ep.q - info["target"], atol=1e-15)
    assert ep.return_ == sum(ep.rewards.tolist())  # the env's sequential float64 sum
    assert ep.I_C3 == 0.05
    # 4 s is too short for this drawn episode to settle (over the whole horizon q1, q2, q3
    # settle at 10.51, 8.50, 4.28 s): not a success.
    assert not ep.success and math.isinf(ep.max_settling_time)
    assert np.all(np.isinf(ep.settling_time))


def test_metrics_are_the_envs_and_equal_metrics_py_offline() -> None:
    res = _baseline_result()
    ep = res.episodes[0]
    over, ts = metrics.response_metrics(ep.errors, DT)
    np.testing.assert_array_equal(ep.overshoot, over)
    np.testing.assert_array_equal(ep.settling_time, ts)
    assert ep.success and np.all(np.isfinite(ep.settling_time))
    # record=False keeps the metrics and drops the trajectory.
    lean = _baseline_result(record=False).episodes[0]
    np.testing.assert_array_equal(lean.overshoot, ep.overshoot)
    np.testing.assert_array_equal(lean.settling_time, ep.settling_time)
    assert lean.return_ == ep.return_ and lean.t.shape == (0,) and lean.efforts.shape == (0, 3)


def test_episode_k_resets_with_seed_plus_k() -> None:
    res = evaluate(
        lambda env: PDBaseline(env, "exact", sampled=True),
        "PrismaticArm-RandomIC3-v0",
        n_episodes=3,
        seed=10,
        env_kwargs={"action_mode": "effort"},
        max_episode_steps=5,
    )
    env = gym.make("PrismaticArm-RandomIC3-v0")
    for k, ep in enumerate(res.episodes):
        _, info = env.reset(seed=10 + k)
        assert ep.seed == 10 + k and ep.I_C3 == info["I_C3"]
    assert len({ep.I_C3 for ep in res.episodes}) == 3


def test_summary_and_rows() -> None:
    res = evaluate(
        lambda env: PDBaseline(env, "exact"),
        "PrismaticArm-RandomIC3-v0",
        n_episodes=2,
        env_kwargs={"action_mode": "residual"},
    )
    s = res.summary()
    eps = res.episodes
    assert s["n_episodes"] == 2 and s["success_rate"] == 1.0
    for j, c in enumerate(("q1", "q2", "q3")):
        assert s[f"overshoot_{c}"] == pytest.approx(np.mean([e.overshoot[j] for e in eps]))
        assert s[f"settling_time_{c}"] == pytest.approx(np.mean([e.settling_time[j] for e in eps]))
    assert s["max_settling_time"] == pytest.approx(np.mean([e.max_settling_time for e in eps]))
    assert s["return_mean"] == pytest.approx(np.mean([e.return_ for e in eps]))
    rows = res.to_rows()
    assert [r["seed"] for r in rows] == [0, 1]
    assert rows[1]["settling_time_q2"] == eps[1].settling_time[1]
    assert rows[0]["env_id"] == "PrismaticArm-RandomIC3-v0" and rows[0]["success"] is True


def test_termination_is_recorded_and_is_no_success() -> None:
    class PushSliderOut:
        def predict(self, obs: Any, state: Any = None, episode_start: Any = None,
                    deterministic: bool = True) -> tuple[np.ndarray, Any]:  # fmt: skip
            return np.array([0.0, 0.0, 1.0], dtype=np.float32), state

    res = evaluate(PushSliderOut(), "PrismaticArm-v0", n_episodes=2)
    for ep in res.episodes:
        assert ep.terminated and ep.termination == "out_of_travel" and not ep.success
        assert ep.length < 100 and ep.q.shape == (ep.length + 1, 3)
        assert np.all(np.isinf(ep.settling_time))
    assert res.summary()["success_rate"] == 0.0


def test_recurrent_state_and_episode_start_are_passed_as_sb3_does() -> None:
    calls: list[tuple[Any, bool]] = []

    class Recurrent:
        def predict(self, obs: Any, state: Any = None, episode_start: Any = None,
                    deterministic: bool = False) -> tuple[np.ndarray, Any]:  # fmt: skip
            calls.append((state, bool(episode_start[0])))
            assert deterministic is True
            return np.zeros(3, dtype=np.float32), (0 if state is None else state + 1)

    evaluate(Recurrent(), "PrismaticArm-v0", n_episodes=2, max_episode_steps=3)
    assert calls == [(None, True), (0, False), (1, False)] * 2


def test_invalid_arguments_raise() -> None:
    with pytest.raises(ValueError):
        _baseline_result(n_episodes=0)
    with pytest.raises(TypeError):
        evaluate(object(), "PrismaticArm-v0")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        evaluate(lambda env: object(), "PrismaticArm-v0")  # type: ignore[arg-type,return-value]


def test_a_stable_baselines3_model_goes_through_the_same_path() -> None:
    sb3 = pytest.importorskip("stable_baselines3")
    model = sb3.PPO(
        "MlpPolicy", gym.make("PrismaticArm-v0"), n_steps=16, batch_size=16, seed=0, device="cpu"
    )
    res = evaluate(model, "PrismaticArm-v0", n_episodes=2, max_episode_steps=20)
    for ep in res.episodes:
        assert ep.efforts.shape[1] == 3 and ep.length == ep.rewards.size
        over, ts = metrics.response_metrics(ep.errors, DT)
        np.testing.assert_array_equal(ep.overshoot, over)
        np.testing.assert_array_equal(ep.settling_time, ts)


def test_a_policy_with_its_own_features_is_sent_to_the_protocol() -> None:
    class Featured:
        def wrap_env(self, env):  # type: ignore[no-untyped-def]
            return env

        def predict(self, obs, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
            return np.zeros(3, dtype=np.float32), state

    with pytest.raises(TypeError, match="run_split"):
        evaluate(Featured(), "PrismaticArm-v0", max_episode_steps=5)


def test_the_bang_bang_bound_matches_a_hand_computation() -> None:
    from prismatic_arm.bounds import bang_bang_bound
    from prismatic_arm.params import ArmParams

    b = bang_bang_bound(0.15)  # the paper's manoeuvre
    p = ArmParams(I_C3=0.15)
    # q2: J = m2 L2^2/4 + I_C2 + I_C3 + m3 q3^2 at q3 = 0.1 m; holding g2 = b g cos q2 at pi/4.
    J2 = 0.25 * p.m2 * p.L2**2 + p.I_C2 + p.I_C3 + p.m3 * 0.1**2
    g2 = (0.5 * p.m2 * p.L2 + p.m3 * 0.1) * p.g * math.cos(math.pi / 4)
    t2 = 2 * math.sqrt((math.pi / 12) * J2 / (1.5 - g2))
    assert b.times[1] == pytest.approx(t2, rel=1e-12)
    assert b.t_bb == pytest.approx(t2, rel=1e-12)
    assert bang_bang_bound(0.0).t_bb < b.t_bb < 1.0
