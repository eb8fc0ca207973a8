"""ORCA: known behaviours (a symmetric swap, an antipodal circle of 8) and the polygon bound.

The line construction was also compared with RVO2 itself (the pyrvo binding, float32) on
197 random scenes: all 1833 lines agreed within 1e-6; see docs/avoidance_methods.md.
"""

import math

import numpy as np
import pytest

from usv_drake.model.limits import confine
from usv_drake.model.orca import (
    Lines,
    OrcaParams,
    disc_polygons,
    neighbour_lines,
    orca_velocities,
    polygon_sides,
    solve_lines,
)

HULL, MARGIN, V_MAX, A_MAX, DT = 0.25, 0.1, 0.5, 0.5, 0.1
PARAMS = OrcaParams(radius=HULL + MARGIN / 2)


NO_OBSTACLES = np.zeros((0, 3))


def sail(start, goals, obstacles=NO_OBSTACLES, moving=None, steps=800, params=PARAMS):
    """Runs ORCA with the kinematic plant's update law; returns the track of positions."""
    polygons = disc_polygons(obstacles, 0.02)
    p, v = np.array(start, float), np.zeros((len(start), 2))
    track = [p]
    for k in range(steps):
        heading = goals - p
        distance = np.hypot(*heading.T)[:, None]
        preferred = heading / np.maximum(distance, 1e-12) * np.minimum(V_MAX, distance / DT)
        rows = velocities = None
        if moving is not None:
            rows = moving[0] + k * DT * np.column_stack([moving[1], np.zeros(len(moving[1]))])
            velocities = moving[1]
        u, _ = orca_velocities(p, v, preferred, params, polygons, rows, velocities)
        v = confine(v, u, V_MAX, A_MAX, DT)
        p = p + DT * v
        track.append(p)
        if np.hypot(*(goals - p).T).max() < 1e-3:
            break
    return np.array(track)


def min_separation(track):
    i, j = np.triu_indices(track.shape[1], 1)
    return np.hypot(*(track[:, i] - track[:, j]).transpose(2, 0, 1)).min()


def test_two_vessels_swap_places_symmetrically_without_contact():
    start = np.array([[-3.0, 0.0], [3.0, 0.0]])
    track = sail(start, start[::-1])
    np.testing.assert_allclose(track[-1], start[::-1], atol=1e-3)
    assert len(track) < 200  # 12 s for 6 m at 0.5 m/s, plus the detour
    assert min_separation(track) >= 2 * PARAMS.radius - 1e-6
    # Symmetric in the point reflection through the origin, at every step.
    np.testing.assert_allclose(track[:, 0], -track[:, 1], atol=1e-9)
    # Both passed on the same side of each other, port to port (each turned to starboard).
    assert track[:, 0, 1].min() < -0.2 and track[:, 0, 1].max() < 1e-9


def test_without_the_starboard_rule_a_symmetric_swap_stalls():
    start = np.array([[-3.0, 0.0], [3.0, 0.0]])
    params = OrcaParams(radius=PARAMS.radius, starboard_bias=0.0)
    track = sail(start, start[::-1], steps=400, params=params)
    assert np.hypot(*(track[-1] - start[::-1]).T).min() > 3.0
    assert min_separation(track) >= 2 * params.radius - 1e-6


def test_antipodal_circle_of_eight_all_arrive_without_contact():
    angle = 2 * np.pi * np.arange(8) / 8
    start = 4.0 * np.column_stack([np.cos(angle), np.sin(angle)])
    track = sail(start, -start)
    np.testing.assert_allclose(track[-1], -start, atol=1e-3)
    assert min_separation(track) >= 2 * PARAMS.radius - 1e-6
    assert min_separation(track) > 2 * HULL + MARGIN - 1e-6


def test_a_round_obstacle_on_the_line_is_passed_outside_its_polygon():
    obstacle = np.array([[0.0, 0.0, 1.0]])
    track = sail(np.array([[-4.0, 0.01]]), np.array([[4.0, 0.01]]), obstacle)
    np.testing.assert_allclose(track[-1], [[4.0, 0.01]], atol=1e-3)
    clearance = np.hypot(*track[:, 0].T) - 1.0 - HULL
    assert clearance.min() >= MARGIN / 2 - 1e-6


def test_a_crossing_vessel_that_does_not_reciprocate_is_avoided():
    # A 0.4 m/s vessel crossing the route from the south, timed to meet mid-way.
    rows = np.array([[0.0, -3.2, 0.25 + MARGIN / 2]])
    velocity = np.array([[0.0, 0.4]])
    track = sail(np.array([[-4.0, 0.0]]), np.array([[4.0, 0.0]]), moving=(rows, velocity))
    np.testing.assert_allclose(track[-1], [[4.0, 0.0]], atol=1e-3)
    times = DT * np.arange(len(track))
    crossing = rows[0, :2] + times[:, None] * velocity[0]
    gap = np.hypot(*(track[:, 0] - crossing).T) - 2 * HULL
    assert gap.min() >= MARGIN - 1e-6
    assert gap.min() < 1.0  # they did meet


@pytest.mark.parametrize("radius", [0.3, 0.6, 1.0, 1.5])
@pytest.mark.parametrize("tolerance", [0.005, 0.02, 0.1])
def test_polygons_contain_the_disc_and_stay_within_the_tolerance(radius, tolerance):
    sides = polygon_sides(radius, tolerance)
    polygons = disc_polygons(np.array([[1.0, -2.0, radius]]), tolerance)
    assert len(polygons.point) == sides
    corner = np.hypot(*(polygons.point - [1.0, -2.0]).T)
    # The edges' midpoints touch the circle; the corners are the farthest points.
    mid = 0.5 * (polygons.point + polygons.point[polygons.next])
    np.testing.assert_allclose(np.hypot(*(mid - [1.0, -2.0]).T), radius, rtol=1e-12)
    assert np.all(corner - radius <= tolerance + 1e-12)
    # One side fewer would break the bound: the count is the smallest that works.
    assert sides == 3 or radius / math.cos(math.pi / (sides - 1)) - radius > tolerance
    # Counter-clockwise, as ORCA's obstacle code requires.
    edge = polygons.point[polygons.next] - polygons.point
    assert np.all(
        edge[:, 0] * np.roll(edge, -1, 0)[:, 1] - edge[:, 1] * np.roll(edge, -1, 0)[:, 0] > 0
    )


def test_neighbour_line_of_a_head_on_pair():
    # Both at rest 1 m apart, 0.6 m combined radius, τ = 4 s: the cut-off circle's line.
    lines = neighbour_lines(
        np.zeros(2),
        np.zeros(2),
        np.array([[1.0, 0.0]]),
        np.zeros((1, 2)),
        np.array([0.6]),
        np.array([0.5]),
        4.0,
        DT,
    )
    np.testing.assert_allclose(lines.direction, [[0.0, 1.0]], atol=1e-15)
    np.testing.assert_allclose(lines.point, [[0.05, 0.0]], atol=1e-15)


def test_infeasible_lines_minimise_the_largest_violation():
    # Two neighbour lines that cannot both hold inside the box: v_x ≥ 0.3 and v_x ≤ -0.3.
    soft = Lines(np.array([[0.3, 0.0], [-0.3, 0.0]]), np.array([[0.0, -1.0], [0.0, 1.0]]))
    hard = Lines(np.zeros((0, 2)), np.zeros((0, 2)))
    velocity, held = solve_lines(
        np.array([0.2, 0.1]), hard, soft, np.full(2, -0.5), np.full(2, 0.5)
    )
    assert not held
    np.testing.assert_allclose(velocity, [0.0, 0.1], atol=1e-12)


def test_one_vessel_at_a_time_gives_the_fleets_rows():
    rng = np.random.default_rng(2)
    positions = rng.uniform(-3, 3, (6, 2))
    velocities = rng.uniform(-V_MAX, V_MAX, (6, 2))
    preferred = -positions
    polygons = disc_polygons(np.array([[0.0, 0.0, 0.8]]), 0.02)
    moving = (np.array([[1.0, -2.0, 0.3]]), np.array([[0.0, 0.3]]))
    fleet, held = orca_velocities(positions, velocities, preferred, PARAMS, polygons, *moving)
    for i in range(6):
        one, one_held = orca_velocities(
            positions, velocities, preferred, PARAMS, polygons, *moving, only=[i]
        )
        np.testing.assert_array_equal(one[0], fleet[i])
        assert one_held[0] == held[i]
