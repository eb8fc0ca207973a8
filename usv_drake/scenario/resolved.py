"""A loaded scenario as plain data, every value resolved, and back: what ``run.json`` keeps.

A run records the scenario it ran as it stood after loading: every ``--set`` applied,
``generate:`` expanded into vessels, adjacency and obstacles, every default filled in. The
document is JSON-safe (mappings, lists, strings, numbers, booleans, null); floats keep
every bit, because JSON writes them with ``repr``. Reading it back gives a scenario equal
to the original, field by field, without expanding the generators again.
"""

import dataclasses

import yaml
from pydrake.common.yaml import yaml_load_typed

from usv_drake.errors import InputError, Problem
from usv_drake.scenario.document import check_document
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.validation import validate

_SafeDumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def scenario_document(scenario: Scenario) -> dict:
    """Every field of a scenario as plain data (nested mappings and lists).

    Args:
        scenario: A loaded scenario.

    Returns:
        A JSON-safe mapping of every key to its value.
    """
    return _plain(dataclasses.asdict(scenario))


def _plain(value: object) -> object:
    """Plain Python values only (NumPy scalars or arrays a user put in become numbers)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):  # a NumPy scalar or array
        return _plain(value.tolist())
    return value


def scenario_from_document(document: object, source: str) -> Scenario:
    """A validated scenario from :func:`scenario_document`'s mapping, exactly as it was.

    The generators are not expanded again (the document holds what they made); the rest is
    checked as a scenario file is.

    Args:
        document: The mapping.
        source: Where it came from, for messages (``run.json: scenario``). A
            ``controller: module:attr`` in it resolves only in a loaded plug-in, as in a
            scenario file.

    Returns:
        The scenario.

    Raises:
        InputError: When the mapping is not a valid scenario.
    """
    if not isinstance(document, dict):
        raise InputError(source, [Problem("", "must be a mapping of scenario keys")])
    problems = check_document(document, Scenario)
    if problems:
        raise InputError(source, problems)
    public = dict(document)
    adjacency = public.pop("adjacency", None)  # N² floats: copied directly, as loading does
    try:
        scenario = yaml_load_typed(schema=Scenario, data=yaml.dump(public, Dumper=_SafeDumper))
    except (RuntimeError, ValueError, TypeError) as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else str(error)
        raise InputError(source, [Problem("", first)]) from None
    if adjacency is not None:
        scenario.adjacency = [[float(a) for a in row] for row in adjacency]
    problems = validate(scenario)
    if problems:
        raise InputError(source, problems)
    return scenario
