"""The array forms' common frame: float64 arguments, broadcast, flat, and NumPy kept quiet.

An array form computes its branches on every element and keeps one; the others may
overflow or divide zero by zero, harmlessly, so NumPy's warnings about them are silenced.
The body sees contiguous one-dimensional float64 arrays (in-place operations then work,
even for a scalar argument), and the result takes the broadcast shape of the arguments (a
NumPy scalar for scalar arguments, as a ufunc returns).
Long arrays go through in blocks of ``BLOCK`` elements, so that the many temporaries of a
kernel stay in the CPU's cache; every element's operations are the same either way.
"""

import functools

import numpy as np

#: Elements per block of a long array (a few temporaries of 64 KiB fit in a core's L2 cache).
BLOCK = 8192


#: Up to this many elements, an array form with a float form calls that per element: a
#: kernel's fifty array operations cost more than a few float calls on so few numbers, and
#: the two forms give the same bits (the tests hold them to it).
FEW = 16


def elementwise(function=None, *, scalar=None):
    """``function`` of flat float64 arrays, applied to arguments of any (broadcast) shape.

    ``function`` returns one array, or a tuple of arrays (``sincos_array``). Used bare
    (``@elementwise``) or with the kernel's float form (``@elementwise(scalar=hypot)``),
    which then serves arrays of at most :data:`FEW` elements.
    """
    if function is None:
        return functools.partial(elementwise, scalar=scalar)

    @functools.wraps(function)
    def apply(*args: np.ndarray) -> np.ndarray | tuple[np.ndarray, ...]:
        if scalar is not None and _few_alike(args):  # the laws' common call, kept short
            values = [scalar(*numbers) for numbers in zip(*(a.tolist() for a in args), strict=True)]
            return np.array(values, dtype=np.float64)
        arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in args))
        shape = arrays[0].shape
        flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
        if scalar is not None and flat[0].size <= FEW:
            values = [scalar(*numbers) for numbers in zip(*(a.tolist() for a in flat), strict=True)]
            return _shaped(np.array(values, dtype=np.float64), shape)
        with np.errstate(all="ignore"):
            if flat[0].size <= 2 * BLOCK:
                results = function(*flat)
            else:
                parts = [
                    function(*(a[start : start + BLOCK] for a in flat))
                    for start in range(0, flat[0].size, BLOCK)
                ]
                if isinstance(parts[0], tuple):
                    results = tuple(np.concatenate(column) for column in zip(*parts, strict=True))
                else:
                    results = np.concatenate(parts)
        if isinstance(results, tuple):
            return tuple(_shaped(r, shape) for r in results)
        return _shaped(results, shape)

    return apply


def _few_alike(args: tuple) -> bool:
    """Whether the arguments are float64 vectors of one length, at most :data:`FEW`."""
    first = args[0]
    if type(first) is not np.ndarray or first.ndim != 1 or first.size > FEW:
        return False
    return all(
        type(a) is np.ndarray and a.dtype == np.float64 and a.shape == first.shape for a in args
    )


def _shaped(result: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``result`` in ``shape``: a NumPy scalar for a scalar argument, as a ufunc returns."""
    result = result.reshape(shape)
    return result if shape else result[()]
