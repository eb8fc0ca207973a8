"""``usv-drake run``: simulate a scenario and write its results, figures and replay."""

import argparse
import logging
import sys
import time
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams

from usv_drake.analysis.plots import FIGURES
from usv_drake.analysis.result import SimulationResult
from usv_drake.cli.arguments import (
    EXIT_INTERNAL,
    EXIT_OK,
    add_scenario_arguments,
    check_path,
    check_steps,
    load,
    path_option,
)
from usv_drake.cli.live_view import LiveView
from usv_drake.cli.plot import add_figure_arguments, figure_options
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.destination import output_folder, plain_name
from usv_drake.outputs.figures import ALL_FORMATS, write_figures
from usv_drake.outputs.files import write_atomically
from usv_drake.outputs.graphs import write_diagram
from usv_drake.outputs.provenance import RUN_RECORD, write_run_record
from usv_drake.outputs.reload import read_run_record
from usv_drake.outputs.results import write_metrics, write_trajectory
from usv_drake.outputs.targets import write_targets
from usv_drake.scenario.resolved import scenario_from_document
from usv_drake.scenario.schema import Scenario, logged_size_problem
from usv_drake.simulation import simulate
from usv_drake.systems.visualizer import FleetVisualizer, VisualizerOptions
from usv_drake.wiring.fleet import build_fleet

#: Fleets larger than this get no replay.html unless ``--replay`` asks for it: the file grows
#: by about 1.5 KB and the run by about 0.3 ms per vessel per step.
MAX_REPLAY_VESSELS = 100


def add_command(commands) -> None:
    """Adds ``run`` to the command line's subcommands."""
    run = commands.add_parser("run", help="simulate a scenario and write its results")
    add_scenario_arguments(run, optional=True)
    run.add_argument(
        "--from",
        dest="rerun",
        type=path_option,
        metavar="FOLDER",
        help="rerun exactly what an earlier run wrote into FOLDER (its run.json) and say "
        "whether its trajectory.csv and metrics.json come out byte-identical (exit 1 if not)",
    )
    run.add_argument(
        "--out",
        type=path_option,
        help="output folder (default out/<scenario name>; with --from, FOLDER.rerun)",
    )
    run.add_argument("--steps", type=int, help="control steps at most (default: the scenario's)")
    run.add_argument(
        "--force", action="store_true", help="replace an earlier run's results in --out"
    )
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
    add_figure_arguments(run)
    replay = run.add_mutually_exclusive_group()
    replay.add_argument(
        "--no-replay",
        action="store_true",
        help="do not record replay.html (drawing costs about 0.3 ms per vessel per step)",
    )
    replay.add_argument(
        "--replay",
        action="store_true",
        help=f"record replay.html even for fleets of more than {MAX_REPLAY_VESSELS} vessels",
    )
    run.set_defaults(handler=run_command)


def run_command(args: argparse.Namespace) -> int:
    """Simulates, then writes every result into the output folder at once."""
    check_path("--out", args.out)
    check_path("--from", args.rerun)
    check_steps("--steps", args.steps)
    _check_realtime(args.realtime)
    if args.rerun is not None:
        scenario, earlier = _earlier_run(args)
        out = args.out or _rerun_folder(args.rerun)
    else:
        if args.scenario is None:
            raise InputError("run", [Problem("SCENARIO", "is missing (or give --from FOLDER)")])
        scenario, earlier = load(args), None
        out = args.out or Path("out") / plain_name(
            scenario.name or args.scenario.stem, str(args.scenario)
        )
    if args.steps is not None:
        logged = logged_size_problem(len(scenario.vessels), args.steps)
        if logged is not None:
            raise InputError("--steps", [Problem("", logged)])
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
    with output_folder(out, args.force, writes=_run_outputs()) as staging:
        options = VisualizerOptions(top_down=not args.view_3d)
        fleet = build_fleet(scenario, meshcat=meshcat, visualizer_options=options)
        live = LiveView(meshcat.web_url(), fleet.visualizer) if args.meshcat else None
        _wait_for_viewer(meshcat, args, live)
        result = simulate(
            scenario, steps=args.steps, fleet=fleet, meshcat=meshcat, realtime_rate=args.realtime
        )
        written = [
            staging / "trajectory.csv",
            staging / "metrics.json",
            staging / RUN_RECORD,
            staging / "diagram.dot",
        ]
        write_trajectory(result, written[0])
        write_metrics(result, written[1])
        write_run_record(
            result,
            written[2],
            command=getattr(args, "command_line", None),
            scenario_file=str(args.scenario),
            options={"steps": args.steps},
        )
        why_not_svg = write_diagram(fleet.diagram, written[3], own=fleet.systems)
        written += write_targets(result, staging)
        if why_not_svg is None:
            written.append(staging / "diagram.svg")
        else:
            print(f"note: no diagram.svg: {why_not_svg}", file=sys.stderr)
        # --no-replay means no replay.html, also beside a live --meshcat view.
        visualizer = None if args.no_replay else fleet.visualizer
        written += _write_views(result, visualizer, staging, figure_options(args))
        names = [path.relative_to(staging) for path in written]
    print(run_summary(result))
    for name in names:
        print(f"wrote {out / name}")
    _keep_serving(meshcat, args)
    if live is not None:
        live.close()
    if earlier is not None:
        return _report_rerun(args.rerun, out)
    return EXIT_OK


#: The files of a run that the same scenario and seed reproduce byte for byte.
REPRODUCED = ("trajectory.csv", "metrics.json")


def _earlier_run(args: argparse.Namespace) -> tuple[Scenario, dict]:
    """The scenario and options of the run ``--from`` names; they replace the arguments'."""
    if args.scenario is not None or args.overrides or args.steps is not None:
        raise InputError(
            "--from",
            [Problem("", "reruns what ran; give no SCENARIO, --set or --steps with it")],
        )
    record = read_run_record(args.rerun)
    source = str(args.rerun / RUN_RECORD)
    scenario = scenario_from_document(record["scenario"], f"{source}: scenario")
    steps = (record.get("run") or {}).get("steps")
    if steps is not None:
        if not isinstance(steps, int) or isinstance(steps, bool):
            raise InputError(
                source, [Problem("run.steps", f"must be a whole number, got {steps!r}")]
            )
        check_steps(f"{source}: run.steps", steps)
    args.steps = steps
    args.scenario = Path(record.get("scenario_file") or source)
    return scenario, record


def _rerun_folder(earlier: Path) -> Path:
    """Where ``--from FOLDER`` writes without ``--out``: ``FOLDER.rerun`` beside it."""
    folder = earlier.resolve()
    if not folder.name:
        raise InputError("--from", [Problem(str(earlier), "is the root folder; give --out")])
    return folder.with_name(folder.name + ".rerun")


def _report_rerun(earlier: Path, out: Path) -> int:
    """Says whether the rerun's results are byte-identical to the earlier run's; 0 if so."""
    differing = []
    for name in REPRODUCED:
        try:
            same = (earlier / name).read_bytes() == (out / name).read_bytes()
        except FileNotFoundError:
            same = False
        if not same:
            differing.append(name)
    if not differing:
        print(f"rerun of {earlier}: {' and '.join(REPRODUCED)} are byte-identical")
        return EXIT_OK
    print(
        f"error: rerun of {earlier}: {', '.join(differing)} differ from the earlier run's "
        "(another version, machine or changed controller code? compare the versions in "
        f"both {RUN_RECORD})",
        file=sys.stderr,
    )
    return EXIT_INTERNAL


def _run_outputs() -> tuple[str, ...]:
    """Every name a run may write into its folder (those known before it runs)."""
    figures = [f"{name}.{extension}" for name in FIGURES for extension in ALL_FORMATS]
    return (
        "trajectory.csv",
        "metrics.json",
        RUN_RECORD,
        "diagram.dot",
        "diagram.svg",
        "replay.html",
        "targets.csv",
        "targets.json",
        *figures,
    )


def run_summary(result: SimulationResult) -> str:
    """One line: arrival, the leader's last position, the worst final formation error."""
    m = result.metrics
    if m.arrived:
        arrival = f"arrived after {m.arrival_step} steps ({m.arrival_time:.1f} s)"
    else:
        arrival = f"did not arrive within {m.steps} steps"
    x, y = m.final_leader_position
    return (
        f"{result.scenario.name}: {arrival}; leader at ({x:.3f}, {y:.3f}); "
        f"worst final formation error {m.worst_final_formation_error:.4f} m"
    )


def _replay_too_large(scenario: Scenario, args: argparse.Namespace) -> bool:
    """Whether the default replay of this run would be unreasonably large."""
    wanted = not args.no_replay and not args.meshcat and not args.replay
    return wanted and len(scenario.vessels) > MAX_REPLAY_VESSELS


#: The slowest ``--realtime`` rate: a hundredth of real time (a run of 100 s sails for
#: under three hours); slower is a slip of the exponent, not a wish to watch.
MIN_REALTIME_RATE = 0.01


def _check_realtime(rate: float) -> None:
    """``--realtime`` is 0 (flat out) or a rate from :data:`MIN_REALTIME_RATE` up."""
    if rate == 0.0:
        return
    if not rate >= MIN_REALTIME_RATE:  # NaN too
        raise InputError(
            "--realtime",
            [Problem("", f"must be 0 (flat out) or at least {MIN_REALTIME_RATE:g}, got {rate}")],
        )


def _open_meshcat(args: argparse.Namespace) -> Meshcat | None:
    """A Meshcat for this run: served for the user with --meshcat, a quiet recorder otherwise.

    Every run records its animation to write ``replay.html``, so every run needs one, unless
    ``--no-replay`` says not to (``None`` then).
    """
    if args.meshcat:
        return Meshcat(MeshcatParams(host="localhost"))
    if args.no_replay:
        return None
    # Only the recording is wanted: an unannounced server on a free local port.
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)
    try:
        return Meshcat(MeshcatParams(host="localhost", port=0))
    finally:
        drake_log.setLevel(level)


def _wait_for_viewer(
    meshcat: Meshcat | None, args: argparse.Namespace, live: LiveView | None
) -> None:
    """With --meshcat: prints the live page's URL and waits until a browser has it open.

    The page frames Meshcat's view with the legend and the clock
    (:class:`usv_drake.cli.live_view.LiveView`); it links to Meshcat's page alone.
    """
    if not args.meshcat:
        return
    print(f"Meshcat: open {live.url} in a browser", flush=True)
    if args.no_wait:
        return
    if meshcat.GetNumActiveConnections() == 0:  # a page left open may have reconnected
        print("waiting for a browser to connect (Ctrl+C to stop; --no-wait to skip)", flush=True)
        while meshcat.GetNumActiveConnections() == 0:
            time.sleep(0.05)
    print("a browser is connected: running", flush=True)
    time.sleep(0.5)  # let the page draw the scene before the fleet starts moving


def _keep_serving(meshcat: Meshcat | None, args: argparse.Namespace) -> None:
    """With --meshcat (and waiting): keeps the live view up until the user presses Enter."""
    if not args.meshcat or args.no_wait or not sys.stdin.isatty():
        return
    try:
        input(f"the run is done; {meshcat.web_url()} still shows it. Press Enter to quit. ")
    except EOFError:
        pass


def _write_views(
    result: SimulationResult, visualizer: FleetVisualizer | None, out: Path, figures_as: dict
) -> list[Path]:
    """Writes ``replay.html`` (self-contained, plays offline, explains itself) and the figures."""
    figures = write_figures(result, out, **figures_as)
    if visualizer is None:  # --no-replay
        return figures
    replay = out / "replay.html"
    write_atomically(replay, visualizer.replay_html())
    return [replay, *figures]
