"""The kernels compiled to machine code by Numba, with IEEE 754's operations only.

Each kernel is written once, as a Python function of floats. :func:`float_kernel` compiles it
(the float form, which the per-vessel laws call), and :mod:`.elements` compiles the same
function into a loop over an array's elements (the array form): one pass over an array where
a kernel written in NumPy operations made one pass per line of its algorithm, and the two
forms agree to the bit by construction.

Numba compiles without fast-math, so LLVM neither fuses a product and a sum into one
rounding (no FMA) nor reorders the operations: every operation rounds as CPython rounds it,
on any CPU, whatever instructions the machine offers. ``tests/test_ieee_math.py`` holds the
compiled kernels to their Python functions' bits and reads the machine code for fused
operations; the golden files hold whole simulations to them. Division by zero gives IEEE
754's infinity or NaN (Numba's ``numpy`` error model) instead of raising; the algorithms
never divide by zero on the paths they take.

A kernel is compiled when first called. The machine code is cached beside the sources
(``cache=True``; Numba takes its own cache folder where that is read-only, and with no
folder to write at all each process compiles for itself), keyed by the CPU, so only the
first process on a machine compiles. With ``NUMBA_DISABLE_JIT=1`` the same functions run
as plain Python.
"""

import functools
import sys
from collections.abc import Callable

import numba

#: The package whose namespace re-exports the float forms.
PACKAGE = "usv_drake.model.ieee_math"

#: Every float form's placeholder, by name (its source and signature, once compiled too).
FLOAT_FORMS: dict[str, "FloatKernel"] = {}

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
        FLOAT_FORMS[source.__name__] = self

    def compiled(self) -> Callable:
        """The compiled function: its CPython entry point (the source without the JIT).

        The entry point takes this placeholder's place in :mod:`usv_drake.model.ieee_math`,
        so that a caller's ``ieee_math.atan2(y, x)`` calls the machine code directly: neither
        the placeholder's Python call nor the dispatcher's resolution of the argument types,
        which a fixed signature does not need (about 0.3 µs of each call's 0.55; the entry
        point converts the arguments to the signature's floats itself). The placeholder
        stays in its own module (the array forms compile its ``source``).
        """
        if self._compiled is None:
            kernel = jit(self.source, self.signature)
            if kernel is not self.source:  # with the JIT disabled, njit gives the source back
                kernel = kernel.overloads[kernel.signatures[0]].entry_point
            package = sys.modules.get(PACKAGE)
            if package is not None and getattr(package, self.__name__, None) is self:
                setattr(package, self.__name__, kernel)
            self._compiled = kernel
        return self._compiled

    def __call__(self, *args: float) -> float | tuple[float, ...]:
        """The kernel's value at ``args``."""
        return (self._compiled or self.compiled())(*args)


def float_kernel(signature: str) -> Callable[[Callable], FloatKernel]:
    """Makes a Python function of floats a float form, compiled for ``signature``."""
    return functools.partial(FloatKernel, signature=signature)


def helper(function: Callable) -> Callable:
    """Compiles a kernel's helper with the float form that calls it (types inferred)."""
    return jit(function)


def jit(function: Callable, signature: str | None = None) -> Callable:
    """Numba's ``njit`` of ``function`` with :data:`OPTIONS` (for ``signature``, now).

    Where Numba finds no folder to cache in (the sources read-only and no writable user
    cache), the machine code is compiled for this process alone instead.
    """
    arguments = () if signature is None else (signature,)
    try:
        return numba.njit(*arguments, **OPTIONS)(function)
    except RuntimeError as error:
        if "cannot cache" not in str(error):
            raise
        return numba.njit(*arguments, **{**OPTIONS, "cache": False})(function)
