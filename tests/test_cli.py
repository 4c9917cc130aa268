"""The command line: ``prismatic-arm benchmark`` writes every table and figure; the committed
``results/`` and the README's tables are what the code produces."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from prismatic_arm import benchmark as bm
from prismatic_arm import protocol, results
from prismatic_arm.cli import main

ROOT = Path(__file__).resolve().parents[1]
TABLES = (
    "table1.md",
    "table1.csv",
    "application_point.md",
    "application_point.csv",
    "baseline_variants.md",
    "baseline_variants.csv",
    "speed_sweep.md",
    "speed_sweep.csv",
    "bearing.md",
    "bearing_manoeuvre.csv",
    "bearing_lengths.csv",
    "bearing_speeds.csv",
    "bearing_painleve.csv",
)
FIGURES = ("fig3_q2.png", "fig_application_point.png", "fig_speed_sweep.png", "fig_bearing.png")


@pytest.fixture(scope="module")
def quick_out(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    pytest.importorskip("matplotlib")
    out = tmp_path_factory.mktemp("results")
    lines: list[str] = []
    written = results.run_benchmark(out, quick=True, progress=lines.append)
    assert sorted(p.name for p in written) == sorted(TABLES + FIGURES)
    return out, "\n".join(lines)


def test_benchmark_writes_every_table_and_figure_with_progress(quick_out: tuple) -> None:
    out, log = quick_out
    for name in TABLES + FIGURES:
        assert (out / name).stat().st_size > 0, name
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "table1  paper" in log and "variant PrismaticArm-RandomIC3-v0" in log
    assert "sweep   s=4" in log and log.rstrip().splitlines()[-1].startswith("done in")
    rows = list(csv.DictReader((out / "table1.csv").open(encoding="utf-8")))
    assert len(rows) == len(bm.SETTINGS) * 2 * 4
    paper16 = [r for r in rows if r["setting"] == "paper" and float(r["horizon_s"]) == 16.0]
    assert all(r["e2max_within_printed"] == r["ts2_within_printed"] == "True" for r in paper16)
    variants = list(csv.DictReader((out / "baseline_variants.csv").open(encoding="utf-8")))
    ids = {r["env_id"] for r in variants}
    assert ids == set(bm.VARIANT_IDS)
    # Every id on the protocol's test episodes: 100 continuous and 10 sampled. All settle but
    # one sampled episode of RandomArm, whose drawn friction (mu_s > mu) leaves the sampled law
    # hunting at the band's edge in q3 (mean |e3| 0.8 mm over the last second).
    n = protocol.N_EPISODES + bm.N_SAMPLED_EPISODES
    assert sum(r["env_id"] == "PrismaticArm-RandomIC3-v0" for r in variants) == n
    unsettled = [(r["env_id"], r["control"], r["seed"]) for r in variants if r["success"] != "True"]
    assert unsettled == [("PrismaticArm-RandomArm-v0", "sampled", "2000000")]
    seeds = [int(r["seed"]) for r in variants if r["env_id"] == "PrismaticArm-v0"]
    assert seeds == protocol.split_seeds("test", protocol.N_EPISODES) + protocol.split_seeds(
        "test", bm.N_SAMPLED_EPISODES
    )
    sweep = list(csv.DictReader((out / "speed_sweep.csv").open(encoding="utf-8")))
    assert len(sweep) == len(bm.QUICK_SPEEDS) * 4
    assert "bearing bearing  I_C3=0.15" in log
    bearing_speeds = list(csv.DictReader((out / "bearing_speeds.csv").open(encoding="utf-8")))
    assert len(bearing_speeds) == len(bm.QUICK_SPEEDS) * 2


@pytest.mark.parametrize(
    "name",
    [
        "table1.md",
        "table1.csv",
        "application_point.md",
        "baseline_variants.md",
        "bearing_manoeuvre.csv",
        "bearing_lengths.csv",
        "bearing_painleve.csv",
    ],
)
def test_committed_results_are_what_the_code_produces(quick_out: tuple, name: str) -> None:
    # --quick only thins the speed sweep; these files do not depend on it.
    out, _ = quick_out
    committed = ROOT / "results" / name
    assert committed.read_text(encoding="utf-8") == (out / name).read_text(encoding="utf-8"), (
        f"results/{name} is stale: run `prismatic-arm benchmark`"
    )


def test_the_speed_sweep_shows_the_claim(quick_out: tuple) -> None:
    out, _ = quick_out
    rows = list(csv.DictReader((out / "speed_sweep.csv").open(encoding="utf-8")))
    at = {(float(r["s"]), float(r["I_C3"])): r for r in rows}
    slow, fast = at[(0.25, 0.15)], at[(4.0, 0.15)]
    # Low speed: the application point stays within 1 mm of the slider's centre and the slider
    # takes < 1 % of the joint-A torque; 16x faster it moves by more than the link's length.
    assert float(slow["peak_offset_m"]) < 1e-3 and float(slow["inertial_share"]) < 0.01
    assert float(fast["peak_offset_m"]) > 0.1 and float(fast["inertial_share"]) > 0.3
    # Accelerations scale as s²: so does the offset while N is still mostly gravity's.
    ratio = float(at[(1.0, 0.15)]["peak_offset_m"]) / float(slow["peak_offset_m"])
    assert ratio == pytest.approx(16.0, rel=0.05)
    # With gains scaled for speed, the relative increase of the settling time does not depend
    # on speed: the closed loop is invariant under t -> t / s, up to the 0.01 s output grid and
    # RK4's error, which grow with s (+272 % at s = 0.25, +268 % at s = 8).
    changes = [float(at[(s, 0.15)]["settling_change"]) for s in bm.QUICK_SPEEDS]
    assert max(changes) - min(changes) < 0.05 and min(changes) > 2.5


def test_figures_are_skipped_with_a_message_without_matplotlib(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    lines: list[str] = []
    assert results.write_figures(tmp_path, [], [], progress=lines.append) == []
    assert "matplotlib is not installed" in lines[0] and "[plot]" in lines[0]
    assert not list(tmp_path.iterdir())


def test_help_and_module_entry_point() -> None:
    for cmd in (
        [sys.executable, "-m", "prismatic_arm", "--help"],
        [sys.executable, "-m", "prismatic_arm", "benchmark", "--help"],
    ):
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60, cwd=ROOT)
        assert proc.returncode == 0, proc.stderr
        assert "benchmark" in proc.stdout
    assert "--out" in proc.stdout and "--quick" in proc.stdout


def test_evaluate_prints_the_protocol_s_summary_paired_with_the_baseline(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from prismatic_arm.controllers import LAW_ENV_KWARGS, BrakingController, PDBaseline

    env_id, n, steps = "PrismaticArm-IC3-0.05-v0", 3, 200
    argv = ["evaluate", env_id, "--controller", "braking", "--split", "validation"]
    argv += ["--episodes", str(n), "--max-episode-steps", str(steps)]
    assert main(argv) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["env_kwargs"] == {**LAW_ENV_KWARGS, "controller": "exact"}
    # The same numbers as the protocol's own calls.
    run = {"split": "validation", "n_episodes": n, "max_episode_steps": steps}
    mine = protocol.run_split(
        lambda env: BrakingController(env), env_id, env_kwargs=LAW_ENV_KWARGS, **run
    )
    base = protocol.run_split(
        lambda env: PDBaseline(env), env_id, env_kwargs=protocol.BASELINE_ENV_KWARGS, **run
    )
    want = protocol.summarize(protocol.compare(mine, base))
    for key, value in want.items():
        assert got[key] == (value if math.isfinite(value) else str(value)), key
    # The baseline itself, on the paper's manoeuvre: every episode the same one.
    assert main(["evaluate", env_id, "--paper"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert paper["episodes"] == 1.0  # one manoeuvre: once
    assert paper["success"] == 1.0 and paper["median_ratio"] == 1.0
    assert paper["median_settling_time"] == paper["baseline_median_settling_time"]


#: User errors: each ends in one line on stderr and exit status 2.
USER_ERRORS = [
    (["evaluate", "NoSuchId-v0"], "unknown env id 'NoSuchId-v0'"),
    (["evaluate", "CartPole-v1"], "not a prismatic-arm id"),
    (["evaluate", "PrismaticArm-v0", "--seed", "-1"], "unrecognized arguments: --seed -1"),
    (["evaluate", "PrismaticArm-v0", "--episodes", "0"], "--episodes: must be an integer in"),
    (["evaluate", "PrismaticArm-v0", "--episodes", "1001"], "--episodes: must be an integer"),
    (["evaluate", "PrismaticArm-v0", "--controller", "pid"], "invalid choice: 'pid'"),
    (["evaluate", "PrismaticArm-v0", "--max-episode-steps", "0"], "--max-episode-steps"),
    (["evaluate", "PrismaticArm-v0", "--env-kwarg", "m3=-1"], "m3 must be"),
    (["evaluate", "PrismaticArm-v0", "--env-kwarg", "nope=1"], "unknown make keyword(s) nope"),
    (["evaluate", "PrismaticArm-v0", "--env-kwarg", "m3"], "expected KEY=VALUE"),
    (
        ["evaluate", "PrismaticArm-v0", "--controller", "braking", "--law", "paper"],
        "compensates gravity exactly",
    ),
    (
        [
            "evaluate",
            "PrismaticArm-v0",
            "--controller",
            "scheduled",
            "--env-kwarg",
            "action_mode='effort'",
        ],
        "action_mode='residual'",
    ),  # fmt: skip
    (["no-such-command"], "invalid choice: 'no-such-command'"),
    (["evaluate"], "the following arguments are required: env_id"),
]


@pytest.mark.parametrize(("argv", "message"), USER_ERRORS)
def test_a_user_error_ends_in_one_line_and_status_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("prismatic-arm: error: "), err
    assert message in err


def test_an_unwritable_out_folder_is_a_user_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    afile = tmp_path / "a-file"
    afile.write_text("", encoding="utf-8")
    for out in (afile, afile / "below"):
        assert main(["benchmark", "--out", str(out), "--quick"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"--out {out}" in err, err
    assert afile.read_text(encoding="utf-8") == ""  # nothing written


def test_debug_shows_the_traceback_and_a_fault_still_raises(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from prismatic_arm.cli import UsageError

    with pytest.raises(UsageError, match="unknown env id"):
        main(["--debug", "evaluate", "NoSuchId-v0"])
    monkeypatch.setenv("PRISMATIC_ARM_DEBUG", "1")
    with pytest.raises(UsageError, match="--episodes"):
        main(["evaluate", "PrismaticArm-v0", "--episodes", "0"])
    monkeypatch.delenv("PRISMATIC_ARM_DEBUG")

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("a fault of the program")

    monkeypatch.setattr(protocol, "run_split", broken)
    with pytest.raises(RuntimeError, match="a fault"):  # not a user's error: it raises
        main(["evaluate", "PrismaticArm-v0", "--episodes", "1"])


def test_the_command_line_exits_2_with_one_line() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "prismatic_arm", "evaluate", "NoSuchId-v0"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().splitlines()[-1].startswith("prismatic-arm: error: unknown env id")
    assert len([line for line in proc.stderr.splitlines() if "numba" not in line]) == 1
