"""Overshoot and settling time (metrics.py) against direct NumPy readings of the definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from prismatic_arm import metrics

DT = 0.01
BAND = np.array(metrics.SETTLING_BAND)


def _direct(e: np.ndarray, dt: float, band: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The definitions read literally, one coordinate at a time, vectorized over the signal."""
    over = np.empty(3)
    ts = np.empty(3)
    for j in range(3):
        s = np.sign(e[0, j])
        over[j] = np.max(np.abs(e[:, j])) if s == 0 else max(0.0, float(np.max(-s * e[:, j])))
        bad = np.flatnonzero(~(np.abs(e[:, j]) < band[j]))
        if bad.size == 0:
            ts[j] = 0.0
        elif bad[-1] == len(e) - 1:
            ts[j] = math.inf
        else:
            ts[j] = (bad[-1] + 1) * dt
    return over, ts


def _responses(seed: int) -> np.ndarray:
    """Damped responses from negative, positive and zero-free starts, (K, 3)."""
    rng = np.random.default_rng(seed)
    t = np.arange(1500) * DT
    e0 = rng.uniform(-0.5, 0.5, 3)
    zeta = rng.uniform(0.05, 1.5, 3)
    wn = rng.uniform(0.5, 4.0, 3)
    out = np.empty((t.size, 3))
    for j in range(3):
        if zeta[j] < 1.0:
            wd = wn[j] * math.sqrt(1.0 - zeta[j] ** 2)
            out[:, j] = (
                e0[j]
                * np.exp(-zeta[j] * wn[j] * t)
                * (np.cos(wd * t) + zeta[j] * wn[j] / wd * np.sin(wd * t))
            )
        else:
            out[:, j] = e0[j] * np.exp(-wn[j] * t) * (1.0 + wn[j] * t)
    return out


@pytest.mark.parametrize("seed", range(8))
def test_matches_direct_definitions(seed: int) -> None:
    e = _responses(seed)
    over, ts = metrics.response_metrics(e, DT)
    d_over, d_ts = _direct(e, DT, BAND)
    np.testing.assert_array_equal(over, d_over)
    np.testing.assert_array_equal(ts, d_ts)


def test_overdamped_gives_zero_overshoot_and_grid_settling_time() -> None:
    t = np.arange(1000) * DT
    e = np.stack([-0.3 * np.exp(-t), 0.2 * np.exp(-2 * t), -0.09 * np.exp(-3 * t)], axis=1)
    over, ts = metrics.response_metrics(e, DT)
    np.testing.assert_array_equal(over, 0.0)
    # One grid step after the last sample with |e| >= 1e-3.
    for j, (a, k) in enumerate(((0.3, 1.0), (0.2, 2.0), (0.09, 3.0))):
        last = int(np.flatnonzero(a * np.exp(-k * t) >= 1e-3)[-1])
        assert ts[j] == pytest.approx((last + 1) * DT, abs=1e-12)


def test_overshoot_is_past_the_target_in_the_direction_of_travel() -> None:
    # Starts below the target (e < 0), crosses it by 0.02, comes back: overshoot 0.02.
    e = np.array([[-0.5, 0.5, 0.0], [-0.1, 0.1, 0.0], [0.02, -0.03, 0.0], [0.0, 0.0, 0.0]])
    over, _ = metrics.response_metrics(e, DT)
    assert over[0] == 0.02
    assert over[1] == 0.03


def test_signal_starting_on_target_counts_every_departure() -> None:
    e = np.zeros((5, 3))
    e[2] = (0.004, -0.007, 0.0)
    over, ts = metrics.response_metrics(e, DT)
    np.testing.assert_array_equal(over, [0.004, 0.007, 0.0])
    np.testing.assert_array_equal(ts, [3 * DT, 3 * DT, 0.0])


def test_never_violated_is_zero_and_unsettled_is_inf() -> None:
    e = np.full((10, 3), 1e-4)
    e[-1, 1] = 2e-3  # the last sample is outside the band: not settled
    e[4, 2] = math.nan  # a non-finite sample counts as a violation
    _, ts = metrics.response_metrics(e, DT)
    assert ts[0] == 0.0
    assert ts[1] == math.inf
    assert ts[2] == pytest.approx(5 * DT)


def test_band_edge_is_outside() -> None:
    e = np.array([[1e-3, -1e-3, 0.5e-3], [0.0, 0.0, 0.0]])
    _, ts = metrics.response_metrics(e, DT)
    np.testing.assert_array_equal(ts, [DT, DT, 0.0])


def _fold(e: np.ndarray, dt: float, band: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The streaming fold the env runs: accumulate_row per sample, then finalize."""
    acc = np.zeros(metrics.N_ACC)
    for k in range(e.shape[0]):
        metrics.accumulate_row(acc, e[k], band)
    over = np.empty(3)
    ts = np.empty(3)
    metrics.finalize(acc, dt, over, ts)
    return over, ts


def _random_signal(seed: int) -> np.ndarray:
    """Random walks around the band, some coordinates starting exactly on the target, some
    samples exactly on the band's edge, (K, 3)."""
    rng = np.random.default_rng(100 + seed)
    k = int(rng.integers(1, 400))
    e = np.cumsum(rng.normal(0.0, 4e-4, (k, 3)), axis=0) * np.exp(-np.arange(k) / 150.0)[:, None]
    e[0, rng.random(3) < 0.3] = 0.0
    edge = rng.random((k, 3)) < 0.02
    e[edge] = np.copysign(BAND[np.nonzero(edge)[1]], rng.normal(size=int(edge.sum())))
    return e


@pytest.mark.parametrize("seed", range(8))
def test_streaming_fold_matches_direct_definitions(seed: int) -> None:
    # The fold the env and the vector env run, against the module docstring's definitions read
    # literally (_direct), not against response_metrics (which runs the same fold).
    for e in (_responses(seed), _random_signal(seed)):
        over, ts = _fold(e, DT, BAND)
        d_over, d_ts = _direct(e, DT, BAND)
        np.testing.assert_array_equal(over, d_over)
        np.testing.assert_array_equal(ts, d_ts)


def test_streaming_fold_on_hand_made_signals() -> None:
    b = BAND
    # q1: starts at -0.5, crosses by 0.02, settles after sample 2 -> overshoot 0.02, ts 3 dt.
    # q2: starts on target, one departure of -0.007 at sample 1 -> overshoot 0.007, ts 2 dt.
    # q3: inside the band throughout -> overshoot 0 (it moves away from the target, but stays
    # on the side it started), ts 0.
    e = np.array(
        [
            [-0.5, 0.0, 1e-4],
            [-0.1, -0.007, 2e-4],
            [0.02, 0.0, 3e-4],
            [0.5e-3, 0.0, 4e-4],
            [0.0, 0.0, 5e-4],
        ]
    )
    over, ts = _fold(e, DT, b)
    np.testing.assert_array_equal(over, [0.02, 0.007, 0.0])
    np.testing.assert_array_equal(ts, [3 * DT, 2 * DT, 0.0])
    np.testing.assert_array_equal((over, ts), _direct(e, DT, b))
    # The last sample outside the band (here: exactly on its edge) -> inf; a non-finite sample
    # counts as outside -> one grid step after it.
    e = np.full((6, 3), 1e-4)
    e[-1, 0] = b[0]
    e[2, 1] = math.nan
    e[3, 2] = math.inf
    _, ts = _fold(e, DT, b)
    np.testing.assert_array_equal(ts, [math.inf, 3 * DT, 4 * DT])
    np.testing.assert_array_equal(ts, _direct(e, DT, b)[1])


@pytest.mark.parametrize(
    ("errors", "dt", "band"),
    [
        (np.zeros((0, 3)), DT, BAND),
        (np.zeros((4, 2)), DT, BAND),
        (np.zeros(4), DT, BAND),
        (np.zeros((4, 3)), 0.0, BAND),
        (np.zeros((4, 3)), math.nan, BAND),
        (np.zeros((4, 3)), DT, (1e-3, 0.0, 1e-3)),
        (np.zeros((4, 3)), DT, (1e-3, 1e-3)),
    ],
)
def test_invalid_inputs_raise(errors: np.ndarray, dt: float, band: object) -> None:
    with pytest.raises(ValueError):
        metrics.response_metrics(errors, dt, band)  # type: ignore[arg-type]
