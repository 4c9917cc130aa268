"""PPO training throughput on the native vector env against SB3's DummyVecEnv, in one run.

From the repository root, with the ``sb3`` extra::

    python benchmarks/train_speed.py            # 3 rounds of 65,536 steps per kind
    python benchmarks/train_speed.py --quick    # 1 round of 16,384 steps

Each round trains PPO with ``agents/hyperparams/ppo.yml`` (16 envs, the committed wrappers, one
torch thread) on ``PrismaticArm-RandomIC3-v0`` in residual mode, once on
``prismatic_arm.sb3.NativeVecEnv`` and once on ``DummyVecEnv`` of 16 single envs, interleaved,
with no evaluation; the rate is ``agents/train.py``'s ``steps_per_s`` (steps over the wall time of
``model.learn``: environment and network together). Prints the best rate of each kind and their
ratio, and writes them, with every round, to ``results/train_speed.md`` (``--out``; ``--quick``
writes nothing unless given ``--out``).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from agents import common, train  # noqa: E402

ENV_KWARGS = ["action_mode:residual", "residual_scale:0.35", "max_episode_steps:500"]


def rate(kind: str, steps: int, out: Path) -> float:
    argv = ["--algo", "ppo", "--env", "PrismaticArm-RandomIC3-v0", "-n", str(steps)]
    argv += ["--eval-freq", "0", "--save-freq", "0", "--no-progress", "--vec-env", kind]
    argv += ["--out", str(out), "--env-kwargs", *ENV_KWARGS]
    run = train.main(argv)
    return float(common.load_config(run)["steps_per_s"])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", type=Path, default=None, help="default: results/train_speed.md")
    args = p.parse_args()
    rounds, steps = (1, 16_384) if args.quick else (3, 65_536)
    out = args.out if args.out is not None or args.quick else ROOT / "results" / "train_speed.md"
    started, load0 = time.strftime("%Y-%m-%d %H:%M:%S"), os.getloadavg()[0]
    rates: dict[str, list[float]] = {"native": [], "dummy": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            for kind, got in rates.items():
                got.append(rate(kind, steps, Path(tmp) / f"{kind}{r}"))
                print(f"round {r}: {kind:<6} {got[-1]:,.0f} steps/s", flush=True)
    best = {kind: max(got) for kind, got in rates.items()}
    summary = (
        f"PPO training steps/s: native {best['native']:,.0f}, DummyVecEnv {best['dummy']:,.0f}, "
        f"native / dummy = {best['native'] / best['dummy']:.2f}"
    )
    print(summary)
    if out is None:
        return
    each = [n / d for n, d in zip(rates["native"], rates["dummy"], strict=True)]
    lines = [
        "# PPO training throughput",
        "",
        f"Measured by `python benchmarks/train_speed.py` on {started} (load average {load0:.1f} "
        f"at the start, {os.getloadavg()[0]:.1f} at the end): {rounds} interleaved rounds of "
        f"{steps:,} steps per kind, PPO with `agents/hyperparams/ppo.yml` on "
        "`PrismaticArm-RandomIC3-v0`, residual mode, one torch thread. Steps/s of `model.learn`.",
        "",
        "| round | native vector env, steps/s | `DummyVecEnv`, steps/s | native / dummy |",
        "|---|---|---|---|",
        *[
            f"| {r} | {n:,.0f} | {d:,.0f} | {x:.2f} |"
            for r, (n, d, x) in enumerate(zip(rates["native"], rates["dummy"], each, strict=True))
        ],
        f"| best | {best['native']:,.0f} | {best['dummy']:,.0f} "
        f"| {best['native'] / best['dummy']:.2f} |",
        "",
    ]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
