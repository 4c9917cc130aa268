"""The public API of the Fig. 1 R–P chain (``prismatic_arm.rp_chain``, README "Model"):
``forward_dynamics`` and ``simulate`` against the chain's own equations (eqs. 11–13, as the
module docstring writes them), statics under stiction, and energy conservation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from prismatic_arm import dynamics
from prismatic_arm.params import RPChainParams
from prismatic_arm.rp_chain import RPDynamics, forward_dynamics, simulate


def _eqs(
    rp: RPChainParams, phi: float, r: float, dphi: float, dr: float, M: float, F: float
) -> tuple[float, float, float, float]:
    """(phi'', r'', N, p) of the frictionless chain, from the module docstring's equations."""
    I_O = rp.I_C1 + rp.m1 * (rp.L / 2) ** 2
    g = rp.g
    phi_dd = (
        M - 2 * rp.m2 * r * dr * dphi - (rp.m1 * rp.L / 2 + rp.m2 * r) * g * math.cos(phi)
    ) / (I_O + rp.I_C2 + rp.m2 * r * r)
    r_dd = (F + rp.m2 * r * dphi**2 - rp.m2 * g * math.sin(phi)) / rp.m2
    N = rp.m2 * (r * phi_dd + 2 * dr * dphi) + rp.m2 * g * math.cos(phi)
    return phi_dd, r_dd, N, r + rp.I_C2 * phi_dd / N


def _energy(rp: RPChainParams, X: np.ndarray) -> np.ndarray:
    """Kinetic + potential energy (J) of rows (phi, r, dphi, dr, ...)."""
    phi, r, dphi, dr = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
    I_O = rp.I_C1 + rp.m1 * (rp.L / 2) ** 2
    kin = 0.5 * (I_O + rp.I_C2 + rp.m2 * r**2) * dphi**2 + 0.5 * rp.m2 * dr**2
    return kin + (rp.m1 * rp.L / 2 + rp.m2 * r) * rp.g * np.sin(phi)


def test_forward_dynamics_solves_the_chain_equations() -> None:
    rng = np.random.default_rng(7)
    rp = RPChainParams(I_C2=0.002, friction="none")
    for _ in range(50):
        phi = rng.uniform(-1.2, 1.2)  # cos phi > 0.3: N stays away from 0, p is defined
        r = rng.uniform(0.01, 0.12)
        dphi, dr = rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2)
        M, F = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)
        res = forward_dynamics(rp, (phi, r, dphi, dr), M, F)
        assert isinstance(res, RPDynamics)
        assert res.status == dynamics.STATUS_OK
        phi_dd, r_dd, N, p = _eqs(rp, phi, r, dphi, dr, M, F)
        assert res.phi_dd == pytest.approx(phi_dd, rel=1e-12, abs=1e-12)
        assert res.r_dd == pytest.approx(r_dd, rel=1e-12, abs=1e-12)
        assert res.N == pytest.approx(N, rel=1e-12, abs=1e-12)
        assert res.p_defined
        assert res.p == pytest.approx(p, rel=1e-10)
        assert res.friction_force == 0.0 and not res.stuck


def test_forward_dynamics_statics_under_stiction() -> None:
    # The rod held still by M = its gravity moment; the slider at rest on a slope below its
    # friction angle (tan 0.3 < mu = 0.5) stays stuck, friction carrying its weight along the rod.
    rp = RPChainParams()  # Coulomb friction, mu = mu_s = 0.5
    phi, r = 0.3, 0.06
    M = (rp.m1 * rp.L / 2 + rp.m2 * r) * rp.g * math.cos(phi)
    res = forward_dynamics(rp, (phi, r, 0.0, 0.0), M, 0.0)
    assert res.status == dynamics.STATUS_OK
    assert res.stuck
    assert res.phi_dd == pytest.approx(0.0, abs=1e-12)
    assert res.r_dd == 0.0
    assert res.N == pytest.approx(rp.m2 * rp.g * math.cos(phi), rel=1e-12)
    assert res.friction_force == pytest.approx(rp.m2 * rp.g * math.sin(phi), rel=1e-12)
    assert res.p == pytest.approx(r, abs=1e-12)  # no angular acceleration: N acts at C2
    # Past the friction angle (tan 0.6 > mu_s) friction cannot hold it: sliding down the rod,
    # it accelerates down, slowed by mu N.
    phi = 0.6
    M = (rp.m1 * rp.L / 2 + rp.m2 * r) * rp.g * math.cos(phi)
    down = forward_dynamics(rp, (phi, r, 0.0, -1e-3), M, 0.0)
    N = rp.m2 * rp.g * math.cos(phi)
    assert not down.stuck
    assert down.N == pytest.approx(N, rel=1e-9)
    assert down.friction_force == pytest.approx(rp.mu * N, rel=1e-9)
    assert down.r_dd == pytest.approx(-rp.g * (math.sin(phi) - rp.mu * math.cos(phi)), rel=1e-9)


def test_simulate_conserves_energy_and_stops_at_the_end_of_travel() -> None:
    # No friction, no efforts: the rod falls from phi = 0.3 and the slider slides out along it
    # until it leaves its travel (r > r_max), where simulate stops early.
    rp = RPChainParams(I_C2=0.002, friction="none")
    x0 = (0.3, 0.06, 0.0, 0.0)
    dt, T = 0.01, 5.0
    t, X = simulate(rp, x0, T, dt=dt)
    assert X.ndim == 2 and X.shape[1] == 6 and t.shape == (X.shape[0],)
    np.testing.assert_array_equal(t, np.arange(X.shape[0]) * dt)
    np.testing.assert_array_equal(X[0, :4], x0)
    assert np.isnan(X[0, 4:]).all()  # no step taken yet: no N, no p
    assert 10 < X.shape[0] < round(T / dt) + 1  # it moved, then stopped early
    assert X[-1, 0] < x0[0] and X[-1, 3] > 0.0  # the rod fell, the slider moves outward
    assert rp.r_min <= X[-1, 1] <= rp.r_max
    E = _energy(rp, X)
    scale = (rp.m1 * rp.L / 2 + rp.m2 * rp.r_max) * rp.g  # J
    assert np.max(np.abs(E - E[0])) <= 1e-6 * scale
    # Each row's N and p are those of its state.
    for k in (1, X.shape[0] // 2, X.shape[0] - 1):
        res = forward_dynamics(rp, X[k, :4])
        assert X[k, 4] == pytest.approx(res.N, rel=1e-9, abs=1e-12)
        if res.p_defined:
            assert X[k, 5] == pytest.approx(res.p, rel=1e-9)


def test_simulate_holds_a_balanced_chain_at_rest() -> None:
    # The statics above, integrated: the held rod and the stuck slider do not move.
    rp = RPChainParams()
    phi, r = 0.3, 0.06
    M = (rp.m1 * rp.L / 2 + rp.m2 * r) * rp.g * math.cos(phi)
    t, X = simulate(rp, (phi, r, 0.0, 0.0), 1.0, M=M)
    assert t[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(X[:, 0], phi, atol=1e-12)
    np.testing.assert_array_equal(X[:, 1], r)
    np.testing.assert_allclose(X[1:, 4], rp.m2 * rp.g * math.cos(phi), rtol=1e-12)
    # Past the friction angle the same start breaks free and slides down the rod.
    phi = 0.6
    M = (rp.m1 * rp.L / 2 + rp.m2 * r) * rp.g * math.cos(phi)
    _, X = simulate(rp, (phi, r, 0.0, 0.0), 0.1, M=M)
    assert X[-1, 1] < r and X[-1, 3] < 0.0
