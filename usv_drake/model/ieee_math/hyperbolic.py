"""The hyperbolic tangent, ``1 - 2/(e**(2|x|) + 1)`` with ``e**(2|x|)`` kept in two parts.

fdlibm's ``s_tanh.c`` divides by one rounded ``expm1`` and errs by up to 2 ulps near
``|x| = 0.2``. Here fdlibm's ``expm1`` reduction and rational kernel (:mod:`.exponential`)
give ``E = e**(2|x|) = 2**k·(1 + r - e)`` as a sum of two floats whose error scales with the
result, the quotient ``2/(E + 1)`` is corrected once with an exact product (Dekker), and
``1 -`` it is rounded once. For small ``|x|`` the cancellation in ``1 - 2/(E + 1)`` is harmless:
both parts carry about 106 bits.
"""

from usv_drake.model.ieee_math.compiled import float_kernel, helper
from usv_drake.model.ieee_math.exponential import expm1_reduction
from usv_drake.model.ieee_math.powers_of_two import LOWEST, POWERS

#: Beyond, ``tanh`` rounds to ``±1``; below ``TANH_TINY`` to ``x``.
TANH_SATURATED = 22.0
TANH_TINY = float.fromhex("0x1p-28")
SPLITTER = 134217729.0  # 2**27 + 1


@helper
def _tanh_from_reduction(r, c, hxs, e, p):
    """``tanh(|x|)`` from the reduction of ``2|x|`` and ``p = 2**k``.

    ``e**(2|x|) = E = eh + el`` in double-double, then ``1 - 2/(E + 1)`` with the quotient's
    error carried.
    """
    e = (r * (e - c) - c) - hxs  # e**(r + c) = 1 + r - e
    mh = r - e  # expm1(r + c) = mh + ml (|e| <= |r|)
    ml = (r - mh) - e
    s = 1.0 + mh  # e**(r + c) = s + sl (|mh| < 1)
    sl = ((1.0 - s) + mh) + ml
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
    return w + (((1.0 - w) - q) - qc)


@float_kernel("float64(float64)")
def tanh(x: float) -> float:
    """The hyperbolic tangent of ``x``; ``tanh(-0.0) == -0.0``, ``tanh(±inf) == ±1``."""
    a = x if x > 0.0 else -x
    if TANH_TINY <= a < TANH_SATURATED:
        kf, r, c, hxs, e = expm1_reduction(a + a)
        z = _tanh_from_reduction(r, c, hxs, e, POWERS[int(kf) - LOWEST])
        return z if x > 0.0 else -z
    if a < TANH_TINY:
        return x
    if x != x:
        return x + x
    return 1.0 if x > 0.0 else -1.0
