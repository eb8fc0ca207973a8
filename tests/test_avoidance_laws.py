"""The avoidance laws of laws/ (Eq. 20-22) and the tangent escape's rules, as pure maths."""

import numpy as np
import pytest

from usv_drake.analysis.measures import collision_count, fleet_arrival_step
from usv_drake.model import (
    LAWS,
    RepulsionParams,
    escape_command,
    escape_side,
    improved_repulsion,
    improved_repulsion_potential,
    next_escape_state,
    sensor_weighted_repulsion,
    should_leave_escape,
    tangent_push,
    traditional_repulsion,
)

from .test_laws import numerical_gradient

OBSTACLES = np.array([[0.0, 0.0, 0.0], [1.2, 0.3, 0.5], [5.0, 5.0, 1.0]])
GOAL = np.array([3.0, -1.0])
POINTS = ([0.4, 0.3], [0.9, -0.2], [0.5, 0.9])


@pytest.mark.parametrize("law", sorted(LAWS))
@pytest.mark.parametrize(
    "params", [RepulsionParams(1.5, 1.0, 2.0, 1.0), RepulsionParams(0.7, 1.3, 1.0, 4.0)]
)
def test_every_law_is_minus_the_gradient_of_its_potential(law, params):
    for point in map(np.array, POINTS):
        numeric = -numerical_gradient(
            lambda p: LAWS[law].potential(p, OBSTACLES, GOAL, params), point
        )
        force = LAWS[law].force(point, OBSTACLES, GOAL, params)
        np.testing.assert_allclose(force, numeric, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("law", sorted(LAWS))
def test_every_law_broadcasts_over_a_fleet_with_padding_masks(law):
    positions = np.array([[0.4, 0.3], [5.0, 5.2]])
    goals = np.array([[3.0, -1.0], [7.0, 7.0]])
    obstacles = np.array([[[0.0, 0.0, 0.0], [9.0, 9.0, 0.0]], [[5.0, 5.0, 0.1], [0.0, 0.0, 0.0]]])
    mask = np.array([[True, False], [True, False]])
    params = RepulsionParams(1.0, 1.0, 2.0, 2.0)
    fleet = LAWS[law].force(positions, obstacles, goals, params, mask)
    potentials = LAWS[law].potential(positions, obstacles, goals, params, mask)
    for i in range(2):
        one = LAWS[law].force(positions[i], obstacles[i, :1], goals[i], params)
        np.testing.assert_allclose(fleet[i], one, rtol=1e-15)
        np.testing.assert_allclose(
            potentials[i], LAWS[law].potential(positions[i], obstacles[i, :1], goals[i], params)
        )


def test_improved_law_with_exponent_zero_is_the_traditional_law():
    # Equal to rounding only: the traditional law is evaluated in the reference program's order.
    for point in map(np.array, POINTS):
        np.testing.assert_allclose(
            improved_repulsion(point, OBSTACLES, GOAL, 1.0, 1.0, 0.0, 3.0),
            traditional_repulsion(point, OBSTACLES, 1.0, 1.0),
            rtol=1e-14,
        )


def test_improved_law_components_match_eq_21():
    p, q, g = np.array([0.6, 0.0]), np.array([[0.0, 0.0, 0.2]]), np.array([0.6, 3.0])
    rho, rho_g, k, rho0, n, ref = 0.4, 3.0, 1.5, 1.0, 2.0, 2.0
    c = 1 / rho - 1 / rho0
    f1 = k * c * (rho_g / ref) ** n / rho**2 * np.array([1.0, 0.0])  # away from q
    f2 = 0.5 * n * k * c**2 * (rho_g / ref) ** (n - 1) / ref * np.array([0.0, 1.0])  # to g
    np.testing.assert_allclose(improved_repulsion(p, q, g, k, rho0, n, ref), f1 + f2, rtol=1e-14)


def test_improved_law_vanishes_at_the_goal_even_inside_an_obstacles_range():
    obstacle = np.array([[0.0, 0.0, 1.0]])
    goal = np.array([1.3, 0.0])  # 0.3 m from the surface, inside rho0 = 1
    assert np.linalg.norm(traditional_repulsion(goal, obstacle, 1.0, 1.0)) > 10
    np.testing.assert_array_equal(improved_repulsion(goal, obstacle, goal, 1.0, 1.0, 2.0, 5.0), 0)
    assert improved_repulsion_potential(goal, obstacle, goal, 1.0, 1.0, 2.0, 5.0) == 0.0


def test_improved_law_stays_finite_for_exponents_below_one_near_the_goal():
    obstacle = np.array([[0.0, 0.0, 0.0]])
    near_goal = np.array([0.5, 1e-12])
    force = improved_repulsion(near_goal, obstacle, np.array([0.5, 0.0]), 1.0, 1.0, 0.5, 1.0)
    assert np.all(np.isfinite(force))


def test_sensor_weighted_law_is_eq_22_for_points_zero_at_the_range_edge_and_bounded():
    p, q = np.array([0.3, 0.4]), np.array([[0.0, 0.0, 0.0]])
    d, d_max = 0.5, 2.0
    expected = (d_max / d - 1.0) * (p - q[0, :2])  # alpha (x_j - x_obs), Eq. 22
    np.testing.assert_allclose(sensor_weighted_repulsion(p, q, 1.0, d_max), expected, rtol=1e-14)
    edge = np.array([2.0, 0.0])
    np.testing.assert_allclose(sensor_weighted_repulsion(edge, q, 1.0, 2.0), [0, 0], atol=1e-15)
    on_surface = sensor_weighted_repulsion(np.array([1.0, 0.0]), np.array([[0, 0, 1.0]]), 3, 2)
    np.testing.assert_allclose(on_surface, [6.0, 0.0])  # k d_M, never infinite


def test_escape_side_leans_toward_the_goal_and_breaks_exact_ties_counter_clockwise():
    repulsion = np.array([-1.0, 0.0])  # obstacle ahead (+x), pushing back
    assert escape_side(repulsion, np.array([1.0, 0.0])) == 1.0  # dead on the line
    assert escape_side(repulsion, np.array([1.0, 0.2])) == -1.0
    assert escape_side(repulsion, np.array([1.0, -0.2])) == 1.0
    # The counter-clockwise tangent of (-1, 0) is (0, -1); clockwise is (0, 1).
    np.testing.assert_allclose(tangent_push(repulsion, 0.4, 1.0), [0.0, -0.4])
    np.testing.assert_allclose(tangent_push(repulsion, 0.4, -1.0), [0.0, 0.4])
    np.testing.assert_array_equal(tangent_push(np.zeros(2), 0.4, 1.0), [0.0, 0.0])


def test_escape_command_slides_in_range_and_sidesteps_out_of_range():
    attraction, repulsion = np.array([0.4, 0.0]), np.array([-0.4, 0.0])
    np.testing.assert_allclose(escape_command(attraction, repulsion, 0.4, 1.0), [0.0, -0.4])
    # Out of range: on the same side as the slide, at half the speed.
    np.testing.assert_allclose(escape_command(attraction, np.zeros(2), 0.4, 1.0), [0.4, -0.2])
    # A pull larger than the speed is held to it.
    np.testing.assert_allclose(
        escape_command(np.array([1.5, 0.0]), np.zeros(2), 0.5, -1.0), [0.5, 0.25]
    )


def test_escape_state_machine_enters_on_a_blocked_stall_and_leaves_after_progress():
    idle = np.zeros(3)
    attraction, blocked = np.array([0.4, 0.0]), np.array([-0.4, 0.0])
    stalled = np.array([0.02, -0.03])
    entered = next_escape_state(idle, stalled, attraction, blocked, 10.0, 1.0, 0.1)
    np.testing.assert_array_equal(entered, [1.0, 1.0, 10.0])
    # Not when moving, not near the target, not when nothing opposes the attraction.
    for velocity, distance, repulsion in (
        (np.array([0.2, 0.0]), 10.0, blocked),
        (stalled, 0.8, blocked),
        (stalled, 10.0, np.zeros(2)),
    ):
        state = next_escape_state(idle, velocity, attraction, repulsion, distance, 1.0, 0.1)
        np.testing.assert_array_equal(state, idle)
    # Still farther than at entry, or way still blocked: keep sliding on the same side.
    side_push = np.array([0.0, 0.3])
    kept = next_escape_state(entered, stalled, attraction, side_push, 10.2, 1.0, 0.1)
    np.testing.assert_array_equal(kept, entered)
    kept = next_escape_state(entered, stalled, attraction, blocked, 9.0, 1.0, 0.1)
    np.testing.assert_array_equal(kept, entered)
    left = next_escape_state(entered, stalled, attraction, side_push, 9.5, 1.0, 0.1)
    np.testing.assert_array_equal(left, idle)
    assert should_leave_escape(9.5, 10.0, attraction, np.zeros(2))
    assert not should_leave_escape(10.5, 10.0, attraction, np.zeros(2))


def test_collisions_count_contact_onsets_of_hulls_with_obstacles_and_hulls():
    obstacles = np.array([[0.0, 0.0, 1.0]])
    # Vessel 0 grazes the obstacle for two steps (one collision), leaves, touches again;
    # vessels 0 and 1 overlap at the last step.
    track0 = [[3.0, 0.0], [1.2, 0.0], [1.1, 0.0], [3.0, 0.0], [1.2, 0.0], [5.0, 0.0]]
    track1 = [[9.0, 0.0], [9.0, 0.0], [9.0, 0.0], [9.0, 0.0], [9.0, 0.0], [5.4, 0.0]]
    positions = np.stack([np.array(track0), np.array(track1)], axis=1)
    assert collision_count(positions, obstacles, 0.25) == 3
    # A 0.15 m hull clears the obstacle at 1.2 and the other hull at 0.4 apart.
    assert collision_count(positions, obstacles, 0.15) == 1
    assert collision_count(positions, np.zeros((0, 3)), 0.25) == 1


def test_fleet_arrival_needs_every_vessel_in_its_slot():
    offsets = np.array([[0.0, 0.0], [1.0, 0.0]])
    goal = np.array([5.0, 5.0])
    positions = np.array(
        [[[0.0, 0.0], [1.0, 0.0]], [[5.0, 5.0], [4.0, 5.0]], [[5.0, 5.0], [5.9, 5.1]]]
    )
    assert fleet_arrival_step(positions, offsets, goal, 0.5) == 2
    assert fleet_arrival_step(positions[:2], offsets, goal, 0.5) is None


def test_collision_count_of_large_fleets_equals_the_all_pairs_count():
    from usv_drake.analysis.measures import _collision_count_large

    rng = np.random.default_rng(3)
    # 40 steps of 30 vessels jostling in a 6 m square among 8 obstacles: many contacts
    # start, last and end.
    positions = np.cumsum(rng.normal(0.0, 0.08, (40, 30, 2)), axis=0) + rng.uniform(0, 6, (30, 2))
    obstacles = np.column_stack([rng.uniform(0, 6, (8, 2)), rng.uniform(0.0, 0.6, 8)])
    expected = collision_count(positions, obstacles, 0.25)
    assert expected > 20
    assert _collision_count_large(positions, obstacles, 0.25) == expected
    assert _collision_count_large(positions, np.zeros((0, 3)), 0.25) == collision_count(
        positions, np.zeros((0, 3)), 0.25
    )
