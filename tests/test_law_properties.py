"""Property-based tests of laws/ (hypothesis): what must hold for every input, not examples.

Every repulsion law in ``laws.LAWS`` is covered automatically, so laws added later are held
to the same properties. Coordinates range over ±1e6 m, the sane bound beyond which
validation refuses inputs and the simulation monitor stops a run.

The examples are derandomised so CI is reproducible; to explore further, run e.g.
``USV_PROPERTY_EXAMPLES=5000 USV_PROPERTY_RANDOM=1 pytest tests/test_law_properties.py``.
"""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from usv_drake.model import (
    LAWS,
    RepulsionParams,
    confine,
    consensus_term,
    edge_weight,
    goal_attraction,
    goal_attraction_potential,
    saturate,
)
from usv_drake.scenario.schema import SANE_BOUND

LAW_NAMES = sorted(LAWS)
SETTINGS = settings(
    max_examples=int(os.environ.get("USV_PROPERTY_EXAMPLES", "150")),
    derandomize=not os.environ.get("USV_PROPERTY_RANDOM"),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)

coordinate = st.floats(-SANE_BOUND, SANE_BOUND, allow_nan=False, allow_infinity=False)
local = st.floats(-20.0, 20.0, allow_nan=False, allow_infinity=False)
positive = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)
point = st.tuples(coordinate, coordinate).map(np.array)
local_point = st.tuples(local, local).map(np.array)
params = st.builds(RepulsionParams, gain=positive, influence_range=st.floats(1e-9, 50.0))
angle = st.floats(0.0, 2 * math.pi)


def numerical_gradient(potential, at: np.ndarray, h: float) -> np.ndarray:
    """Central differences (error ~ h² U''')."""
    steps = np.eye(2) * h
    return np.array([(potential(at + s) - potential(at - s)) / (2 * h) for s in steps])


@st.composite
def smooth_scene(draw):
    """A vessel, its goal, parameters and 1-4 obstacles, none near a kink of the laws.

    Each obstacle's surface is placed at a drawn distance from the vessel, either well
    inside the influence range or well beyond it, so the potentials are smooth around the
    vessel and finite differences apply.
    """
    gain = draw(st.floats(0.1, 10.0))
    influence = draw(st.floats(0.5, 3.0))
    position = draw(local_point)
    goal = position + draw(st.floats(1.0, 30.0)) * _unit(draw(angle))
    rows = []
    for _ in range(draw(st.integers(1, 4))):
        radius = draw(st.sampled_from([0.0, draw(st.floats(0.0, 1.5))]))
        inside = draw(st.booleans())
        gap = (
            draw(st.floats(0.1, influence - 0.05))
            if inside
            else draw(st.floats(influence + 0.05, influence + 3.0))
        )
        centre = position + (radius + gap) * _unit(draw(angle))
        rows.append([*centre, radius])
    return position, np.array(rows), goal, RepulsionParams(gain=gain, influence_range=influence)


def _unit(theta: float) -> np.ndarray:
    return np.array([math.cos(theta), math.sin(theta)])


def _surface_distances(position, obstacles):
    return np.hypot(*(position - obstacles[:, :2]).T) - obstacles[:, 2]


@pytest.mark.parametrize("law", LAW_NAMES)
@SETTINGS
@given(scene=smooth_scene())
def test_every_repulsion_force_is_minus_the_gradient_of_its_potential(law, scene):
    position, obstacles, goal, prm = scene
    force, potential = LAWS[law]
    h = 1e-6 * max(1.0, float(np.max(np.abs(position))))
    numeric = -numerical_gradient(lambda p: potential(p, obstacles, goal, prm), position, h)
    analytic = force(position, obstacles, goal, prm)
    scale = max(1.0, float(np.linalg.norm(analytic)))
    np.testing.assert_allclose(analytic, numeric, rtol=0, atol=2e-5 * scale)


@SETTINGS
@given(position=local_point, goal=local_point, gain=positive, length=st.floats(0.1, 10.0))
def test_goal_attraction_is_minus_the_gradient_of_its_potential(position, goal, gain, length):
    distance = float(np.linalg.norm(goal - position))
    assume(distance > 1e-3)
    numeric = -numerical_gradient(
        lambda p: goal_attraction_potential(p, goal, gain, length), position, 1e-7
    )
    analytic = goal_attraction(position, goal, gain, length)
    np.testing.assert_allclose(analytic, numeric, rtol=0, atol=1e-5 * max(1.0, gain * length))


@SETTINGS
@given(
    velocity=st.tuples(local, local).map(np.array),
    command=point,
    max_speed=positive,
    max_acceleration=positive,
    time_step=st.floats(1e-3, 1.0),
)
def test_confine_never_exceeds_the_limits(
    velocity, command, max_speed, max_acceleration, time_step
):
    out = confine(velocity, command, max_speed, max_acceleration, time_step)
    assert np.all(np.abs(out) <= max_speed)
    if np.all(np.abs(velocity) <= max_speed):  # from a reachable velocity, one step's change
        step = max_acceleration * time_step
        assert np.all(np.abs(out - velocity) <= step * (1 + 1e-12) + 1e-15 * max_speed)
    # Fleet-shaped input gives the same per-vessel result.
    fleet = confine(np.stack([velocity, velocity]), np.stack([command, command]), max_speed,
                    max_acceleration, time_step)  # fmt: skip
    np.testing.assert_array_equal(fleet, [out, out])


@st.composite
def obstacle_on_a_ray(draw):
    """A vessel, one obstacle in a drawn direction, and two surface distances ``near < far``."""
    prm = draw(params)
    position = draw(local_point)
    goal = draw(local_point)
    radius = draw(st.sampled_from([0.0, draw(st.floats(0.0, 2.0))]))
    direction = _unit(draw(angle))
    far = draw(st.floats(1e-4, 1.0)) * prm.influence_range
    near = draw(st.floats(0.0, 1.0)) * far
    return position, goal, radius, direction, near, far, prm


def _obstacle_at(position, direction, radius, surface_distance):
    centre = position + (radius + surface_distance) * direction
    return np.array([[*centre, radius]])


@pytest.mark.parametrize("law", LAW_NAMES)
@SETTINGS
@given(scene=obstacle_on_a_ray())
def test_repulsion_grows_as_the_distance_shrinks(law, scene):
    """The vessel and its goal stay put; the obstacle comes closer along a ray."""
    position, goal, radius, direction, near, far, prm = scene
    force, potential = LAWS[law]
    at_far = _obstacle_at(position, direction, radius, far)
    at_near = _obstacle_at(position, direction, radius, near)
    assume(_surface_distances(position, at_near)[0] < _surface_distances(position, at_far)[0])
    f_far = np.linalg.norm(force(position, at_far, goal, prm))
    f_near = np.linalg.norm(force(position, at_near, goal, prm))
    assert np.isfinite(f_near) and np.isfinite(f_far)
    assert f_near >= f_far * (1 - 1e-9)
    u_far = potential(position, at_far, goal, prm)
    u_near = potential(position, at_near, goal, prm)
    assert np.isfinite(u_near) and u_near >= u_far * (1 - 1e-9)


@SETTINGS
@given(scene=obstacle_on_a_ray())
def test_traditional_repulsion_pushes_away_from_the_obstacle(scene):
    """However small the influence range, the traditional law never pulls a vessel in."""
    position, goal, radius, direction, near, far, prm = scene
    obstacle = _obstacle_at(position, direction, radius, near)
    # On the very centre there is no "away" (the law picks +x); rounding decides "very",
    # and below 1e-200 m the direction itself is lost to subnormal arithmetic.
    away = position - obstacle[0, :2]
    assume(np.hypot(*away) > 1e-200)
    away /= np.hypot(*away)
    push = LAWS["traditional"].force(position, obstacle, goal, prm)
    assert float(push @ away) >= 0.0
    assert np.linalg.norm(push - (push @ away) * away) <= 1e-9 * np.linalg.norm(push) + 1e-300


@pytest.mark.parametrize("law", LAW_NAMES)
@SETTINGS
@given(
    position=local_point,
    goal=local_point,
    radius=st.floats(0.0, 5.0),
    direction=angle,
    beyond=st.floats(1e-9, 1e3),
    prm=params,
)
def test_repulsion_is_zero_beyond_its_range(law, position, goal, radius, direction, beyond, prm):
    surface = prm.influence_range * (1 + 1e-9) + beyond
    obstacle = _obstacle_at(position, _unit(direction), radius, surface)
    assume(_surface_distances(position, obstacle)[0] > prm.influence_range)
    force, potential = LAWS[law]
    np.testing.assert_array_equal(force(position, obstacle, goal, prm), [0.0, 0.0])
    assert potential(position, obstacle, goal, prm) == 0.0


@st.composite
def any_scene(draw):
    """Anything finite: obstacles anywhere (a vessel on a centre or inside included)."""
    position = draw(point)
    choice = draw(st.integers(0, 3))
    count = draw(st.integers(0, 5))
    rows = []
    for _ in range(count):
        if choice == 0:
            centre = position.copy()  # on the centre: zero distance
        elif choice == 1:
            centre = position + draw(st.floats(-1e-9, 1e-9))  # at a hair's breadth
        else:
            centre = draw(point)
        rows.append([*centre, draw(st.floats(0.0, 1e3))])
    goal = draw(st.sampled_from([position.copy(), draw(point)]))
    return position, np.array(rows).reshape(-1, 3), goal, draw(params)


@pytest.mark.parametrize("law", LAW_NAMES)
@SETTINGS
@given(scene=any_scene())
def test_repulsion_is_finite_for_any_finite_input(law, scene):
    position, obstacles, goal, prm = scene
    force, potential = LAWS[law]
    assert np.all(np.isfinite(force(position, obstacles, goal, prm)))
    assert np.all(np.isfinite(potential(position, obstacles, goal, prm)))
    # A whole fleet at one point, every vessel seeing the others as point obstacles.
    fleet = np.stack([position] * 3)
    others = np.stack([np.array([[*position, 0.0]] * 2)] * 3)
    assert np.all(np.isfinite(force(fleet, others, np.stack([goal] * 3), prm)))


@SETTINGS
@given(position=point, goal=point, gain=positive, length=positive)
def test_attraction_is_finite_for_any_finite_input(position, goal, gain, length):
    for g in (goal, position.copy()):  # anywhere, and at the goal itself
        assert np.all(np.isfinite(goal_attraction(position, g, gain, length)))
        assert np.isfinite(goal_attraction_potential(position, g, gain, length))
    np.testing.assert_array_equal(goal_attraction(position, position.copy(), gain, length), 0)


@st.composite
def neighbourhood(draw):
    count = draw(st.integers(1, 6))
    position = draw(local_point)
    neighbours = np.array([draw(local_point) for _ in range(count)])
    offsets = np.array([draw(local_point) for _ in range(count)])
    weights = np.array([draw(st.floats(0.0, 5.0)) for _ in range(count)])
    return position, neighbours, offsets, weights


@SETTINGS
@given(scene=neighbourhood(), shift=st.tuples(coordinate, coordinate).map(np.array))
def test_consensus_term_is_unchanged_when_the_fleet_is_translated(scene, shift):
    position, neighbours, offsets, weights = scene
    here = consensus_term(position, neighbours, offsets, weights)
    moved = consensus_term(position + shift, neighbours + shift, offsets, weights)
    # Only rounding differs: each difference p_j - p_i loses up to an ulp of |shift|.
    tolerance = 8 * np.finfo(float).eps * (1 + np.max(np.abs(shift)) + 40) * (1 + weights.sum())
    np.testing.assert_allclose(moved, here, rtol=0, atol=4 * tolerance)


@SETTINGS
@given(
    scene=neighbourhood(),
    max_length=positive,
    together=st.booleans(),
)
def test_consensus_is_finite_for_any_finite_input(scene, max_length, together):
    position, neighbours, offsets, weights = scene
    if together:  # every neighbour at the follower's own point, slots too
        neighbours = np.tile(position, (len(neighbours), 1))
        offsets = np.zeros_like(offsets)
    s = consensus_term(position * 5e4, neighbours * 5e4, offsets, weights)
    assert np.all(np.isfinite(s))
    assert np.all(np.isfinite(edge_weight(neighbours * 5e4)))
    bounded = saturate(s, max_length)
    assert np.all(np.isfinite(bounded))
    assert np.linalg.norm(bounded) <= max_length * (1 + 1e-12)
