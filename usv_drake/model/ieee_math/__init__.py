"""Elementary functions whose every bit IEEE 754 fixes, in a float form and an array form.

Every value that reaches a simulated state goes through these functions (or through
``+ - * / sqrt``, comparisons and exact conversions, which IEEE 754 already fixes). They are
built from those operations alone: ports of fdlibm's algorithms (Sun's freely distributable
libm, as FreeBSD and musl carry it), with exact argument reduction, so that they return the
same bits on every CPU whatever NumPy's SIMD dispatch or the C library's variants. Each is
written once, as a Python function of floats, and compiled by Numba without fast-math
(:mod:`.compiled`): the float form (``sin``) for the per-vessel laws, and the array form
(``sin_array``, :mod:`.elements`), the same function in a loop over an array's elements, for
the vectorised fleets. The two give the same bits for the same input by construction,
including the sign of zero and NaN-ness. Each is within one ulp of the correctly rounded
value: ``usv-drake bench kernels`` measures it against mpmath.
"""

from usv_drake.model.ieee_math.arccosine import acos
from usv_drake.model.ieee_math.arctangent import atan, atan2
from usv_drake.model.ieee_math.elements import (
    acos_array,
    atan2_array,
    atan_array,
    cos_array,
    exp_array,
    expm1_array,
    hypot_array,
    log_array,
    norm_array,
    sin_array,
    sincos_array,
    tanh_array,
)
from usv_drake.model.ieee_math.exponential import exp, expm1
from usv_drake.model.ieee_math.hyperbolic import tanh
from usv_drake.model.ieee_math.hypotenuse import hypot
from usv_drake.model.ieee_math.logarithm import log
from usv_drake.model.ieee_math.ordering import maximum, minimum
from usv_drake.model.ieee_math.powers import power, power_array
from usv_drake.model.ieee_math.sine_cosine import cos, sin, sincos
from usv_drake.model.ieee_math.summation import ordered_sum


def compile_kernels() -> None:
    """Compiles every kernel now, into the cache: the set-up does it, so no run waits for it."""
    for kernel in (sin, cos, sincos, atan, exp, expm1, log, tanh, acos):
        kernel(0.5)
    for kernel in (atan2, hypot):
        kernel(0.5, 0.5)
    sincos_array([0.5])
    atan2_array([0.5], [0.5])


__all__ = [
    "acos",
    "acos_array",
    "atan",
    "atan2",
    "atan2_array",
    "atan_array",
    "compile_kernels",
    "cos",
    "cos_array",
    "exp",
    "exp_array",
    "expm1",
    "expm1_array",
    "hypot",
    "hypot_array",
    "log",
    "log_array",
    "maximum",
    "minimum",
    "norm_array",
    "ordered_sum",
    "power",
    "power_array",
    "sin",
    "sin_array",
    "sincos",
    "sincos_array",
    "tanh",
    "tanh_array",
]
