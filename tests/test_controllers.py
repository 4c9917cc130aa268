"""The residual laws of ``prismatic_arm.controllers``: the braking law against its hand-derived
cases, the gain schedule, the batch mass matrix they read, their parameters' validation, and
the committed law's test rows through the protocol."""

from __future__ import annotations

import csv
import dataclasses
import gzip
import math
import re
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from numpy.typing import NDArray

import prismatic_arm  # noqa: F401  (registers the ids)
from prismatic_arm import dynamics, protocol
from prismatic_arm.bounds import bang_bang_bound
from prismatic_arm.controllers import (
    KD_REF,
    KP_REF,
    Q2_INERTIA_REF,
    SCHEDULED2,
    BrakingController,
    BrakingLaw,
    EpisodeState,
    GainSchedule,
    ScheduledController,
    braking_inertia,
    q2_inertia,
)
from prismatic_arm.params import ArmParams
from prismatic_arm.vector import make_vec

ROOT = Path(__file__).resolve().parents[1]
#: The committed law's settings (agents/results/law-braking/config.yml).
LAW_KWARGS = {"action_mode": "residual", "residual_scale": 0.35}


def _observation(q: Any, e: Any, de: Any) -> NDArray[np.float64]:
    """An env observation (11,) at configuration q, errors e and speeds de."""
    q = np.asarray(q, dtype=np.float64)
    trig = [np.cos(q[0]), np.sin(q[0]), np.cos(q[1]), np.sin(q[1])]
    return np.concatenate([trig, [q[2]], de, e])


def _env(**kwargs: Any) -> gym.Env:  # type: ignore[type-arg]
    return gym.make("PrismaticArm-v0", **{**LAW_KWARGS, **kwargs})


def test_mass_matrices_are_the_kernel_s_mass_matrix_row_by_row() -> None:
    rng = np.random.default_rng(0)
    q = rng.uniform(-2.0, 2.0, (7, 3))
    arms = [ArmParams(I_C3=0.1 * i, m3=0.1 + 0.05 * i, kinematics="chain") for i in range(7)]
    many = dynamics.mass_matrices(np.stack([a.packed() for a in arms]), q)
    one = dynamics.mass_matrices(ArmParams(kinematics="paper"), q)
    for i, arm in enumerate(arms):
        # Bit for bit: the same compiled expressions, row by row.
        np.testing.assert_array_equal(many[i], dynamics.mass_matrix(arm, q[i]))
        np.testing.assert_array_equal(
            one[i], dynamics.mass_matrix(ArmParams(kinematics="paper"), q[i])
        )
    with pytest.raises(ValueError, match="rows"):
        dynamics.mass_matrices(np.stack([a.packed() for a in arms[:2]]), q)
    with pytest.raises(ValueError, match="q must"):
        dynamics.mass_matrices(ArmParams(), np.zeros((2, 4)))


def test_braking_law_is_pd_near_the_target_and_brakes_on_the_parabola_beyond() -> None:
    ctrl = BrakingController(_env())
    scale = ctrl.effort_scale  # the residual's range at residual_scale 0.35
    np.testing.assert_allclose(scale, [1.4, 0.525, 1.75], rtol=1e-15)
    J = np.array([[0.06, 0.03, 0.2]])
    arm = ctrl.episode_params()  # the paper's arm, for M12
    omega, zeta, fraction = np.array([40.0, 45.0, 30.0]), np.array([1.0, 1.0, 1.4]), 0.7
    assert ctrl.law == BrakingLaw(omega=omega, zeta=zeta, fraction=fraction)  # the defaults
    a = fraction * scale / J[0]
    e_l = 2.0 * a * zeta**2 / omega**2

    def law(obs: NDArray[np.float64], c: BrakingController = ctrl, u: Any = None) -> Any:
        return c.action(obs.reshape(1, -1), EpisodeState(arm, J), u)[0]

    def coupled(pd: NDArray[np.float64], m12: float) -> NDArray[np.float64]:
        # q2's effort gets M12 u1 / J1, q1's effort gets q2's (each within the range).
        out = pd + [0.0, m12 * np.clip(pd[0], -scale[0], scale[0]) / J[0, 0], 0.0]
        out[0] += np.clip(out[1], -scale[1], scale[1])
        return np.clip(out / scale, -1.0, 1.0)

    # q1 - q2 = pi/2: M12 = 0, so q2 and q3 are each on their own (q1 still takes up q2's
    # effort, the reaction of M_c12 on link 1).
    q = [np.pi / 2, 0.0, 0.05]
    assert dynamics.mass_matrix(ArmParams(), q)[0, 1] == pytest.approx(0.0, abs=1e-17)
    np.testing.assert_array_equal(law(_observation(q, [0, 0, 0], [0, 0, 0])), 0.0)
    # Inside e_l: the PD law kp = J omega², kd = 2 zeta J omega.
    e, de = 0.05 * e_l, np.array([-0.002, 0.003, -0.001])
    pd = -J[0] * omega**2 * e - 2.0 * zeta * J[0] * omega * de
    assert np.all(np.abs(pd) < 0.5 * scale)  # no clipping in this check
    np.testing.assert_allclose(law(_observation(q, e, de)), coupled(pd, 0.0), rtol=1e-6)
    # At e_l the two pieces meet with the same slope (C¹): phi(e_l (1 ± h)) ~ e_l (1 ± h).
    # (A smaller deceleration, so that the effort at e_l, 2 fraction zeta² of the range, is
    # inside it.)
    soft = BrakingController(_env(), BrakingLaw(fraction=0.2))
    soft_l = 2.0 * 0.2 * scale / J[0] * zeta**2 / omega**2
    for side in (1.0 - 1e-6, 1.0 + 1e-6):
        y = law(_observation(q, side * soft_l, [0, 0, 0]), soft)
        want = -J[0] * omega**2 * side * soft_l / scale
        np.testing.assert_allclose(y[1:], want[1:], rtol=1e-5)  # float32 output: ~1e-7
    # Far away the effort vanishes on the braking parabola, shifted by omega e_l / (2 zeta):
    # de = -sign(e) (sqrt(2 a |e|) - omega e_l / (2 zeta)); faster than it, the law brakes.
    far = 40.0 * e_l
    on_curve = -(np.sqrt(2.0 * a * far) - omega * e_l / (2.0 * zeta))
    np.testing.assert_allclose(law(_observation(q, far, on_curve))[1:], 0.0, atol=1e-6)
    faster = law(_observation(q, far, 1.2 * on_curve))
    assert np.all(faster[1:] > 0.0)  # braking: opposite to the motion
    # A modulation u scales omega and zeta by 10^(decades u).
    u = np.array([[0.3, -1.0, 0.5, -0.5, 0.2, 0.0]])
    scaled = BrakingController(
        _env(), BrakingLaw(omega=omega * 10 ** (0.5 * u[0, :3]), zeta=zeta * 10 ** (0.5 * u[0, 3:]))
    )
    obs = _observation(q, 0.3 * e_l, de)
    np.testing.assert_array_equal(law(obs, ctrl, u), law(obs, scaled))
    # With M12 != 0: the coupling as the docstring gives it.
    q = [0.4, 0.1, 0.05]
    m12 = dynamics.mass_matrix(ArmParams(), q)[0, 1]
    assert m12 > 0.005
    np.testing.assert_allclose(law(_observation(q, e, de)), coupled(pd, m12), rtol=1e-6)
    # The inertias: the largest of M's diagonal between the configuration and its target, as
    # the bang-bang bound finds them on its grid (the largest |q3| is at a corner).
    obs = _observation([0.3, -0.6, 0.02], [0.5, -0.4, -0.09], [0, 0, 0])
    for i_c3 in (0.0, 0.1):
        bound = bang_bang_bound(i_c3, (0.3, -0.6, 0.02), (-0.2, -0.2, 0.11), grid=5)
        got = braking_inertia(obs, ArmParams(I_C3=i_c3))[0]
        np.testing.assert_allclose(got, bound.inertia, rtol=1e-12)


def test_the_gain_schedule_follows_the_inertia_of_link_2() -> None:
    env = make_vec("PrismaticArm-RandomIC3-v0", 2, **LAW_KWARGS)
    obs, _ = env.reset(seed=[0, 1], options={"I_C3": np.array([0.0, 0.15])})
    ctrl = ScheduledController(env, GainSchedule(lighter=0.0))
    w = ctrl.predict(obs)[1].values
    ref = GainSchedule().offset
    # kp2 and kd2 times J2 / J2_ref, the others as on the reference arm.
    ratio = 10.0 ** (1.5 * (w - np.asarray(ref)))
    j2 = q2_inertia(np.stack([ArmParams(I_C3=v).packed() for v in (0.0, 0.15)]))
    np.testing.assert_allclose(ratio[:, [1, 4]].T, [j2 / Q2_INERTIA_REF] * 2, rtol=1e-14)
    np.testing.assert_array_equal(ratio[:, [0, 2, 3, 5]], 1.0)
    # lighter: kp1 and kd1 follow J2 only where link 2 is lighter than the reference.
    both_state = ScheduledController(env, SCHEDULED2).predict(obs)[1]
    both = both_state.values
    ratio = 10.0 ** (1.5 * (both - np.asarray(ref)))
    np.testing.assert_allclose(ratio[0, [0, 3]], [j2[0] / Q2_INERTIA_REF] * 2, rtol=1e-14)
    np.testing.assert_allclose(ratio[1, [0, 3]], [1.0, 1.0], rtol=1e-14)
    # The action: -kp e - kd de over the residual's range.
    o = _observation([0.3, 0.2, 0.05], [0.01, -0.02, 0.003], [0.1, 0.2, -0.01])
    kp = np.asarray(KP_REF) * 10 ** (1.5 * both[1, :3])
    kd = np.asarray(KD_REF) * 10 ** (1.5 * both[1, 3:])
    want = np.clip((-kp * o[8:] - kd * o[5:8]) / ctrl.effort_scale, -1.0, 1.0)
    one = EpisodeState(both_state.params[1:], both[1:])
    np.testing.assert_allclose(ctrl.action(o[None], one), [want], rtol=1e-6)
    # On a heavier link 1 and slider, the q1 and q3 gains follow M11 and M33.
    heavy = ArmParams(m1=2.0, m3=0.4)
    w_heavy = ctrl.episode_state(o[None], heavy).values[0]
    w_paper = ctrl.episode_state(o[None], ArmParams()).values[0]
    m = dynamics.mass_matrix(heavy, [0, 0, 0])
    m_ref = dynamics.mass_matrix(ArmParams(), [0, 0, 0])
    gain = 10.0 ** (1.5 * (w_heavy - w_paper))
    np.testing.assert_allclose(gain[[0, 3]], m[0, 0] / m_ref[0, 0], rtol=1e-14)
    np.testing.assert_allclose(gain[[2, 5]], 2.0, rtol=1e-14)


def test_the_laws_refuse_what_breaks_their_assumptions_naming_it() -> None:
    with pytest.raises(ValueError, match="action_mode='residual'"):
        BrakingController(gym.make("PrismaticArm-v0"))
    with pytest.raises(ValueError, match="compensates gravity exactly"):
        ScheduledController(_env(controller="paper"))
    ScheduledController(_env(controller="paper", kinematics="paper"))  # its gravity is exact there
    with pytest.raises(TypeError, match="PrismaticArmEnv"):
        BrakingController(object())
    for kwargs, name in (
        ({"omega": 0.0}, "omega"),
        ({"omega": [40.0, 45.0, 101.0]}, "q3"),  # unstable when sampled, with zeta 1.4
        ({"omega": [40.0, 45.0, math.inf]}, "omega"),
        ({"zeta": [1.0, -1.0, 1.0]}, "zeta"),
        ({"fraction": 1.2}, "fraction"),
        ({"fraction": "a"}, "fraction"),
        ({"decades": -0.1}, "decades"),
    ):
        with pytest.raises(ValueError, match=name):
            BrakingLaw(**kwargs)
    with pytest.raises(ValueError, match="lighter"):
        GainSchedule(lighter=[0.0] * 5)
    with pytest.raises(ValueError, match="law must be a BrakingLaw"):
        BrakingController(_env(), law={"omega": 1.0})  # type: ignore[arg-type]


def test_predict_keeps_each_episode_s_inertias_until_it_starts_again() -> None:
    env = make_vec("PrismaticArm-RandomIC3-v0", 3, **LAW_KWARGS)
    ctrl = BrakingController(env)
    obs, info = env.reset(seed=[5, 6, 7])
    action, state = ctrl.predict(obs, None, np.ones(3, dtype=bool))
    arms = [ArmParams(I_C3=float(v)) for v in info["I_C3"]]
    packed = np.stack([a.packed() for a in arms])
    np.testing.assert_array_equal(state.params, packed)
    np.testing.assert_array_equal(state.values, braking_inertia(obs, packed))
    assert action.shape == (3, 3) and action.dtype == np.float32
    obs2, *_ = env.step(action)
    again, same = ctrl.predict(obs2, state, np.zeros(3, dtype=bool))
    assert same is state  # kept: the episodes' own, from their first observation
    np.testing.assert_array_equal(again, ctrl.action(obs2, state))
    single = BrakingController(_env())
    one, s1 = single.predict(obs[0])
    assert one.shape == (3,) and s1.values.shape == (1, 3)
    with pytest.raises(ValueError, match="shape"):
        ctrl.predict(np.zeros((3, 10)))


def recorded_rows(name: str) -> dict[tuple[str, str], dict[str, str]]:
    """The recorded test rows of ``agents/results/<name>`` by (env_id, seed): its per-episode
    file (``eval_test.csv``, or gzipped), joined with the episodes' shared columns
    (``agents/results/episodes.csv``) where those are kept apart."""
    base = ROOT / "agents" / "results"
    out: dict[tuple[str, str], dict[str, str]] = {}
    for path in (base / name / "eval_test.csv", base / name / "eval_test.csv.gz"):
        if path.exists():
            with (gzip.open if path.suffix == ".gz" else open)(path, "rt", encoding="utf-8") as f:
                out = {(r["env_id"], r["seed"]): r for r in csv.DictReader(f)}
            break
    shared = base / "episodes.csv"
    if out and shared.exists():
        with shared.open(encoding="utf-8") as f:
            for r in csv.DictReader(f):
                if (r["env_id"], r["seed"]) in out:
                    out[r["env_id"], r["seed"]] = {**r, **out[r["env_id"], r["seed"]]}
    return out


def test_the_committed_law_s_test_rows_come_back_bit_for_bit() -> None:
    # The first 8 test episodes of one id (sub-envs are independent: the same rows as in the
    # run of all 100), every recorded field of agents/results/law-braking.
    recorded = recorded_rows("law-braking")
    assert recorded, "the braking law's recorded test rows are missing"
    env_id, n = protocol.EVAL_IDS[3], 8
    got = protocol.evaluate_ids(
        lambda env: BrakingController(env), "test", n, LAW_KWARGS, ids=(env_id,), name="law-braking"
    )[env_id]
    for pair in got:
        row = {"policy": "law-braking", "split": "test", **pair.row()}
        want = recorded[env_id, str(row["seed"])]
        assert {"settling_time_q1", "overshoot_q3", "final_error_q2", "return_"} <= set(want)
        assert {k: str(row[k]) for k in want} == want


# ---- Any arm through make ----

#: A value each float field of ArmParams refuses (below its range), by field.
_BAD = {"L1": 0.0, "L2": -0.1, "m1": 0.0, "m2": -1.0, "m3": 0.0, "I_C1": -0.01, "I_C2": -1.0,
        "I_C3": -0.1, "mu": -0.5, "mu_s": -0.1, "g": -9.8, "bearing_length": 0.0}  # fmt: skip


def test_every_arm_parameter_is_a_make_keyword_validated_as_armparams_does() -> None:
    from prismatic_arm.settings import SETTINGS_NAMES

    fields = [f.name for f in dataclasses.fields(ArmParams)]
    assert set(fields) <= set(SETTINGS_NAMES)
    env = gym.make("PrismaticArm-IC3-0.10-v0", m3=0.3, L1=0.12)
    assert env.unwrapped.params == ArmParams(I_C3=0.1, m3=0.3, L1=0.12)
    venv = make_vec("PrismaticArm-IC3-0.10-v0", 2, m3=0.3, L1=0.12)
    assert venv.get_attr("params") == (ArmParams(I_C3=0.1, m3=0.3, L1=0.12),) * 2
    for name, bad in _BAD.items():
        with pytest.raises(ValueError, match=f"^{name} must") as caught:
            ArmParams(**{name: bad})
        with pytest.raises(ValueError, match=f"^{name} must") as made:
            gym.make("PrismaticArm-IC3-0.10-v0", **{name: bad})
        assert str(made.value) == str(caught.value)  # the same rule, the same words
        with pytest.raises(ValueError, match=f"^{name} must"):
            make_vec("PrismaticArm-v0", 2, **{name: bad})
    with pytest.raises(ValueError, match="q3_min must be < q3_max"):
        gym.make("PrismaticArm-v0", q3_min=0.2)
    with pytest.raises(ValueError, match="mu_s must be >= mu"):
        gym.make("PrismaticArm-v0", mu=0.6, mu_s=0.5)
    # Ranges: each end checked as the number is, low <= high, mu_s >= mu for every draw.
    for kwargs, message in (
        ({"m3": (0.3, 0.2)}, "m3 range must have low <= high"),
        ({"m3": (0.0, 0.2)}, "m3 must"),
        ({"mu": (0.3, 0.6), "mu_s": 0.5}, "mu_s's low end 0.5 is below mu's high end 0.6"),
        ({"mu": (0.3, 0.4)}, "give mu_s"),
        ({"mu": 0.0, "mu_s": (0.0, 0.4)}, "a drawn mu_s must be > 0"),
        ({"m3": (0.1, 0.2, 0.3)}, "a number or a (low, high) pair"),
    ):
        with pytest.raises(ValueError, match=re.escape(message)):
            gym.make("PrismaticArm-v0", **kwargs)
    with pytest.raises(TypeError):  # not a keyword of the env: Python's own error
        gym.make("PrismaticArm-v0", m4=1.0)


def test_the_random_arm_id_draws_each_arm_within_its_ranges_reproducibly() -> None:
    from prismatic_arm.variants import RANDOM_ARM_RANGES

    env_id, seeds = "PrismaticArm-RandomArm-v0", list(range(40))
    env, same = gym.make(env_id), gym.make(env_id)
    venv = make_vec(env_id, len(seeds))
    obs, info = venv.reset(seed=seeds)
    arms = venv.get_attr("params")
    twin = gym.make("PrismaticArm-RandomIC3-v0")
    drawn = []
    for i, seed in enumerate(seeds):
        o, inf = env.reset(seed=seed)
        arm = env.unwrapped.params
        assert same.reset(seed=seed)[1]["I_C3"] == inf["I_C3"] and same.unwrapped.params == arm
        assert arm == arms[i] and (o == obs[i]).all()  # the vector env's sub-env i, bit for bit
        # I_C3, start and target as the RandomIC3 id draws them; then the rest of the arm.
        o2, inf2 = twin.reset(seed=seed)
        assert (o2 == o).all() and inf2["I_C3"] == inf["I_C3"] == arm.I_C3
        drawn.append([getattr(arm, n) for n in RANDOM_ARM_RANGES])
        fixed = dataclasses.replace(arm, **{n: getattr(ArmParams(), n) for n in RANDOM_ARM_RANGES})
        assert fixed == ArmParams()  # nothing else differs from the paper's arm
    values = np.array(drawn)
    for j, (lo, hi) in enumerate(RANDOM_ARM_RANGES.values()):
        assert np.all((lo <= values[:, j]) & (values[:, j] <= hi))
        assert np.ptp(values[:, j]) > 0.5 * (hi - lo)  # drawn, not fixed: 40 uniform draws
    # An episode's steps run on its own arm: the sub-envs equal the single envs step by step.
    rng = np.random.default_rng(0)
    kw = {"action_mode": "residual"}
    env, venv = gym.make(env_id, **kw), make_vec(env_id, 3, **kw)
    vobs, _ = venv.reset(seed=[7, 8, 9])
    singles = [gym.make(env_id, **kw) for _ in range(3)]
    for k, s in enumerate(singles):
        assert (s.reset(seed=7 + k)[0] == vobs[k]).all()
    for _ in range(30):
        a = rng.uniform(-0.05, 0.05, (3, 3)).astype(np.float32)
        vobs, _, vterm, *_ = venv.step(a)
        assert not vterm.any()
        for k, s in enumerate(singles):
            assert (s.step(a[k])[0] == vobs[k]).all()


def test_braking_settles_on_a_custom_arm_made_through_make_keywords() -> None:
    # A heavier slider on a longer link 1: the law's inertias are the arm's own. Measured: 100
    # of the 100 test episodes of IC3-0.10 settle (success), 99 meet the target's criteria.
    from prismatic_arm.controllers import LAW_ENV_KWARGS

    kw = {**LAW_ENV_KWARGS, "m3": 0.3, "L1": 0.12}
    res = protocol.run_split(
        lambda env: BrakingController(env), protocol.EVAL_IDS[2], "test", env_kwargs=kw,
        bounds=False,
    )  # fmt: skip
    assert len(res.episodes) == protocol.N_EPISODES
    share = np.mean([e.success for e in res.episodes])
    assert share >= 0.95, share


@pytest.mark.parametrize(
    "arm",
    [
        {"kinematics": "paper"},
        {"friction": "bearing"},
        {"friction": "none"},
        {"m3": 1.0},
        {"L1": 0.2, "L2": 0.15},
        {"I_C3": 0.5},
        {"m1": 3.0, "m2": 3.0},
    ],
)
def test_both_laws_settle_on_other_arms(arm: dict[str, Any]) -> None:
    # Measured over the first 50 validation episodes of IC3-0.10 on each of these arms: both
    # laws settle in all of them (braking: median 0.69 to 1.39 s; scheduled: 1.38 to 2.85 s).
    from prismatic_arm.controllers import LAW_ENV_KWARGS

    for make in (BrakingController, ScheduledController):
        res = protocol.run_split(
            lambda env, make=make: make(env), protocol.EVAL_IDS[2], "validation", 10,
            {**LAW_ENV_KWARGS, **arm}, bounds=False,
        )  # fmt: skip
        assert all(e.success for e in res.episodes), (make.__name__, arm)
