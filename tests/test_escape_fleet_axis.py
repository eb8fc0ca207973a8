"""The tangent and boundary rules' functions give, for a fleet at once, each vessel's numbers."""

import numpy as np

from usv_drake.model.escape import (
    BOUNDARY_GIVE_UP,
    boundary_command,
    escape_command,
    escape_side,
    next_boundary_state,
    next_escape_state,
    should_escape,
    should_leave_escape,
    tangent_push,
)


def fleet_inputs(count=400, seed=3):
    """Random rows with the special cases the rule branches on, bit for bit."""
    rng = np.random.default_rng(seed)
    attraction = rng.normal(scale=0.4, size=(count, 2))
    force = rng.normal(scale=0.3, size=(count, 2))
    velocity = rng.normal(scale=0.1, size=(count, 2))
    force[::7] = 0.0  # out of range of every repulsion
    force[3::11, 0] = 0.0  # one axis only
    attraction[5::13] = 0.0  # at the target
    attraction[6::17] = -force[6::17]  # attraction straight into the repulsion
    velocity[::3] *= 0.5  # many stalls
    distance = rng.uniform(0.0, 3.0, size=count)
    state = np.zeros((count, 3))
    active = rng.random(count) < 0.5
    state[active] = np.column_stack(
        [
            np.ones(active.sum()),
            rng.choice([-1.0, 1.0], active.sum()),
            rng.uniform(0, 3, active.sum()),
        ]
    )
    speed = np.minimum(np.hypot(attraction[:, 0], attraction[:, 1]), 0.5)
    speed[::9] = 0.05  # the pull held to the speed
    side = rng.choice([-1.0, 1.0], count)
    return attraction, force, velocity, distance, state, speed, side


def test_every_function_gives_each_row_what_it_gives_that_vessel_alone():
    attraction, force, velocity, distance, state, speed, side = fleet_inputs()
    rows = range(len(attraction))
    np.testing.assert_array_equal(
        should_escape(velocity, distance, 1.0, 0.1),
        [should_escape(velocity[i], distance[i], 1.0, 0.1) for i in rows],
    )
    np.testing.assert_array_equal(
        escape_side(force, attraction), [escape_side(force[i], attraction[i]) for i in rows]
    )
    np.testing.assert_array_equal(
        tangent_push(force, speed, side),
        [tangent_push(force[i], speed[i], side[i]) for i in rows],
    )
    np.testing.assert_array_equal(
        escape_command(attraction, force, speed, side),
        [escape_command(attraction[i], force[i], speed[i], side[i]) for i in rows],
    )
    np.testing.assert_array_equal(
        should_leave_escape(distance, state[:, 2], attraction, force),
        [should_leave_escape(distance[i], state[i, 2], attraction[i], force[i]) for i in rows],
    )
    fleet = next_escape_state(state, velocity, attraction, force, distance, 1.0, 0.1)
    alone = [
        next_escape_state(state[i], velocity[i], attraction[i], force[i], distance[i], 1.0, 0.1)
        for i in rows
    ]
    np.testing.assert_array_equal(fleet, alone)
    # Signed zeros too: a heading is atan2 of what these feed, and atan2(±0, -1) = ±π.
    np.testing.assert_array_equal(
        np.signbit(tangent_push(force, speed, side)),
        np.signbit([tangent_push(force[i], speed[i], side[i]) for i in rows]),
    )
    # The cases the rule branches on all occur: entering, leaving and staying.
    entered = (state[:, 0] == 0) & (fleet[:, 0] == 1)
    left = (state[:, 0] == 1) & (fleet[:, 0] == 0)
    assert entered.sum() >= 5 and left.sum() >= 5
    assert ((fleet == state).all(axis=1)).sum() >= 100


def test_one_vessel_gets_python_scalars_and_a_fresh_state():
    state = np.array([0.0, 0.0, 0.0])
    assert should_escape(np.array([0.0, 0.0]), 2.0, 1.0, 0.1) is True
    assert should_leave_escape(1.0, 2.0, np.array([1.0, 0.0]), np.zeros(2)) is True
    assert escape_side(np.array([1.0, 0.0]), np.array([0.0, -1.0])) == -1.0
    assert escape_side(np.array([1.0, 0.0]), np.array([-1.0, 0.0])) == 1.0  # a tie goes CCW
    result = next_escape_state(state, np.zeros(2), np.ones(2), np.zeros(2), 2.0, 1.0, 0.1)
    assert result is not state and result.shape == (3,)
    entered = next_escape_state(
        state, np.zeros(2), np.array([1.0, 0.0]), np.array([-2.0, 0.5]), 2.0, 1.0, 0.1
    )
    np.testing.assert_array_equal(entered, [1.0, -1.0, 2.0])
    np.testing.assert_array_equal(tangent_push(np.zeros(2), 1.0, 1.0), [0.0, 0.0])
    assert not np.signbit(tangent_push(np.zeros(2), 1.0, -1.0)).any()


def test_the_boundary_rule_gives_each_row_what_it_gives_that_vessel_alone():
    attraction, force, velocity, distance, state, speed, side = fleet_inputs(seed=5)
    state[::23, 2] = distance[::23] + BOUNDARY_GIVE_UP + 0.25  # carried off: gives up
    state[1::23, 2] = distance[1::23] - BOUNDARY_GIVE_UP - 0.25
    rows = range(len(attraction))
    command = boundary_command(attraction, force, speed, side)
    alone = [boundary_command(attraction[i], force[i], speed[i], side[i]) for i in rows]
    np.testing.assert_array_equal(command, alone)
    np.testing.assert_array_equal(np.signbit(command), np.signbit(alone))
    fleet = next_boundary_state(state, velocity, attraction, force, distance, 1.0, 0.1)
    one_by_one = [
        next_boundary_state(state[i], velocity[i], attraction[i], force[i], distance[i], 1.0, 0.1)
        for i in rows
    ]
    np.testing.assert_array_equal(fleet, one_by_one)
    # Every transition occurs: entering, leaving, a closer point beside the wall, no change.
    entered = (state[:, 0] == 0) & (fleet[:, 0] == 1)
    left = (state[:, 0] == 1) & (fleet[:, 0] == 0)
    closer = (state[:, 0] == 1) & (fleet[:, 0] == 1) & (fleet[:, 2] < state[:, 2])
    assert entered.sum() >= 5 and left.sum() >= 5 and closer.sum() >= 5
    assert ((fleet == state).all(axis=1)).sum() >= 100
    result = next_boundary_state(state[0], velocity[0], attraction[0], force[0], 2.0, 1.0, 0.1)
    assert result is not state[0] and result.shape == (3,)
