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
