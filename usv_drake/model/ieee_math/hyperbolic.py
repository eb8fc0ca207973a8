"""The hyperbolic tangent, ``1 - 2/(e**(2|x|) + 1)`` with ``e**(2|x|)`` kept in two parts.

fdlibm's ``s_tanh.c`` divides by one rounded ``expm1`` and errs by up to 2 ulps near
``|x| = 0.2``. Here fdlibm's ``expm1`` reduction and rational kernel (:mod:`.exponential`)
give ``E = e**(2|x|) = 2**k·(1 + r - e)`` as a sum of two floats whose error scales with the
result, the quotient ``2/(E + 1)`` is corrected once with an exact product (Dekker), and
``1 -`` it is rounded once. For small ``|x|`` the cancellation in ``1 - 2/(E + 1)`` is harmless:
both parts carry about 106 bits.
"""

import numpy as np

from usv_drake.model.ieee_math.elementwise import elementwise
from usv_drake.model.ieee_math.exponential import (
    INVLN2,
    LN2_HI,
    LN2_LO,
    Q1,
    Q2,
    Q3,
    Q4,
    Q5,
    ROUNDER,
)
from usv_drake.model.ieee_math.powers_of_two import LOWEST, POWERS, power_array

#: Beyond, ``tanh`` rounds to ``±1``; below ``TANH_TINY`` to ``x``.
TANH_SATURATED = 22.0
TANH_TINY = float.fromhex("0x1p-28")
SPLITTER = 134217729.0  # 2**27 + 1


def tanh(x: float) -> float:
    """The hyperbolic tangent of ``x``; ``tanh(-0.0) == -0.0``, ``tanh(±inf) == ±1``."""
    a = x if x > 0.0 else -x
    if TANH_TINY <= a < TANH_SATURATED:
        u = a + a
        kf = (u * INVLN2 + ROUNDER) - ROUNDER
        hi = u - kf * LN2_HI
        lo = kf * LN2_LO
        r = hi - lo
        c = (hi - r) - lo
        hfx = 0.5 * r
        hxs = r * hfx
        r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))))
        t = 3.0 - r1 * hfx
        e = hxs * ((r1 - t) / (6.0 - r * t))
        e = (r * (e - c) - c) - hxs  # e**(r + c) = 1 + r - e
        mh = r - e  # expm1(r + c) = mh + ml (|e| <= |r|)
        ml = (r - mh) - e
        s = 1.0 + mh  # e**(r + c) = s + sl (|mh| < 1)
        sl = ((1.0 - s) + mh) + ml
        p = POWERS[int(kf) - LOWEST]
        eh = p * s  # E = eh + el, exactly 2**k·(s + sl)
        el = p * sl
        dh = eh + 1.0  # E + 1 = dh + dl (eh >= 1)
        dl = ((eh - dh) + 1.0) + el
        q = 2.0 / dh
        m = q * SPLITTER
        qh = (q - m) + m
        ql = q - qh
        m = dh * SPLITTER
        hh = (dh - m) + m
        hl = dh - hh
        m = q * dh
        ml = ((qh * hh - m) + qh * hl + ql * hh) + ql * hl  # q·dh = m + ml exactly
        qc = (((2.0 - m) - ml) - q * dl) / dh  # 2/(E + 1) = q + qc
        w = 1.0 - q
        z = w + (((1.0 - w) - q) - qc)
        return z if x > 0.0 else -z
    if a < TANH_TINY:
        return x
    if x != x:
        return x + x
    return 1.0 if x > 0.0 else -1.0


@elementwise(scalar=tanh)
def tanh_array(x: np.ndarray) -> np.ndarray:
    """:func:`tanh` of every element."""
    a = np.abs(x)
    inside = (a >= TANH_TINY) & (a < TANH_SATURATED)
    u = np.where(inside, a + a, 1.0)
    kf = (u * INVLN2 + ROUNDER) - ROUNDER
    hi = u - kf * LN2_HI
    lo = kf * LN2_LO
    r = hi - lo
    c = (hi - r) - lo
    hfx = 0.5 * r
    hxs = r * hfx
    r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))))
    t = 3.0 - r1 * hfx
    e = hxs * ((r1 - t) / (6.0 - r * t))
    e = (r * (e - c) - c) - hxs
    mh = r - e
    ml = (r - mh) - e
    s = 1.0 + mh
    sl = ((1.0 - s) + mh) + ml
    p = power_array(kf.astype(np.int64))
    eh = p * s
    el = p * sl
    dh = eh + 1.0
    dl = ((eh - dh) + 1.0) + el
    q = 2.0 / dh
    m = q * SPLITTER
    qh = (q - m) + m
    ql = q - qh
    m = dh * SPLITTER
    hh = (dh - m) + m
    hl = dh - hh
    m = q * dh
    ml = ((qh * hh - m) + qh * hl + ql * hh) + ql * hl
    qc = (((2.0 - m) - ml) - q * dl) / dh
    w = 1.0 - q
    z = w + (((1.0 - w) - q) - qc)
    result = np.where(x > 0.0, z, -z)
    outside = np.where(a < TANH_TINY, x, np.where(x != x, x, np.where(x > 0.0, 1.0, -1.0)))
    return np.where(inside, result, outside)
