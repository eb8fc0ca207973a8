"""Exact scaling by ``2**k``: a multiplication by a power of two rounds once, as IEEE 754 says.

The kernels look ``2**k`` up in a table, so ``y * 2**k`` is one correctly rounded product.
``2**k`` exists as a float for ``-1074 <= k <= 1023``; beyond (an ``exp`` whose result
overflows or underflows by a hair) the scaling takes two exact halves,
``(y * 2**(k//2)) * 2**(k - k//2)``, whose first product is exact for the ``y`` near 1 the
kernels scale, so it still rounds once.
"""

import numpy as np

from usv_drake.model.ieee_math.compiled import helper

#: The smallest and largest ``k`` of the table.
LOWEST, HIGHEST = -1074, 1023

#: ``POWERS[k - LOWEST] == 2.0**k``; exact, since Python parses ``1p`` hex floats exactly (an
#: array: the compiled kernels read it as a constant).
POWERS = np.array([float.fromhex(f"0x1p{k}") for k in range(LOWEST, HIGHEST + 1)])


@helper
def scale(y: float, k: int) -> float:
    """``y * 2**k``, rounded once, for a ``y`` near 1 (``0.5 <= |y| < 4``) and ``|k| <= 2040``."""
    if LOWEST <= k <= HIGHEST:
        return y * POWERS[k - LOWEST]
    half = k >> 1
    return (y * POWERS[half - LOWEST]) * POWERS[k - half - LOWEST]
