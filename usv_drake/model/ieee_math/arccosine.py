"""The arc cosine: fdlibm's ``e_acos.c``.

``|x| < 1/2``: ``π/2 - (x + x·R(x²))`` with ``R`` a rational minimax form of ``asin(x)/x - 1``.
Beyond, ``acos(x) = 2·asin(sqrt((1 - |x|)/2))`` (or ``π`` less it for ``x < 0``), with the square
root's rounding error carried along: fdlibm zeroes the low word of ``s``; this port splits
``s`` with Veltkamp's constant instead (the same purpose: ``df²`` is exact). For ``x <= -1/2``
the subtraction from ``π`` is rounded once (a two-sum), where fdlibm rounds twice.
"""

import math

from usv_drake.model.ieee_math.compiled import float_kernel

PI = 3.14159265358979311600e00  # 0x400921FB 54442D18
PIO2_HI = 1.57079632679489655800e00  # 0x3FF921FB 54442D18
PIO2_LO = 6.12323399573676603587e-17  # 0x3C91A626 33145C07
PS0 = 1.66666666666666657415e-01  # 0x3FC55555 55555555
PS1 = -3.25565818622400915405e-01  # 0xBFD4D612 03EB6F7D
PS2 = 2.01212532134862925881e-01  # 0x3FC9C155 0E884455
PS3 = -4.00555345006794114027e-02  # 0xBFA48228 B5688F3B
PS4 = 7.91534994289814532176e-04  # 0x3F49EFE0 7501B288
PS5 = 3.47933107596021167570e-05  # 0x3F023DE1 0DFDF709
QS1 = -2.40339491173441421878e00  # 0xC0033A27 1C8A2D4B
QS2 = 2.02094576023350569471e00  # 0x40002AE5 9C598AC8
QS3 = -6.88283971605453293030e-01  # 0xBFE6066C 1B8D0159
QS4 = 7.70381505559019352791e-02  # 0x3FB3B8C5 B12E9282

#: ``acos(-1)``: fdlibm's ``pi + 2·pio2_lo``, rounded once (it is ``π`` rounded).
ACOS_MINUS_ONE = PI + 2.0 * PIO2_LO
SPLITTER = 134217729.0
NAN = float("nan")
_sqrt = math.sqrt


@float_kernel("float64(float64)")
def acos(x: float) -> float:
    """The arc cosine of ``x`` in ``[0, π]``; NaN outside ``[-1, 1]``."""
    if -0.5 < x < 0.5:
        z = x * x
        p = z * (PS0 + z * (PS1 + z * (PS2 + z * (PS3 + z * (PS4 + z * PS5)))))
        q = 1.0 + z * (QS1 + z * (QS2 + z * (QS3 + z * QS4)))
        return PIO2_HI - (x - (PIO2_LO - x * (p / q)))
    if 0.5 <= x < 1.0:
        z = (1.0 - x) * 0.5
        s = _sqrt(z)
        t = s * SPLITTER
        df = t - (t - s)  # s's upper 26 bits: df² is exact
        c = (z - df * df) / (s + df)
        p = z * (PS0 + z * (PS1 + z * (PS2 + z * (PS3 + z * (PS4 + z * PS5)))))
        q = 1.0 + z * (QS1 + z * (QS2 + z * (QS3 + z * QS4)))
        return 2.0 * (df + ((p / q) * s + c))
    if -1.0 < x <= -0.5:
        z = (1.0 + x) * 0.5
        p = z * (PS0 + z * (PS1 + z * (PS2 + z * (PS3 + z * (PS4 + z * PS5)))))
        q = 1.0 + z * (QS1 + z * (QS2 + z * (QS3 + z * QS4)))
        s = _sqrt(z)
        w = (p / q) * s - PIO2_LO
        v = s + w  # s + w = v + vl exactly (|w| < s)
        vl = (s - v) + w
        r = PI - 2.0 * v  # π - 2·(v + vl), rounded once
        return r + (((PI - r) - 2.0 * v) - 2.0 * vl)
    if x == 1.0:
        return 0.0
    if x == -1.0:
        return ACOS_MINUS_ONE
    return NAN  # |x| > 1 or NaN
