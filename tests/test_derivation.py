"""Physics verification: the numeric kernel against independent symbolic derivations.

The reference models (tests/symbolic_models.py) are derived once per session with
sympy.physics.mechanics — Kane's method with auxiliary speeds for the Fig. 2 arm (both readings of
eq. 14), Lagrange's equations with a multiplier for the Fig. 1 R–P chain — and evaluated
numerically at many seeded random states, with the paper's parameters and with randomized ones.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sampling import random_arm_params, random_state, stable_seed
from symbolic_models import arm_model, arm_param_vector, rp_chain_model, rp_param_vector

from prismatic_arm import dynamics as d
from prismatic_arm.params import ArmParams, RPChainParams

N_STATES = 120  # >= 100 random states per case
KINEMATICS = ("chain", "paper")
# Parameter cases: the paper's values (I_C3 = 0 and the largest Table-1 value) and random ones.
PARAM_CASES = ("paper_IC3_0", "paper_IC3_0.15", "random")

# Kernel and reference are both closed-form double-precision evaluations of the same physics;
# 1e-10 relative leaves ~5 orders of magnitude for round-off and catches any wrong term.
RTOL = 1e-10


# ---- seeded sampling ------------------------------------------------------------------------


def _params(case: str, rng: np.random.Generator, kinematics: str, **kw: object) -> ArmParams:
    if case == "random":
        return random_arm_params(rng, kinematics, **kw)
    ic3 = 0.0 if case == "paper_IC3_0" else 0.15
    return ArmParams(I_C3=ic3, kinematics=kinematics, **kw)


def _samples(kinematics: str, case: str, tag: str, n: int = N_STATES, **kw: object):
    """n seeded (params, q, v) triples; under "random" every state has its own parameters."""
    rng = np.random.default_rng(stable_seed((kinematics, case, tag)))
    for _ in range(n):
        p = _params(case, rng, kinematics, **kw)
        q, v = random_state(rng)
        yield p, q, v, rng


cases = pytest.mark.parametrize("case", PARAM_CASES)
kins = pytest.mark.parametrize("kinematics", KINEMATICS)


# ---- mass matrix, bias, gravity, generalized forces -----------------------------------------


@kins
@cases
def test_mass_matrix_matches_kane(kinematics: str, case: str) -> None:
    ref = arm_model(kinematics)
    worst = 0.0
    for p, q, _v, _ in _samples(kinematics, case, "M"):
        Mk = d.mass_matrix(p, q)
        Mr = ref.mass_matrix(arm_param_vector(p), q)
        worst = max(worst, np.linalg.norm(Mk - Mr) / np.linalg.norm(Mr))
    assert worst <= RTOL, worst


@kins
@cases
def test_gravity_matches_kane(kinematics: str, case: str) -> None:
    ref = arm_model(kinematics)
    worst = 0.0
    for p, q, _v, _ in _samples(kinematics, case, "g"):
        P = arm_param_vector(p)
        g_ref = -ref.forcing(P, q, np.zeros(3))  # M a = -(c + g) + Q; at v = 0, Q = 0: -g
        g_k = d.gravity_forces(p, q)
        # scale: the gravity moments of the whole arm at full reach
        scale = p.g * (p.m1 + p.m2 + p.m3) * (p.L1 + p.L2 + 0.125)
        worst = max(worst, np.linalg.norm(g_k - g_ref) / scale)
    assert worst <= RTOL, worst


@kins
@cases
def test_bias_matches_kane(kinematics: str, case: str) -> None:
    ref = arm_model(kinematics)
    worst = 0.0
    for p, q, v, _ in _samples(kinematics, case, "c"):
        P = arm_param_vector(p)
        c_ref = -(ref.forcing(P, q, v) - ref.forcing(P, q, np.zeros(3)))
        c_k = d.bias_forces(p, q, v)
        # scale: |M| |v|^2 / length, the size of velocity-product terms
        scale = np.linalg.norm(ref.mass_matrix(P, q)) * (v @ v) / min(p.L1, p.L2) + 1e-300
        worst = max(worst, np.linalg.norm(c_k - c_ref) / scale)
    assert worst <= RTOL, worst


@kins
@cases
def test_bias_plus_gravity_matches_kane_forcing(kinematics: str, case: str) -> None:
    ref = arm_model(kinematics)
    worst = 0.0
    for p, q, v, _ in _samples(kinematics, case, "cg"):
        f_ref = ref.forcing(arm_param_vector(p), q, v)  # zero efforts, zero friction
        cg = d.bias_forces(p, q, v) + d.gravity_forces(p, q)
        worst = max(worst, np.linalg.norm(cg + f_ref) / np.linalg.norm(f_ref))
    assert worst <= RTOL, worst


@kins
def test_generalized_forces_match_kane(kinematics: str) -> None:
    ref = arm_model(kinematics)
    rng = np.random.default_rng(stable_seed((kinematics, "Q")))
    p = ArmParams(kinematics=kinematics)
    P = arm_param_vector(p)
    worst = 0.0
    for _ in range(N_STATES):
        q, v = random_state(rng)
        e = rng.uniform(-5, 5, 3)
        Q_ref = ref.forcing(P, q, v, e) - ref.forcing(P, q, v)
        Q_k = d.generalized_forces(e)
        worst = max(worst, np.linalg.norm(Q_k - Q_ref) / np.linalg.norm(Q_ref))
    assert worst <= RTOL, worst


# ---- forward dynamics, N and p ----------------------------------------------------------------


def _kane_accel(ref, P, q, v, e, F=0.0):  # type: ignore[no-untyped-def]
    return np.linalg.solve(ref.mass_matrix(P, q), ref.forcing(P, q, v, e, F))


def _acc_err(a: np.ndarray, a_ref: np.ndarray) -> float:
    # relative to |a_ref|, floored at 1 (rad/s^2, m/s^2) so that a ~ 0 does not blow up the ratio
    return float(np.linalg.norm(a - a_ref) / max(np.linalg.norm(a_ref), 1.0))


def _n_err(N: float, N_ref: float, m3: float, g: float) -> float:
    return abs(N - N_ref) / (m3 * g + abs(N_ref))  # relative to m3 g + |N|, as specified


@kins
@cases
def test_forward_dynamics_frictionless(kinematics: str, case: str) -> None:
    ref = arm_model(kinematics)
    worst_a = worst_N = worst_p = 0.0
    n_p = 0
    for p, q, v, rng in _samples(kinematics, case, "fd", friction="none"):
        P = arm_param_vector(p)
        e = rng.uniform(-5, 5, 3)
        dyn = d.forward_dynamics(p, q, v, e)
        assert dyn.status == d.STATUS_OK
        assert dyn.friction_force == 0.0
        np.testing.assert_array_equal(dyn.efforts, e)
        a_ref = _kane_accel(ref, P, q, v, e)
        worst_a = max(worst_a, _acc_err(dyn.qdd, a_ref))
        N_ref = ref.normal_force(P, q, v, a_ref)  # Kane's auxiliary equation for u4
        worst_N = max(worst_N, _n_err(dyn.N, N_ref, p.m3, p.g))
        worst_N = max(worst_N, _n_err(d.normal_force(p, q, v, dyn.qdd), N_ref, p.m3, p.g))
        # p from the auxiliary equation of u5: the couple of link 2 on the slider is (p - q3) N
        if abs(N_ref) > 1e-3 * p.m3 * p.g:
            Mc = ref.constraint_couple(P, q, v, a_ref)
            p_ref = q[2] + Mc / N_ref
            assert dyn.p_defined
            # p - q3 = Mc/N: error relative to the lever (p - q3) and the travel (0.125 m)
            worst_p = max(worst_p, abs(dyn.p - p_ref) / (abs(p_ref - q[2]) + 0.125))
            n_p += 1
    assert worst_a <= RTOL, worst_a
    assert worst_N <= RTOL, worst_N
    assert n_p >= N_STATES // 2, n_p
    assert worst_p <= RTOL, worst_p


@kins
@cases
def test_normal_force_at_arbitrary_accelerations(kinematics: str, case: str) -> None:
    """d.normal_force is the u4 auxiliary equation for any accelerations, not only the EoM's."""
    ref = arm_model(kinematics)
    worst = 0.0
    for p, q, v, rng in _samples(kinematics, case, "Na"):
        a = rng.uniform(-50, 50, 3)
        N_ref = ref.normal_force(arm_param_vector(p), q, v, a)
        worst = max(worst, _n_err(d.normal_force(p, q, v, a), N_ref, p.m3, p.g))
    assert worst <= RTOL, worst


@kins
@cases
def test_paper_friction_satisfies_kane(kinematics: str, case: str) -> None:
    """friction="paper": F = -mu N sign(v3), solved together with N, must satisfy Kane's eqs."""
    ref = arm_model(kinematics)
    worst_a = worst_N = worst_F = 0.0
    n_nonzero = 0
    rng_mu = np.random.default_rng(stable_seed((kinematics, case, "mu")))
    for p, q, v, rng in _samples(kinematics, case, "fric", friction="paper"):
        p = p.replace(mu=float(rng_mu.uniform(0.1, 1.0)))
        if abs(v[2]) < 1e-3:
            v[2] = 0.5  # keep the slider sliding
        P = arm_param_vector(p)
        e = rng.uniform(-5, 5, 3)
        dyn = d.forward_dynamics(p, q, v, e)
        assert dyn.status == d.STATUS_OK
        F = dyn.friction_force
        a_ref = _kane_accel(ref, P, q, v, e, F)
        worst_a = max(worst_a, _acc_err(dyn.qdd, a_ref))
        N_ref = ref.normal_force(P, q, v, a_ref)
        worst_N = max(worst_N, _n_err(dyn.N, N_ref, p.m3, p.g))
        # eq. 17 with the reported N (relative to mu (m3 g + |N|), the friction's own scale)
        worst_F = max(
            worst_F, abs(F + p.mu * dyn.N * np.sign(v[2])) / (p.mu * (p.m3 * p.g + abs(dyn.N)))
        )
        n_nonzero += abs(F) > 1e-6
        # the friction must change the motion: the frictionless solution differs
        a_free = _kane_accel(ref, P, q, v, e, 0.0)
        if abs(F) > 1e-3:
            assert np.linalg.norm(a_free - dyn.qdd) > 1e3 * RTOL * max(np.linalg.norm(a_free), 1)
    assert n_nonzero >= N_STATES // 2, n_nonzero
    assert worst_a <= RTOL, worst_a
    assert worst_N <= RTOL, worst_N
    assert worst_F <= RTOL, worst_F


@kins
@cases
def test_coulomb_sliding_satisfies_kane(kinematics: str, case: str) -> None:
    """friction="coulomb" while sliding: F = -mu |N| sign(v3), consistent with Kane's eqs."""
    ref = arm_model(kinematics)
    worst_a = worst_N = worst_F = 0.0
    n_ok = 0
    for p, q, v, rng in _samples(kinematics, case, "coul", friction="coulomb", mu=0.5):
        if abs(v[2]) < 1e-3:
            v[2] = -0.5
        P = arm_param_vector(p)
        e = rng.uniform(-5, 5, 3)
        dyn = d.forward_dynamics(p, q, v, e)  # mode follows sign(v3)
        if dyn.status != d.STATUS_OK:  # Painlevé cases are reported, not solved
            continue
        n_ok += 1
        F = dyn.friction_force
        a_ref = _kane_accel(ref, P, q, v, e, F)
        worst_a = max(worst_a, _acc_err(dyn.qdd, a_ref))
        N_ref = ref.normal_force(P, q, v, a_ref)
        worst_N = max(worst_N, _n_err(dyn.N, N_ref, p.m3, p.g))
        worst_F = max(
            worst_F, abs(F + p.mu * abs(dyn.N) * np.sign(v[2])) / (p.mu * (p.m3 * p.g + abs(dyn.N)))
        )
    assert n_ok >= 0.9 * N_STATES, n_ok
    assert worst_a <= RTOL, worst_a
    assert worst_N <= RTOL, worst_N
    assert worst_F <= RTOL, worst_F


@kins
@cases
def test_coulomb_stuck_satisfies_kane(kinematics: str, case: str) -> None:
    """Stuck (mode 0): the reported friction force is the one that holds a3 = 0 in Kane's eqs."""
    ref = arm_model(kinematics)
    worst_a = worst_N = worst_s = 0.0
    for p, q, v, rng in _samples(kinematics, case, "stuck", friction="coulomb"):
        v[2] = 0.0
        P = arm_param_vector(p)
        e = rng.uniform(-5, 5, 3)
        dyn = d.forward_dynamics(p, q, v, e, mode=0)
        assert dyn.stuck and dyn.status == d.STATUS_OK
        assert dyn.qdd[2] == 0.0
        a_ref = _kane_accel(ref, P, q, v, e, dyn.friction_force)
        worst_a = max(worst_a, _acc_err(dyn.qdd, a_ref))
        N_ref = ref.normal_force(P, q, v, a_ref)
        worst_N = max(worst_N, _n_err(dyn.N, N_ref, p.m3, p.g))
        slack = p.mu_s * abs(N_ref) - abs(dyn.friction_force)
        worst_s = max(worst_s, abs(dyn.slack - slack) / (p.mu_s * (p.m3 * p.g + abs(N_ref))))
    assert worst_a <= RTOL, worst_a
    assert worst_N <= RTOL, worst_N
    assert worst_s <= RTOL, worst_s


# ---- energies ---------------------------------------------------------------------------------


@kins
@cases
def test_energies_match_symbolic(kinematics: str, case: str) -> None:
    ref = arm_model(kinematics)
    worst_T = worst_Tb = worst_V = 0.0
    for p, q, v, _ in _samples(kinematics, case, "E"):
        P = arm_param_vector(p)
        T, V = d.energies(p, q, v)
        T_M = 0.5 * v @ ref.mass_matrix(P, q) @ v
        T_b = ref.kinetic_energy(P, q, v)  # sum of the bodies' 1/2 m v^2 + 1/2 I w^2
        V_ref = ref.potential_energy(P, q)  # sum m g y_C from the positions
        worst_T = max(worst_T, abs(T - T_M) / T_M)
        worst_Tb = max(worst_Tb, abs(T - T_b) / T_b)
        scale = p.g * (p.m1 + p.m2 + p.m3) * (p.L1 + p.L2 + 0.125)
        worst_V = max(worst_V, abs(V - V_ref) / scale)
    assert worst_T <= RTOL, worst_T
    assert worst_Tb <= RTOL, worst_Tb
    assert worst_V <= RTOL, worst_V


# ---- mass matrix structure --------------------------------------------------------------------


@kins
@cases
def test_mass_matrix_symmetric_positive_definite(kinematics: str, case: str) -> None:
    for p, q, _v, _ in _samples(kinematics, case, "spd"):
        M = d.mass_matrix(p, q)
        # symmetric exactly up to round-off of the same products
        assert np.allclose(M, M.T, rtol=0, atol=1e-14 * np.linalg.norm(M))
        w = np.linalg.eigvalsh(M)
        assert w.min() > 0.0, (p, q, w)
        np.linalg.cholesky(M)  # raises if not positive definite
        Mr = arm_model(kinematics).mass_matrix(arm_param_vector(p), q)
        assert np.linalg.eigvalsh(Mr).min() > 0.0


# ---- Fig. 1: the R–P chain, through as_arm(), against Lagrange with a multiplier -------------


def _random_rp_params(rng: np.random.Generator) -> RPChainParams:
    return RPChainParams(
        L=rng.uniform(0.05, 0.5),
        m1=rng.uniform(0.1, 5),
        m2=rng.uniform(0.1, 5),
        I_C1=rng.uniform(0, 0.2),
        I_C2=rng.uniform(0, 0.15),
        friction="none",
    )


@pytest.mark.parametrize("case", ("defaults", "random"))
def test_rp_chain_matches_lagrange(case: str) -> None:
    ref = rp_chain_model()
    rng = np.random.default_rng(stable_seed(("rp", case)))
    worst_a = worst_lam = worst_p = worst_bal = 0.0
    n_p = 0
    for _ in range(N_STATES):
        rp = (
            RPChainParams(I_C2=0.1, friction="none")
            if case == "defaults"
            else _random_rp_params(rng)
        )
        arm = rp.as_arm()
        P = rp_param_vector(rp)
        phi = rng.uniform(-math.pi, math.pi)
        r = rng.uniform(0.0, 0.125)
        phid, rd = rng.uniform(-5, 5), rng.uniform(-1, 1)
        Mt, Fs = rng.uniform(-2, 2), rng.uniform(-2, 2)
        # arm state: q1 is the decoupled dummy link 1 (at rest, no M_c01); (q2, q3) = (phi, r)
        dyn = d.forward_dynamics(arm, (0.0, phi, r), (0.0, phid, rd), (0.0, Mt, Fs))
        assert dyn.status == d.STATUS_OK
        qdd_ref, lam = ref.solve(P, (r, phi, phi), (rd, phid, phid), Mt, Fs)
        rdd, thdd, phdd = qdd_ref
        assert abs(thdd - phdd) <= 1e-12 * max(abs(phdd), 1.0)  # the constraint holds
        worst_a = max(worst_a, _acc_err(dyn.qdd[1:], np.array([phdd, rdd])))
        # Sympy's multiplier convention: the rod's moment about O on the slider is -lambda.
        moment = -lam
        bal = ref.slider_moment_balance(P, (r, phi, phi), (rd, phid, phid), qdd_ref)
        worst_bal = max(worst_bal, abs(bal - moment) / (abs(moment) + rp.m2 * rp.g * 0.125))
        # eqs. 12-13: the moment is p N = r N + I_C2 theta''
        scale = abs(moment) + rp.m2 * rp.g * 0.125  # moment of the slider's weight at full travel
        worst_lam = max(worst_lam, abs(dyn.N * r + rp.I_C2 * dyn.qdd[1] - moment) / scale)
        if dyn.p_defined and abs(dyn.N) > 1e-3 * rp.m2 * rp.g:
            worst_p = max(worst_p, abs(dyn.N * dyn.p - moment) / scale)
            n_p += 1
    assert worst_a <= RTOL, worst_a
    assert worst_bal <= RTOL, worst_bal
    assert worst_lam <= RTOL, worst_lam
    assert n_p >= N_STATES // 2, n_p
    assert worst_p <= RTOL, worst_p


def test_rp_as_arm_dummy_link_is_decoupled() -> None:
    """Under the paper reading, link 1's state and torques do not touch (q2, q3)."""
    rng = np.random.default_rng(stable_seed(("rp", "dummy")))
    arm = RPChainParams(I_C2=0.05, friction="none").as_arm()
    for _ in range(20):
        phi, r = rng.uniform(-math.pi, math.pi), rng.uniform(0, 0.125)
        v = (0.0, rng.uniform(-5, 5), rng.uniform(-1, 1))
        e = (0.0, rng.uniform(-2, 2), rng.uniform(-2, 2))
        a0 = d.forward_dynamics(arm, (0.0, phi, r), v, e)
        a1 = d.forward_dynamics(
            arm,
            (rng.uniform(-3, 3), phi, r),
            (rng.uniform(-5, 5),) + v[1:],
            (rng.uniform(-5, 5),) + e[1:],
        )
        np.testing.assert_array_equal(a0.qdd[1:], a1.qdd[1:])
        assert a0.N == a1.N
