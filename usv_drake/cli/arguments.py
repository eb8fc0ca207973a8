"""What every command shares: exit statuses, the scenario arguments, checks of numbers."""

import argparse
from pathlib import Path

from usv_drake.errors import InputError, Problem
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.schema import Scenario

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds ``SCENARIO`` and the repeatable ``--set KEY.PATH=VALUE``."""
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


def check_at_least(option: str, value: int | None, least: int = 1) -> None:
    """Refuses a numeric option below ``least`` (``--steps 0``).

    Raises:
        InputError: Naming the option.
    """
    if value is not None and value < least:
        raise InputError(option, [Problem("", f"must be at least {least}, got {value}")])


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
