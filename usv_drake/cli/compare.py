"""``usv-drake compare`` (laws and escapes) and ``compare-plants`` (vessel models)."""

import argparse
import json
from contextlib import ExitStack
from pathlib import Path

from usv_drake.cli.arguments import EXIT_OK, add_scenario_arguments, load
from usv_drake.cli.plot import add_figure_arguments, figure_options
from usv_drake.errors import InputError, Problem
from usv_drake.model import ESCAPES, LAWS
from usv_drake.outputs.destination import output_files, output_folder, plain_name
from usv_drake.outputs.files import write_atomically
from usv_drake.outputs.provenance import RUN_RECORD, command_line, study_record, write_record
from usv_drake.registry import Registry
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.vessel_model import VESSEL_MODELS
from usv_drake.studies.compare import (
    check_variants,
    format_table,
    run_variants,
    variants,
    write_trajectories_figure,
)
from usv_drake.studies.plant_comparison import (
    check_plants,
    compare_plants,
    comparison_summary,
    comparison_table,
    write_comparison_figure,
)


def add_commands(commands) -> None:
    """Adds ``compare`` and ``compare-plants`` to the command line's subcommands."""
    compare = commands.add_parser(
        "compare", help="run a scenario under several laws/escapes and compare them"
    )
    add_scenario_arguments(compare)
    compare.add_argument(
        "--law",
        action="append",
        help="a repulsion law, any registered one, a plug-in's too (repeatable)",
    )
    compare.add_argument(
        "--escape",
        action="append",
        help="an escape strategy (repeatable; default: the scenario's)",
    )
    compare.add_argument(
        "--no-batch",
        dest="batch",
        action="store_false",
        help="run every variant alone (by default variants that can share a batch run in one)",
    )
    compare.add_argument("--out", type=Path, help="output folder (default out/compare_<name>)")
    compare.add_argument(
        "--force", action="store_true", help="replace an earlier comparison's files in --out"
    )
    add_figure_arguments(compare)
    compare.set_defaults(handler=compare_command)

    plants = commands.add_parser(
        "compare-plants", help="sail one scenario with several vessel models and compare"
    )
    add_scenario_arguments(plants)
    plants.add_argument(
        "--plant",
        dest="plants",
        action="append",
        help="a vessel model to run (repeatable; default: every registered one)",
    )
    plants.add_argument(
        "--figure", type=Path, help="write paths and formation errors (.png, .svg or .pdf)"
    )
    plants.add_argument("--no-titles", action="store_true", help="a figure without titles")
    plants.add_argument("--json", type=Path, help="write every run's metrics as JSON")
    plants.add_argument(
        "--force", action="store_true", help="replace existing files at --json and --figure"
    )
    plants.set_defaults(handler=compare_plants_command)


def compare_command(args: argparse.Namespace) -> int:
    """Runs every law × escape asked for; prints and writes the table and the figure."""
    registered_names("--law", args.law, LAWS)
    registered_names("--escape", args.escape, ESCAPES)
    scenario = load(args)
    laws = args.law or [scenario.avoidance.law]
    escapes = args.escape or [scenario.escape.strategy]
    chosen = variants(laws, escapes)
    check_variants(scenario, chosen, str(args.scenario))  # every variant before any runs
    out = args.out or Path("out") / f"compare_{_plain(scenario, args)}"
    with output_folder(out, args.force, writes=("compare.txt", "compare.png")) as staging:
        results = run_variants(scenario, chosen, batch=args.batch)
        table = format_table(chosen, results)
        print(
            f"{scenario.name}: whole fleet in its slots at the goal, within {scenario.steps} steps"
        )
        print(table)
        write_atomically(staging / "compare.txt", table + "\n")
        record = study_record(
            scenario,
            command_line(getattr(args, "command_line", None)),
            str(args.scenario),
            {"variants": [v.label for v in chosen], "batch": args.batch},
        )
        write_record(staging / RUN_RECORD, record)
        options = figure_options(args, default=("png",))
        figures = [f"compare.{extension}" for extension in options["formats"]]
        for name in figures:
            write_trajectories_figure(chosen, results, staging / name, options["titles"])
    print(f"wrote {out / 'compare.txt'}")
    print(f"wrote {out / RUN_RECORD}")
    for name in figures:
        print(f"wrote {out / name}")
    return EXIT_OK


def compare_plants_command(args: argparse.Namespace) -> int:
    """Runs the scenario once per vessel model; prints the table, writes JSON and figure."""
    registered_names("--plant", args.plants, VESSEL_MODELS)
    plants = args.plants or list(VESSEL_MODELS.names())
    check_plants(args.scenario, plants, args.overrides)  # every plant before any runs
    with ExitStack() as stack:
        # Both destinations are claimed before the first run.
        json_staging = figure_staging = None
        if args.json:
            json_staging = stack.enter_context(output_files([args.json], "--json", args.force))
        if args.figure:
            figure_staging = stack.enter_context(
                output_files([args.figure], "--figure", args.force)
            )
        runs = compare_plants(args.scenario, plants, args.overrides)
        print(comparison_table(runs))
        if json_staging is not None:
            summary = json.dumps(comparison_summary(runs), indent=2) + "\n"
            write_atomically(json_staging / args.json.name, summary)
        if figure_staging is not None:
            write_comparison_figure(runs, figure_staging / args.figure.name, not args.no_titles)
    if args.json:
        print(f"wrote {args.json}")
    if args.figure:
        print(f"wrote {args.figure}")
    return EXIT_OK


def registered_names(option: str, names: list[str] | None, registry: Registry) -> None:
    """Refuses a name the registry does not hold (read now: plug-ins' entries count).

    Raises:
        InputError: Naming the option and the names it may take.
    """
    unknown = [name for name in names or [] if name not in registry]
    if unknown:
        raise InputError(option, [Problem("", registry.unknown(unknown[0]))])
    twice = [name for i, name in enumerate(names or []) if name in (names or [])[:i]]
    if twice:
        raise InputError(option, [Problem(twice[0], "is given twice")])


def _plain(scenario: Scenario, args: argparse.Namespace) -> str:
    """The scenario's name as a folder name (the default --out)."""
    return plain_name(scenario.name or args.scenario.stem, str(args.scenario))
