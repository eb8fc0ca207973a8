"""The ``usv-drake`` command line: the parser of every command, and error reporting.

Exit status: 0 done, 2 bad input (one clear line per problem on stderr, no traceback),
1 a run that diverged, a file that cannot be written or an internal error (``--debug``
shows the traceback), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM).

``--plugin MODULE`` (anywhere, repeatable) loads a plug-in before the command, after the
installed ones (:mod:`usv_drake.plugins`).
"""

import argparse
import errno
import os
import signal
import sys
import traceback

from usv_drake.cli import (
    bench,
    compare,
    diagram,
    evaluate,
    fidelity,
    plot,
    run,
    study,
    sweep,
    validate,
)
from usv_drake.cli.arguments import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_OK
from usv_drake.errors import InputError
from usv_drake.plugins import PluginError, load_plugins
from usv_drake.simulation import SimulationDivergedError
from usv_drake.stopping import Terminated, received, report_stop, stoppable

#: Exit statuses of a command stopped by SIGINT and SIGTERM (128 + the signal, as a shell
#: reports a process that died of it).
EXIT_INTERRUPTED, EXIT_TERMINATED = 128 + signal.SIGINT, 128 + signal.SIGTERM


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status.

    Every command loads (and so validates) its scenario before it builds or writes
    anything. Bad input prints one ``error: file: key: problem`` line per problem and
    returns 2; a diverged run prints its vessel, step and value and returns 1; any other
    exception is an internal error (1), with the traceback under ``--debug``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    command_line = ["usv-drake", *argv]
    # --debug and --plugin are accepted anywhere on the line (before or after the command),
    # so they work for every subcommand without each declaring them.
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    try:
        argv, plugins = _plugin_options(argv)
        # Plug-ins first: the parser's choices and every check read the registries they fill.
        load_plugins(plugins)
    except PluginError as error:
        print(f"error: --plugin: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    args = make_parser().parse_args(argv)
    args.debug = debug
    args.command_line = command_line  # what run.json records, --plugin options included
    args.plugins = plugins
    with stoppable():
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    """Runs the command's handler and turns what it raises into a status and one line."""
    try:
        code = args.handler(args)
        sys.stdout.flush()  # a full stdout (/dev/full) fails here, not at exit
    except InputError as error:
        if received() is not None:  # a check that a signal cut short says nothing true
            return _stopped(received())
        # A problem found while building (a user's port) has no source: it is the scenario's.
        source = error.source or str(getattr(args, "scenario", None) or "")
        for problem in error.problems:
            print(f"error: {problem.describe(source)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return _stopped(signal.SIGINT)
    except Terminated:
        return _stopped(signal.SIGTERM)
    except BrokenPipeError:  # e.g. `usv-drake validate x.yaml | head -1`
        _drop_stdout()
        return EXIT_OK
    except OSError as error:
        if received() is not None:
            return _stopped(received())
        if error.filename is None and error.errno in (errno.ENOSPC, errno.EIO, errno.EDQUOT):
            _drop_stdout()  # standard output itself could not be written
            print(f"error: cannot write standard output: {error.strerror}", file=sys.stderr)
            return EXIT_INTERNAL
        return _report_failure(error, args)
    except Exception as error:  # noqa: BLE001 (the last line of defence)
        # A library that caught the signal's exception may raise another in its place
        # (matplotlib drawing, Drake calling back into Python): the signal is what happened.
        if received() is not None:
            return _stopped(received())
        return _report_failure(error, args)
    if received() is not None:  # a library swallowed the signal's exception
        return _stopped(received())
    return code


def _stopped(signum: int) -> int:
    """Reports a command stopped by a signal; returns 130 (SIGINT) or 143 (SIGTERM)."""
    report_stop(signum)
    return EXIT_INTERRUPTED if signum == signal.SIGINT else EXIT_TERMINATED


def _plugin_options(argv: list[str]) -> tuple[list[str], list[str]]:
    """The command line without its ``--plugin MODULE`` options, and their modules in order.

    Raises:
        PluginError: For a ``--plugin`` without a module.
    """
    rest, plugins = [], []
    words = iter(argv)
    for word in words:
        if word == "--":  # what follows is positional, as argparse reads it
            rest += [word, *words]
            break
        if word == "--plugin":
            module = next(words, None)
            if module is None or module.startswith("-"):
                raise PluginError("needs a MODULE: a module name or a .py file")
            plugins.append(module)
        elif word.startswith("--plugin="):
            plugins.append(word.removeprefix("--plugin="))
        else:
            rest.append(word)
    return rest, plugins


def _drop_stdout() -> None:
    """Points standard output at /dev/null, so the exit's flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def make_parser() -> argparse.ArgumentParser:
    """The parser: each command module adds its own subcommands."""
    parser = argparse.ArgumentParser(
        prog="usv-drake", description="Simulate leader-follower USV fleets on Drake."
    )
    parser.add_argument(
        "--debug", action="store_true", help="show tracebacks of internal errors (anywhere)"
    )
    parser.add_argument(
        "--plugin",
        action="append",
        metavar="MODULE",
        help="load a plug-in module (a module name or a .py file) that registers laws, "
        "controllers, vessel models, ... before the command runs (repeatable, anywhere)",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    run.add_command(commands)
    plot.add_command(commands)
    diagram.add_commands(commands)
    validate.add_command(commands)
    compare.add_commands(commands)
    bench.add_command(commands)
    sweep.add_command(commands)
    fidelity.add_command(commands)
    study.add_command(commands)
    evaluate.add_command(commands)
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
