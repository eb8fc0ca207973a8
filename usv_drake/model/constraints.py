"""What values a parameter accepts, declared once beside the field that holds it.

A dataclass field names its domain in its metadata, through the helpers below::

    time_step: float = positive(0.1)
    steps: int = at_least(1000, 1)
    pose: list[float] = vector([0.0, 0.0, 0.0], "[x, y, theta]")

The scenario's document check reads the list lengths, its validation every constraint
(``usv_drake.scenario.field_checks``), so each rule is written in one place, with its
message. A field without metadata accepts whatever its type does.
"""

import dataclasses
import difflib
import math
import numbers
from collections.abc import Collection
from dataclasses import dataclass

#: Any coordinate beyond this (m, or m/s) is implausible: validation refuses such inputs and
#: the simulation monitor stops a run whose state leaves it.
SANE_BOUND = 1e6

# The metadata key under which a field keeps its constraint.
_METADATA_KEY = "usv_drake.constraint"


@dataclass(frozen=True)
class Constraint:
    """The values a field accepts; ``None`` (an unset optional field) is always accepted.

    Attributes:
        positive: The number must be greater than 0.
        minimum: The number must be at least this.
        maximum: The number must be at most this.
        whole: The number counts something (messages say "at least 1", not "≥ 1.0").
        finite: The number must be finite (implied by ``positive`` and ``minimum``).
        bounded: Its magnitude (each entry's, for a list) must stay below :data:`SANE_BOUND`.
        length: The value is a list of exactly this many finite numbers.
        each: The value is a list of such lists (a list of points), possibly empty.
        reads: How such a list is written, for messages (``[x, y, theta]``).
        choices: The names accepted; a live collection (a registry a user adds to counts).
        unit: The unit messages show after a bound (``m``).
        most_entries: The value is a list of at most this many entries (a fleet, a field of
            obstacles: their size drives memory and time).
        why: Said after a refusal of ``maximum`` or ``most_entries``: what the bound protects
            and how to raise it, where a user might mean a larger value.
    """

    positive: bool = False
    minimum: float | None = None
    maximum: float | None = None
    whole: bool = False
    finite: bool = False
    bounded: bool = False
    length: int | None = None
    each: bool = False
    reads: str = ""
    choices: Collection[str] | None = None
    unit: str = ""
    most_entries: int | None = None
    why: str = ""

    def problem(self, value: object) -> str | None:
        """What is wrong with ``value``, in words.

        Args:
            value: The field's value.

        Returns:
            The message (one line, without the key path), or ``None`` when it is accepted.
        """
        if value is None:
            return None
        if self.choices is not None:
            return self._choice_problem(value)
        if self.most_entries is not None:
            return self.length_problem(len(value)) if isinstance(value, list) else None
        if self.each:
            if not isinstance(value, list):
                return f"must be a list of {self.reads}, got {value!r}"
            for index, entry in enumerate(value):
                message = self._list_problem(entry)
                if message is not None:
                    return f"entry {index} {message}"
            return None
        if self.length is not None:
            return self._list_problem(value)
        return self._number_problem(value)

    def _choice_problem(self, value: object) -> str | None:
        if isinstance(value, str) and value in self.choices:
            return None
        listed = ", ".join(self.choices)
        close = difflib.get_close_matches(value, list(self.choices), n=1)
        hint = f" (did you mean {close[0]!r}?)" if isinstance(value, str) and close else ""
        return f"must be one of {listed}, got {value!r}{hint}"

    def _list_problem(self, value: object) -> str | None:
        try:
            count = len(value)
        except TypeError:
            return f"must be a list {self.reads}, got {value!r}"
        if count != self.length:
            return self.length_problem(count)
        for entry in value:
            if not _is_number(entry):
                return f"must hold numbers, got {list(value)}"
            if not math.isfinite(entry):
                return f"must hold finite numbers, got {list(value)}"
            if self.bounded and abs(entry) >= SANE_BOUND:
                return f"{entry:g} is beyond the sane bound ±{SANE_BOUND:g}"
        return None

    def length_problem(self, count: int) -> str | None:
        """What is wrong with a list of ``count`` entries (``None`` when the length fits).

        Args:
            count: How many entries the list has.

        Returns:
            The message, or ``None``.
        """
        if self.most_entries is not None:
            if count <= self.most_entries:
                return None
            return f"lists {count} entries, at most {self.most_entries} are accepted{self._why()}"
        if self.length is None or count == self.length:
            return None
        entries = "entry" if count == 1 else "entries"
        return f"must be {self.reads} ({self.length} numbers), got {count} {entries}"

    def _number_problem(self, value: object) -> str | None:
        if not _is_number(value):
            return f"must be a number, got {value!r}"
        unit = f" ({self.unit})" if self.unit else ""
        if self.positive and not (math.isfinite(value) and value > 0):
            return f"must be a positive number{unit}, got {value}"
        if self.minimum is not None or self.maximum is not None:
            low = -math.inf if self.minimum is None else self.minimum
            high = math.inf if self.maximum is None else self.maximum
            if not (math.isfinite(value) and low <= value <= high):
                return self._range_message(value, unit)
        if self.whole and not float(value).is_integer():
            return f"must be a whole number, got {value!r}"
        if self.finite and not math.isfinite(value):
            return f"must be a finite number, got {value}"
        if self.bounded and abs(value) >= SANE_BOUND:
            return f"{value:g} is beyond the sane bound {SANE_BOUND:g}"
        return None

    def _why(self) -> str:
        return f" ({self.why})" if self.why else ""

    def _range_message(self, value: float, unit: str) -> str:
        if self.why and self.maximum is not None and math.isfinite(value) and value > self.maximum:
            bound = f"{self.maximum}" if self.whole else f"{self.maximum:g}{unit}"
            return f"must be at most {bound}, got {value}{self._why()}"
        if self.why and self.whole and self.minimum is not None and value < self.minimum:
            return f"must be at least {self.minimum}, got {value}"  # the bound is for work
        if self.whole:
            if self.maximum is None:
                return f"must be at least {self.minimum}, got {value}"
            if self.minimum is None:
                return f"must be at most {self.maximum}, got {value}"
            return f"must be from {self.minimum} to {self.maximum}, got {value}"
        if self.maximum is None:
            return f"must be a number ≥ {self.minimum:g}{unit}, got {value}"
        if self.minimum is None:
            return f"must be a number ≤ {self.maximum:g}{unit}, got {value}"
        return f"must be a number from {self.minimum:g} to {self.maximum:g}{unit}, got {value}"


def _is_number(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def constraint_of(field: dataclasses.Field) -> Constraint | None:
    """The constraint a dataclass field declares, if any.

    Args:
        field: One of ``dataclasses.fields(...)``.

    Returns:
        Its :class:`Constraint`, or ``None``.
    """
    return field.metadata.get(_METADATA_KEY)


def constrained(default: object, constraint: Constraint):
    """A dataclass field with ``default`` (a list default is copied for each instance).

    Args:
        default: The default value.
        constraint: What values the field accepts.

    Returns:
        The ``dataclasses.field``.
    """
    metadata = {_METADATA_KEY: constraint}
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: list(default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def positive(default: float | None, *, unit: str = ""):
    """A number > 0 and below :data:`SANE_BOUND` (a length, a period, a limit)."""
    return constrained(default, Constraint(positive=True, bounded=True, unit=unit))


def not_negative(default: float | None, *, bounded: bool = False, unit: str = ""):
    """A finite number ≥ 0 (a gain, a threshold, a speed)."""
    return constrained(default, Constraint(minimum=0.0, bounded=bounded, unit=unit))


def finite(default: float | None):
    """Any finite number (an angle)."""
    return constrained(default, Constraint(finite=True))


def at_least(default: int | None, minimum: int, maximum: int | None = None, why: str = ""):
    """A whole number ≥ ``minimum`` (a count), and at most ``maximum`` when it drives work.

    Args:
        default: The default value.
        minimum: The least value accepted.
        maximum: The largest value accepted (``None``: no bound but the document's).
        why: What the maximum protects, and how to raise it, for the message.
    """
    return constrained(default, Constraint(minimum=minimum, maximum=maximum, whole=True, why=why))


def at_most_entries(most: int, why: str = ""):
    """A list (empty by default) of at most ``most`` entries: a fleet, a field of obstacles.

    Args:
        most: The most entries accepted.
        why: What the bound protects, and how to raise it, for the message.
    """
    metadata = {_METADATA_KEY: Constraint(most_entries=most, why=why)}
    return dataclasses.field(default_factory=list, metadata=metadata)


def between(default: int, minimum: int, maximum: int):
    """A whole number from ``minimum`` to ``maximum`` (a seed)."""
    return constrained(default, Constraint(minimum=minimum, maximum=maximum, whole=True))


def one_of(default: str, choices: Collection[str]):
    """One of the names in ``choices``, a collection that may still grow (a registry)."""
    return constrained(default, Constraint(choices=choices))


def points(reads: str, length: int):
    """A list (default empty) of lists of ``length`` finite numbers within ±:data:`SANE_BOUND`.

    Args:
        reads: How one entry is written, for messages (``[x, y]``).
        length: How many numbers each entry holds.
    """
    constraint = Constraint(length=length, each=True, reads=reads, bounded=True)
    return dataclasses.field(default_factory=list, metadata={_METADATA_KEY: constraint})


def vector(default: list[float], reads: str, length: int | None = None):
    """A list of ``length`` finite numbers within ±:data:`SANE_BOUND` (a point, a pose).

    Args:
        default: The default list.
        reads: How the list is written, for messages (``[x, y]``).
        length: How many numbers; by default as many as ``default`` has.
    """
    size = len(default) if length is None else length
    return constrained(default, Constraint(length=size, reads=reads, bounded=True))
