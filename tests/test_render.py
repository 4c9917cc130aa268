"""Rendering: headless rgb_array frames, what they show, and the human mode's headless fallback."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import prismatic_arm
from prismatic_arm import render
from prismatic_arm.env import PrismaticArmEnv

ZERO = np.zeros(3, dtype=np.float32)
GEOMETRY = {"L1": 0.1, "L2": 0.1, "q3_min": 0.0, "q3_max": 0.125}


def _force_pixels(frame: np.ndarray) -> np.ndarray:
    """Mask of pixels drawn in the normal-force colour."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (r > 180) & (g < 80) & (b < 80)


@pytest.mark.parametrize("vid", prismatic_arm.VARIANT_IDS)
def test_rgb_array_frame_is_uint8_hw3_and_follows_the_state(vid: str) -> None:
    env = gym.make(vid, render_mode="rgb_array", action_mode="residual")
    env.reset(seed=0)
    f0 = env.render()
    assert isinstance(f0, np.ndarray) and f0.dtype == np.uint8
    assert f0.shape == (render.FRAME_SIZE, render.FRAME_SIZE, 3)
    for _ in range(100):
        env.step(ZERO)
    f1 = env.render()
    assert f1 is not None and f1.shape == f0.shape
    assert np.count_nonzero(np.any(f0 != f1, axis=-1)) > 500
    # Same state, same frame.
    np.testing.assert_array_equal(f1, env.render())


def test_normal_force_arrow_sits_at_the_application_point() -> None:
    state = np.array([0.5, 1.0, 0.06, 0.0, 0.0, 0.0])
    q1, q2 = state[0], state[1]
    p = 0.03  # away from the slider at q3 = 0.06, to see that the arrow starts at p
    frame = render.render_frame(state, N=1.0, p=p, target=None, **GEOMETRY)
    mask = _force_pixels(frame)
    assert mask.sum() > 50
    # The arrow starts at P = A + p i2 and points along +j2 (N > 0).
    P = np.array([0.1 * math.cos(q1) + p * math.cos(q2), 0.1 * math.sin(q1) + p * math.sin(q2)])
    j2 = np.array([-math.sin(q2), math.cos(q2)])
    reach = 0.1 + 0.125 + render._SLIDER_HALF_LENGTH
    half = 1.12 * reach
    scale = render.FRAME_SIZE / (2 * half)
    rows, cols = np.nonzero(mask)
    xy = np.stack([(cols + 0.5) / scale - half, half - (rows + 0.5) / scale], axis=1)
    along = (xy - P) @ j2
    across = (xy - P) @ np.array([j2[1], -j2[0]])
    assert np.all(along > -0.004) and np.all(np.abs(across) < 0.01)
    assert along.max() == pytest.approx(render.FORCE_SCALE * 1.0, abs=0.004)
    # Negative N flips the arrow; undefined p draws none.
    flipped = _force_pixels(render.render_frame(state, N=-1.0, p=p, target=None, **GEOMETRY))
    rows, cols = np.nonzero(flipped)
    xy = np.stack([(cols + 0.5) / scale - half, half - (rows + 0.5) / scale], axis=1)
    assert ((xy - P) @ j2).min() < -0.03
    none = render.render_frame(state, N=1e-13, p=math.nan, target=None, **GEOMETRY)
    assert _force_pixels(none).sum() == 0


def _contact_pixels(frame: np.ndarray) -> np.ndarray:
    """Mask of pixels drawn in the contact-force colour (purple)."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return (r > 90) & (r < 140) & (g < 80) & (b > 150)


def test_bearing_contact_forces_sit_at_the_bearing_ends_and_point_their_own_way() -> None:
    state = np.array([0.5, 1.0, 0.06, 0.0, 0.0, 0.0])
    q1, q2, q3 = state[:3]
    ell = 0.03
    frame = render.render_frame(state, N=0.5, p=0.08, bearing=(ell, -0.4, 0.9), **GEOMETRY)
    mask = _contact_pixels(frame)
    assert mask.sum() > 30
    reach = 0.1 + 0.125 + ell / 2
    half = 1.12 * reach
    scale = render.FRAME_SIZE / (2 * half)
    rows, cols = np.nonzero(mask)
    xy = np.stack([(cols + 0.5) / scale - half, half - (rows + 0.5) / scale], axis=1)
    A = np.array([0.1 * math.cos(q1), 0.1 * math.sin(q1)])
    i2 = np.array([math.cos(q2), math.sin(q2)])
    j2 = np.array([-i2[1], i2[0]])
    along_rod = (xy - A) @ i2 - q3
    across = (xy - A) @ j2
    rear, front = along_rod < 0, along_rod > 0
    # N1 < 0 at q3 - l/2 points to -j2, N2 > 0 at q3 + l/2 to +j2, each on the force scale.
    assert np.all(np.abs(np.abs(along_rod) - ell / 2) < 0.006)
    assert across[rear].min() == pytest.approx(-render.FORCE_SCALE * 0.4, abs=0.004)
    assert across[front].max() == pytest.approx(render.FORCE_SCALE * 0.9, abs=0.004)
    # Without bearing friction no contact forces are drawn.
    plain = render.render_frame(state, N=0.5, p=0.08, **GEOMETRY)
    assert _contact_pixels(plain).sum() == 0


def test_env_and_vector_env_draw_the_contact_forces_under_bearing_friction() -> None:
    from prismatic_arm.vector import PrismaticArmVectorEnv

    kw = {"I_C3": 0.15, "friction": "bearing", "action_mode": "residual",
          "render_mode": "rgb_array"}  # fmt: skip
    env = PrismaticArmEnv(**kw)  # type: ignore[arg-type]
    vec = PrismaticArmVectorEnv(1, **kw)  # type: ignore[arg-type]
    env.reset(seed=4)
    vec.reset(seed=4)
    # Right after a reset both draw the forces at the initial state, through one path.
    first = env.render()
    assert first is not None and _contact_pixels(first).sum() > 10
    np.testing.assert_array_equal(first, vec.render()[0])
    env.step(ZERO)
    vec.step(ZERO[None])
    frame = env.render()
    assert frame is not None and _contact_pixels(frame).sum() > 10
    np.testing.assert_array_equal(frame, vec.render()[0])


def test_render_without_mode_warns_and_returns_none() -> None:
    env = PrismaticArmEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render"):
        assert env.render() is None


def test_render_right_after_reset_shows_the_initial_normal_force() -> None:
    env = PrismaticArmEnv(render_mode="rgb_array")
    env.reset(seed=0)
    assert _force_pixels(env.render()).sum() > 20  # type: ignore[arg-type]


def _headless(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(render.sys, "platform", "linux")


def test_human_mode_without_a_display_warns_once_and_shows_nothing(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    _headless(monkeypatch)
    env = PrismaticArmEnv(render_mode="human")  # made headless: the check is at the first frame
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env.reset(seed=0)  # renders a first frame
        assert env.render() is None
        env.step(ZERO)
    assert len(caught) == 1 and "no display" in str(caught[0].message)
    assert env._viewer is None
    env.close()
    # The window itself still refuses to open without a display, naming it.
    with pytest.raises(RuntimeError, match="display"):
        render.HumanViewer(50)


def test_check_env_with_default_arguments_passes_headless(monkeypatch: pytest.MonkeyPatch) -> None:
    """Gymnasium's check_env makes the env once per render mode (human included) and renders."""
    _headless(monkeypatch)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make("PrismaticArm-v0").unwrapped)
    assert [str(w.message) for w in caught if "no display" not in str(w.message)] == []
    assert len(caught) == 1


def test_human_mode_shows_frames_through_matplotlib(monkeypatch: pytest.MonkeyPatch) -> None:
    import matplotlib

    matplotlib.use("Agg")  # a display is faked below; Agg draws the same figure off-screen
    monkeypatch.setenv("DISPLAY", ":99")
    import matplotlib.pyplot as plt

    monkeypatch.setattr(plt, "pause", lambda _s: None)
    env = PrismaticArmEnv(render_mode="human")
    env.reset(seed=0)
    assert env.render() is None
    env.step(ZERO)
    viewer = env._viewer
    assert viewer is not None and viewer._im is not None
    shown = np.asarray(viewer._im.get_array())
    assert shown.shape == (render.FRAME_SIZE, render.FRAME_SIZE, 3)
    env.close()
    assert env._viewer is None
