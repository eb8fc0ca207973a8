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
    speed.add_argument("--repeats", type=int, default=7)
    speed.set_defaults(handler=_bench_speed)
    _add_avoidance_commands(commands, benches)
    return parser


def _add_avoidance_commands(commands, benches) -> None:
    """``compare`` and ``bench avoidance`` (the avoidance laws and escapes)."""
    from usv_drake.scenario import AVOIDANCE_LAWS, ESCAPE_STRATEGIES

    compare = commands.add_parser(
        "compare", help="run a scenario under several laws/escapes and compare them"
    )
    _add_scenario_arguments(compare)
    compare.add_argument(
        "--law", action="append", choices=AVOIDANCE_LAWS, help="a repulsion law (repeatable)"
    )
    compare.add_argument(
        "--escape",
        action="append",
        choices=ESCAPE_STRATEGIES,
        help="an escape strategy (repeatable; default: the scenario's)",
    )
    compare.add_argument("--out", type=Path, help="output folder (default out/compare_<name>)")
    compare.set_defaults(handler=_compare)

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
    avoidance.set_defaults(handler=_bench_avoidance)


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

    path = args.scenario or _shipped_scenario("paper_reference.yaml")
    print(speed_report(load_scenario(path), steps=args.steps, repeats=args.repeats))
    return EXIT_OK


def _compare(args: argparse.Namespace) -> int:
    from usv_drake.compare import (
        format_table,
        run_variants,
        summary_row,
        variants,
        write_trajectories_figure,
    )
    from usv_drake.export import write_atomically

    scenario = _load(args)
    laws = args.law or [scenario.avoidance.law]
    escapes = args.escape or [scenario.escape.strategy]
    chosen = variants(laws, escapes)
    results = run_variants(scenario, chosen)
    table = format_table([summary_row(v, r) for v, r in zip(chosen, results, strict=True)])
    print(f"{scenario.name}: whole fleet in its slots at the goal, within {scenario.steps} steps")
    print(table)
    out = args.out or Path("out") / f"compare_{scenario.name or args.scenario.stem}"
    out.mkdir(parents=True, exist_ok=True)
    write_atomically(out / "compare.txt", table + "\n")
    write_trajectories_figure(chosen, results, out / "compare.png")
    print(f"wrote {out / 'compare.txt'}")
    print(f"wrote {out / 'compare.png'}")
    return EXIT_OK


def _bench_avoidance(args: argparse.Namespace) -> int:
    from usv_drake.avoidance_bench import rows_csv, run_benchmark, summarize_rows, summary_markdown
    from usv_drake.export import write_atomically

    if args.runs < 1:
        raise InputError("--runs", [Problem("", f"must be at least 1, got {args.runs}")])
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers", [Problem("", f"must be at least 1, got {args.workers}")])
    base = load_scenario(args.base or _shipped_scenario("paper.yaml"))
    rows = run_benchmark(base, args.runs, args.seed, args.workers)
    markdown = summary_markdown(summarize_rows(rows), args.runs, args.seed)
    print(markdown, end="")
    write_atomically(args.out / "runs.csv", rows_csv(rows))
    write_atomically(args.out / "summary.md", markdown)
    print(f"wrote {args.out / 'runs.csv'}")
    print(f"wrote {args.out / 'summary.md'}")
    return EXIT_OK


def _shipped_scenario(name: str) -> Path:
    """A scenario shipped in the repository's ``scenarios/`` folder."""
    for folder in (Path.cwd() / "scenarios", Path(__file__).resolve().parent.parent / "scenarios"):
        if (folder / name).is_file():
            return folder / name
    raise InputError(name, [Problem("", "is not in ./scenarios; pass a scenario file")])


if __name__ == "__main__":
    sys.exit(main())
