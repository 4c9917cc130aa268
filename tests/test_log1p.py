"""The task's branch-free log1p (``prismatic_arm._log1p``) against glibc's, over its domain."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from prismatic_arm._log1p import log1p


@njit
def _log1p_all(x, out):  # type: ignore[no-untyped-def]
    # A loop over an array, as the reward's callers run it (and LLVM may vectorize).
    for i in range(x.shape[0]):
        out[i] = log1p(x[i])


def test_log1p_is_within_one_ulp_of_libm_and_mostly_equal() -> None:
    rng = np.random.default_rng(0)
    # The reward's range (|e| / b up to about 3.2e3), the no-reduction threshold near
    # sqrt(2) - 1, the powers of two where the reduction's k steps, and the whole float range.
    edges = np.ldexp(1.0, np.arange(-60, 1000))
    xs = np.concatenate(
        [
            rng.uniform(0.0, 1.0, 50000),
            rng.uniform(0.0, 4000.0, 50000),
            rng.uniform(0.41, 0.42, 20000),
            10.0 ** rng.uniform(-320.0, 308.0, 50000),
            edges,
            np.nextafter(edges, 0.0),
            np.nextafter(edges, np.inf),
            [0.0, 5e-324, 2.0**-53, 2.0**-54, 1.0, math.e - 1.0, 1e308, np.finfo(float).max],
        ]
    )
    got = np.empty_like(xs)
    _log1p_all(xs, got)
    ref = np.log1p(xs)
    ulps = np.abs(got - ref) / np.spacing(ref)
    assert ulps.max() <= 1.0, xs[np.argmax(ulps)]
    assert np.mean(got == ref) > 0.9
    # Where log1p(x) rounds to x, it is x; and log1p(0) is 0 exactly.
    tiny = xs < 2.0**-53
    np.testing.assert_array_equal(got[tiny], xs[tiny])


def test_log1p_of_nan_and_infinity() -> None:
    got = np.empty(3)
    _log1p_all(np.array([np.nan, np.inf, 0.0]), got)
    assert np.isnan(got[0]) and got[1] == np.inf and got[2] == 0.0


def test_log1p_runs_as_python_with_the_same_results(monkeypatch: pytest.MonkeyPatch) -> None:
    # With NUMBA_DISABLE_JIT (benchmarks/event_counts.py) the bit casts are struct's.
    from prismatic_arm import _log1p as m

    monkeypatch.setattr(m, "_bits", m._bits_py)
    monkeypatch.setattr(m, "_from_bits", m._from_bits_py)
    rng = np.random.default_rng(1)
    xs = np.concatenate([rng.uniform(0.0, 4000.0, 300), [0.0, 1e-300, 0.41421, 1e308]])
    got = np.empty_like(xs)
    _log1p_all(xs, got)
    for x, want in zip(xs.tolist(), got.tolist(), strict=True):
        assert m._from_bits_py(m._bits_py(x)) == x
        assert m.log1p.py_func(x) == want, x
