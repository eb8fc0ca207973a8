"""The ``usv-drake`` command line: the parser of every command, and error reporting.

Exit status: 0 done, 2 bad input (one clear line per problem on stderr, no traceback),
1 internal error (``--debug`` shows the traceback).
"""

import argparse
import sys
import traceback

from usv_drake.cli import bench, compare, diagram, fidelity, run, sweep, validate
from usv_drake.cli.arguments import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_OK
from usv_drake.errors import InputError
from usv_drake.simulation import SimulationDivergedError


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status.

    Every command loads (and so validates) its scenario before it builds or writes
    anything. Bad input prints one ``error: file: key: problem`` line per problem and
    returns 2; a diverged run prints its vessel, step and value and returns 1; any other
    exception is an internal error (1), with the traceback under ``--debug``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    # --debug is accepted anywhere on the line (before or after the command), so it works
    # for every subcommand without each declaring it.
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    args = make_parser().parse_args(argv)
    args.debug = debug
    try:
        return args.handler(args)
    except InputError as error:
        for problem in error.problems:
            print(f"error: {problem.describe(error.source)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted; no half-written files were left", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `usv-drake validate x.yaml | head -1`
        return EXIT_OK
    except Exception as error:  # noqa: BLE001 (the last line of defence)
        return _report_failure(error, args)


def make_parser() -> argparse.ArgumentParser:
    """The parser: each command module adds its own subcommands."""
    parser = argparse.ArgumentParser(
        prog="usv-drake", description="Simulate leader-follower USV fleets on Drake."
    )
    parser.add_argument(
        "--debug", action="store_true", help="show tracebacks of internal errors (anywhere)"
    )
    commands = parser.add_subparsers(dest="command", required=True)
    run.add_command(commands)
    diagram.add_commands(commands)
    validate.add_command(commands)
    compare.add_commands(commands)
    bench.add_command(commands)
    sweep.add_command(commands)
    fidelity.add_command(commands)
    return parser


def _report_failure(error: Exception, args: argparse.Namespace) -> int:
    """Prints a run failure (diverged, cannot write, internal error) and returns 1."""
    if args.debug:
        traceback.print_exc()
    source = getattr(args, "scenario", None)
    where = f"{source}: " if source else ""
    if isinstance(error, SimulationDivergedError):
        print(f"error: {where}{error}", file=sys.stderr)
    elif isinstance(error, OSError) and error.filename:
        print(f"error: cannot write {error.filename}: {error.strerror}", file=sys.stderr)
    else:
        print(f"internal error: {type(error).__name__}: {error}", file=sys.stderr)
        if not args.debug:
            print("(run again with --debug for the traceback)", file=sys.stderr)
    return EXIT_INTERNAL
