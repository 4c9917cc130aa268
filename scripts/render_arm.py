"""Render the README's animation: the baseline settling the arm on the paper's manoeuvre.

    .venv/bin/python scripts/render_arm.py [--out docs/_static/arm.gif]

The env draws each frame itself (``render_mode="rgb_array"``, ``prismatic_arm.render``): the arm,
the target pose as a pale ghost, and the normal force ``N`` at its application point ``p``. The
controller is the built-in PD law with gravity and friction compensation (residual mode, a zero
residual), on ``PrismaticArm-IC3-0.05-v0``. Needs Pillow (a dependency of matplotlib: the
``plot`` extra) to write the GIF.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import prismatic_arm  # noqa: F401  (registers the ids)
from prismatic_arm.variants import PAPER_MANOEUVRE

ROOT = Path(__file__).resolve().parents[1]
#: The part of the frame that the manoeuvre passes through (left, top, right, bottom, as shares
#: of the frame centred on the fixed joint O): the arm works in the upper right quadrant.
CROP = (0.40, 0.04, 0.96, 0.60)


def frames(env_id: str, seconds: float, every: int, size: int) -> tuple[list[np.ndarray], float]:
    """Frames of one episode of the baseline, one every ``every`` control steps, and the env's
    control period (s)."""
    from PIL import Image

    env = gym.make(env_id, action_mode="residual", render_mode="rgb_array", **PAPER_MANOEUVRE)
    env.reset(seed=0)
    dt = env.unwrapped.dt
    out = []
    for k in range(round(seconds / dt) + 1):
        if k % every == 0:
            image = Image.fromarray(env.render())
            w, h = image.size
            box = (round(CROP[0] * w), round(CROP[1] * h), round(CROP[2] * w), round(CROP[3] * h))
            frame = image.crop(box).resize((size, size), Image.LANCZOS)
            out.append(np.asarray(frame))
        _, _, terminated, truncated, _ = env.step(np.zeros(3, dtype=np.float32))
        if terminated or truncated:
            break
    env.close()
    return out, dt


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "_static" / "arm.gif")
    parser.add_argument("--env-id", default="PrismaticArm-IC3-0.05-v0")
    parser.add_argument("--seconds", type=float, default=10.0, help="length of the run, s")
    parser.add_argument("--every", type=int, default=10, help="control steps per frame")
    parser.add_argument("--size", type=int, default=260, help="frame size, pixels")
    args = parser.parse_args(argv)
    from PIL import Image

    arrays, dt = frames(args.env_id, args.seconds, args.every, args.size)
    images = [Image.fromarray(f) for f in arrays]
    # The frame interval is the simulated time between frames: the animation runs in real time.
    ms = round(1000 * args.every * dt)
    images[0].save(
        args.out, save_all=True, append_images=images[1:], duration=ms, loop=0, optimize=True
    )
    print(f"wrote {args.out} ({len(images)} frames)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
