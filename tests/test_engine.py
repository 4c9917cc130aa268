"""The engine under the vector env (``prismatic_arm.engine``): its bundles against their
declarations and the compiled signatures, and the engine on its own (reset, step, refill) against
the single env and the vector env."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numba
import numpy as np
import pytest
from numba.core import sigutils

from prismatic_arm import _jit, engine, integrate, task
from prismatic_arm.engine import ENDS, Bundle, Engine, Field
from prismatic_arm.settings import EnvSettings
from prismatic_arm.vector import PrismaticArmVectorEnv


def _args(export: str) -> tuple[Any, ...]:
    """The argument types of an entry point's compiled signature."""
    args, _ = sigutils.normalize_signature(_jit.ENTRY_POINTS[export][1])
    return tuple(args)


def _engine(n: int = 40, **kwargs: Any) -> Engine:
    return Engine(n, EnvSettings(**kwargs), max_steps=20)


@pytest.mark.parametrize("same_step", [False, True])
def test_each_bundle_built_from_its_declaration_has_the_compiled_signature(
    same_step: bool,
) -> None:
    settings = EnvSettings(start="random", target="paper", I_C3=(0.0, 0.1))
    eng = Engine(300, settings, 20, num_threads=1)
    _Y, _obs, ends = eng.outputs(same_step)
    built = {"Arm": eng.arm, "Resets": eng.resets, "Ends": ends}
    for bundle in engine.BUNDLES:
        value = built[bundle.name]
        assert type(value) is bundle.type and value._fields == tuple(f.name for f in bundle.fields)
        # Each field as declared: numba's type of the value the allocation made (dtype,
        # dimensions, layout) is the declared one, and the bundle's is its signature.
        for f, v in zip(bundle.fields, value, strict=True):
            declared = sigutils.normalize_signature(f"void({f.numba_type})")[0][0]
            assert numba.typeof(v) == declared, (bundle.name, f.name)
            # Draws: DRAW_BLOCK resets' worth of 1 + 3 uniforms (I_C3 and the start).
            draws = engine.DRAW_BLOCK * 4
            sizes = {"n": 300, "n_final": 300 * same_step, "chunks": 1, "draws": draws}
            sizes["how"] = task.reset_how(settings.reset_spec()).size
            assert v.shape == bundle.shape(f, sizes) if f.shape else True, (bundle.name, f.name)
        (signature,), _ = sigutils.normalize_signature(f"void({bundle.signature})")
        assert numba.typeof(tuple(value)) == signature, bundle.name
    # The entry points take exactly these types, as Python passes them.
    step = _args("engine__step_chunk")
    assert (step[2], step[3], step[7]) == tuple(
        numba.typeof(tuple(b)) for b in (eng.arm, eng.resets, ends)
    )
    reset = _args("engine__reset_rows")
    assert (reset[1], reset[2]) == (numba.typeof(tuple(eng.arm)), numba.typeof(tuple(eng.resets)))


def test_a_field_declared_once_is_in_the_type_the_signature_and_the_allocation() -> None:
    fields = (*ENDS.fields, Field("extra", "float64", ("n", 2), "A", store="block", fill=0.5))
    bundle = Bundle("Probe", "A probe.", fields)
    assert bundle.type._fields[-1] == "extra"
    assert bundle.signature.endswith("float64[:, :]))")
    given = {"same_step": False, "max_steps": 5, "pending": np.zeros(8, dtype=np.bool_)}
    value, block = bundle.allocate({"n": 8, "n_final": 0, "chunks": 1}, head=3, **given)
    assert block is not None and block.shape == (3 + ENDS.block_rows + 2, 8)
    assert value.extra.shape == (8, 2) and (value.extra == 0.5).all()
    assert np.shares_memory(value.extra, block)
    with pytest.raises(ValueError, match="block field"):
        Bundle("Bad", "", (Field("x", "int64", ("n",), store="block"),))
    with pytest.raises(ValueError, match="strided view"):
        Bundle("Bad", "", (Field("x", "float64", ("n", 3), "C", store="block"),))


def test_the_engine_steps_as_the_single_env_through_resets_and_refills() -> None:
    """Two rows, seeded 3 and 11, with a horizon of 2 steps: at least every third step resets a
    row, so 300 steps take 100 resets of each or more, past its block of DRAW_BLOCK (64) resets'
    worth of draws (refilled on the way), against the single env reset without a seed."""
    kwargs: dict[str, Any] = {"start": "random", "target": "random", "I_C3": (0.0, 0.15)}
    eng = Engine(2, EnvSettings(**kwargs), max_steps=2)
    singles = [gym.make("PrismaticArm-v0", max_episode_steps=2, **kwargs) for _ in range(2)]
    rows = np.arange(2)
    eng.seed([0, 1], [3, 11])
    Y = engine.output_block(task.N_Y, 2)
    obs = np.empty((2, task.OBS_DIM), dtype=np.float32)
    eng.reset(rows, eng.resets.how, np.full(2, eng.mode0), Y, obs)
    for i, (s, seed) in enumerate(zip(singles, (3, 11), strict=True)):
        np.testing.assert_array_equal(obs[i], s.reset(seed=seed)[0])
    done = [False, False]
    refills = 0
    actions = np.random.default_rng(0).uniform(-1, 1, (300, 2, 3)).astype(np.float32)
    for a32 in actions:
        a = a32.astype(np.float64)  # what the vector env steps with
        Y, obs, ends, (n_reset, _n_ended, n_low) = eng.step(a, same_step=False)
        refills += n_low
        assert n_reset == sum(done)
        for i, s in enumerate(singles):
            if done[i]:  # next-step autoreset: this step is the row's reset
                o, info = s.reset()
                assert ends.reset_now[i] and ends.ic3[i] == info["I_C3"]
                done[i] = False
            else:
                o, r, term, trunc, info = s.step(a32[i])
                assert Y[task.Y_REWARD, i] == r and ends.ic3[i] == info["I_C3"]
                assert (ends.term[i], ends.trunc[i]) == (term, trunc)
                done[i] = term or trunc
            np.testing.assert_array_equal(obs[i], o)
    assert refills >= 2  # each row's draws ran low at least once and were refilled


def test_the_engine_and_its_block_hooks_give_the_vector_envs_bits() -> None:
    n = 256
    venv = PrismaticArmVectorEnv(n, start="random", target="random", max_episode_steps=20)
    venv.reset(seed=2)
    eng = venv.engine
    actions = np.random.default_rng(4).uniform(-1, 1, (12, n, 3))
    for a in actions[:8]:
        venv.step(a)
    # The fused step on the engine's own outputs is the env's step, Python infos aside.
    twin = PrismaticArmVectorEnv(n, start="random", target="random", max_episode_steps=20)
    twin.reset(seed=2)
    for a in actions[:8]:
        twin.step(a)
    Y, obs, ends = twin.engine.outputs()
    twin.engine.fused_step(actions[8], Y, obs, ends)
    o, r, term, trunc, _ = venv.step(actions[8])
    np.testing.assert_array_equal(obs, o)
    np.testing.assert_array_equal(Y[task.Y_REWARD], r)
    np.testing.assert_array_equal(ends.term, term)
    np.testing.assert_array_equal(twin.states, venv.states)
    # The block step and the locate block on the engine's rows, as the compiled step runs them:
    # the lanes they leave valid hold the scalar step's states.
    scale = eng.resets.cfg[task.CFG_SCALE : task.CFG_SCALE + 3]
    u = np.clip(actions[9], -1, 1) * scale
    blocks = eng.lane_blocks(u)
    stepped = blocks.copy()
    engine.block_step(stepped)
    L = integrate.LANES
    valid = stepped[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L].ravel() == 1.0
    left = np.flatnonzero(~valid)
    assert 0 < left.size < n
    located = eng.lane_blocks(u[left], left)
    engine.set_aside(stepped, left, located)
    engine.locate_step(located)
    X, m = eng.states, eng.arm.S[:, task.S_MODE].copy()
    out = np.zeros((n, integrate.N_OUT))
    status = np.zeros(n, dtype=np.int64)
    integrate.step_batch(eng.arm.P, eng.arm.C, X, m, u, task.DT, 1, out, status, False)

    def lane_states(b: np.ndarray, k: int) -> np.ndarray:
        x = b[:, integrate.B_X * L : (integrate.B_X + 6) * L].reshape(-1, 6, L)
        return x.transpose(0, 2, 1).reshape(-1, 6)[:k]

    np.testing.assert_array_equal(lane_states(stepped, n)[valid], X[valid])
    took = located[:, integrate.B_VALID * L : (integrate.B_VALID + 1) * L].ravel()[: left.size]
    assert took.mean() > 0.5  # the locate block takes most events
    np.testing.assert_array_equal(
        lane_states(located, left.size)[took == 1.0], X[left][took == 1.0]
    )
