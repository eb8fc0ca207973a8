"""Fuzzing the scenario loader: no input may raise anything but the tool's own InputError.

Three sources of documents, each bounded (a fixed number of derandomised examples):
random YAML documents built from the schema's own key names, mutations of the shipped
scenarios (a value replaced, a key dropped or added, a list entry removed or repeated), and
edits of the raw text. Whatever loads must also build and simulate a few steps: a scenario
that passes validation must run (or stop with the divergence monitor's error).
"""

import dataclasses
import os
import time
import typing
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from usv_drake import InputError, Scenario, SimulationDivergedError, build_fleet, simulate
from usv_drake.scenario.loading import scenario_from_yaml

from .conftest import SCENARIOS

BASE_FILES = [
    *sorted(SCENARIOS.glob("*.yaml")),
    Path(__file__).parent / "bad_scenarios/valid_base.yaml",
]
TEXTS = [p.read_text(encoding="utf-8") for p in BASE_FILES]
DOCUMENTS = [yaml.safe_load(t) for t in TEXTS]

FUZZ = settings(
    max_examples=int(os.environ.get("USV_FUZZ_EXAMPLES", "120")),
    derandomize=not os.environ.get("USV_FUZZ_RANDOM"),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def _schema_keys(schema: type, seen: set | None = None) -> set[str]:
    """Every field name of the scenario schema, nested dataclasses included."""
    seen = set() if seen is None else seen
    for f in dataclasses.fields(schema):
        seen.add(f.name)
        for hint in [
            typing.get_type_hints(schema)[f.name],
            *_args(typing.get_type_hints(schema)[f.name]),
        ]:
            if dataclasses.is_dataclass(hint) and hint.__name__ not in seen:
                seen.add(hint.__name__)
                _schema_keys(hint, seen)
    return {k for k in seen if k[0].islower()}


def _args(hint):
    out = []
    for a in typing.get_args(hint):
        out += [a, *_args(a)]
    return out


KEYS = sorted(_schema_keys(Scenario))

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.0, 0.1, 1e-300, 1e300, 2**63, "1e3", "nan", "", "usv_1"]),
    st.text(max_size=12),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=6),
        st.dictionaries(st.one_of(st.sampled_from(KEYS), st.text(max_size=6)), inner, max_size=5),
    ),
    max_leaves=25,
)


def loads_or_says_why(text: str) -> None:
    """Loads ``text``; an InputError is fine, any other exception fails the test."""
    try:
        scenario = scenario_from_yaml(text, source="fuzz.yaml")
    except InputError as error:
        assert error.problems and all(p.message for p in error.problems)
        assert str(error)  # every problem can be printed
        return
    fleet = build_fleet(scenario)
    try:
        simulate(scenario, steps=3, fleet=fleet)
    except SimulationDivergedError:
        pass  # the monitor's own error: valid numbers can still diverge


@FUZZ
@given(document=st.dictionaries(st.sampled_from(KEYS), values, max_size=8))
def test_random_documents(document):
    loads_or_says_why(yaml.safe_dump(document))


def _paths(node, prefix=()):
    """Every path into a document (dict keys and list indexes)."""
    yield prefix
    if isinstance(node, dict):
        for key, child in node.items():
            yield from _paths(child, (*prefix, key))
    elif isinstance(node, list):
        for index, child in enumerate(node):
            yield from _paths(child, (*prefix, index))


def _mutate(document, path, operation, value):
    """Applies one mutation at ``path`` (in place)."""
    if not path:
        return value if operation == "replace" else document
    parent = document
    for part in path[:-1]:
        parent = parent[part]
    last = path[-1]
    if operation == "replace":
        parent[last] = value
    elif operation == "delete":
        del parent[last]
    elif operation == "repeat" and isinstance(parent, list):
        parent.insert(last, yaml.safe_load(yaml.safe_dump(parent[last])))
    elif operation == "add_key" and isinstance(parent[last], dict):
        parent[last][str(value)[:8] or "x"] = value
    return document


@pytest.mark.slow
@FUZZ
@given(
    which=st.integers(0, len(DOCUMENTS) - 1),
    choice=st.integers(0, 10**6),
    operations=st.lists(
        st.tuples(st.sampled_from(["replace", "delete", "repeat", "add_key"]), values),
        min_size=1,
        max_size=3,
    ),
)
def test_mutated_shipped_scenarios(which, choice, operations):
    document = yaml.safe_load(TEXTS[which])
    for operation, value in operations:
        paths = list(_paths(document))
        document = _mutate(document, paths[choice % len(paths)], operation, value)
    loads_or_says_why(yaml.safe_dump(document))


@FUZZ
@given(
    which=st.integers(0, len(TEXTS) - 1),
    edits=st.lists(
        st.tuples(st.integers(0, 10**6), st.integers(0, 4), st.text(max_size=4)), max_size=4
    ),
)
def test_edited_scenario_text(which, edits):
    text = TEXTS[which]
    for where, cut, insert in edits:
        at = where % (len(text) + 1)
        text = text[:at] + insert + text[at + cut :]
    loads_or_says_why(text)


def test_the_unmutated_bases_load():
    for text in TEXTS:
        scenario_from_yaml(text)


def test_a_yaml_bomb_is_refused_at_once():
    """Nested aliases (a "billion laughs") expand to 10⁹ numbers if walked blindly."""
    lines = ["_l0: &l0 [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]"]
    lines += [f"_l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 10)}]" for i in range(1, 9)]
    for target in ("adjacency: *l8", "vessels: *l8", "goal: *l8", "obstacles: [{position: *l8}]"):
        start = time.perf_counter()
        with pytest.raises(InputError) as caught:
            scenario_from_yaml("\n".join([*lines, target]), source="bomb.yaml")
        assert time.perf_counter() - start < 2.0
        assert caught.value.problems[0].key.startswith(target.split(":")[0])


override_keys = st.lists(
    st.one_of(
        st.sampled_from(KEYS), st.integers(0, 7).map(lambda i: f"[{i}]"), st.text(max_size=5)
    ),
    min_size=0,
    max_size=4,
).map(lambda parts: ".".join(parts).replace(".[", "["))


@FUZZ
@given(
    which=st.integers(0, len(TEXTS) - 1),
    overrides=st.lists(
        st.tuples(override_keys, values).map(
            lambda kv: f"{kv[0]}={yaml.safe_dump(kv[1], default_flow_style=True).strip()}"
        )
        | st.text(max_size=12),
        max_size=3,
    ),
)
def test_random_overrides(which, overrides):
    try:
        scenario = scenario_from_yaml(TEXTS[which], source="fuzz.yaml", overrides=overrides)
    except InputError as error:
        assert error.problems and str(error)
        return
    build_fleet(scenario)
