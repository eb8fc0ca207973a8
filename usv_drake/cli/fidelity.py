"""``usv-drake fidelity otter``: the Otter model beside Fossen's, on his reference manoeuvres."""

import argparse
import dataclasses

from usv_drake.cli.arguments import bound_reason, check_at_least, check_path, path_option
from usv_drake.model.otter_dynamics import OtterParams, otter_model
from usv_drake.scenario.schema import MAX_SUBSTEPS
from usv_drake.studies.fidelity import compare_with_fossen, comparison_table, load_manoeuvres


def add_command(commands) -> None:
    """Adds ``fidelity`` and its ``otter`` subcommand to the command line's subparsers."""
    fidelity = commands.add_parser("fidelity", help="compare a model with its source's output")
    models = fidelity.add_subparsers(dest="model", required=True)
    otter = models.add_parser(
        "otter", help="the 3-DOF Otter against Fossen's 6-DOF otter.py, side by side"
    )
    otter.add_argument(
        "--reference",
        type=path_option,
        help="Fossen's manoeuvres as CSV (default: the copy shipped with usv_drake)",
    )
    otter.add_argument(
        "--substeps", type=int, default=2, help="RK4 steps per 0.1 s, as otter.substeps"
    )
    otter.add_argument(
        "--bare",
        action="store_true",
        help="the bare 3-DOF reduction, without the quasi-static trim and heel",
    )
    otter.set_defaults(handler=_otter)


def _otter(args: argparse.Namespace) -> int:
    check_at_least(
        "--substeps",
        args.substeps,
        1,
        MAX_SUBSTEPS,
        bound_reason("MAX_SUBSTEPS", "scenario/schema.py"),
    )
    check_path("--reference", args.reference)
    manoeuvres = load_manoeuvres(args.reference)
    params = dataclasses.replace(OtterParams(), quasi_static_attitude=not args.bare)
    print(comparison_table(compare_with_fossen(otter_model(params), manoeuvres, args.substeps)))
    print(
        "\nSteady figures over the last 60 s; yaw rate clockwise positive (Fossen's NED); "
        "path gap: the largest distance between the two paths."
    )
    return 0
