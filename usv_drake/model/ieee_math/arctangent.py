"""Arc tangent and the angle of a point: fdlibm's ``s_atan.c`` and ``e_atan2.c``.

``atan`` reduces ``|x|`` to ``|t| <= 7/16`` around one of ``0, 1/2, 1, 3/2, ∞`` (whose arc
tangents are stored in two parts) and sums an odd polynomial of degree 23. ``atan2`` takes the
arc tangent of ``|y/x|`` and places it in its quadrant with ``π`` in two parts. The special
values are C99's (Annex F): the signs of zero, the infinities and NaN.
"""

import math

from usv_drake.model.ieee_math.compiled import float_kernel, helper

ATAN_HI = (
    4.63647609000806093515e-01,  # atan(0.5): 0x3FDDAC67 0561BB4F
    7.85398163397448278999e-01,  # atan(1.0): 0x3FE921FB 54442D18
    9.82793723247329054082e-01,  # atan(1.5): 0x3FEF730B D281F69B
    1.57079632679489655800e00,  # atan(inf): 0x3FF921FB 54442D18
)
ATAN_LO = (
    2.26987774529616870924e-17,  # 0x3C7A2B7F 222F65E2
    3.06161699786838301793e-17,  # 0x3C81A626 33145C07
    1.39033110312309984516e-17,  # 0x3C700788 7AF0CBBD
    6.12323399573676603587e-17,  # 0x3C91A626 33145C07
)
AT0 = 3.33333333333329318027e-01  # 0x3FD55555 5555550D
AT1 = -1.99999999998764832476e-01  # 0xBFC99999 9998EBC4
AT2 = 1.42857142725034663711e-01  # 0x3FC24924 920083FF
AT3 = -1.11111104054623557880e-01  # 0xBFBC71C6 FE231671
AT4 = 9.09088713343650656196e-02  # 0x3FB745CD C54C206E
AT5 = -7.69187620504482999495e-02  # 0xBFB3B0F2 AF749A6D
AT6 = 6.66107313738753120669e-02  # 0x3FB10D66 A0D03D51
AT7 = -5.83357013379057348645e-02  # 0xBFADDE2D 52DEFD9A
AT8 = 4.97687799461593236017e-02  # 0x3FA97B4B 24760DEB
AT9 = -3.65315727442169155270e-02  # 0xBFA2B444 2C6A6C2F
AT10 = 1.62858201153657823623e-02  # 0x3F90AD3A E322DA11

PI = 3.1415926535897931160e00  # 0x400921FB 54442D18
PI_LO = 1.2246467991473531772e-16  # 0x3CA1A626 33145C07
PIO2 = ATAN_HI[3]
PIO2_LO = ATAN_LO[3]
PIO4 = ATAN_HI[1]
THREE_PIO4 = 3.0 * PIO4  # fdlibm's 3.0*pi_o_4, rounded once

#: Below this ``atan(x)`` rounds to ``x``; above ``ATAN_HUGE`` to ``±π/2``.
ATAN_TINY = float.fromhex("0x1p-29")
ATAN_HUGE = float.fromhex("0x1p66")

#: ``|y/x|`` beyond which ``atan(|y/x|)`` is ``π/2 - |x/y|`` to far below an ulp (fdlibm's
#: exponent difference of 60).
RATIO_HUGE = float.fromhex("0x1p60")

_copysign = math.copysign
_INF = math.inf

#: ``atan2`` computes ``|y/x|`` with its rounding error (Dekker's exact product) where both
#: ``|x|`` and ``|y|`` lie in ``(IN_RANGE_LOW, IN_RANGE_HIGH)``; others are first scaled by an
#: exact ``2**∓600``. The error's contribution enters ``atan`` to first order.
IN_RANGE_LOW = float.fromhex("0x1p-900")
IN_RANGE_HIGH = float.fromhex("0x1p900")
SCALE_DOWN = float.fromhex("0x1p-600")
SCALE_UP = float.fromhex("0x1p600")
SPLITTER = 134217729.0  # 2**27 + 1, Veltkamp's splitter


@helper
def _atan_parts(a: float, dz: float) -> tuple[float, float]:
    """``atan(a) + dz`` as ``(z, zl)``: ``z`` rounded, ``zl`` its last rounding's error.

    For ``ATAN_TINY <= a < ATAN_HUGE`` and a tiny ``dz``. ``zl`` lets ``atan2`` subtract ``z``
    from ``π`` without a second rounding error.
    """
    if a < 0.4375:
        z = a * a
        w = z * z
        s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))))
        s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))))
        return a - (a * (s1 + s2) - dz), 0.0  # zl: z < 0.42 is far from π's ulp
    if a < 1.1875:
        if a < 0.6875:
            i = 0
            t = (2.0 * a - 1.0) / (2.0 + a)
        else:
            i = 1
            t = (a - 1.0) / (a + 1.0)
    elif a < 2.4375:
        i = 2
        t = (a - 1.5) / (1.0 + 1.5 * a)
    else:
        i = 3
        t = -1.0 / a
    z = t * t
    w = z * z
    s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))))
    s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))))
    inner = (t * (s1 + s2) - (ATAN_LO[i] + dz)) - t
    z = ATAN_HI[i] - inner
    return z, (ATAN_HI[i] - z) - inner


@float_kernel("float64(float64)")
def atan(x: float) -> float:
    """The arc tangent of ``x`` in ``[-π/2, π/2]``; ``atan(-0.0) == -0.0``."""
    if ATAN_TINY <= x < ATAN_HUGE:
        return _atan_parts(x, 0.0)[0]
    if -ATAN_HUGE < x <= -ATAN_TINY:
        return -_atan_parts(-x, 0.0)[0]
    if x != x:
        return x + x
    if -ATAN_TINY < x < ATAN_TINY:
        return x
    return PIO2 if x > 0.0 else -PIO2


@helper
def _angle(ay: float, ax: float) -> tuple[float, float]:
    """``atan(ay/ax)`` in ``[0, π/2]`` as :func:`_atan_parts`, for positive ``ax`` and ``ay``.

    Both within ``(IN_RANGE_LOW, IN_RANGE_HIGH)``, or ``ay/ax`` beyond ``RATIO_HUGE`` or below
    ``ATAN_TINY``.
    """
    q = ay / ax
    if q > RATIO_HUGE:
        return PIO2, PIO2_LO
    if q < ATAN_TINY:
        return q, 0.0
    p = q * SPLITTER
    qh = (q - p) + p
    ql = q - qh
    p = ax * SPLITTER
    xh = (ax - p) + p
    xl = ax - xh
    m = q * ax
    ml = ((qh * xh - m) + qh * xl + ql * xh) + ql * xl  # q·ax = m + ml exactly
    da = ((ay - m) - ml) / ax  # ay/ax = q + da to about 2**-105
    return _atan_parts(q, da / (1.0 + q * q))


@helper
def _atan2_special(y: float, x: float) -> float:
    """``atan2`` where ``x`` or ``y`` is zero, infinite or NaN (C99 Annex F)."""
    if x != x or y != y:
        return x + y
    if y == 0.0:
        if _copysign(1.0, x) > 0.0:
            return y  # atan2(±0, +anything) = ±0
        return _copysign(PI, y)  # atan2(±0, -anything) = ±π
    if x == 0.0:
        return _copysign(PIO2, y)
    if x == _INF:
        if y == _INF or y == -_INF:
            return _copysign(PIO4, y)
        return _copysign(0.0, y)
    if x == -_INF:
        if y == _INF or y == -_INF:
            return _copysign(THREE_PIO4, y)
        return _copysign(PI, y)
    return _copysign(PIO2, y)  # y = ±inf, x finite


@float_kernel("float64(float64, float64)")
def atan2(y: float, x: float) -> float:
    """The angle of ``(x, y)`` in ``[-π, π]``, with C99's signs of zero and infinities."""
    ax = x if x > 0.0 else -x
    ay = y if y > 0.0 else -y
    if IN_RANGE_LOW < ax < IN_RANGE_HIGH and IN_RANGE_LOW < ay < IN_RANGE_HIGH:
        q = ay / ax
        if ATAN_TINY <= q <= RATIO_HUGE:  # _angle and _atan_parts, inlined: the common case
            p = q * SPLITTER
            qh = (q - p) + p
            ql = q - qh
            p = ax * SPLITTER
            xh = (ax - p) + p
            xl = ax - xh
            m = q * ax
            ml = ((qh * xh - m) + qh * xl + ql * xh) + ql * xl
            dz = (((ay - m) - ml) / ax) / (1.0 + q * q)
            if q < 0.4375:
                z = q * q
                w = z * z
                s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))))
                s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))))
                z = q - (q * (s1 + s2) - dz)
                zl = 0.0
            else:
                if q < 1.1875:
                    if q < 0.6875:
                        i = 0
                        t = (2.0 * q - 1.0) / (2.0 + q)
                    else:
                        i = 1
                        t = (q - 1.0) / (q + 1.0)
                elif q < 2.4375:
                    i = 2
                    t = (q - 1.5) / (1.0 + 1.5 * q)
                else:
                    i = 3
                    t = -1.0 / q
                z = t * t
                w = z * z
                s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))))
                s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))))
                inner = (t * (s1 + s2) - (ATAN_LO[i] + dz)) - t
                z = ATAN_HI[i] - inner
                zl = (ATAN_HI[i] - z) - inner
        else:
            z, zl = _angle(ay, ax)
    elif x == 0.0 or y == 0.0 or not (ax < _INF and ay < _INF):
        return _atan2_special(y, x)
    else:
        q = ay / ax
        if ATAN_TINY <= q <= RATIO_HUGE:  # both far out on the same side: scale them back
            s = SCALE_DOWN if ax > 1.0 else SCALE_UP
            z, zl = _angle(ay * s, ax * s)
        else:
            z, zl = _angle(ay, ax)
    if x > 0.0:
        return z if y > 0.0 else -z
    r = PI - z  # (π + π_lo) - (z + zl), rounded once
    r = r + (((PI - r) - z) + (PI_LO - zl))
    return r if y > 0.0 else -r
