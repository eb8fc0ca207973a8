"""``sqrt(x² + y²)`` to within an ulp, correctly rounded but in the rarest ties.

The squares are exact as two floats each (Dekker's product, Veltkamp's split: no fused
multiply-add), their sum is kept to about 106 bits, and the rounded square root ``h`` is
corrected once by ``(x² + y² - h²)/(2h)`` with ``h²`` exact too. Arguments beyond
``2**510`` or below ``2**-450`` are first scaled by an exact ``2**∓700``. C99's special values:
``hypot(±inf, anything) == inf`` even for NaN, else NaN in NaN.
"""

import math

from usv_drake.model.ieee_math.compiled import float_kernel, helper

#: Veltkamp's splitter for 53-bit floats, ``2**27 + 1``.
SPLITTER = 134217729.0

#: The unscaled range: no square overflows, no product of halves underflows below use.
BIG = float.fromhex("0x1p510")
SMALL = float.fromhex("0x1p-450")
SCALE_DOWN = float.fromhex("0x1p-700")
SCALE_UP = float.fromhex("0x1p700")

#: ``hypot(a, b)`` rounds to ``a + b`` when ``b < a·RATIO``.
RATIO = float.fromhex("0x1p-60")

INF = float("inf")
NAN = float("nan")
_sqrt = math.sqrt


@helper
def _corrected(a: float, b: float) -> float:
    """``sqrt(a² + b²)`` for ``a >= b > 0`` whose squares neither overflow nor vanish."""
    p = a * SPLITTER
    ah = (a - p) + p
    al = a - ah
    aa = a * a
    aal = ((ah * ah - aa) + 2.0 * ah * al) + al * al  # a² = aa + aal exactly
    p = b * SPLITTER
    bh = (b - p) + p
    bl = b - bh
    bb = b * b
    bbl = ((bh * bh - bb) + 2.0 * bh * bl) + bl * bl
    s = aa + bb
    tail = (((aa - s) + bb) + aal) + bbl  # a² + b² = s + tail to about 2**-104
    h = _sqrt(s)
    p = h * SPLITTER
    hh = (h - p) + p
    hl = h - hh
    q = h * h
    ql = ((hh * hh - q) + 2.0 * hh * hl) + hl * hl
    return h + (((s - q) - ql) + tail) / (h + h)


@float_kernel("float64(float64, float64)")
def hypot(x: float, y: float) -> float:
    """``sqrt(x² + y²)`` without overflow or underflow on the way; ``hypot(inf, nan) == inf``."""
    a = x if x > 0.0 else -x
    b = y if y > 0.0 else -y
    if a < b:
        a, b = b, a
    if SMALL < b and a < BIG:  # the common case (NaN fails it)
        return _corrected(a, b)
    if a == INF or b == INF:
        return INF
    if a != a or b != b:
        return NAN
    if b == 0.0:
        return a + 0.0  # +0.0 for two zeros (a is -0.0 when x is +0.0)
    if b < a * RATIO:
        return a + b
    if a >= BIG:
        return _corrected(a * SCALE_DOWN, b * SCALE_DOWN) * SCALE_UP
    return _corrected(a * SCALE_UP, b * SCALE_UP) * SCALE_DOWN
