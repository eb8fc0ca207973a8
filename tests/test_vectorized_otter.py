"""The vectorised Otter fleet sails as the per-vessel one, to within 1e-9 m."""

import dataclasses

import numpy as np
import pytest

from usv_drake import build_fleet, load_scenario, simulate
from usv_drake.scenario.loading import scenario_from_yaml

from .conftest import SCENARIOS

#: How close the two modes' positions must stay (m).
TOLERANCE = 1e-9

#: A generated field of 30 Otters: a wedge in a varying current and a wind, with obstacles.
FIELD_30 = """
name: otter_field_30
plant: otter
goal: [90.0, 10.0]
goal_tolerance: 4.0
generate:
  formation: {shape: wedge, count: 30, spacing: 12.0, start: [0.0, 0.0]}
  topology: {kind: knn, neighbours: 3}
  obstacles: {count: 8, region: [25.0, -50.0, 60.0, 50.0], radius: [1.0, 2.0], seed: 3,
              clearance: 6.0}
environment:
  current: {speed: 0.3, direction: 1.2, speed_amplitude: 0.1, period: 200.0}
  wind: {speed: 4.0, direction: 2.5}
gains: {goal: 0.05, consensus: 0.1875, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 16.0}
limits: {max_speed: 1.5, max_acceleration: 10.0}
sensing: {detection_range: 8.0, leader_sees_vessels: true, followers_see_vessels: true}
avoidance: {law: improved, gain: 1536.0, exponent: 2.0, reference_length: 20.0}
escape: {strategy: tangent, stall_speed: 0.3, min_goal_distance: 8.0}
hull_radius: 1.14
steps: 500
seed: 11
"""


def both_modes(scenario, steps=None):
    per_vessel = simulate(dataclasses.replace(scenario, fleet_mode="per_vessel"), steps=steps)
    vectorized = simulate(dataclasses.replace(scenario, fleet_mode="vectorized"), steps=steps)
    return per_vessel, vectorized


def assert_close(per_vessel, vectorized) -> None:
    assert vectorized.states.shape == per_vessel.states.shape
    gap = np.abs(vectorized.states[..., :2] - per_vessel.states[..., :2]).max()
    assert gap <= TOLERANCE, f"positions differ by {gap} m"
    np.testing.assert_allclose(vectorized.states, per_vessel.states, rtol=0, atol=1e-9)
    assert vectorized.escape_steps == per_vessel.escape_steps


@pytest.mark.slow
def test_paper_otter_sails_the_same_in_both_modes():
    per_vessel, vectorized = both_modes(load_scenario(SCENARIOS / "paper_otter.yaml"))
    assert len(per_vessel.t) > 1000  # the whole run, to the goal
    assert_close(per_vessel, vectorized)
    assert_same_metrics(vectorized.metrics.as_dict(), per_vessel.metrics.as_dict())


def assert_same_metrics(got, expected) -> None:
    """Equal structure; numbers equal to within 1e-9 (they are lengths and times)."""
    if isinstance(expected, dict):
        assert got.keys() == expected.keys()
        for key in expected:
            assert_same_metrics(got[key], expected[key])
    elif isinstance(expected, list):
        assert len(got) == len(expected)
        for a, b in zip(got, expected, strict=True):
            assert_same_metrics(a, b)
    elif isinstance(expected, float):
        assert got == pytest.approx(expected, rel=0, abs=1e-9)
    else:
        assert got == expected


@pytest.mark.slow
def test_a_generated_field_of_30_otters_sails_the_same_in_both_modes():
    scenario = scenario_from_yaml(FIELD_30, "otter_field_30.yaml")
    assert len(scenario.vessels) == 30 and len(scenario.obstacles) == 8
    per_vessel, vectorized = both_modes(scenario)
    assert_close(per_vessel, vectorized)
    # The run is not trivial: the fleet moved, and some vessel sensed an obstacle.
    assert np.hypot(*(vectorized.states[-1, :, :2] - vectorized.states[0, :, :2]).T).min() > 10
    assert vectorized.metrics.min_clearance < scenario.sensing.detection_range


def test_the_vectorised_otter_fleet_has_three_array_systems_for_the_vessels():
    scenario = dataclasses.replace(
        load_scenario(SCENARIOS / "paper_otter.yaml"), fleet_mode="vectorized"
    )
    fleet = build_fleet(scenario)
    assert fleet.mode == "vectorized"
    for name in ("usv_fleet", "autopilots", "environment"):
        assert name in fleet.systems
    assert not any(name.startswith("autopilot_") for name in fleet.systems)
