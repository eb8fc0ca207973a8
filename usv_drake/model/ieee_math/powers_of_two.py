"""Exact scaling by ``2**k``: a multiplication by a power of two rounds once, as IEEE 754 says.

The float forms look ``2**k`` up in a table; the array forms build it from its bits. Both are
exact, so ``y * 2**k`` is the same correctly rounded product either way. ``2**k`` exists as a
float for ``-1074 <= k <= 1023``; beyond (an ``exp`` whose result overflows or underflows by a
hair) the scaling takes two exact halves, ``(y * 2**(k//2)) * 2**(k - k//2)``, whose first
product is exact for the ``y`` near 1 the kernels scale, so it still rounds once.
"""

import numpy as np

#: The smallest and largest ``k`` of the table.
LOWEST, HIGHEST = -1074, 1023

#: ``POWERS[k - LOWEST] == 2.0**k``; exact, since Python parses ``1p`` hex floats exactly.
POWERS = [float.fromhex(f"0x1p{k}") for k in range(LOWEST, HIGHEST + 1)]


def scale(y: float, k: int) -> float:
    """``y * 2**k``, rounded once, for a ``y`` near 1 (``0.5 <= |y| < 4``) and ``|k| <= 2040``."""
    if LOWEST <= k <= HIGHEST:
        return y * POWERS[k - LOWEST]
    half = k >> 1
    return (y * POWERS[half - LOWEST]) * POWERS[k - half - LOWEST]


def power_array(k: np.ndarray) -> np.ndarray:
    """``2.0**k`` for an integer array with ``-1022 <= k <= 1023`` (normal powers), from bits."""
    return ((k.astype(np.int64) + 1023) << 52).view(np.float64)


def scale_array(y: np.ndarray, k: np.ndarray) -> np.ndarray:
    """:func:`scale` of every element: ``y * 2**k`` in two exact halves (the same bits)."""
    k = k.astype(np.int64)
    half = k >> 1
    return (y * power_array(half)) * power_array(k - half)
