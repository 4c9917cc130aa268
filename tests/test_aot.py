"""The kernel compiled at install (``prismatic_arm._kernel``: ``setup.py`` with ``numba.pycc``).

What is proven here: the tests' install uses it; every call from Python into compiled code goes
through an entry point (so none compiles on first use); it gives the bits numba's compilation on
first use gives, for the single env, the vector env (one thread and two) and the dynamics API; a
fresh process with an empty numba cache steps both envs without compiling anything; a stale,
missing or refused module falls back to numba, saying why.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import threading
import time
import types
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import prismatic_arm
from prismatic_arm import _jit, dynamics, engine, integrate, metrics, task
from prismatic_arm.params import ArmParams
from prismatic_arm.vector import PrismaticArmVectorEnv

SRC = Path(prismatic_arm.__file__).resolve().parent
MODULES = (dynamics, integrate, metrics, task, engine)
needs_aot = pytest.mark.skipif(
    os.environ.get(_jit.KERNEL_ENV) == "jit", reason=f"{_jit.KERNEL_ENV}=jit refuses it"
)


@needs_aot
def test_the_install_compiled_the_kernel_and_it_is_used() -> None:
    assert _jit.AOT_STATUS == "loaded", _jit.AOT_STATUS
    assert prismatic_arm.kernel_status() == "loaded"  # the public report of the same
    assert _jit.AOT.source_hash() == _jit.SOURCE_HASH_INT
    assert len(_jit.ENTRY_POINTS) >= 15  # every module's entries (15 since one vector step)
    for module in MODULES:
        for name, fn in vars(module.entry).items():
            export = f"{module.__name__.rsplit('.', 1)[1]}__{name.lstrip('_')}"
            assert fn is getattr(_jit.AOT, export), export


def _jitted_names(tree: ast.Module) -> set[str]:
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and any(
            ast.unparse(d).startswith(("_jit", "jit(")) for d in node.decorator_list
        ):
            names.add(node.name)
        if isinstance(node, ast.Assign) and ast.unparse(node.value).startswith("jit("):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def test_python_calls_compiled_code_only_through_entry_points() -> None:
    """A Python function of the package that called a compiled function directly would compile
    it (and all it calls) on first use, however complete the module compiled at install."""
    trees = {path.stem: ast.parse(path.read_text()) for path in SRC.glob("*.py")}
    jitted = {stem: _jitted_names(tree) for stem, tree in trees.items()}
    assert {"step_batch", "reset_batch"} <= jitted["task"] and "_step_chunk" in jitted["engine"]
    direct = []
    for stem, tree in trees.items():
        # Names this module can call compiled functions by: its own, and those it imports.
        bare = set(jitted[stem])
        for node in tree.body:
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                "prismatic_arm."
            ):
                source = jitted.get(node.module.rsplit(".", 1)[1], set())  # type: ignore[union-attr]
                bare |= {alias.asname or alias.name for alias in node.names if alias.name in source}
        for fn in ast.walk(tree):
            if not isinstance(fn, ast.FunctionDef) or fn.name in jitted[stem]:
                continue
            if fn.name.endswith("_py"):  # the body of a function compiled by assignment
                continue
            for call in ast.walk(fn):
                if not isinstance(call, ast.Call):
                    continue
                f = call.func
                if isinstance(f, ast.Name) and f.id in bare:
                    direct.append(f"{stem}.{fn.name} calls {f.id}")
                if (
                    isinstance(f, ast.Attribute)
                    and isinstance(f.value, ast.Name)
                    and f.attr in jitted.get(f.value.id, set())
                ):
                    direct.append(f"{stem}.{fn.name} calls {ast.unparse(f)}")
    assert direct == [], direct


def _jit_entries(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every module's entry points replaced by its numba dispatchers (compiled on first use)."""
    for module in MODULES:
        names = vars(module.entry)
        monkeypatch.setattr(
            module, "entry", types.SimpleNamespace(**{n: getattr(module, n) for n in names})
        )


def _single_runs() -> list[Any]:
    out: list[Any] = []
    for kwargs in (
        {},
        {"action_mode": "residual", "I_C3": 0.1},
        {"friction": "bearing", "I_C3": 0.15},
        {"friction": "paper", "kinematics": "paper"},
    ):
        env = gym.make("PrismaticArm-v0", **kwargs)
        obs, info = env.reset(seed=11)
        out.append((obs, info))
        actions = np.random.default_rng(2).uniform(-1, 1, (150, 3)).astype(np.float32)
        for a in actions:
            step = env.step(a)
            out.append(step)
            if step[2] or step[3]:
                out.append(env.reset())
        out.append(env.unwrapped.episode_metrics())  # type: ignore[attr-defined]
    return out


def _vector_runs() -> list[Any]:
    out: list[Any] = []
    actions = np.random.default_rng(3).uniform(-1, 1, (60, 40, 3))
    for threads, mode in ((1, "next_step"), (1, "same_step"), (2, "same_step")):
        venv = PrismaticArmVectorEnv(
            40, num_threads=threads, autoreset_mode=mode, I_C3=(0.0, 0.15), max_episode_steps=20
        )
        out.append(venv.reset(seed=4))
        out += [venv.step(a) for a in actions]
        out.append(venv.reset(options={"reset_mask": np.arange(40) % 3 == 0}))
        venv.close()
    return out


def _dynamics_values() -> list[Any]:
    out: list[Any] = []
    rng = np.random.default_rng(9)
    for friction in ("coulomb", "bearing", "none"):
        p = ArmParams(I_C3=0.12, friction=friction)
        for _ in range(20):
            q, v, u = (
                rng.uniform(-1, 1, 3) * (1, 1, 0.05),
                rng.uniform(-1, 1, 3),
                rng.normal(0, 2, 3),
            )
            out.append(tuple(dynamics.forward_dynamics(p, q, v, u)))
            out += [dynamics.mass_matrix(p, q), dynamics.bias_forces(p, q, v)]
            out += [dynamics.energies(p, q, v), dynamics.normal_force(p, q, v, u)]
    out.append(metrics.response_metrics(rng.normal(0, 0.1, (300, 3)), 0.01))
    return out


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b, equal_nan=np.asarray(a).dtype.kind == "f")
    if isinstance(a, float) and np.isnan(a):
        return bool(np.isnan(b))
    return bool(a == b)


@needs_aot
@pytest.mark.parametrize("run", [_single_runs, _vector_runs, _dynamics_values])
def test_compiled_at_install_and_on_first_use_give_the_same_bits(
    run: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    ahead = run()
    _jit_entries(monkeypatch)
    assert task.entry.step_batch is task.step_batch
    assert _same(ahead, run())


CHILD = """
import numpy as np, gymnasium as gym, prismatic_arm
from prismatic_arm import _jit
from prismatic_arm.vector import PrismaticArmVectorEnv
env = gym.make("PrismaticArm-v0")
env.reset(seed=0)
env.step(env.action_space.sample())
env.unwrapped.episode_metrics()
for threads in (1, 2):
    venv = PrismaticArmVectorEnv(16, num_threads=threads)
    venv.reset(seed=0)
    venv.step(np.zeros((16, 3)))
    venv.close()
print(_jit.AOT_STATUS)
"""


@needs_aot
def test_a_fresh_process_with_an_empty_cache_compiles_nothing(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != _jit.KERNEL_ENV}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    proc = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["loaded"]
    assert "numba is compiling" not in proc.stderr, proc.stderr
    # numba wrote no cache entry (the folder is made, empty): it compiled nothing.
    assert [path for path in tmp_path.rglob("*") if path.is_file()] == []


@needs_aot
def test_the_install_left_numbas_compilation_in_the_package_cache(tmp_path: Path) -> None:
    """setup.py keeps numba's compilation of every entry point (made on the way to the module)
    in the package's cache: a process refusing the module loads the kernel from there."""
    folder = _jit._PACKAGE / "__pycache__" / _jit._NAME
    built = Path(_jit.AOT.__file__).stat().st_mtime
    # Written no later than the module, so by the install (not by a test's compilation since).
    by_install = {p.name.split("-")[0] for p in folder.glob("*.nbi") if p.stat().st_mtime <= built}
    for dispatcher, _signature in _jit.ENTRY_POINTS.values():
        func = dispatcher.py_func
        assert f"{func.__module__.rsplit('.', 1)[1]}.{func.__qualname__}" in by_install, func
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env[_jit.KERNEL_ENV] = "jit"
    proc = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"refused by {_jit.KERNEL_ENV}=jit"
    assert proc.stderr == "", proc.stderr  # no announcement: nothing was compiled


def test_a_stale_missing_or_refused_kernel_falls_back_to_numba(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv(_jit.KERNEL_ENV, raising=False)
    if _jit.AOT is not None:
        monkeypatch.setattr(_jit, "SOURCE_HASH_INT", _jit.SOURCE_HASH_INT ^ 1)
        module, why = _jit._load_aot()
        assert module is None and why.startswith("stale") and "pip install -e ." in why
    monkeypatch.setattr(_jit, "AOT_MODULE", "prismatic_arm._no_such_kernel")
    module, why = _jit._load_aot()
    assert module is None and why.startswith("not built at install") and "C compiler" in why
    monkeypatch.setenv(_jit.KERNEL_ENV, "jit")
    assert _jit._load_aot() == (None, f"refused by {_jit.KERNEL_ENV}=jit")
    monkeypatch.setenv(_jit.KERNEL_ENV, "fast")
    with pytest.raises(ValueError, match="must be 'aot' or 'jit'"):
        _jit._load_aot()


def test_the_threaded_steps_chunks_run_without_the_gil() -> None:
    """While one thread is inside the compiled chunk step, a Python thread keeps running: the
    threaded vector step's threads overlap. (Holding the GIL, the counter could advance only in
    the switch interval at the call's end: 5 ms of a call of about 200 ms.)"""
    n = 16384
    venv = PrismaticArmVectorEnv(n, start="random", target="random")
    venv.reset(seed=0)
    count = [0]
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            count[0] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    try:
        time.sleep(0.05)
        c0, t0 = count[0], time.perf_counter()
        time.sleep(0.05)
        rate = (count[0] - c0) / (time.perf_counter() - t0)  # increments a second, unhindered
        A = np.random.default_rng(0).uniform(-1, 1, (n, 3))
        Y, obs, ends = venv.engine.outputs()
        c0, t0 = count[0], time.perf_counter()
        for _ in range(40):
            venv.engine.fused_step(A, Y, obs, ends)  # one compiled call of every row
        inside = (count[0] - c0) / (time.perf_counter() - t0)
    finally:
        stop.set()
        spinner.join()
    assert inside > 0.2 * rate, (inside, rate)


def test_kernel_status_names_why_the_module_is_not_used() -> None:
    code = "import prismatic_arm; print(prismatic_arm.kernel_status())"
    env = {**os.environ, _jit.KERNEL_ENV: "jit"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"refused by {_jit.KERNEL_ENV}=jit"
