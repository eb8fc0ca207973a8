"""``e**x`` and ``e**x - 1``: fdlibm's ``e_exp.c`` and ``s_expm1.c``.

Both reduce ``x = k·ln2 + r`` with ``|r| <= ln2/2`` (``ln2`` in two parts, so ``k·LN2_HI`` is
exact), approximate on ``r`` by a rational form of a minimax polynomial, and scale by ``2**k``
exactly (:mod:`.powers_of_two`). ``k`` is ``x/ln2`` rounded to the nearest integer for every
``x``, one rule for both forms (fdlibm special-cases ``|x| < ln2/2`` and ``|x| < 1.5·ln2``,
which the same formulas already cover with ``k = 0`` and ``k = ±1``).
"""

from usv_drake.model.ieee_math.compiled import float_kernel, helper
from usv_drake.model.ieee_math.powers_of_two import LOWEST, POWERS, scale

LN2_HI = 6.93147180369123816490e-01  # 0x3FE62E42 FEE00000: 32 bits, so k·LN2_HI is exact
LN2_LO = 1.90821492927058770002e-10  # 0x3DEA39EF 35793C76
INVLN2 = 1.44269504088896338700e00  # 0x3FF71547 652B82FE

P1 = 1.66666666666666019037e-01  # 0x3FC55555 5555553E
P2 = -2.77777777770155933842e-03  # 0xBF66C16C 16BEBD93
P3 = 6.61375632143793436117e-05  # 0x3F11566A AF25DE2C
P4 = -1.65339022054652515390e-06  # 0xBEBBBD41 C5D26BF1
P5 = 4.13813679705723846039e-08  # 0x3E663769 72BEA4D0

Q1 = -3.33333333333331316428e-02  # 0xBFA11111 111110F4
Q2 = 1.58730158725481460165e-03  # 0x3F5A01A0 19FE5585
Q3 = -7.93650757867487942473e-05  # 0xBF14CE19 9EAADBB7
Q4 = 4.00821782732936239552e-06  # 0x3ED0CFCA 86E65239
Q5 = -2.01099218183624371326e-07  # 0xBE8AFDB7 6E09C32D

#: Above, ``e**x`` overflows; below, it rounds to zero.
OVERFLOW = 7.09782712893383973096e02  # 0x40862E42 FEFA39EF
UNDERFLOW = -7.45133219101941108420e02  # 0xC0874910 D52D3051

#: ``expm1(x)`` rounds to ``-1`` for ``x <= -EXPM1_FLOOR`` (fdlibm's 56·ln2, high word
#: 0x4043687A) and to ``x`` for ``|x| < EXPM1_TINY``.
EXPM1_FLOOR = float.fromhex("0x1.3687ap+5")
EXPM1_TINY = float.fromhex("0x1p-54")

#: ``(x + ROUNDER) - ROUNDER`` rounds to an integer, ties to even, for ``|x| < 2**51``.
ROUNDER = 6755399441055744.0

INF = float("inf")


@float_kernel("float64(float64)")
def exp(x: float) -> float:
    """``e`` to the ``x``: ``inf`` above ``OVERFLOW``, ``0.0`` below ``UNDERFLOW``."""
    if UNDERFLOW <= x <= OVERFLOW:
        kf = (x * INVLN2 + ROUNDER) - ROUNDER
        hi = x - kf * LN2_HI
        lo = kf * LN2_LO
        r = hi - lo
        t = r * r
        c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))))
        y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)
        k = int(kf)
        if -1075 < k < 1024:  # 2**k is a float: one exact-or-rounded-once product
            return y * POWERS[k - LOWEST]
        return scale(y, k)
    if x > OVERFLOW:
        return INF
    if x < UNDERFLOW:
        return 0.0
    return x + x


@helper
def expm1_reduction(x: float) -> tuple[float, float, float, float, float]:
    """The reduction and rational correction of fdlibm's expm1.

    ``x = k ln 2 + r + c`` with ``kf`` the integer ``k`` as a float and ``c`` the rounding
    of ``r``; ``hxs`` is ``r²/2`` and ``e`` the polynomial's correction (``tanh`` is built on
    them too).

    Returns:
        ``(kf, r, c, hxs, e)``.
    """
    kf = (x * INVLN2 + ROUNDER) - ROUNDER
    hi = x - kf * LN2_HI
    lo = kf * LN2_LO
    r = hi - lo
    c = (hi - r) - lo
    hfx = 0.5 * r
    hxs = r * hfx
    r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))))
    t = 3.0 - r1 * hfx
    e = hxs * ((r1 - t) / (6.0 - r * t))
    return kf, r, c, hxs, e


@float_kernel("float64(float64)")
def expm1(x: float) -> float:
    """``e`` to the ``x``, less one, accurate near zero; ``expm1(-0.0) == -0.0``."""
    if -EXPM1_FLOOR < x <= OVERFLOW:
        if -EXPM1_TINY < x < EXPM1_TINY:
            return x
        kf, r, c, hxs, e = expm1_reduction(x)
        if kf == 0.0:
            return r - (r * e - hxs)
        e = (r * (e - c) - c) - hxs
        k = int(kf)
        if k == -1:
            return 0.5 * (r - e) - 0.5
        if k == 1:
            if r < -0.25:
                return -2.0 * (e - (r + 0.5))
            return 1.0 + 2.0 * (r - e)
        if k <= -2 or k > 56:
            return scale(1.0 - (e - r), k) - 1.0
        if k < 20:
            return scale((1.0 - POWERS[-k - LOWEST]) - (e - r), k)
        return scale((r - (e + POWERS[-k - LOWEST])) + 1.0, k)
    if x > OVERFLOW:
        return INF
    if x <= -EXPM1_FLOOR:
        return -1.0
    return x + x
