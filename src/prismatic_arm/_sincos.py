"""sin and cos of one angle, branch-free, for the kernel.

libm's ``sin`` and ``cos`` are calls, and a call in a loop keeps LLVM from vectorizing it (this
llvmlite has no SVML vector library). This is the algorithm of fdlibm/musl written without calls
or branches: the Cody–Waite reduction of ``__rem_pio2`` (two rounds, pi/2 in three pieces), the
minimax polynomials of ``__sin`` and ``__cos`` on [-pi/4, pi/4] (their tails evaluated by
Estrin's scheme), and the quadrant chosen by selects. Scalar code and vectorized loops run the
same operations and give the same bits.

Accuracy: within 1 ulp of glibc for |x| < 1e5 rad (``tests/test_block.py`` checks it), which
is what the kernel needs (an arm at 1e5 rad has turned 16,000 times). Beyond ~1e6 rad the
reduction is no longer exact and the error grows with |x|; NaN and infinities give NaN.
"""

from __future__ import annotations

from typing import Any

from prismatic_arm._jit import jit

_jit_inline: Any = jit(fastmath=False, _nrt=False, forceinline=True)

_INVPIO2 = 6.36619772367581382433e-01
_TOINT = 1.5 / 2.220446049250313e-16  # 1.5 * 2^52: adding and subtracting it rounds to integer
# pi/2 in pieces of 33 bits (fdlibm): fn * _PIO2_1 and fn * _PIO2_2 are exact while |fn| < 2^20.
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
# Minimax polynomials on [-pi/4, pi/4] (fdlibm k_sin.c, k_cos.c).
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@_jit_inline
def sincos(x):  # type: ignore[no-untyped-def]
    """(sin x, cos x)."""
    # x = fn pi/2 + (y0 + y1) with |y0 + y1| <= pi/4 (fdlibm __rem_pio2, its second round);
    # fn = x 2/pi rounded to nearest by the add-and-subtract trick (no call, no conversion).
    fn = (x * _INVPIO2 + _TOINT) - _TOINT
    r = x - fn * _PIO2_1
    w = fn * _PIO2_2
    t = r
    r = t - w
    w = fn * _PIO2_2T - ((t - r) - w)
    y0 = r - w
    y1 = (r - y0) - w
    # fn mod 4 as q in {-2, -1, 0, 1, 2}: q = fn - 4 round(fn / 4).
    q = fn - 4.0 * ((fn * 0.25 + _TOINT) - _TOINT)
    z = y0 * y0
    v = z * y0
    # The polynomials' tails by Estrin's scheme, not Horner's: a shorter chain of dependent
    # operations (the scalar stepper is latency-bound); they only correct the leading terms.
    z2 = z * z
    rs = (_S2 + z * _S3) + z2 * ((_S4 + z * _S5) + z2 * _S6)
    s = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * _S1)
    rc = z * ((_C1 + z * _C2) + z2 * ((_C3 + z * _C4) + z2 * (_C5 + z * _C6)))
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + (z * rc - y0 * y1))
    odd = (q == 1.0) | (q == -1.0)
    sin_x = c if odd else s
    cos_x = s if odd else c
    sin_x = -sin_x if (q == 2.0) | (q == -2.0) | (q == -1.0) else sin_x
    cos_x = -cos_x if (q == 1.0) | (q == 2.0) | (q == -2.0) else cos_x
    return sin_x, cos_x
