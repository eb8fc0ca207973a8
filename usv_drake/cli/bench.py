"""``usv-drake bench speed`` and ``bench avoidance``: benchmarks that print figures."""

import argparse
from pathlib import Path

from usv_drake.cli.arguments import EXIT_OK, check_at_least, check_steps, shipped_scenario
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.files import write_atomically
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.schema import MAX_VESSELS
from usv_drake.studies.avoidance_bench import (
    rows_csv,
    run_benchmark,
    summarize_rows,
    summary_markdown,
)
from usv_drake.studies.speed_bench import speed_report, speed_table
from usv_drake.studies.sweep import MAX_RUNS


def add_command(commands) -> None:
    """Adds ``bench`` and its benchmarks to the command line's subcommands."""
    bench = commands.add_parser("bench", help="benchmarks that print figures")
    benches = bench.add_subparsers(dest="bench", required=True)

    speed = benches.add_parser("speed", help="wall time per 1000 steps")
    speed.add_argument("scenario", nargs="?", type=Path, default=None)
    speed.add_argument("--steps", type=int, default=1000)
    speed.add_argument(
        "--repeats", type=int, default=None, help="timed runs (default 7; 3 for the table)"
    )
    speed.add_argument(
        "--sizes",
        default="6,50,200,1000",
        help="fleet sizes of the table (without SCENARIO), comma-separated",
    )
    speed.add_argument(
        "--per-vessel-max",
        type=int,
        default=200,
        help="largest fleet timed in per-vessel mode too (it costs ~60 µs per vessel-step)",
    )
    speed.set_defaults(handler=speed_command)

    avoidance = benches.add_parser(
        "avoidance", help="every law × escape on seeded random obstacle fields"
    )
    avoidance.add_argument("--runs", type=int, default=200, help="number of random fields")
    avoidance.add_argument("--seed", type=int, default=0, help="seed of the first field")
    avoidance.add_argument(
        "--base", type=Path, default=None, help="fleet and gains (default scenarios/paper.yaml)"
    )
    avoidance.add_argument("--workers", type=int, default=None, help="worker processes")
    avoidance.add_argument(
        "--out", type=Path, default=Path("out/bench_avoidance"), help="CSV and Markdown folder"
    )
    avoidance.set_defaults(handler=avoidance_command)


def speed_command(args: argparse.Namespace) -> int:
    """One scenario's figures, or (without SCENARIO) the scaling table of both fleet modes."""
    check_steps("--steps", args.steps)
    if args.scenario is None:
        return _speed_table(args)
    repeats = 7 if args.repeats is None else args.repeats
    check_at_least("--repeats", repeats)
    scenario = load_scenario(args.scenario)
    print(speed_report(scenario, steps=args.steps, repeats=repeats))
    return EXIT_OK


def _speed_table(args: argparse.Namespace) -> int:
    try:
        sizes = [int(n) for n in args.sizes.split(",") if n.strip()]
    except ValueError:
        raise InputError("--sizes", [Problem(args.sizes, "must be whole numbers")]) from None
    if not sizes or min(sizes) < 2:
        raise InputError("--sizes", [Problem(args.sizes, "must be fleet sizes ≥ 2")])
    if max(sizes) > MAX_VESSELS:
        raise InputError(
            "--sizes",
            [
                Problem(
                    args.sizes,
                    f"a fleet has at most {MAX_VESSELS} vessels (a bound on work; raise "
                    "MAX_VESSELS in usv_drake/scenario/schema.py if you mean it)",
                )
            ],
        )
    repeats = 3 if args.repeats is None else args.repeats
    if args.steps < 1 or repeats < 1:
        raise InputError("--steps", [Problem("", "--steps and --repeats must be ≥ 1")])
    print(speed_table(sizes, steps=args.steps, repeats=repeats, per_vessel_max=args.per_vessel_max))
    return EXIT_OK


def avoidance_command(args: argparse.Namespace) -> int:
    """Every law × escape on ``--runs`` seeded fields; prints the summary, writes CSV too."""
    raise_it = "a bound on work; raise MAX_RUNS in usv_drake/studies/sweep.py if you mean it"
    check_at_least("--runs", args.runs, 1, MAX_RUNS, raise_it)
    check_at_least("--seed", args.seed, 0)
    check_at_least("--workers", args.workers)
    base = load_scenario(args.base or shipped_scenario("paper.yaml"))
    rows = run_benchmark(base, args.runs, args.seed, args.workers)
    markdown = summary_markdown(summarize_rows(rows), args.runs, args.seed)
    print(markdown, end="")
    write_atomically(args.out / "runs.csv", rows_csv(rows))
    write_atomically(args.out / "summary.md", markdown)
    print(f"wrote {args.out / 'runs.csv'}")
    print(f"wrote {args.out / 'summary.md'}")
    return EXIT_OK
