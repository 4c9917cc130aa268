"""``benchmarks/compile_time.py --quick`` runs in CI: it measures the cold start, or fails loudly.

Bounds: with the kernel compiled at install the cold first steps take milliseconds (numba compiling
on first use took 5-10 s each, and 50 s and 145 s before that); 5 s catches any compilation
creeping back into a first step and leaves room for a CI machine far slower or busier. The quick
form leaves out numba's first-use case (half a minute of compiling, which the suite already pays
in ``test_aot.py`` and ``test_cache.py``).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "compile_time.py"


def _figures(out: str, name: str) -> tuple[float, ...]:
    m = re.search(
        re.escape(name) + r": import [\d.]+ s \(CPU [\d.]+ s\), first single-env step "
        r"([\d.]+) s \(CPU ([\d.]+) s\), first vector-env step ([\d.]+) s \(CPU [\d.]+ s\) "
        r"more, first threaded vector-env step ([\d.]+) s",
        out,
    )
    assert m, out
    return tuple(float(g) for g in m.groups())


def test_compile_time_quick_measures_the_cold_start_against_its_peers(tmp_path: Path) -> None:
    table = tmp_path / "cold_start.md"
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--max-single", "5", "--max-vector", "5"]
        + ["--out", str(table)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = proc.stdout
    # The kernel compiled at install, in a fresh process with an empty numba cache (the bounds
    # are the script's: it fails above them); numba's first-use path is left to test_aot.py and
    # test_cache.py, which compile it anyway (the quick form does not measure it).
    aot = _figures(out, "kernel compiled at install, empty numba cache")
    assert all(0.0 < x < 5.0 for x in aot), aot
    assert "numba on first use" not in out
    assert re.search(r"CartPole-v1: .* is [\d.]+x it", out), out
    rows = [r for r in table.read_text().splitlines() if r.startswith("| `")]
    assert len(rows) >= 2, rows  # the arm and CartPole-v1 (and Reacher-v5 where installed)


def test_compile_time_fails_without_the_kernel_compiled_at_install() -> None:
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"],
        capture_output=True,
        text=True,
        env={**os.environ, "PRISMATIC_ARM_KERNEL": "jit"},
        timeout=600,
    )
    assert proc.returncode != 0
    assert "the kernel compiled at install is not used (refused by" in proc.stderr


def test_compile_time_fails_loudly_when_it_cannot_measure(tmp_path: Path) -> None:
    # A Python that cannot import the package: the measured process fails, and so must the script.
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(tmp_path), "PYTHONNOUSERSITE": "1"}
    fake = tmp_path / "prismatic_arm"
    fake.mkdir()
    (fake / "__init__.py").write_text("raise ImportError('broken install')\n")
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    assert proc.returncode != 0
    assert "a measured process failed" in proc.stderr and "broken install" in proc.stderr


def test_cold_start_paragraph_is_the_committed_runs() -> None:
    """``results/cold_start.md`` (which the documentation includes) ends with the paragraph
    compile_time.py wrote beside its table."""
    root = Path(__file__).resolve().parents[1]
    table = (root / "results" / "cold_start.md").read_text(encoding="utf-8")
    paragraph = table.rstrip("\n").rsplit("\n\n", 1)[1]
    assert paragraph.startswith("With the kernel compiled at install")
