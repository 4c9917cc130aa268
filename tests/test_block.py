"""The vectorized steps of a block of rows: the speculative one (``integrate.speculate_block``)
and the one with a located event (``integrate.locate_block``).

It must give, on every lane it marks valid, the bits of the scalar stepper
(``integrate.control_step_trig``), and mark invalid every lane whose control period holds an
event or a failure. The vector env relies on it for every block of at least
``engine.MIN_BLOCK_ROWS`` stepping rows; ``tests/test_vector.py`` checks the env against
``SyncVectorEnv`` at such sizes.
"""

from __future__ import annotations

import numpy as np
import pytest

from prismatic_arm import dynamics as d
from prismatic_arm import integrate as it
from prismatic_arm.law import pack_law
from prismatic_arm.params import N_PARAMS, ArmParams

L = it.LANES


def _lane(B, row, k, i):
    return np.array([B[(row + j) * L + i] for j in range(k)])


def _block_vs_scalar(p, law, n_sub, seed, effort_scale=2.0, blocks=3, step=it.speculate_block):
    """Lanes of random states and efforts through ``step``: (valid lanes, of which changed mode),
    every valid lane checked against the scalar stepper bit for bit."""
    rng = np.random.default_rng(seed)
    P, C = p.packed(), pack_law(law)
    valid = changed = 0
    for _ in range(blocks):
        X = np.column_stack(
            [
                rng.uniform(0.0, 1.5, L),
                rng.uniform(0.0, 1.5, L),
                rng.uniform(0.02, 0.1, L),
                rng.normal(0.0, 1.0, (L, 2)),
                rng.normal(0.0, 0.05, L),
            ]
        )
        X[::3, 5] = 0.0  # a third of the sliders at rest
        modes = np.sign(X[:, 5]) if p.friction == "coulomb" else np.ones(L)
        U = rng.uniform(-1.0, 1.0, (L, 3)) * effort_scale
        B = np.zeros(it.E_ROWS * L)
        for i in range(L):
            it.fill_lane(B, i, P, C, X[i], modes[i], *U[i])
        step(B, 0.01, n_sub)
        for i in range(L):
            x = X[i].copy()
            out = np.zeros(it.N_OUT)
            mode, status, *trig = it.control_step_trig(
                P, C, x, modes[i], U[i], 0.01, n_sub, out, True
            )
            if B[it.B_VALID * L + i] != 1.0:
                continue
            valid += 1
            changed += mode != modes[i]
            assert mode == B[it.B_MODE * L + i]
            assert status == B[it.B_STATUS * L + i]
            np.testing.assert_array_equal(_lane(B, it.B_X, 6, i), x)
            np.testing.assert_array_equal(_lane(B, it.B_OUT, it.N_OUT, i), out)
            np.testing.assert_array_equal(_lane(B, it.B_TRIG, 4, i), trig)
    return valid, changed


@pytest.mark.parametrize("law", ["none", "paper", "exact"])
@pytest.mark.parametrize("kinematics", ["chain", "paper"])
@pytest.mark.parametrize("friction", ["coulomb", "paper", "none"])
def test_valid_lanes_have_the_bits_of_the_scalar_step(friction, kinematics, law):
    p = ArmParams(I_C3=0.05, friction=friction, kinematics=kinematics)
    for n_sub in (1, 3):
        valid, changed = _block_vs_scalar(p, law, n_sub, seed=n_sub)
        if friction == "coulomb":
            # Strong random efforts: many lanes hold events and go to the scalar path, and
            # stuck sliders broken free at the start stay in the block (their mode changes).
            assert 0.3 * 3 * L < valid < 3 * L
            assert changed > 0
        else:
            assert valid == 3 * L


def _located(B, dt, n_sub):
    # As the vector env steps a lane that the block step leaves: its inputs in a lane of a
    # locate block, with the first RK4 step the block step took (take_first_step).
    located = B.copy()
    it.speculate_block(B, dt, n_sub)
    for i in range(L):
        it.take_first_step(located, i, B, i)
    it.locate_block(located, dt, n_sub)
    B[:] = located


@pytest.mark.parametrize("law", ["none", "exact"])
@pytest.mark.parametrize("kinematics", ["chain", "paper"])
def test_the_locate_block_has_the_bits_of_the_scalar_step_and_takes_most_events(kinematics, law):
    # The same lanes through both block steps: the locate block must take most of the lanes the
    # speculative one leaves (the slider stops inside the period), with the scalar step's bits.
    p = ArmParams(I_C3=0.05, kinematics=kinematics)
    for seed in range(3):
        spec, _ = _block_vs_scalar(p, law, 1, seed=seed, blocks=4)
        located, _ = _block_vs_scalar(p, law, 1, seed=seed, blocks=4, step=_located)
        assert located > spec + 0.6 * (4 * L - spec), (spec, located)
    # More than one physics step a period: every lane goes to the scalar path.
    assert _block_vs_scalar(p, law, 3, seed=0, step=_located) == (0, 0)


def test_lanes_with_an_event_inside_the_period_are_invalid():
    # Sliding up a rod under a held link, stopping after about 5 ms (an event), and the same
    # slider slow enough to stop only after the period (no event).
    p = ArmParams(I_C1=1e12, I_C2=1e12, mu=0.4, mu_s=0.6)
    P, C = p.packed(), pack_law("none")
    B = np.zeros(it.E_ROWS * L)
    for i in range(L):
        v3 = 0.03 if i % 2 == 0 else 0.3
        x = np.array([0.2, 0.3, 0.05, 0.0, 0.0, v3])
        u = d.inverse_dynamics(p, x[:3], np.zeros(3), np.zeros(3))
        it.fill_lane(B, i, P, C, x, 1.0, u[0], u[1], 0.0)
    it.speculate_block(B, 0.01, 1)
    np.testing.assert_array_equal(B[it.B_VALID * L : (it.B_VALID + 1) * L], np.arange(L) % 2)


def test_lane_tuples_cover_the_packed_vectors():
    B = np.arange(it.B_ROWS * L, dtype=np.float64)
    p = it._lane_p(B, 5)
    c = it._lane_c(B, 5)
    assert len(p) == N_PARAMS and len(c) == d.N_CONTROL
    assert p == tuple(float((it.B_P + j) * L + 5) for j in range(N_PARAMS))
    assert c == tuple(float((it.B_C + j) * L + 5) for j in range(d.N_CONTROL))


def test_sincos_is_within_one_ulp_of_libm():
    from prismatic_arm._sincos import sincos

    rng = np.random.default_rng(0)
    near = (np.arange(-2000, 2000)[:, None] * (np.pi / 4) + np.array([-1e-9, 0.0, 1e-9])).ravel()
    xs = np.concatenate(
        [rng.uniform(-4.0, 4.0, 20000), rng.uniform(-1e5, 1e5, 20000), near, [0.0, -0.0, 1e-300]]
    )
    worst = 0.0
    for x in xs:
        s, c = sincos(x)
        for got, ref in ((s, np.sin(x)), (c, np.cos(x))):
            err = abs(got - ref) / np.spacing(abs(ref)) if ref != 0.0 else abs(got)
            worst = max(worst, err)
    assert worst <= 1.0, worst
    assert all(np.isnan(sincos(v)).all() for v in (np.nan, np.inf, -np.inf))
