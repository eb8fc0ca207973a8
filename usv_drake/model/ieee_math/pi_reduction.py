"""Argument reduction for sine and cosine: ``x = n·π/2 + (y0 + y1)`` with ``|y0 + y1| <= π/4``.

Up to ``MEDIUM`` (about 1.6e6) the reduction is Cody and Waite's, as in fdlibm's
``__ieee754_rem_pio2``: ``π/2`` is split into three parts of 33 bits and a tail, so
``n·(part)`` is exact, and a second and third part are subtracted only when the first
cancelled many bits (``x`` near a multiple of ``π/2``). Beyond, every float is an integer
times a power of two, ``x = m·2**e``, and Python's integers multiply ``m`` by a 1280-bit
``2/π`` exactly, which fixes the quadrant and 192 bits of the fraction for any float up to
``2**1024`` (Payne and Hanek's idea, without tables).

Sine and cosine inline the first round and call :func:`reduce_again` and, through
:func:`reduce_huge_compiled`, :func:`reduce_huge` for the rest.
"""

import math

import numba

from usv_drake.model.ieee_math.compiled import helper

#: ``2/π`` in 1280 bits after the point: ``floor(2**1280 · 2/π)``; the digits agree with
#: fdlibm's table ``ipio2`` (a test checks them against mpmath).
TWO_OVER_PI_BITS = 1280
TWO_OVER_PI = int(
    "a2f9836e4e441529fc2757d1f534ddc0db6295993c439041fe5163abdebbc561"
    "b7246e3a424dd2e006492eea09d1921cfe1deb1cb129a73ee88235f52ebb4484"
    "e99c7026b45f7e413991d639835339f49c845f8bbdf9283b1ff897ffde05980f"
    "ef2f118b5a0a6d1f6d367ecf27cb09b74f463f669e5fea2d7527bac7ebe5f17b"
    "3d0739f78a5292ea6bfb5fb11f8d5d0856033046fc7b6babf0cfbc209af4361d",
    16,
)

#: ``π/2`` in 128 bits after the point, ``floor(2**128 · π/2)``.
PIO2_BITS = 128
PIO2 = 0x1921FB54442D18469898CC51701B839A2

#: Bits of the remainder's fraction kept before the multiplication by ``π/2``.
FRACTION_BITS = 192

PIO4 = 7.85398163397448278999e-01  # 0x3FE921FB 54442D18
INVPIO2 = 6.36619772367581382433e-01  # 0x3FE45F30 6DC9C883
PIO2_1 = 1.57079632673412561417e00  # 0x3FF921FB 54400000: the first 33 bits of π/2
PIO2_1T = 6.07710050650619224932e-11  # 0x3DD0B461 1A626331: π/2 - PIO2_1
PIO2_2 = 6.07710050630396597660e-11  # 0x3DD0B461 1A600000: the second 33 bits
PIO2_2T = 2.02226624879595063154e-21  # 0x3BA3198A 2E037073: π/2 - PIO2_1 - PIO2_2
PIO2_3 = 2.02226624871116645580e-21  # 0x3BA3198A 2E000000: the third 33 bits
PIO2_3T = 8.47842766036889956997e-32  # 0x397B839A 252049C1: the rest

#: Cody–Waite up to here (fdlibm's bound, ``2**20 · π/2``): ``n·PIO2_1`` stays exact.
MEDIUM = 1647099.0

#: ``(x + ROUNDER) - ROUNDER`` rounds ``x`` to an integer (ties to even) for ``|x| < 2**51``.
ROUNDER = 6755399441055744.0  # 1.5 · 2**52

#: The second part is subtracted when ``|y0| < 2**-16·|x|`` (compared squared), the third when
#: ``|y0| < 2**-49·|x|``: fdlibm's 16 and 49 bits of cancellation.
SECOND_ROUND = float.fromhex("0x1p-32")
THIRD_ROUND = float.fromhex("0x1p-98")

_SCALE_OUT = float.fromhex(f"0x1p-{FRACTION_BITS + PIO2_BITS}")


def reduce_huge(x: float) -> tuple[int, float, float]:
    """``(n mod 4, y0, y1)`` of a finite ``x`` of any size, by exact integer arithmetic.

    Args:
        x: A finite float (meant for ``|x| >= MEDIUM``).

    Returns:
        The quadrant ``n mod 4`` and the remainder ``y0 + y1`` (``|y1| <= ulp(y0)/2``).
    """
    mantissa, exponent = math.frexp(-x if x < 0.0 else x)
    m = int(mantissa * 9007199254740992.0)  # exact: 53 bits, |x| = m · 2**(exponent - 53)
    shift = TWO_OVER_PI_BITS - (exponent - 53)  # x·2/π = m·TWO_OVER_PI / 2**shift
    product = m * TWO_OVER_PI
    quadrant = product >> shift
    fraction = product - (quadrant << shift)
    if fraction >= 1 << (shift - 1):  # round to the nearest quadrant: fraction in [-1/2, 1/2)
        quadrant += 1
        fraction -= 1 << shift
    fraction >>= shift - FRACTION_BITS  # floors: an error below 2**-192 of a quadrant
    remainder = fraction * PIO2  # (x·2/π - n)·π/2 · 2**(FRACTION_BITS + PIO2_BITS)
    y0_scaled = float(remainder)  # rounds once (Python's int -> float is correctly rounded)
    y1_scaled = float(remainder - int(y0_scaled))
    y0 = y0_scaled * _SCALE_OUT  # exact: |y0| >= 2**-62 for every float x
    y1 = y1_scaled * _SCALE_OUT
    if x < 0.0:
        return (-quadrant) & 3, -y0, -y1
    return quadrant & 3, y0, y1


@helper
def reduce_again(x: float, fn: float, r: float) -> tuple[int, float, float]:
    """``(n mod 4, y0, y1)`` by the second (and third) Cody–Waite rounds.

    For an ``x`` near a multiple of ``π/2``, where the first round ``r = x - fn·PIO2_1`` and
    ``y0 = r - fn·PIO2_1T`` cancelled more than 16 bits (the float forms do the first round
    inline and test ``y0² < x²·SECOND_ROUND``).
    """
    xx = x * x
    t = r
    w = fn * PIO2_2
    r = t - w
    w = fn * PIO2_2T - ((t - r) - w)
    y0 = r - w
    if y0 * y0 < xx * THIRD_ROUND:
        t = r
        w = fn * PIO2_3
        r = t - w
        w = fn * PIO2_3T - ((t - r) - w)
        y0 = r - w
    return int(fn) & 3, y0, (r - y0) - w


@helper
def reduce_huge_compiled(x: float) -> tuple[int, float, float]:
    """:func:`reduce_huge` from compiled code: its integers are Python's, of any size."""
    with numba.objmode(quadrant="int64", y0="float64", y1="float64"):
        quadrant, y0, y1 = reduce_huge(x)
    return quadrant, y0, y1
