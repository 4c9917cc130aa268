"""log(1 + x) for x >= 0, branch-free, for the task's reward.

libm's ``log1p`` is a call: in the vector env's step it took about a tenth of the time (three
calls an env step, ``perf record`` of ``benchmarks/speed.py``'s fused step), and a call keeps
LLVM from vectorizing a loop. This is musl's ``log1p`` (fdlibm's algorithm: 1 + x split into
2^k (1 + f) with f in [sqrt(2)/2 - 1, sqrt(2) - 1], a correction term for the rounding of 1 + x,
and the minimax polynomial of ``__log`` in s = f / (2 + f)) written without calls or branches:
the reduction by integer operations on the bits (through ``_bits`` and ``_from_bits``),
the cases by selects. Scalar code and vectorized loops run the same operations and give the same
bits.

Domain: x >= 0 (the reward's |e| / b), NaN and +inf. Accuracy: within 1 ulp of glibc's
``log1p`` (``tests/test_log1p.py`` checks it, and that most results are equal); NaN gives NaN,
+inf gives +inf, and x < 2^-53 gives x. Negative x is outside the domain (no -1 pole, no NaN for
x < -1).
"""

from __future__ import annotations

import struct
from typing import Any

import numba
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

from prismatic_arm._jit import jit

_jit_inline: Any = jit(fastmath=False, _nrt=False, forceinline=True)


@intrinsic
def _bits_cast(typingctx: Any, x: Any) -> Any:
    if not isinstance(x, types.Float):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits_cast(typingctx: Any, i: Any) -> Any:
    if not isinstance(i, types.Integer):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


def _bits_py(x: float) -> int:
    return int(struct.unpack("<q", struct.pack("<d", x))[0])


def _from_bits_py(i: int) -> float:
    return float(struct.unpack("<d", struct.pack("<q", i))[0])


# The bits of a float64 as an int64, and back: bit casts, no conversion. An intrinsic cannot run
# as Python, so with NUMBA_DISABLE_JIT (benchmarks/event_counts.py runs the kernel so) they are
# struct's, which give the same integers.
_AS_PYTHON = bool(getattr(numba.config, "DISABLE_JIT", False))
_bits: Any = _bits_py if _AS_PYTHON else _bits_cast
_from_bits: Any = _from_bits_py if _AS_PYTHON else _from_bits_cast


_LN2_HI = 6.93147180369123816490e-01  # 3fe62e42 fee00000
_LN2_LO = 1.90821492927058770002e-10  # 3dea39ef 35793c76
# Minimax polynomial of log(1 + f) in s = f / (2 + f) (fdlibm e_log.c).
_LG1 = 6.666666666666735130e-01
_LG2 = 3.999999999940941908e-01
_LG3 = 2.857142874366239149e-01
_LG4 = 2.222219843214978396e-01
_LG5 = 1.818357216161805012e-01
_LG6 = 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
#: Below it (high word 0x3fda827a: 1 + x < sqrt(2)), f = x with no reduction and k = 0.
_NO_REDUCTION = float.fromhex("0x1.a827a00000000p-2")
_TINY = 2.0**-53  # below it log1p(x) rounds to x
_INF = float("inf")


@_jit_inline
def log1p(x):  # type: ignore[no-untyped-def]
    """log(1 + x) for x >= 0, NaN or +inf (see the module docstring)."""
    u = 1.0 + x
    ub = _bits(u)
    hu = (ub >> 32) + (0x3FF00000 - 0x3FE6A09E)
    k_u = (hu >> 20) - 0x3FF
    # The correction term ~ log(1 + x) - log(u), 0 where it would underflow in c / u.
    c_u = ((1.0 - (u - x)) if k_u >= 2 else (x - (u - 1.0))) / u
    c_u = c_u if k_u < 54 else 0.0
    # u reduced into [sqrt(2)/2, sqrt(2)).
    f_u = _from_bits((((hu & 0x000FFFFF) + 0x3FE6A09E) << 32) | (ub & 0xFFFFFFFF)) - 1.0
    small = x < _NO_REDUCTION
    f = x if small else f_u
    c = 0.0 if small else c_u
    dk = 0.0 if small else float(k_u)
    hfsq = 0.5 * f * f
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    r = t2 + t1
    y = s * (hfsq + r) + (dk * _LN2_LO + c) - hfsq + f + dk * _LN2_HI
    # NaN and +inf are their own log1p (the comparison is false for both), as is a tiny x.
    return y if (x < _INF) & (not x < _TINY) else x
