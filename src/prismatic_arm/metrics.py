"""Step-response metrics on a sampled error signal: overshoot and settling time.

Definitions (the paper's Table 1, read as in the paper's READING-NOTES.md, beside the
paper outside this repository), for each coordinate i of an error
signal e_i(t_k) = q_i(t_k) - q_if sampled on a uniform grid t_k = k dt, k = 0 .. K-1:

* **overshoot**: the largest excursion past the target in the direction of travel,
  ``max_k max(0, -sign(e_i(0)) e_i(t_k))``. An overdamped response gives 0. Where the signal
  starts on its target (``e_i(0) = 0``) there is no direction of travel and every departure counts:
  the overshoot is ``max_k |e_i(t_k)|``.
* **settling time**: the first grid time from which ``|e_i|`` stays below the band ``b_i`` to the
  end of the signal, i.e. one grid step after the last sample with ``|e_i| >= b_i``:
  ``(k_last + 1) dt``; ``0`` if no sample violates the band; ``inf`` (not NaN) if the last sample
  still violates it (the response did not settle within the signal). A non-finite sample counts
  as a violation.

The metrics are computed *streaming*: :func:`accumulate_row` folds one sample into a small
accumulator (``N_ACC`` floats per signal), :func:`finalize` reads the metrics from it. The env and
the vector env fold each control step's errors in their compiled step (O(1) memory, whatever the
horizon); :func:`response_metrics` runs the same fold over a recorded signal. There is one
definition of each metric, in :func:`accumulate_row` and :func:`finalize`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from prismatic_arm._jit import F8, F8_2, entries, jit
from prismatic_arm.scenario import SETTLING_BAND

# Accumulator layout for a 3-coordinate signal (the arm's q1, q2, q3).
ACC_SIGN0 = 0  # (3) sign(e_i(0)); -sign is the direction of travel
ACC_OVERSHOOT = 3  # (3) running overshoot, rad, rad, m
ACC_LAST = 6  # (3) index of the last sample outside the band, -1 if none yet
ACC_COUNT = 9  # number of samples folded so far
N_ACC = 10

_jit = jit(fastmath=False, _nrt=False)
# Inlined by LLVM into the env's step, which folds every row's errors every step.
_jit_inline = jit(fastmath=False, _nrt=False, forceinline=True)


@_jit_inline
def accumulate_row(acc, e, band):  # type: ignore[no-untyped-def]
    """Fold one sample ``e`` (3,) into the accumulator ``acc`` (N_ACC,) with ``band`` (3,).

    A zeroed accumulator (``acc[ACC_COUNT] == 0``) starts a new signal with this sample.
    """
    k = acc[ACC_COUNT]
    for j in range(3):
        ej = e[j]
        if k == 0.0:
            acc[ACC_SIGN0 + j] = 1.0 if ej > 0.0 else (-1.0 if ej < 0.0 else 0.0)
            acc[ACC_OVERSHOOT + j] = 0.0
            acc[ACC_LAST + j] = -1.0
        s = acc[ACC_SIGN0 + j]
        excursion = abs(ej) if s == 0.0 else -s * ej
        if excursion > acc[ACC_OVERSHOOT + j]:
            acc[ACC_OVERSHOOT + j] = excursion
        if not abs(ej) < band[j]:
            acc[ACC_LAST + j] = k
    acc[ACC_COUNT] = k + 1.0


@_jit
def finalize(acc, dt, overshoot, settling_time):  # type: ignore[no-untyped-def]
    """Write overshoot (3,) and settling time (3,) [s] of the folded signal; ``dt`` in s."""
    count = acc[ACC_COUNT]
    for j in range(3):
        overshoot[j] = acc[ACC_OVERSHOOT + j]
        last = acc[ACC_LAST + j]
        if last < 0.0:
            settling_time[j] = 0.0
        elif last == count - 1.0:
            settling_time[j] = math.inf
        else:
            settling_time[j] = (last + 1.0) * dt


@_jit
def _fold_signal(errors, band, acc):  # type: ignore[no-untyped-def]
    for k in range(errors.shape[0]):
        accumulate_row(acc, errors[k], band)


def response_metrics(
    errors: ArrayLike, dt: float, band: ArrayLike = SETTLING_BAND
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(overshoot, settling_time), each (3,), of a recorded error signal ``errors`` (K, 3).

    ``errors`` in rad, rad, m on a uniform grid of step ``dt`` [s] starting at t = 0; ``band``
    (3,) in the same units. Settling times are in s, ``inf`` where the last sample is outside the
    band.
    """
    e = np.ascontiguousarray(errors, dtype=np.float64)
    if e.ndim != 2 or e.shape[1] != 3 or e.shape[0] == 0:
        raise ValueError(f"errors must have shape (K, 3) with K >= 1, got {e.shape}")
    b = np.ascontiguousarray(band, dtype=np.float64)
    if b.shape != (3,) or not np.all(b > 0.0):
        raise ValueError(f"band must be 3 positive numbers, got {band!r}")
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be a positive finite number of seconds, got {dt!r}")
    acc = np.zeros(N_ACC)
    entry._fold_signal(e, b, acc)
    overshoot = np.empty(3)
    settling = np.empty(3)
    entry.finalize(acc, float(dt), overshoot, settling)
    return overshoot, settling


#: The functions Python calls: compiled at install where current, else on first use
#: (:func:`prismatic_arm._jit.entries`).
entry = entries(
    globals(),
    finalize=f"void({F8}, float64, {F8}, {F8})",
    _fold_signal=f"void({F8_2}, {F8}, {F8})",
)
