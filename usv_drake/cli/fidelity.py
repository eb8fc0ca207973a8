"""``usv-drake fidelity otter``: the Otter model beside Fossen's, on his reference manoeuvres."""

import argparse
import dataclasses
from pathlib import Path

from usv_drake.errors import InputError, Problem
from usv_drake.model.otter_dynamics import OtterParams, otter_model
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
        type=Path,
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
    if args.substeps < 1:
        raise InputError("--substeps", [Problem("", f"must be at least 1, got {args.substeps}")])
    manoeuvres = load_manoeuvres(args.reference)
    params = dataclasses.replace(OtterParams(), quasi_static_attitude=not args.bare)
    print(comparison_table(compare_with_fossen(otter_model(params), manoeuvres, args.substeps)))
    print(
        "\nSteady figures over the last 60 s; yaw rate clockwise positive (Fossen's NED); "
        "path gap: the largest distance between the two paths."
    )
    return 0
