"""Confidence intervals for success rates: the Wilson score interval."""

import math
from statistics import NormalDist


def wilson_interval(successes: int, runs: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion.

    Unlike the normal approximation ``p ± z √(p(1−p)/n)``, it stays within [0, 1] and does
    not collapse to a point at 0 or ``n`` successes, which is where a benchmark's best
    methods sit (Wilson, 1927; Brown, Cai and DasGupta, 2001)::

        centre = (p + z²/2n) / (1 + z²/n),  half = z √(p(1−p)/n + z²/4n²) / (1 + z²/n).

    Args:
        successes: Number of successes, ``0 ≤ successes ≤ runs``.
        runs: Number of trials, positive.
        confidence: Two-sided confidence level, in (0, 1).

    Returns:
        ``(lower, upper)``.

    Raises:
        ValueError: For counts or a confidence out of range.
    """
    if runs <= 0 or not 0 <= successes <= runs:
        raise ValueError(f"need 0 ≤ successes ≤ runs and runs > 0; got {successes} of {runs}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1); got {confidence}")
    z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
    p = successes / runs
    z2n = z * z / runs
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z * math.sqrt(p * (1.0 - p) / runs + z2n / (4.0 * runs)) / (1.0 + z2n)
    # At 0 or n successes one bound is exactly 0 or 1; rounding must not move it.
    lower = 0.0 if successes == 0 else max(0.0, centre - half)
    upper = 1.0 if successes == runs else min(1.0, centre + half)
    return lower, upper
