"""The Wilson interval against published values and its defining equation."""

import math

import pytest

from usv_drake.analysis.intervals import wilson_interval


def test_published_values():
    # Brown, Cai and DasGupta (2001), and Newcombe (1998) Table I: 81 of 263 -> 0.2553-0.3662;
    # 0 of 10 -> 0-0.2775; 1 of 29 -> 0.0061-0.1718.
    assert wilson_interval(81, 263) == pytest.approx((0.2553, 0.3662), abs=5e-5)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=5e-5)
    assert wilson_interval(1, 29) == pytest.approx((0.0061, 0.1718), abs=5e-5)


def test_bounds_solve_the_score_equation():
    z = 1.959963984540054
    for k, n in [(98, 100), (100, 100), (50, 100), (3, 7)]:
        p = k / n
        for bound in wilson_interval(k, n):
            # |p − π| = z √(π(1−π)/n) at both ends of the interval.
            assert abs(p - bound) == pytest.approx(
                z * math.sqrt(bound * (1 - bound) / n), abs=1e-12
            )


def test_all_successes_keeps_an_upper_bound_of_one_and_a_real_lower_bound():
    lower, upper = wilson_interval(100, 100)
    assert upper == 1.0
    assert lower == pytest.approx(0.963, abs=5e-4)  # 98 % cannot be claimed from 100/100 at 95 %
    assert wilson_interval(100, 100, confidence=0.99)[0] < lower


@pytest.mark.parametrize("args", [(1, 0), (-1, 5), (6, 5)])
def test_bad_counts_are_refused(args):
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(*args)


def test_bad_confidence_is_refused():
    with pytest.raises(ValueError, match="confidence"):
        wilson_interval(1, 2, confidence=1.0)
