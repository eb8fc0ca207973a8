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
    parser = _make_parser()
    args = parser.parse_args(argv)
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


def _report_failure(error: Exception, args: argparse.Namespace) -> int:
    """Prints a run failure (diverged, cannot write, internal error) and returns 1."""
    from usv_drake.simulation import SimulationDivergedError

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


def _make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="usv-drake", description="Simulate leader-follower USV fleets on Drake."
    )
    parser.add_argument(
        "--debug", action="store_true", help="show tracebacks of internal errors (anywhere)"
    )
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


def _check_at_least(option: str, value: int | None, least: int = 1) -> None:
    """Refuses a numeric option below ``least`` (``--steps 0``)."""
    if value is not None and value < least:
        raise InputError(option, [Problem("", f"must be at least {least}, got {value}")])


def _run(args: argparse.Namespace) -> int:
    from usv_drake.export import output_folder, write_diagram, write_metrics, write_trajectory
    from usv_drake.fleet import build_fleet
    from usv_drake.simulation import simulate

    scenario = _load(args)
    _check_at_least("--steps", args.steps)
    out = args.out or Path("out") / (scenario.name or args.scenario.stem)
    # Results are staged and moved into `out` only when all are written: an interrupted or
    # failed run leaves `out` as it was.
    with output_folder(out, args.force) as staging:
        fleet = build_fleet(scenario)
        result = simulate(scenario, steps=args.steps, fleet=fleet)
        written = ["trajectory.csv", "metrics.json", "diagram.dot"]
        write_trajectory(result, staging / "trajectory.csv")
        write_metrics(result, staging / "metrics.json")
        why_not_svg = write_diagram(fleet.diagram, staging / "diagram.dot")
        if why_not_svg is None:
            written.append("diagram.svg")
        else:
            print(f"note: no diagram.svg: {why_not_svg}", file=sys.stderr)
    print(_run_summary(result))
    for name in written:
        print(f"wrote {out / name}")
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
    _check_at_least("--depth", args.depth)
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
    """A one-paragraph summary of a valid scenario.

    Args:
        scenario: A validated scenario.
        source: Where it came from.

    Returns:
        The paragraph (one line), starting ``<source>: valid.``.
    """
    topology = scenario.topology
    names = scenario.names
    leader = names[topology.leader]
    edges = len(topology.edges())
    comm = scenario.communication
    link_range = "unlimited" if comm.range is None else f"{comm.range:g} m"
    ignored = len(topology.neighbours(topology.leader))  # the leader listens to no one
    edges -= ignored
    ignored_note = f" ({ignored} more into the leader, ignored)" if ignored else ""
    return (
        f"{source}: valid. Scenario {scenario.name or '(unnamed)'}: "
        f"{_count(len(names), 'vessel')} led by "
        f"{leader}, {_count(edges, 'communication link')} (delay "
        f"{_count(comm.delay_steps, 'step')}, range {link_range}){ignored_note}, goal "
        f"({scenario.goal[0]:g}, {scenario.goal[1]:g}) within {scenario.goal_tolerance:g} m, "
        f"{_count(len(scenario.obstacles), 'obstacle')}, hull radius {scenario.hull_radius:g} m, "
        f"{scenario.avoidance.law} repulsion "
        f"(range {scenario.influence_range:g} m), escape {scenario.escape.strategy}, "
        f"{_count(scenario.steps, 'step')} of {scenario.time_step:g} s"
        f"{' (stops at the goal)' if scenario.stop_at_goal else ''}, seed {scenario.seed}."
    )


def _count(number: int, noun: str) -> str:
    """``1 vessel``, ``6 vessels``."""
    return f"{number} {noun}{'' if number == 1 else 's'}"


def _bench_speed(args: argparse.Namespace) -> int:
    from usv_drake.bench import speed_report

    path = args.scenario or _shipped_scenario("paper_reference.yaml")
    scenario = load_scenario(path)
    _check_at_least("--steps", args.steps)
    _check_at_least("--repeats", args.repeats)
    print(speed_report(scenario, steps=args.steps, repeats=args.repeats))
    return EXIT_OK


def _shipped_scenario(name: str) -> Path:
    """A scenario shipped in the repository's ``scenarios/`` folder."""
    for folder in (Path.cwd() / "scenarios", Path(__file__).resolve().parent.parent / "scenarios"):
        if (folder / name).is_file():
            return folder / name
    raise InputError(name, [Problem("", "is not in ./scenarios; pass a scenario file")])


if __name__ == "__main__":
    sys.exit(main())
