"""Every field of a scenario checked against the constraint its dataclass declares.

The rules themselves (positive, ≥ 0, finite, a range, a choice, a fixed length) are
declared once, beside each field (``usv_drake.model.constraints``); this module only walks
a scenario's dataclass tree and names each value that breaks its field's rule.
"""

import dataclasses

from usv_drake.errors import Problem
from usv_drake.model.constraints import constraint_of


def field_problems(node: object, path: str = "") -> list[Problem]:
    """Each value in a dataclass tree that its field's constraint refuses, with its key path.

    Nested dataclasses and lists of them are walked (``vessels[3].pose``); a field whose
    own value is refused is not walked further, so one defect gives one message.

    Args:
        node: A dataclass instance (a scenario, or one of its sections).
        path: The key path of ``node`` (empty for the scenario itself).

    Returns:
        The problems, in field order.
    """
    problems: list[Problem] = []
    for field in dataclasses.fields(node):
        value = getattr(node, field.name)
        key = f"{path}.{field.name}" if path else field.name
        constraint = constraint_of(field)
        message = constraint.problem(value) if constraint is not None else None
        if message is not None:
            problems.append(Problem(key, message))
        elif _is_instance(value):
            problems += field_problems(value, key)
        elif isinstance(value, list) and value and _is_instance(value[0]):
            for index, item in enumerate(value):
                if _is_instance(item):
                    problems += field_problems(item, f"{key}[{index}]")
    return problems


def _is_instance(value: object) -> bool:
    """A dataclass instance (not a dataclass type)."""
    return dataclasses.is_dataclass(value) and not isinstance(value, type)
