"""Drawing the arm: a small anti-aliased rasterizer in pure NumPy, and a matplotlib window.

:func:`render_frame` draws one state into a uint8 RGB image with no dependency beyond NumPy, so
``render_mode="rgb_array"`` works headless (CI, SubprocVecEnv workers, video recorders). It shows
link 1 (O to A), link 2 (from A, with the slider's travel as a thin rail), the slider (link 3)
centred at C3 = A + q3 i2, the target pose as a pale ghost, and the normal force N that link 2
exerts on the slider as an arrow along ±j2 from its application point P = A + p i2 (eq. 20),
of length proportional to |N| (capped at ``FORCE_ARROW_MAX``). Where p is undefined (|N| ~ 0) the
N arrow is left out. Under
bearing friction the slider is drawn as its bearing (length l) and the two contact forces N1, N2
at its ends, q3 ∓ l/2, as thinner arrows on the same scale: where the reaction leaves the
bearing they point to opposite sides.

The drawing always uses the physical chain geometry (A at the tip of link 1), whatever the
``kinematics`` reading used by the dynamics.

:class:`HumanViewer` shows frames in a matplotlib window for ``render_mode="human"``; it needs
matplotlib and a display, and says so clearly when either is missing.
"""

from __future__ import annotations

import math
import os
import sys
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Default image size, pixels (square).
FRAME_SIZE = 500
#: Arrow length per newton of normal force, m/N, and its cap, m.
FORCE_SCALE = 0.05
FORCE_ARROW_MAX = 0.09

_BACKGROUND = (0.97, 0.97, 0.95)
_GROUND = (0.45, 0.45, 0.45)
_LINK1 = (0.16, 0.33, 0.60)
_LINK2 = (0.20, 0.55, 0.45)
_RAIL = (0.70, 0.70, 0.70)
_SLIDER = (0.90, 0.55, 0.15)
_JOINT = (0.15, 0.15, 0.15)
_FORCE = (0.85, 0.10, 0.10)
_CONTACT = (0.45, 0.20, 0.70)
_GHOST = (0.82, 0.84, 0.88)

_SLIDER_HALF_LENGTH = 0.014  # m, along link 2
_SLIDER_HALF_WIDTH = 0.009  # m, across link 2
# Drawing radii (capsule half-thicknesses), m in the world; a ghost (target pose) draws its links
# and slider at _GHOST_SCALE of their sizes.
_LINK1_RADIUS = 0.006  # m
_LINK2_RADIUS = 0.0045  # m
_RAIL_RADIUS = 0.0015  # m, the slider's travel drawn along link 2
_JOINT_A_RADIUS = 0.004  # m, the joint A between links 1 and 2
_JOINT_O_RADIUS = 0.005  # m, the fixed joint O
_GROUND_HALF_WIDTH = 0.012  # m, the block under O
_GROUND_POST_RADIUS = 0.002  # m, the post from O down to the block
_FORCE_SHAFT_RADIUS = 0.0015  # m, the normal force arrow's shaft
_FORCE_HEAD_LENGTH = 0.012  # m, the arrow's head (at most half the arrow)
_FORCE_POINT_RADIUS = 0.0028  # m, the dot at the application point p
_CONTACT_SHAFT_RADIUS = 0.0010  # m, the shafts of the bearing's contact-force arrows
_GHOST_SCALE = 0.55  # 1, size of the ghost relative to the arm


class _Canvas:
    """A float RGB image with world-to-pixel mapping and anti-aliased primitives."""

    def __init__(self, size: int, half_extent: float, center: tuple[float, float]) -> None:
        self.size = size
        self.img = np.empty((size, size, 3), dtype=np.float64)
        self.img[:] = _BACKGROUND
        self.px_per_m = size / (2.0 * half_extent)
        self.cx = center[0] - half_extent
        self.cy = center[1] + half_extent

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        """(column, row) of the world point (x, y) in m; pixel centres at integer + 0.5."""
        return (x - self.cx) * self.px_per_m, (self.cy - y) * self.px_per_m

    def _region(self, xs: list[float], ys: list[float], pad: float) -> tuple[slice, slice] | None:
        c0 = max(int(math.floor(min(xs) - pad)), 0)
        c1 = min(int(math.ceil(max(xs) + pad)) + 1, self.size)
        r0 = max(int(math.floor(min(ys) - pad)), 0)
        r1 = min(int(math.ceil(max(ys) + pad)) + 1, self.size)
        if c0 >= c1 or r0 >= r1:
            return None
        return slice(r0, r1), slice(c0, c1)

    def _blend(
        self,
        rows: slice,
        cols: slice,
        alpha: NDArray[np.float64],
        color: tuple[float, float, float],
    ) -> None:
        a = alpha[..., None]
        patch = self.img[rows, cols]
        patch *= 1.0 - a
        patch += a * np.asarray(color)

    def capsule(
        self,
        p0: tuple[float, float],
        p1: tuple[float, float],
        radius_m: float,
        color: tuple[float, float, float],
    ) -> None:
        """A thick segment from p0 to p1 (world, m) with round ends of radius ``radius_m``."""
        x0, y0 = self.to_px(*p0)
        x1, y1 = self.to_px(*p1)
        r = max(radius_m * self.px_per_m, 0.5)
        reg = self._region([x0, x1], [y0, y1], r + 1.0)
        if reg is None:
            return
        rows, cols = reg
        yy, xx = np.mgrid[rows, cols]
        px = xx + 0.5 - x0
        py = yy + 0.5 - y0
        dx, dy = x1 - x0, y1 - y0
        ll = dx * dx + dy * dy
        t = np.clip((px * dx + py * dy) / ll, 0.0, 1.0) if ll > 0.0 else 0.0
        d = np.hypot(px - t * dx, py - t * dy)
        self._blend(rows, cols, np.clip(r + 0.5 - d, 0.0, 1.0), color)

    def polygon(self, pts: list[tuple[float, float]], color: tuple[float, float, float]) -> None:
        """A filled convex polygon with vertices ``pts`` (world, m), in either winding order."""
        px = [self.to_px(*p) for p in pts]
        xs = [p[0] for p in px]
        ys = [p[1] for p in px]
        reg = self._region(xs, ys, 1.0)
        if reg is None:
            return
        rows, cols = reg
        yy, xx = np.mgrid[rows, cols]
        qx = xx + 0.5
        qy = yy + 0.5
        area = sum(
            xs[i] * ys[(i + 1) % len(px)] - xs[(i + 1) % len(px)] * ys[i] for i in range(len(px))
        )
        orient = 1.0 if area > 0.0 else -1.0
        inside = np.full(qx.shape, np.inf)
        for i in range(len(px)):
            ax, ay = px[i]
            bx, by = px[(i + 1) % len(px)]
            ex, ey = bx - ax, by - ay
            n = math.hypot(ex, ey)
            if n == 0.0:
                continue
            # Signed distance to the edge's line, positive inside.
            dist = orient * (ex * (qy - ay) - ey * (qx - ax)) / n
            np.minimum(inside, dist, out=inside)
        self._blend(rows, cols, np.clip(inside + 0.5, 0.0, 1.0), color)

    def to_uint8(self) -> NDArray[np.uint8]:
        return np.clip(np.rint(self.img * 255.0), 0, 255).astype(np.uint8)


def _arm_points(
    L1: float, q1: float, q2: float, q3: float
) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float], tuple[float, float]]:
    """A, the unit vectors i2 and j2, and C3, in m."""
    a = (L1 * math.cos(q1), L1 * math.sin(q1))
    i2 = (math.cos(q2), math.sin(q2))
    j2 = (-i2[1], i2[0])
    c3 = (a[0] + q3 * i2[0], a[1] + q3 * i2[1])
    return a, i2, j2, c3


def _draw_arm(
    cv: _Canvas,
    L1: float,
    L2: float,
    q3_min: float,
    q3_max: float,
    q: tuple[float, float, float],
    ghost: bool,
    half_length: float = _SLIDER_HALF_LENGTH,
) -> None:
    a, i2, j2, c3 = _arm_points(L1, *q)
    s = _GHOST_SCALE if ghost else 1.0
    if not ghost:
        r0 = (a[0] + q3_min * i2[0], a[1] + q3_min * i2[1])
        r1 = (a[0] + q3_max * i2[0], a[1] + q3_max * i2[1])
        cv.capsule(r0, r1, _RAIL_RADIUS, _RAIL)
    tip = (a[0] + L2 * i2[0], a[1] + L2 * i2[1])
    cv.capsule((0.0, 0.0), a, _LINK1_RADIUS * s, _GHOST if ghost else _LINK1)
    cv.capsule(a, tip, _LINK2_RADIUS * s, _GHOST if ghost else _LINK2)
    hl, hw = half_length * s, _SLIDER_HALF_WIDTH * s
    corners = [
        (c3[0] + sl * hl * i2[0] + sw * hw * j2[0], c3[1] + sl * hl * i2[1] + sw * hw * j2[1])
        for sl, sw in ((-1, -1), (1, -1), (1, 1), (-1, 1))
    ]
    cv.polygon(corners, _GHOST if ghost else _SLIDER)
    if not ghost:
        cv.capsule(a, a, _JOINT_A_RADIUS, _JOINT)


def _arrow(
    cv: _Canvas,
    P: tuple[float, float],
    force: float,
    j2: tuple[float, float],
    shaft: float,
    color: tuple[float, float, float],
) -> None:
    """An arrow from P along sign(force) j2, of length FORCE_SCALE |force| (capped)."""
    length = min(FORCE_SCALE * abs(force), FORCE_ARROW_MAX)
    d = (math.copysign(1.0, force) * j2[0], math.copysign(1.0, force) * j2[1])
    head = min(_FORCE_HEAD_LENGTH, 0.5 * length)
    end = (P[0] + length * d[0], P[1] + length * d[1])
    base = (end[0] - head * d[0], end[1] - head * d[1])
    cv.capsule(P, base, shaft, color)
    w = 0.6 * head
    cv.polygon(
        [
            end,
            (base[0] - w * d[1], base[1] + w * d[0]),
            (base[0] + w * d[1], base[1] - w * d[0]),
        ],
        color,
    )


def render_frame(
    state: NDArray[np.float64],
    *,
    L1: float,
    L2: float,
    q3_min: float,
    q3_max: float,
    N: float,
    p: float,
    target: tuple[float, float, float] | NDArray[np.float64] | None = None,
    size: int = FRAME_SIZE,
    bearing: tuple[float, float, float] | None = None,
) -> NDArray[np.uint8]:
    """An RGB image (size, size, 3) uint8 of the arm at ``state`` (6,) (rad, rad, m, ...).

    ``N`` [N] and ``p`` [m from A along link 2] give the normal force arrow (skipped where p is
    not finite); ``target`` (q1f, q2f, q3f) draws a ghost of the target pose. ``bearing``
    (l [m], N1 [N], N2 [N]) draws the slider as a bearing of length l with its two contact
    forces (skipped where they are not finite). Lengths in m.
    """
    half = _SLIDER_HALF_LENGTH if bearing is None else 0.5 * bearing[0]
    reach = L1 + max(L2, q3_max, abs(q3_min)) + half
    cv = _Canvas(size, 1.12 * reach, (0.0, 0.0))
    # Ground: a small block under the fixed joint O.
    g = _GROUND_HALF_WIDTH
    cv.polygon([(-g, -0.4 * g), (g, -0.4 * g), (g, -1.6 * g), (-g, -1.6 * g)], _GROUND)
    cv.capsule((0.0, 0.0), (0.0, -0.4 * g), _GROUND_POST_RADIUS, _GROUND)
    if target is not None:
        _draw_arm(cv, L1, L2, q3_min, q3_max, (target[0], target[1], target[2]), True, half)
    q = (float(state[0]), float(state[1]), float(state[2]))
    _draw_arm(cv, L1, L2, q3_min, q3_max, q, ghost=False, half_length=half)
    cv.capsule((0.0, 0.0), (0.0, 0.0), _JOINT_O_RADIUS, _JOINT)
    a, i2, j2, c3 = _arm_points(L1, *q)
    if bearing is not None:
        for side, force in ((-1.0, bearing[1]), (1.0, bearing[2])):
            if math.isfinite(force) and force != 0.0:
                end = (c3[0] + side * half * i2[0], c3[1] + side * half * i2[1])
                _arrow(cv, end, force, j2, _CONTACT_SHAFT_RADIUS, _CONTACT)
    if math.isfinite(p) and math.isfinite(N) and N != 0.0:
        P = (a[0] + p * i2[0], a[1] + p * i2[1])
        _arrow(cv, P, N, j2, _FORCE_SHAFT_RADIUS, _FORCE)
        cv.capsule(P, P, _FORCE_POINT_RADIUS, _FORCE)
    return cv.to_uint8()


def display_available() -> bool:
    """Whether a window can be opened: a display on Linux/BSD; assumed on macOS and Windows."""
    if sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


class HumanViewer:
    """A matplotlib window that shows frames at up to ``fps`` frames per second."""

    def __init__(self, fps: float) -> None:
        try:
            import matplotlib.pyplot as plt
        except ImportError as exc:  # pragma: no cover - matplotlib is a test dependency
            from gymnasium.error import DependencyNotInstalled

            raise DependencyNotInstalled(
                'render_mode="human" needs matplotlib: pip install "prismatic-arm[plot]"'
            ) from exc
        if not display_available():
            raise RuntimeError(
                'render_mode="human" needs a display (neither DISPLAY nor WAYLAND_DISPLAY is '
                'set); use render_mode="rgb_array" to get frames headless'
            )
        self._plt = plt
        self._fps = fps
        self._fig: Any = None
        self._im: Any = None

    def show(self, frame: NDArray[np.uint8]) -> None:
        plt = self._plt
        if self._fig is None or not plt.fignum_exists(self._fig.number):
            plt.ion()
            self._fig, ax = plt.subplots(figsize=(5, 5))
            ax.set_axis_off()
            self._im = ax.imshow(frame)
            self._fig.tight_layout()
        else:
            self._im.set_data(frame)
        self._fig.canvas.draw_idle()
        plt.pause(1.0 / self._fps)

    def close(self) -> None:
        if self._fig is not None:
            self._plt.close(self._fig)
            self._fig = None
            self._im = None
