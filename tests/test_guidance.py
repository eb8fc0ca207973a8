"""Line-of-sight guidance, the guidance state, and guided runs through simulate."""

import copy
import math

import numpy as np
import pytest

from usv_drake import load_scenario, simulate
from usv_drake.analysis.guidance_plots import figure_guided_run
from usv_drake.model.attraction import goal_attraction_xy
from usv_drake.model.formation_reshape import column_offsets, narrow_ahead, step_offsets
from usv_drake.model.guidance import GuidanceState, pack, unpack
from usv_drake.model.line_of_sight import (
    aimed_attraction,
    los_course,
    los_point,
    next_segment,
    remaining_length,
    track_errors,
)
from usv_drake.scenario.schema import ObstacleConfig
from usv_drake.scenario.validation import validate
from usv_drake.scenario.variants import scenario_with_field

from .conftest import SCENARIOS


def test_track_errors_are_fossens_with_the_cross_track_error_positive_to_port():
    errors = track_errors((3.0, 1.0), (0.0, 0.0), (10.0, 0.0))
    assert (errors.along, errors.cross, errors.length) == (3.0, 1.0, 10.0)
    # Heading north, a point to the east lies to starboard: negative.
    assert track_errors((1.0, 4.0), (0.0, 0.0), (0.0, 5.0)).cross == -1.0


def test_the_los_course_turns_onto_the_path_by_atan_of_e_over_delta():
    # On a path heading east, 2 m to port with Δ = 2 m: steer 45° to starboard of it.
    assert los_course((0.0, 2.0), (-5.0, 0.0), (5.0, 0.0), 2.0) == pytest.approx(-math.pi / 4)
    assert los_course((0.0, 0.0), (-5.0, 0.0), (5.0, 0.0), 2.0) == 0.0
    # The course points at the LOS point while the segment's end is farther than Δ.
    point, _ = los_point((0.0, 2.0), (-5.0, 0.0), (5.0, 0.0), 2.0)
    assert point == (2.0, 0.0)


def test_the_los_point_is_held_at_the_waypoint_so_corners_are_not_cut():
    point, errors = los_point((9.0, 0.5), (0.0, 0.0), (10.0, 0.0), 2.0)
    assert point == (10.0, 0.0) and errors.cross == 0.5


def test_segments_advance_past_reached_waypoints_and_stop_at_the_last():
    waypoints = [(0.0, 0.0), (10.0, 0.0), (10.0, 0.1), (10.0, 10.0)]
    assert next_segment((5.0, 1.0), waypoints, 0, 0.2) == 0
    # Past the first corner's normal, and within 0.2 m of the second: both are reached.
    assert next_segment((10.05, 0.0), waypoints, 0, 0.2) == 2
    assert next_segment((10.0, 20.0), waypoints, 2, 0.2) == 2


def test_the_aimed_attraction_is_the_goal_attraction_when_the_aim_is_the_goal():
    position, goal = (1.0, 2.0), (4.0, 6.0)
    remaining = remaining_length(position, goal, [(1.0, 2.0), goal], 0)
    assert remaining == 5.0
    for saturation in (2.0, 10.0):
        ours = aimed_attraction(position, goal, remaining, 0.2, saturation)
        theirs = goal_attraction_xy(position, goal, 0.2, saturation)
        assert ours == pytest.approx(theirs, rel=1e-14, abs=1e-15)
    # Along a bent path the speed is that of the goal distance along it.
    waypoints = [(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)]
    assert remaining_length((0.0, 0.0), (2.0, 0.0), waypoints, 0) == 7.0
    x, y = aimed_attraction((0.0, 0.0), (2.0, 0.0), 7.0, 0.2, 2.0)
    assert (x, y) == (0.4, 0.0)


def test_the_guidance_state_round_trips_and_refuses_a_path_too_long():
    waypoints = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 4.0]])
    known = np.array([True, False, True, True])
    state = GuidanceState(3, 1, waypoints, np.array([0.5, 2.0]), 2.5, known)
    back = unpack(pack(state, 8), 8)
    assert back.plans == 3 and back.segment == 1 and back.planned_at == 2.5
    assert np.array_equal(back.waypoints, state.waypoints)
    assert np.array_equal(back.clearance, state.clearance)
    assert np.array_equal(back.known, known)
    with pytest.raises(ValueError, match="guidance.max_waypoints"):
        pack(state, 2)


@pytest.fixture(scope="module")
def paper():
    return load_scenario(SCENARIOS / "paper.yaml")


def _guided(scenario, mode="per_vessel", planner="chart"):
    scenario = copy.deepcopy(scenario)
    scenario.guidance.planner = planner
    scenario.fleet_mode = mode
    return scenario


def test_chart_guidance_takes_the_fleet_round_a_cup_that_holds_it_without(paper):
    """``cup`` 0 holds the traditional law with the tangent rule; with the chart it arrives."""
    cup = scenario_with_field(paper, 0, "cup")
    cup.avoidance.law, cup.escape.strategy = "traditional", "tangent"
    cup.steps = 750
    plain = simulate(_guided(cup, planner="none"), until_fleet_arrives=True, progress=False)
    assert not plain.metrics.fleet_arrived
    assert "guidance" not in plain.metrics.as_dict()
    for mode in ("per_vessel", "vectorized"):
        guided = simulate(_guided(cup, mode), until_fleet_arrives=True, progress=False)
        m = guided.metrics
        assert m.fleet_arrived and m.collisions == 0
        assert m["guidance"]["planner"] == "chart" and m["guidance"]["plans"] == 1
        assert 0.0 < m["guidance"]["rms_cross_track"] < m["guidance"]["max_cross_track"] < 1.5


def test_a_crossing_vessel_makes_the_leader_replan(paper):
    scenario = _guided(paper)
    scenario.obstacles = [ObstacleConfig(position=[6.0, -6.0], radius=0.5, velocity=[0.0, 0.4])]
    scenario.steps = 300
    result = simulate(scenario, progress=False)
    guidance = result.metrics["guidance"]
    assert guidance["plans"] >= 2
    assert result.metrics.collisions == 0
    # Its figure draws the first planned path (one solid line per wide segment).
    axes = figure_guided_run(result).axes[0]
    assert "chart guidance" in axes.get_title()
    assert sum(line.get_linestyle() == "-" and len(line.get_xdata()) == 2 for line in axes.lines)


def test_the_local_planner_knows_only_what_its_sensor_reached_and_replans_on_it(paper):
    """A wall across the route, unseen from the start: the leader replans when it sees it."""
    scenario = _guided(paper, planner="local")
    scenario.guidance.sensor_range = 3.0
    ys = np.arange(-4.0, 4.01, 0.8)
    wall = [ObstacleConfig(position=[3.5 - 0.7 * y, 3.5 + 0.7 * y], radius=0.3) for y in ys]
    scenario.obstacles = wall
    scenario.steps = 250
    result = simulate(scenario, progress=False)
    plans = result.guidance[0]
    assert plans[0] == 1 and plans[-1] >= 2
    # The first plan, made knowing nothing, is the straight line: no cross-track error.
    assert result.guidance[2, 0] == 0.0
    chart = simulate(_guided(scenario, planner="chart"), progress=False)
    assert chart.guidance[0, -1] == 1


def test_guidance_is_refused_for_a_controller_that_does_not_follow_it(paper):
    scenario = _guided(paper)
    scenario.controller = "examples.custom_follower:PAIR"
    messages = [str(p) for p in validate(scenario)]
    assert any("guidance.planner" in m and "paper's leader" in m for m in messages)
    scenario = _guided(paper, planner="rrt")
    assert any("guidance.planner" in str(p) and "chart" in str(p) for p in validate(scenario))


def test_column_offsets_lie_on_the_path_behind_the_leader():
    waypoints = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])
    ranks = np.array([0, 1, 2, 3])
    offsets = column_offsets(np.array([4.0, 1.0]), waypoints, 1, ranks, 1.5)
    # Arc 5 m: the followers at 3.5, 2.0 and 0.5 m of arc, round the corner.
    expected = np.array([[0.0, 0.0], [-0.5, -1.0], [-2.0, -1.0], [-3.5, -1.0]])
    assert np.allclose(offsets, expected, atol=1e-15)
    # A buoy 0.6 m from the second leg (surface): narrow there for a 1 m clearance.
    buoy = np.array([[4.8, 3.0, 0.2]])
    assert narrow_ahead(np.array([1.0, 0.0]), waypoints, 0, 2.0, 6.5, 1.0, buoy)
    assert not narrow_ahead(np.array([1.0, 0.0]), waypoints, 0, 2.0, 3.5, 1.0, buoy)
    assert not narrow_ahead(np.array([1.0, 0.0]), waypoints, 0, 2.0, 6.5, 0.5, buoy)
    moved = step_offsets(np.zeros((2, 2)), np.array([[3.0, 4.0], [0.01, 0.0]]), 0.05)
    assert np.allclose(moved, [[0.03, 0.04], [0.01, 0.0]], atol=1e-15)


def test_the_formation_files_through_a_gap_only_a_column_fits_and_re_forms(paper):
    """A wall across the route with a 2.6 m gap; through it, the fleet files in a column.

    The gap is wider than the repulsion's reach from both sides (the leader passes it
    unhindered), and narrower than the 6 m-wide formation.
    """
    scenario = _guided(paper, mode="vectorized")
    scenario.guidance.narrow_cost = 0.0  # through the gap, not round the wall
    scenario.avoidance.law, scenario.escape.strategy = "traditional", "boundary"
    centre, across = np.array([4.75, 4.5]), np.array([-0.70710678, 0.70710678])
    edge = 1.3 + 0.3
    side = edge + 0.85 * np.arange(12)
    rows = [centre + sign * d * across for sign in (1.0, -1.0) for d in side]
    scenario.obstacles = [ObstacleConfig(position=list(map(float, r)), radius=0.3) for r in rows]
    scenario.steps = 1400
    result = simulate(scenario, until_fleet_arrives=True, progress=False)
    m = result.metrics
    assert m.fleet_arrived and m.collisions == 0
    figures = m["guidance"]
    assert figures["reshaped_time"] > 10.0 and figures["max_slot_deviation"] > 2.0
    offsets = result.guidance[3:].T.reshape(len(result.t), -1, 2)
    steps = np.hypot(*np.diff(offsets, axis=0).transpose(2, 0, 1))
    assert steps.max() <= scenario.limits.max_speed * scenario.time_step + 1e-12
    # Re-formed by the goal: the last offsets are the nominal ones, exactly.
    assert np.array_equal(offsets[-1], scenario.offsets - scenario.offsets[scenario.leader_index])
