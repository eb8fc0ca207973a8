"""``usv-drake sweep``: a parameter sweep, one CSV row of metrics per run."""

import argparse
import re
import sys
from contextlib import ExitStack
from pathlib import Path

from usv_drake.cli.arguments import (
    EXIT_INTERNAL,
    EXIT_OK,
    check_at_least,
    check_path,
    check_workers,
    path_option,
)
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.destination import appended_file, staged_replacement
from usv_drake.progress import ProgressBar
from usv_drake.studies.sweep import is_sweep_csv, load_sweep, progress_callback, run_sweep


def add_command(commands) -> None:
    """Adds ``sweep`` to the command line's subcommands."""
    sweep = commands.add_parser(
        "sweep", help="run a parameter sweep, one CSV row of metrics per run"
    )
    sweep.add_argument("sweep", type=Path, help="sweep YAML file (base scenario + what to vary)")
    sweep.add_argument("--out", type=path_option, help="the CSV (default out/<sweep name>.csv)")
    sweep.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: the cores)"
    )
    sweep.add_argument(
        "--runs-per-worker",
        type=int,
        default=20,
        help="a local worker process is replaced after this many runs (a batch counts as one)",
    )
    sweep.add_argument("--executor", choices=("process", "dask"), default="process")
    sweep.add_argument("--address", help="Dask scheduler address (default: a local cluster)")
    sweep.add_argument(
        "--force",
        action="store_true",
        help="discard an existing sweep CSV and start over (never another file)",
    )
    sweep.add_argument(
        "--retry-failed", action="store_true", help="run again the runs recorded as failed"
    )
    sweep.add_argument(
        "--no-batch",
        action="store_true",
        help="run every run alone (by default runs that can share a batch run side by side; "
        "the rows are the same)",
    )
    sweep.add_argument(
        "--columns",
        metavar="NAME,NAME",
        help="the metric columns of the CSV, comma-separated (default: the sweep file's "
        "columns, or the standard ones); any registered column or metric: see docs/scale.md",
    )
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(handler=sweep_command)


def sweep_command(args: argparse.Namespace) -> int:
    """Runs what the CSV does not hold yet and prints what was done."""
    check_path("--out", args.out)
    check_workers(args.workers)
    check_at_least("--runs-per-worker", args.runs_per_worker)
    _check_address(args.executor, args.address)
    chosen = None if args.columns is None else [n.strip() for n in args.columns.split(",")]
    sweep = load_sweep(args.sweep, chosen)
    out = args.out or Path("out") / f"{args.sweep.stem}.csv"
    with appended_file(out) as (path, existed), ExitStack() as stack:
        if existed and path.samefile(args.sweep):
            raise InputError("--out", [Problem(str(out), "is the sweep file itself")])
        target = path
        if existed and args.force:
            if not is_sweep_csv(path, sweep.metric_columns):
                raise InputError(
                    "--out",
                    [Problem(str(out), "is not a sweep CSV; --force replaces only those")],
                )
            # The previous CSV stays whole until the new one is complete.
            target = stack.enter_context(staged_replacement(path))
        show = not args.no_progress and sys.stderr.isatty()
        bar = ProgressBar(len(sweep.runs), label="runs", delay=0.0) if show else None
        summary = run_sweep(
            sweep,
            target,
            executor=args.executor,
            workers=args.workers,
            runs_per_worker=args.runs_per_worker,
            address=args.address,
            retry_failed=args.retry_failed,
            batch=not args.no_batch,
            progress=progress_callback(bar) if bar else None,
        )
    print(
        f"{args.sweep}: {summary.total} runs ({summary.skipped} already done, {summary.done} "
        f"run now in {summary.seconds:.1f} s), {summary.failed} failed; wrote {out}"
    )
    if summary.failed:
        print(
            f"error: {args.sweep}: {summary.failed} of {summary.total} runs failed (their rows "
            f"in {out} say why; --retry-failed runs them again)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    return EXIT_OK


def _check_address(executor: str, address: str | None) -> None:
    """``--address`` is a Dask scheduler's, ``[tcp://]host:port``, and only with dask.

    Raises:
        InputError: Naming ``--address``.
    """
    if address is None:
        return
    if executor != "dask":
        raise InputError(
            "--address", [Problem(address, "is a Dask scheduler's; it needs --executor dask")]
        )
    match = _ADDRESS.fullmatch(address)
    if match is None or not 0 < int(match.group("port")) < 65536:
        raise InputError(
            "--address",
            [Problem(address, "must be a scheduler address [tcp://|tls://]host:port")],
        )


#: A Dask scheduler's address: an optional protocol, a host name or address, a port.
_ADDRESS = re.compile(
    r"(?:(?:tcp|tls)://)?(?:[A-Za-z0-9](?:[A-Za-z0-9.-]{0,252})|\[[0-9A-Fa-f:.]+\])"
    r":(?P<port>[0-9]{1,5})"
)
