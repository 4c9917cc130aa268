"""PrismaticArmVectorEnv: equality with the single env, seeding, autoreset, Gymnasium checks.

The reference for every sub-env is the single env made by ``gymnasium.make`` (default wrappers),
driven by Gymnasium's own ``SyncVectorEnv`` in the same autoreset mode: it defines what a vector
env of this env must return, and the native one must return it bit for bit.
"""

from __future__ import annotations

import copy
import math
import pickle
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import env_checker
from gymnasium.utils.passive_env_checker import data_shares_objects
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import prismatic_arm
from prismatic_arm import dynamics, task
from prismatic_arm.env import INFO_KEYS, EpisodeMetrics, PrismaticArmEnv
from prismatic_arm.params import P_IC3
from prismatic_arm.scenario import PAPER_START, PAPER_TARGET
from prismatic_arm.settings import SETTING_VIEWS
from prismatic_arm.variants import MAX_EPISODE_STEPS, PAPER_MANOEUVRE
from prismatic_arm.vector import DRAW_BLOCK, STATUS_CODES, PrismaticArmVectorEnv, make_vec

IDS = prismatic_arm.VARIANT_IDS
METRICS = ("overshoot", "settling_time", "return", "length")


def _sync(vid: str, n: int, mode: str, **kwargs: Any) -> SyncVectorEnv:
    steps = kwargs.pop("max_episode_steps", None)
    return SyncVectorEnv(
        [
            lambda: EpisodeMetrics(gym.make(vid, max_episode_steps=steps, **kwargs))
            for _ in range(n)
        ],
        autoreset_mode=AutoresetMode(
            {"next_step": "NextStep", "same_step": "SameStep", "disabled": "Disabled"}[mode]
        ),
    )


def _check_step_infos(mine: dict[str, Any], ref: dict[str, Any]) -> None:
    """The native infos hold what SyncVectorEnv's hold: the same keys, masks, dtypes, and the
    same values where the masks say so."""
    assert {
        k for k in ref if k not in ("final_obs", "_final_obs", "final_info", "_final_info")
    } == {k for k in mine if k not in ("final_obs", "_final_obs", "final_info", "_final_info")}
    for key in INFO_KEYS:
        if f"_{key}" not in ref:
            assert f"_{key}" not in mine or not mine[f"_{key}"].any(), key
            continue
        mask = ref[f"_{key}"]
        np.testing.assert_array_equal(mine[f"_{key}"], mask, err_msg=key)
        assert mine[key].dtype == ref[key].dtype, key
        np.testing.assert_array_equal(mine[key][mask], ref[key][mask], err_msg=key)
    if "_episode_metrics" in ref:
        mask = ref["_episode_metrics"]
        np.testing.assert_array_equal(mine["_episode_metrics"], mask)
        for m in METRICS:
            np.testing.assert_array_equal(
                mine["episode_metrics"][m][mask], ref["episode_metrics"][m][mask], err_msg=m
            )
            assert mine["episode_metrics"][m].dtype == ref["episode_metrics"][m].dtype, m


def _compare_with_sync(
    vid: str, n: int, mode: str, steps: int, seed: int, actions: np.ndarray, **kwargs: Any
) -> int:
    """Step the native env and SyncVectorEnv side by side; return the number of episode ends."""
    mine = make_vec(vid, n, autoreset_mode=mode, **kwargs)
    ref = _sync(vid, n, mode, **kwargs)
    o1, i1 = mine.reset(seed=seed)
    o2, i2 = ref.reset(seed=seed)
    np.testing.assert_array_equal(o1, o2)
    _check_step_infos(i1, i2)
    ends = 0
    for k in range(steps):
        a = actions[k % len(actions)]
        s1 = mine.step(a)
        s2 = ref.step(a)
        for x, y in zip(s1[:4], s2[:4], strict=True):
            np.testing.assert_array_equal(x, y, err_msg=f"step {k}")
        _check_step_infos(s1[4], s2[4])
        if mode == "same_step" and "_final_obs" in s2[4]:
            mask = s2[4]["_final_obs"]
            np.testing.assert_array_equal(s1[4]["_final_obs"], mask)
            np.testing.assert_array_equal(
                s1[4]["final_obs"][mask], np.stack(s2[4]["final_obs"][mask])
            )
            _check_step_infos(s1[4]["final_info"], s2[4]["final_info"])
        ends += int(np.sum(s1[2] | s1[3]))
    return ends


def _identical(a: Any, b: Any) -> bool:
    """Bitwise equality of nested step data (NaN equals NaN: p is NaN where undefined)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_identical(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_identical(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    return bool(a == b)


# ---- Equality with the single env ----


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_n1_equals_the_single_env_over_a_full_episode_and_its_reset(mode: str) -> None:
    # The residual baseline runs the whole horizon (MAX_EPISODE_STEPS) from a drawn start to a
    # drawn target and is truncated, then resets (drawing the next start and target).
    zero = np.zeros((1, 1, 3), dtype=np.float32)
    ends = _compare_with_sync(
        "PrismaticArm-IC3-0.15-v0", 1, mode, MAX_EPISODE_STEPS + 10, 0, zero, action_mode="residual"
    )
    assert ends == 1


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
@pytest.mark.parametrize("vid", IDS)
def test_every_sub_env_equals_the_single_env_seeded_seed_plus_i(vid: str, mode: str) -> None:
    # Random efforts end episodes (out of travel) every few steps: many autoresets, random
    # starts and targets drawn per sub-env, stick/slip events.
    actions = np.random.default_rng(1).uniform(-1, 1, (97, 3, 3)).astype(np.float32)
    ends = _compare_with_sync(
        vid, 3, mode, 300, 7, actions, start="random", target="random", max_episode_steps=40
    )
    assert ends > 20


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
@pytest.mark.parametrize(
    ("vid", "kwargs", "scale"),
    [
        ("PrismaticArm-v0", dict(PAPER_MANOEUVRE), 1.0),  # no draws: an empty block of uniforms
        ("PrismaticArm-RandomIC3-v0", {}, 0.1),
        ("PrismaticArm-IC3-0.15-v0", {"action_mode": "residual", "n_substeps": 3}, 0.3),
        ("PrismaticArm-IC3-0.05-v0", {"kinematics": "paper", "friction": "paper"}, 1.0),
    ],
)
def test_blocks_of_rows_equal_the_single_envs(
    vid: str, kwargs: dict[str, Any], scale: float, mode: str
) -> None:
    # 100 rows: one full block of the vectorized speculative step and one of 36 rows (padded),
    # both at least MIN_BLOCK_ROWS; rows with events inside a period take the scalar path.
    from prismatic_arm.engine import MIN_BLOCK_ROWS

    assert 100 - 64 >= MIN_BLOCK_ROWS
    actions = scale * np.random.default_rng(2).uniform(-1, 1, (31, 100, 3)).astype(np.float32)
    ends = _compare_with_sync(vid, 100, mode, 60, 3, actions, max_episode_steps=30, **kwargs)
    assert ends > 100


def test_kinematics_friction_and_controller_kwargs_reach_every_row() -> None:
    actions = np.random.default_rng(2).uniform(-0.3, 0.3, (50, 2, 3)).astype(np.float32)
    for kwargs in (
        {"kinematics": "paper", "friction": "paper", "controller": "paper"},
        {"friction": "none", "n_substeps": 3, "effort_limits": (2.0, 1.0, 3.0)},
        {"gains": {"c1": 0.2, "c2": 0.3, "c3": 0.1, "c4": 0.1, "c5": 2.0, "c6": 1.5}},
    ):
        _compare_with_sync(
            "PrismaticArm-IC3-0.05-v0", 2, "next_step", 120, 3, actions,
            action_mode="residual", residual_scale=0.5, alive_bonus=2.0, **kwargs,
        )  # fmt: skip


# ---- Seeding ----


def _run(env: PrismaticArmVectorEnv, seed: int, actions: np.ndarray) -> list[Any]:
    out: list[Any] = [env.reset(seed=seed)]
    out += [env.step(a) for a in actions]
    return out


def test_seeded_runs_are_reproducible_and_seeds_differ() -> None:
    kwargs = {"I_C3": (0.0, 0.15), "start": "random", "target": "random", "max_episode_steps": 30}
    actions = np.random.default_rng(0).uniform(-1, 1, (200, 4, 3)).astype(np.float32)
    a = _run(PrismaticArmVectorEnv(4, **kwargs), 5, actions)  # type: ignore[arg-type]
    b = _run(PrismaticArmVectorEnv(4, **kwargs), 5, actions)  # type: ignore[arg-type]
    assert _identical(a, b)
    c = _run(PrismaticArmVectorEnv(4, **kwargs), 6, actions)  # type: ignore[arg-type]
    # Seed 6 gives sub-env i what seed 5 gave sub-env i + 1.
    np.testing.assert_array_equal(c[0][0][:3], a[0][0][1:])
    assert not np.array_equal(c[0][0][3], a[0][0][3])


def test_reset_without_seed_continues_each_generator_like_the_single_env() -> None:
    kwargs = {"I_C3": (0.0, 0.15), "start": "random", "target": "random"}
    venv = PrismaticArmVectorEnv(2, **kwargs)  # type: ignore[arg-type]
    singles = [PrismaticArmEnv(**kwargs) for _ in range(2)]  # type: ignore[arg-type]
    venv.reset(seed=[3, 11])
    for s, seed in zip(singles, (3, 11), strict=True):
        s.reset(seed=seed)
    for _ in range(40):  # 40 resets: past the block of pre-drawn uniforms
        obs, info = venv.reset()
        for i, s in enumerate(singles):
            o, inf = s.reset()
            np.testing.assert_array_equal(obs[i], o)
            assert info["I_C3"][i] == inf["I_C3"]
            np.testing.assert_array_equal(info["target"][i], inf["target"])


def test_seed_list_and_invalid_seeds() -> None:
    venv = PrismaticArmVectorEnv(2, start="random")
    obs, _ = venv.reset(seed=[4, 9])
    o4, _ = PrismaticArmEnv(start="random").reset(seed=4)
    o9, _ = PrismaticArmEnv(start="random").reset(seed=9)
    np.testing.assert_array_equal(obs, np.stack([o4, o9]))
    for bad in ([1], [1, 2, 3], "abc", 1.5, [1.5, 2]):
        with pytest.raises(ValueError, match="seed"):
            venv.reset(seed=bad)  # type: ignore[arg-type]


# ---- Autoreset, step counting, truncation ----


def _next_reset_obs(n: int, seed: int, **kwargs: Any) -> np.ndarray:
    """The observations of the second reset of single envs first reset with seed + i."""
    singles = [PrismaticArmEnv(**kwargs) for _ in range(n)]
    for i, s in enumerate(singles):
        s.reset(seed=seed + i)
    return np.stack([s.reset()[0] for s in singles])


def test_next_step_autoreset_returns_the_reset_step_after_the_end() -> None:
    venv = PrismaticArmVectorEnv(2, max_episode_steps=3, action_mode="residual")
    obs0, _ = venv.reset(seed=0)
    # The autoreset draws the next start and target from each sub-env's generator.
    obs1 = _next_reset_obs(2, 0, action_mode="residual")
    assert not np.array_equal(obs1, obs0)
    zero = np.zeros((2, 3))
    for k in range(1, 4):
        obs, reward, term, trunc, info = venv.step(zero)
        assert not term.any() and trunc.all() == (k == 3)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    np.testing.assert_array_equal(info["episode_metrics"]["length"], [3, 3])
    assert info["_episode_metrics"].all()
    obs, reward, term, trunc, info = venv.step(np.full((2, 3), math.nan))  # actions ignored
    np.testing.assert_array_equal(obs, obs1)
    np.testing.assert_array_equal(reward, [0.0, 0.0])
    assert not term.any() and not trunc.any()
    # The reset step: every key, with the reset's values (no kernel outputs yet, status ok).
    assert all(info[f"_{key}"].all() for key in INFO_KEYS) and "episode_metrics" not in info
    np.testing.assert_array_equal(info["N"], [0.0, 0.0])
    assert not info["p_defined"].any() and (info["status"] == 0).all()
    obs, reward, term, trunc, info = venv.step(zero)
    assert info["_N"].all() and info["p_defined"].all() and reward.min() > 0.0


def test_same_step_autoreset_returns_the_reset_observation_and_the_final_one() -> None:
    kw = {"max_episode_steps": 3, "action_mode": "residual"}
    same = PrismaticArmVectorEnv(2, autoreset_mode="same_step", **kw)  # type: ignore[arg-type]
    nxt = PrismaticArmVectorEnv(2, **kw)  # type: ignore[arg-type]
    assert same.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    obs0, _ = same.reset(seed=0)
    nxt.reset(seed=0)
    # The autoreset draws the next start and target from each sub-env's generator.
    obs1 = _next_reset_obs(2, 0, action_mode="residual")
    assert not np.array_equal(obs1, obs0)
    zero = np.zeros((2, 3))
    for _ in range(3):
        obs_s, r_s, term_s, trunc_s, info_s = same.step(zero)
        obs_n, r_n, term_n, trunc_n, info_n = nxt.step(zero)
        np.testing.assert_array_equal(r_s, r_n)
    assert trunc_s.all() and trunc_n.all()
    np.testing.assert_array_equal(obs_s, obs1)
    np.testing.assert_array_equal(info_s["final_obs"], obs_n)
    assert info_s["_final_obs"].all() and info_s["_N"].all() and info_s["_I_C3"].all()
    np.testing.assert_array_equal(info_s["N"], [0.0, 0.0])  # the reset's, as the obs is
    final = info_s["final_info"]
    np.testing.assert_array_equal(final["N"], info_n["N"])
    np.testing.assert_array_equal(final["errors"], info_n["errors"])
    np.testing.assert_array_equal(
        final["episode_metrics"]["return"], info_n["episode_metrics"]["return"]
    )
    # The next step is an ordinary first step of the new episode.
    obs_s, r_s, *_ = same.step(zero)
    assert r_s.min() > 0.0


def test_termination_ends_a_row_alone_and_truncation_counts_steps_per_row() -> None:
    venv = PrismaticArmVectorEnv(2, max_episode_steps=50, action_mode="residual")
    venv.reset(seed=0)
    # Row 0 drives the slider off its rod; row 1 runs the baseline.
    push = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    k = 0
    while k < 50:
        k += 1
        _, _, term, trunc, info = venv.step(push)
        if term[0]:
            break
    assert term[0] and not term[1] and not trunc.any()
    assert STATUS_CODES[int(info["status"][0])] == "out_of_travel"
    assert info["_episode_metrics"].tolist() == [True, False]
    assert info["episode_metrics"]["length"][0] == k
    venv.step(push)  # row 0 resets, row 1 steps on
    for _ in range(50 - k - 1):
        _, _, term, trunc, _ = venv.step(np.zeros((2, 3)))
    assert trunc.tolist() == [False, True]


# ---- Gymnasium conformance ----


def test_gymnasium_checks_pass() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for n in (1, 3):
            venv = PrismaticArmVectorEnv(n, I_C3=(0.0, 0.1), start="random", target="random")
            env_checker.check_reset_seed_determinism(venv)
            env_checker.check_reset_options(venv)
            env_checker.check_reset_return_type(venv)
            env_checker.check_reset_return_info_deprecation(venv)
        env_checker.check_returned_data_not_reused(PrismaticArmVectorEnv(1))


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_spaces_dtypes_and_fresh_arrays(mode: str) -> None:
    venv = PrismaticArmVectorEnv(4, autoreset_mode=mode, max_episode_steps=5)
    assert venv.single_observation_space == PrismaticArmEnv().observation_space
    assert venv.single_action_space == PrismaticArmEnv().action_space
    assert venv.observation_space.shape == (4, 11) and venv.action_space.shape == (4, 3)
    previous = venv.reset(seed=0)
    venv.action_space.seed(0)
    for _ in range(12):
        out = venv.step(venv.action_space.sample())
        obs, reward, term, trunc, info = out
        assert venv.observation_space.contains(obs) and obs.dtype == np.float32
        assert reward.dtype == np.float64 and reward.shape == (4,)
        assert term.dtype == np.bool_ and trunc.dtype == np.bool_
        assert not data_shares_objects((previous[0], previous[-1]), (obs, info))
        previous = out


def test_invalid_actions_raise_and_change_nothing() -> None:
    venv = PrismaticArmVectorEnv(3)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((3, 3)))
    venv.reset(seed=0)
    venv.step(np.zeros((3, 3)))
    before = (venv.states, venv.engine.arm.S.copy())
    for bad in (np.zeros((3,)), np.zeros((2, 3)), np.zeros((3, 4)), np.zeros((1, 3, 3))):
        with pytest.raises(ValueError, match="shape"):
            venv.step(bad)
    a = np.zeros((3, 3))
    a[1, 2] = math.inf
    with pytest.raises(ValueError, match=r"actions\[1\]"):
        venv.step(a)
    np.testing.assert_array_equal(venv.states, before[0])
    np.testing.assert_array_equal(venv.engine.arm.S, before[1])
    a[1, 2] = 1e300  # finite: clipped like 1.0
    b = copy.deepcopy(venv)
    o1 = venv.step(a)
    a[1, 2] = 1.0
    o2 = b.step(a)
    assert _identical(o1, o2)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"I_C3": -0.1}, "I_C3"),
        ({"I_C3": (0.2, 0.1)}, "I_C3"),
        ({"kinematics": "spline"}, "kinematics"),
        ({"friction": "viscous"}, "friction"),
        ({"action_mode": "torque"}, "action_mode"),
        ({"controller": "lqr"}, "controller"),
        ({"effort_limits": (1.0, 0.0, 1.0)}, "effort_limits"),
        ({"residual_scale": 0.0}, "residual_scale"),
        ({"n_substeps": 0}, "n_substeps"),
        ({"start": "anywhere"}, "start"),
        ({"target": "moon"}, "target"),
        ({"alive_bonus": -1.0}, "alive_bonus"),
        ({"gains": "high"}, "gains"),
        ({"render_mode": "human"}, "render_mode"),
        ({"num_envs": 0}, "num_envs"),
        ({"autoreset_mode": "never"}, "autoreset_mode"),
        ({"max_episode_steps": 0}, "max_episode_steps"),
        ({"num_threads": 0}, "num_threads"),
        ({"num_threads": 10_000}, "num_threads"),
    ],
)
def test_invalid_kwargs_raise_naming_the_parameter(kwargs: dict, name: str) -> None:
    kwargs = {"num_envs": 2, **kwargs}
    with pytest.raises(ValueError, match=name):
        PrismaticArmVectorEnv(**kwargs)
    if name in ("num_envs", "autoreset_mode", "max_episode_steps", "num_threads", "render_mode"):
        return
    kwargs.pop("num_envs")
    with pytest.raises(ValueError, match=name):  # the single env says the same
        PrismaticArmEnv(**kwargs)


def test_unknown_kwarg_is_a_type_error() -> None:
    with pytest.raises(TypeError):
        PrismaticArmVectorEnv(2, speed=3.0)


# ---- Reset options ----


def test_reset_options_for_all_rows_and_per_row_match_the_single_env() -> None:
    x0 = np.array([0.3, -0.2, 0.05, 0.1, 0.0, -0.02])
    tgt = np.array([0.5, 0.4, 0.07])
    venv = PrismaticArmVectorEnv(2, I_C3=(0.0, 0.15), start="random", target="random")
    single = PrismaticArmEnv(I_C3=(0.0, 0.15), start="random", target="random")
    obs, info = venv.reset(seed=0, options={"state": x0, "I_C3": 0.05})
    o, inf = single.reset(seed=0, options={"state": x0, "I_C3": 0.05})
    np.testing.assert_array_equal(obs[0], o)
    np.testing.assert_array_equal(info["target"][0], inf["target"])  # drawn, as in the single env
    np.testing.assert_array_equal(venv.states, np.stack([x0, x0]))
    assert venv.engine.arm.S[0, task.S_MODE] == -1.0  # sliding downwards (dq3 < 0)
    states = np.stack([x0, np.r_[PAPER_START, 0.0, 0.0, 0.0]])
    obs, info = venv.reset(options={"state": states, "target": tgt, "I_C3": [0.1, 0.0]})
    np.testing.assert_array_equal(venv.states, states)
    np.testing.assert_array_equal(venv.targets, np.stack([tgt, tgt]))
    np.testing.assert_array_equal(info["I_C3"], [0.1, 0.0])
    np.testing.assert_array_equal(venv.engine.arm.S[:, task.S_MODE], [-1.0, 0.0])
    obs = venv.step(np.zeros((2, 3)))[0]
    for i, (state, ic3) in enumerate(((x0, 0.1), (states[1], 0.0))):
        s = PrismaticArmEnv(I_C3=ic3)
        s.reset(options={"state": state, "target": tgt})
        np.testing.assert_array_equal(obs[i], s.step(np.zeros(3))[0])


def test_invalid_reset_options_raise_and_change_nothing() -> None:
    venv = PrismaticArmVectorEnv(2, start="random")
    venv.reset(seed=0)
    venv.step(np.zeros((2, 3)))
    arrays = (venv.engine.arm.S, venv.engine.resets.U, venv.engine.resets.ptr)
    before = (venv.states, *(x.copy() for x in arrays))
    for opts in (
        {"state": np.zeros(5)},
        {"state": np.r_[0.0, 0.0, 0.2, 0.0, 0.0, 0.0]},
        {"state": np.zeros((2, 6)) + [0, 0, 0.3, 0, 0, 0]},
        {"target": (0.0, 0.0, math.nan)},
        {"I_C3": -1.0},
        {"I_C3": [0.1, -1.0]},
        {"speed": 1.0},
    ):
        with pytest.raises(ValueError):
            venv.reset(seed=1, options=opts)
        for x, y in zip(before, (venv.states, *arrays), strict=True):
            np.testing.assert_array_equal(x, y)
    venv.step(np.zeros((2, 3)))


# ---- Threads, copies, rendering, registered ids ----


def test_two_threads_give_bitwise_the_one_thread_result() -> None:
    kwargs = {"start": "random", "target": "random", "max_episode_steps": 25}
    actions = np.random.default_rng(3).uniform(-1, 1, (120, 64, 3)).astype(np.float32)
    one = _run(PrismaticArmVectorEnv(64, **kwargs), 2, actions)  # type: ignore[arg-type]
    two = _run(PrismaticArmVectorEnv(64, num_threads=2, **kwargs), 2, actions)  # type: ignore[arg-type]
    assert _identical(one, two)


def test_one_function_is_compiled_with_one_set_of_options() -> None:
    # numba keys its on-disk cache by the Python function, not by the options it was compiled
    # with: when the threaded step (then parallel=True) and the serial step were one function
    # compiled twice, the threaded step loaded the serial code from the cache and ran on one
    # core. The package's decorator refuses to compile one function with a second set of options.
    from prismatic_arm import _jit

    def f(x: float) -> float:
        return x

    _jit.jit()(f)
    _jit.jit()(f)  # the same options again (a reloaded module) are harmless
    with pytest.raises(RuntimeError, match="already compiled with other options"):
        _jit.jit(parallel=True)(f)


def test_a_threaded_vector_env_pickles_and_its_copy_steps_alike() -> None:
    venv = PrismaticArmVectorEnv(40, num_threads=2, start="random", target="random")
    venv.reset(seed=1)
    actions = np.random.default_rng(8).uniform(-1, 1, (6, 40, 3))
    venv.step(actions[0])  # the threads are started
    clone = pickle.loads(pickle.dumps(venv))
    for a in actions[1:]:
        assert _identical(venv.step(a), clone.step(a))
    venv.close()
    clone.close()


def test_pickle_round_trip_continues_identically() -> None:
    venv = PrismaticArmVectorEnv(3, I_C3=(0.0, 0.15), max_episode_steps=10)
    venv.reset(seed=0)
    actions = np.random.default_rng(4).uniform(-1, 1, (30, 3, 3))
    for a in actions[:5]:
        venv.step(a)
    clone = pickle.loads(pickle.dumps(venv))
    for a in actions[5:]:
        assert _identical(venv.step(a), clone.step(a))


def test_rgb_array_render_gives_one_frame_per_sub_env() -> None:
    venv = PrismaticArmVectorEnv(2, render_mode="rgb_array", start="random")
    assert PrismaticArmVectorEnv(2).render() is None
    venv.reset(seed=0)
    frames = venv.render()
    assert frames is not None and len(frames) == 2
    assert all(f.dtype == np.uint8 and f.shape[2] == 3 for f in frames)
    assert not np.array_equal(frames[0], frames[1])


@pytest.mark.parametrize("vid", IDS)
def test_make_vec_uses_the_registered_kwargs_and_horizon(vid: str) -> None:
    venv = make_vec(vid, 2, max_episode_steps=4, action_mode="residual")
    spec = gym.spec(vid)
    assert venv.spec is not None and venv.spec.id == vid
    assert spec.max_episode_steps == MAX_EPISODE_STEPS
    assert venv.max_episode_steps == 4 and make_vec(vid, 1).max_episode_steps == MAX_EPISODE_STEPS
    assert venv.settings.I_C3_range == (
        tuple(spec.kwargs["I_C3"]) if isinstance(spec.kwargs["I_C3"], tuple) else None
    )
    # The ids draw start and target at every reset unless given the paper's manoeuvre.
    assert venv.settings.start == venv.settings.target == "random"
    paper = make_vec(vid, 1, **PAPER_MANOEUVRE).settings
    assert paper.start == paper.target == "paper"
    venv.reset(seed=0)
    for _ in range(4):
        *_, trunc, _ = venv.step(np.zeros((2, 3)))
    assert trunc.all()
    assert isinstance(make_vec(f"prismatic_arm:{vid}", 1), PrismaticArmVectorEnv)
    with pytest.raises(ValueError, match="prismatic-arm"):
        make_vec("CartPole-v1", 1)


def test_params_report_each_sub_envs_own_i_c3() -> None:
    # RandomIC3: every sub-env draws its I_C3 at every reset; what the env reports is what runs.
    venv = make_vec("PrismaticArm-RandomIC3-v0", 4, bearing_length=0.05)
    assert not hasattr(venv, "params")  # no one value for all sub-envs: none of its own
    _, infos = venv.reset(seed=3)
    for _ in range(2):
        params = venv.get_attr("params")
        P = venv.engine.arm.P
        assert [p.I_C3 for p in params] == infos["I_C3"].tolist() == P[:, P_IC3].tolist()
        assert len({p.I_C3 for p in params}) == 4
        for p, row in zip(params, venv.engine.arm.P, strict=True):
            np.testing.assert_array_equal(p.packed(), row)  # the whole arm, bearing included
        _, infos = venv.reset(seed=4)
    with pytest.raises(AttributeError):
        venv.set_attr("params", params[0])
    with pytest.raises(AttributeError):
        venv.settings = venv.settings  # type: ignore[misc]
    assert venv.get_attr("effort_limits") == ((4.0, 1.5, 5.0),) * 4


def test_memory_accounting() -> None:
    from prismatic_arm import integrate

    paper = PrismaticArmVectorEnv(100, **PAPER_MANOEUVRE)  # draws nothing
    kept = paper.nbytes()["kept"]
    # The step's scratch: a speculative and two locate blocks, and the rows in the latter.
    scratch = 8 * (3 * task.T_ROWS * integrate.LANES + 2 * integrate.LANES)
    assert 8 * (15 + 10 + 6 + task.N_MEM) * 100 + scratch <= kept <= 8 * 50 * 100 + scratch
    # The default draws start and target (3 + 3 uniforms a reset; RandomIC3 one more for I_C3):
    # each sub-env keeps a block of DRAW_BLOCK resets' worth of pre-drawn float64 uniforms.
    for kwargs, draws in (({}, 6), ({"I_C3": (0.0, 0.15)}, 7)):
        drawn = PrismaticArmVectorEnv(100, **kwargs).nbytes()["kept"]  # type: ignore[arg-type]
        assert drawn == kept + 8 * DRAW_BLOCK * draws * 100


def test_initial_observation_is_the_papers() -> None:
    obs, info = PrismaticArmVectorEnv(2, **PAPER_MANOEUVRE).reset(seed=0)
    o, _ = PrismaticArmEnv(**PAPER_MANOEUVRE).reset(seed=0)
    np.testing.assert_array_equal(obs, np.stack([o, o]))
    np.testing.assert_array_equal(info["target"], np.stack([PAPER_TARGET] * 2))
    assert o[4] == np.float32(PAPER_START[2])
    assert dynamics.STATUS_NAMES is STATUS_CODES


@pytest.mark.parametrize("vid", IDS)
def test_gymnasium_make_vec_works_for_every_id_and_agrees(vid: str) -> None:
    # The ids register the native vector env; make_vec's default mode is then that entry point.
    envs = gym.make_vec(vid, num_envs=2)
    assert isinstance(envs.unwrapped, PrismaticArmVectorEnv)
    explicit = gym.make_vec(vid, num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(explicit.unwrapped, PrismaticArmVectorEnv)
    assert explicit.unwrapped.max_episode_steps == gym.spec(vid).max_episode_steps
    mine = make_vec(vid, 2)
    obs, _ = envs.reset(seed=3)
    np.testing.assert_array_equal(obs, mine.reset(seed=3)[0])
    a = np.full((2, 3), 0.3, dtype=np.float32)
    np.testing.assert_array_equal(envs.step(a)[0], mine.step(a)[0])


# ---- Disabled autoreset and partial resets (reset_mask) ----


@pytest.mark.parametrize("vid", ["PrismaticArm-v0", "PrismaticArm-RandomIC3-v0"])
def test_disabled_autoreset_with_reset_mask_equals_syncvectorenv(vid: str) -> None:
    """TorchRL's way of driving a vector env: no autoreset, the ended sub-envs reset by mask."""
    n = 4
    kw: dict[str, Any] = {"max_episode_steps": 30, "start": "random", "target": "random"}
    mine = make_vec(vid, n, autoreset_mode="disabled", **kw)
    ref = _sync(vid, n, "disabled", **kw)
    assert mine.autoreset_mode == ref.autoreset_mode == AutoresetMode.DISABLED
    o1, i1 = mine.reset(seed=3)
    o2, i2 = ref.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    _check_step_infos(i1, i2)
    actions = np.random.default_rng(3).uniform(-1, 1, (200, n, 3)).astype(np.float32)
    ends = 0
    for k, a in enumerate(actions):
        s1, s2 = mine.step(a), ref.step(a)
        for x, y in zip(s1[:4], s2[:4], strict=True):
            np.testing.assert_array_equal(x, y, err_msg=f"step {k}")
        _check_step_infos(s1[4], s2[4])
        done = s1[2] | s1[3]
        if done.any():
            ends += int(done.sum())
            seed = None if k % 2 else 100 + k  # seeds, where given, seed only the masked rows
            r1 = mine.reset(seed=seed, options={"reset_mask": done})
            r2 = ref.reset(seed=seed, options={"reset_mask": done.copy()})
            np.testing.assert_array_equal(r1[0], r2[0], err_msg=f"reset after step {k}")
            _check_step_infos(r1[1], r2[1])
    assert ends > 10


def test_disabled_autoreset_refuses_to_step_a_terminated_sub_env() -> None:
    venv = PrismaticArmVectorEnv(2, autoreset_mode="disabled", action_mode="residual")
    venv.reset(seed=0)
    push = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    for _ in range(200):
        _, _, term, trunc, _ = venv.step(push)
        if term[0]:
            break
    assert term[0] and not trunc.any()
    with pytest.raises(RuntimeError, match=r"reset_mask"):
        venv.step(push)
    obs, info = venv.reset(options={"reset_mask": np.array([True, False])})
    assert info["_N"].tolist() == [True, False]
    # Sub-env 0's own generator goes on: its second reset is the single env's seeded 0.
    single = PrismaticArmEnv(action_mode="residual")
    single.reset(seed=0)
    np.testing.assert_array_equal(obs[0], single.reset()[0])
    venv.step(push)  # both step again


def test_reset_mask_resets_only_those_sub_envs_and_keeps_the_others() -> None:
    venv = PrismaticArmVectorEnv(3, start="random", action_mode="residual")
    venv.reset(seed=0)
    for _ in range(7):
        obs, *_ = venv.step(np.full((3, 3), 0.1))
    states = venv.states
    mask = np.array([False, True, False])
    new_obs, info = venv.reset(seed=50, options={"reset_mask": mask})
    np.testing.assert_array_equal(new_obs[~mask], obs[~mask])  # their observation, bit for bit
    np.testing.assert_array_equal(venv.states[~mask], states[~mask])
    np.testing.assert_array_equal(new_obs[1], PrismaticArmEnv(start="random").reset(seed=51)[0])
    assert all(info[f"_{key}"].tolist() == mask.tolist() for key in INFO_KEYS)
    with_state = venv.reset(options={"reset_mask": mask, "state": [0.2, 0.3, 0.05, 0, 0, 0]})
    np.testing.assert_array_equal(venv.states[1], [0.2, 0.3, 0.05, 0, 0, 0])
    np.testing.assert_array_equal(venv.states[0], states[0])
    assert with_state[0].shape == (3, task.OBS_DIM)
    for bad in (
        [False, True, False],
        np.array([0, 1, 0]),
        np.zeros(3, dtype=bool),
        np.ones(2, dtype=bool),
    ):
        with pytest.raises(ValueError, match="reset_mask"):
            venv.reset(options={"reset_mask": bad})


@pytest.mark.parametrize("options", [[("state", [0.1] * 6)], "state", 3])
def test_vector_reset_options_that_are_not_a_dict_raise_naming_options(options: Any) -> None:
    with pytest.raises(ValueError, match="options"):
        PrismaticArmVectorEnv(2).reset(options=options)


# ---- Attributes of the sub-envs: call, get_attr, set_attr ----


def test_get_attr_and_call_give_what_syncvectorenv_gives() -> None:
    kw: dict[str, Any] = {"start": "random", "target": "random", "render_mode": "rgb_array"}
    mine = make_vec("PrismaticArm-RandomIC3-v0", 3, **kw)
    ref = _sync("PrismaticArm-RandomIC3-v0", 3, "next_step", **kw)
    mine.reset(seed=8)
    ref.reset(seed=8)
    for a in np.random.default_rng(8).uniform(-0.3, 0.3, (5, 3, 3)):
        mine.step(a)
        ref.step(a)
    for name in ("state", "target"):
        for x, y in zip(mine.get_attr(name), ref.get_attr(name), strict=True):
            np.testing.assert_array_equal(x, y, err_msg=name)
    assert mine.get_attr("params") == ref.get_attr("params")
    for name in ("action_space", "observation_space", "dt", *SETTING_VIEWS.values()):
        assert mine.get_attr(name) == ref.get_attr(name), name  # every setting view
    assert mine.get_attr("target_mode") == ref.get_attr("target_mode") == ("random",) * 3
    assert mine.get_attr("metadata") == ref.get_attr("metadata")
    for x, y in zip(mine.call("render"), ref.call("render"), strict=True):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(mine.call("episode_metrics"), ref.call("episode_metrics"), strict=True):
        assert _identical(x, y)
    assert mine.call("dt") == ref.call("dt")  # not a method: its values
    with pytest.raises(AttributeError):
        mine.get_attr("no_such_attribute")
    with pytest.raises(AttributeError):
        mine.call("reset")  # the sub-envs are stepped together
    assert PrismaticArmVectorEnv(2).call("render") == (None, None)


def test_set_attr_sets_the_users_own_attributes_and_protects_the_envs() -> None:
    venv = PrismaticArmVectorEnv(3)
    venv.set_attr("note", "run-7")
    assert venv.get_attr("note") == ("run-7",) * 3
    venv.set_attr("scale", [2.0, 2.0, 2.0])
    assert venv.get_attr("scale") == (2.0, 2.0, 2.0)
    with pytest.raises(ValueError, match="share"):
        venv.set_attr("scale", [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="3 values"):
        venv.set_attr("scale", [1.0, 1.0])
    for name in ("state", "action_mode", "num_envs", "autoreset_mode", "render", "_X"):
        with pytest.raises(AttributeError):
            venv.set_attr(name, 1)
    assert venv.num_envs == 3


@pytest.mark.parametrize(
    "actions",
    [
        np.array([["0.5", "0", "0"]] * 2),
        [["0.5", "0", "0"], ["0", "0", "0"]],
        np.zeros((2, 3), dtype=complex),
        {"a": 1},
        np.zeros((2, 3), dtype=object),
    ],
)
def test_vector_actions_that_are_not_real_numbers_raise_valueerror(actions: Any) -> None:
    venv = PrismaticArmVectorEnv(2)
    venv.reset(seed=0)
    states = venv.states
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="actions"):
            venv.step(actions)
    np.testing.assert_array_equal(venv.states, states)


# ---- Refused input leaves the env as it was (a twin stepped alongside stays the same) ----


def _twins(**kwargs: Any) -> tuple[PrismaticArmVectorEnv, PrismaticArmVectorEnv]:
    kw: dict[str, Any] = {"start": "random", "target": "random", "I_C3": (0.0, 0.15), **kwargs}
    pair = (PrismaticArmVectorEnv(4, max_episode_steps=15, **kw) for _ in range(2))
    a, b = pair
    assert _identical(a.reset(seed=0), b.reset(seed=0))
    return a, b


def _still_twins(a: PrismaticArmVectorEnv, b: PrismaticArmVectorEnv) -> None:
    """Both step alike (through autoresets, which draw from each sub-env's generator) and a
    plain reset continues their generators alike."""
    for x in np.random.default_rng(1).uniform(-1, 1, (40, 4, 3)):
        assert _identical(a.step(x), b.step(x))
    assert _identical(a.reset(), b.reset())
    assert _identical(a.get_attr("params"), b.get_attr("params"))


@pytest.mark.parametrize("seed", [[0, 1, -1, 3], -1, -3, [None, None, None, -5]])
def test_a_negative_seed_is_refused_and_changes_nothing(seed: Any) -> None:
    a, b = _twins()
    with pytest.raises(ValueError, match="seed must be >= 0"):
        a.reset(seed=seed)
    _still_twins(a, b)


@pytest.mark.parametrize(
    ("name", "value", "how"),
    [
        ("I_C3", 0.2, "reset\\(options"),
        ("friction", "none", "new env with friction="),
        ("kinematics", "paper", "new env with kinematics="),
        ("bearing_length", 0.2, "new env with bearing_length="),
        ("n_substeps", 4, "new env with n_substeps="),
        ("target", (0.1, 0.2, 0.05), "new env with target="),
        ("params", None, "new env with the arm's settings"),
        ("mu", 0.5, "new env with mu="),
        ("m3", 2.0, "new env with m3="),
    ],
)
def test_set_attr_refuses_every_setting_and_says_how_to_change_it(
    name: str, value: Any, how: str
) -> None:
    a, b = _twins()
    params = a.get_attr("params")
    with pytest.raises(AttributeError, match=how):
        a.set_attr(name, value)
    assert a.get_attr("params") == params
    assert name not in vars(a)
    _still_twins(a, b)


def test_the_first_reset_resets_every_sub_env() -> None:
    """A partial reset_mask before any reset would leave sub-envs with no episode (their infos
    NaN, their state the paper's manoeuvre whatever the id draws): refused, as SyncVectorEnv
    refuses to step a sub-env that was never reset."""
    a = PrismaticArmVectorEnv(4, start="random", target="random")
    b = PrismaticArmVectorEnv(4, start="random", target="random")
    with pytest.raises(ValueError, match="first reset"):
        a.reset(seed=0, options={"reset_mask": np.array([True, False, True, False])})
    with pytest.raises(RuntimeError, match="reset"):
        a.step(np.zeros((4, 3)))  # still never reset
    obs, infos = a.reset(seed=0, options={"reset_mask": np.ones(4, dtype=bool)})
    assert _identical((obs, infos), b.reset(seed=0))
    for key in INFO_KEYS:
        assert not np.isnan(np.asarray(infos[key], dtype=np.float64)).any(), key
    x = np.full((4, 3), 0.2)
    assert _identical(a.step(x), b.step(x))
    # After the first reset a partial mask is what it was: those sub-envs alone.
    mask = np.array([False, True, False, False])
    assert _identical(a.reset(options={"reset_mask": mask}), b.reset(options={"reset_mask": mask}))
    assert _identical(a.step(x), b.step(x))
