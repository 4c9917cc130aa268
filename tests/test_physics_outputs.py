"""Every physics quantity the envs report, against an independent computation at random states.

After one step of the single env and of the vector env from seeded random states (random arms'
I_C3, every friction model, both kinematic readings, random efforts), the step's reported
``N``, ``p``, ``p_defined``, ``friction_force``, ``N1``, ``N2``, ``stuck``, ``efforts`` and
``status`` are recomputed from the step's end state alone, with nothing of the kernel:

* accelerations, N and the constraint couple Mc of link 2 on the slider from Kane's equations
  (``tests/symbolic_models.py``: ``arm_model``), with the friction force F solved from its law in
  closed form (F enters Kane's equations linearly, so a(F) = a(0) + F da/dF, N and Mc likewise);
* p = q3 + Mc / N (eq. 20 without assuming it: Mc is Kane's auxiliary equation of u5);
* N1, N2 from the two-contact bearing model's auxiliary equations (``bearing_model``);
* the stuck flag and the friction mode from the end state (a slider held by stiction ends the
  step at exactly dq3 = 0), the status from the travel and from the number of consistent cases
  of the friction law (one: "ok"; none: "painleve_none"; two or more: "painleve_two").

The efforts are effort-mode actions times the effort limits (no in-the-loop law), so that the
applied efforts are known without the kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from sampling import stable_seed
from symbolic_models import arm_model, arm_param_vector, bearing_model, bearing_param_vector

import prismatic_arm
from prismatic_arm import dynamics
from prismatic_arm.env import INFO_KEYS, STATUS_CODES, status_name
from prismatic_arm.params import ArmParams
from prismatic_arm.scenario import DEFAULT_EFFORT_LIMITS
from prismatic_arm.vector import make_vec

_ = prismatic_arm  # registers the ids
N_STATES = 40  # random states per (friction model, kinematics), for each env
FRICTIONS = ("coulomb", "bearing", "paper", "none")
KINEMATICS = ("chain", "paper")
# Kernel and reference are both closed-form double-precision evaluations of the same physics at
# the same state (test_derivation.py's 1e-10, with a decade more for the solves of F here):
# round-off is ~1e-14 relative, and any wrong term is off by far more.
RTOL = 1e-9
# The kernel's threshold below which p is undefined (|N| <= N_EPS), N.
N_EPS = dynamics.N_EPS
# Where a case of the friction law holds or fails by less than this (relative), the count of
# consistent cases is a matter of round-off: such a state is drawn again.
MARGIN = 1e-6


@dataclass
class Reference:
    """The independent outputs at one state (SI units)."""

    a: np.ndarray  # (3,) accelerations
    N: float
    F: float  # friction force on the slider along i2
    Mc: float  # couple of link 2 on the slider about C3, N (p - q3)
    N1: float
    N2: float
    cases: int  # consistent cases of the friction law: 1, or 0 / >= 2 (a Painlevé state)
    load: float  # |N1| + |N2| (bearing) or |N| (every other model): what friction feels


def _solve(ref: Any, P: np.ndarray, q: np.ndarray, v: np.ndarray, u: np.ndarray, F: float):  # type: ignore[no-untyped-def]
    return np.linalg.solve(ref.mass_matrix(P, q), ref.forcing(P, q, v, u, F))


def reference(
    params: ArmParams, q: np.ndarray, v: np.ndarray, u: np.ndarray, mode: float
) -> Reference:
    """Kane's solution at (q, v) under efforts u with the friction law of ``params.friction`` in
    friction mode ``mode`` (+1 / -1 sliding, 0 stuck), without the kernel."""
    ref = arm_model(params.kinematics)
    P = arm_param_vector(params)
    ell = params.bearing_length
    a0 = _solve(ref, P, q, v, u, 0.0)
    dadF = _solve(ref, P, q, v, u, 1.0) - a0  # F enters Kane's forcing linearly

    def N_of(a: np.ndarray) -> float:
        return ref.normal_force(P, q, v, a)

    def Mc_of(a: np.ndarray) -> float:
        return ref.constraint_couple(P, q, v, a)

    N0, Mc0 = N_of(a0), Mc_of(a0)
    kappa = N_of(a0 + dadF) - N0
    X0 = 2.0 * Mc0 / ell  # the bearing's 2 Mc / l, linear in F as N is
    omega = 2.0 * (Mc_of(a0 + dadF) - Mc0) / ell
    mu, fric = params.mu, params.friction
    bearing = fric == "bearing"
    cases = 1
    if fric == "none":
        F = 0.0
    elif fric == "paper":  # F = -mu N sign(v3), sign(0) = 0: linear in N
        sg = float(np.sign(v[2]))
        F = -mu * sg * N0 / (1.0 + kappa * mu * sg)
    elif mode == 0.0:  # stuck: F is what holds a3 = 0
        F = -a0[2] / dadF[2]
    else:  # sliding: F = -mu s R with R = |N| (coulomb) or max(|N|, |X|) (bearing)
        found = []
        for sigma in (1.0, -1.0):  # R = sigma N
            N = N0 / (1.0 + kappa * mu * mode * sigma)
            F = -mu * mode * sigma * N
            X = X0 + omega * F if bearing else 0.0
            found.append((sigma * N - abs(X), F))
        if bearing:
            for tau in (1.0, -1.0):  # R = tau X, the couple edge-loading the bearing
                X = X0 / (1.0 + omega * mu * mode * tau)
                F = -mu * mode * tau * X
                found.append((tau * X - abs(N0 + kappa * F), F))
        scale = abs(N0) + abs(X0) + 1.0
        if any(abs(test) < MARGIN * scale for test, _ in found):
            raise _Marginal
        good = [F for test, F in found if test > 0]
        cases = len(good)
        F = good[0] if cases else math.nan
    a = a0 + dadF * F
    N, Mc = N_of(a), Mc_of(a)
    N1, N2 = bearing_model(params.kinematics).contact_forces(bearing_param_vector(params), q, v, a)
    load = abs(N1) + abs(N2) if bearing else abs(N)
    return Reference(a, N, F, Mc, float(N1), float(N2), cases, load)


class _Marginal(Exception):
    """A state on the boundary of two cases of the friction law."""


def _draw_states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n start states (angles over a turn, q3 inside the travel, speeds up to 3 rad/s and
    0.5 m/s; every other slider at rest; n >= 4) and n I_C3 in [0.02, 0.15] kg·m²."""
    X = np.column_stack(
        [
            rng.uniform(-math.pi, math.pi, n),
            rng.uniform(-math.pi, math.pi, n),
            rng.uniform(0.01, 0.115, n),
            rng.uniform(-3, 3, n),
            rng.uniform(-3, 3, n),
            rng.uniform(-0.5, 0.5, n) * (np.arange(n) % 2),
        ]
    )
    # Two sliding ones leave the travel within the step (10 ms at 0.8 m/s, 1 mm from its ends).
    X[1, [2, 5]] = 0.124, 0.8
    X[3, [2, 5]] = 0.001, -0.8
    return X, rng.uniform(0.02, 0.15, n)


def _draw_actions(rng: np.random.Generator, X: np.ndarray) -> np.ndarray:
    """Effort-mode actions for the states X, a few beyond +-1 (clipped by the env); the slider's
    effort small where it starts at rest, so that stiction holds it in some steps."""
    a = rng.uniform(-1.2, 1.2, (len(X), 3))
    a[:, 2] *= np.where(X[:, 5] == 0.0, 0.05, 1.0)
    a[[1, 3], 2] = np.sign(X[[1, 3], 5])  # the two that leave the travel: pushed on
    return a.astype(np.float32)


def _arm(friction: str, kinematics: str, I_C3: float = 0.0) -> ArmParams:
    return ArmParams(friction=friction, kinematics=kinematics, I_C3=I_C3)  # type: ignore[arg-type]


def _mode(params: ArmParams, v3: float) -> float:
    """The friction mode at the end of a step: a slider held by stiction is at exactly rest."""
    if params.friction in ("coulomb", "bearing"):
        return float(np.sign(v3))
    return 1.0


def check_outputs(
    params: ArmParams, x: np.ndarray, action: np.ndarray, info: dict[str, Any]
) -> bool:
    """Assert one step's reported outputs (``info``, scalars) against the reference at its end
    state x; returns False for a state on a case boundary (not checked)."""
    q, v = x[:3], x[3:]
    u = np.clip(action.astype(np.float64), -1, 1) * np.array(DEFAULT_EFFORT_LIMITS)
    # No law: the efforts are the actions' (M_c01, M_c12 exactly; F_c23 carries the round-off of
    # the kernel's split of the N-dependent force into friction and compensation, 0 here).
    np.testing.assert_array_equal(info["efforts"][:2], u[:2])
    mode = _mode(params, v[2])
    try:
        r = reference(params, q, v, u, mode)
    except _Marginal:
        return False
    in_travel = params.q3_min <= q[2] <= params.q3_max
    expected = "ok" if in_travel else "out_of_travel"
    if r.cases == 0:
        expected = "painleve_none"
    elif r.cases > 1:
        expected = "painleve_two"
    assert status_name(info["status"]) == expected, (expected, info)
    stiction = params.friction in ("coulomb", "bearing")
    assert bool(info["stuck"]) == (stiction and mode == 0.0)
    m3g = params.m3 * params.g
    assert abs(info["N"] - r.N) <= RTOL * (m3g + abs(r.N)), (info["N"], r.N)
    f_scale = m3g + abs(r.N) + abs(r.F)
    assert abs(info["efforts"][2] - u[2]) <= RTOL * (abs(u[2]) + f_scale)
    assert abs(info["friction_force"] - r.F) <= RTOL * f_scale, (info["friction_force"], r.F)
    if stiction and mode == 0.0:  # held: the stiction inequality holds at the end
        assert abs(r.F) <= params.mu_s * r.load * (1 + RTOL) + RTOL * f_scale
    c_scale = m3g + abs(r.N1) + abs(r.N2)
    assert abs(info["N1"] - r.N1) <= RTOL * c_scale, (info["N1"], r.N1)
    assert abs(info["N2"] - r.N2) <= RTOL * c_scale, (info["N2"], r.N2)
    assert bool(info["p_defined"]) == (abs(info["N"]) > N_EPS)
    if abs(r.N) > 1e-3 * m3g:
        p_ref = q[2] + r.Mc / r.N
        # p - q3 = Mc / N: error relative to the lever |p - q3| and the travel (0.125 m)
        assert abs(info["p"] - p_ref) <= RTOL * (abs(p_ref - q[2]) + 0.125), (info["p"], p_ref)
    return True


def _row(infos: dict[str, Any], i: int) -> dict[str, Any]:
    return {k: np.asarray(infos[k])[i] for k in INFO_KEYS}


@pytest.mark.parametrize("kinematics", KINEMATICS)
@pytest.mark.parametrize("friction", FRICTIONS)
def test_single_env_outputs_match_kanes_equations(friction: str, kinematics: str) -> None:
    rng = np.random.default_rng(stable_seed(("outputs", "single", friction, kinematics)))
    X0, ic3 = _draw_states(rng, N_STATES)
    actions = _draw_actions(rng, X0)
    env = gym.make("PrismaticArm-v0", friction=friction, kinematics=kinematics).unwrapped
    checked = stuck = 0
    statuses = set()
    for i in range(N_STATES):
        env.reset(seed=i, options={"state": X0[i], "I_C3": ic3[i]})
        *_, info = env.step(actions[i])
        params = _arm(friction, kinematics, ic3[i])
        assert env.params == params
        checked += check_outputs(params, env.state, actions[i], info)
        stuck += bool(info["stuck"])
        statuses.add(status_name(info["status"]))
    assert checked >= N_STATES - 2, checked
    assert {"ok", "out_of_travel"} <= statuses, statuses
    if friction in ("coulomb", "bearing"):
        assert 0 < stuck < N_STATES, stuck  # both the stuck and the sliding branch are seen


@pytest.mark.parametrize("kinematics", KINEMATICS)
@pytest.mark.parametrize("friction", FRICTIONS)
def test_vector_env_outputs_match_kanes_equations(friction: str, kinematics: str) -> None:
    rng = np.random.default_rng(stable_seed(("outputs", "vector", friction, kinematics)))
    X0, ic3 = _draw_states(rng, N_STATES)
    actions = _draw_actions(rng, X0)
    venv = make_vec("PrismaticArm-v0", N_STATES, friction=friction, kinematics=kinematics)
    venv.reset(seed=0, options={"state": X0, "I_C3": ic3})
    *_, infos = venv.step(actions)
    states = venv.states
    checked = 0
    for i in range(N_STATES):
        params = _arm(friction, kinematics, ic3[i])
        checked += check_outputs(params, states[i], actions[i], _row(infos, i))
    assert checked >= N_STATES - 2, checked
    assert {"ok", "out_of_travel"} <= {status_name(c) for c in infos["status"]}


# ---- Status: the name of every code, and the Painlevé states by their solutions ----

STATUS_TABLE = {
    0: "ok",
    1: "out_of_travel",
    2: "nonfinite",
    3: "painleve_none",
    4: "painleve_two",
    5: "singular",
    6: "event_limit",
}


def test_every_status_code_has_its_name() -> None:
    assert dict(dynamics.STATUS_NAMES) == STATUS_TABLE
    assert {code: status_name(code) for code in STATUS_CODES} == STATUS_TABLE
    assert (dynamics.STATUS_PAINLEVE_NONE, dynamics.STATUS_PAINLEVE_TWO) == (3, 4)


# A bearing short against I_C3 makes mu |omega| > 1 at many states (the drawer effect): there the
# friction law has no consistent case at some states and two at others.
PAINLEVE_ARM = {"friction": "bearing", "bearing_length": 0.002}


def _painleve_state(want: int) -> tuple[np.ndarray, float]:
    """A seeded sliding state of the PAINLEVE_ARM (I_C3 drawn) whose friction law has ``want``
    consistent cases (0 or 2) under zero efforts, by the reference's count."""
    rng = np.random.default_rng(stable_seed(("painleve", want)))
    for _ in range(5000):
        X, ic3 = _draw_states(rng, 6)
        x = X[5]  # a sliding one
        params = ArmParams(I_C3=float(ic3[5]), **PAINLEVE_ARM)  # type: ignore[arg-type]
        try:
            r = reference(params, x[:3], x[3:], np.zeros(3), float(np.sign(x[5])))
        except _Marginal:
            continue
        if r.cases == want or (want == 2 and r.cases > 2):
            return x, float(ic3[5])
    raise AssertionError(f"no state with {want} consistent cases")


@pytest.mark.parametrize(("cases", "name"), [(0, "painleve_none"), (2, "painleve_two")])
def test_a_known_painleve_state_ends_with_its_status(cases: int, name: str) -> None:
    """From a state whose friction law has no consistent solution (or two), the step is
    undone and reports that status, in the single env and the vector env."""
    x, ic3 = _painleve_state(cases)
    zero = np.zeros(3, np.float32)
    env = gym.make("PrismaticArm-v0", **PAINLEVE_ARM).unwrapped
    env.reset(seed=0, options={"state": x, "I_C3": ic3})
    _, _, terminated, _, info = env.step(zero)
    assert status_name(info["status"]) == name
    assert terminated and np.array_equal(env.state, x)  # the step was undone
    venv = make_vec("PrismaticArm-v0", 2, **PAINLEVE_ARM)
    venv.reset(seed=0, options={"state": np.stack([x, x]), "I_C3": [ic3, ic3]})
    *_, infos = venv.step(np.zeros((2, 3), np.float32))
    assert [status_name(c) for c in infos["status"]] == [name, name]
