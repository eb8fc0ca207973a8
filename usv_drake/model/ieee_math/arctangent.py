"""Arc tangent and the angle of a point: fdlibm's ``s_atan.c`` and ``e_atan2.c``.

``atan`` reduces ``|x|`` to ``|t| <= 7/16`` around one of ``0, 1/2, 1, 3/2, ∞`` (whose arc
tangents are stored in two parts) and sums an odd polynomial of degree 23. ``atan2`` takes the
arc tangent of ``|y/x|`` and places it in its quadrant with ``π`` in two parts. The special
values are C99's (Annex F): the signs of zero, the infinities and NaN.
"""

import math

import numpy as np

from usv_drake.model.ieee_math.elementwise import elementwise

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


_ATAN_HI_ARRAY = np.array(ATAN_HI)
_ATAN_LO_ARRAY = np.array(ATAN_LO)


def _atan_parts_array(a: np.ndarray, dz: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_atan_parts` of every element (meaningful in ``[ATAN_TINY, ATAN_HUGE)``)."""
    lowest = a < 0.4375
    below_one = a < 0.6875
    below_mid = a < 1.1875
    below_two = a < 2.4375
    index = np.where(below_mid, np.where(below_one, 0, 1), np.where(below_two, 2, 3))
    numerator = np.where(
        below_mid, np.where(below_one, 2.0 * a - 1.0, a - 1.0), np.where(below_two, a - 1.5, -1.0)
    )
    denominator = np.where(
        below_mid, np.where(below_one, 2.0 + a, a + 1.0), np.where(below_two, 1.0 + 1.5 * a, a)
    )
    t = np.where(lowest, a, numerator / denominator)
    z = t * t
    w = z * z
    s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))))
    s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))))
    ts = t * (s1 + s2)
    hi = np.where(lowest, t, _ATAN_HI_ARRAY[index])
    inner = np.where(lowest, ts - dz, (ts - (_ATAN_LO_ARRAY[index] + dz)) - t)
    z = hi - inner
    return z, np.where(lowest, 0.0, (hi - z) - inner)


@elementwise(scalar=atan)
def atan_array(x: np.ndarray) -> np.ndarray:
    """:func:`atan` of every element."""
    a = np.abs(x)
    middle = (a >= ATAN_TINY) & (a < ATAN_HUGE)
    core, _ = _atan_parts_array(np.where(middle, a, 1.0), 0.0)
    result = np.where(x < 0.0, -core, core)
    result = np.where(a < ATAN_TINY, x, result)
    result = np.where(a >= ATAN_HUGE, np.where(x > 0.0, PIO2, -PIO2), result)
    return np.where(x != x, x, result)


def _angle_array(ay: np.ndarray, ax: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_angle` of every pair."""
    q = ay / ax
    kernel = (q >= ATAN_TINY) & (q <= RATIO_HUGE)
    p = q * SPLITTER
    qh = (q - p) + p
    ql = q - qh
    p = ax * SPLITTER
    xh = (ax - p) + p
    xl = ax - xh
    m = q * ax
    ml = ((qh * xh - m) + qh * xl + ql * xh) + ql * xl
    da = ((ay - m) - ml) / ax
    qk = np.where(kernel, q, 1.0)
    z, zl = _atan_parts_array(qk, np.where(kernel, da, 0.0) / (1.0 + qk * qk))
    return _extreme_ratios(q, z, zl)


def _extreme_ratios(q: np.ndarray, z: np.ndarray, zl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(z, zl)`` with :func:`_angle`'s values where ``q`` is beyond the kernel's range."""
    tiny = q < ATAN_TINY
    huge = q > RATIO_HUGE
    z = np.where(huge, PIO2, np.where(tiny, q, z))
    zl = np.where(huge, PIO2_LO, np.where(tiny, 0.0, zl))
    return z, zl


@elementwise(scalar=atan2)
def atan2_array(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """:func:`atan2` of every pair (broadcast)."""
    ax = np.abs(x)
    ay = np.abs(y)
    z, zl = _angle_array(ay, ax)
    rare = np.flatnonzero(
        ~((ax > IN_RANGE_LOW) & (ax < IN_RANGE_HIGH) & (ay > IN_RANGE_LOW) & (ay < IN_RANGE_HIGH))
    )
    if rare.size:
        z[rare], zl[rare] = _angle_rescaled_array(ay[rare], ax[rare])
    r = PI - z  # (π + π_lo) - (z + zl), rounded once
    t = PI - r
    t -= z
    t += PI_LO - zl
    r += t
    result = np.where(x > 0.0, z, r)
    result = np.where(y > 0.0, result, -result)
    if rare.size:
        xr, yr = x[rare], y[rare]
        special = (xr == 0.0) | (yr == 0.0) | ~(ax[rare] < _INF) | ~(ay[rare] < _INF)
        result[rare] = np.where(special, _atan2_special_array(yr, xr), result[rare])
    return result


def _angle_rescaled_array(ay: np.ndarray, ax: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`atan2`'s angle where ``|x|`` or ``|y|`` is beyond ``IN_RANGE_*`` (or special)."""
    q = ay / ax
    kernel = (q >= ATAN_TINY) & (q <= RATIO_HUGE)
    s = np.where(kernel, np.where(ax > 1.0, SCALE_DOWN, SCALE_UP), 1.0)
    z, zl = _angle_array(ay * s, ax * s)
    extreme_z, extreme_zl = _extreme_ratios(q, z, zl)  # q unscaled, as the float form takes it
    return np.where(kernel, z, extreme_z), np.where(kernel, zl, extreme_zl)


def _atan2_special_array(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """:func:`_atan2_special` of every pair, its order of precedence kept (the first applies)."""
    negative_y = np.signbit(y)
    x_inf = np.isinf(x)
    y_inf = np.isinf(y)
    special = np.where(y_inf, np.where(negative_y, -PIO2, PIO2), 0.0)
    both_inf = x_inf & y_inf
    at_plus_inf = np.where(both_inf, PIO4, 0.0)
    at_minus_inf = np.where(both_inf, THREE_PIO4, PI)
    special = np.where(
        x_inf,
        np.where(negative_y, -1.0, 1.0) * np.where(x > 0.0, at_plus_inf, at_minus_inf),
        special,
    )
    special = np.where(x == 0.0, np.where(negative_y, -PIO2, PIO2), special)
    special = np.where(y == 0.0, np.where(np.signbit(x), np.where(negative_y, -PI, PI), y), special)
    return np.where((x != x) | (y != y), x + y, special)
