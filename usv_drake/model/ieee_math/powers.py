"""Powers with one exponent: repeated squaring for whole exponents, else ``exp(y·log x)``."""

import math

import numpy as np

from usv_drake.model.ieee_math.elements import exp_array, log_array
from usv_drake.model.ieee_math.exponential import exp
from usv_drake.model.ieee_math.logarithm import log


def _integer_exponent(exponent: float) -> int | None:
    """``exponent`` as an int when it is a whole number from 1 to 64, else None."""
    if math.isfinite(exponent) and exponent == int(exponent) and 1 <= exponent <= 64:
        return int(exponent)
    return None


def power(x: float, exponent: float) -> float:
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


def power_array(x: np.ndarray, exponent: float) -> np.ndarray:
    """:func:`power` of every element, with one exponent for all."""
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
