"""Each scenario rule is said once.

The constraints live in the dataclass fields' metadata: the document check (YAML) and
validation (a scenario built or edited in Python) must give the same message for the same
defect.
"""

import dataclasses
import typing

import pytest

from usv_drake import InputError, Scenario, TopologyError, load_scenario
from usv_drake.model.constraints import constraint_of
from usv_drake.scenario.validation import validate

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
            "must be one of none, random_kick, tangent, got 'teleport'",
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
        ("gains.goal", "must be a number, got 'fast'"),
        ("vessels[0].name", "must be text, got 7"),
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
