"""The natural logarithm: fdlibm's ``e_log.c``.

``x = 2**k·(1 + f)`` with ``sqrt(2)/2 <= 1 + f < sqrt(2)`` (``frexp`` is exact), then
``log(1 + f) = f - f²/2 + s·(f²/2 + R(s²))`` with ``s = f/(2 + f)`` and ``R`` a minimax
polynomial, and ``k·ln2`` added in two parts. fdlibm picks between two final formulas and
short-cuts ``|f| < 2**-20``; this port always takes its more accurate one (as musl does),
one rule for both forms.
"""

import math

from usv_drake.model.ieee_math.compiled import float_kernel

LN2_HI = 6.93147180369123816490e-01  # 0x3FE62E42 FEE00000
LN2_LO = 1.90821492927058770002e-10  # 0x3DEA39EF 35793C76
LG1 = 6.666666666666735130e-01  # 0x3FE55555 55555593
LG2 = 3.999999999940941908e-01  # 0x3FD99999 9997FA04
LG3 = 2.857142874366239149e-01  # 0x3FD24924 94229359
LG4 = 2.222219843214978396e-01  # 0x3FCC71C5 1D8E78AF
LG5 = 1.818357216161805012e-01  # 0x3FC74664 96CB03DE
LG6 = 1.531383769920937332e-01  # 0x3FC39A09 D078C69F
LG7 = 1.479819860511658591e-01  # 0x3FC2F112 DF3E5244

SQRT1_2 = 0.70710678118654752440  # sqrt(2)/2, rounded: the split of the mantissa

INF = float("inf")
NAN = float("nan")
_frexp = math.frexp


@float_kernel("float64(float64)")
def log(x: float) -> float:
    """The natural logarithm of ``x``: ``-inf`` at ``±0``, NaN below zero, ``inf`` at ``inf``."""
    if 0.0 < x < INF:
        m, k = _frexp(x)
        if m < SQRT1_2:
            f = (m + m) - 1.0
            k -= 1
        else:
            f = m - 1.0
        s = f / (2.0 + f)
        dk = float(k)
        z = s * s
        w = z * z
        t1 = w * (LG2 + w * (LG4 + w * LG6))
        t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)))
        hfsq = 0.5 * f * f
        return dk * LN2_HI - ((hfsq - (s * (hfsq + (t2 + t1)) + dk * LN2_LO)) - f)
    if x == 0.0:
        return -INF
    if x < 0.0:
        return NAN
    return x + x  # inf or NaN
