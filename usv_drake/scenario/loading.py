"""From YAML text or a file to a validated scenario: parse, override, check, load, expand."""

import os
import re
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from usv_drake.errors import InputError, Problem, require_type
from usv_drake.scenario import expansion
from usv_drake.scenario.document import check_document, describe_value
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.validation import load_installed_plugins, validate

#: Largest scenario file read. YAML is parsed into Python objects at about a megabyte a
#: second, so this bounds the time a file costs before it is checked; a fleet or an
#: obstacle field as large as validation accepts fits in a tenth of it, and larger ones are
#: written with ``generate:``.
MAX_FILE_BYTES = 2_000_000


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Scenario:
    """Loads and validates a scenario file.

    Args:
        path: The YAML file.
        overrides: ``key.path=value`` settings applied on top of the file (values in YAML).

    Returns:
        The validated scenario.

    Raises:
        InputError: Naming the file, the key path and the problem, for every problem found.
    """
    require_type("load_scenario", "path", path, (str, os.PathLike), "a file path (str or Path)")
    if isinstance(overrides, str) or not isinstance(overrides, list | tuple):
        raise TypeError(
            "load_scenario(): overrides must be a list of 'key.path=value' strings, "
            f"got {type(overrides).__name__} {overrides!r:.60}"
        )
    source = str(path)
    text = read_text(path)
    return scenario_from_yaml(text, source=source, overrides=overrides)


def read_text(path: str | Path) -> str:
    """The UTF-8 text of a scenario or sweep file, at most :data:`MAX_FILE_BYTES` of it.

    Args:
        path: The file.

    Returns:
        Its text.

    Raises:
        InputError: When it cannot be read, is larger than the limit or is not UTF-8.
    """
    source = str(path)
    try:
        # Bounded by the bytes read, not by st_size: a device or a pipe reports 0.
        with open(path, "rb") as file:
            data = file.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            why = "a bound on parsing time; give a large fleet or field of obstacles by generate:"
            raise InputError(
                source, [Problem("", f"is larger than {MAX_FILE_BYTES} bytes ({why})")]
            )
        return data.decode("utf-8")
    except OSError as error:
        raise InputError(source, [Problem("", f"cannot be read ({error.strerror})")]) from None
    except UnicodeDecodeError as error:
        raise InputError(
            source, [Problem("", f"is not UTF-8 text (byte {error.start} cannot be decoded)")]
        ) from None


def scenario_from_yaml(
    text: str, source: str = "<string>", overrides: list[str] | tuple[str, ...] = ()
) -> Scenario:
    """Parses, overrides, type-checks and validates scenario YAML.

    The document is checked against the dataclasses first (unknown keys, types, lengths,
    non-finite numbers, each with its key path), then loaded with ``yaml_load_typed``, then
    validated as a whole (:func:`validate`). Every problem of a stage is reported together.

    Args:
        text: The YAML document.
        source: Where it came from, for messages.
        overrides: ``key.path=value`` settings applied on top.

    Returns:
        The validated scenario.

    Raises:
        InputError: For every problem found.
    """
    require_type("scenario_from_yaml", "text", text, str, "YAML text (str)")
    require_type("scenario_from_yaml", "source", source, str, "text naming where it came from")
    if isinstance(overrides, str) or not isinstance(overrides, list | tuple):
        raise TypeError(
            "scenario_from_yaml(): overrides must be a list of 'key.path=value' strings, "
            f"got {type(overrides).__name__} {overrides!r:.60}"
        )
    load_installed_plugins()  # the laws, models, … installed packages add, before any check
    document = parse_yaml(text, source)
    if document is None:
        document = {}
    if not isinstance(document, dict):
        raise InputError(
            source,
            [Problem("", f"must be a mapping of scenario keys, got {describe_value(document)}")],
        )
    for override in overrides:
        _apply_override(document, override)
    problems = check_document(document, Scenario)
    if problems:
        raise InputError(source, problems)
    # Root keys starting with "_" hold anchors and templates; yaml_load_typed drops them.
    public = {k: v for k, v in document.items() if not k.startswith("_")}
    # The adjacency holds N² numbers, and pydrake parses YAML in pure Python (seconds for a
    # 200-vessel fleet). The check above proved it a list of lists of finite floats, all
    # that yaml_load_typed would make of it, so it is copied in directly.
    adjacency = public.pop("adjacency", None)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=yaml.dump(public, Dumper=_SafeDumper))
    except (RuntimeError, ValueError, TypeError) as error:
        # The document check above should have caught it; this keeps an odd case an
        # input error rather than a traceback.
        raise InputError(source, [_problem_from_yaml_error(str(error))]) from None
    if adjacency is not None:
        scenario.adjacency = [[float(a) for a in row] for row in adjacency]
    if scenario.generate is not None:
        _expand_generators(scenario, source)
    _fill_default_names(scenario)
    problems = validate(scenario)
    if problems:
        raise InputError(source, problems)
    return scenario


def schema_problems(text: str, source: str, overrides: list[str] | tuple[str, ...]) -> list:
    """What the scenario schema says of YAML with overrides applied: keys, types, lengths.

    The document check alone, without loading or validating (a sweep checks each axis with
    it before any run; a value in range for its type but refused by validation is a run's
    failure, recorded as such).

    Args:
        text: The YAML document.
        source: Where it came from, for messages.
        overrides: ``key.path=value`` settings applied on top.

    Returns:
        The problems found (empty when the document fits the schema).

    Raises:
        InputError: When the text is no YAML mapping, or an override cannot be applied.
    """
    document = parse_yaml(text, source) or {}
    if not isinstance(document, dict):
        raise InputError(source, [Problem("", "must be a mapping of scenario keys")])
    for override in overrides:
        _apply_override(document, override)
    return check_document(document, Scenario)


class _DuplicateKeyError(Exception):
    """A mapping key given twice, with the lines of both."""

    def __init__(self, key: object, first_line: int, second_line: int):
        self.key, self.first_line, self.second_line = key, first_line, second_line


# libyaml's parser when PyYAML was built with it (about 20 times faster on large fleets).
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SafeDumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


class _StrictLoader(_SafeLoader):
    """PyYAML's safe loader, refusing a key given twice in one mapping.

    Plain PyYAML keeps the last value of a repeated key without a word, so a scenario that
    says ``goal`` twice would silently run with one of them.
    """

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            lines: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # `<<: *defaults` merges; keys after it may override
                key = self.construct_object(key_node, deep=True)
                try:
                    if key in lines:
                        raise _DuplicateKeyError(key, lines[key], key_node.start_mark.line + 1)
                    lines[key] = key_node.start_mark.line + 1
                except TypeError:  # an unhashable key: the safe loader reports it below
                    pass
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str, source: str) -> object:
    """``yaml.safe_load`` refusing a key given twice, every failure an :class:`InputError`.

    Args:
        text: The YAML document.
        source: Where it came from, for messages.

    Returns:
        The document.

    Raises:
        InputError: Naming the source and what is wrong.
    """
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader)
    except _DuplicateKeyError as error:
        raise InputError(
            source,
            [
                Problem(
                    str(error.key),
                    f"is given twice in one mapping (lines {error.first_line} and "
                    f"{error.second_line}); YAML would silently keep only the last",
                )
            ],
        ) from None
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None)
        why = f": {problem}" if problem else ""
        raise InputError(source, [Problem("", f"is not valid YAML{where}{why}")]) from None
    except RecursionError:
        raise InputError(source, [Problem("", "is nested too deeply to be a scenario")]) from None
    except ValueError as error:  # e.g. an integer longer than Python converts
        raise InputError(source, [Problem("", f"is not valid YAML ({error})")]) from None


#: ``key.path`` of ``--set``: names joined by dots, each maybe followed by list indices.
_KEY_NAME = r"[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])*"
_KEY_PATH = re.compile(rf"{_KEY_NAME}(\.{_KEY_NAME})*")


def canonical_key(key: str) -> str | None:
    """One spelling of a key path: no spaces around it, list indices without leading zeros.

    ``vessels[00].pose`` and ``vessels[0].pose``, or ``gains.goal`` and ``gains.goal ``,
    set the same value, so two of them in one sweep are one axis given twice.

    Args:
        key: A ``key.path`` as ``--set`` takes it.

    Returns:
        Its canonical spelling, or ``None`` when it is not a key path.
    """
    key = key.strip()
    if not _KEY_PATH.fullmatch(key):
        return None
    return re.sub(r"\[([0-9]+)\]", lambda m: f"[{int(m.group(1))}]", key)


def _apply_override(document: dict, override: str) -> None:
    """Sets ``key.path=value`` (``vessels[2].offset=[1, 0]`` works too) in a YAML mapping."""
    key, sep, value = override.partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError("--set", [Problem(override, "must look like key.path=value")])
    if not _KEY_PATH.fullmatch(key):
        raise InputError(
            "--set",
            [
                Problem(
                    key,
                    "is not a key path (names joined by '.', list entries as [0], [1], …: "
                    "gains.goal, vessels[2].offset)",
                )
            ],
        )
    parts = [p for p in re.split(r"\.|\[(\d+)\]", key) if p]
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError:
        raise InputError(
            "--set", [Problem(key, f"the value {value!r} is not valid YAML")]
        ) from None
    node = document
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        index = int(part) if part.isdigit() else part
        if isinstance(index, int):
            if not isinstance(node, list):
                raise InputError("--set", [Problem(key, f"[{index}] indexes something not a list")])
            if index >= len(node):
                raise InputError(
                    "--set", [Problem(key, f"[{index}] is past the end of a list of {len(node)}")]
                )
        elif not isinstance(node, dict):
            raise InputError("--set", [Problem(key, f"{part!r} is not inside a mapping")])
        if last:
            node[index] = parsed
        else:
            if isinstance(node, dict) and index not in node:
                node[index] = {}
            node = node[index]


def _problem_from_yaml_error(message: str) -> Problem:
    """Turns a yaml_load_typed message into a Problem with the key path it mentions."""
    # Drake says e.g. "YAML node of type Mapping (with size 3 and keys {a, b}) has
    # invalid key 'foo' ..." or "... while accessing key 'x' ...".
    first = message.strip().splitlines()[0] if message.strip() else message
    key_match = re.search(r"key '([^']+)'", first) or re.search(r"for '([^']+)'", first)
    return Problem(key_match.group(1) if key_match else "", first)


def _expand_generators(scenario: Scenario, source: str) -> None:
    """Expands the ``generate:`` section in place, or raises InputError naming its keys."""
    problems = expansion.generator_problems(
        scenario.generate, bool(scenario.vessels), bool(scenario.adjacency)
    )
    if not problems:
        problems = expansion.expand(scenario)
    if problems:
        raise InputError(source, problems)


def _fill_default_names(scenario: Scenario) -> None:
    """Names unnamed vessels ``usv_<k>`` (1-based)."""
    for index, vessel in enumerate(scenario.vessels):
        if not vessel.name:
            vessel.name = f"usv_{index + 1}"
