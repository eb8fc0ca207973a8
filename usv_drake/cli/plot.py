"""``usv-drake plot``: redraw a finished run's figures from its folder, without simulating."""

import argparse
from pathlib import Path

from usv_drake.cli.arguments import EXIT_OK, check_path, path_option
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.destination import output_folder
from usv_drake.outputs.figures import ALL_FORMATS, FORMATS, write_figures
from usv_drake.outputs.reload import load_result


def add_command(commands) -> None:
    """Adds ``plot`` to the command line's subcommands."""
    plot = commands.add_parser(
        "plot", help="redraw every figure of a run from its output folder (no simulation)"
    )
    plot.add_argument("folder", type=Path, help="the output folder of a usv-drake run")
    plot.add_argument(
        "--out", type=path_option, help="where the figures go (default FOLDER/figures)"
    )
    plot.add_argument(
        "--force", action="store_true", help="replace the figures an earlier plot wrote in --out"
    )
    add_figure_arguments(plot)
    plot.set_defaults(handler=plot_command)


def add_figure_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds ``--format`` (repeatable) and ``--no-titles``."""
    parser.add_argument(
        "--format",
        dest="formats",
        action="append",
        choices=ALL_FORMATS,
        help="image format of the figures (repeatable; default png and svg, compare: png)",
    )
    parser.add_argument(
        "--no-titles", action="store_true", help="figures without titles (for your own captions)"
    )


def figure_options(args: argparse.Namespace, default: tuple[str, ...] = FORMATS) -> dict:
    """The keyword arguments of :func:`write_figures` that the figure arguments give.

    ``default``: the formats when ``--format`` is not given.
    """
    formats = tuple(dict.fromkeys(args.formats)) if args.formats else default
    return {"formats": formats, "titles": not args.no_titles}


def plot_command(args: argparse.Namespace) -> int:
    """Reads the run back (``load_result``) and draws its figures into ``--out``."""
    check_path("--out", args.out)
    if not args.folder.is_dir():
        raise InputError(str(args.folder), [Problem("", "is not a folder")])
    result = load_result(args.folder)
    out = args.out or args.folder / "figures"
    with output_folder(out, args.force) as staging:
        written = write_figures(result, staging, **figure_options(args))
        names = [path.relative_to(staging) for path in written]
    for name in names:
        print(f"wrote {out / name}")
    return EXIT_OK
