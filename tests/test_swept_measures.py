"""Collisions and clearances are judged on the motion between samples, not at the samples.

A vessel at 5 m/s with a 0.5 s step moves 2.5 m between two samples: it can sail through
the centre of a 0.6 m obstacle, and a sample-by-sample measure says it kept 0.65 m away.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from usv_drake import scenario_from_yaml, simulate
from usv_drake.analysis import measures
from usv_drake.analysis.measures import collision_count, min_clearance, min_separation

#: Samples 2.5 m apart on the x axis (5 m/s, 0.5 s), an obstacle of 0.6 m midway.
TUNNEL_POSITIONS = np.array([[[0.0, 0.0]], [[2.5, 0.0]], [[5.0, 0.0]]])
TUNNEL_OBSTACLE = np.array([[1.25, 0.0, 0.6]])


def test_a_vessel_that_sails_through_an_obstacle_between_samples_collides():
    sampled = np.hypot(*(TUNNEL_POSITIONS[:, 0] - TUNNEL_OBSTACLE[0, :2]).T) - 0.6
    assert sampled.min() == pytest.approx(0.65)  # what the samples alone say
    clearance = min_clearance(TUNNEL_POSITIONS, TUNNEL_OBSTACLE)
    np.testing.assert_array_equal(clearance, [0.65, -0.6, 0.65])
    assert collision_count(TUNNEL_POSITIONS, TUNNEL_OBSTACLE, hull_radius=0.25) == 1


def test_two_vessels_that_cross_between_samples_collide_and_two_that_pass_do_not():
    # Head-on, through each other between the samples.
    crossing = np.array([[[0.0, 0.0], [3.0, 0.0]], [[3.0, 0.0], [0.0, 0.0]]])
    np.testing.assert_array_equal(min_separation(crossing), [3.0, 0.0])
    assert collision_count(crossing, np.zeros((0, 3)), hull_radius=0.25) == 1
    # Through the same point, a step apart: their paths cross, they never meet; closest
    # halfway through the second step, 1.5 / √2 apart.
    apart = np.array(
        [[[0.0, 0.0], [1.5, -3.0]], [[1.5, 0.0], [1.5, -1.5]], [[3.0, 0.0], [1.5, 0.0]]]
    )
    np.testing.assert_allclose(min_separation(apart), [3.3541019662496847, 1.5, 1.5 / 2**0.5])
    assert collision_count(apart, np.zeros((0, 3)), hull_radius=0.25) == 0


def test_an_obstacle_that_crosses_a_vessels_path_between_samples_is_met():
    positions = np.array([[[0.0, 0.0]], [[0.0, 0.0]]])
    moving = np.array([[[-2.0, 0.0, 0.3]], [[2.0, 0.0, 0.3]]])  # through the vessel
    np.testing.assert_array_equal(min_clearance(positions, moving), [1.7, -0.3])
    assert collision_count(positions, moving, hull_radius=0.25) == 1


TUNNEL_SCENARIO = """\
name: tunnel
vessels:
  - {name: fast, pose: [0.0, 0.0, 0.0], offset: [0.0, 0.0]}
adjacency: [[0]]
goal: [100.0, 0.0]
obstacles: OBSTACLES
gains: {goal: 10.0, saturation_length: 0.5}
limits: {max_speed: 5.0, max_acceleration: 100.0}
sensing: {detection_range: 0.05}
escape: {strategy: none}
time_step: 0.5
steps: 6
"""


def test_a_run_that_tunnels_through_an_obstacle_reports_the_collision():
    free = simulate(scenario_from_yaml(TUNNEL_SCENARIO.replace("OBSTACLES", "[]")))
    x = free.positions[:, 0, 0]
    assert np.diff(x)[2:] == pytest.approx(2.5)  # 5 m/s once under way
    # An obstacle of 0.6 m midway between two samples, 0.65 m from both.
    middle = float(0.5 * (x[3] + x[4]))
    obstacles = f"[{{position: [{middle!r}, 0.0], radius: 0.6}}]"
    run = simulate(scenario_from_yaml(TUNNEL_SCENARIO.replace("OBSTACLES", obstacles)))
    np.testing.assert_array_equal(run.positions, free.positions)  # it never saw it
    sampled = np.abs(run.positions[:, 0, 0] - middle).min() - 0.6
    assert sampled == pytest.approx(0.65)
    assert run.metrics.collisions == 1
    assert run.metrics.min_clearance == pytest.approx(-0.6)


def _brute_clearance(positions, obstacles) -> np.ndarray:
    """Per step, the minimum over each interval found by a bounded scalar minimiser."""
    gaps = positions[0][:, None, :] - obstacles[None, :, :2]
    out = [(np.hypot(gaps[..., 0], gaps[..., 1]) - obstacles[:, 2]).min()]
    for k in range(1, len(positions)):
        best = np.inf
        for v in range(positions.shape[1]):
            for ox, oy, r in obstacles:
                a = positions[k - 1, v] - (ox, oy)
                b = positions[k, v] - positions[k - 1, v]
                found = minimize_scalar(
                    lambda t, a=a, b=b: np.hypot(*(a + t * b)),
                    bounds=(0.0, 1.0),
                    method="bounded",
                    options={"xatol": 1e-12},
                )
                ends = min(np.hypot(*a), np.hypot(*(a + b)))
                best = min(best, min(found.fun, ends) - r)
        out.append(best)
    return np.array(out)


coordinate = st.floats(-20.0, 20.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(2, 5).flatmap(
        lambda steps: st.tuples(
            st.lists(
                st.lists(st.tuples(coordinate, coordinate), min_size=2, max_size=2),
                min_size=steps,
                max_size=steps,
            ),
            st.lists(
                st.tuples(coordinate, coordinate, st.floats(0.1, 3.0)), min_size=1, max_size=3
            ),
        )
    )
)
def test_randomly_fast_vessels_are_judged_at_their_closest_approach(case):
    path, rows = case
    positions = np.array(path, dtype=float)  # jumps of up to 56 m a step
    obstacles = np.array(rows, dtype=float)
    swept = min_clearance(positions, obstacles)
    brute = _brute_clearance(positions, obstacles)
    np.testing.assert_allclose(swept, brute, rtol=0, atol=1e-6)
    gaps = positions[:, :, None] - obstacles[:, :2]  # the samples, by the measures' formula
    sampled = (np.sqrt(gaps[..., 0] ** 2 + gaps[..., 1] ** 2) - obstacles[:, 2]).min(axis=(1, 2))
    assert np.all(swept <= sampled)
    assert swept[0] == sampled[0]
    # A contact at a sample is a contact of the swept motion too.
    hull = 0.25
    assert collision_count(positions, obstacles, hull) >= int((sampled < hull).any())


def test_the_neighbour_lists_keep_up_with_vessels_faster_than_their_skin(monkeypatch):
    rng = np.random.default_rng(7)
    steps, count = 12, 90
    start = rng.uniform(-30.0, 30.0, (count, 2))
    jumps = rng.normal(0.0, 1.5, (steps, count, 2))  # often beyond the 1 m skin in a step
    jumps[5] *= 6.0
    positions = start + np.cumsum(jumps, axis=0)
    obstacles = np.column_stack([rng.uniform(-35.0, 35.0, (60, 2)), rng.uniform(0.2, 1.5, 60)])
    blocks = measures.neighbour_blocks(positions)
    assert len(blocks) > 2
    large = (
        min_separation(positions, blocks),
        min_clearance(positions, obstacles, blocks),
        collision_count(positions, obstacles, 0.4, blocks),
    )
    monkeypatch.setattr(measures, "ALL_PAIRS_MAX_VESSELS", 10**6)
    monkeypatch.setattr(measures, "LARGE_CLEARANCE_PAIRS", 10**9)
    dense = (
        min_separation(positions),
        min_clearance(positions, obstacles),
        collision_count(positions, obstacles, 0.4),
    )
    np.testing.assert_array_equal(large[0], dense[0])
    np.testing.assert_array_equal(large[1], dense[1])
    assert large[2] == dense[2] > 0
