"""The benchmark scripts that reach into private APIs still measure what they say.

``benchmarks/speed.py`` times the vector env's compiled step alone (``fused_step``), calling the
env's private ``_step_serial`` as the env does: when that call's form changes, the script must
change with it (it once kept passing the 26 arrays of an older step). Here it must give the
env's own states, bit for bit.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from prismatic_arm.vector import make_vec

SPEED = Path(__file__).resolve().parents[1] / "benchmarks" / "speed.py"


def _load_speed():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("speed_benchmark", SPEED)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_speed_benchmark_fused_step_is_the_env_step() -> None:
    speed = _load_speed()
    n = 8
    timed, ref = make_vec("PrismaticArm-v0", n), make_vec("PrismaticArm-v0", n)
    timed.reset(seed=3)
    ref.reset(seed=3)
    rng = np.random.default_rng(0)
    acts = [rng.uniform(-1, 1, (n, 3)).astype(np.float32).astype(np.float64) for _ in range(5)]
    speed.fused_step(timed, acts)(5)
    for a in acts:
        ref.step(a.astype(np.float32))
    np.testing.assert_array_equal(timed.states, ref.states)
    assert not np.array_equal(timed.states[:, :3], make_vec("PrismaticArm-v0", n).states[:, :3])
