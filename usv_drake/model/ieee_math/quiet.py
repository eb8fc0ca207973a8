"""Quiet NumPy over the lanes an array form computes and then drops.

Array forms compute every branch on every lane and keep one: the others may overflow or
divide zero by zero, harmlessly. :func:`quietly` keeps NumPy from warning about those lanes.
"""

import functools

import numpy as np


def quietly(function):
    """``function`` run under ``np.errstate(all="ignore")``."""

    @functools.wraps(function)
    def quiet(*args, **kwargs):
        with np.errstate(all="ignore"):
            return function(*args, **kwargs)

    return quiet
