"""Checks a parsed YAML document against a dataclass schema, naming every key path.

Drake's ``yaml_load_typed`` stops at the first problem and its messages do not name the
parent key (``invalid key 'ofset'`` — in which vessel?). This module walks the PyYAML
document beside the dataclass types first and reports everything it finds, each with the
full key path (``vessels[3].offset``), before ``yaml_load_typed`` ever sees the document.

It understands the types scenarios use: ``float``, ``int``, ``bool``, ``str``, ``X | None``,
``list[X]``, ``dict[str, X]``, ``np.ndarray`` and nested dataclasses. Anything else (tagged
unions, say) is passed through unchecked, for ``yaml_load_typed`` to judge. Numbers given as
text (PyYAML reads ``1e-3`` as a string; Drake's loader would parse it) are converted in
place, so that what is checked is what is loaded.

List lengths come from the constraints the dataclass fields declare
(``usv_drake.model.constraints``); the other constraints are validation's to check, once the
document has loaded.
"""

import dataclasses
import difflib
import math
import re
import types
import typing

import numpy as np

from usv_drake.errors import Problem
from usv_drake.model.constraints import Constraint, constraint_of

#: Largest integer accepted (Drake and NumPy hold integers in 64 bits).
MAX_INTEGER = 2**63 - 1

# A number written as text: YAML 1.2's float syntax, plus what Python's float() adds.
_NUMBER_TEXT = re.compile(r"^[-+]?(\.[0-9]+|[0-9][0-9_]*(\.[0-9_]*)?)([eE][-+]?[0-9]+)?$")


def check_document(
    document: object, schema: type, ignore_private_root_keys: bool = True
) -> list[Problem]:
    """Everything in a document that does not fit a dataclass schema.

    Args:
        document: What ``yaml.safe_load`` returned; numbers written as text are converted
            in place (``"1e-3"`` becomes ``0.001``).
        schema: The dataclass the document describes.
        ignore_private_root_keys: Skip root keys that start with ``_`` (``yaml_load_typed``
            drops them too: they hold anchors and templates).

    Returns:
        The problems, each with its key path; empty when the document fits.
    """
    checker = _Checker()
    if not isinstance(document, dict):
        return [Problem("", f"must be a mapping of scenario keys, got {describe_value(document)}")]
    checker.dataclass_(document, schema, "", root=ignore_private_root_keys)
    return checker.problems


class _Checker:
    """Walks a document beside its schema, collecting problems."""

    def __init__(self):
        self.problems: list[Problem] = []

    def add(self, path: str, message: str) -> None:
        self.problems.append(Problem(path, message))

    def dataclass_(self, node: dict, schema: type, path: str, root: bool = False) -> None:
        hints = typing.get_type_hints(schema)
        constraints = {f.name: constraint_of(f) for f in dataclasses.fields(schema)}
        fields = list(constraints)
        for key in list(node):
            if root and isinstance(key, str) and key.startswith("_"):
                continue
            if not isinstance(key, str):
                self.add(path, f"has a key {key!r} that is not a name; keys are {_listed(fields)}")
                continue
            key_path = _join(path, key)
            if key not in hints or key not in fields:
                close = difflib.get_close_matches(key, fields, n=1, cutoff=0.6)
                hint = (
                    f"; did you mean {close[0]!r}?" if close else f"; known keys: {_listed(fields)}"
                )
                self.add(key_path, f"is not a known key{hint}")
                continue
            node[key] = self.value(node[key], hints[key], key_path, constraints[key])

    def value(self, node: object, schema: object, path: str, fixed: Constraint | None = None):
        """Checks one value; returns it (converted where a number was written as text)."""
        optional = _optional_of(schema)
        if optional is not None:
            return None if node is None else self.value(node, optional, path, fixed)
        if schema is float:
            return self.number(node, path, integer=False, fixed=fixed)
        if schema is int:
            return self.number(node, path, integer=True, fixed=fixed)
        if schema is bool:
            if not isinstance(node, bool):
                self.add(path, f"must be true or false, got {describe_value(node)}")
            return node
        if schema is str:
            if not isinstance(node, str):
                scalar = not isinstance(node, list | dict) and node is not None
                hint = " (quote it to make it text)" if scalar else ""
                self.add(path, f"must be text, got {describe_value(node)}{hint}")
            return node
        if schema is np.ndarray:
            return self.array(node, path)
        if dataclasses.is_dataclass(schema):
            if not isinstance(node, dict):
                fields = [f.name for f in dataclasses.fields(schema)]
                self.add(
                    path,
                    f"must be a mapping with keys {_listed(fields)}, got {describe_value(node)}",
                )
            else:
                self.dataclass_(node, schema, path)
            return node
        origin, args = typing.get_origin(schema), typing.get_args(schema)
        if origin is list and len(args) == 1:
            return self.list_(node, args[0], path, fixed)
        if origin is dict and len(args) == 2 and args[0] is str:
            if not isinstance(node, dict):
                self.add(path, f"must be a mapping, got {describe_value(node)}")
                return node
            for key in list(node):
                if not isinstance(key, str):
                    self.add(path, f"has a key {key!r} that is not text")
                    continue
                node[key] = self.value(node[key], args[1], _join(path, key))
            return node
        return node  # a type this checker does not know: yaml_load_typed judges it

    def number(
        self, node: object, path: str, integer: bool, fixed: Constraint | None = None
    ) -> object:
        wanted = "a whole number" if integer else "a number"
        if isinstance(node, str) and _NUMBER_TEXT.match(node.strip()):
            text = node.strip().replace("_", "")
            node = int(text) if re.fullmatch(r"[-+]?[0-9]+", text) else float(text)
        if isinstance(node, bool) or not isinstance(node, int | float):
            self.add(path, f"must be {wanted}, got {describe_value(node)}")
            return node
        if isinstance(node, float) and not math.isfinite(node):
            self.add(path, f"must be a finite number, got {node}")
            return node
        if integer and isinstance(node, float) and not node.is_integer():
            self.add(path, f"must be {wanted}, got {node!r}")
            return node
        if not integer:
            try:
                value = float(node)
            except OverflowError:
                self.add(path, f"is too large to be a number ({describe_value(node)})")
                return node
            if abs(value) > MAX_INTEGER:
                # A bound the field declares says more than the integers' limit would.
                beyond = fixed.problem(value) if fixed is not None else None
                said = f"is too large ({describe_value(node)}) to be a sensible value"
                self.add(path, beyond or said)
            return value
        if abs(node) > MAX_INTEGER:
            # The field's own bound, when it declares one, is the bound to state.
            bound = fixed.problem(node) if fixed is not None and fixed.maximum is not None else None
            said = f"is too large ({describe_value(node)}); at most {MAX_INTEGER:.3g}"
            self.add(path, bound or said)
            return node
        return int(node)

    def list_(self, node: object, item: object, path: str, fixed: Constraint | None) -> object:
        """Checks a list, and its length when its field's constraint fixes one."""
        if not isinstance(node, list):
            reads = f" {fixed.reads}" if fixed is not None and fixed.reads else ""
            self.add(path, f"must be a list{reads}, got {describe_value(node)}")
            return node
        if fixed is not None and fixed.each:  # a list of points: each entry has the length
            point = dataclasses.replace(fixed, each=False)
            for index in range(len(node)):
                node[index] = self.value(node[index], item, f"{path}[{index}]", point)
            return node
        wrong_length = fixed.length_problem(len(node)) if fixed is not None else None
        if wrong_length:
            self.add(path, wrong_length)
            if fixed.most_entries is not None:
                return node  # too many to be worth checking one by one
        for index in range(len(node)):
            node[index] = self.value(node[index], item, f"{path}[{index}]")
        return node

    def array(self, node: object, path: str) -> object:
        try:
            values = np.array(node, dtype=float)
        except (TypeError, ValueError):
            self.add(path, "must be a number or a (nested) list of numbers of one shape")
            return node
        if not np.all(np.isfinite(values)):
            self.add(path, "must hold finite numbers only")
        return node


def _optional_of(schema: object) -> object | None:
    """``X`` for ``X | None`` (or ``Optional[X]``), else ``None``."""
    if typing.get_origin(schema) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(schema) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(schema)) == 2:
            return args[0]
    return None


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _listed(names: list[str]) -> str:
    return ", ".join(names)


def describe_value(node: object) -> str:
    """How a value reads in a message: the value for scalars, the kind for collections.

    Args:
        node: A value from a YAML document.

    Returns:
        E.g. ``the text 'abc'``, ``a list of 3``, ``nothing (null)``, ``0.5``.
    """
    if node is None:
        return "nothing (null)"
    if isinstance(node, dict):
        return "a mapping"
    if isinstance(node, list):
        return f"a list of {len(node)}"
    if isinstance(node, bool):
        return f"{str(node).lower()} (a yes/no value)"
    if isinstance(node, str):
        shown = node if len(node) <= 40 else node[:37] + "..."
        return f"the text {shown!r}"
    if isinstance(node, int) and node.bit_length() > 64:
        return f"a number of about {int(node.bit_length() * 0.30103)} digits"
    if isinstance(node, int | float):
        return repr(node)
    return f"a {type(node).__name__} ({str(node)[:40]})"
