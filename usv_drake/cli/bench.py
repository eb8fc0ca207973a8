"""``usv-drake bench speed`` and ``bench avoidance``: benchmarks that print figures."""

import argparse
from collections.abc import Sequence
from pathlib import Path

from usv_drake.analysis.plots import figure_trajectories
from usv_drake.cli.arguments import EXIT_OK, check_at_least, shipped_scenario
from usv_drake.errors import InputError, Problem
from usv_drake.model import ESCAPES, LAWS
from usv_drake.model.benchmark_fields import FAMILIES
from usv_drake.outputs.figures import save_figure
from usv_drake.outputs.files import write_atomically
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.variants import scenario_with_field
from usv_drake.studies.avoidance_bench import (
    combinations,
    failing_runs,
    figure_success_table,
    rerun,
    rows_csv,
    run_benchmark,
    summarize_rows,
    summary_markdown,
)
from usv_drake.studies.speed_bench import speed_report, speed_table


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
        "avoidance",
        help="every method × escape × filter on seeded fields of each family",
    )
    avoidance.add_argument("--runs", type=int, default=100, help="fields per family")
    avoidance.add_argument("--seed", type=int, default=0, help="seed of the first field")
    avoidance.add_argument(
        "--family",
        action="append",
        default=None,
        help=f"a family to run ({', '.join(FAMILIES)}); repeat or comma-separate (default all)",
    )
    avoidance.add_argument(
        "--laws", default=None, help="methods to run, comma-separated (default every law)"
    )
    avoidance.add_argument(
        "--escapes", default=None, help="escapes to run, comma-separated (default every one)"
    )
    avoidance.add_argument(
        "--base", type=Path, default=None, help="fleet and gains (default scenarios/paper.yaml)"
    )
    avoidance.add_argument("--workers", type=int, default=None, help="worker processes")
    avoidance.add_argument(
        "--failures",
        type=int,
        default=1,
        help="per family, draw this many failing runs' trajectories (0: none)",
    )
    avoidance.add_argument(
        "--out",
        type=Path,
        default=Path("out/bench_avoidance"),
        help="folder of runs.csv, summary.md, success.png and the failures' figures",
    )
    avoidance.set_defaults(handler=avoidance_command)


def speed_command(args: argparse.Namespace) -> int:
    """One scenario's figures, or (without SCENARIO) the scaling table of both fleet modes."""
    if args.scenario is None:
        return _speed_table(args)
    scenario = load_scenario(args.scenario)
    repeats = 7 if args.repeats is None else args.repeats
    check_at_least("--steps", args.steps)
    check_at_least("--repeats", repeats)
    print(speed_report(scenario, steps=args.steps, repeats=repeats))
    return EXIT_OK


def _speed_table(args: argparse.Namespace) -> int:
    try:
        sizes = [int(n) for n in args.sizes.split(",") if n.strip()]
    except ValueError:
        raise InputError("--sizes", [Problem(args.sizes, "must be whole numbers")]) from None
    if not sizes or min(sizes) < 2:
        raise InputError("--sizes", [Problem(args.sizes, "must be fleet sizes ≥ 2")])
    repeats = 3 if args.repeats is None else args.repeats
    if args.steps < 1 or repeats < 1:
        raise InputError("--steps", [Problem("", "--steps and --repeats must be ≥ 1")])
    print(speed_table(sizes, steps=args.steps, repeats=repeats, per_vessel_max=args.per_vessel_max))
    return EXIT_OK


def _names(option: str, text: str | None, known: Sequence[str]) -> list[str] | None:
    """A comma-separated list of known names (``None`` when the option is not given)."""
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in known]
    if not names or unknown:
        raise InputError(
            option,
            [Problem(text, f"must name some of {', '.join(known)}; unknown: {', '.join(unknown)}")],
        )
    return names


def avoidance_command(args: argparse.Namespace) -> int:
    """Every combination on ``--runs`` fields of each family; prints the summary, writes files."""
    check_at_least("--runs", args.runs)
    check_at_least("--workers", args.workers)
    if args.failures < 0:
        raise InputError("--failures", [Problem(str(args.failures), "must be 0 or more")])
    families = _names("--family", ",".join(args.family), list(FAMILIES)) if args.family else None
    chosen = combinations(
        _names("--laws", args.laws, list(LAWS)), _names("--escapes", args.escapes, list(ESCAPES))
    )
    base = load_scenario(args.base or shipped_scenario("paper.yaml"))
    families = families or list(FAMILIES)
    try:
        for family in families:  # a family the fleet cannot be given says so before any run
            scenario_with_field(base, args.seed, family)
    except ValueError as error:
        raise InputError("--family", [Problem(family, str(error))]) from None
    rows = run_benchmark(base, args.runs, args.seed, families, chosen, args.workers)
    summary = summarize_rows(rows, base.hull_radius)
    markdown = summary_markdown(summary, args.runs, args.seed)
    print(markdown, end="")
    written = [args.out / "runs.csv", args.out / "summary.md", args.out / "success.png"]
    write_atomically(written[0], rows_csv(rows))
    write_atomically(written[1], markdown)
    save_figure(figure_success_table(summary), written[2])
    for row in failing_runs(rows, args.failures):
        result = rerun(base, row)
        path = args.out / "failures" / f"{result.scenario.name}_{row['law']}_{row['escape']}.png"
        save_figure(figure_trajectories(result), path)
        written.append(path)
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK
