"""The bearing friction model (friction="bearing") against an independent Kane derivation.

The reference is :func:`symbolic_models.bearing_model`: the Fig. 2 arm with the slider held by two
contact forces N1, N2 along j2 at the ends of a bearing of length ell centred on C3, brought out
by two auxiliary speeds (the bearing ends' velocities across link 2), with free friction forces
F1, F2 along i2 at the two contacts. Nothing here uses the kernel's own formulas: the sliding
case is solved by enumerating the four sign cases of (N1, N2), each a 5x5 linear system in
(a1, a2, a3, N1, N2) with F_i = -mu |N_i| mode, and keeping the consistent ones; the stuck case
is the 5x5 system in (a1, a2, F, N1, N2) with a3 = 0.

The first tests check the derivation on its own (it agrees with :func:`symbolic_models.arm_model`:
N1 + N2 = N, (ell/2)(N2 - N1) = Mc, same M and forcing; and for a very long bearing its sliding
and stuck solutions are the kernel's "coulomb" ones). The others compare it with the kernel's
friction="bearing" (qdd, N, contact_forces, couple, friction_force, slack, status) and check the
contact forces it reports under friction="coulomb".
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest
import sympy as sp
from sampling import random_arm_params, random_state, stable_seed
from symbolic_models import arm_model, arm_param_vector, bearing_model, bearing_param_vector

from prismatic_arm import dynamics as d
from prismatic_arm.params import ArmParams

KINEMATICS = ("chain", "paper")
RTOL = 1e-10  # as tests/test_derivation.py: both sides are closed-form float64 evaluations
N_STATES = 150
# A sign case is taken as consistent when s_i N_i >= 0 for both contacts. Where a case's margin
# min(s_i N_i) is within AMBIGUOUS of 0 (relative to the force scale), the verdict depends on
# round-off and on the kernel's own tie rule, so such states are left out of the status checks
# (they are counted and must stay rare).
AMBIGUOUS = 1e-9

kins = pytest.mark.parametrize("kinematics", KINEMATICS)


# ---- seeded sampling (the ranges and the seeding idiom of tests/test_derivation.py) ----------


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _random_arm_params(rng: np.random.Generator, kinematics: str, case: str) -> ArmParams:
    """Random arms. "random": the ranges of test_derivation with mu in [0.1, 1] and a bearing of
    5 mm to 10 cm. "painleve": chain-prone values, large mu and I_C3 and a short bearing."""
    if case == "painleve":
        mu, ell, ic3 = rng.uniform(2.0, 5.0), rng.uniform(0.004, 0.006), rng.uniform(0.1, 0.5)
    else:
        mu, ell, ic3 = rng.uniform(0.1, 1.0), _log_uniform(rng, 0.005, 0.1), rng.uniform(0, 0.15)
    mu_s = mu * rng.uniform(1.0, 1.5)
    return random_arm_params(
        rng, kinematics, I_C3=ic3, mu=mu, mu_s=mu_s, bearing_length=ell, friction="bearing"
    )


def _params(case: str, rng: np.random.Generator, kinematics: str) -> ArmParams:
    if case in ("random", "painleve"):
        return _random_arm_params(rng, kinematics, case)
    # The paper's arm with the largest Table-1 inertia and the default 26 mm bearing, or a 5 mm one.
    ell = 0.026 if case == "paper_ell_26mm" else 0.005
    return ArmParams(I_C3=0.15, bearing_length=ell, kinematics=kinematics, friction="bearing")


def _samples(kinematics: str, case: str, tag: str, n: int = N_STATES) -> Iterator:
    """n seeded (params, q, v, efforts) samples; random cases draw new parameters every state."""
    rng = np.random.default_rng(stable_seed((kinematics, case, tag)))
    for _ in range(n):
        p = _params(case, rng, kinematics)
        q, v = random_state(rng)
        e = rng.uniform(-5, 5, 3)
        yield p, q, v, e, rng


# ---- the reference solutions from the bearing model ------------------------------------------


def _force_scale(p: ArmParams, N1: float, N2: float) -> float:
    return p.m3 * p.g + abs(N1) + abs(N2)


def _acc_err(a: np.ndarray, a_ref: np.ndarray) -> float:
    return float(np.linalg.norm(a - a_ref) / max(np.linalg.norm(a_ref), 1.0))


def _model_terms(bm, P, q, v, e):  # type: ignore[no-untyped-def]
    """M, the forcing at zero friction, the forcing's columns for F1 and F2, K and n."""
    M = bm.mass_matrix(P, q)
    f0 = bm.forcing(P, q, v, e, 0.0, 0.0)
    G1 = bm.forcing(P, q, v, e, 1.0, 0.0) - f0  # friction enters the forcing linearly
    G2 = bm.forcing(P, q, v, e, 0.0, 1.0) - f0
    return M, f0, G1, G2, bm.contact_gain(P, q, v), bm.contact_bias(P, q, v)


def _sliding_cases(bm, P, q, v, e, mu: float, mode: int) -> list[tuple]:  # type: ignore[no-untyped-def]
    """All four sign cases (s1, s2) of (N1, N2) while sliding in direction ``mode``.

    Each solves M a = f0 + G1 F1 + G2 F2, (N1, N2) = K a + n with F_i = -mu s_i N_i mode.
    Returns (s1, s2, a, N1, N2, margin) with margin = min(s1 N1, s2 N2) (>= 0: consistent).
    """
    M, f0, G1, G2, K, n = _model_terms(bm, P, q, v, e)
    out = []
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            A = np.zeros((5, 5))
            A[:3, :3] = M
            A[:3, 3] = mu * mode * s1 * G1
            A[:3, 4] = mu * mode * s2 * G2
            A[3:, :3] = -K
            A[3:, 3:] = np.eye(2)
            x = np.linalg.solve(A, np.concatenate([f0, n]))
            a, N1, N2 = x[:3], float(x[3]), float(x[4])
            # the solution satisfies the model's equations (a guard on the linear algebra)
            F1, F2 = -mu * s1 * N1 * mode, -mu * s2 * N2 * mode
            res = M @ a - bm.forcing(P, q, v, e, F1, F2)
            assert np.linalg.norm(res) <= 1e-9 * (np.linalg.norm(M) * np.linalg.norm(a) + 1.0)
            out.append((s1, s2, a, N1, N2, min(s1 * N1, s2 * N2)))
    return out


def _classify(p: ArmParams, cases: list[tuple]) -> tuple[list[tuple], bool]:
    """The consistent cases, and whether any case's verdict is within round-off of its boundary."""
    consistent, ambiguous = [], False
    for c in cases:
        scale = _force_scale(p, c[3], c[4])
        if abs(c[5]) <= AMBIGUOUS * scale:
            ambiguous = True
        if c[5] >= 0.0:
            consistent.append(c)
    return consistent, ambiguous


def _stuck_solution(bm, P, q, v, e):  # type: ignore[no-untyped-def]
    """a3 = 0 held by the total friction F: unknowns (a1, a2, F, N1, N2)."""
    M, f0, G1, _G2, K, n = _model_terms(bm, P, q, v, e)
    A = np.zeros((5, 5))
    A[:3, :2] = M[:, :2]
    A[:3, 2] = -G1  # G1 == G2: only F1 + F2 enters the motion
    A[3:, :2] = -K[:, :2]
    A[3:, 3:] = np.eye(2)
    x = np.linalg.solve(A, np.concatenate([f0, n]))
    return np.array([x[0], x[1], 0.0]), float(x[2]), float(x[3]), float(x[4])


def _mode(rng: np.random.Generator, v: np.ndarray) -> int:
    mode = int(rng.choice((-1, 1)))
    v[2] = mode * max(abs(v[2]), 1e-3)  # slide the way the mode says
    return mode


# ---- the derivation on its own ----------------------------------------------------------------


@kins
def test_bearing_model_agrees_with_arm_model(kinematics: str) -> None:
    """Same M and forcing as the u4/u5 model; N1 + N2 = N and (ell/2)(N2 - N1) = Mc at any a."""
    bm, am = bearing_model(kinematics), arm_model(kinematics)
    worst_M = worst_f = worst_N = worst_Mc = 0.0
    for p, q, v, e, rng in _samples(kinematics, "random", "self"):
        ell = p.bearing_length
        P, Pa = bearing_param_vector(p), arm_param_vector(p)
        Mb, Ma = bm.mass_matrix(P, q), am.mass_matrix(Pa, q)
        worst_M = max(worst_M, np.linalg.norm(Mb - Ma) / np.linalg.norm(Ma))
        F1, F2 = rng.uniform(-5, 5, 2)
        fb, fa = bm.forcing(P, q, v, e, F1, F2), am.forcing(Pa, q, v, e, F1 + F2)
        worst_f = max(worst_f, np.linalg.norm(fb - fa) / max(np.linalg.norm(fa), 1.0))
        a = rng.uniform(-50, 50, 3)
        N1, N2 = bm.contact_forces(P, q, v, a)
        N, Mc = am.normal_force(Pa, q, v, a), am.constraint_couple(Pa, q, v, a)
        scale = _force_scale(p, N1, N2)
        worst_N = max(worst_N, abs(N1 + N2 - N) / scale)
        worst_Mc = max(worst_Mc, abs(0.5 * ell * (N2 - N1) - Mc) / (0.5 * ell * scale))
        K, n = bm.contact_gain(P, q, v), bm.contact_bias(P, q, v)
        assert np.allclose(K @ a + n, (N1, N2), rtol=0, atol=RTOL * scale)
    assert worst_M <= RTOL, worst_M
    assert worst_f <= RTOL, worst_f
    assert worst_N <= RTOL, worst_N
    assert worst_Mc <= RTOL, worst_Mc


def test_bearing_model_symbolic_split() -> None:
    """Exactly N_i = N/2 -+ Mc/ell with Mc = I_C3 a2 (the static split the kernel reports)."""
    for kin in KINEMATICS:
        bm, am = bearing_model(kin), arm_model(kin)
        sb, sa = bm.symbolic, am.symbolic
        ren = dict(zip(sa["q"] + sa["v"] + sa["a"], sb["q"] + sb["v"] + sb["a"], strict=True))
        ren.update({x: y for x, y in zip(sa["params"], sb["params"], strict=False)})
        N, Mc = sa["N"].xreplace(ren), sa["Mc"].xreplace(ren)
        ell = sb["params"][-1]
        assert sp.simplify(sb["N1"] - (N / 2 - Mc / ell)) == 0
        assert sp.simplify(sb["N2"] - (N / 2 + Mc / ell)) == 0
        assert sp.simplify(Mc - sb["params"][7] * sb["a"][1]) == 0  # I_C3 * a2


@kins
def test_long_bearing_reduces_to_coulomb_sliding(kinematics: str) -> None:
    """ell = 1 km: the enumeration has one consistent case, N1 and N2 of N's sign, and gives
    the kernel's friction="coulomb" solution (which exists without the bearing kernel)."""
    bm = bearing_model(kinematics)
    worst_a = worst_N = worst_F = 0.0
    n_cmp = 0
    for p, q, v, e, rng in _samples(kinematics, "random", "long"):
        pc = p.replace(friction="coulomb", bearing_length=1e3)
        mode = _mode(rng, v)
        P = bearing_param_vector(pc)
        cons, amb = _classify(pc, _sliding_cases(bm, P, q, v, e, pc.mu, mode))
        dyn = d.forward_dynamics(pc, q, v, e, mode=mode)
        if amb or dyn.status != d.STATUS_OK:
            continue
        assert len(cons) == 1, (pc, q, v, e, mode, cons)
        _s1, _s2, a, N1, N2, _ = cons[0]
        assert N1 * N2 > 0.0  # the reaction is within a 1 km bearing
        n_cmp += 1
        scale = _force_scale(pc, N1, N2)
        worst_a = max(worst_a, _acc_err(dyn.qdd, a))
        worst_N = max(worst_N, abs(dyn.N - (N1 + N2)) / scale)
        F_ref = -pc.mu * (abs(N1) + abs(N2)) * mode
        worst_F = max(worst_F, abs(dyn.friction_force - F_ref) / (pc.mu * scale))
    assert n_cmp >= 0.9 * N_STATES, n_cmp
    assert worst_a <= RTOL, worst_a
    assert worst_N <= RTOL, worst_N
    assert worst_F <= RTOL, worst_F


@kins
def test_long_bearing_reduces_to_coulomb_stuck(kinematics: str) -> None:
    bm = bearing_model(kinematics)
    worst_a = worst_N = worst_F = worst_s = 0.0
    for p, q, v, e, _rng in _samples(kinematics, "random", "long_stuck"):
        pc = p.replace(friction="coulomb", bearing_length=1e3)
        v[2] = 0.0
        a, F, N1, N2 = _stuck_solution(bm, bearing_param_vector(pc), q, v, e)
        dyn = d.forward_dynamics(pc, q, v, e, mode=0)
        assert dyn.stuck and dyn.status == d.STATUS_OK
        scale = _force_scale(pc, N1, N2)
        worst_a = max(worst_a, _acc_err(dyn.qdd, a))
        worst_N = max(worst_N, abs(dyn.N - (N1 + N2)) / scale)
        worst_F = max(worst_F, abs(dyn.friction_force - F) / scale)
        slack = pc.mu_s * (abs(N1) + abs(N2)) - abs(F)
        worst_s = max(worst_s, abs(dyn.slack - slack) / (pc.mu_s * scale))
    assert worst_a <= RTOL, worst_a
    assert worst_N <= RTOL, worst_N
    assert worst_F <= RTOL, worst_F
    assert worst_s <= RTOL, worst_s


@kins
def test_paper_kinematics_has_no_painleve_case(kinematics: str) -> None:
    """Under the paper reading friction moves a3 only, so N1, N2 and every sliding case are
    unique: exactly one consistent case at every state, even with Painlevé-prone parameters.
    Under the chain reading the same parameters produce both kinds of Painlevé states."""
    bm = bearing_model(kinematics)
    counts = {0: 0, 1: 0, 2: 0}
    for p, q, v, e, rng in _samples(kinematics, "painleve", "nopain", n=200):
        mode = _mode(rng, v)
        cons, amb = _classify(p, _sliding_cases(bm, bearing_param_vector(p), q, v, e, p.mu, mode))
        if not amb:
            counts[min(len(cons), 2)] += 1
    if kinematics == "paper":
        assert counts[0] == counts[2] == 0, counts
    else:
        assert counts[0] >= 5 and counts[2] >= 5, counts


# ---- the kernel's friction="bearing" ----------------------------------------------------------


def _check_sliding(kinematics: str, case: str, tag: str, n: int) -> dict:
    """Compare the kernel with the enumeration at n states; returns the worst errors and counts."""
    bm = bearing_model(kinematics)
    w = dict.fromkeys(("a", "N", "NN", "Mc", "F"), 0.0)
    cnt = {"ok": 0, "none": 0, "two": 0, "ambiguous": 0, "edge": 0}
    for p, q, v, e, rng in _samples(kinematics, case, tag, n):
        mode = _mode(rng, v)
        cons, amb = _classify(p, _sliding_cases(bm, bearing_param_vector(p), q, v, e, p.mu, mode))
        dyn = d.forward_dynamics(p, q, v, e, mode=mode)
        where = (p, q.tolist(), v.tolist(), e.tolist(), mode)
        if amb:
            cnt["ambiguous"] += 1
            continue
        if len(cons) == 0:
            cnt["none"] += 1
            assert dyn.status == d.STATUS_PAINLEVE_NONE, (dyn.status, where)
            continue
        if len(cons) >= 2:
            cnt["two"] += 1
            assert dyn.status == d.STATUS_PAINLEVE_TWO, (dyn.status, len(cons), where)
            continue
        assert dyn.status == d.STATUS_OK, (dyn.status, where)
        assert not dyn.stuck
        cnt["ok"] += 1
        s1, s2, a, N1, N2, _ = cons[0]
        cnt["edge"] += s1 != s2  # the reaction is outside the bearing: the ends push oppositely
        ell = p.bearing_length
        scale = _force_scale(p, N1, N2)
        w["a"] = max(w["a"], _acc_err(dyn.qdd, a))
        w["N"] = max(w["N"], abs(dyn.N - (N1 + N2)) / scale)
        cf = np.asarray(dyn.contact_forces, dtype=float)
        assert cf.shape == (2,)
        w["NN"] = max(w["NN"], float(np.max(np.abs(cf - (N1, N2)))) / scale)
        w["Mc"] = max(w["Mc"], abs(dyn.couple - 0.5 * ell * (N2 - N1)) / (0.5 * ell * scale))
        F_ref = -p.mu * (abs(N1) + abs(N2)) * mode
        w["F"] = max(w["F"], abs(dyn.friction_force - F_ref) / (p.mu * scale))
    for k, err in w.items():
        assert err <= RTOL, (k, err, cnt)
    assert cnt["ambiguous"] <= 0.02 * n, cnt
    return cnt


SLIDING_CASES = ("paper_ell_26mm", "paper_ell_5mm", "random")


@kins
@pytest.mark.parametrize("case", SLIDING_CASES)
def test_bearing_sliding_matches_kane(kinematics: str, case: str) -> None:
    cnt = _check_sliding(kinematics, case, "slide", N_STATES)
    # Values are compared at the states with one consistent case (under the chain reading a 5 mm
    # bearing makes most states Painlevé ones, whose statuses are checked instead).
    assert cnt["ok"] >= 30, cnt
    assert cnt["edge"] >= 10, cnt  # the reaction leaves the bearing: the edge-loaded cases
    if case == "random":
        assert cnt["ok"] - cnt["edge"] >= 10, cnt  # and the reaction within it


@kins
def test_bearing_painleve_status_matches_enumeration(kinematics: str) -> None:
    """Painlevé-prone parameters: the kernel's status is the number of consistent cases."""
    cnt = _check_sliding(kinematics, "painleve", "painleve", 300)
    if kinematics == "chain":
        assert cnt["none"] >= 20 and cnt["two"] >= 20 and cnt["ok"] >= 5, cnt
    else:
        assert cnt["ok"] == 300, cnt


@kins
@pytest.mark.parametrize("case", SLIDING_CASES)
def test_bearing_stuck_matches_kane(kinematics: str, case: str) -> None:
    bm = bearing_model(kinematics)
    worst = dict.fromkeys(("a", "N", "NN", "Mc", "F", "slack"), 0.0)
    for p, q, v, e, _rng in _samples(kinematics, case, "stuck"):
        v[2] = 0.0
        a, F, N1, N2 = _stuck_solution(bm, bearing_param_vector(p), q, v, e)
        dyn = d.forward_dynamics(p, q, v, e, mode=0)
        assert dyn.stuck and dyn.status == d.STATUS_OK
        assert dyn.qdd[2] == 0.0
        ell = p.bearing_length
        scale = _force_scale(p, N1, N2)
        worst["a"] = max(worst["a"], _acc_err(dyn.qdd, a))
        worst["N"] = max(worst["N"], abs(dyn.N - (N1 + N2)) / scale)
        cf = np.asarray(dyn.contact_forces, dtype=float)
        worst["NN"] = max(worst["NN"], float(np.max(np.abs(cf - (N1, N2)))) / scale)
        worst["Mc"] = max(
            worst["Mc"], abs(dyn.couple - 0.5 * ell * (N2 - N1)) / (0.5 * ell * scale)
        )
        worst["F"] = max(worst["F"], abs(dyn.friction_force - F) / scale)
        slack = p.mu_s * (abs(N1) + abs(N2)) - abs(F)
        worst["slack"] = max(worst["slack"], abs(dyn.slack - slack) / (p.mu_s * scale))
    for k, err in worst.items():
        assert err <= RTOL, (k, err)


@kins
def test_coulomb_contact_forces_match_kane(kinematics: str) -> None:
    """friction="coulomb" reports the same static split for its bearing_length, in every mode."""
    bm = bearing_model(kinematics)
    worst_NN = worst_Mc = 0.0
    n = 0
    for p, q, v, e, rng in _samples(kinematics, "random", "coul_cf"):
        pc = p.replace(friction="coulomb")
        mode = int(rng.choice((-1, 0, 1)))
        if mode == 0:
            v[2] = 0.0
        else:
            v[2] = mode * max(abs(v[2]), 1e-3)
        dyn = d.forward_dynamics(pc, q, v, e, mode=mode)
        if dyn.status != d.STATUS_OK:  # Coulomb's own Painlevé states
            continue
        n += 1
        P = bearing_param_vector(pc)
        # the reference motion under the kernel's friction force, from the bearing model
        M = bm.mass_matrix(P, q)
        a = np.linalg.solve(M, bm.forcing(P, q, v, e, dyn.friction_force, 0.0))
        if mode == 0:
            assert abs(a[2]) <= RTOL * max(np.linalg.norm(a), 1.0)
        N1, N2 = bm.contact_forces(P, q, v, a)
        scale = _force_scale(pc, N1, N2)
        cf = np.asarray(dyn.contact_forces, dtype=float)
        worst_NN = max(worst_NN, float(np.max(np.abs(cf - (N1, N2)))) / scale)
        ell = pc.bearing_length
        worst_Mc = max(worst_Mc, abs(dyn.couple - 0.5 * ell * (N2 - N1)) / (0.5 * ell * scale))
    assert n >= 0.9 * N_STATES, n
    assert worst_NN <= RTOL, worst_NN
    assert worst_Mc <= RTOL, worst_Mc


_FIELDS = ("qdd", "N", "p", "friction_force", "stuck", "efforts", "slack", "status")


@kins
def test_long_bearing_is_coulomb_bit_for_bit(kinematics: str) -> None:
    """ell = 1 km under friction="bearing" is the friction="coulomb" kernel, bit for bit, wherever
    the reaction is within the bearing (every sampled state, checked with the reference)."""
    bm = bearing_model(kinematics)
    n_cmp = 0
    for p, q, v, e, rng in _samples(kinematics, "random", "bits"):
        pb = p.replace(bearing_length=1e3)
        pc = pb.replace(friction="coulomb")
        mode = int(rng.choice((-1, 0, 1)))
        v[2] = 0.0 if mode == 0 else mode * max(abs(v[2]), 1e-3)
        db = d.forward_dynamics(pb, q, v, e, mode=mode)
        dc = d.forward_dynamics(pc, q, v, e, mode=mode)
        if mode != 0:
            cons, _ = _classify(
                pb, _sliding_cases(bm, bearing_param_vector(pb), q, v, e, pb.mu, mode)
            )
            if not (len(cons) == 1 and cons[0][0] == cons[0][1]):
                continue  # the reaction leaves even a 1 km bearing (N ~ 0) or a Painlevé state
        n_cmp += 1
        where = (pb, q.tolist(), v.tolist(), e.tolist(), mode)
        for f in _FIELDS + ("couple", "contact_forces"):
            x, y = getattr(db, f), getattr(dc, f)
            assert np.array_equal(x, y, equal_nan=True), (f, x, y, where)
    assert n_cmp >= 0.9 * N_STATES, n_cmp
