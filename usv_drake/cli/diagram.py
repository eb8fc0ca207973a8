"""``usv-drake diagram`` and ``usv-drake diagrams``: a scenario's graph, or every shipped one's."""

import argparse
import sys
from pathlib import Path

from usv_drake.build.fleet import build_fleet
from usv_drake.cli.arguments import EXIT_OK, add_scenario_arguments, check_at_least, load
from usv_drake.outputs.files import write_atomically
from usv_drake.outputs.graphs import diagram_dot, write_diagram
from usv_drake.scenario.loading import load_scenario


def add_commands(commands) -> None:
    """Adds ``diagram`` and ``diagrams`` to the command line's subcommands."""
    diagram = commands.add_parser("diagram", help="export the scenario's diagram graph")
    add_scenario_arguments(diagram)
    diagram.add_argument("--out", type=Path, help="the .dot file (default <name>.dot)")
    diagram.add_argument("--depth", type=int, default=1, help="nesting depth to expand")
    diagram.set_defaults(handler=diagram_command)

    diagrams = commands.add_parser(
        "diagrams", help="regenerate the graphs of every shipped scenario (diagrams/)"
    )
    diagrams.add_argument("--scenarios", type=Path, default=Path("scenarios"))
    diagrams.add_argument("--out", type=Path, default=Path("diagrams"))
    diagrams.set_defaults(handler=diagrams_command)


def diagram_command(args: argparse.Namespace) -> int:
    """Writes the ``.dot`` and, when Graphviz can lay it out, the ``.svg``."""
    scenario = load(args)
    check_at_least("--depth", args.depth)
    out = args.out or Path(f"{scenario.name or args.scenario.stem}.dot")
    why_not_svg = write_diagram(build_fleet(scenario).diagram, out, args.depth)
    print(f"wrote {out}")
    if why_not_svg is None:
        print(f"wrote {out.with_suffix('.svg')}")
    else:
        print(f"note: no SVG: {why_not_svg}", file=sys.stderr)
    return EXIT_OK


def diagrams_command(args: argparse.Namespace) -> int:
    """Writes the ``.dot`` of every scenario in the folder (what ``diagrams/`` commits)."""
    for path in sorted(args.scenarios.glob("*.yaml")):
        out = args.out / f"{path.stem}.dot"
        write_atomically(out, diagram_dot(build_fleet(load_scenario(path)).diagram))
        print(f"wrote {out}")
    return EXIT_OK
