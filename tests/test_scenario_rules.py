"""Each scenario rule is said once, and a valid scenario is validated once while unchanged.

The constraints live in the dataclass fields' metadata: the document check (YAML) and
validation (a scenario built or edited in Python) must give the same message for the same
defect. The validated view is keyed on the scenario's content: an unchanged scenario is not
checked again, and any change, however deep, is.
"""

import copy
import dataclasses
import pickle
import typing

import numpy as np
import pytest

from usv_drake import InputError, Scenario, TopologyError, build_fleet, load_scenario, simulate
from usv_drake.model.constraints import constraint_of
from usv_drake.scenario import validation
from usv_drake.scenario.loading import scenario_from_yaml
from usv_drake.scenario.snapshot import current_view
from usv_drake.scenario.validation import require_valid, validate

from .conftest import SCENARIOS

BASE = SCENARIOS / "paper.yaml"


def _numeric_fields(schema: type, path: str = "", seen: frozenset = frozenset()):
    """``(key path, field)`` of every number or list of numbers in a dataclass tree."""
    for f in dataclasses.fields(schema):
        hint = typing.get_type_hints(schema)[f.name]
        key = f"{path}.{f.name}" if path else f.name
        inner = [a for a in typing.get_args(hint) if a is not type(None)] or [hint]
        for kind in inner:
            item = typing.get_args(kind)[0] if typing.get_origin(kind) is list else kind
            if dataclasses.is_dataclass(item) and item not in seen:
                yield from _numeric_fields(item, key, seen | {item})
            elif kind in (int, float) or (typing.get_origin(kind) is list and item is float):
                yield key, f


def test_every_number_in_the_schema_declares_its_domain():
    # The adjacency and explicit generator matrices are the topology's to check.
    free = {"adjacency", "generate.formation.offsets", "generate.topology.matrix"}
    undeclared = [
        key for key, f in _numeric_fields(Scenario) if constraint_of(f) is None and key not in free
    ]
    assert undeclared == []


@pytest.mark.parametrize(
    ("override", "key", "edit"),
    [
        (
            "vessels[1].pose=[1, 2]",
            "vessels[1].pose",
            lambda s: setattr(s.vessels[1], "pose", [1, 2]),
        ),
        ("goal=[1, 2, 3]", "goal", lambda s: setattr(s, "goal", [1.0, 2.0, 3.0])),
        (
            "obstacles[0].position=[1]",
            "obstacles[0].position",
            lambda s: setattr(s.obstacles[0], "position", [1.0]),
        ),
    ],
)
def test_a_fixed_length_reads_the_same_from_yaml_and_from_python(override, key, edit):
    with pytest.raises(InputError) as from_yaml:
        load_scenario(BASE, overrides=[override])
    scenario = load_scenario(BASE)
    edit(scenario)
    assert [(p.key, p.message) for p in from_yaml.value.problems] == [
        (p.key, p.message) for p in validate(scenario)
    ]
    assert from_yaml.value.problems[0].key == key


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("time_step", 0.0, "must be a positive number, got 0.0"),
        ("limits.max_speed", 3e8, "3e+08 is beyond the sane bound 1e+06"),
        ("gains.repulsion", -1.0, "must be a number ≥ 0, got -1.0"),
        ("steps", 0, "must be at least 1, got 0"),
        ("seed", -1, "must be from 0 to 4294967295, got -1"),
        (
            "escape.strategy",
            "teleport",
            "must be one of none, random_kick, tangent, boundary, got 'teleport'",
        ),
        ("autopilot.surge_bandwidth", 0.0, "must be a positive number, got 0.0"),
        ("environment.wind.direction", float("inf"), "must be a finite number, got inf"),
        ("otter.substeps", 0, "must be at least 1, got 0"),
    ],
)
def test_a_bound_set_in_python_is_named_with_its_key_path(key, value, message):
    scenario = load_scenario(BASE)
    *parents, name = key.split(".")
    node = scenario
    for parent in parents:
        node = getattr(node, parent)
    setattr(node, name, value)
    assert [(p.key, p.message) for p in validate(scenario)] == [(key, message)]


def test_a_value_of_the_wrong_type_set_in_python_is_refused_without_a_traceback():
    scenario = load_scenario(BASE)
    scenario.gains.goal = "fast"
    scenario.vessels[0].name = 7
    assert [(p.key, p.message) for p in validate(scenario)] == [
        ("vessels[0].name", "must be text, got int 7"),
        ("gains.goal", "must be a number, got 'fast'"),
    ]


def test_topology_rules_give_the_scenario_its_key_paths():
    scenario = load_scenario(BASE)
    size = len(scenario.vessels)
    scenario.adjacency = [[0.0] * size for _ in range(size)]
    scenario.adjacency[1][1] = 1.0
    assert [(p.key, p.message) for p in validate(scenario)] == [
        ("adjacency[1][1]", "usv_2 cannot listen to itself; the diagonal is 0")
    ]
    with pytest.raises(TopologyError) as caught:
        _ = scenario.topology  # the same rule, raised by the graph itself
    assert str(caught.value) == "adjacency[1][1]: usv_2 cannot listen to itself; the diagonal is 0"


def test_every_row_equally_short_is_one_problem_with_the_shape():
    scenario = load_scenario(BASE)
    scenario.adjacency = [row[:-1] for row in scenario.adjacency]
    size = len(scenario.vessels)
    assert [(p.key, p.message) for p in validate(scenario)] == [
        (
            "adjacency",
            f"must be {size}×{size} (one row and column per vessel), got {size}×{size - 1}",
        )
    ]


def _count_validations(monkeypatch) -> list:
    calls = []
    real = validation.check_topology
    monkeypatch.setattr(
        validation, "check_topology", lambda *args: calls.append(args) or real(*args)
    )
    return calls


def test_an_unchanged_scenario_is_validated_once_from_load_to_result(monkeypatch):
    calls = _count_validations(monkeypatch)
    scenario = load_scenario(BASE)
    fleet = build_fleet(scenario)
    simulate(scenario, steps=3, fleet=fleet)
    simulate(scenario, steps=3)
    assert scenario.topology is scenario.topology is fleet.scenario.topology
    assert len(calls) == 1


def test_any_change_is_validated_again_however_deep(monkeypatch):
    scenario = load_scenario(BASE)
    leader = scenario.leader_index
    calls = _count_validations(monkeypatch)
    follower = next(i for i, row in enumerate(scenario.adjacency) if sum(row) > 0)
    senders = [j for j, a in enumerate(scenario.adjacency[follower]) if a > 0]
    for j in senders:  # in place, inside a nested list: cut the follower off
        scenario.adjacency[follower][j] = 0.0
    with pytest.raises(InputError, match="listen to no one"):
        require_valid(scenario)
    assert len(calls) == 1
    for j in senders:  # back to the content that was validated: its view holds again
        scenario.adjacency[follower][j] = 1.0
    require_valid(scenario)
    assert len(calls) == 1
    scenario.adjacency[follower][leader] = 2.0  # a new weight: a new topology
    assert scenario.topology.adjacency[follower, leader] == 2.0
    require_valid(scenario)
    assert len(calls) == 2 and current_view(scenario) is not None


def test_the_view_is_frozen_and_stays_with_its_scenario():
    scenario = load_scenario(BASE)
    topology = scenario.topology
    with pytest.raises(ValueError, match="read-only"):
        topology.adjacency[1, 0] = 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        topology.leader = 3
    for twin in (copy.deepcopy(scenario), pickle.loads(pickle.dumps(scenario))):
        assert twin == scenario and current_view(twin) is None
        np.testing.assert_array_equal(twin.topology.adjacency, topology.adjacency)
    replaced = dataclasses.replace(scenario, seed=7)  # shares the nested lists
    assert current_view(replaced) is None and validate(replaced) == []
    assert current_view(scenario) is not None


def test_zero_and_minus_zero_are_different_content():
    scenario = scenario_from_yaml(
        "vessels: [{pose: [0, 0, 0]}, {pose: [-1, 0, 0], offset: [-1, 0]}]\n"
        "adjacency: [[0, 0], [1, 0]]\n"
    )
    assert current_view(scenario) is not None
    scenario.vessels[0].pose[2] = -0.0  # equal as numbers, not as content: checked again
    assert current_view(scenario) is None
