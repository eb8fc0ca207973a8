"""What every command shares: exit statuses, the scenario arguments, checks of numbers."""

import argparse
from pathlib import Path

from usv_drake.errors import InputError, Problem
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.schema import MAX_STEPS, Scenario

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2


def add_scenario_arguments(parser: argparse.ArgumentParser, optional: bool = False) -> None:
    """Adds ``SCENARIO`` (``optional``: it may be left out) and the repeatable ``--set``."""
    if optional:
        parser.add_argument("scenario", type=Path, nargs="?", help="scenario YAML file")
    else:
        parser.add_argument("scenario", type=Path, help="scenario YAML file")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a scenario value, e.g. --set gains.consensus=0.8 (repeatable)",
    )


def load(args: argparse.Namespace) -> Scenario:
    """The scenario the arguments name, with their overrides (validated)."""
    return load_scenario(args.scenario, overrides=args.overrides)


def check_at_least(
    option: str, value: int | None, least: int = 1, most: int | None = None, why: str = ""
) -> None:
    """Refuses a numeric option below ``least`` (``--steps 0``) or above ``most``.

    Args:
        option: The option, for the message.
        value: Its value (``None``: not given).
        least: The least value accepted.
        most: The largest value accepted, a bound on the work it asks for.
        why: Said after a refusal of ``most``: how to raise the bound.

    Raises:
        InputError: Naming the option.
    """
    if value is not None and value < least:
        raise InputError(option, [Problem("", f"must be at least {least}, got {value}")])
    if value is not None and most is not None and value > most:
        said = f" ({why})" if why else ""
        raise InputError(option, [Problem("", f"must be at most {most}, got {value}{said}")])


#: Most worker processes a local pool starts: each is an interpreter with Drake loaded
#: (a few hundred MB); more than the machine's cores only wait their turn.
MAX_WORKERS = 64

#: Most repetitions of a timed benchmark run (``--repeats``, ``--pairs``).
MAX_REPEATS = 100


def check_workers(value: int | None) -> None:
    """``--workers``: at least 1, at most :data:`MAX_WORKERS`.

    Raises:
        InputError: Naming the option.
    """
    check_at_least("--workers", value, 1, MAX_WORKERS, bound_reason("MAX_WORKERS", _HERE))


def check_repeats(option: str, value: int | None, least: int = 1) -> None:
    """A number of timed repetitions: at least ``least``, at most :data:`MAX_REPEATS`.

    Raises:
        InputError: Naming the option.
    """
    check_at_least(option, value, least, MAX_REPEATS, bound_reason("MAX_REPEATS", _HERE))


_HERE = "cli/arguments.py"


def check_steps(option: str, value: int | None) -> None:
    """Refuses a step count a scenario's ``steps`` would refuse (below 1, above the bound).

    Raises:
        InputError: Naming the option.
    """
    check_at_least(option, value, 1, MAX_STEPS, bound_reason("MAX_STEPS"))


def bound_reason(name: str, where: str = "scenario/schema.py") -> str:
    """Said after a refusal of a bound: what it protects and where to raise it."""
    return f"a bound on work; raise {name} in usv_drake/{where} if you mean it"


def path_option(text: str) -> Path | str:
    """An ``argparse`` type for a path: a ``Path``, or ``""`` kept for :func:`check_path`.

    ``Path("")`` is the working folder; an empty ``--out "$OUT"`` with ``OUT`` unset is a
    mistake, not that.
    """
    return Path(text) if text else text


def check_path(option: str, value: Path | str | None) -> None:
    """Refuses an empty path option.

    Raises:
        InputError: Naming the option.
    """
    if value == "":
        raise InputError(
            option, [Problem("", "is empty (an unset variable?); give a path, '.' for here")]
        )


def shipped_scenario(name: str) -> Path:
    """A scenario shipped in the repository's ``scenarios/`` folder.

    Raises:
        InputError: When it is not there.
    """
    package_root = Path(__file__).resolve().parent.parent.parent
    for folder in (Path.cwd() / "scenarios", package_root / "scenarios"):
        if (folder / name).is_file():
            return folder / name
    raise InputError(name, [Problem("", "is not in ./scenarios; pass a scenario file")])
