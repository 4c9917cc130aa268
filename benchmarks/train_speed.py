"""PPO training throughput on the native vector env against SB3's DummyVecEnv, in one run.

From the repository root, with the ``sb3`` extra::

    python benchmarks/train_speed.py            # 3 rounds of 65,536 steps per kind
    python benchmarks/train_speed.py --quick    # 1 round of 16,384 steps

Each round trains PPO with ``agents/hyperparams/ppo.yml`` (16 envs, the committed wrappers, one
torch thread) on ``PrismaticArm-RandomIC3-v0`` in residual mode, once on
``prismatic_arm.sb3.NativeVecEnv`` and once on ``DummyVecEnv`` of 16 single envs, interleaved,
with no evaluation; the rate is ``agents/train.py``'s ``steps_per_s`` (steps over the wall time of
``model.learn``: environment and network together). Prints the best rate of each kind and their
ratio; writes nothing.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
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
    args = p.parse_args()
    rounds, steps = (1, 16_384) if args.quick else (3, 65_536)
    best = {"native": 0.0, "dummy": 0.0}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            for kind in best:
                x = rate(kind, steps, Path(tmp) / f"{kind}{r}")
                print(f"round {r}: {kind:<6} {x:,.0f} steps/s", flush=True)
                best[kind] = max(best[kind], x)
    print(
        f"PPO training steps/s: native {best['native']:,.0f}, DummyVecEnv {best['dummy']:,.0f}, "
        f"native / dummy = {best['native'] / best['dummy']:.2f}"
    )


if __name__ == "__main__":
    main()
