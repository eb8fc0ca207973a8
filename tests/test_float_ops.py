"""The float forms of the laws are bit-identical to their array forms.

The per-vessel diagram computes one vessel in Python floats (``model/float_ops.py`` and the
``*_xy`` / one-neighbour forms of the laws); the vectorised engine and every other caller
use the array forms. Bit identity, compared as the float64 bit patterns so that ``-0.0``
differs from ``0.0`` and NaN equals NaN, over wide ranges, tiny and huge magnitudes, signed
zeros, ties and non-finite values.
"""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from usv_drake.model import confine, consensus_term, float_ops, goal_attraction, saturate
from usv_drake.model.attraction import goal_attraction_xy
from usv_drake.model.consensus import one_neighbour_term, saturate_xy
from usv_drake.model.limits import confine_axis

#: Any float64, NaN and infinities included.
anything = st.floats(allow_nan=True, allow_infinity=True, width=64)
#: Finite values over the ranges a scenario may hold, zeros of both signs among them.
ordinary = st.one_of(
    st.floats(-1e4, 1e4, width=64),
    st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, -1e-300, 5e-324]),
)
positive = st.floats(1e-6, 1e3, width=64)

# Overflow to infinity and NaN from infinity are among the cases compared, on purpose.
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def bits(values) -> list[int]:
    """The float64 bit patterns, NaNs made one pattern (NumPy may change a NaN's payload)."""
    array = np.atleast_1d(np.asarray(values, dtype=float))
    array = np.where(np.isnan(array), np.nan, array)
    return array.view(np.int64).tolist()


@pytest.mark.parametrize(
    ("name", "array_form"),
    [
        ("maximum", np.maximum),
        ("minimum", np.minimum),
        ("hypot", np.hypot),
        ("arctan2", np.arctan2),
    ],
)
@given(a=anything, b=anything)
@example(a=0.0, b=-0.0)
@example(a=-0.0, b=0.0)
@example(a=math.nan, b=1.0)
@example(a=1.0, b=math.nan)
@example(a=2.0, b=2.0)
def test_binary_float_ops_round_as_numpy(name, array_form, a, b):
    assert bits(getattr(float_ops, name)(a, b)) == bits(array_form(np.array([a]), np.array([b])))


@pytest.mark.parametrize(
    ("name", "array_form"), [("exp", np.exp), ("cos", np.cos), ("sin", np.sin)]
)
@given(
    values=st.lists(st.one_of(anything, st.floats(-50.0, 50.0, width=64)), min_size=1, max_size=40)
)
def test_unary_float_ops_round_as_numpy_arrays(name, array_form, values):
    """Compared with a whole array, which takes NumPy's vectorised loop, not its scalar one."""
    one_by_one = [getattr(float_ops, name)(v) for v in values]
    assert bits(one_by_one) == bits(array_form(np.array(values)))


@given(velocity=ordinary, command=anything, max_speed=positive, acceleration=positive)
@example(velocity=0.0, command=-0.0, max_speed=1.0, acceleration=1.0)
@example(velocity=-0.0, command=0.0, max_speed=1.0, acceleration=1.0)
@example(velocity=0.45, command=0.5, max_speed=0.5, acceleration=0.5)
@example(velocity=0.5, command=0.5, max_speed=0.5, acceleration=0.5)
@example(velocity=math.nan, command=0.1, max_speed=0.5, acceleration=0.5)
def test_confine_axis_is_confine_on_arrays(velocity, command, max_speed, acceleration):
    time_step = 0.1
    step = acceleration * time_step
    as_floats = [
        confine_axis(velocity, command, max_speed, step),
        confine_axis(-velocity, -command, max_speed, step),
    ]
    as_array = confine(
        np.array([velocity, -velocity]),
        np.array([command, -command]),
        max_speed,
        acceleration,
        time_step,
    )
    assert bits(as_floats) == bits(as_array)


@given(
    position=st.tuples(ordinary, ordinary),
    neighbour=st.tuples(ordinary, ordinary),
    offset=st.tuples(ordinary, ordinary),
    weight=st.one_of(positive, st.just(1.0)),
)
@example(position=(0.0, 0.0), neighbour=(1.5, -0.0), offset=(1.5, 0.0), weight=1.0)
@example(position=(-0.0, -0.0), neighbour=(-0.0, -0.0), offset=(0.0, 0.0), weight=1.0)
def test_one_neighbour_consensus_is_the_consensus_term(position, neighbour, offset, weight):
    as_floats = one_neighbour_term(position, neighbour, offset, weight)
    as_array = consensus_term(
        np.array(position), np.array([neighbour]), np.array([offset]), np.array([weight])
    )
    assert bits(as_floats) == bits(as_array)


@given(x=anything, y=anything, max_length=positive)
@example(x=0.0, y=-0.0, max_length=2.0)
@example(x=2.0, y=0.0, max_length=2.0)
@example(x=-1.2, y=1.6, max_length=2.0)
def test_saturate_on_floats_is_saturate_on_arrays(x, y, max_length):
    assert bits(saturate_xy(x, y, max_length)) == bits(saturate(np.array([x, y]), max_length))


@given(
    position=st.tuples(ordinary, ordinary),
    goal=st.tuples(ordinary, ordinary),
    gain=positive,
    max_length=positive,
)
@example(position=(12.0, 12.0), goal=(12.0, 12.0), gain=0.2, max_length=2.0)
@example(position=(0.0, -0.0), goal=(-0.0, 0.0), gain=0.2, max_length=2.0)
@example(position=(10.0, 12.0), goal=(12.0, 12.0), gain=0.2, max_length=2.0)
@settings(max_examples=300)
def test_goal_attraction_on_floats_is_goal_attraction_on_arrays(position, goal, gain, max_length):
    as_floats = goal_attraction_xy(position, goal, gain, max_length)
    as_array = goal_attraction(np.array(position), np.array(goal), gain, max_length)
    assert bits(as_floats) == bits(as_array)
