"""First-principles checks of the kernel: energy, momentum, statics, friction, events, accuracy.

The symbolic (Kane / Lagrange) cross-derivation lives in test_derivation.py; these tests check
what the equations imply physically and what the integrator promises.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from prismatic_arm import dynamics as d
from prismatic_arm import integrate as it
from prismatic_arm.law import PDGains, pack_law
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import PAPER_START, PAPER_TARGET

READINGS = ("chain", "paper")
NO_LAW = pack_law("none")


def simulate(p, x0, T, dt=0.01, n_sub=1, u=(0.0, 0.0, 0.0), C=NO_LAW, u_of_t=None):
    """Kernel rollout: returns (X (n+1, 6), outputs (n, N_OUT), statuses (n,))."""
    P = p.packed()
    x = np.array(x0, dtype=np.float64)
    mode = float(d.initial_mode(p, x[5]))
    n = int(round(T / dt))
    X = np.empty((n + 1, 6))
    X[0] = x
    O = np.empty((n, it.N_OUT))
    S = np.empty(n, dtype=int)
    out = np.zeros(it.N_OUT)
    uu = np.array(u, dtype=np.float64)
    for k in range(n):
        if u_of_t is not None:
            uu = np.asarray(u_of_t(k * dt), dtype=np.float64)
        mode, S[k] = it.step(P, C, x, mode, uu, dt, n_sub, out)
        X[k + 1] = x
        O[k] = out
    return X, O, S


def reference(p, x0, T, dt, C=NO_LAW, mode=1.0, rtol=1e-12):
    """DOP853 solution of the smooth dynamics (one friction mode), sampled every dt."""
    P = p.packed()

    def f(t, x):
        a = d._accel(P, C, *x, mode, 0.0, 0.0, 0.0)
        return [x[3], x[4], x[5], a[0], a[1], a[2]]

    ts = np.arange(int(round(T / dt)) + 1) * dt
    sol = solve_ivp(f, (0.0, ts[-1]), x0, method="DOP853", rtol=rtol, atol=rtol * 1e-2, t_eval=ts)
    assert sol.success
    return sol.y.T


def total_energy(p, X):
    return np.array([sum(d.energies(p, x[:3], x[3:])) for x in X])


# ---- Parameters ----


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"m1": 0.0}, "m1"),
        ({"m2": -1.0}, "m2"),
        ({"m3": float("nan")}, "m3"),
        ({"L1": 0.0}, "L1"),
        ({"L2": float("inf")}, "L2"),
        ({"I_C1": -1e-3}, "I_C1"),
        ({"I_C3": -0.01}, "I_C3"),
        ({"mu": -0.1}, "mu"),
        ({"mu": 0.5, "mu_s": 0.4}, "mu_s"),
        ({"g": float("nan")}, "g"),
        ({"q3_min": 0.2, "q3_max": 0.1}, "q3_min"),
        ({"kinematics": "loop"}, "kinematics"),
        ({"friction": "viscous"}, "friction"),
        ({"m3": "heavy"}, "m3"),
    ],
)
def test_invalid_parameters_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ArmParams(**kwargs)


def test_defaults_are_the_papers_values():
    p = ArmParams()
    assert (p.L1, p.L2, p.m1, p.m2, p.m3) == (0.1, 0.1, 1.0, 1.0, 0.2)
    assert (p.I_C1, p.I_C2, p.I_C3, p.mu, p.mu_s, p.g) == (0.01, 0.01, 0.0, 0.5, 0.5, 9.807)
    assert p.replace(mu=0.8).mu_s == 0.8  # mu_s follows mu unless set
    assert ArmParams(mu_s=0.9).replace(mu=0.6).mu_s == 0.9


# ---- Mass matrix, inverse dynamics ----


@pytest.mark.parametrize("kin", READINGS)
def test_inverse_then_forward_dynamics_round_trip(kin):
    rng = np.random.default_rng(1)
    p = ArmParams(I_C3=0.07, kinematics=kin, friction="none")
    for _ in range(200):
        q = rng.uniform([-3, -3, 0.0], [3, 3, 0.125])
        v = rng.uniform(-5, 5, 3)
        a = rng.uniform(-50, 50, 3)
        tau = d.inverse_dynamics(p, q, v, a)
        got = d.forward_dynamics(p, q, v, tau)
        assert got.status == d.STATUS_OK
        # Two 3x3 solves of a matrix with condition number ~1e2: 1e-12 relative is ample.
        np.testing.assert_allclose(got.qdd, a, rtol=0, atol=1e-12 * np.abs(a).max())


# ---- Energy and momentum ----


@pytest.mark.parametrize("kin", READINGS)
def test_energy_is_conserved_without_control_and_friction(kin):
    """Free arm for 10 s. Without friction the slider falls ~400 m off its rod (no travel limit)
    and whips link 1 to 15 rad/s, so this runs at h = 2.5 ms (n_substeps = 4; measured drift
    1.3e-9 of scale; at the default h = 10 ms it is 3e-7 for this violent motion). The default
    step is checked on the conservative closed loop below. The energy scale takes the reach over
    the run: initial kinetic energy + sum of m g (largest reach)."""
    p = ArmParams(I_C3=0.05, kinematics=kin, friction="none", q3_min=-1e3, q3_max=1e3)
    x0 = np.array([*PAPER_START, 0.3, -0.5, 0.05])
    X, _, S = simulate(p, x0, 10.0, n_sub=4)
    assert np.all((S == d.STATUS_OK) | (S == d.STATUS_OUT_OF_TRAVEL))
    E = total_energy(p, X)
    reach = p.m1 * p.L1 + p.m2 * (p.L1 + p.L2) + p.m3 * (p.L1 + np.abs(X[:, 2]).max())
    scale = d.energies(p, x0[:3], x0[3:])[0] + p.g * reach
    assert np.abs(E - E[0]).max() < 1e-7 * scale


@pytest.mark.parametrize("kin", READINGS)
def test_energy_is_conserved_with_springs_and_exact_gravity_compensation(kin):
    """A conservative closed loop that keeps the slider on its rod for 10 s: the exact law with
    no damping and a potential field 1/2 c2 e1² + 1/2 c6 e3² (c4 = 0 keeps Q = -grad V)."""
    p = ArmParams(I_C3=0.05, kinematics=kin, friction="none", q3_min=-1.0, q3_max=1.0)
    gains = PDGains(c1=0.0, c2=0.2, c3=0.0, c4=0.0, c5=0.0, c6=1.0)
    C = pack_law("exact", gains)
    x0 = np.array([*PAPER_START, 0.5, 1.0, 0.0])
    X, _, S = simulate(p, x0, 10.0, C=C)
    assert np.all(S == d.STATUS_OK)
    target = np.array(PAPER_TARGET)
    T = np.array([d.energies(p, x[:3], x[3:])[0] for x in X])
    V = 0.5 * gains.c2 * (X[:, 0] - target[0]) ** 2 + 0.5 * gains.c6 * (X[:, 2] - target[2]) ** 2
    E = T + V
    scale = d.energy_scale(p, x0[:3], x0[3:])
    assert np.ptp(X[:, 2]) > 0.01 and np.ptp(X[:, 0]) > 0.1  # the motion is not trivial
    assert np.abs(E - E[0]).max() < 1e-7 * scale


@pytest.mark.parametrize("kin", READINGS)
def test_angular_momentum_about_O_is_conserved_without_gravity_and_base_torque(kin):
    """M_c12 and F_c23 are internal; with g = 0 and M_c01 = 0 nothing turns the arm about O."""
    p = ArmParams(I_C3=0.1, kinematics=kin, friction="none", g=0.0, q3_min=-10, q3_max=10)
    x0 = np.array([0.3, 1.1, 0.04, 0.5, -1.0, 0.1])
    X, _, S = simulate(p, x0, 2.0, n_sub=2, u=(0.0, 0.05, -0.1))

    def momentum(x):
        q1, q2, q3, v1, v2, v3 = x
        e1, n1 = np.array([math.cos(q1), math.sin(q1)]), np.array([-math.sin(q1), math.cos(q1)])
        e2, n2 = np.array([math.cos(q2), math.sin(q2)]), np.array([-math.sin(q2), math.cos(q2)])
        base = p.L1 * e1 if kin == "chain" else np.zeros(2)
        vbase = p.L1 * v1 * n1 if kin == "chain" else np.zeros(2)
        bodies = [
            (p.m1, 0.5 * p.L1 * e1, 0.5 * p.L1 * v1 * n1),
            (p.m2, base + 0.5 * p.L2 * e2, vbase + 0.5 * p.L2 * v2 * n2),
            (p.m3, base + q3 * e2, vbase + v3 * e2 + q3 * v2 * n2),
        ]
        L = sum(m * (r[0] * v[1] - r[1] * v[0]) for m, r, v in bodies)
        return L + p.I_C1 * v1 + (p.I_C2 + p.I_C3) * v2

    Ls = np.array([momentum(x) for x in X])
    assert np.all(S == d.STATUS_OK)
    assert np.abs(Ls - Ls[0]).max() < 1e-9 * max(abs(Ls[0]), 1e-3)


# ---- Statics ----


@pytest.mark.parametrize("kin", READINGS)
@pytest.mark.parametrize("friction", ["none", "coulomb"])
def test_efforts_equal_to_gravity_hold_the_arm_still(kin, friction):
    """(The printed model sign(dq3) is left out: round-off of 1e-17 m/s in dq3 switches on its
    full friction force, and fixed-step integration of it creeps; see the stick-slip test.)"""
    p = ArmParams(I_C3=0.1, kinematics=kin, friction=friction)
    q = np.array([0.7, -0.4, 0.06])
    tau = d.inverse_dynamics(p, q, np.zeros(3), np.zeros(3))
    x0 = np.concatenate([q, np.zeros(3)])
    X, _, S = simulate(p, x0, 1.0, u=tau)
    assert np.all(S == d.STATUS_OK)
    assert np.abs(X - x0).max() <= 1e-12


def held_link_params(theta_kin="chain", mu=0.5, mu_s=None):
    # Links of 1e12 kg·m² are held still by the slider's reaction to within ~1e-13 rad/s².
    return ArmParams(I_C1=1e12, I_C2=1e12, mu=mu, mu_s=mu_s, kinematics=theta_kin)


@pytest.mark.parametrize("kin", READINGS)
def test_slider_on_a_held_link_sticks_iff_tan_theta_le_mu_s(kin):
    p = held_link_params(kin, mu=0.4, mu_s=0.6)
    for theta in np.linspace(-1.4, 1.4, 57):
        q = np.array([0.2, theta, 0.05])
        tau = d.inverse_dynamics(p, q, np.zeros(3), np.zeros(3))
        tau[2] = 0.0  # nothing holds the slider but friction
        res = d.forward_dynamics(p, q, np.zeros(3), tau, mode=0)
        holds = abs(math.tan(theta)) <= p.mu_s
        assert (res.slack >= 0) == holds, theta
        if holds:
            # Stiction carries gravity along the rod exactly.
            assert res.qdd[2] == 0.0
            assert res.friction_force == pytest.approx(p.m3 * p.g * math.sin(theta), abs=1e-12)


@pytest.mark.parametrize("kin", READINGS)
@pytest.mark.parametrize("direction", [1, -1])
def test_sliding_on_a_held_link_follows_coulomb_law(kin, direction):
    p = held_link_params(kin, mu=0.4, mu_s=0.6)
    for theta in (-1.2, -0.3, 0.0, 0.5, 1.3):
        q = np.array([0.2, theta, 0.05])
        v = np.array([0.0, 0.0, 0.3 * direction])
        tau = d.inverse_dynamics(p, q, np.zeros(3), np.zeros(3))
        tau[2] = 0.0
        res = d.forward_dynamics(p, q, v, tau)
        expect = -p.g * math.sin(theta) - p.mu * p.g * math.cos(theta) * direction
        assert res.qdd[2] == pytest.approx(expect, rel=1e-10, abs=1e-12)
        assert res.N == pytest.approx(p.m3 * p.g * math.cos(theta), rel=1e-10, abs=1e-12)
        # Friction opposes the slip and has magnitude mu |N|.
        assert res.friction_force * direction <= 0
        assert abs(res.friction_force) == pytest.approx(p.mu * abs(res.N), rel=1e-12)


def test_load_below_breakaway_gives_no_creep():
    p = held_link_params(mu=0.5)
    q = np.array([0.2, 0.3, 0.05])  # tan 0.3 = 0.31 < 0.5
    tau = d.inverse_dynamics(p, q, np.zeros(3), np.zeros(3))
    tau[2] = 0.0
    X, O, S = simulate(p, np.concatenate([q, np.zeros(3)]), 2.0, u=tau)
    assert np.all(S == d.STATUS_OK)
    assert np.all(X[:, 2] == q[2]) and np.all(X[:, 5] == 0.0)
    assert np.all(O[:, it.O_STUCK] == 1.0)


def test_zero_friction_coulomb_is_bitwise_frictionless():
    x0 = np.array([0.4, 1.0, 0.03, 0.2, -0.5, 0.0])
    a, _, _ = simulate(ArmParams(friction="none"), x0, 1.0, u=(0.3, 0.1, 0.5))
    b, _, _ = simulate(ArmParams(friction="coulomb", mu=0.0), x0, 1.0, u=(0.3, 0.1, 0.5))
    c, _, _ = simulate(ArmParams(friction="paper", mu=0.0), x0, 1.0, u=(0.3, 0.1, 0.5))
    assert np.array_equal(a, b) and np.array_equal(a, c)


# ---- Friction and energy ----


@pytest.mark.parametrize("kin", READINGS)
def test_friction_never_adds_energy_and_balances_its_work(kin):
    # No gravity: the slider slides out along the spinning rod against friction (with gravity
    # it would fall off the rod and the energy scale would be that of the fall).
    p = ArmParams(I_C3=0.05, kinematics=kin, g=0.0, q3_min=-10, q3_max=10)
    x0 = np.array([0.3, 0.9, 0.05, 2.0, -3.0, 0.4])
    dt = 1e-4  # fine output grid so the trapezoid rule integrates the friction power to ~1e-8
    X, O, S = simulate(p, x0, 3.0, dt=dt)
    assert np.all(S == d.STATUS_OK)
    E = total_energy(p, X)
    scale = d.energy_scale(p, x0[:3], x0[3:])
    # Energy never rises by more than the integrator's error (RK4 at h = 1e-4: ~1e-15 J).
    assert np.diff(E).max() <= 1e-10 * scale
    power = np.concatenate([[np.nan], O[:, it.O_FRICTION] * X[1:, 5]])
    # The first sample's friction is that at the initial state:
    power[0] = d.forward_dynamics(p, x0[:3], x0[3:]).friction_force * x0[5]
    work = np.sum(0.5 * (power[1:] + power[:-1])) * dt
    assert work < 0  # friction dissipated something: the test is not vacuous
    assert abs((E[-1] - E[0]) - work) < 1e-6 * scale


def test_friction_is_bounded_by_mu_N_while_sliding():
    p = ArmParams(I_C3=0.05)
    rng = np.random.default_rng(3)
    for _ in range(500):
        q = rng.uniform([-3, -3, 0], [3, 3, 0.125])
        v = rng.uniform(-3, 3, 3)
        tau = rng.uniform(-2, 2, 3)
        res = d.forward_dynamics(p, q, v, tau)
        assert res.status == d.STATUS_OK
        assert res.friction_force * v[2] <= 0
        assert abs(res.friction_force) == pytest.approx(p.mu * abs(res.N), rel=1e-12, abs=1e-15)


# ---- Normal force solve: Painlevé cases ----

# Found by a random search: a heavy slider on light links, where mu |kappa| > 1 with kappa the
# sensitivity of N to the slider force through M^-1.
PAINLEVE = ArmParams(L1=0.98, m1=0.14, m2=0.073, m3=3.41, I_C1=0.0, I_C2=0.0, mu=0.5)
PAINLEVE_Q = np.array([2.515, 1.255, 0.0045])


def kappa(p, q):
    Minv = np.linalg.inv(d.mass_matrix(p, q))
    k = np.array([p.m3 * p.L1 * math.cos(q[0] - q[1]), p.m3 * q[2], 0.0])
    return k @ Minv[:, 2]


def test_painleve_is_reported_never_silently_resolved():
    assert PAINLEVE.mu * abs(kappa(PAINLEVE, PAINLEVE_Q)) > 1.0
    statuses = set()
    for mode in (1, -1):
        res = d.forward_dynamics(PAINLEVE, PAINLEVE_Q, [0.0, 0.0, 0.1 * mode], mode=mode)
        statuses.add(res.status)
    # With mu |kappa| > 1 one slip direction has two consistent (N, F), the other none.
    assert statuses == {d.STATUS_PAINLEVE_TWO, d.STATUS_PAINLEVE_NONE}


def test_painleve_failure_restores_the_state():
    x = np.concatenate([PAINLEVE_Q, [0.0, 0.0, 0.1]])
    before = x.copy()
    mode, status = it.step(
        PAINLEVE.packed(), NO_LAW, x, 1.0, np.zeros(3), 0.01, 1, np.zeros(it.N_OUT)
    )
    mode2, status2 = it.step(
        PAINLEVE.packed(), NO_LAW, x, -1.0, np.zeros(3), 0.01, 1, np.zeros(it.N_OUT)
    )
    assert {status, status2} <= {d.STATUS_PAINLEVE_TWO, d.STATUS_PAINLEVE_NONE}
    assert np.array_equal(x, before)


def test_painleve_detection_is_silent_at_the_defaults():
    rng = np.random.default_rng(4)
    for I_C3 in (0.0, 0.15):
        p = ArmParams(I_C3=I_C3)
        worst = 0.0
        for _ in range(1000):
            q = rng.uniform([-math.pi, -math.pi, 0], [math.pi, math.pi, 0.125])
            v = rng.uniform(-10, 10, 3)
            worst = max(worst, p.mu * abs(kappa(p, q)))
            res = d.forward_dynamics(p, q, v, rng.uniform(-5, 5, 3))
            assert res.status == d.STATUS_OK
        assert worst < 0.1  # far from the mu |kappa| = 1 boundary


def test_application_point_is_flagged_undefined_where_N_vanishes():
    p = ArmParams(g=0.0, I_C3=0.1, friction="none")
    res = d.forward_dynamics(p, [0.1, 0.2, 0.05], [0, 0, 0], [0.0, 0.0, 0.0])
    assert res.N == 0.0 and not res.p_defined and math.isnan(res.p)
    res = d.forward_dynamics(ArmParams(I_C3=0.1), [0.1, 0.2, 0.05], [0, 1, 0], [0, 0.2, 0])
    assert res.p_defined
    assert res.p == pytest.approx(0.05 + 0.1 * res.qdd[1] / res.N, rel=1e-14)


# ---- Integrator accuracy ----


def test_measured_convergence_order_is_four():
    p = ArmParams(I_C3=0.05, friction="none", q3_min=-10, q3_max=10)
    x0 = np.array([0.3, 1.0, 0.05, 1.0, -1.0, 0.2])
    T, dt = 1.0, 0.02
    ref = reference(p, x0, T, dt, rtol=1e-13)[-1]
    errs = []
    for n_sub in (1, 2, 4):
        X, _, _ = simulate(p, x0, T, dt=dt, n_sub=n_sub)
        errs.append(np.abs(X[-1] - ref).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 4.0) < 0.3), (errs, orders)


@pytest.mark.parametrize(
    "kin, law, friction",
    [("paper", "paper", "paper"), ("chain", "exact", "paper"), ("chain", "exact", "none")],
)
@pytest.mark.parametrize("I_C3", [0.0, 0.15])
def test_paper_scenario_within_1e6_of_dop853(kin, law, friction, I_C3):
    """The paper's 20 s run with the controller in the loop, default step (h = 0.01 s)."""
    p = ArmParams(I_C3=I_C3, kinematics=kin, friction=friction)
    C = pack_law(law)
    x0 = np.array([*PAPER_START, 0.0, 0.0, 0.0])
    X, _, S = simulate(p, x0, 20.0, C=C)
    R = reference(p, x0, 20.0, 0.01, C=C, rtol=1e-10)
    assert np.all(S == d.STATUS_OK)
    # Friction and its compensation cancel exactly, so the dynamics are smooth: measured 6e-9.
    assert np.abs(X[:, :3] - R[:, :3]).max() < 1e-6


# ---- Stick-slip with located events ----


def hybrid_reference(p, x0, T, dt, u_of_t):
    """Event-located DOP853 reference for Coulomb friction, forcing held over each dt."""
    P, C = p.packed(), NO_LAW
    x = np.array(x0, dtype=np.float64)
    mode = float(d.initial_mode(p, x[5]))
    out = [x.copy()]
    events = []
    for k in range(int(round(T / dt))):
        u = np.asarray(u_of_t(k * dt), dtype=np.float64)
        t, t_end = k * dt, (k + 1) * dt
        while True:
            if mode == 0.0:
                acc = d._accel(P, C, *x, 0.0, *u)
                if acc[8] < 0:
                    mode = -1.0 if acc[4] > 0 else 1.0

            def f(_t, y, mode=mode, u=u):
                a = d._accel(P, C, *y, mode, *u)
                return [y[3], y[4], y[5], a[0], a[1], a[2]]

            def ev(_t, y, mode=mode, u=u):
                if mode != 0.0:
                    return y[5] * mode
                return d._accel(P, C, *y, 0.0, *u)[8]

            ev.terminal, ev.direction = True, -1
            sol = solve_ivp(f, (t, t_end), x, method="DOP853", rtol=1e-12, atol=1e-14, events=ev)
            x = sol.y[:, -1].copy()
            if sol.status == 1 and sol.t[-1] < t_end - 1e-15:
                t = sol.t[-1]
                events.append(t)
                if mode != 0.0:
                    x[5] = 0.0
                    mode = 0.0
                else:
                    acc = d._accel(P, C, *x, 0.0, *u)
                    mode = -1.0 if acc[4] > 0 else 1.0
                continue
            break
        out.append(x.copy())
    return np.array(out), events


def _rk4_state(P, C, x, mode, u, t):
    return np.array(it._rk4(P, C, tuple(x), mode, tuple(u), t)[:6])


@pytest.mark.parametrize("case", ["slides_to_rest", "breaks_away"])
def test_located_event_is_the_root_of_the_event_function_on_the_rk4_map(case):
    """A physics step with one event equals RK4 to the root of the event function on the RK4 map
    (found here by Brent's method to round-off), the mode switch, and RK4 over the rest of the
    step. The kernel finds sliding events by Newton from the dense output and stiction events by
    Illinois regula falsi; both must land on the same root. The links are free and mu_s > mu, so
    the friction force jumps at either event, and the links' final velocities are first-order in
    its time."""
    from scipy.optimize import brentq

    p = ArmParams(mu=0.4, mu_s=0.6)
    P, C, h = p.packed(), NO_LAW, 0.01
    if case == "slides_to_rest":
        # Moving up a rod at 0.3 rad (tan 0.3 < mu_s): stops after about 5 ms, then sticks.
        x = np.array([0.2, 0.3, 0.05, 0.0, 0.0, 0.03])
        mode = 1.0
    else:
        # Stuck on a link turning at 2 rad/s, half a step before the angle where stiction
        # gives way (near atan mu_s; the centrifugal force moves it).
        w = 2.0

        def slack_at(theta):
            y = np.array([0.2, theta, 0.05, 0.0, w, 0.0])
            v = d.inverse_dynamics(p, y[:3], np.zeros(3), np.zeros(3))
            return d._accel(P, C, *y, 0.0, v[0], v[1], 0.0)[8]

        theta_b = brentq(slack_at, 0.3, 0.8)
        x = np.array([0.2, theta_b - 0.5 * w * h, 0.05, 0.0, w, 0.0])
        mode = 0.0
    u = d.inverse_dynamics(p, x[:3], np.zeros(3), np.zeros(3))
    u[2] = 0.0  # gravity on the links is compensated; only friction holds the slider

    def g(t):
        y = _rk4_state(P, C, x, mode, u, t)
        return mode * y[5] if mode != 0.0 else d._accel(P, C, *y, 0.0, *u)[8]

    assert g(0.0) > 0.0 > g(h)
    t = brentq(g, 0.0, h, xtol=1e-16, rtol=4 * np.finfo(float).eps, maxiter=200)
    y = _rk4_state(P, C, x, mode, u, t)
    if mode != 0.0:
        y[5] = 0.0
        new_mode = 0.0
        assert d._accel(P, C, *y, 0.0, *u)[8] >= 0.0  # it does stick
    else:
        new_mode = -1.0 if d._accel(P, C, *y, 0.0, *u)[4] > 0.0 else 1.0
    expect = _rk4_state(P, C, y, new_mode, u, h - t)
    got = x.copy()
    m, status = it._advance(P, C, got, mode, *u, h)
    assert status == d.STATUS_OK
    assert m == new_mode
    np.testing.assert_allclose(got, expect, rtol=0.0, atol=1e-13)


# The located event's time may differ from the root by at most this fraction of the physics step
# (integrate.py: events are located "to EVENT_TOL of the step", 1e-12), plus the round-off of
# recovering the kernel's event time from its end state here (about 1e-14 of the step).
EVENT_TIME_TOL = 1e-12 + 2e-14


def _event_time_error(P, C, x, mode, u, h):  # type: ignore[no-untyped-def]
    """|t_kernel - t_root| / h of the one event in the physics step from x (None where the step
    has none), t_root by Brent's method on the RK4 map, t_kernel read from the kernel's end state:
    the state after the step is a smooth function S(t) of the event time t (RK4 to t, the mode
    switch, RK4 over the rest), first-order in t through the friction force's jump, so
    t_kernel = t_root + (x_kernel - S(t_root)) / S'(t_root) in the component S moves most."""
    from scipy.optimize import brentq

    def g(t):  # type: ignore[no-untyped-def]
        y = _rk4_state(P, C, x, mode, u, t)
        return mode * y[5] if mode != 0.0 else d._accel(P, C, *y, 0.0, *u)[8]

    if not g(0.0) > 0.0 > g(h):
        return None
    t_root = brentq(g, 0.0, h, xtol=1e-18, rtol=4 * np.finfo(float).eps, maxiter=300)

    def S(t):  # type: ignore[no-untyped-def]
        y = _rk4_state(P, C, x, mode, u, t)
        if mode != 0.0:
            y[5], new_mode = 0.0, 0.0
        else:
            new_mode = -1.0 if d._accel(P, C, *y, 0.0, *u)[4] > 0.0 else 1.0
        return _rk4_state(P, C, y, new_mode, u, h - t)

    got = x.copy()
    _, status = it._advance(P, C, got, mode, *u, h)
    assert status == d.STATUS_OK
    delta = 1e-9 * h  # S is linear in t to ~1e-18 over this
    slope = (S(t_root + delta) - S(t_root - delta)) / (2 * delta)
    j = int(np.argmax(np.abs(slope)))
    assert abs(slope[j]) > 0.1  # the end state resolves the event time to ~1e-16 s
    t_kernel = t_root + (got[j] - S(t_root)[j]) / slope[j]
    return abs(t_kernel - t_root) / h


def test_located_events_lie_within_the_stated_tolerance_of_the_root() -> None:
    """Over random sliding-to-rest events (located by Newton) and break-away events (by Illinois
    regula falsi), the kernel's event time lies within 1e-12 of the step of the root of the event
    function on the RK4 map (:func:`_event_time_error`)."""
    from scipy.optimize import brentq

    p = ArmParams(mu=0.4, mu_s=0.6)
    P, C, h = p.packed(), NO_LAW, 0.01
    rng = np.random.default_rng(0)

    def hold(y: np.ndarray) -> np.ndarray:
        u = d.inverse_dynamics(p, y[:3], np.zeros(3), np.zeros(3))
        u[2] = 0.0  # gravity on the links is compensated; only friction holds the slider
        return u

    def slack_at(theta: float, w: float) -> float:
        y = np.array([0.2, theta, 0.05, 0.0, w, 0.0])
        return d._accel(P, C, *y, 0.0, *hold(y))[8]

    errors = {1.0: [], 0.0: []}
    for k in range(60):
        if k % 2 == 0:  # moving up a rod at tan(theta) < mu_s: it stops within the step, sticks
            theta = rng.uniform(0.1, 0.5)
            x = np.array([0.2, theta, 0.05, *rng.uniform(-0.3, 0.3, 2), rng.uniform(0.005, 0.06)])
            mode = 1.0
        else:  # stuck on a link turning at w, a fraction of a step before stiction gives way
            w = rng.uniform(1.0, 3.0)
            theta_b = brentq(slack_at, 0.3, 0.8, args=(w,))
            x = np.array([0.2, theta_b - rng.uniform(0.1, 0.9) * w * h, 0.05, 0.0, w, 0.0])
            mode = 0.0
        err = _event_time_error(P, C, x, mode, hold(x), h)
        if err is not None:
            errors[mode].append(err)
    assert len(errors[1.0]) >= 20 and len(errors[0.0]) >= 20, errors
    worst = max(max(errors[1.0]), max(errors[0.0]))
    assert worst <= EVENT_TIME_TOL, worst


def reversals(v):
    s = np.sign(v)
    s = s[s != 0]
    return int(np.count_nonzero(s[1:] != s[:-1]))


def test_stick_slip_under_sinusoidal_forcing_matches_event_located_reference():
    p = held_link_params(mu=0.5).replace(q3_min=-1.0, q3_max=1.0)
    theta = 0.3
    q = np.array([0.2, theta, 0.05])
    hold = d.inverse_dynamics(p, q, np.zeros(3), np.zeros(3))  # links held, slider weight too

    def u_of_t(t):
        return (hold[0], hold[1], hold[2] + 1.5 * math.sin(2 * math.pi * 1.0 * t))

    x0 = np.concatenate([q, np.zeros(3)])
    X, O, S = simulate(p, x0, 3.0, u_of_t=u_of_t)
    R, events = hybrid_reference(p, x0, 3.0, 0.01, u_of_t)
    assert np.all(S == d.STATUS_OK)
    n_ref = reversals(R[:, 5])
    assert n_ref >= 4 and len(events) >= 5  # the forcing really produces stick-slip
    assert reversals(X[:, 5]) == n_ref
    # Stuck intervals agree sample for sample, and the slider's motion to 1e-9 m, 1e-8 m/s.
    np.testing.assert_array_equal(O[:, it.O_STUCK] == 1.0, R[1:, 5] == 0.0)
    assert np.abs(X[:, 2] - R[:, 2]).max() < 1e-9
    assert np.abs(X[:, 5] - R[:, 5]).max() < 1e-8
    # The printed model sign(dq3), stepped naively, cannot hold the slider: where the reference
    # sticks it keeps creeping (measured: up to 4 cm/s, 4.5 cm off the reference).
    naive, _, _ = simulate(p.replace(friction="paper"), x0, 3.0, u_of_t=u_of_t)
    stuck = R[:, 5] == 0.0
    assert np.count_nonzero(naive[stuck, 5] != 0.0) > 0.9 * np.count_nonzero(stuck)
    assert np.abs(naive[:, 2] - R[:, 2]).max() > 0.01
