"""Elementary functions whose every bit IEEE 754 fixes, in a float form and an array form.

PLACEHOLDER: these delegate to ``math`` and NumPy until the portable kernels land; the
names, signatures and special-value behaviour below are the contract.

Every value that reaches a simulated state goes through these functions (or through
``+ - * / sqrt``, comparisons and exact conversions, which IEEE 754 already fixes). The
float form (``sin``) works on Python floats, for the per-vessel laws; the array form
(``sin_array``) on float64 arrays of any shape, for the vectorised fleets. Both give the
same bits for the same input, on any CPU.
"""

import math

import numpy as np


def maximum(a: float, b: float) -> float:
    """``np.maximum(a, b)``: a NaN in either wins; on a tie (``-0.0`` and ``0.0``) ``b``."""
    return a if (a > b or a != a) else b


def minimum(a: float, b: float) -> float:
    """``np.minimum(a, b)``: a NaN in either wins; on a tie (``-0.0`` and ``0.0``) ``b``."""
    return a if (a < b or a != a) else b


def sin(x: float) -> float:
    """The sine of ``x`` (radians)."""
    return float(np.sin(x))


def cos(x: float) -> float:
    """The cosine of ``x`` (radians)."""
    return float(np.cos(x))


def atan2(y: float, x: float) -> float:
    """The angle of ``(x, y)`` in ``[-π, π]``, with C99's signs of zero."""
    return float(np.arctan2(y, x))


def exp(x: float) -> float:
    """``e`` to the ``x``."""
    return float(np.exp(x))


def expm1(x: float) -> float:
    """``e`` to the ``x``, less one, accurate near zero."""
    return float(np.expm1(x))


def log(x: float) -> float:
    """The natural logarithm of ``x``."""
    return float(np.log(x))


def tanh(x: float) -> float:
    """The hyperbolic tangent of ``x``."""
    return float(np.tanh(x))


def hypot(x: float, y: float) -> float:
    """``sqrt(x² + y²)`` without overflow or underflow on the way."""
    return float(np.hypot(x, y))


def acos(x: float) -> float:
    """The arc cosine of ``x`` in ``[0, π]``."""
    return math.acos(x)


def sin_array(x: np.ndarray) -> np.ndarray:
    """:func:`sin` of every element."""
    return np.sin(x)


def cos_array(x: np.ndarray) -> np.ndarray:
    """:func:`cos` of every element."""
    return np.cos(x)


def atan2_array(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """:func:`atan2` of every pair (broadcast)."""
    return np.arctan2(y, x)


def exp_array(x: np.ndarray) -> np.ndarray:
    """:func:`exp` of every element."""
    return np.exp(x)


def expm1_array(x: np.ndarray) -> np.ndarray:
    """:func:`expm1` of every element."""
    return np.expm1(x)


def log_array(x: np.ndarray) -> np.ndarray:
    """:func:`log` of every element."""
    return np.log(x)


def tanh_array(x: np.ndarray) -> np.ndarray:
    """:func:`tanh` of every element."""
    return np.tanh(x)


def hypot_array(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """:func:`hypot` of every pair (broadcast)."""
    return np.hypot(x, y)


def acos_array(x: np.ndarray) -> np.ndarray:
    """:func:`acos` of every element."""
    return np.arccos(x)


def norm_array(v: np.ndarray) -> np.ndarray:
    """The length of every 2-vector along the last axis: ``hypot_array(v[..., 0], v[..., 1])``."""
    v = np.asarray(v, dtype=float)
    return hypot_array(v[..., 0], v[..., 1])


def _integer_exponent(exponent: float) -> int | None:
    """``exponent`` as an int when it is a whole number from 1 to 64, else None."""
    if exponent == int(exponent) and 1 <= exponent <= 64:
        return int(exponent)
    return None


def pow(x: float, exponent: float) -> float:  # noqa: A001 (the name every reader expects)
    """``x`` to the power ``exponent``, for ``x ≥ 0``.

    A whole exponent from 1 to 64 is evaluated by repeated squaring (exact sequence of
    products); any other as ``exp(exponent · log(x))``, so the result is the same on every
    CPU though not within an ulp for large results. ``exponent = 0`` gives 1, even at 0.
    """
    if exponent == 0.0:
        return 1.0
    whole = _integer_exponent(exponent)
    if whole is None:
        return exp(exponent * log(x))
    result, base = 1.0, x
    first = True
    while whole:
        if whole & 1:
            result = base if first else result * base
            first = False
        whole >>= 1
        if whole:
            base = base * base
    return result


def pow_array(x: np.ndarray, exponent: float) -> np.ndarray:
    """:func:`pow` of every element, with one exponent for all."""
    x = np.asarray(x, dtype=float)
    if exponent == 0.0:
        return np.ones_like(x)
    whole = _integer_exponent(exponent)
    if whole is None:
        return exp_array(exponent * log_array(x))
    result, base = None, x
    while whole:
        if whole & 1:
            result = base if result is None else result * base
        whole >>= 1
        if whole:
            base = base * base
    return result


def ordered_sum(terms: np.ndarray, axis: int = -1) -> np.ndarray:
    """The sum along ``axis``, added one index at a time from zero: ``((0 + t₀) + t₁) + …``.

    NumPy's ``sum`` adds pairwise or sequentially depending on the array's layout, and a
    matrix product may use any order, so one vessel and a whole fleet would round their
    sums differently; this order is the same for every shape.
    """
    terms = np.asarray(terms)
    moved = np.moveaxis(terms, axis, 0)
    total = np.zeros(moved.shape[1:], dtype=terms.dtype)
    for term in moved:
        total = total + term
    return total
