"""The float forms of the laws are bit-identical to their array forms.

The per-vessel diagram computes one vessel in Python floats (the float forms of
``model/ieee_math.py`` and the ``*_xy`` / one-neighbour forms of the laws); the vectorised
engine and every other caller use the array forms. Bit identity, compared as the float64
bit patterns so that ``-0.0`` differs from ``0.0`` and NaN equals NaN, over wide ranges,
tiny and huge magnitudes, signed zeros, ties and non-finite values.
"""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from usv_drake.model import (
    LAWS,
    RepulsionParams,
    confine,
    consensus_term,
    goal_attraction,
    ieee_math,
    saturate,
    traditional_repulsion,
)
from usv_drake.model.attraction import goal_attraction_xy
from usv_drake.model.consensus import consensus_xy, one_neighbour_term, saturate_xy
from usv_drake.model.limits import confine_xy
from usv_drake.model.repulsion import traditional_repulsion_xy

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
        ("hypot", ieee_math.hypot_array),
        ("atan2", ieee_math.atan2_array),
    ],
)
@given(a=anything, b=anything)
@example(a=0.0, b=-0.0)
@example(a=-0.0, b=0.0)
@example(a=math.nan, b=1.0)
@example(a=1.0, b=math.nan)
@example(a=2.0, b=2.0)
def test_binary_float_forms_round_as_the_array_forms(name, array_form, a, b):
    assert bits(getattr(ieee_math, name)(a, b)) == bits(array_form(np.array([a]), np.array([b])))


@pytest.mark.parametrize(
    ("name", "array_form"),
    [
        ("exp", ieee_math.exp_array),
        ("cos", ieee_math.cos_array),
        ("sin", ieee_math.sin_array),
        ("tanh", ieee_math.tanh_array),
        ("expm1", ieee_math.expm1_array),
    ],
)
@given(
    values=st.lists(st.one_of(anything, st.floats(-50.0, 50.0, width=64)), min_size=1, max_size=40)
)
def test_unary_float_forms_round_as_the_array_forms(name, array_form, values):
    """Compared with a whole array: the array form's masks must pick each element's branch."""
    one_by_one = [getattr(ieee_math, name)(v) for v in values]
    assert bits(one_by_one) == bits(array_form(np.array(values)))


@given(
    velocity=st.tuples(ordinary, ordinary),
    command=st.tuples(anything, anything),
    max_speed=positive,
    acceleration=positive,
)
@example(velocity=(0.0, -0.0), command=(-0.0, 0.0), max_speed=1.0, acceleration=1.0)
@example(velocity=(-0.0, 0.0), command=(0.0, -0.0), max_speed=1.0, acceleration=1.0)
@example(velocity=(0.45, -0.45), command=(0.5, -0.5), max_speed=0.5, acceleration=0.5)
@example(velocity=(0.5, 0.05), command=(0.5, -0.0), max_speed=0.5, acceleration=0.5)
@example(velocity=(0.05, 0.0), command=(0.0, math.nan), max_speed=0.5, acceleration=0.5)
@example(velocity=(math.nan, 0.1), command=(0.1, math.inf), max_speed=0.5, acceleration=0.5)
def test_confine_on_floats_is_confine_on_arrays(velocity, command, max_speed, acceleration):
    time_step = 0.1
    step = acceleration * time_step
    as_floats = confine_xy(*velocity, *command, max_speed, step)
    as_array = confine(np.array(velocity), np.array(command), max_speed, acceleration, time_step)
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
    assert bits(consensus_xy(position, [neighbour], [offset], [weight])) == bits(as_array)


#: One neighbour's received position, relative offset and weight.
neighbour_rows = st.tuples(
    st.tuples(ordinary, ordinary),
    st.tuples(ordinary, ordinary),
    st.one_of(positive, st.just(1.0), st.just(0.5)),
)


@given(position=st.tuples(ordinary, ordinary), rows=st.lists(neighbour_rows, max_size=5))
@example(position=(0.0, 0.0), rows=[])  # nobody heard: +0
@example(  # two terms that cancel exactly: the sum order decides the sign of zero
    position=(0.0, 0.0),
    rows=[((1.0, -0.0), (0.0, 0.0), 1.0), ((-1.0, 0.0), (0.0, 0.0), 1.0)],
)
@example(  # three terms where a fused or reordered sum would round otherwise
    position=(0.1, 0.2),
    rows=[
        ((0.3, 0.7), (1.5, 0.0), 1.0),
        ((-2.9, 1.1), (-3.0, 0.0), 0.5),
        ((4.0, 4.0), (2.0, 2.0), 1.0),
    ],
)
@example(position=(math.nan, 0.0), rows=[((1.0, 1.0), (0.0, 0.0), 1.0)] * 2)
@example(
    position=(0.0, 0.0), rows=[((math.inf, 1.0), (0.0, 0.0), 1.0), ((1.0, 1.0), (0.0, 0.0), 1.0)]
)
@settings(max_examples=400, deadline=None)
def test_consensus_over_several_neighbours_is_the_consensus_term(position, rows):
    neighbours = [row[0] for row in rows]
    offsets = [row[1] for row in rows]
    weights = [row[2] for row in rows]
    as_floats = consensus_xy(position, neighbours, offsets, weights)
    as_array = consensus_term(
        np.array(position),
        np.array(neighbours, dtype=float).reshape(-1, 2),
        np.array(offsets, dtype=float).reshape(-1, 2),
        np.array(weights, dtype=float),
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
@settings(max_examples=300, deadline=None)
def test_goal_attraction_on_floats_is_goal_attraction_on_arrays(position, goal, gain, max_length):
    as_floats = goal_attraction_xy(position, goal, gain, max_length)
    as_array = goal_attraction(np.array(position), np.array(goal), gain, max_length)
    assert bits(as_floats) == bits(as_array)


#: Obstacle rows ``(x, y, radius)`` near the origin, where the vessels are drawn from, so
#: that rows in range, out of range and exactly at its edge all occur.
near = st.one_of(
    st.floats(-3.0, 3.0, width=64),
    st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, 1e-7, -1e-7, 1e-300]),
)
obstacle_rows = st.tuples(near, near, st.one_of(st.just(0.0), st.floats(0.0, 2.0, width=64)))


def assert_traditional_float_form_exact(position, rows, gain, influence_range):
    flat = [value for row in rows for value in row]
    as_floats = traditional_repulsion_xy(position, flat, gain, influence_range)
    as_array = traditional_repulsion(
        np.array(position), np.array(rows, dtype=float).reshape(-1, 3), gain, influence_range
    )
    if as_floats is None:  # only where Python's division raises and NumPy's gives inf/NaN
        assert not np.all(np.isfinite(as_array)) or influence_range < 1e-150
        return
    assert bits(as_floats) == bits(as_array)


@given(
    position=st.tuples(near, near),
    rows=st.lists(obstacle_rows, max_size=6),
    gain=st.one_of(st.just(1.0), positive),
    influence_range=st.one_of(st.just(1.0), st.floats(0.05, 5.0, width=64)),
)
@example(position=(0.0, 0.0), rows=[(0.0, 0.0, 0.0)], gain=1.0, influence_range=1.0)  # centre
@example(position=(-0.0, 0.0), rows=[(0.0, -0.0, 0.5)], gain=1.0, influence_range=1.0)
@example(position=(1.0, 0.0), rows=[(0.0, 0.0, 0.0)], gain=1.0, influence_range=1.0)  # edge
@example(position=(0.5, 0.0), rows=[(0.0, 0.0, 0.5)], gain=1.0, influence_range=1.0)  # surface
@example(position=(0.2, 0.0), rows=[(0.0, 0.0, 0.5)], gain=1.0, influence_range=1.0)  # inside
@example(position=(1e-7, 0.0), rows=[(0.0, 0.0, 0.0)], gain=1.0, influence_range=1.0)  # floor
@example(  # equal and opposite pushes: the sum order decides the sign of zero
    position=(0.0, 0.0), rows=[(0.5, 0.0, 0.0), (-0.5, 0.0, 0.0)], gain=1.0, influence_range=1.0
)
@example(  # one in range, one beyond: the one beyond adds 0.0 * direction
    position=(0.0, 0.0), rows=[(-2.0, -0.0, 0.0), (0.5, 0.25, 0.0)], gain=1.0, influence_range=1.0
)
@settings(max_examples=500, deadline=None)
def test_traditional_repulsion_on_floats_is_the_array_form(position, rows, gain, influence_range):
    assert_traditional_float_form_exact(position, rows, gain, influence_range)


@given(
    position=st.tuples(anything, anything),
    rows=st.lists(st.tuples(anything, anything, anything), min_size=1, max_size=3),
    influence_range=st.one_of(st.just(1.0), st.floats(1e-310, 1e300, width=64)),
)
@example(position=(math.nan, 0.0), rows=[(0.0, 0.0, 0.0)], influence_range=1.0)
@example(position=(math.inf, 0.0), rows=[(0.0, 0.0, 0.0)], influence_range=1.0)
@example(position=(0.0, 0.0), rows=[(0.0, 0.0, 0.0)], influence_range=1e-300)  # rho² underflows
def test_traditional_repulsion_on_floats_is_exact_or_declines_on_any_input(
    position, rows, influence_range
):
    assert_traditional_float_form_exact(position, rows, 1.0, influence_range)


@pytest.mark.parametrize("name", sorted(LAWS.names()))
@given(
    position=st.tuples(near, near),
    rows=st.lists(obstacle_rows, min_size=1, max_size=4),
    goal=st.tuples(near, near),
)
@settings(max_examples=150, deadline=None)
def test_every_law_with_a_float_form_gives_its_array_force(name, position, rows, goal):
    """A law's ``force_xy``, where it has one, is its ``force`` to the last bit."""
    law = LAWS[name]
    force_xy = getattr(law, "force_xy", None)
    if force_xy is None:
        return  # the per-vessel diagram calls its array force
    params = RepulsionParams(gain=1.0, influence_range=1.0)
    as_floats = force_xy(position, [v for row in rows for v in row], goal, params)
    as_array = law.force(np.array(position), np.array(rows), np.array(goal), params)
    assert as_floats is not None
    assert bits(as_floats) == bits(as_array)


def test_the_paper_reference_law_has_a_float_form():
    """The law of paper_reference.yaml; the others use their array force per vessel."""
    assert hasattr(LAWS["traditional"], "force_xy")
