"""The evaluation protocol: disjoint seed splits, identical episodes for every policy, the
per-episode measurements against their definitions, and the target's criteria."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from prismatic_arm import protocol, task
from prismatic_arm.bounds import bang_bang_bound
from prismatic_arm.controllers import PDBaseline
from prismatic_arm.evaluation import evaluate
from prismatic_arm.params import ArmParams
from prismatic_arm.vector import make_vec

ID = "PrismaticArm-IC3-0.15-v0"


class ConstantResidual:
    """A stand-in policy: the same residual action in every row."""

    def __init__(self, action: tuple[float, float, float]) -> None:
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
        return np.tile(self.action, (np.asarray(obs).shape[0], 1)), state


def test_seed_splits_are_disjoint_from_each_other_and_from_training() -> None:
    ranges = [protocol.TRAINING_SEEDS, *protocol.SPLITS.values()]
    for i, (a0, a1) in enumerate(ranges):
        assert a1 - a0 >= protocol.N_EPISODES
        for b0, b1 in ranges[i + 1 :]:
            assert a1 <= b0 or b1 <= a0
    val = set(protocol.split_seeds("validation", 1000))
    test = set(protocol.split_seeds("test", 1000))
    assert not val & test and len(val) == len(test) == 1000
    assert protocol.split_seeds("test", 3) == [2_000_000, 2_000_001, 2_000_002]
    with pytest.raises(ValueError, match="split"):
        protocol.split_seeds("train")
    with pytest.raises(ValueError, match="n_episodes"):
        protocol.split_seeds("test", 1001)


def test_training_seeds_that_reach_a_held_out_split_are_refused() -> None:
    protocol.check_training_seeds(0, 16)
    protocol.check_training_seeds(999_984, 16)
    with pytest.raises(ValueError, match="training range"):
        protocol.check_training_seeds(999_990, 16)  # env 10 would reset with 1_000_000
    with pytest.raises(ValueError, match="training range"):
        protocol.check_training_seeds(2_000_000, 1)
    with pytest.raises(ValueError, match="training range"):
        protocol.check_training_seeds(-1, 1)


def test_the_episodes_are_drawn_and_differ_within_a_split() -> None:
    res = protocol.run_baseline(ID, "validation", 8, max_episode_steps=5, bounds=False)
    starts = {e.start for e in res.episodes}
    targets = {e.target for e in res.episodes}
    assert len(starts) == len(targets) == 8
    for e in res.episodes:
        for q, (lo, hi) in zip(e.start, task.START_RANGE, strict=True):
            assert lo <= q <= hi
        for q, (lo, hi) in zip(e.target, task.TARGET_RANGE, strict=True):
            assert lo <= q <= hi


def test_baseline_and_a_policy_see_identical_episodes() -> None:
    base = protocol.run_baseline(ID, "test", 6, max_episode_steps=50, bounds=False)
    other = protocol.run_split(
        ConstantResidual((0.3, -0.2, 0.1)),
        ID,
        "test",
        6,
        env_kwargs={"action_mode": "residual", "residual_scale": 0.4},
        max_episode_steps=50,
        bounds=False,
    )
    protocol.check_same_episodes(other, base)
    for a, b in zip(other.episodes, base.episodes, strict=True):
        assert (a.seed, a.start, a.target, a.I_C3) == (b.seed, b.start, b.target, b.I_C3)
        assert a.settling_time != b.settling_time or a.overshoot != b.overshoot
    # Another split, or one start changed, is refused.
    val = protocol.run_baseline(ID, "validation", 6, max_episode_steps=50, bounds=False)
    with pytest.raises(ValueError, match="different episodes"):
        protocol.check_same_episodes(val, base)
    moved = dataclasses.replace(base.episodes[2], start=(0.0, 0.0, 0.05))
    tampered = dataclasses.replace(base, episodes=[*base.episodes[:2], moved, *base.episodes[3:]])
    with pytest.raises(ValueError, match="starts differently"):
        protocol.check_same_episodes(tampered, base)


def test_vector_episodes_equal_the_single_env_episodes_with_the_same_seeds() -> None:
    n, steps = 3, 400
    res = protocol.run_baseline(ID, "validation", n, max_episode_steps=steps, bounds=False)
    single = evaluate(
        lambda env: PDBaseline(env, "exact"),
        ID,
        n_episodes=n,
        seed=protocol.SPLITS["validation"][0],
        env_kwargs=dict(protocol.BASELINE_ENV_KWARGS),
        max_episode_steps=steps,
    )
    for e, r in zip(res.episodes, single.episodes, strict=True):
        assert e.seed == r.seed
        assert e.start == tuple(r.q[0]) and e.I_C3 == r.I_C3
        assert e.settling_time == tuple(r.settling_time)
        assert e.overshoot == tuple(r.overshoot)
        assert e.return_ == r.return_ and e.length == r.length == steps
        # Final error: mean |e_i| over the last second (the last 100 outputs after a step).
        window = np.abs(r.errors[-100:]).mean(axis=0)
        np.testing.assert_allclose(e.final_error, window, rtol=1e-15, atol=0)
        expected_effort = np.abs(r.efforts).max(axis=0) / np.asarray(task.DEFAULT_EFFORT_LIMITS)
        np.testing.assert_allclose(e.max_effort, expected_effort, rtol=1e-15, atol=0)


def test_each_episode_carries_the_bang_bang_bound_of_its_own_start_and_target() -> None:
    res = protocol.run_baseline(ID, "test", 3, max_episode_steps=10)
    for e in res.episodes:
        b = bang_bang_bound(e.I_C3, e.start, e.target, grid=protocol.BOUND_GRID)
        assert e.t_bb == b.t_bb > 0.0
    assert len({e.t_bb for e in res.episodes}) == 3


def test_the_bang_bang_bound_is_its_definition_over_the_grid() -> None:
    # J_i = max M_ii and max |h_i| with h = (g1 + g2, g2, g3) over the box's grid points, from
    # the public dynamics.mass_matrix and dynamics.gravity_forces, point by point; then
    # t_i = 2 sqrt(d_i J_i / u_i).
    from itertools import product

    from prismatic_arm import dynamics
    from prismatic_arm.params import ArmParams
    from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS

    start, target, i_c3, grid = (0.3, -0.4, 0.05), (-0.2, 0.5, 0.18), 0.1, 4
    params = ArmParams(I_C3=i_c3)
    axes = [np.linspace(min(a, b), max(a, b), grid) for a, b in zip(start, target, strict=True)]
    J = np.zeros(3)
    hold = np.zeros(3)
    for q in product(*axes):
        J = np.maximum(J, np.diag(dynamics.mass_matrix(params, q)))
        g = dynamics.gravity_forces(params, q)
        hold = np.maximum(hold, np.abs([g[0] + g[1], g[1], g[2]]))
    net = np.asarray(DEFAULT_EFFORT_LIMITS) - hold
    times = 2.0 * np.sqrt(np.abs(np.subtract(target, start)) * J / net)
    b = bang_bang_bound(i_c3, start, target, grid=grid)
    np.testing.assert_array_equal(b.inertia, J)
    np.testing.assert_array_equal(b.holding, hold)
    np.testing.assert_array_equal(b.times, times)
    assert b.t_bb == times.max()


def test_a_terminated_episode_has_no_final_error_and_does_not_succeed() -> None:
    # Full effort on the slider pushes it out of its travel within the first second.
    res = protocol.run_split(
        ConstantResidual((0.0, 0.0, 1.0)),
        ID,
        "validation",
        2,
        env_kwargs={"action_mode": "effort"},
        bounds=False,
    )
    for e in res.episodes:
        assert e.terminated and e.status == "out_of_travel" and e.length < 100
        assert not e.success and e.final_error == (math.inf,) * 3


def _outcome(**kw: object) -> protocol.Outcome:
    base = dict(
        env_id=ID,
        seed=0,
        I_C3=0.15,
        start=(0.0, 0.0, 0.05),
        target=(0.5, 0.5, 0.05),
        settling_time=(1.0, 2.0, 0.5),
        overshoot=(0.0, 0.0, 0.0),
        final_error=(1e-5, 1e-5, 1e-5),
        terminated=False,
        status="ok",
        return_=0.0,
        length=3000,
        max_effort=(0.5, 0.5, 0.5),
        t_bb=0.5,
    )
    base.update(kw)
    return protocol.Outcome(**base)  # type: ignore[arg-type]


def test_the_target_criteria_on_hand_made_episodes() -> None:
    baseline = _outcome(settling_time=(10.0, 12.0, 3.0), overshoot=(0.01, 2e-4, 0.0))
    fast = protocol.Paired(_outcome(), baseline, 30.0)
    assert fast.ratio == 2.0 / 12.0 and fast.fast and fast.overshoot_ok and fast.meets
    assert fast.on_target and fast.target and fast.policy.bb_multiple == 4.0
    # Exactly a quarter of the baseline's time still meets it; just above does not.
    assert protocol.Paired(_outcome(settling_time=(3.0, 3.0, 3.0)), baseline, 30.0).fast
    assert not protocol.Paired(_outcome(settling_time=(3.01, 0, 0)), baseline, 30.0).fast
    # Overshoot: up to the baseline's, or half a band where the baseline's is smaller.
    ok = _outcome(overshoot=(0.01, 5e-4, 5e-4))
    assert protocol.Paired(ok, baseline, 30.0).overshoot_ok
    for over in ((0.0101, 0, 0), (0, 5.01e-4, 0), (0, 0, 5.01e-4)):
        assert not protocol.Paired(_outcome(overshoot=over), baseline, 30.0).overshoot_ok
    # At rest on target: a quarter band; an unsettled episode is censored at the horizon.
    assert not protocol.Paired(_outcome(final_error=(0, 2.6e-4, 0)), baseline, 30.0).on_target
    unsettled = protocol.Paired(_outcome(settling_time=(math.inf, 1, 1)), baseline, 30.0)
    assert unsettled.ratio == 30.0 / 12.0 and not unsettled.fast and not unsettled.target
    s = protocol.summarize([fast, unsettled])
    assert s["success"] == 0.5 and s["target"] == 0.5 and s["median_ratio"] == (2 / 12 + 2.5) / 2


# ---- Faults a golden file would hide: each property on hand-made or tiny runs ----


def test_a_baseline_that_never_settles_is_censored_at_the_horizon() -> None:
    """The ratio censors both settling times at the horizon: a baseline that never settles
    counts as settling at the horizon (30 s), so a policy settling in 6 s has ratio 0.2 (fast),
    not 6 / inf = 0; and two unsettled episodes tie at 1, not inf / inf."""
    never = _outcome(settling_time=(math.inf, 2.0, math.inf))
    pair = protocol.Paired(_outcome(settling_time=(6.0, 1.0, 0.5)), never, 30.0)
    assert pair.ratio == 6.0 / 30.0 and pair.fast
    both = protocol.Paired(_outcome(settling_time=(math.inf, 1.0, 1.0)), never, 30.0)
    assert both.ratio == 1.0 and not both.fast
    assert protocol.summarize([pair, both])["median_ratio"] == (0.2 + 1.0) / 2


def _split(episodes: list[protocol.Outcome], steps: int = 1000) -> protocol.SplitResult:
    return protocol.SplitResult("p", ID, "test", {}, steps, episodes)


def test_compare_pairs_each_episode_at_the_runs_horizon() -> None:
    """compare: the horizon is the run's max_episode_steps times the control period."""
    eps = [_outcome(seed=s, settling_time=(math.inf, 1.0, 1.0)) for s in (7, 8)]
    base = [_outcome(seed=s, settling_time=(2.0, 2.0, 2.0)) for s in (7, 8)]
    pairs = protocol.compare(_split(eps, 1000), _split(base, 1000))
    assert [p.horizon_s for p in pairs] == [1000 * task.DT] * 2
    assert [p.policy.seed for p in pairs] == [7, 8] and pairs[0].ratio == 10.0 / 2.0


def test_check_same_episodes_refuses_different_seeds_in_either_order() -> None:
    a = _split([_outcome(seed=1), _outcome(seed=2)])
    b = _split([_outcome(seed=1), _outcome(seed=3)])
    c = _split([_outcome(seed=1)])
    for x, y in ((a, b), (b, a), (a, c), (c, a)):
        with pytest.raises(ValueError, match="different episodes"):
            protocol.check_same_episodes(x, y)
        with pytest.raises(ValueError, match="different episodes"):
            protocol.compare(x, y)
    protocol.check_same_episodes(a, a)


def test_each_split_has_exactly_its_thousand_seeds() -> None:
    for split, (first, end) in protocol.SPLITS.items():
        assert end - first == 1000
        assert protocol.split_seeds(split, 1000)[-1] == first + 999
        for bad in (0, 1001):
            with pytest.raises(ValueError, match="n_episodes"):
                protocol.split_seeds(split, bad)


def test_the_final_error_is_inf_unless_a_full_window_ends_unterminated() -> None:
    window = round(protocol.FINAL_WINDOW_S / task.DT)
    e = np.full((window + 5, 3), 2e-4)
    e[-window:] = [1e-4, -2e-4, 3e-4]
    assert protocol.final_error(e, False) == pytest.approx((1e-4, 2e-4, 3e-4), rel=1e-12)
    assert protocol.final_error(e, True) == (math.inf,) * 3  # terminated
    assert protocol.final_error(e[: window - 1], False) == (math.inf,) * 3  # too short


def test_an_outcomes_row_has_every_coordinate_of_every_measurement() -> None:
    o = _outcome(max_effort=(0.1, 0.2, 0.3), final_error=(1e-5, 2e-5, 3e-5))
    row = o.row()
    for name in ("start", "target", "settling_time", "overshoot", "final_error", "max_effort"):
        for j, c in enumerate(("q1", "q2", "q3")):
            assert row[f"{name}_{c}"] == getattr(o, name)[j]
    assert row["max_settling_time"] == 2.0 and row["bb_multiple"] == 4.0 and row["success"]


class Recording(ConstantResidual):
    """A ConstantResidual that records the ``deterministic`` flag it is called with."""

    def __init__(self, action: tuple[float, float, float]) -> None:
        super().__init__(action)
        self.flags: list[bool] = []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
        self.flags.append(deterministic)
        return super().predict(obs, state, episode_start, deterministic)


def test_policies_run_deterministic_by_default_and_baselines_are_cached() -> None:
    pol = Recording((0.0, 0.0, 0.0))
    kw = {"action_mode": "residual"}
    res = protocol.run_split(pol, ID, "test", 2, env_kwargs=kw, max_episode_steps=3, bounds=False)
    assert pol.flags == [True] * 3 and len(res.episodes) == 2
    cache: dict[str, protocol.SplitResult] = {}
    out = protocol.evaluate_ids(pol, "test", 2, kw, cache, max_episode_steps=3, ids=(ID,))
    assert list(cache) == [ID] and cache[ID].name == "baseline"
    assert [p.baseline for p in out[ID]] == cache[ID].episodes
    again = protocol.evaluate_ids(pol, "test", 2, kw, None, max_episode_steps=3, ids=(ID,))
    assert [p.baseline for p in again[ID]] == cache[ID].episodes


class SwitchAt:
    """Effort mode: row 0 pushes its slider out (ends within 10 steps), row 1 lets it slide (ends
    after 12); from step ``t_switch`` on, full M_c01 effort in every row."""

    def __init__(self, t_switch: int) -> None:
        self.t, self.t_switch = 0, t_switch

    def predict(self, obs, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
        a = np.zeros((np.asarray(obs).shape[0], 3), np.float32)
        a[0, 2] = 1.0
        if self.t >= self.t_switch:
            a[:, 0] = 1.0
        self.t += 1
        return a, state


def test_an_ended_episodes_largest_effort_is_its_own() -> None:
    """A row whose episode has ended goes on being stepped (autoreset) until every row is done:
    the efforts of its next episode are not its episode's."""
    kw = {"action_mode": "effort"}
    res = protocol.run_split(SwitchAt(12), ID, "validation", 2, env_kwargs=kw, bounds=False)
    first, second = res.episodes
    assert first.length < 12 < second.length and first.terminated and second.terminated
    assert first.max_effort == (0.0, 0.0, 1.0)  # M_c01 came after its end
    assert second.max_effort[0] == 1.0  # ... and inside the other's episode


def test_the_refusal_of_training_seeds_names_the_range_they_reach() -> None:
    with pytest.raises(ValueError, match=r"training seeds 999990 \.\. 1000005 leave"):
        protocol.check_training_seeds(999_990, 16)


def test_outcomes_and_pairs_cannot_be_changed_after_the_fact() -> None:
    o = _outcome()
    pair = protocol.Paired(o, _outcome(), 30.0)
    for record, name in ((o, "settling_time"), (pair, "horizon_s")):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(record, name, 0.0)


def test_a_split_has_a_hundred_episodes_and_their_bounds_by_default() -> None:
    """The results tables' defaults: 100 episodes per split and id, each with its bang-bang
    bound (run_split's own defaults, not run_baseline's)."""
    assert protocol.split_seeds("test") == list(range(2_000_000, 2_000_100))
    res = protocol.run_split(ConstantResidual((0.0, 0.0, 0.0)), ID, "test", 2, max_episode_steps=2)
    assert all(math.isfinite(e.t_bb) and e.t_bb > 0.0 for e in res.episodes)


def test_each_episode_is_bounded_on_its_own_arm_and_effort_limits() -> None:
    # The bound of an episode is that of the arm the env ran (here a heavier slider) under the
    # env's effort limits, not the paper's arm under the default limits.
    limits = (5.0, 2.0, 6.0)
    kw = {**protocol.BASELINE_ENV_KWARGS, "m3": 0.3, "effort_limits": limits}
    res = protocol.run_split(
        PDBaseline, "PrismaticArm-IC3-0.10-v0", "test", 3, kw, max_episode_steps=5
    )
    for ep in res.episodes:
        arm = ArmParams(m3=0.3, I_C3=ep.I_C3)
        want = bang_bang_bound(ep.I_C3, ep.start, ep.target, limits, protocol.BOUND_GRID, arm)
        paper = bang_bang_bound(ep.I_C3, ep.start, ep.target, grid=protocol.BOUND_GRID)
        assert ep.t_bb == want.t_bb != paper.t_bb
        assert want.inertia[2] == pytest.approx(0.3, rel=1e-12)  # M33 is the slider's mass


def test_random_arm_episodes_are_bounded_on_the_drawn_arm() -> None:
    res = protocol.run_split(
        PDBaseline,
        "PrismaticArm-RandomArm-v0",
        "test",
        4,
        protocol.BASELINE_ENV_KWARGS,
        max_episode_steps=5,
    )
    venv = make_vec("PrismaticArm-RandomArm-v0", 4, **protocol.BASELINE_ENV_KWARGS)
    venv.reset(seed=res.seeds)
    arms = venv.get_attr("params")
    venv.close()
    assert len({a.m3 for a in arms}) == 4  # the id draws the slider's mass
    for ep, arm in zip(res.episodes, arms, strict=True):
        want = bang_bang_bound(arm.I_C3, ep.start, ep.target, grid=protocol.BOUND_GRID, arm=arm)
        assert ep.t_bb == want.t_bb
