"""Sine and cosine: fdlibm's reduction to ``[-π/4, π/4]`` and FreeBSD's kernels on ``y0 + y1``.

The kernels are those of FreeBSD's ``k_sin.c`` and ``k_cos.c`` (fdlibm's, with Bruce Evans's
rearrangement of the cosine that needs no bit tricks): odd and even minimax polynomials whose
error stays below one ulp on ``|y| <= π/4``, with ``y1`` (the reduction's tail) entering to
first order. Where ``|x| <= π/4`` the kernels skip the multiplications by a zero ``y1``,
which changes no bit (the terms dropped are exact zeros added to non-zero values).
"""

from usv_drake.model.ieee_math.compiled import float_kernel, helper
from usv_drake.model.ieee_math.pi_reduction import (
    INVPIO2,
    MEDIUM,
    PIO2_1,
    PIO2_1T,
    PIO4,
    ROUNDER,
    SECOND_ROUND,
    reduce_again,
    reduce_huge_compiled,
)

S1 = -1.66666666666666324348e-01  # 0xBFC55555 55555549
S2 = 8.33333333332248946124e-03  # 0x3F811111 1110F8A6
S3 = -1.98412698298579493134e-04  # 0xBF2A01A0 19C161D5
S4 = 2.75573137070700676789e-06  # 0x3EC71DE3 57B1FE7D
S5 = -2.50507602534068634195e-08  # 0xBE5AE5E6 8A2B9CEB
S6 = 1.58969099521155010221e-10  # 0x3DE5D93A 5ACFD57C

C1 = 4.16666666666666019037e-02  # 0x3FA55555 5555554C
C2 = -1.38888888888741095749e-03  # 0xBF56C16C 16C15177
C3 = 2.48015872894767294178e-05  # 0x3EFA01A0 19CB1590
C4 = -2.75573143513906633035e-07  # 0xBE927E4F 809C52AD
C5 = 2.08757232129817482790e-09  # 0x3E21EE9E BDB4B1C4
C6 = -1.13596475577881948265e-11  # 0xBDA8FAE9 BE8838D4

#: Below this ``sin(x)`` rounds to ``x`` (and ``-0.0`` keeps its sign).
SIN_TINY = float.fromhex("0x1p-26")


@helper
def _kernel_sin(x: float, y: float) -> float:
    z = x * x
    w = z * z
    r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
    v = z * x
    return x - ((z * (0.5 * y - v * r) - y) - v * S1)


@helper
def _kernel_cos(x: float, y: float) -> float:
    z = x * x
    w = z * z
    r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@helper
def _quadrant_value(n: int, y0: float, y1: float) -> float:
    """``sin(n·π/2 + y0 + y1)`` from the kernels."""
    if n & 1:
        value = _kernel_cos(y0, y1)
    else:
        value = _kernel_sin(y0, y1)
    return -value if n & 2 else value


@float_kernel("float64(float64)")
def sin(x: float) -> float:
    """The sine of ``x`` (radians); ``sin(-0.0) == -0.0``, NaN for NaN and ±inf."""
    if -PIO4 <= x <= PIO4:
        if -SIN_TINY < x < SIN_TINY:
            return x
        z = x * x
        w = z * z
        r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
        v = z * x
        return x + (z * (v * r) + v * S1)
    if -MEDIUM < x < MEDIUM:  # _reduced and the kernels, inlined: the common case
        fn = (x * INVPIO2 + ROUNDER) - ROUNDER
        r = x - fn * PIO2_1
        w = fn * PIO2_1T
        y0 = r - w
        if y0 * y0 < x * x * SECOND_ROUND:
            return _quadrant_value(*reduce_again(x, fn, r))
        y1 = (r - y0) - w
        n = int(fn)
        z = y0 * y0
        w = z * z
        if n & 1:
            r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
            hz = 0.5 * z
            w = 1.0 - hz
            value = w + (((1.0 - w) - hz) + (z * r - y0 * y1))
        else:
            r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
            v = z * y0
            value = y0 - ((z * (0.5 * y1 - v * r) - y1) - v * S1)
        return -value if n & 2 else value
    if x - x != 0.0:  # NaN or ±inf
        return x - x
    return _quadrant_value(*reduce_huge_compiled(x))


@float_kernel("float64(float64)")
def cos(x: float) -> float:
    """The cosine of ``x`` (radians); NaN for NaN and ±inf."""
    if -PIO4 <= x <= PIO4:
        z = x * x
        w = z * z
        r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
        hz = 0.5 * z
        w = 1.0 - hz
        return w + (((1.0 - w) - hz) + z * r)
    if -MEDIUM < x < MEDIUM:
        fn = (x * INVPIO2 + ROUNDER) - ROUNDER
        r = x - fn * PIO2_1
        w = fn * PIO2_1T
        y0 = r - w
        if y0 * y0 < x * x * SECOND_ROUND:
            n, y0, y1 = reduce_again(x, fn, r)
            return _quadrant_value(n + 1, y0, y1)
        y1 = (r - y0) - w
        n = int(fn) + 1  # cos(x) = sin(x + π/2)
        z = y0 * y0
        w = z * z
        if n & 1:
            r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
            hz = 0.5 * z
            w = 1.0 - hz
            value = w + (((1.0 - w) - hz) + (z * r - y0 * y1))
        else:
            r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
            v = z * y0
            value = y0 - ((z * (0.5 * y1 - v * r) - y1) - v * S1)
        return -value if n & 2 else value
    if x - x != 0.0:
        return x - x
    n, y0, y1 = reduce_huge_compiled(x)
    return _quadrant_value(n + 1, y0, y1)


@float_kernel("UniTuple(float64, 2)(float64)")
def sincos(x: float) -> tuple[float, float]:
    """``(sin(x), cos(x))``, the same bits as the two calls, for one reduction of ``x``."""
    if -PIO4 <= x <= PIO4:
        z = x * x
        w = z * z
        r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
        hz = 0.5 * z
        w = 1.0 - hz
        c = w + (((1.0 - w) - hz) + z * r)
        if -SIN_TINY < x < SIN_TINY:
            return x, c
        w = z * z
        r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
        v = z * x
        return x + (z * (v * r) + v * S1), c
    if -MEDIUM < x < MEDIUM:
        fn = (x * INVPIO2 + ROUNDER) - ROUNDER
        r = x - fn * PIO2_1
        w = fn * PIO2_1T
        y0 = r - w
        if y0 * y0 < x * x * SECOND_ROUND:
            n, y0, y1 = reduce_again(x, fn, r)
        else:
            n, y1 = int(fn), (r - y0) - w
    elif x - x != 0.0:
        return x - x, x - x
    else:
        n, y0, y1 = reduce_huge_compiled(x)
    s = _kernel_sin(y0, y1)
    c = _kernel_cos(y0, y1)
    if n & 1:
        s, c = c, -s
    return (-s, -c) if n & 2 else (s, c)
