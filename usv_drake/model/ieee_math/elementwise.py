"""The array forms' common frame: float64 arguments, broadcast, flat, and NumPy kept quiet.

An array form computes its branches on every element and keeps one; the others may
overflow or divide zero by zero, harmlessly, so NumPy's warnings about them are silenced.
The body sees contiguous one-dimensional float64 arrays (in-place operations then work,
even for a scalar argument), and the result takes the broadcast shape of the arguments.
"""

import functools

import numpy as np


def elementwise(function):
    """``function`` of flat float64 arrays, applied to arguments of any (broadcast) shape."""

    @functools.wraps(function)
    def apply(*args: np.ndarray) -> np.ndarray:
        arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in args))
        shape = arrays[0].shape
        with np.errstate(all="ignore"):
            result = function(*(np.ascontiguousarray(a).reshape(-1) for a in arrays))
        return result.reshape(shape)

    return apply
