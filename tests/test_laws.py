import numpy as np
import pytest

from usv_drake.model import (
    confine,
    consensus_term,
    edge_weight,
    goal_attraction,
    goal_attraction_potential,
    random_kick,
    saturate,
    should_escape,
    traditional_repulsion,
    traditional_repulsion_potential,
)
from usv_drake.model.escape import uniform_draws


def numerical_gradient(potential, point, h=1e-6):
    gradient = np.zeros(2)
    for axis in range(2):
        step = np.zeros(2)
        step[axis] = h
        gradient[axis] = (potential(point + step) - potential(point - step)) / (2 * h)
    return gradient


def test_confine_is_a_per_axis_box_after_the_acceleration_limit():
    velocity = np.array([0.48, -0.10])
    command = np.array([2.0, -0.5])
    # x: within 0.05 of 0.48 gives 0.53, then the speed limit gives 0.5.
    # y: within 0.05 of -0.10 gives -0.15.
    np.testing.assert_allclose(confine(velocity, command, 0.5, 0.5, 0.1), [0.5, -0.15])
    np.testing.assert_allclose(confine(velocity, velocity, 0.5, 0.5, 0.1), velocity)


def test_confine_vectorises_over_a_fleet():
    velocity = np.zeros((3, 2))
    command = np.array([[1.0, 0.0], [0.01, -0.02], [-1.0, 1.0]])
    expected = [[0.05, 0.0], [0.01, -0.02], [-0.05, 0.05]]
    np.testing.assert_allclose(confine(velocity, command, 0.5, 0.5, 0.1), expected)


def test_attraction_is_minus_gradient_of_its_potential_inside_and_outside_saturation():
    goal = np.array([1.0, 2.0])
    for point in ([0.2, 1.5], [-4.0, 7.0], [3.0, -1.0]):
        point = np.array(point)
        numeric = -numerical_gradient(lambda p: goal_attraction_potential(p, goal, 0.2, 2.0), point)
        np.testing.assert_allclose(goal_attraction(point, goal, 0.2, 2.0), numeric, atol=1e-8)


def test_attraction_magnitude_saturates_at_gain_times_length():
    force = goal_attraction(np.array([0.0, 0.0]), np.array([30.0, 40.0]), 0.2, 2.0)
    np.testing.assert_allclose(force, [0.24, 0.32])
    np.testing.assert_array_equal(goal_attraction(np.ones(2), np.ones(2), 0.2, 2.0), [0, 0])


def test_traditional_repulsion_is_minus_gradient_of_its_potential():
    obstacles = np.array([[0.0, 0.0, 0.0], [1.2, 0.3, 0.5], [5.0, 5.0, 1.0]])
    for point in ([0.4, 0.3], [0.9, -0.2], [0.5, 0.9]):
        point = np.array(point)
        numeric = -numerical_gradient(
            lambda p: traditional_repulsion_potential(p, obstacles, 1.5, 1.0), point
        )
        np.testing.assert_allclose(
            traditional_repulsion(point, obstacles, 1.5, 1.0), numeric, rtol=1e-6, atol=1e-8
        )


def test_traditional_repulsion_matches_the_reference_formula_for_points():
    p = np.array([0.3, 0.4])
    q = np.array([[0.0, 0.0, 0.0]])
    d = 0.5
    expected = (1 / d - 1 / 1.0) / d**3 * p
    np.testing.assert_allclose(traditional_repulsion(p, q, 1.0, 1.0), expected, rtol=1e-15)


def test_repulsion_zero_beyond_range_and_measured_to_the_surface():
    obstacle = np.array([[0.0, 0.0, 2.0]])
    np.testing.assert_array_equal(
        traditional_repulsion(np.array([3.01, 0]), obstacle, 1, 1), [0, 0]
    )
    inside = traditional_repulsion(np.array([2.5, 0.0]), obstacle, 1.0, 1.0)
    np.testing.assert_allclose(inside, [(1 / 0.5 - 1) / 0.25, 0.0])


def test_repulsion_finite_at_an_obstacle_centre():
    force = traditional_repulsion(np.zeros(2), np.array([[0.0, 0.0, 0.0]]), 1.0, 1.0)
    assert np.all(np.isfinite(force)) and force[0] > 0


def test_consensus_term_is_zero_in_formation_and_weighted_out_of_it():
    offsets = np.array([[1.0, 0.0], [0.0, 1.0]])
    position = np.array([5.0, 5.0])
    in_slot = position + offsets
    weights = np.array([1.0, 0.5])
    np.testing.assert_array_equal(consensus_term(position, in_slot, offsets, weights), [0, 0])
    error = np.array([0.3, -0.4])
    s = consensus_term(position, in_slot + [error, [0, 0]], offsets, weights)
    # (5 + 1 + 0.3) - 5 - 1 is 0.3 only to rounding.
    np.testing.assert_allclose(s, (2 - np.exp(-0.25)) * error, rtol=1e-13)


def test_edge_weight_and_saturate():
    np.testing.assert_allclose(edge_weight(np.array([[0.0, 0.0], [10.0, 0.0]])), [1.0, 2.0])
    np.testing.assert_allclose(saturate(np.array([3.0, 4.0]), 2.0), [1.2, 1.6])
    np.testing.assert_array_equal(saturate(np.array([0.3, 0.4]), 2.0), [0.3, 0.4])
    np.testing.assert_array_equal(saturate(np.zeros(2), 2.0), [0.0, 0.0])


def test_escape_rule_and_kick():
    assert should_escape(np.array([0.1, -0.1]), 1.5, 1.0, 0.1)
    assert not should_escape(np.array([0.11, 0.0]), 1.5, 1.0, 0.1)
    assert not should_escape(np.array([0.0, 0.0]), 1.0, 1.0, 0.1)  # goal too close
    np.testing.assert_array_equal(random_kick([0.0, 0.75]), [-1.0, 0.5])


def test_uniform_draws_follow_the_seeded_stream():
    stream = np.random.RandomState(5489).random_sample(6)
    np.testing.assert_array_equal(uniform_draws(5489, 2, 2), stream[2:4])
    # MT19937 seeded 5489: the first double of the original program.
    assert uniform_draws(5489, 0, 1)[0] == pytest.approx(0.8147236863931789, abs=1e-16)


def test_repulsion_broadcasts_over_a_fleet_with_padding_masks():
    positions = np.array([[0.4, 0.3], [5.0, 5.2]])
    obstacles = np.array([[[0.0, 0.0, 0.0], [9.0, 9.0, 0.0]], [[5.0, 5.0, 0.1], [0.0, 0.0, 0.0]]])
    mask = np.array([[True, False], [True, False]])
    fleet = traditional_repulsion(positions, obstacles, 1.0, 1.0, mask)
    for i in range(2):
        one = traditional_repulsion(positions[i], obstacles[i, :1], 1.0, 1.0)
        np.testing.assert_allclose(fleet[i], one, rtol=1e-15)
    potentials = traditional_repulsion_potential(positions, obstacles, 1.0, 1.0, mask)
    assert potentials.shape == (2,)
    np.testing.assert_allclose(
        potentials[1], traditional_repulsion_potential(positions[1], obstacles[1, :1], 1.0, 1.0)
    )
