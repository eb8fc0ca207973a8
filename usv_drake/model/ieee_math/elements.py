"""The array forms: a float form applied to every element of an array, compiled as one loop.

``sin_array(x)`` is ``sin`` of every element of ``x`` (any shape, converted to float64, the
result of ``x``'s shape; two arguments broadcast), computed by the very same compiled
source as the float form, so the two agree to the bit by construction. The loops of all
the one-argument kernels are one compiled function, and those of the two-argument kernels
another: a process loads two libraries from the cache (a NumPy ufunc built by Numba
regenerates its C wrapper in every process, about 70 ms each). Compiled loops raise no
floating-point warning (a kernel's branch may overflow on its way to a finite result:
``atan2`` of a huge ratio is ``±π/2``).
"""

import numpy as np

from usv_drake.model.ieee_math import (
    arccosine,
    arctangent,
    exponential,
    hyperbolic,
    hypotenuse,
    logarithm,
    sine_cosine,
)
from usv_drake.model.ieee_math.compiled import helper

# The kernels' sources, compiled into the loops (the float forms are compiled apart).
_SIN = helper(sine_cosine.sin.source)
_COS = helper(sine_cosine.cos.source)
_ATAN = helper(arctangent.atan.source)
_EXP = helper(exponential.exp.source)
_EXPM1 = helper(exponential.expm1.source)
_LOG = helper(logarithm.log.source)
_TANH = helper(hyperbolic.tanh.source)
_ACOS = helper(arccosine.acos.source)
_ATAN2 = helper(arctangent.atan2.source)
_HYPOT = helper(hypotenuse.hypot.source)

ONE_ARGUMENT = ("sin", "cos", "atan", "exp", "expm1", "log", "tanh", "acos")
TWO_ARGUMENTS = ("atan2", "hypot")


@helper
def _one_argument(kernel: int, x: np.ndarray, out: np.ndarray) -> None:
    """``out[i] = f(x[i])`` for the ``kernel``-th function of :data:`ONE_ARGUMENT`."""
    n = out.size
    if kernel == 0:
        for i in range(n):
            out[i] = _SIN(x[i])
    elif kernel == 1:
        for i in range(n):
            out[i] = _COS(x[i])
    elif kernel == 2:
        for i in range(n):
            out[i] = _ATAN(x[i])
    elif kernel == 3:
        for i in range(n):
            out[i] = _EXP(x[i])
    elif kernel == 4:
        for i in range(n):
            out[i] = _EXPM1(x[i])
    elif kernel == 5:
        for i in range(n):
            out[i] = _LOG(x[i])
    elif kernel == 6:
        for i in range(n):
            out[i] = _TANH(x[i])
    else:
        for i in range(n):
            out[i] = _ACOS(x[i])


@helper
def _two_arguments(kernel: int, a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out[i] = f(a[i], b[i])`` for the ``kernel``-th function of :data:`TWO_ARGUMENTS`."""
    n = out.size
    if kernel == 0:
        for i in range(n):
            out[i] = _ATAN2(a[i], b[i])
    else:
        for i in range(n):
            out[i] = _HYPOT(a[i], b[i])


def _flat(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).reshape(-1)


def _shaped(out: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``out`` in ``shape``; a NumPy scalar for a scalar argument, as a ufunc returns."""
    return out.reshape(shape) if shape else out.reshape(())[()]


def _unary(name: str):
    kernel = ONE_ARGUMENT.index(name)

    def array_form(x: np.ndarray | float) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        out = np.empty(x.size)
        _one_argument(kernel, _flat(x), out)
        return _shaped(out, x.shape)

    array_form.__name__ = array_form.__qualname__ = name + "_array"
    array_form.__doc__ = f":func:`{name}` of every element (any shape, as float64)."
    return array_form


def _binary(name: str):
    kernel = TWO_ARGUMENTS.index(name)

    def array_form(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        if a.shape != b.shape:
            a, b = np.broadcast_arrays(a, b)
        out = np.empty(a.size)
        _two_arguments(kernel, _flat(a), _flat(b), out)
        return _shaped(out, a.shape)

    array_form.__name__ = array_form.__qualname__ = name + "_array"
    array_form.__doc__ = f":func:`{name}` of every pair (broadcast, as float64)."
    return array_form


sin_array = _unary("sin")
cos_array = _unary("cos")
atan_array = _unary("atan")
exp_array = _unary("exp")
expm1_array = _unary("expm1")
log_array = _unary("log")
tanh_array = _unary("tanh")
acos_array = _unary("acos")
atan2_array = _binary("atan2")
hypot_array = _binary("hypot")


def sincos_array(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sincos` of every element: ``(sin_array(x), cos_array(x))``, the same bits."""
    return sin_array(x), cos_array(x)


def norm_array(v: np.ndarray) -> np.ndarray:
    """The length of every 2-vector along the last axis: ``hypot_array(v[..., 0], v[..., 1])``."""
    v = np.asarray(v, dtype=np.float64)
    return hypot_array(v[..., 0], v[..., 1])
