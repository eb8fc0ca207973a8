"""The boundary escape: its leave rule, its slide along a concave wall, and a cup it frees."""

import numpy as np
import pytest

from usv_drake import load_scenario, simulate
from usv_drake.model.escape import (
    BOUNDARY_GIVE_UP,
    BOUNDARY_LEAVE_MARGIN,
    BOUNDARY_PULL,
    BOUNDARY_SIDESTEP,
    ESCAPES,
    boundary_command,
    escape_command,
    next_boundary_state,
    tangent_push,
)
from usv_drake.studies.avoidance_bench import Combination, bench_scenario

from .conftest import SCENARIOS

PULL = np.array([0.4, 0.0])  # the target lies along +x
INTO = np.array([-1.0, 0.2])  # a repulsion the attraction points into
CLEAR = np.array([0.5, 1.0])  # a repulsion the attraction does not point into
NONE = np.zeros(2)  # out of range


def step(state, distance, force, min_length=1.0):
    """One period of a vessel moving at 0.3 m/s (not stalled)."""
    velocity = np.array([0.3, 0.0])
    return next_boundary_state(np.array(state), velocity, PULL, force, distance, min_length, 0.1)


def test_it_leaves_only_closer_than_the_closest_point_beside_the_wall_by_the_margin():
    closest = 5.0
    following = [1.0, 1.0, closest]
    just_short = closest - BOUNDARY_LEAVE_MARGIN + 0.01
    just_past = closest - BOUNDARY_LEAVE_MARGIN - 0.01
    # Out of range and clear, but not yet past the margin: it keeps following, and a point
    # out of range is not a point beside the wall, so the closest distance stays.
    np.testing.assert_array_equal(step(following, just_short, NONE), following)
    np.testing.assert_array_equal(step(following, just_past, NONE), [0.0, 0.0, 0.0])
    # Beside the wall, the way still blocked: closer, so the closest distance follows.
    np.testing.assert_array_equal(step(following, 4.0, INTO), [1.0, 1.0, 4.0])
    # Beside the wall, the way clear and past the margin: it leaves.
    np.testing.assert_array_equal(step(following, 4.0, CLEAR), [0.0, 0.0, 0.0])
    # Farther than the closest point: nothing changes.
    np.testing.assert_array_equal(step(following, 5.2, INTO), following)


def test_near_its_target_it_may_leave_and_carried_far_off_it_gives_up():
    # A follower's closest distance to its slot can be below the margin; within
    # min_length of the target it may leave all the same.
    near = [1.0, -1.0, 0.3]
    np.testing.assert_array_equal(step(near, 0.99, NONE), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(step(near, 1.01, NONE), near)
    following = [1.0, 1.0, 5.0]
    np.testing.assert_array_equal(
        step(following, 5.0 + BOUNDARY_GIVE_UP + 0.01, INTO), [0.0, 0.0, 0.0]
    )
    np.testing.assert_array_equal(step(following, 5.0 + BOUNDARY_GIVE_UP - 0.01, INTO), following)


def test_it_enters_as_the_tangent_rule_does():
    stalled = next_boundary_state(
        np.zeros(3), np.zeros(2), PULL, np.array([-2.0, 0.5]), 7.0, 1.0, 0.1
    )
    np.testing.assert_array_equal(stalled, [1.0, -1.0, 7.0])
    blocked_but_moving = step([0.0, 0.0, 0.0], 7.0, INTO)
    np.testing.assert_array_equal(blocked_but_moving, [0.0, 0.0, 0.0])


def test_on_the_side_of_a_cup_it_slides_where_the_tangent_rule_stalls():
    # The wall is below (it pushes up); sliding counter-clockwise goes toward -x, while
    # the attraction points back along the wall toward +x, as on the side of a cup.
    wall = np.array([0.0, 1.0])
    speed = 0.4
    assert escape_command(PULL, wall, speed, 1.0)[0] == 0.0  # the pull cancels the slide
    np.testing.assert_array_equal(boundary_command(PULL, wall, speed, 1.0), [-speed, 1.0])
    # The attraction's part toward the wall is kept: it holds the vessel against it
    # (here unscaled: the attraction is slower than ``speed``).
    toward_wall = np.array([0.2, -0.3])
    np.testing.assert_array_equal(
        boundary_command(toward_wall, wall, speed, 1.0), [-speed, 1.0 - 0.3]
    )
    # A faster attraction is held to ``speed`` first, as in the tangent rule.
    fast = np.array([0.4, -0.3])  # 0.5 m/s
    np.testing.assert_allclose(
        boundary_command(fast, wall, speed, 1.0), [-speed, 1.0 - 0.3 * 0.8], rtol=1e-15
    )
    # Out of range: a share of the attraction and a sidestep on the same side.
    np.testing.assert_array_equal(
        boundary_command(PULL, NONE, speed, 1.0),
        BOUNDARY_PULL * PULL + tangent_push(-PULL, BOUNDARY_SIDESTEP * speed, 1.0),
    )


def test_the_boundary_strategy_is_registered_for_every_vessel():
    strategy = ESCAPES["boundary"]
    assert strategy.state_size == 3 and strategy.followers and strategy.draws_per_kick == 0
    assert strategy.command is boundary_command and strategy.next_state is next_boundary_state


@pytest.fixture(scope="module")
def cup_0():
    """The first benchmark cup, whose failure under the tangent rule was looked into."""
    base = load_scenario(SCENARIOS / "paper.yaml")
    return lambda escape: simulate(
        bench_scenario(base, "cup", 0, Combination("sensor_weighted", escape)),
        until_fleet_arrives=True,
        progress=False,
    )


def _arc_centre_and_radius(buoys: np.ndarray) -> tuple[np.ndarray, float]:
    """The circle through the first, middle and last buoy of one arc."""
    a, b, c = buoys[0, :2], buoys[len(buoys) // 2, :2], buoys[-1, :2]
    # The centre is equidistant from the three: two linear equations.
    rows = np.array([b - a, c - a])
    rhs = 0.5 * np.array([b @ b - a @ a, c @ c - a @ a])
    centre = np.linalg.solve(rows, rhs)
    return centre, float(np.hypot(*(a - centre)))


@pytest.mark.slow
def test_the_boundary_escape_frees_the_fleet_from_a_cup_that_holds_the_tangent_rule(cup_0):
    tangent = cup_0("tangent")
    # The premise, with margins far beyond any rounding: the tangent rule never frees the
    # leader. It sails the whole run, never within 5 m of the goal (the tolerance is 0.5 m),
    # and from 40 s on it stays at least 0.5 m inside the arc (it is 1 m inside).
    assert not tangent.metrics["arrived"] and tangent.metrics["steps"] == 1500
    assert len(tangent.obstacles) == 9  # one arc of nine buoys
    centre, radius = _arc_centre_and_radius(tangent.obstacles)
    leader = tangent.positions[:, tangent.leader]
    assert np.hypot(*(leader - tangent.goal).T).min() >= 5.0
    assert np.hypot(*(leader[400:] - centre).T).max() <= radius - 0.5
    assert tangent.escapes["usv_6"] >= 3  # the leader fell back into the arc again and again
    boundary = cup_0("boundary")
    m = boundary.metrics
    assert m["arrival_step"] == 923 and m["fleet_arrival_step"] == 1172
    assert m["collisions"] == 0 and m["min_clearance"] == pytest.approx(0.76499139916, abs=1e-10)
    assert boundary.escapes == {
        "usv_1": 1,
        "usv_2": 1,
        "usv_3": 0,
        "usv_4": 0,
        "usv_5": 2,
        "usv_6": 2,
    }
    assert boundary.escape_steps == [2, 361]
