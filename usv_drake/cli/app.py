"""The ``usv-drake`` command line.

Exit status: 0 done, 2 bad input (one clear line per problem on stderr, no traceback),
1 internal error (``--debug`` shows the traceback).
"""

import argparse
import json
import logging
import sys
import time
import traceback
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams

from usv_drake.analysis.plots import write_figures
from usv_drake.build.fleet import build_fleet
from usv_drake.cli.fidelity import add_fidelity_command
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.export import (
    diagram_dot,
    output_folder,
    write_atomically,
    write_diagram,
    write_metrics,
    write_trajectory,
)
from usv_drake.progress import ProgressBar
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.schema import AVOIDANCE_LAWS, ESCAPE_STRATEGIES, Scenario
from usv_drake.simulation import SimulationDivergedError, simulate
from usv_drake.studies.avoidance_bench import (
    rows_csv,
    run_benchmark,
    summarize_rows,
    summary_markdown,
)
from usv_drake.studies.compare import (
    format_table,
    run_variants,
    summary_row,
    variants,
    write_trajectories_figure,
)
from usv_drake.studies.plant_comparison import (
    compare_plants,
    comparison_summary,
    comparison_table,
    write_comparison_figure,
)
from usv_drake.studies.speed_bench import speed_report, speed_table
from usv_drake.studies.sweep import load_sweep, progress_callback, run_sweep
from usv_drake.systems.visualizer import VisualizerOptions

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
    _add_view_arguments(run)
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

    _add_compare_plants_command(commands)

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
    _add_avoidance_commands(commands, benches)
    add_fidelity_command(commands)
    return parser


def _add_compare_plants_command(commands) -> None:
    """``compare-plants``: one scenario, several vessel models (issue 7)."""
    compare = commands.add_parser(
        "compare-plants", help="sail one scenario with several vessel models and compare"
    )
    _add_scenario_arguments(compare)
    compare.add_argument(
        "--plant",
        dest="plants",
        action="append",
        choices=("kinematic", "otter"),
        help="a vessel model to run (repeatable; default: kinematic and otter)",
    )
    compare.add_argument("--figure", type=Path, help="write paths and formation errors (PNG)")
    compare.add_argument("--json", type=Path, help="write every run's metrics as JSON")
    compare.set_defaults(handler=_compare_plants)


def _compare_plants(args: argparse.Namespace) -> int:

    plants = args.plants or ["kinematic", "otter"]
    runs = compare_plants(args.scenario, plants, args.overrides)
    print(comparison_table(runs))
    if args.json:
        write_atomically(args.json, json.dumps(comparison_summary(runs), indent=2) + "\n")
        print(f"wrote {args.json}")
    if args.figure:
        write_comparison_figure(runs, args.figure)
        print(f"wrote {args.figure}")
    return EXIT_OK


def _add_avoidance_commands(commands, benches) -> None:
    """``compare`` and ``bench avoidance`` (the avoidance laws and escapes)."""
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


def _check_at_least(option: str, value: int | None, least: int = 1) -> None:
    """Refuses a numeric option below ``least`` (``--steps 0``)."""
    if value is not None and value < least:
        raise InputError(option, [Problem("", f"must be at least {least}, got {value}")])


def _run(args: argparse.Namespace) -> int:

    scenario = _load(args)
    _check_at_least("--steps", args.steps)
    out = args.out or Path("out") / (scenario.name or args.scenario.stem)
    if _replay_too_large(scenario, args):
        print(
            f"note: no replay.html: {len(scenario.vessels)} vessels are more than the "
            f"{MAX_REPLAY_VESSELS} a replay holds in reasonable size and time "
            "(about 1.5 KB and 0.3 ms per vessel per step); --replay forces it",
            file=sys.stderr,
        )
        args.no_replay = True
    meshcat = _open_meshcat(args)  # checks --realtime before anything is written
    # Results are staged and moved into `out` only when all are written: an interrupted or
    # failed run leaves `out` as it was.
    with output_folder(out, args.force) as staging:
        fleet = build_fleet(scenario, meshcat=meshcat, visualizer_options=_view_options(args))
        _wait_for_viewer(meshcat, args)
        result = simulate(
            scenario, steps=args.steps, fleet=fleet, meshcat=meshcat, realtime_rate=args.realtime
        )
        written = [staging / "trajectory.csv", staging / "metrics.json", staging / "diagram.dot"]
        write_trajectory(result, written[0])
        write_metrics(result, written[1])
        why_not_svg = write_diagram(fleet.diagram, written[2])
        if why_not_svg is None:
            written.append(staging / "diagram.svg")
        else:
            print(f"note: no diagram.svg: {why_not_svg}", file=sys.stderr)
        written += _write_views(result, meshcat, staging)
        names = [path.relative_to(staging) for path in written]
    print(_run_summary(result))
    for name in names:
        print(f"wrote {out / name}")
    _keep_serving(meshcat, args)
    return EXIT_OK


# --- views of a run: Meshcat live and replay, figures (issue 4) --------------------------


def _add_view_arguments(run: argparse.ArgumentParser) -> None:
    run.add_argument(
        "--meshcat",
        action="store_true",
        help="serve a live 3D view on localhost, print its URL and wait for a browser",
    )
    run.add_argument(
        "--realtime",
        type=float,
        default=0.0,
        metavar="RATE",
        help="run no faster than RATE times real time (e.g. 1 to watch live; default: flat out)",
    )
    run.add_argument(
        "--no-wait",
        action="store_true",
        help="with --meshcat: start at once and exit when done, without waiting for a browser",
    )
    run.add_argument(
        "--view-3d", action="store_true", help="perspective 3D view instead of top-down"
    )
    run.add_argument(
        "--no-replay",
        action="store_true",
        help="do not record replay.html (drawing costs about 0.3 ms per vessel per step)",
    )
    run.add_argument(
        "--replay",
        action="store_true",
        help=f"record replay.html even for fleets of more than {MAX_REPLAY_VESSELS} vessels",
    )


#: Fleets larger than this get no replay.html unless ``--replay`` asks for it: the file grows
#: by about 1.5 KB and the run by about 0.3 ms per vessel per step.
MAX_REPLAY_VESSELS = 100


def _replay_too_large(scenario: Scenario, args: argparse.Namespace) -> bool:
    """Whether the default replay of this run would be unreasonably large."""
    wanted = not args.no_replay and not args.meshcat and not args.replay
    return wanted and len(scenario.vessels) > MAX_REPLAY_VESSELS


def _open_meshcat(args: argparse.Namespace):
    """A Meshcat for this run: served for the user with --meshcat, a quiet recorder otherwise.

    Every run records its animation to write ``replay.html``, so every run needs one, unless
    ``--no-replay`` says not to (``None`` then).
    """
    if args.realtime < 0 or args.realtime != args.realtime:
        raise InputError("--realtime", [Problem("", f"must be ≥ 0, got {args.realtime}")])
    if args.meshcat:
        meshcat = Meshcat(MeshcatParams(host="localhost"))
    elif args.no_replay:
        return None
    else:
        # Only the recording is wanted: an unannounced server on a free local port.
        drake_log = logging.getLogger("drake")
        level = drake_log.level
        drake_log.setLevel(logging.WARNING)
        try:
            meshcat = Meshcat(MeshcatParams(host="localhost", port=0))
        finally:
            drake_log.setLevel(level)
    return meshcat


def _view_options(args: argparse.Namespace):

    return VisualizerOptions(top_down=not args.view_3d)


def _wait_for_viewer(meshcat, args: argparse.Namespace) -> None:
    """With --meshcat: prints the URL and waits until a browser has it open."""
    if not args.meshcat:
        return
    print(f"Meshcat: open {meshcat.web_url()} in a browser", flush=True)
    if args.no_wait:
        return
    print("waiting for a browser to connect (Ctrl+C to stop; --no-wait to skip)", flush=True)
    while meshcat.GetNumActiveConnections() == 0:
        time.sleep(0.1)
    time.sleep(1.0)  # let the page draw the scene before the fleet starts moving


def _keep_serving(meshcat, args: argparse.Namespace) -> None:
    """With --meshcat (and waiting): keeps the live view up until the user presses Enter."""
    if not args.meshcat or args.no_wait or not sys.stdin.isatty():
        return
    try:
        input(f"the run is done; {meshcat.web_url()} still shows it. Press Enter to quit. ")
    except EOFError:
        pass


def _write_views(result, meshcat, out: Path) -> list[Path]:
    """Writes ``replay.html`` (self-contained, plays offline) and the figures."""
    figures = write_figures(result, out)
    if meshcat is None:  # --no-replay
        return figures
    replay = out / "replay.html"
    write_atomically(replay, meshcat.StaticHtml())
    return [replay, *figures]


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

    if args.scenario is None:
        return _bench_speed_table(args)
    scenario = load_scenario(args.scenario)
    repeats = 7 if args.repeats is None else args.repeats
    _check_at_least("--steps", args.steps)
    _check_at_least("--repeats", repeats)
    print(speed_report(scenario, steps=args.steps, repeats=repeats))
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
        progress=progress_callback(ProgressBar(len(sweep.runs), label="runs", delay=0.0))
        if show
        else None,
    )
    print(
        f"{args.sweep}: {summary.total} runs ({summary.skipped} already done, {summary.done} "
        f"run now in {summary.seconds:.1f} s), {summary.failed} failed; wrote {out}"
    )
    return EXIT_OK


def _compare(args: argparse.Namespace) -> int:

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
