"""Powers and ordered sums of ieee_math: the float and array forms agree, and sums keep order."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from usv_drake.model import ieee_math

magnitudes = st.floats(0.0, 1e6, width=64)
exponents = st.one_of(
    st.sampled_from([0.0, 1.0, 2.0, 3.0, 5.0, 0.5, 1.5, -1.0, 64.0, 65.0]),
    st.floats(-4.0, 8.0, width=64),
)


def bits(values) -> list[int]:
    array = np.atleast_1d(np.asarray(values, dtype=float))
    return np.where(np.isnan(array), np.nan, array).view(np.int64).tolist()


@given(x=st.lists(magnitudes, min_size=1, max_size=20), exponent=exponents)
def test_the_float_form_of_power_gives_the_bits_of_the_array_form(x, exponent):
    with np.errstate(all="ignore"):
        one_by_one = [ieee_math.power(v, exponent) for v in x]
        assert bits(one_by_one) == bits(ieee_math.power_array(np.array(x), exponent))


def test_whole_exponents_are_repeated_products_and_zero_gives_one():
    x = np.array([0.0, 0.3, 1.7, 12.5])
    assert bits(ieee_math.power_array(x, 2.0)) == bits(x * x)
    assert bits(ieee_math.power_array(x, 3.0)) == bits(x * x * x)
    assert bits(ieee_math.power_array(x, 5.0)) == bits((x * x) * (x * x) * x)
    assert ieee_math.power(0.0, 0.0) == 1.0 and ieee_math.power(0.0, 2.5) == 0.0
    assert ieee_math.power(2.0, 0.5) == pytest.approx(2.0**0.5, rel=1e-15)
    assert ieee_math.power(3.0, float("inf")) == float("inf")


def test_ordered_sum_adds_left_to_right_on_any_axis():
    # 1 + 1e-16 + 1e-16 is 1 left to right, but 1 + 2e-16 otherwise: the order shows.
    terms = np.array([[1.0, 1e-16, 1e-16], [1e-16, 1e-16, 1.0]])
    assert ieee_math.ordered_sum(terms).tolist() == [1.0, 1.0 + 2e-16]
    assert ieee_math.ordered_sum(terms.T, axis=0).tolist() == [1.0, 1.0 + 2e-16]
    assert ieee_math.ordered_sum(np.zeros((4, 0, 2)), axis=-2).shape == (4, 2)
