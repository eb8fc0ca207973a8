"""Every field of a scenario checked against its type and the constraint its dataclass declares.

The rules themselves (positive, ≥ 0, finite, a range, a choice, a fixed length) are
declared once, beside each field (``usv_drake.model.constraints``); the types are the
fields' annotations, the same the document check reads. This module only walks a
scenario's dataclass tree and names each value that breaks its field's type or rule, so a
scenario changed in Python after loading (``scenario.gains = None``) is refused as surely
as a file.
"""

import dataclasses
import functools
import numbers
import types
import typing

from usv_drake.errors import Problem
from usv_drake.model.constraints import constraint_of


def field_problems(node: object, path: str = "", constraints: bool = True) -> list[Problem]:
    """Each value in a dataclass tree that its field's type or constraint refuses, by key path.

    Nested dataclasses and lists of them are walked (``vessels[3].pose``); a field whose
    own value is refused is not walked further, so one defect gives one message.

    Args:
        node: A dataclass instance (a scenario, or one of its sections).
        path: The key path of ``node`` (empty for the scenario itself).
        constraints: Check the declared constraints too, not only the types.

    Returns:
        The problems, in field order.
    """
    problems: list[Problem] = []
    hints = _hints(type(node))
    for field in dataclasses.fields(node):
        value = getattr(node, field.name)
        key = f"{path}.{field.name}" if path else field.name
        wrong = _type_problems(value, hints.get(field.name), key)
        if wrong:
            problems += wrong
            continue
        constraint = constraint_of(field) if constraints else None
        message = constraint.problem(value) if constraint is not None else None
        if message is not None:
            problems.append(Problem(key, message))
        elif _is_instance(value):
            problems += field_problems(value, key, constraints)
        elif isinstance(value, list) and value and _is_instance(value[0]):
            for index, item in enumerate(value):
                if _is_instance(item):
                    problems += field_problems(item, f"{key}[{index}]", constraints)
    return problems


@functools.cache
def _hints(schema: type) -> dict:
    return typing.get_type_hints(schema)


def _type_problems(value: object, hint: object, key: str) -> list[Problem]:
    """The problem when ``value`` is not of type ``hint`` (entries of a list each named)."""
    if hint is None:
        return []
    optional = _optional_of(hint)
    if optional is not None:
        return [] if value is None else _type_problems(value, optional, key)
    wanted = _wanted(value, hint)
    if wanted is not None:
        return [Problem(key, f"must be {wanted}, got {_describe(value)}")]
    if typing.get_origin(hint) is list:
        (item,) = typing.get_args(hint)
        if item is float:  # the common case, and large lists: one pass, no recursion
            for index, entry in enumerate(value):
                if not _is_real(entry):
                    return [Problem(f"{key}[{index}]", f"must be a number, got {_describe(entry)}")]
            return []
        for index, entry in enumerate(value):
            wrong = _type_problems(entry, item, f"{key}[{index}]")
            if wrong:
                return wrong  # one defect, one message
    return []


def _wanted(value: object, hint: object) -> str | None:
    """What ``hint`` asks for, in words, when ``value`` is not of it (else ``None``)."""
    if hint is float:
        return None if _is_real(value) else "a number"
    if hint is int:
        return (
            None
            if isinstance(value, numbers.Integral) and not isinstance(value, bool)
            else ("a whole number")
        )
    if hint is bool:
        return None if isinstance(value, bool) else "true or false"
    if hint is str:
        return None if isinstance(value, str) else "text"
    if typing.get_origin(hint) is list:
        return None if isinstance(value, list) else "a list"
    if dataclasses.is_dataclass(hint):
        return None if isinstance(value, hint) else f"a {hint.__name__} section"
    return None  # a type this check does not know


def _optional_of(hint: object) -> object | None:
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(hint)) == 2:
            return args[0]
    return None


def _is_real(value: object) -> bool:
    if type(value) is float or type(value) is int:  # the common case: skips the ABC check
        return True
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _describe(value: object) -> str:
    """The value in one short line (an array's repr spans several)."""
    text = " ".join(repr(value).split())
    text = text if len(text) <= 60 else text[:57] + "..."
    return f"{type(value).__name__} {text}" if not isinstance(value, str | type(None)) else text


def _is_instance(value: object) -> bool:
    """A dataclass instance (not a dataclass type)."""
    return dataclasses.is_dataclass(value) and not isinstance(value, type)
