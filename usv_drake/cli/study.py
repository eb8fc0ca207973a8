"""``usv-drake study sea-state``: one scenario in seas of rising height, side by side."""

import argparse
import math
from pathlib import Path

from usv_drake.cli.arguments import EXIT_OK, add_scenario_arguments
from usv_drake.errors import InputError, Problem
from usv_drake.model.sea_state import MAX_SIGNIFICANT_HEIGHT
from usv_drake.outputs.destination import output_folder, plain_name
from usv_drake.outputs.files import write_atomically
from usv_drake.scenario.loading import load_scenario
from usv_drake.studies.sea_state import (
    MAX_HEIGHTS,
    run_sea_states,
    sea_state_table,
    write_sea_state_figure,
    write_wave_response_figure,
)


def add_command(commands) -> None:
    """Adds ``study`` and its ``sea-state`` subcommand to the command line's subparsers."""
    study = commands.add_parser("study", help="measure a scenario across a parameter")
    studies = study.add_subparsers(dest="study", required=True)
    sea = studies.add_parser(
        "sea-state", help="the scenario in seas of rising significant height, side by side"
    )
    add_scenario_arguments(sea)
    sea.add_argument(
        "--hs",
        required=True,
        help="significant wave heights (m), comma-separated, e.g. 0,0.1,0.2,0.3,0.5",
    )
    sea.add_argument("--out", type=Path, help="output folder (default out/sea_state_<name>)")
    sea.add_argument(
        "--force", action="store_true", help="replace an earlier study's files in --out"
    )
    sea.set_defaults(handler=sea_state_command)


def parse_heights(text: str) -> list[float]:
    """The ``--hs`` list, checked: numbers from 0 to the schema's bound, at most MAX_HEIGHTS."""
    try:
        heights = [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise InputError(
            "--hs", [Problem("", f"must be numbers separated by commas, got {text!r}")]
        ) from None
    if not heights:
        raise InputError("--hs", [Problem("", "must list at least one height")])
    if len(heights) > MAX_HEIGHTS:
        message = f"lists {len(heights)} heights, at most {MAX_HEIGHTS} (each is a whole run)"
        raise InputError("--hs", [Problem("", message)])
    for hs in heights:
        if not (math.isfinite(hs) and 0.0 <= hs <= MAX_SIGNIFICANT_HEIGHT):
            message = f"heights must be from 0 to {MAX_SIGNIFICANT_HEIGHT:g} m, got {hs:g}"
            raise InputError("--hs", [Problem("", message)])
    return heights


def sea_state_command(args: argparse.Namespace) -> int:
    """Runs the scenario at every height; prints and writes the table and the figures."""
    heights = parse_heights(args.hs)
    # Every height is checked before the first run (a sea needs its peak, for instance).
    for hs in heights:
        load_scenario(args.scenario, overrides=[*args.overrides, f"environment.waves.hs={hs}"])
    scenario = load_scenario(args.scenario, overrides=args.overrides)
    name = plain_name(scenario.name or args.scenario.stem, str(args.scenario))
    out = args.out or Path("out") / f"sea_state_{name}"
    with output_folder(out, args.force) as staging:
        runs = run_sea_states(args.scenario, heights, args.overrides)
        table = sea_state_table(runs)
        print(f"{scenario.name}: the fleet in seas of rising significant height")
        print(table)
        write_atomically(staging / "sea_state.txt", table + "\n")
        write_sea_state_figure(runs, staging / "sea_state.png")
        roughest = max(runs, key=lambda run: run.hs)
        write_wave_response_figure(roughest, staging / "wave_response.png")
    for file in ("sea_state.txt", "sea_state.png", "wave_response.png"):
        print(f"wrote {out / file}")
    return EXIT_OK
