"""The benchmark scripts measure what they say, on the package's public hooks.

``benchmarks/speed_profile.py`` times the vector env's compiled step alone (``fused_step``, on
``Engine.fused_step``): it must give the env's own states, bit for bit; its quick form runs on
the engine's hooks alone. The summary of ``speed.md`` is generated from ``speed.csv``.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from script_loading import load_script

from prismatic_arm.vector import make_vec

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"


def _load(name: str):  # type: ignore[no-untyped-def]
    return load_script(BENCHMARKS / f"{name}.py", f"{name}_benchmark")


def _load_speed():  # type: ignore[no-untyped-def]
    return _load("speed_summary")


def test_speed_benchmark_fused_step_is_the_env_step() -> None:
    speed = _load("speed_profile")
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


def _speed_rows() -> list[dict[str, str]]:
    with open(ROOT / "results" / "speed.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_speed_summary_is_generated_from_the_committed_run() -> None:
    """``speed.md`` (which the documentation includes) ends with ``summary_markdown`` of the
    committed ``results/speed.csv``."""
    text = _load_speed().summary_markdown(_speed_rows())
    md = (ROOT / "results" / "speed.md").read_text(encoding="utf-8")
    assert md.endswith(f"## Summary\n\n{text}")


def test_speed_summary_reads_its_figures_and_judges_the_targets() -> None:
    speed = _load_speed()
    rows = _speed_rows()
    vec = next(r for r in rows if r["section"] == "vector" and r["case"] == "N=4096")
    # Pretend the run met the throughput targets: the summary says so, with the new figures.
    vec["steps_per_s"], vec["vs SyncVectorEnv"] = "2.5e+06", "51.2"
    text = speed.summary_markdown(rows)
    assert "| vector env: ≥ 2,000,000 env-steps/s | 2,500,000 (" in text
    assert "| 51× (Sync:" in text and "missed by 20 %" not in text
    line = next(x for x in text.splitlines() if x.startswith("| vector env: ≥ 50×"))
    assert line.endswith("| met |")
    # And without MuJoCo the Reacher-v5 column is absent: the row says so instead of failing.
    for r in rows:
        r.pop("vs Reacher-v5", None)
    text = speed.summary_markdown(rows)
    assert "(Reacher-v5 not installed)" in text
    # ... and the verdict does not claim the Reacher-v5 target it did not measure.
    line = next(x for x in text.splitlines() if x.startswith("| one env through `make`, effort"))
    assert line.endswith("Reacher-v5 not measured |"), line
    assert speed._missed(0.08, 0.25) == "missed by 3.1×"
    assert speed._missed(1.64, 1.7) == "missed by 4 %"
    assert speed._missed(1.69, 1.7) == "missed by 0.6 %"  # not "by 0 %"


def test_the_profile_runs_on_the_public_hooks_in_its_quick_form() -> None:
    """The profile section of ``speed.md`` on a small batch (64 rows: two blocks of lanes),
    every case timed once: its rows carry the cases the summary reads, with plausible figures
    (the share of lanes the block step leaves valid is a share; the locate block takes some)."""
    profile = _load("speed_profile")
    rows, md = profile.kernel_section(quick=True, repeats=1, n=64)
    cases = {r["case"]: r for r in rows}
    for prefix in ("  + end-of-step outputs", "vectorized block step", "fused compiled env step",
                   "locate block", "whole vector env step (infos"):  # fmt: skip
        ns = next(r for case, r in cases.items() if case.startswith(prefix))["ns_per_state_step"]
        assert 0.0 < ns < 1e6, prefix
    assert 0.0 < cases["block step valid share"]["share"] < 1.0
    assert 0.0 < cases["locate block valid share"]["share"] <= 1.0
    assert "an estimate, counted by hand" in md


def test_event_counts_runs_the_kernel_as_python_and_counts() -> None:
    # It runs the kernel with numba disabled, so everything it calls must run as Python (the
    # branch-free log1p's bit casts once did not). Small: the counts are only plausible here.
    import json
    import subprocess
    import sys

    script = ROOT / "benchmarks" / "event_counts.py"
    proc = subprocess.run(
        [sys.executable, str(script), "--n", "8", "--steps", "2", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    counts = json.loads(proc.stdout.strip().splitlines()[-1])
    assert len(counts) >= 4
    for label, c in counts.items():
        assert c["rk4_steps"] >= 1.0 and c["rhs"] >= 4.0 * c["rk4_steps"], (label, c)
    smooth = [c for label, c in counts.items() if "friction='none'" in label]
    assert smooth and smooth[0]["rk4_steps"] == 1.0


def test_interleave_copies_are_packages_of_their_own(tmp_path: Path) -> None:
    """``benchmarks/interleave.py`` compares two source trees in one process as two renamed
    packages: a copy must import nothing of the installed package (else both sides would run
    the same code), nor its compiled module (the two run on the same compiler)."""
    import subprocess
    import sys

    interleave = load_script(ROOT / "benchmarks" / "interleave.py", "interleave_benchmark")
    interleave._package(ROOT / "src", "pa_probe", tmp_path)
    code = (
        "import sys; import pa_probe.vector, pa_probe._jit as j; "
        "print(sorted({m.split('.')[0] for m in sys.modules if 'prismatic' in m}), j.AOT_STATUS)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(tmp_path)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("[] not built at install"), out.stdout
