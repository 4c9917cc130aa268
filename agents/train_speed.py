"""Training steps per second of one configuration: this checkout's agents/ against another
version's, in interleaved rounds of one run.

From the repository root, with the ``sb3`` extra::

    git archive <commit> agents | tar -x -C /tmp/before     # the other version's agents/
    python agents/train_speed.py --against /tmp/before      # ppo_braking.yml, 3 rounds each

Each round trains PPO (``--conf``, default ``agents/hyperparams/ppo_braking.yml``: the headline
configuration's entry, 128 sub-envs of the native vector env, the braking law's features) on
``PrismaticArm-RandomIC3-v0`` in residual mode for ``--steps`` steps with no validation and no
checkpoints, in a fresh process of each version in turn (the other one with ``--vec-env
native`` where its ``train.py`` has that option), both on the installed package; the rate is
``train.py``'s ``steps_per_s`` (steps over the wall time of ``model.learn``: env, features and
network together). Prints every round's rates and the best of each version.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
ENV_KWARGS = ["action_mode:residual", "residual_scale:0.35", "max_episode_steps:500"]


def rate(tree: Path, conf: Path, steps: int, out: Path) -> float:
    """``steps_per_s`` of one training run of the ``agents/`` in ``tree``."""
    script = tree / "agents" / "train.py"
    argv = [sys.executable, str(script), "--algo", "ppo", "--env", "PrismaticArm-RandomIC3-v0"]
    argv += ["-n", str(steps), "--conf-file", str(conf), "--eval-freq", "0", "--save-freq", "0"]
    argv += ["--no-progress", "--out", str(out), "--env-kwargs", *ENV_KWARGS]
    if "--vec-env" in script.read_text():
        argv += ["--vec-env", "native"]
    subprocess.run(argv, check=True, cwd=tree, capture_output=True)
    return float(yaml.safe_load((out / "config.yml").read_text())["steps_per_s"])


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--against", type=Path, required=True, help="a folder holding another agents/")
    p.add_argument("--conf", type=Path, default=ROOT / "agents" / "hyperparams" / "ppo_braking.yml")
    p.add_argument("--steps", type=int, default=32_768, help="steps per round (2 rollouts)")
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args(argv)
    trees = {"this": ROOT, "other": args.against.resolve()}
    rates: dict[str, list[float]] = {k: [] for k in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name, tree in trees.items():
                rates[name].append(
                    rate(tree, args.conf.resolve(), args.steps, Path(tmp) / f"{name}{r}")
                )
                print(f"round {r}: {name:<5} {rates[name][-1]:,.0f} steps/s", flush=True)
    best = {k: max(v) for k, v in rates.items()}
    print(
        f"best: this {best['this']:,.0f} steps/s, other {best['other']:,.0f} steps/s, "
        f"this / other = {best['this'] / best['other']:.2f}"
    )


if __name__ == "__main__":
    main()
