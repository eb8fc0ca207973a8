"""``usv-drake evaluate colregs RUN_DIR``: score a finished run against the rules of the road."""

import argparse
import json
import math
from pathlib import Path

from usv_drake.analysis.colregs_params import EvaluatorParams
from usv_drake.analysis.colregs_run import evaluate_run, evaluation_text, read_run
from usv_drake.cli.arguments import EXIT_OK
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.destination import output_files


def add_command(commands) -> None:
    """Adds ``evaluate`` and its evaluators to the command line's subcommands."""
    evaluate = commands.add_parser("evaluate", help="score a finished run")
    evaluators = evaluate.add_subparsers(dest="evaluator", required=True)
    colregs = evaluators.add_parser(
        "colregs",
        help="COLREGs per vessel and target: CPA, encounter type, give-way, stand-on, score",
    )
    colregs.add_argument("run_dir", type=Path, help="a run's output folder (usv-drake run)")
    colregs.add_argument(
        "--scale",
        type=float,
        default=None,
        help="length scale of the encounter (default: the run's targets.json, or 1)",
    )
    colregs.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder for colregs.json and colregs.txt (default RUN_DIR)",
    )
    colregs.add_argument("--force", action="store_true", help="replace an earlier evaluation")
    colregs.set_defaults(handler=colregs_command)


def colregs_command(args: argparse.Namespace) -> int:
    """Evaluates the run, prints the table and writes it as JSON and text."""
    folder = args.run_dir
    if not folder.is_dir():
        raise InputError(str(folder), [Problem("", "is not a folder (give a run's output folder)")])
    params = None
    if args.scale is not None:
        if not (args.scale > 0.0 and math.isfinite(args.scale)):
            raise InputError("--scale", [Problem("", f"must be positive, got {args.scale}")])
        params = EvaluatorParams().scaled(args.scale)
    _, _, targets, _ = read_run(folder)
    if not targets:
        raise InputError(
            str(folder), [Problem("", "has no targets.csv: the run had no target ships")]
        )
    evaluation = evaluate_run(folder, params)
    text = evaluation_text(evaluation, f"COLREGs evaluation of {folder}")
    out = args.out or folder
    paths = [out / "colregs.json", out / "colregs.txt"]
    with output_files(paths, "--out", args.force) as staging:
        document = json.dumps(evaluation.as_dict(), indent=2) + "\n"
        (staging / "colregs.json").write_text(document, encoding="utf-8")
        (staging / "colregs.txt").write_text(text, encoding="utf-8")
    print(text, end="")
    for path in paths:
        print(f"wrote {path}")
    return EXIT_OK
