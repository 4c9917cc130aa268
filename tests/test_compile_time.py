"""``benchmarks/compile_time.py --quick`` runs in CI: it measures the cold start, or fails loudly.

Bounds: with the kernel compiled at install the cold first steps take milliseconds (numba compiling
on first use took 5-10 s each, and 50 s and 145 s before that); 5 s catches any compilation
creeping back into a first step and leaves room for a CI machine far slower or busier.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from readme_blocks import readme_block, same_words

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
    # numba compiling on first use takes seconds where the kernel compiled at install takes none
    # (no cache either way); the cache filled by the first process is then used.
    jit = _figures(out, "numba on first use (PRISMATIC_ARM_KERNEL=jit), empty numba cache")
    single_jit, single_jit_cpu, vector_jit, _ = jit
    assert single_jit > 0.5 and single_jit_cpu > 0.5 and vector_jit > 0.5
    aot = _figures(out, "kernel compiled at install, empty numba cache")
    assert aot[0] < single_jit and aot[2] < vector_jit
    warm = _figures(out, "numba on first use, cache filled")
    assert warm[0] < single_jit
    assert re.search(r"CartPole-v1: .* is [\d.]+x it", out), out
    rows = [r for r in table.read_text().splitlines() if r.startswith("| `")]
    assert len(rows) >= 4, rows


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


def test_readme_cold_start_paragraph_is_the_committed_runs() -> None:
    """The README's cold-start paragraph is the one compile_time.py wrote beside its table."""
    root = Path(__file__).resolve().parents[1]
    table = (root / "results" / "cold_start.md").read_text(encoding="utf-8")
    paragraph = table.rstrip("\n").rsplit("\n\n", 1)[1]
    assert paragraph.startswith("With the kernel compiled at install")
    assert same_words(readme_block("cold-start-summary"), paragraph)
