"""The kernels compiled to machine code by Numba, with IEEE 754's operations only.

Each kernel is written once, as a Python function of floats. :func:`float_kernel` compiles it
(the float form, which the per-vessel laws call), and :func:`array_kernel` makes its array form
a NumPy ufunc of the same compiled function, element by element: one pass over an array where
a kernel written in NumPy operations made one pass per line of its algorithm, and the two forms
agree to the bit by construction.

Numba compiles without fast-math, so LLVM neither fuses a product and a sum into one
rounding (no FMA) nor reorders the operations: every operation rounds as CPython rounds it,
on any CPU, whatever instructions the machine offers. ``tests/test_compiled_kernels.py`` holds
each compiled kernel to its Python function's bits and reads the machine code for fused
operations; the golden files hold whole simulations to them. Division by zero gives IEEE
754's infinity or NaN (Numba's ``numpy`` error model) instead of raising; the algorithms
never divide by zero on the paths they take.

The machine code is cached beside the sources (``cache=True``; Numba takes its own cache
folder where that is read-only), keyed by the CPU, so only the first process on a machine
compiles. With ``NUMBA_DISABLE_JIT=1`` the same functions run as plain Python.
"""

import functools
from collections.abc import Callable

import numba
import numpy as np

#: Numba's options for every kernel.
OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False}


def float_kernel(signature: str) -> Callable[[Callable], Callable]:
    """Compiles a public float form now, for ``signature`` (arguments are converted to it)."""
    return numba.njit(signature, **OPTIONS)


def helper(function: Callable) -> Callable:
    """Compiles a kernel's helper with the float form that calls it (types inferred)."""
    return numba.njit(**OPTIONS)(function)


def array_kernel(signature: str) -> Callable[[Callable], Callable[..., np.ndarray]]:
    """Makes ``function`` (a call of a float form) the array form: a ufunc of every element.

    The array form broadcasts its arguments, converts them to float64, and returns a NumPy
    scalar for scalar arguments, as NumPy's own functions do. It raises no floating-point
    warning: a kernel's branch may overflow on the way to a finite result (``atan2`` of a
    huge ratio is ``±π/2``) or compare a NaN, and NumPy would report the flags it leaves.
    """

    def make(function: Callable) -> Callable[..., np.ndarray]:
        if numba.config.DISABLE_JIT:  # the Python source, interpreted (the tests compare)
            ufunc = np.vectorize(function, otypes=[np.float64])
        else:
            ufunc = numba.vectorize([signature], cache=True)(function).ufunc

        @functools.wraps(function)
        def array_form(*args: np.ndarray | float) -> np.ndarray:
            with np.errstate(all="ignore"):
                return ufunc(*args)

        return array_form

    return make
