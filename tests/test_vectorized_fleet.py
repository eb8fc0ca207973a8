"""The vectorised fleet gives the per-vessel diagram's trajectories, with a few systems."""

import dataclasses

import numpy as np
import pytest

from usv_drake import build_fleet, load_scenario, simulate

from .conftest import ROOT, SCENARIOS

GENERATED_30 = ROOT / "tests" / "data" / "generated_30.yaml"
GENERATED_TANGENT_36 = ROOT / "tests" / "data" / "generated_tangent_36.yaml"

#: Shipped kinematic scenarios small enough to run in per-vessel mode within the test budget
#: (the vectorised fleet simulates the kinematic plant only; Otter scenarios are refused).
SMALL_SCENARIOS = [
    path
    for path in sorted(SCENARIOS.glob("*.yaml"))
    if len(load_scenario(path).vessels) <= 60 and load_scenario(path).plant == "kinematic"
]


def test_the_shipped_tangent_scenarios_are_among_those_compared():
    tangent = {p.stem for p in SMALL_SCENARIOS if load_scenario(p).escape.strategy == "tangent"}
    assert {"paper", "trap_balanced", "trap_colinear", "narrow_passage"} <= tangent


def test_vectorized_otter_is_built_as_array_systems():
    # The Otter used to be refused here; tests/test_vectorized_otter.py checks its numbers.
    otter = load_scenario(SCENARIOS / "paper_otter.yaml")
    result = simulate(dataclasses.replace(otter, fleet_mode="vectorized"), steps=2)
    assert result.states.shape == (3, 6, 5)


def both_modes(scenario, **kwargs):
    per_vessel = simulate(dataclasses.replace(scenario, fleet_mode="per_vessel"), **kwargs)
    vectorized = simulate(dataclasses.replace(scenario, fleet_mode="vectorized"), **kwargs)
    return per_vessel, vectorized


def assert_same_run(per_vessel, vectorized):
    assert per_vessel.states.shape == vectorized.states.shape
    np.testing.assert_array_equal(per_vessel.t, vectorized.t)
    difference = np.abs(per_vessel.states - vectorized.states).max()
    assert difference <= 1e-9, f"modes differ by {difference}"
    assert per_vessel.escape_steps == vectorized.escape_steps
    assert per_vessel.metrics.get("escapes") == vectorized.metrics.get("escapes")


@pytest.mark.slow
@pytest.mark.parametrize("path", SMALL_SCENARIOS, ids=lambda p: p.stem)
def test_vectorized_matches_per_vessel_on_every_shipped_scenario(path):
    per_vessel, vectorized = both_modes(load_scenario(path))
    assert_same_run(per_vessel, vectorized)


def test_vectorized_reproduces_the_reference_program(reference_scenario, reference_result):
    vectorized = simulate(dataclasses.replace(reference_scenario, fleet_mode="vectorized"))
    assert vectorized.metrics["arrival_step"] == 593
    assert vectorized.escape_steps == [171, 196]
    np.testing.assert_allclose(vectorized.states, reference_result.states, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_vectorized_matches_per_vessel_on_a_generated_30_vessel_obstacle_field():
    scenario = load_scenario(GENERATED_30)
    assert len(scenario.vessels) == 30 and len(scenario.obstacles) == 40
    per_vessel, vectorized = both_modes(scenario)
    assert_same_run(per_vessel, vectorized)
    # The scenario exercises what it is meant to: vessels close enough to repel each
    # other, obstacles within range, links lost to the range limit, and escapes.
    assert per_vessel.metrics["min_separation"] < 1.5
    assert per_vessel.metrics["min_clearance"] < 1.5
    assert len(per_vessel.escape_steps) > 0
    gaps = np.linalg.norm(
        per_vessel.positions[:, 1:, None, :] - per_vessel.positions[:, None, :, :], axis=-1
    )
    assert gaps.max() > 6.0  # some link is beyond communication.range at some step


def escape_state_log(scenario, fleet_mode):
    """Every vessel's logged ``[active, side, entry]``, shape ``(3N, T)``, of one run."""
    from pydrake.systems.analysis import Simulator

    fleet = build_fleet(dataclasses.replace(scenario, fleet_mode=fleet_mode))
    simulator = Simulator(fleet.diagram)
    simulator.AdvanceTo(scenario.steps * scenario.time_step)
    return fleet.escape_state_log.FindLog(simulator.get_context()).data()


@pytest.mark.slow
def test_modes_agree_on_a_generated_36_vessel_field_where_followers_escape_together():
    scenario = load_scenario(GENERATED_TANGENT_36)
    assert len(scenario.vessels) == 36 and scenario.escape.strategy == "tangent"
    per_vessel, vectorized = both_modes(scenario)
    assert_same_run(per_vessel, vectorized)
    # Positions and velocities are bit-identical (headings may differ by an ulp).
    np.testing.assert_array_equal(
        per_vessel.states[..., [0, 1, 3, 4]], vectorized.states[..., [0, 1, 3, 4]]
    )
    escapes = vectorized.metrics["escapes"]
    assert sum(n for name, n in escapes.items() if name != "usv_1") >= 20
    assert sum(n > 0 for n in escapes.values()) >= 20  # most vessels escape at least once
    assert per_vessel.metrics["collisions"] == vectorized.metrics["collisions"] == 0


@pytest.mark.slow
def test_the_escape_state_log_has_the_per_vessel_layout_and_numbers():
    scenario = load_scenario(GENERATED_TANGENT_36, overrides=["steps=400"])
    per_vessel = escape_state_log(scenario, "per_vessel")
    vectorized = escape_state_log(scenario, "vectorized")
    assert vectorized.shape == per_vessel.shape == (3 * 36, 401)
    np.testing.assert_array_equal(vectorized, per_vessel)  # flags, sides and entry distances
    active = vectorized[0::3] > 0.5
    assert active[1:].sum(axis=0).max() >= 3  # several followers slide at the same step
    assert set(np.unique(vectorized[1::3])) == {-1.0, 0.0, 1.0}  # both sides are taken


@pytest.mark.slow
def test_the_boundary_escape_keeps_the_same_states_and_numbers_in_both_modes():
    scenario = load_scenario(GENERATED_TANGENT_36, overrides=["escape.strategy=boundary"])
    assert_same_run(*both_modes(scenario))
    per_vessel = escape_state_log(scenario, "per_vessel")
    vectorized = escape_state_log(scenario, "vectorized")
    assert vectorized.shape == per_vessel.shape == (3 * 36, scenario.steps + 1)
    np.testing.assert_array_equal(vectorized, per_vessel)  # flags, sides, closest distances
    active = vectorized[0::3] > 0.5
    assert active[1:].sum(axis=0).max() >= 3  # several followers follow walls at once
    # While following, the closest distance moves as the vessel gets closer beside a wall.
    closest = vectorized[2::3]
    updated = active[:, 1:] & active[:, :-1] & (closest[:, 1:] < closest[:, :-1])
    assert updated.sum() >= 10


@pytest.mark.slow
@pytest.mark.parametrize(
    "overrides",
    [
        ["communication.delay_steps=3"],
        ["sensing.followers_see_vessels=false", "escape.strategy=none"],
        ["communication.range=2.5", "gains.leader_feedforward=0.5"],
        ["escape.strategy=tangent", "avoidance.law=sensor_weighted"],
        ["escape.strategy=boundary", "avoidance.law=sensor_weighted"],
    ],
    ids=[
        "delay-3",
        "blind-followers",
        "short-range",
        "tangent-sensor-weighted",
        "boundary-sensor-weighted",
    ],
)
def test_modes_agree_under_other_settings(overrides):
    scenario = load_scenario(GENERATED_30, overrides=[*overrides, "steps=250"])
    assert_same_run(*both_modes(scenario))


def test_vectorized_diagram_has_a_few_systems_whatever_the_fleet_size():
    scenario = load_scenario(GENERATED_30, overrides=["fleet_mode=vectorized"])
    fleet = build_fleet(scenario)
    assert fleet.mode == "vectorized"
    names = sorted(s.get_name() for s in fleet.diagram.GetSystems())
    assert names == [
        "escape_log",
        "fleet_links",
        "fleet_log",
        "fleet_sensors",
        "followers",
        "leader_1",
        "sensor_1",
        "usv_fleet",
    ]
    assert sorted(fleet.systems) == names
    assert not fleet.systems["usv_fleet"].HasDirectFeedthrough(0, 0)  # commands → state: none
    assert not fleet.systems["fleet_links"].HasAnyDirectFeedthrough()


def test_auto_mode_picks_per_vessel_for_small_fleets_and_vectorized_for_large():
    small = load_scenario(SCENARIOS / "paper_reference.yaml")
    assert small.fleet_mode == "auto"
    assert build_fleet(small).mode == "per_vessel"
    large = load_scenario(GENERATED_30, overrides=["fleet_mode=auto"])
    assert build_fleet(large).mode == "vectorized"
    # The tangent escape no longer keeps a large fleet per vessel, nor a small one vectorised.
    assert build_fleet(load_scenario(GENERATED_TANGENT_36)).mode == "vectorized"
    assert build_fleet(load_scenario(SCENARIOS / "paper.yaml")).mode == "per_vessel"


def test_vectorized_tangent_scenarios_validate():
    from usv_drake.scenario.validation import validate

    scenario = load_scenario(SCENARIOS / "paper.yaml", overrides=["fleet_mode=vectorized"])
    assert validate(scenario) == []
    fleet = build_fleet(scenario)
    assert fleet.escape_state_log is not None and fleet.escape_state_log.get_name() == (
        "escape_state_log"
    )


def test_vectorized_runs_are_bit_identical_for_the_same_scenario():
    scenario = load_scenario(GENERATED_30, overrides=["fleet_mode=vectorized", "steps=200"])
    first, second = simulate(scenario), simulate(scenario)
    np.testing.assert_array_equal(first.states, second.states)


@pytest.mark.parametrize(
    "text",
    [
        "vessels: [{pose: [0, 0, 0]}]\nadjacency: [[0]]\ngoal: [3, 0]\nsteps: 50\n",
        "vessels: [{pose: [0, 0, 0]}, {pose: [-5, 0, 0], offset: [-1, 0]}]\n"
        "adjacency: [[0, 0], [1, 0]]\ngoal: [5, 0]\nsteps: 60\nstop_at_goal: false\n"
        "gains: {leader_feedforward: 0.0}\ncommunication: {range: 3.0}\n",
        "generate: {formation: {shape: circle, count: 9, spacing: 1.0}, topology: {kind: chain}}\n"
        "goal: [5, 5]\nsteps: 200\nsensing: {leader_sees_vessels: true, detection_range: 2.0}\n"
        "obstacles: [{position: [2.5, 2.4], radius: 0.5}]\n",
    ],
    ids=["leader-alone", "link-cut", "circle-leader-sees-vessels"],
)
def test_modes_agree_on_small_corner_cases(text):
    from usv_drake import scenario_from_yaml

    per_vessel, vectorized = both_modes(scenario_from_yaml(text))
    assert_same_run(per_vessel, vectorized)
