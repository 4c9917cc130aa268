"""Bearing friction (``friction="bearing"``): its reduction to Coulomb friction, energy, the
analytic case of a stuck slider under a pure couple, the Painlevé map, and the env and the vector
env on it. The contact forces and the case-by-case solve are checked against an independent
Kane derivation in ``test_bearing_derivation.py``."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from test_dynamics import NO_LAW, simulate, total_energy

from prismatic_arm import bearing, benchmark, results
from prismatic_arm import dynamics as d
from prismatic_arm import integrate as it
from prismatic_arm.env import PrismaticArmEnv
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import PAPER_START
from prismatic_arm.vector import PrismaticArmVectorEnv

READINGS = ("chain", "paper")


# ---- Parameters ----


@pytest.mark.parametrize("bad", [0.0, -0.01, math.inf, math.nan, "0.02", True])
def test_bearing_length_is_validated_naming_it(bad: object) -> None:
    with pytest.raises(ValueError, match="bearing_length"):
        ArmParams(friction="bearing", bearing_length=bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="bearing_length"):
        PrismaticArmEnv(friction="bearing", bearing_length=bad)  # type: ignore[arg-type]


def test_only_the_bearing_model_feels_the_length() -> None:
    P = ArmParams(friction="coulomb", bearing_length=0.01).packed()
    assert P[d.P_BEAR_W] == 0.0 and P[d.P_INV_ELL] == 1.0 / 0.01
    P = ArmParams(friction="bearing", bearing_length=0.01).packed()
    assert P[d.P_BEAR_W] == 2.0 / 0.01
    # Without friction at all the bearing is frictionless, packed as such.
    assert ArmParams(friction="bearing", mu=0.0).packed()[d.P_FRIC] == 0.0


# ---- Reduction to Coulomb friction ----


@pytest.mark.parametrize("kin", READINGS)
@pytest.mark.parametrize("start", ["paper", "random"])
def test_a_long_bearing_gives_coulomb_bit_for_bit_in_the_env(kin: str, start: str) -> None:
    """ℓ = 10 m: while the reaction acts within the bearing (N1 N2 >= 0), every step, info and
    reward equals Coulomb friction's exactly (the closed loop with random residuals; where N
    crosses 0 while a couple acts, no finite bearing holds the reaction, so the runs are
    compared up to the first such step and must get far)."""
    kw = {"I_C3": 0.15, "kinematics": kin, "action_mode": "residual", "bearing_length": 10.0,
          "start": start, "target": start}  # fmt: skip
    a = PrismaticArmEnv(friction="bearing", **kw)  # type: ignore[arg-type]
    b = PrismaticArmEnv(friction="coulomb", **kw)  # type: ignore[arg-type]
    rng = np.random.default_rng(7)
    steps = 0
    for seed in range(4):
        oa, _ = a.reset(seed=seed)
        ob, _ = b.reset(seed=seed)
        assert np.array_equal(oa, ob)
        for _ in range(500):
            act = rng.uniform(-1, 1, 3).astype(np.float32) * 0.2
            ra, rb = a.step(act), b.step(act)
            if rb[4]["N1"] * rb[4]["N2"] < 0:
                break
            assert np.array_equal(ra[0], rb[0]) and ra[1:4] == rb[1:4]
            for key in ("N", "p", "friction_force", "N1", "N2", "efforts", "status", "stuck"):
                assert np.array_equal(ra[4][key], rb[4][key]), key
            steps += 1
            if ra[2] or ra[3]:
                break
    assert steps >= 400, steps


# ---- Energy ----


@pytest.mark.parametrize("kin", READINGS)
def test_bearing_friction_never_adds_energy_and_balances_its_work(kin: str) -> None:
    """No gravity, no efforts: the slider slides out along the spinning rod against friction, the
    couple edge-loading a 20 mm bearing; energy only falls, by the friction's work."""
    p = ArmParams(
        I_C3=0.05, kinematics=kin, g=0.0, q3_min=-10, q3_max=10, friction="bearing",  # type: ignore[arg-type]
        bearing_length=0.02,
    )  # fmt: skip
    x0 = np.array([0.3, 0.9, 0.05, 2.0, -3.0, 0.4])
    dt = 1e-4
    X, O, S = simulate(p, x0, 3.0, dt=dt)
    assert np.all(S == d.STATUS_OK)
    N1, N2 = O[:, it.O_N1], O[:, it.O_N2]
    if kin == "chain":
        assert np.any(N1 * N2 < 0)  # the reaction leaves the bearing: the test is not vacuous
    E = total_energy(p, X)
    scale = d.energy_scale(p, x0[:3], x0[3:])
    assert np.diff(E).max() <= 1e-10 * scale
    power = np.concatenate([[0.0], O[:, it.O_FRICTION] * X[1:, 5]])
    power[0] = d.forward_dynamics(p, x0[:3], x0[3:]).friction_force * x0[5]
    assert np.all(power <= 0.0)
    work = np.sum(0.5 * (power[1:] + power[:-1])) * dt
    assert work < 0
    assert abs((E[-1] - E[0]) - work) < 1e-6 * scale


def test_bearing_friction_opposes_sliding_with_the_load_of_both_contacts() -> None:
    p = ArmParams(I_C3=0.1, friction="bearing", bearing_length=0.03)
    rng = np.random.default_rng(11)
    outside = 0
    for _ in range(400):
        q = rng.uniform([-3, -3, 0], [3, 3, 0.125])
        v = rng.uniform(-1, 1, 3)
        res = d.forward_dynamics(p, q, v, rng.uniform(-1, 1, 3))
        if res.status != d.STATUS_OK:
            continue
        N1, N2 = res.contact_forces
        assert N1 + N2 == pytest.approx(res.N, abs=1e-12)
        assert (N2 - N1) * p.bearing_length / 2 == pytest.approx(res.couple, abs=1e-12)
        assert res.friction_force * v[2] <= 0
        load = abs(N1) + abs(N2)
        assert abs(res.friction_force) == pytest.approx(p.mu * load, rel=1e-12, abs=1e-15)
        outside += N1 * N2 < 0
    assert outside > 20


# ---- A stuck slider under a pure couple ----


@pytest.mark.parametrize("friction", ["bearing", "coulomb"])
def test_stuck_slider_under_a_pure_couple(friction: str) -> None:
    """Paper reading, g = 0, the slider at rest at A (q3 = 0): N = m3 (q3 q̈2 + 2 q̇2 q̇3) = 0
    exactly, while M_c12 turns link 2 and the slider with it, so the bearing carries the couple
    M = I_C3 q̈2 alone: N1 = -M/ℓ, N2 = M/ℓ, stiction capacity 2 μ_s |M| / ℓ (0 for Coulomb)."""
    ell, mu_s, M12 = 0.02, 0.6, 0.3
    p = ArmParams(
        I_C3=0.1, kinematics="paper", g=0.0, mu=0.5, mu_s=mu_s, friction=friction,  # type: ignore[arg-type]
        bearing_length=ell,
    )  # fmt: skip
    a2 = M12 / (p.m2 * p.L2**2 / 4 + p.I_C2 + p.I_C3)
    M = p.I_C3 * a2
    capacity = 2 * mu_s * abs(M) / ell if friction == "bearing" else 0.0
    for F23 in (0.5 * capacity, 2.0 * capacity + 0.1):
        res = d.forward_dynamics(p, [0.2, 0.7, 0.0], [0.0, 0.0, 0.0], [0.0, M12, F23], mode=0)
        assert res.N == 0.0
        assert res.qdd[1] == pytest.approx(a2, rel=1e-14)
        assert res.couple == pytest.approx(M, rel=1e-14)
        np.testing.assert_allclose(res.contact_forces, [-M / ell, M / ell], rtol=1e-14)
        assert res.friction_force == pytest.approx(-F23, rel=1e-14)
        assert res.slack == pytest.approx(capacity - F23, rel=1e-12, abs=1e-15)
        # One step of the integrator: held while the slack lasts, broken free beyond it.
        x = np.array([0.2, 0.7, 0.0, 0.0, 0.0, 0.0])
        mode, st = it.step(p.packed(), NO_LAW, x, 0.0, np.array([0.0, M12, F23]), 0.01, 1,
                           np.zeros(it.N_OUT))  # fmt: skip
        assert st == d.STATUS_OK
        assert (mode == 0.0) == (F23 <= capacity)
        assert (x[2] == 0.0) == (F23 <= capacity)


# ---- The Painlevé map ----


def test_painleve_coefficients_are_the_kernels_response_to_a_slider_force() -> None:
    """kappa and omega predict exactly how N and N2 - N1 change with a force on the slider."""
    p = ArmParams(I_C3=0.15, friction="bearing", bearing_length=0.02, mu=0.0)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, v = rng.uniform([-3, -3, 0], [3, 3, 0.125]), rng.uniform(-1, 1, 3)
        kappa, omega = bearing.painleve_coefficients(p, q)
        r0 = d.forward_dynamics(p, q, v, [0.1, 0.2, 0.0])
        r1 = d.forward_dynamics(p, q, v, [0.1, 0.2, 1.0])
        assert r1.N - r0.N == pytest.approx(kappa, rel=1e-9, abs=1e-13)
        dX = np.diff(r1.contact_forces)[0] - np.diff(r0.contact_forces)[0]
        assert dX == pytest.approx(omega, rel=1e-9, abs=1e-13)


def _statuses(p: ArmParams, q: np.ndarray, rng: np.random.Generator, n: int) -> list[int]:
    out = []
    for _ in range(n):
        v = rng.uniform(-2, 2, 3)
        v[2] = rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 1.0)
        out.append(d.forward_dynamics(p, q, v, rng.uniform(-2, 2, 3)).status)
    return out


def test_painleve_detected_inside_the_mapped_region_and_silent_outside() -> None:
    """Chain reading, I_C3 = 0.15: where mu max(|kappa|, |omega|) > 1 every sliding state is a
    Painlevé case (none or two solutions); below 1, none is. The bound over the workspace
    decides for every configuration."""
    rng = np.random.default_rng(2)
    base = ArmParams(I_C3=0.15, friction="bearing", bearing_length=0.01)
    bound = bearing.painleve_threshold(base)
    assert 0.1 < bound.mu_star < 5.0  # the region is reachable at a plausible mu
    inside = base.replace(mu=1.5 * bound.mu_star)
    outside = base.replace(mu=0.9 * bound.mu_star)
    n_in = n_checked = 0
    for _ in range(40):
        q = rng.uniform([-3, -3, 0], [3, 3, 0.125])
        ratio = bearing.painleve_ratio(inside, q)
        st_out = _statuses(outside, q, rng, 10)
        assert all(s == d.STATUS_OK for s in st_out), st_out
        if ratio > 1.05:
            st_in = _statuses(inside, q, rng, 10)
            assert all(s in (d.STATUS_PAINLEVE_NONE, d.STATUS_PAINLEVE_TWO) for s in st_in)
            n_in += 1
        elif ratio < 0.95:
            assert all(s == d.STATUS_OK for s in _statuses(inside, q, rng, 10))
        n_checked += 1
    assert n_in >= 5  # the region was visited


def test_the_mapped_length_separates_painleve_free_bearings() -> None:
    p = ArmParams(I_C3=0.15, friction="bearing")
    bound = bearing.painleve_threshold(p)
    ell_star = bound.length_star(p.mu)
    assert 0.0 < ell_star < p.bearing_length  # the default bearing is Painlevé-free
    assert bearing.painleve_threshold(p.replace(bearing_length=1.01 * ell_star)).mu_star > p.mu
    assert bearing.painleve_threshold(p.replace(bearing_length=0.99 * ell_star)).mu_star < p.mu
    # The paper reading couples nothing: no Painlevé case at any mu.
    paper = bearing.painleve_threshold(p.replace(kinematics="paper"))
    assert paper.kappa == 0.0 and paper.omega == 0.0


def test_the_exact_law_leaves_nothing_to_solve_in_the_painleve_region() -> None:
    """Residual mode with the exact law inside the region: friction is compensated while
    sliding, so no step reports a Painlevé case."""
    env = PrismaticArmEnv(I_C3=0.15, friction="bearing", bearing_length=0.005,
                          action_mode="residual")  # fmt: skip
    env.reset(seed=3)
    for _ in range(300):
        _, _, term, _, info = env.step(np.zeros(3, dtype=np.float32))
        assert not term, info["status"]


# ---- Env and vector env ----


@pytest.mark.parametrize("action_mode", ["residual", "effort"])
def test_vector_env_equals_the_single_env_under_bearing_friction(action_mode: str) -> None:
    kw = {"I_C3": (0.0, 0.15), "friction": "bearing", "bearing_length": 0.012,
          "action_mode": action_mode}  # fmt: skip
    n = 6
    vec = PrismaticArmVectorEnv(n, **kw)  # type: ignore[arg-type]
    ref = SyncVectorEnv(
        [lambda: gym.wrappers.TimeLimit(PrismaticArmEnv(**kw), 3000) for _ in range(n)],  # type: ignore[arg-type]
        autoreset_mode=AutoresetMode.NEXT_STEP,
    )
    ov, iv = vec.reset(seed=10)
    orf, irf = ref.reset(seed=10)
    assert np.array_equal(ov, orf)
    rng = np.random.default_rng(1)
    edge = 0
    for _ in range(200):
        a = rng.uniform(-1, 1, (n, 3)).astype(np.float32) * 0.3
        rv, rr = vec.step(a), ref.step(a)
        for j in range(4):
            assert np.array_equal(rv[j], rr[j])
        for key in ("N", "N1", "N2", "friction_force", "status"):
            assert np.array_equal(rv[4][key], rr[4][key]), key
        edge += int(np.sum(rv[4]["N1"] * rv[4]["N2"] < 0))
    assert edge > 0  # the bearing was edge-loaded


def test_episode_record_carries_the_contact_forces() -> None:
    run = benchmark.run_bearing(0.15, horizon_s=1.0)
    cf = run.episode.contact_forces
    assert cf.shape == (100, 2)
    np.testing.assert_allclose(cf.sum(axis=1), run.episode.N, rtol=1e-12, atol=1e-12)
    # Outside the bearing exactly where |p - q3| > l/2.
    np.testing.assert_array_equal(run.outside, run.offset > run.bearing_length / 2)
    assert run.outside.any()


def test_jam_speed_is_the_first_speed_needing_more_than_the_limit() -> None:
    rows = [
        {"s": s, "friction": friction, "peak_F23_N": f}
        for s, f in ((1.0, 2.0), (2.0, 6.0), (4.0, 12.0))
        for friction in ("bearing", "coulomb")
    ]
    rows += [{"s": 0.5, "friction": "coulomb", "peak_F23_N": 30.0}]  # Coulomb runs do not count
    assert results.jam_speed(rows, 5.0) == 2.0
    assert math.isnan(results.jam_speed(rows, 20.0))
    # The CSV's strings read the same.
    assert results.jam_speed([{k: str(v) for k, v in r.items()} for r in rows], 5.0) == 2.0


def test_paper_start_is_inside_the_travel() -> None:  # the manoeuvre runs use it
    p = ArmParams()
    assert p.q3_min <= PAPER_START[2] <= p.q3_max


def test_gymnasium_checks_pass_under_bearing_friction() -> None:
    from gymnasium.utils.env_checker import check_env

    env = gym.make("PrismaticArm-IC3-0.15-v0", friction="bearing", bearing_length=0.012)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert {"N1", "N2"} <= set(info)
    for _ in range(50):
        obs, _, term, trunc, info = env.step(env.action_space.sample())
        assert info["N1"] + info["N2"] == pytest.approx(info["N"], abs=1e-12)
        if term or trunc:
            break
