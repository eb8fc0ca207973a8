"""The ``usv-drake`` command line.

Exit status: 0 done, 2 bad input (one clear line per problem on stderr, no traceback),
1 internal error (``--debug`` shows the traceback).
"""

import argparse
import sys
import traceback
from pathlib import Path

from usv_drake.errors import InputError, Problem
from usv_drake.scenario import Scenario, load_scenario

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status."""
    parser = _make_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except InputError as error:
        for problem in error.problems:
            print(f"error: {problem.describe(error.source)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # noqa: BLE001 (the last line of defence)
        if args.debug:
            traceback.print_exc()
        print(f"internal error: {type(error).__name__}: {error}", file=sys.stderr)
        if not args.debug:
            print("(run again with --debug for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


def _make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="usv-drake", description="Simulate leader-follower USV fleets on Drake."
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    commands = parser.add_subparsers(dest="command", required=True)

    run = commands.add_parser("run", help="simulate a scenario and write its results")
    _add_scenario_arguments(run)
    run.add_argument("--out", type=Path, help="output folder (default out/<scenario name>)")
    run.add_argument("--steps", type=int, help="control steps at most (default: the scenario's)")
    run.add_argument("--force", action="store_true", help="replace an existing output folder")
    run.set_defaults(handler=_run)

    diagram = commands.add_parser("diagram", help="export the scenario's diagram graph")
    _add_scenario_arguments(diagram)
    diagram.add_argument("--out", type=Path, help="the .dot file (default <name>.dot)")
    diagram.add_argument("--depth", type=int, default=1, help="nesting depth to expand")
    diagram.set_defaults(handler=_diagram)

    diagrams = commands.add_parser(
        "diagrams", help="regenerate the graphs of every shipped scenario (diagrams/)"
    )
    diagrams.add_argument("--scenarios", type=Path, default=Path("scenarios"))
    diagrams.add_argument("--out", type=Path, default=Path("diagrams"))
    diagrams.set_defaults(handler=_diagrams)

    validate = commands.add_parser("validate", help="check a scenario and summarise it")
    _add_scenario_arguments(validate)
    validate.set_defaults(handler=_validate)

    bench = commands.add_parser("bench", help="benchmarks that print figures")
    benches = bench.add_subparsers(dest="bench", required=True)
    speed = benches.add_parser("speed", help="wall time per 1000 steps")
    speed.add_argument("scenario", nargs="?", type=Path, default=None)
    speed.add_argument("--steps", type=int, default=1000)
    speed.add_argument(
        "--repeats", type=int, default=None, help="timed runs (default 7; 3 for the table)"
    )
    speed.set_defaults(handler=_bench_speed)
    _add_bench_speed_table_arguments(speed)
    _add_sweep_command(commands)
    return parser


def _add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, help="scenario YAML file")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override a scenario value, e.g. --set gains.consensus=0.8 (repeatable)",
    )


def _load(args: argparse.Namespace) -> Scenario:
    return load_scenario(args.scenario, overrides=args.overrides)


def _prepare_output(folder: Path, force: bool) -> None:
    """Refuses to write into a non-empty folder unless ``--force`` says so."""
    if folder.exists() and not folder.is_dir():
        raise InputError("--out", [Problem(str(folder), "exists and is not a folder")])
    if folder.exists() and any(folder.iterdir()) and not force:
        raise InputError(
            "--out", [Problem(str(folder), "already has files; use --force to replace them")]
        )
    folder.mkdir(parents=True, exist_ok=True)


def _run(args: argparse.Namespace) -> int:
    from usv_drake.export import write_diagram, write_metrics, write_trajectory
    from usv_drake.fleet import build_fleet
    from usv_drake.simulation import simulate

    scenario = _load(args)
    if args.steps is not None and args.steps < 1:
        raise InputError("--steps", [Problem("", f"must be at least 1, got {args.steps}")])
    out = args.out or Path("out") / (scenario.name or args.scenario.stem)
    _prepare_output(out, args.force)
    fleet = build_fleet(scenario)
    result = simulate(scenario, steps=args.steps, fleet=fleet)
    written = [out / "trajectory.csv", out / "metrics.json", out / "diagram.dot"]
    write_trajectory(result, written[0])
    write_metrics(result, written[1])
    why_not_svg = write_diagram(fleet.diagram, written[2])
    if why_not_svg is None:
        written.append(out / "diagram.svg")
    else:
        print(f"note: no diagram.svg: {why_not_svg}", file=sys.stderr)
    print(_run_summary(result))
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK


def _run_summary(result) -> str:
    m = result.metrics
    if m["arrived"]:
        arrival = f"arrived after {m['arrival_step']} steps ({m['arrival_time']:.1f} s)"
    else:
        arrival = f"did not arrive within {m['steps']} steps"
    worst = max(m["final_formation_error"].values(), default=0.0)
    return (
        f"{result.scenario.name}: {arrival}; leader at "
        f"({m['final_leader_position'][0]:.3f}, {m['final_leader_position'][1]:.3f}); "
        f"worst final formation error {worst:.4f} m"
    )


def _diagram(args: argparse.Namespace) -> int:
    from usv_drake.export import write_diagram
    from usv_drake.fleet import build_fleet

    scenario = _load(args)
    if args.depth < 1:
        raise InputError("--depth", [Problem("", f"must be at least 1, got {args.depth}")])
    out = args.out or Path(f"{scenario.name or args.scenario.stem}.dot")
    why_not_svg = write_diagram(build_fleet(scenario).diagram, out, args.depth)
    print(f"wrote {out}")
    if why_not_svg is None:
        print(f"wrote {out.with_suffix('.svg')}")
    else:
        print(f"note: no SVG: {why_not_svg}", file=sys.stderr)
    return EXIT_OK


def _diagrams(args: argparse.Namespace) -> int:
    from usv_drake.export import diagram_dot, write_atomically
    from usv_drake.fleet import build_fleet

    for path in sorted(args.scenarios.glob("*.yaml")):
        out = args.out / f"{path.stem}.dot"
        write_atomically(out, diagram_dot(build_fleet(load_scenario(path)).diagram))
        print(f"wrote {out}")
    return EXIT_OK


def _validate(args: argparse.Namespace) -> int:
    scenario = _load(args)
    print(describe(scenario, str(args.scenario)))
    return EXIT_OK


def describe(scenario: Scenario, source: str) -> str:
    """A one-paragraph summary of a valid scenario."""
    topology = scenario.topology
    names = scenario.names
    edges = len(topology.edges())
    comm = scenario.communication
    link_range = "unlimited" if comm.range is None else f"{comm.range:g} m"
    return (
        f"{source}: valid. Scenario {scenario.name or '(unnamed)'}: {len(names)} vessels led by "
        f"{names[topology.leader]}, {edges} communication links (delay {comm.delay_steps} "
        f"step, range {link_range}), goal ({scenario.goal[0]:g}, {scenario.goal[1]:g}) within "
        f"{scenario.goal_tolerance:g} m, {len(scenario.obstacles)} obstacles, "
        f"{scenario.avoidance.law} repulsion, escape {scenario.escape.strategy}, "
        f"{scenario.steps} steps of {scenario.time_step:g} s"
        f"{' (stops at the goal)' if scenario.stop_at_goal else ''}, seed {scenario.seed}."
    )


def _bench_speed(args: argparse.Namespace) -> int:
    from usv_drake.bench import speed_report

    if args.scenario is None:
        return _bench_speed_table(args)
    repeats = 7 if args.repeats is None else args.repeats
    print(speed_report(load_scenario(args.scenario), steps=args.steps, repeats=repeats))
    return EXIT_OK


# --- Issue 5: the scaling table of `bench speed`, and `sweep`. ---


def _add_bench_speed_table_arguments(speed: argparse.ArgumentParser) -> None:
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


def _bench_speed_table(args: argparse.Namespace) -> int:
    from usv_drake.bench import speed_table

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


def _add_sweep_command(commands) -> None:
    sweep = commands.add_parser(
        "sweep", help="run a parameter sweep, one CSV row of metrics per run"
    )
    sweep.add_argument("sweep", type=Path, help="sweep YAML file (base scenario + what to vary)")
    sweep.add_argument("--out", type=Path, help="the CSV (default out/<sweep name>.csv)")
    sweep.add_argument(
        "--workers", type=int, default=None, help="worker processes (default: the cores)"
    )
    sweep.add_argument(
        "--runs-per-worker",
        type=int,
        default=20,
        help="a local worker process is replaced after this many runs",
    )
    sweep.add_argument("--executor", choices=("process", "dask"), default="process")
    sweep.add_argument("--address", help="Dask scheduler address (default: a local cluster)")
    sweep.add_argument(
        "--force", action="store_true", help="discard an existing CSV and start over"
    )
    sweep.add_argument(
        "--retry-failed", action="store_true", help="run again the runs recorded as failed"
    )
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(handler=_sweep)


def _sweep(args: argparse.Namespace) -> int:
    from usv_drake.sweep import ProgressBar, load_sweep, run_sweep

    sweep = load_sweep(args.sweep)
    for name, value in (("--workers", args.workers), ("--runs-per-worker", args.runs_per_worker)):
        if value is not None and value < 1:
            raise InputError(name, [Problem("", f"must be at least 1, got {value}")])
    out = args.out or Path("out") / f"{args.sweep.stem}.csv"
    if args.force:
        out.unlink(missing_ok=True)
    show = not args.no_progress and sys.stderr.isatty()
    summary = run_sweep(
        sweep,
        out,
        executor=args.executor,
        workers=args.workers,
        runs_per_worker=args.runs_per_worker,
        address=args.address,
        retry_failed=args.retry_failed,
        progress=ProgressBar() if show else None,
    )
    print(
        f"{args.sweep}: {summary.total} runs ({summary.skipped} already done, {summary.done} "
        f"run now in {summary.seconds:.1f} s), {summary.failed} failed; wrote {out}"
    )
    return EXIT_OK


def _shipped_scenario(name: str) -> Path:
    """A scenario shipped in the repository's ``scenarios/`` folder."""
    for folder in (Path.cwd() / "scenarios", Path(__file__).resolve().parent.parent / "scenarios"):
        if (folder / name).is_file():
            return folder / name
    raise InputError(name, [Problem("", "is not in ./scenarios; pass a scenario file")])


if __name__ == "__main__":
    sys.exit(main())
