"""Sums added in one fixed order, whatever the array's shape or layout."""

import numpy as np


def ordered_sum(terms: np.ndarray, axis: int = -1) -> np.ndarray:
    """The sum along ``axis``, added one index at a time from zero: ``((0 + t₀) + t₁) + …``.

    NumPy's ``sum`` adds pairwise or sequentially depending on the array's layout, and a
    matrix product may use any order, so one vessel and a whole fleet would round their
    sums differently; this order is the same for every shape.
    """
    terms = np.asarray(terms)
    moved = np.moveaxis(terms, axis, 0)
    total = np.zeros(moved.shape[1:], dtype=terms.dtype)
    for term in moved:
        total = total + term
    return total
