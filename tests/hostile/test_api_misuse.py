"""The Python API misused: what the README promises is ``InputError`` for every invalid
scenario, whatever was assigned to it after loading, and never ``SystemExit``.

Only the public API is used: ``load_scenario``, ``build_fleet``, ``simulate``,
``InputError``. Cases that fail at once run in the test process; one that hangs today runs
in a child with a timeout.
"""

import copy
import math

import numpy as np
import pytest

from usv_drake import InputError, build_fleet, load_scenario, simulate

from .conftest import BASE_YAML
from .support import QUICK


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "base.yaml"
    path.write_text(BASE_YAML, encoding="utf-8")
    return path


def raised(action) -> BaseException | None:
    """What ``action()`` raised (anything, SystemExit included), or None."""
    try:
        action()
    except BaseException as error:  # noqa: BLE001 (SystemExit from the API is a finding)
        return error
    return None


def assert_input_error(error: BaseException | None, *names: str) -> None:
    """An ``InputError`` whose text names every one of ``names``, one line per problem."""
    assert isinstance(error, InputError), f"{type(error).__name__}: {error}"
    text = str(error)
    assert len(text.splitlines()) == len(error.problems) >= 1, text
    for name in names:
        assert name in text, f"{name!r} not named in {text!r}"


def assign(scenario, path: str, value) -> None:
    """``scenario.<path> = value`` for a path like ``vessels[0].pose`` or ``limits.max_speed``."""
    *parents, last = path.replace("[", ".[").split(".")
    target = scenario
    for part in parents:
        target = target[int(part[1:-1])] if part.startswith("[") else getattr(target, part)
    if last.startswith("["):
        target[int(last[1:-1])] = value
    else:
        setattr(target, last, value)


# --- Refused with InputError today ---------------------------------------------------------


def test_loading_a_missing_file_raises_input_error_naming_it(tmp_path):
    assert_input_error(raised(lambda: load_scenario(tmp_path / "nowhere.yaml")), "nowhere.yaml")


def test_loading_a_folder_raises_input_error_naming_it(tmp_path):
    assert_input_error(raised(lambda: load_scenario(tmp_path)), str(tmp_path))


def test_a_misspelt_override_raises_input_error_naming_it(scenario_file):
    error = raised(lambda: load_scenario(scenario_file, overrides=["stepz=5"]))
    assert_input_error(error, "stepz")


def test_an_override_without_a_value_raises_input_error(scenario_file):
    assert_input_error(raised(lambda: load_scenario(scenario_file, overrides=["steps"])), "steps")


CHECKED_AFTER_LOADING = {
    "seed_negative": ("seed", -1, "seed"),
    "hull_radius_nan": ("hull_radius", math.nan, "hull_radius"),
    "plant_none": ("plant", None, "plant"),
    "vessels_empty": ("vessels", [], "vessels"),
    "goal_inside_the_obstacle": ("goal", [5.0, 0.8], "goal"),
    "steps_zero": ("steps", 0, "steps"),
    "leader_offset": ("vessels[0].offset", [1.0, 0.0], "vessels[0].offset"),
}


@pytest.mark.parametrize("case", sorted(CHECKED_AFTER_LOADING))
def test_a_value_changed_after_loading_is_refused_by_build_fleet(scenario_file, case):
    path, value, key = CHECKED_AFTER_LOADING[case]
    scenario = load_scenario(scenario_file)
    assign(scenario, path, value)
    assert_input_error(raised(lambda: build_fleet(scenario)), key)


def test_a_duplicated_vessel_is_refused_by_simulate(scenario_file):
    scenario = load_scenario(scenario_file)
    scenario.vessels.append(copy.deepcopy(scenario.vessels[2]))
    scenario.adjacency = [[*row, 0.0] for row in scenario.adjacency] + [[1.0, 0.0, 0.0, 0.0]]
    assert_input_error(raised(lambda: simulate(scenario)), "starboard")


def test_input_error_is_an_exception_with_keyed_problems(scenario_file):
    scenario = load_scenario(scenario_file)
    scenario.steps = 0
    error = raised(lambda: simulate(scenario))
    assert isinstance(error, Exception) and isinstance(error, InputError)
    assert [problem.key for problem in error.problems] == ["steps"]


# --- Raw errors instead of InputError today ------------------------------------------------

# (what is assigned, the value, the key the InputError must name)
ASSIGNED_WRONG_TYPES = {
    "obstacles_strings": ("obstacles", ["a", "b"], "obstacles[0]"),
    "pose_a_string": ("vessels[0].pose", "abc", "vessels[0].pose"),
    "time_step_a_string": ("time_step", "0.1", "time_step"),
    "gains_none": ("gains", None, "gains"),
    "vessels_none": ("vessels", None, "vessels"),
    "steps_a_string": ("steps", "5", "steps"),
    "goal_a_string": ("goal", "xy", "goal"),
    "name_a_number": ("name", 5, "name"),
    "seed_a_fraction": ("seed", 2.5, "seed"),
    "max_speed_a_string": ("limits.max_speed", "fast", "limits.max_speed"),
    "vessel_name_a_number": ("vessels[0].name", 3, "vessels[0].name"),
    "sensing_none": ("sensing", None, "sensing"),
    "escape_strategy_a_number": ("escape.strategy", 1, "escape.strategy"),
    "law_none": ("avoidance.law", None, "avoidance.law"),
    "obstacle_radius_a_string": ("obstacles[0].radius", "big", "obstacles[0].radius"),
    "delay_steps_a_fraction": ("communication.delay_steps", 1.5, "communication.delay_steps"),
}


@pytest.mark.parametrize("case", sorted(ASSIGNED_WRONG_TYPES))
def test_a_wrong_type_assigned_after_loading_is_refused_by_build_fleet(scenario_file, case):
    path, value, key = ASSIGNED_WRONG_TYPES[case]
    scenario = load_scenario(scenario_file)
    assign(scenario, path, value)
    assert_input_error(raised(lambda: build_fleet(scenario)), key)


@pytest.mark.parametrize("case", ["gains_none", "time_step_a_string", "pose_a_string"])
def test_a_wrong_type_assigned_after_loading_is_refused_by_simulate(scenario_file, case):
    path, value, key = ASSIGNED_WRONG_TYPES[case]
    scenario = load_scenario(scenario_file)
    assign(scenario, path, value)
    assert_input_error(raised(lambda: simulate(scenario, steps=2)), key)


def test_an_adjacency_assigned_as_an_array_is_built_or_refused(scenario_file):
    scenario = load_scenario(scenario_file)
    scenario.adjacency = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0]])
    error = raised(lambda: build_fleet(scenario))
    if error is not None:
        assert_input_error(error, "adjacency")


# --- simulate's own arguments --------------------------------------------------------------

SIMULATE_ARGUMENTS = {
    "steps_negative": ({"steps": -1}, "steps"),  # today: SystemExit from a Drake assertion
    "steps_zero": ({"steps": 0}, "steps"),
    "steps_a_fraction": ({"steps": 1.5}, "steps"),
    "steps_a_string": ({"steps": "5"}, "steps"),
    "steps_a_flag": ({"steps": True}, "steps"),
    "stop_at_goal_a_string": ({"stop_at_goal": "no"}, "stop_at_goal"),
}


@pytest.mark.parametrize("case", sorted(SIMULATE_ARGUMENTS))
def test_a_bad_argument_of_simulate_raises_input_error(scenario_file, case):
    arguments, key = SIMULATE_ARGUMENTS[case]
    scenario = load_scenario(scenario_file)
    assert_input_error(raised(lambda: simulate(scenario, **arguments)), key)


def simulate_steps(path: str, steps: int):
    """Loads ``path`` and simulates ``steps`` steps (run in a child: it may never return)."""
    return simulate(load_scenario(path), steps=steps, stop_at_goal=False)


def test_simulate_refuses_steps_beyond_reason_in_time(scenario_file, children):
    outcome, report = children.call(
        simulate_steps, str(scenario_file), 10**15, cwd=scenario_file.parent, budget=QUICK
    )
    assert not outcome.timed_out, outcome.describe()
    assert "InputError" in report.get("mro", []), report
    assert "steps" in report["message"], report


# --- A fleet that is not the scenario's ----------------------------------------------------


def test_a_fleet_of_another_size_is_refused(scenario_file):
    scenario = load_scenario(scenario_file)
    other = load_scenario(scenario_file)
    other.vessels = other.vessels[:2]
    other.adjacency = [[0.0, 0.0], [1.0, 0.0]]
    fleet = build_fleet(other)
    assert_input_error(raised(lambda: simulate(scenario, fleet=fleet, steps=2)), "fleet")


def test_a_fleet_of_another_scenario_of_the_same_size_is_refused(scenario_file):
    scenario = load_scenario(scenario_file)
    other = load_scenario(scenario_file, overrides=["goal=[-10, 0]"])
    fleet = build_fleet(other)
    assert_input_error(raised(lambda: simulate(scenario, fleet=fleet, steps=2)), "fleet")


def test_a_scenario_changed_after_its_fleet_was_built_is_refused(scenario_file):
    scenario = load_scenario(scenario_file)
    fleet = build_fleet(scenario)
    scenario.goal = [-10.0, 0.0]
    assert_input_error(raised(lambda: simulate(scenario, fleet=fleet, steps=2)), "fleet")


def test_the_same_fleet_simulated_twice_gives_identical_results(scenario_file):
    scenario = load_scenario(scenario_file)
    fleet = build_fleet(scenario)
    first = simulate(scenario, fleet=fleet, steps=5)
    second = simulate(scenario, fleet=fleet, steps=5)
    assert np.array_equal(first.states, second.states)
