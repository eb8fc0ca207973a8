"""``usv-drake diagram`` and ``usv-drake diagrams``: a scenario's graph, or every shipped one's."""

import argparse
import sys
from pathlib import Path

from usv_drake.cli.arguments import EXIT_OK, add_scenario_arguments, check_at_least, load
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.destination import output_files, output_folder, plain_name
from usv_drake.outputs.files import write_atomically
from usv_drake.outputs.graphs import diagram_dot, write_diagram
from usv_drake.scenario.loading import load_scenario
from usv_drake.wiring.fleet import build_fleet


def add_commands(commands) -> None:
    """Adds ``diagram`` and ``diagrams`` to the command line's subcommands."""
    diagram = commands.add_parser("diagram", help="export the scenario's diagram graph")
    add_scenario_arguments(diagram)
    diagram.add_argument("--out", type=Path, help="the .dot file (default <name>.dot)")
    diagram.add_argument("--depth", type=int, default=1, help="nesting depth to expand")
    diagram.add_argument(
        "--force", action="store_true", help="replace existing files of the .dot and .svg names"
    )
    diagram.set_defaults(handler=diagram_command)

    diagrams = commands.add_parser(
        "diagrams", help="regenerate the graphs of every shipped scenario (diagrams/)"
    )
    diagrams.add_argument("--scenarios", type=Path, default=Path("scenarios"))
    diagrams.add_argument("--out", type=Path, default=Path("diagrams"))
    diagrams.add_argument(
        "--force", action="store_true", help="replace the graphs an earlier run wrote in --out"
    )
    diagrams.set_defaults(handler=diagrams_command)


def diagram_command(args: argparse.Namespace) -> int:
    """Writes the ``.dot`` and, when Graphviz can lay it out, the ``.svg``."""
    scenario = load(args)
    check_at_least("--depth", args.depth)
    # The scenario's name is a file name only when it names the output (no --out).
    out = args.out or Path(
        f"{plain_name(scenario.name or args.scenario.stem, str(args.scenario))}.dot"
    )
    svg = out.with_suffix(".svg")
    with output_files([out, svg], "--out", args.force) as staging:
        fleet = build_fleet(scenario)
        why_not_svg = write_diagram(fleet.diagram, staging / out.name, args.depth, fleet.systems)
    print(f"wrote {out}")
    if why_not_svg is None:
        print(f"wrote {svg}")
    else:
        print(f"note: no SVG: {why_not_svg}", file=sys.stderr)
    return EXIT_OK


def diagrams_command(args: argparse.Namespace) -> int:
    """Writes the ``.dot`` of every scenario in the folder (what ``diagrams/`` commits).

    Every scenario is loaded (and so validated) before any graph is written, and the
    graphs appear together or not at all.
    """
    folder = args.scenarios
    if not folder.is_dir():
        raise InputError("--scenarios", [Problem(str(folder), "is not a folder")])
    paths = sorted(folder.glob("*.yaml"))
    if not paths:
        raise InputError("--scenarios", [Problem(str(folder), "holds no scenarios (*.yaml)")])
    scenarios = [load_scenario(path) for path in paths]
    with output_folder(args.out, args.force) as staging:
        for path, scenario in zip(paths, scenarios, strict=True):
            fleet = build_fleet(scenario)
            write_atomically(
                staging / f"{path.stem}.dot", diagram_dot(fleet.diagram, own=fleet.systems)
            )
    for path in paths:
        print(f"wrote {args.out / f'{path.stem}.dot'}")
    return EXIT_OK
