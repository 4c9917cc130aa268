"""``benchmarks/compile_time.py --quick`` runs in CI: it measures the cold start, or fails loudly.

Bounds: the cold first steps were 50 s (single env) and 145 s more (vector env) on the README's
2-core machine before they were cut to about 5 s each; 30 s catches a return to minutes and
leaves room for a CI machine several times slower or busier than that one.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "compile_time.py"


def test_compile_time_quick_measures_the_cold_start_against_its_peers() -> None:
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--max-single", "30", "--max-vector", "30"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = proc.stdout
    cold = re.search(
        r"empty numba cache: import [\d.]+ s \(CPU [\d.]+ s\), first single-env step "
        r"([\d.]+) s \(CPU ([\d.]+) s\), first vector-env step ([\d.]+) s",
        out,
    )
    assert cold, out
    single, single_cpu, vector = (float(g) for g in cold.groups())
    assert 0.0 < single and 0.0 < single_cpu and 0.0 < vector
    warm = re.search(
        r"cache filled: import [\d.]+ s \(CPU [\d.]+ s\), first single-env step ([\d.]+)", out
    )
    assert warm, out
    assert float(warm.group(1)) < single  # the cache is used
    assert re.search(r"CartPole-v1: .* is [\d.]+x it", out), out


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
