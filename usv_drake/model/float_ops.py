"""Operations on Python floats that round exactly as the NumPy calls of the laws do.

The per-vessel diagram evaluates every law once per vessel per step, on 2-vectors. There a
NumPy call costs far more than its arithmetic, so the one-vessel forms of the laws work on
Python floats through these operations. Each returns, bit for bit, what the NumPy function
of the same name returns for the same float64 inputs, including the sign of zero, NaN and
ties; ``tests/test_float_ops.py`` checks that. ``+ - * /`` on floats are IEEE operations
already and need no wrapper. Plain ``math`` is not used where it rounds differently: the
``exp``, ``atan2``, ``cos`` and ``sin`` of the C library differ from NumPy's vectorised ones
in a few per cent of inputs on this kind of CPU, so those go through NumPy itself.
"""

import math

import numpy as np

_exp = np.exp
_arctan2 = np.arctan2
_cos = np.cos
_sin = np.sin


def maximum(a: float, b: float) -> float:
    """``np.maximum(a, b)``: a NaN in either wins; on a tie (``-0.0`` and ``0.0``) ``b``."""
    return a if (a > b or a != a) else b


def minimum(a: float, b: float) -> float:
    """``np.minimum(a, b)``: a NaN in either wins; on a tie (``-0.0`` and ``0.0``) ``b``."""
    return a if (a < b or a != a) else b


def hypot(x: float, y: float) -> float:
    """``np.hypot(x, y)``; the complex modulus calls the same C ``hypot``.

    Python raises where C returns infinity (a modulus beyond the largest float); NumPy
    returns infinity.
    """
    try:
        return abs(complex(x, y))
    except OverflowError:
        return math.inf


def exp(x: float) -> float:
    """``np.exp(x)``, through NumPy (its SIMD exp is not the C library's)."""
    return float(_exp(x))


def arctan2(y: float, x: float) -> float:
    """``np.arctan2(y, x)``, through NumPy."""
    return float(_arctan2(y, x))


def cos(x: float) -> float:
    """``np.cos(x)``, through NumPy."""
    return float(_cos(x))


def sin(x: float) -> float:
    """``np.sin(x)``, through NumPy."""
    return float(_sin(x))
