"""The one exception type for bad user input, and how it reads."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a user's input.

    Attributes:
        key: Key path inside the file, e.g. ``vessels[3].offset`` (empty for the whole file).
        message: What is wrong, in words.
    """

    key: str
    message: str

    def describe(self, source: str) -> str:
        """One line: ``file: key: message``."""
        parts = [part for part in (source, self.key) if part]
        return ": ".join([*parts, self.message])


class InputError(Exception):
    """Bad user input: the command line prints its lines and exits with status 2.

    Args:
        source: The file (or option) the input came from.
        problems: Everything found wrong, reported together.
    """

    def __init__(self, source: str, problems: list[Problem]):
        self.source = source
        self.problems = list(problems)
        super().__init__("\n".join(p.describe(source) for p in self.problems))


def require_type(function: str, argument: str, value: object, kind, expected: str) -> None:
    """Raises ``TypeError`` naming the argument when ``value`` is not a ``kind``.

    Args:
        function: The public function called (``simulate``).
        argument: The argument's name.
        value: What was passed.
        kind: The type (or tuple of types) expected.
        expected: What was expected, in words (``a Scenario (from load_scenario)``).
    """
    if not isinstance(value, kind):
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise TypeError(
            f"{function}(): {argument} must be {expected}, got {type(value).__name__} {shown}"
        )
