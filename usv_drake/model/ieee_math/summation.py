"""Sums added in one fixed order, whatever the array's shape or layout."""

import numpy as np


def ordered_sum(terms: np.ndarray, axis: int = -1) -> np.ndarray:
    """The sum along ``axis``, added one index at a time from zero: ``((0 + t₀) + t₁) + …``.

    NumPy's ``sum`` adds pairwise or sequentially depending on the array's layout, and a
    matrix product may use any order, so one vessel and a whole fleet would round their
    sums differently; this order is the same for every shape.
    """
    terms = np.asarray(terms)
    axis = axis % terms.ndim if terms.ndim else 0
    before = (slice(None),) * axis
    total = np.zeros(terms.shape[:axis] + terms.shape[axis + 1 :], dtype=terms.dtype)
    for k in range(terms.shape[axis]):
        total = total + terms[before + (k,)]
    return total
