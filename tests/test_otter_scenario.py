"""The Otter in a fleet: paper_otter.yaml, the scenario keys and the diagram's wiring."""

import numpy as np
import pytest

from usv_drake import InputError, build_fleet, load_scenario, scenario_from_yaml, simulate

from .conftest import SCENARIOS

OTTER = SCENARIOS / "paper_otter.yaml"
HALF_LENGTH, HALF_BEAM = 1.0, 0.54  # the Otter's hull, 2.0 m × 1.08 m


@pytest.fixture(scope="module")
def otter_result():
    return simulate(load_scenario(OTTER))


@pytest.mark.slow
def test_paper_otter_reaches_the_goal(otter_result):
    m = otter_result.metrics
    assert m["arrived"]
    print(f"paper_otter: arrival step {m['arrival_step']}, escapes {m['escape_steps']}")
    assert m["arrival_step"] < otter_result.scenario.steps


@pytest.mark.slow
def test_paper_otter_has_no_collision(otter_result):
    scenario = otter_result.scenario
    m = otter_result.metrics
    # Vessels: the hulls' bounding circles (radius 1.14 m) never overlap.
    assert m["min_separation"] > 2 * scenario.hull_radius
    # Obstacles (points) stay outside every hull, and outside its bounding circle too.
    assert m["min_clearance"] > scenario.hull_radius
    states = otter_result.states
    obstacles = otter_result.obstacles[:, :2]
    offset = obstacles[None, None, :, :] - states[:, :, None, :2]
    heading = states[:, :, 2][..., None]
    along = np.cos(heading) * offset[..., 0] + np.sin(heading) * offset[..., 1]
    across = -np.sin(heading) * offset[..., 0] + np.cos(heading) * offset[..., 1]
    inside = (np.abs(along) <= HALF_LENGTH) & (np.abs(across) <= HALF_BEAM)
    assert not inside.any()


@pytest.mark.slow
def test_paper_otter_reforms_after_avoidance(otter_result):
    errors = np.linalg.norm(otter_result.formation_errors(), axis=-1)
    followers = [i for i in range(len(otter_result.names)) if i != otter_result.leader]
    final = errors[-1, followers]
    print("paper_otter: final formation errors", np.round(final, 3))
    # Avoidance breaks the formation by metres (slots are 12-24 m from the leader) ...
    assert errors[:, followers].max() > 10.0
    # ... and the fleet arrives re-formed, every follower within 1 m of its slot.
    assert np.all(final < 1.0)


@pytest.mark.slow
def test_paper_otter_is_deterministic():
    scenario = load_scenario(OTTER)
    first = simulate(scenario, steps=150, stop_at_goal=False)
    second = simulate(scenario, steps=150, stop_at_goal=False)
    np.testing.assert_array_equal(first.states, second.states)


def test_otter_fleet_wiring_and_names():
    fleet = build_fleet(load_scenario(OTTER))
    names = {system.get_name() for system in fleet.diagram.GetSystems()}
    for expected in ("usv_6", "autopilot_6", "leader_6", "follower_3", "environment"):
        assert expected in names
    assert sum(name.startswith("autopilot_") for name in fleet.systems) == 6
    assert "environment" in fleet.systems
    kinematic = build_fleet(load_scenario(OTTER, overrides=["plant=kinematic"]))
    kinematic_names = {system.get_name() for system in kinematic.diagram.GetSystems()}
    assert not any(n.startswith("autopilot_") for n in kinematic_names)
    assert "environment" not in kinematic_names and "environment" not in kinematic.systems


CROSS_CURRENT = """
plant: otter
vessels: [{pose: [0.0, 0.0, 0.0]}]
adjacency: [[0]]
goal: [200.0, 0.0]
gains: {goal: 0.1, saturation_length: 10.0}
stop_at_goal: false
environment: {current: {speed: 0.3, direction: 1.5707963267948966}}
"""


@pytest.mark.slow
def test_the_environment_reaches_the_plants_and_the_autopilot_compensates():
    # A cross current sets the vessel north unless the autopilot crabs into it.
    compensated = simulate(scenario_from_yaml(CROSS_CURRENT), steps=600)
    drifting = simulate(
        scenario_from_yaml(CROSS_CURRENT, overrides=["autopilot.current_compensation=false"]),
        steps=600,
    )
    north_compensated = compensated.states[-1, 0, 1]
    north_drifting = drifting.states[-1, 0, 1]
    print(
        f"cross current: {north_compensated:.3f} m north with compensation, "
        f"{north_drifting:.3f} m without"
    )
    assert compensated.states[-1, 0, 0] > 50.0
    # Compensated, it crabs into the current (bow south of east) and holds the line. It
    # starts at rest over ground, so sliding south through the water at 0.3 m/s; sway is
    # damped with Fossen's 1 s time constant, so that side-slip is gone within seconds and
    # costs 0.13 m.
    assert compensated.states[-1, 0, 2] == pytest.approx(-np.arctan2(0.3, 1.0), abs=0.01)
    assert abs(north_compensated) < 0.2
    assert abs(compensated.states[-1, 0, 4]) < 0.01
    # Without, it points at the goal and is set north until the goal attraction turns it.
    assert north_drifting > 10.0


def problems_of(text):
    with pytest.raises(InputError) as caught:
        scenario_from_yaml(text, source="s.yaml")
    return {(p.key, p.message) for p in caught.value.problems}


BASE = "vessels: [{pose: [0, 0, 0]}]\nadjacency: [[0]]\n"


def test_unknown_plant_is_refused():
    assert ("plant", "must be one of kinematic, otter, got 'boat'") in problems_of(
        BASE + "plant: boat\n"
    )


def test_environment_needs_the_otter_plant():
    found = problems_of(BASE + "environment: {wind: {speed: 5.0}}\n")
    assert ("environment", "current and wind act on the otter plant only; set plant: otter") in (
        found
    )


def test_bad_otter_keys_name_their_path():
    text = BASE + (
        "plant: otter\notter: {substeps: 0, propeller_time_constant: -1.0}\n"
        "autopilot: {max_speed: 5.0}\n"
        "environment: {current: {speed: 0.2, speed_amplitude: 0.5}}\n"
    )
    keys = {key for key, _ in problems_of(text)}
    assert {
        "otter.substeps",
        "otter.propeller_time_constant",
        "autopilot.max_speed",
        "environment.current.speed_amplitude",
    } <= keys


def test_a_payload_beyond_the_models_range_is_refused():
    # Fossen's restoring is linear in the trim: 60 kg trims the hull by 0.3 rad at full
    # speed (and pushes it 70 % faster); without the trim the hull still floats upright.
    found = problems_of(BASE + "plant: otter\notter: {payload_mass: 60}\n")
    ((key, message),) = found
    assert key == "otter.payload_mass"
    assert message.startswith("a payload of 60 kg trims the hull by 0.298 rad at full speed")
    assert message.endswith("keep it under about 44 kg, or turn quasi_static_attitude off")
    scenario_from_yaml(
        BASE + "plant: otter\notter: {payload_mass: 60, quasi_static_attitude: false}\n"
    )
    scenario_from_yaml(BASE + "plant: otter\notter: {payload_mass: 43}\n")
    ((key, message),) = problems_of(
        BASE + "plant: otter\notter: {payload_mass: 500, quasi_static_attitude: false}\n"
    )
    assert key == "otter.payload_mass" and "would not float upright" in message


def test_unknown_otter_key_is_refused():
    found = problems_of(BASE + "plant: otter\notter: {mass: 3}\n")
    assert any("mass" in message for _, message in found)


def test_compare_plants_command(tmp_path):
    import json

    from usv_drake.cli import main

    figure, summary = tmp_path / "plants.png", tmp_path / "plants.json"
    status = main(
        [
            "compare-plants",
            str(OTTER),
            "--set",
            "steps=60",
            "--figure",
            str(figure),
            "--json",
            str(summary),
        ]
    )
    assert status == 0
    assert figure.read_bytes().startswith(b"\x89PNG")
    runs = json.loads(summary.read_text())
    assert list(runs) == ["kinematic", "otter"]
    assert runs["kinematic"]["steps"] == runs["otter"]["steps"] == 60
    # Same start, different vessels: the paths differ.
    assert runs["kinematic"]["path_length"] != runs["otter"]["path_length"]


def test_compare_plants_under_a_current_gives_each_plant_what_it_supports(tmp_path, capsys):
    import json

    from usv_drake.cli import main

    summary = tmp_path / "plants.json"
    status = main(
        [
            "compare-plants",
            str(OTTER),
            "--set",
            "environment.current.speed=0.2",
            "--set",
            "environment.wind.speed=3",
            "--set",
            "steps=5",
            "--json",
            str(summary),
        ]
    )
    assert status == 0
    table = capsys.readouterr().out
    header, _, kinematic, otter = table.splitlines()[:4]
    assert header.split()[-1] == "sea"
    wind = "current 0.2 m/s → 0°, wind 3 m/s → 0°"
    assert kinematic.endswith(f"calm ({wind} not modelled by kinematic)")
    assert otter.endswith(wind)
    runs = json.loads(summary.read_text())
    assert runs["otter"]["sea"] == wind and runs["kinematic"]["sea"].startswith("calm (")
