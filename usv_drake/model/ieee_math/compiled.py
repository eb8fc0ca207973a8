"""The kernels compiled to machine code by Numba, with IEEE 754's operations only.

Each kernel is written once, as a Python function of floats. :func:`float_kernel` compiles it
(the float form, which the per-vessel laws call), and :func:`array_kernel` compiles the same
function as a NumPy ufunc, element by element (the array form): one pass over an array where
a kernel written in NumPy operations made one pass per line of its algorithm, and the two forms
agree to the bit by construction.

Numba compiles without fast-math, so LLVM neither fuses a product and a sum into one
rounding (no FMA) nor reorders the operations: every operation rounds as CPython rounds it,
on any CPU, whatever instructions the machine offers. ``tests/test_ieee_math.py`` holds the
compiled kernels to their Python functions' bits and reads the machine code for fused
operations; the golden files hold whole simulations to them. Division by zero gives IEEE
754's infinity or NaN (Numba's ``numpy`` error model) instead of raising; the algorithms
never divide by zero on the paths they take.

A kernel is compiled when first called. The machine code is cached beside the sources
(``cache=True``; Numba takes its own cache folder where that is read-only), keyed by the
CPU, so only the first process on a machine compiles. With ``NUMBA_DISABLE_JIT=1`` the
same functions run as plain Python.
"""

import functools
from collections.abc import Callable

import numba
import numpy as np

#: Numba's options for every kernel.
OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False}


class FloatKernel:
    """A float form: the kernel's Python function, compiled for its signature when first called.

    Compiling (or loading the cached machine code) waits for the first call, so a process
    that simulates nothing (``usv-drake --help``, a scenario refused) loads none of it.

    Attributes:
        source: The Python function.
        signature: Numba's signature; arguments are converted to it (an int to a float).
    """

    def __init__(self, source: Callable, signature: str):
        functools.update_wrapper(self, source)
        self.source = source
        self.signature = signature
        self._compiled = None

    def compiled(self) -> Callable:
        """The compiled function (Numba's dispatcher; the source itself without the JIT)."""
        if self._compiled is None:
            self._compiled = numba.njit(self.signature, **OPTIONS)(self.source)
        return self._compiled

    def __call__(self, *args: float) -> float | tuple[float, ...]:
        """The kernel's value at ``args``."""
        return (self._compiled or self.compiled())(*args)


def float_kernel(signature: str) -> Callable[[Callable], FloatKernel]:
    """Makes a Python function of floats a float form, compiled for ``signature``."""
    return functools.partial(FloatKernel, signature=signature)


def helper(function: Callable) -> Callable:
    """Compiles a kernel's helper with the float form that calls it (types inferred)."""
    return numba.njit(**OPTIONS)(function)


def array_kernel(float_form: FloatKernel, signature: str) -> Callable[..., np.ndarray]:
    """The array form of ``float_form``: the same source, as a ufunc of every element.

    The array form broadcasts its arguments, converts them to float64, and returns a NumPy
    scalar for scalar arguments, as NumPy's own functions do; it is compiled when first
    called. It raises no floating-point warning: a kernel's branch may overflow on the way
    to a finite result (``atan2`` of a huge ratio is ``±π/2``) or compare a NaN, and NumPy
    would report the flags it leaves.

    Args:
        float_form: The kernel.
        signature: The ufunc's signature (float64 arguments and result).
    """
    ufuncs: list[Callable] = []

    def array_form(*args: np.ndarray | float) -> np.ndarray:
        if not ufuncs:
            ufuncs.append(_ufunc(float_form.source, signature))
        with np.errstate(all="ignore"):
            return ufuncs[0](*args)

    name = float_form.__name__ + "_array"
    array_form.__name__ = array_form.__qualname__ = name
    array_form.__module__ = float_form.__module__
    array_form.__doc__ = f":func:`{float_form.__name__}` of every element (broadcast, as float64)."
    return array_form


def _ufunc(source: Callable, signature: str) -> Callable:
    """``source`` compiled as a NumPy ufunc (a vectorised ``source`` without the JIT)."""
    if numba.config.DISABLE_JIT:  # the Python source, interpreted (the tests compare)
        return np.vectorize(source, otypes=[np.float64])
    # A ufunc takes no error model: its division by zero gives IEEE 754's values already.
    return numba.vectorize([signature], cache=True, fastmath=False)(source).ufunc
