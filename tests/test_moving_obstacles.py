"""Tracks of moving obstacles: constant velocity and waypoints, one time or many."""

import numpy as np
import pytest

from usv_drake.model.moving_obstacles import (
    make_tracks,
    obstacle_positions,
    obstacle_rows_at,
    obstacle_velocities,
    step_velocities,
)


@pytest.fixture
def tracks():
    # 0: fixed; 1: constant velocity; 2: an L of waypoints that stops; 3: a cyclic square.
    return make_tracks(
        positions=[[1.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]],
        radii=[0.5, 0.3, 0.2, 0.1],
        velocities=[[0.0, 0.0], [0.3, -0.4], [0.0, 0.0], [0.0, 0.0]],
        waypoints=[
            None,
            None,
            np.array([[2.0, 0.0], [2.0, 1.0]]),
            np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        ],
        speeds=[0.0, 0.0, 0.5, 0.25],
        cyclic=[False, False, False, True],
    )


def test_positions_at_chosen_times(tracks):
    at = obstacle_positions(tracks, 3.0)
    np.testing.assert_allclose(at[0], [1.0, 1.0])
    np.testing.assert_allclose(at[1], [0.9, -1.2], atol=1e-15)
    np.testing.assert_allclose(at[2], [1.5, 0.0], atol=1e-15)  # 1.5 m along the first leg
    np.testing.assert_allclose(at[3], [0.75, 0.0], atol=1e-15)
    at = obstacle_positions(tracks, 5.0)
    np.testing.assert_allclose(at[2], [2.0, 0.5], atol=1e-15)  # 2.5 m: round the corner
    at = obstacle_positions(tracks, 100.0)
    np.testing.assert_allclose(at[2], [2.0, 1.0], atol=1e-15)  # stopped at the end
    np.testing.assert_allclose(at[3], [1.0, 0.0], atol=1e-12)  # 25 m = 6¼ laps of 4 m
    np.testing.assert_allclose(obstacle_positions(tracks, 15.0)[3], [0.0, 0.25], atol=1e-12)


def test_velocities(tracks):
    np.testing.assert_allclose(
        obstacle_velocities(tracks, 3.0)[1:], [[0.3, -0.4], [0.5, 0.0], [0.25, 0.0]]
    )
    np.testing.assert_allclose(obstacle_velocities(tracks, 5.0)[2:], [[0.0, 0.5], [0.0, 0.25]])
    np.testing.assert_allclose(obstacle_velocities(tracks, 100.0)[2], [0.0, 0.0])
    assert obstacle_velocities(tracks, 3.0)[0].tolist() == [0.0, 0.0]
    assert tracks.moving.tolist() == [False, True, True, True]


def test_step_velocity_is_the_mean_over_a_step_across_a_corner(tracks):
    # Track 2 reaches its corner at t = 4 s; a step from 3.95 s spends half a step on each leg.
    mean = step_velocities(tracks, 3.95, 0.1)
    np.testing.assert_allclose(mean[2], [0.25, 0.25], atol=1e-12)
    np.testing.assert_allclose(mean[1], [0.3, -0.4], atol=1e-12)


def test_many_times_at_once_match_one_at_a_time(tracks):
    times = np.linspace(0.0, 30.0, 301)
    many = obstacle_positions(tracks, times)
    assert many.shape == (301, 4, 2)
    for k in (0, 17, 160, 300):
        np.testing.assert_array_equal(many[k], obstacle_positions(tracks, times[k]))
    rows = obstacle_rows_at(tracks, times)
    assert rows.shape == (301, 4, 3)
    np.testing.assert_array_equal(rows[:, :, 2], np.broadcast_to([0.5, 0.3, 0.2, 0.1], (301, 4)))
    velocities = obstacle_velocities(tracks, times)
    assert velocities.shape == (301, 4, 2)


def test_inconsistent_tracks_are_refused():
    with pytest.raises(ValueError, match="both a velocity and waypoints"):
        make_tracks(
            [[0.0, 0.0]], [0.1], velocities=[[1.0, 0.0]], waypoints=[np.ones((1, 2))], speeds=[1.0]
        )
    with pytest.raises(ValueError, match="no positive speed"):
        make_tracks([[0.0, 0.0]], [0.1], waypoints=[np.ones((1, 2))], speeds=[0.0])


def test_no_obstacles():
    empty = make_tracks(np.zeros((0, 2)), np.zeros(0))
    assert obstacle_positions(empty, 1.0).shape == (0, 2)
    assert obstacle_rows_at(empty, np.arange(3.0)).shape == (3, 0, 3)
