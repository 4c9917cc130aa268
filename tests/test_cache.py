"""The compiled-code cache, tried as new users meet it (``prismatic_arm._jit``).

Each case runs the env in fresh processes: numba compiles when a process finds no cache entry, so
what a user meets on a new machine, in a worker or after a bad cache can only be seen from a
process of its own. Every process steps the single env 40 steps on the same seed and actions and
prints a digest of what it saw; every digest must equal the one of this process (same code, same
machine: the same bits).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import prismatic_arm
from prismatic_arm import _jit

ROLLOUT = """
import hashlib, sys
import gymnasium as gym
import numpy as np
import prismatic_arm  # noqa: F401
env = gym.make("PrismaticArm-v0", start="random", target="random")
obs, _ = env.reset(seed=3)
h = hashlib.sha256(obs.tobytes())
acts = np.random.default_rng(5).uniform(-1, 1, (40, 3)).astype(np.float32)
for a in acts:
    obs, r, te, tr, _ = env.step(a)
    h.update(obs.tobytes()); h.update(np.float64(r).tobytes()); h.update(bytes([te, tr]))
    if te or tr:
        obs, _ = env.reset()
        h.update(obs.tobytes())
print(h.hexdigest())
"""

NOTICE = "prismatic_arm: numba is compiling"
PACKAGE_PARENT = str(Path(prismatic_arm.__file__).resolve().parents[1])


def _digest_here() -> str:
    """The digest of ``ROLLOUT`` run in this process: the same source the workers run."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(ROLLOUT, {"__name__": "rollout"})  # our own constant: the workers run the same source
    return out.getvalue().strip()


def _env(**overrides: str) -> dict[str, str]:
    """The workers' environment: numba compiles on first use (``PRISMATIC_ARM_KERNEL=jit``), as
    where the install had no C compiler: the cache is what these tests try. This process runs
    the kernel compiled at install, so each digest also checks that both give the same bits."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env["PYTHONPATH"] = PACKAGE_PARENT
    env[_jit.KERNEL_ENV] = "jit"
    env.update(overrides)
    return env


def _start(env: dict[str, str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", ROLLOUT],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _finish(proc: subprocess.Popen[str]) -> tuple[str, str]:
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return out.strip(), err


@pytest.fixture(scope="module")
def expected() -> str:
    return _digest_here()


@pytest.fixture(scope="module")
def filled_cache(tmp_path_factory: pytest.TempPathFactory, expected: str) -> Path:
    """A cache folder filled by three processes that started cold at once (the first test)."""
    root = tmp_path_factory.mktemp("numba-cache")
    procs = [_start(_env(NUMBA_CACHE_DIR=str(root))) for _ in range(3)]
    results = [_finish(p) for p in procs]
    for digest, err in results:
        assert digest == expected
        # Told once what is compiled and why; nothing else on stderr (no warning, no traceback).
        assert err.count(NOTICE) == 1, err
        assert err.strip().count("\n") == 0, err
    return root


def test_three_processes_starting_cold_at_once_all_succeed_alike(filled_cache: Path) -> None:
    entries = list(filled_cache.rglob("*.nbi"))
    assert entries, "the processes wrote no cache"
    assert not list(filled_cache.rglob("*.tmp.*")), "a half-written entry was left behind"


def test_a_process_with_the_cache_compiles_nothing_and_says_nothing(
    filled_cache: Path, expected: str
) -> None:
    digest, err = _finish(_start(_env(NUMBA_CACHE_DIR=str(filled_cache))))
    assert digest == expected
    assert err == ""


def test_corrupted_cache_entries_are_compiled_again_with_a_warning(
    filled_cache: Path, expected: str, tmp_path: Path
) -> None:
    cache = tmp_path / "cache"
    shutil.copytree(filled_cache, cache)
    # Truncated writes: the index of one entry point the rollout calls and the data of another,
    # cut to half their length. (Two small ones: cutting every file recompiles the whole kernel,
    # 10 s of the suite, through the same code path.)
    files = [
        *cache.rglob("task.reset_batch-*.nbi"),
        *cache.rglob("task.draw_initial_row-*.nbc"),
    ]
    assert len(files) == 2, sorted(f.name for f in cache.rglob("*"))
    for f in files:
        data = f.read_bytes()
        f.write_bytes(data[: len(data) // 2])
    digest, err = _finish(_start(_env(NUMBA_CACHE_DIR=str(cache))))
    assert digest == expected
    assert "CacheWarning" in err and "unreadable cache entry" in err, err
    assert NOTICE in err
    # The entries were rewritten: the next process loads them, silently.
    digest, err = _finish(_start(_env(NUMBA_CACHE_DIR=str(cache))))
    assert digest == expected
    assert err == ""


def test_no_writable_cache_folder_still_gives_a_working_env(tmp_path: Path, expected: str) -> None:
    # A read-only install (no __pycache__ can be made in the package), no writable home, and a
    # folder of this user's name in the temporary directory that others may write to (it could
    # hold anyone's code, so it is refused). Root may write anywhere, hence files, not modes.
    pkg = tmp_path / "site"
    shutil.copytree(
        Path(prismatic_arm.__file__).parent,
        pkg / "prismatic_arm",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    (pkg / "prismatic_arm" / "__pycache__").write_text("not a folder")
    home = tmp_path / "home"
    home.write_text("not a folder")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    shared = tmp / f"prismatic_arm-numba-{os.getuid()}"
    shared.mkdir()
    shared.chmod(0o777)
    env = _env(PYTHONPATH=str(pkg), HOME=str(home), TMPDIR=str(tmp), PYTHONDONTWRITEBYTECODE="1")
    digest, err = _finish(_start(env))
    assert digest == expected
    assert "not cached: no writable cache folder" in err, err
    assert "compiled in memory only" in err, err
    assert list(shared.iterdir()) == []


def test_cache_folders_are_chosen_safely(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__" / _jit._NAME).mkdir(parents=True)
    monkeypatch.setattr(_jit, "_PACKAGE", pkg)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "user"))
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    # A writable package cache is not read on the side of another folder: the benchmark's empty
    # NUMBA_CACHE_DIR must be cold.
    assert _jit.cache_dirs() == (tmp_path / "user" / _jit._NAME, ())
    # A package cache this user cannot write (a system-wide install) is read.
    monkeypatch.setattr(_jit.os, "access", lambda path, mode: False)
    shared = pkg / "__pycache__" / _jit._NAME
    assert _jit.cache_dirs() == (tmp_path / "user" / _jit._NAME, (shared,))
    # The temporary-directory fallback is this user's own, private folder.
    monkeypatch.setattr(_jit.tempfile, "gettempdir", lambda: str(tmp_path))
    private = _jit._private_temp_dir()
    assert private == tmp_path / f"prismatic_arm-numba-{os.getuid()}"
    assert private is not None and private.stat().st_mode & 0o077 == 0
    private.chmod(0o733)
    assert _jit._private_temp_dir() is None
