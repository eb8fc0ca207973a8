"""The chart planner: its paths keep their clearance on a 5 cm check, and are short."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usv_drake.model.benchmark_fields import Fleet, benchmark_field
from usv_drake.model.chart_planner import RING_SIDES, path_clearance, shortest_path
from usv_drake.scenario.loading import load_scenario

#: Spacing of the clearance check along every segment (m).
CHECK = 0.05


def sampled_clearance(waypoints: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """Per segment, the least surface distance over points at most 5 cm apart on it."""
    least = []
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        count = max(2, math.ceil(np.hypot(*(b - a)) / CHECK) + 1)
        points = a + np.linspace(0.0, 1.0, count)[:, None] * (b - a)
        gaps = np.hypot(*(points[:, None, :2] - discs[None, :, :2]).transpose(2, 0, 1))
        least.append((gaps - discs[None, :, 2]).min())
    return np.array(least)


def disjoint_discs(draw_values, clearance):
    """Discs whose grown copies never touch (a feasible field), from drawn candidates."""
    rows = []
    for x, y, r in draw_values:
        if all(np.hypot(x - u, y - v) > r + s + 2 * clearance + 0.01 for u, v, s in rows):
            rows.append((x, y, r))
    return np.array(rows, float).reshape(-1, 3)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-8.0, 8.0), st.floats(-8.0, 8.0), st.floats(0.0, 1.5)),
        min_size=1,
        max_size=14,
    ),
    st.floats(0.2, 0.6),
    st.floats(0.8, 2.5),
)
def test_paths_keep_their_clearance_on_random_feasible_fields(candidates, narrow, extra):
    """Disjoint grown discs leave the plane connected: a path exists and keeps clear."""
    wide = narrow + extra
    discs = disjoint_discs(candidates, narrow)
    start, goal = np.array([-11.0, -10.5]), np.array([11.0, 10.0])
    path = shortest_path(start, goal, discs, (wide, narrow))
    assert path is not None
    assert np.array_equal(path.waypoints[0], start) and np.array_equal(path.waypoints[-1], goal)
    checked = sampled_clearance(path.waypoints, discs)
    assert checked.min() >= narrow - 1e-9
    # Segments called wide keep the wide clearance (the ends are clear of it here).
    assert np.all(checked[path.wide] >= wide - 1e-9)
    exact = path_clearance(path.waypoints, discs)
    assert np.all(checked >= exact - 1e-9)  # the exact clearance is the least one


@pytest.fixture(scope="module")
def paper_fleet():
    paper = load_scenario("scenarios/paper.yaml")
    return Fleet(
        positions=paper.initial_poses[:, :2],
        offsets=paper.offsets,
        leader=paper.leader_index,
        hull_radius=paper.hull_radius,
        base_goal=np.asarray(paper.goal, float),
    )


@settings(max_examples=8, deadline=None)
@given(st.sampled_from(["cup", "gap", "clutter", "corridor"]), st.integers(0, 10_000))
def test_benchmark_fields_have_paths_that_keep_a_hulls_clearance(paper_fleet, family, seed):
    """Every benchmark field (feasible by construction) has a path keeping hull + 0.1 m."""
    field = benchmark_field(family, seed, paper_fleet)
    start = paper_fleet.positions[paper_fleet.leader]
    narrow = paper_fleet.hull_radius + 0.1
    path = shortest_path(start, field.goal, field.obstacles, (narrow + 3.0, narrow))
    assert path is not None
    assert sampled_clearance(path.waypoints, field.obstacles).min() >= narrow - 1e-9


def test_around_one_disc_the_path_is_the_tangent_and_arc_within_the_polygons_excess():
    """Start and goal 5 m either side of a 1 m disc grown by 0.5 m: tangents and an arc."""
    grown = 1.5
    start, goal = np.array([-5.0, 0.0]), np.array([5.0, 0.0])
    path = shortest_path(start, goal, np.array([[0.0, 0.0, 1.0]]), (0.5,))
    tangent = math.sqrt(25.0 - grown * grown)
    arc = grown * (math.pi - 2.0 * math.acos(grown / 5.0))
    exact = 2.0 * tangent + arc
    assert exact < path.length < exact + grown * (1.0 / math.cos(math.pi / RING_SIDES) - 1.0) * 2
    assert path_clearance(path.waypoints, np.array([[0.0, 0.0, 1.0]])).min() >= 0.5 - 1e-12


def test_no_path_through_a_closed_ring():
    """A goal inside a closed ring of buoys has no path; the planner says so."""
    angles = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
    ring = np.column_stack([5.0 * np.cos(angles), 5.0 * np.sin(angles), np.full(24, 0.5)])
    assert shortest_path(np.array([-9.0, 0.0]), np.zeros(2), ring, (0.35,)) is None


def test_a_wide_detour_is_taken_unless_the_narrow_way_is_much_shorter():
    """A wall with a gap only a hull fits through: around the wall, or through the gap."""
    ys = np.concatenate([np.arange(-6.0, -0.4, 0.5), np.arange(0.9, 6.0, 0.5)])
    wall = np.column_stack([np.zeros(len(ys)), ys, np.full(len(ys), 0.3)])
    start, goal = np.array([-4.0, 0.25]), np.array([4.0, 0.25])
    cheap = shortest_path(start, goal, wall, (2.0, 0.35), narrow_cost=0.1)
    dear = shortest_path(start, goal, wall, (2.0, 0.35), narrow_cost=5.0)
    assert cheap.length < 9.0 and not cheap.wide.all()  # through the gap
    assert dear.length > 12.0 and dear.wide.all()  # round an end of the wall
