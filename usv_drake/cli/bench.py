"""``usv-drake bench speed`` and ``bench avoidance``: benchmarks that print figures."""

import argparse
import copy
from collections.abc import Sequence
from pathlib import Path

from usv_drake.analysis.guidance_plots import figure_guided_run
from usv_drake.analysis.plots import figure_trajectories
from usv_drake.cli.arguments import (
    EXIT_OK,
    bound_reason,
    check_at_least,
    check_repeats,
    check_steps,
    check_workers,
    shipped_scenario,
)
from usv_drake.cli.bench_colregs import add_bench_command
from usv_drake.errors import InputError, Problem
from usv_drake.model import ESCAPES, LAWS
from usv_drake.model.benchmark_fields import FAMILIES
from usv_drake.model.guidance import PLANNERS
from usv_drake.model.sea_state import MAX_WAVE_FREQUENCIES
from usv_drake.outputs.destination import output_folder
from usv_drake.outputs.figures import save_figure
from usv_drake.outputs.files import write_atomically
from usv_drake.outputs.provenance import RUN_RECORD, command_line, study_record, write_record
from usv_drake.progress import ProgressBar
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.schema import MAX_VESSELS, Scenario
from usv_drake.scenario.validation import require_valid
from usv_drake.scenario.variants import scenario_with_field
from usv_drake.studies import kernel_accuracy, kernel_speed
from usv_drake.studies.avoidance_bench import (
    FILTERS_BENCHED,
    Combination,
    combinations,
    failing_runs,
    figure_success_table,
    rerun,
    row_combination,
    rows_csv,
    run_benchmark,
    summarize_rows,
    summary_markdown,
    with_combination,
)
from usv_drake.studies.planner_cost import planner_cost, planner_cost_table
from usv_drake.studies.speed_bench import (
    MAX_VESSEL_STEPS,
    TABLE_OTTER_SIZES,
    TABLE_SIZES,
    avoidance_cost_report,
    speed_report,
    speed_table,
    versus_numpy_report,
)
from usv_drake.studies.sweep import MAX_RUNS


def add_command(commands) -> None:
    """Adds ``bench`` and its benchmarks to the command line's subcommands."""
    bench = commands.add_parser("bench", help="benchmarks that print figures")
    benches = bench.add_subparsers(dest="bench", required=True)

    speed = benches.add_parser("speed", help="wall time per 1000 steps")
    speed.add_argument("scenario", nargs="?", type=Path, default=None)
    speed.add_argument("--steps", type=int, default=1000)
    speed.add_argument(
        "--repeats", type=int, default=None, help="timed runs (default 7; 5 for the table)"
    )
    speed.add_argument(
        "--sizes",
        default=None,
        help="fleet sizes of the table (without SCENARIO), comma-separated "
        f"(default {_listed(TABLE_SIZES)}; with --plant otter 6,100)",
    )
    speed.add_argument(
        "--otter-sizes",
        default=None,
        help="sizes of the table's vectorised Otter rows, comma-separated ('' for none; "
        f"default {_listed(TABLE_OTTER_SIZES)} without --sizes, else none)",
    )
    speed.add_argument(
        "--max-vessel-steps",
        type=int,
        default=MAX_VESSEL_STEPS,
        help="most vessel-steps in one timed run of the table: larger fleets run fewer "
        "steps, scaled to 1000 (0: no bound; default %(default)s)",
    )
    speed.add_argument(
        "--plant",
        choices=("kinematic", "otter"),
        default="kinematic",
        help="otter: time Otter fleets (vectorised, and per vessel up to --per-vessel-max)",
    )
    speed.add_argument(
        "--waves",
        type=int,
        default=0,
        metavar="K",
        help="with --plant otter: each vectorised Otter row again in a 0.3 m sea of K "
        "components, its last column the cost over calm water (0: none)",
    )
    speed.add_argument(
        "--batch",
        type=int,
        default=64,
        help="members of the table's batch row of 6-vessel fleets (0: no batch row)",
    )
    speed.add_argument(
        "--per-vessel-max",
        type=int,
        default=200,
        help="largest fleet timed in per-vessel mode too (it costs ~60 µs per vessel-step; "
        "with --plant otter at most 6: an Otter costs ~1 ms per vessel-step)",
    )
    speed.add_argument(
        "--avoidance",
        action="store_true",
        help="the cost of the CBF filter and of ORCA against the unfiltered run, in both "
        "fleet modes (SCENARIO default scenarios/paper.yaml)",
    )
    speed.add_argument(
        "--versus-numpy",
        action="store_true",
        help="time the per-vessel diagram against the plain NumPy loop of the same law, "
        "in pairs (SCENARIO default: paper_reference.yaml)",
    )
    speed.add_argument(
        "--pairs", type=int, default=7, help="paired runs of --versus-numpy (at least 5)"
    )
    speed.add_argument(
        "--guidance",
        default=None,
        help="the cost of a planner (chart, local or a registered one): ms per plan and "
        "plans per run on each benchmark family (SCENARIO default scenarios/paper.yaml)",
    )
    speed.add_argument(
        "--fields", type=int, default=5, help="fields per family of --guidance (default 5)"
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
        "--filters",
        default=None,
        help=f"safety filters to run ({', '.join(FILTERS_BENCHED)}), comma-separated "
        "(default both)",
    )
    avoidance.add_argument(
        "--guidance",
        default=None,
        help="planners of the leader's guidance to run (none, chart, local or a registered "
        "one), comma-separated (default none)",
    )
    avoidance.add_argument(
        "--base", type=Path, default=None, help="fleet and gains (default scenarios/paper.yaml)"
    )
    avoidance.add_argument("--workers", type=int, default=None, help="worker processes")
    avoidance.add_argument(
        "--no-batch",
        dest="batch",
        action="store_false",
        help="run the fields one by one instead of in batches (same results, slower)",
    )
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
    avoidance.add_argument(
        "--force", action="store_true", help="replace an earlier benchmark's files in --out"
    )
    avoidance.set_defaults(handler=avoidance_command)
    add_bench_command(benches)

    kernels = benches.add_parser(
        "kernels",
        help="the portable elementary functions' error against mpmath, and their two forms' "
        "agreement",
    )
    kernels.add_argument(
        "--samples", type=int, default=1_000_000, help="random inputs per function (default 10⁶)"
    )
    kernels.add_argument("--seed", type=int, default=0, help="seed of the inputs")
    kernels.add_argument(
        "--functions",
        default=None,
        help=f"functions to measure, comma-separated (default all: "
        f"{', '.join(kernel_accuracy.KERNELS)})",
    )
    kernels.add_argument("--workers", type=int, default=None, help="worker processes for mpmath")
    kernels.add_argument(
        "--speed",
        action="store_true",
        help="instead: µs per call of every float form and array form, beside math and NumPy",
    )
    kernels.set_defaults(handler=kernels_command)


def speed_command(args: argparse.Namespace) -> int:
    """One scenario's figures, or (without SCENARIO) the scaling table of both fleet modes."""
    check_steps("--steps", args.steps)
    if args.avoidance:
        return _avoidance_cost(args)
    if args.versus_numpy:
        return _versus_numpy(args)
    if args.guidance is not None:
        return _planner_cost(args)
    if args.scenario is None:
        return _speed_table(args)
    repeats = 7 if args.repeats is None else args.repeats
    check_repeats("--repeats", repeats)
    scenario = load_scenario(args.scenario)
    print(speed_report(scenario, steps=args.steps, repeats=repeats))
    return EXIT_OK


def _avoidance_cost(args: argparse.Namespace) -> int:
    repeats = 3 if args.repeats is None else args.repeats
    check_at_least("--steps", args.steps)
    check_repeats("--repeats", repeats)
    path = args.scenario or shipped_scenario("paper.yaml")
    load_scenario(path)  # a bad scenario is reported as itself, before any variant
    print(avoidance_cost_report(path, steps=args.steps, repeats=repeats))
    return EXIT_OK


def _planner_cost(args: argparse.Namespace) -> int:
    names = _names("--guidance", args.guidance, [p for p in PLANNERS if p != "none"])
    if len(names) != 1:
        raise InputError("--guidance", [Problem(args.guidance, "must name one planner")])
    planner = names[0]
    raise_it = "a bound on work; raise MAX_RUNS in usv_drake/studies/sweep.py if you mean it"
    check_at_least("--fields", args.fields, 1, MAX_RUNS, raise_it)
    repeats = 3 if args.repeats is None else args.repeats
    check_at_least("--repeats", repeats)
    base = load_scenario(args.scenario or shipped_scenario("paper.yaml"))
    rows = planner_cost(base, planner, args.fields, repeats)
    print(planner_cost_table(rows, planner, args.fields), end="")
    return EXIT_OK


def _versus_numpy(args: argparse.Namespace) -> int:
    check_at_least("--steps", args.steps)
    check_repeats("--pairs", args.pairs, least=5)
    scenario = load_scenario(args.scenario or shipped_scenario("paper_reference.yaml"))
    print(versus_numpy_report(scenario, steps=args.steps, pairs=args.pairs))
    return EXIT_OK


def _listed(sizes) -> str:
    return ",".join(str(n) for n in sizes)


def _sizes(option: str, text: str, empty: bool = False) -> list[int]:
    """Fleet sizes from a comma-separated option (``empty``: none is allowed)."""
    try:
        sizes = [int(n) for n in text.split(",") if n.strip()]
    except ValueError:
        raise InputError(option, [Problem(text, "must be whole numbers")]) from None
    if (not sizes and not empty) or (sizes and min(sizes) < 2):
        raise InputError(option, [Problem(text, "must be fleet sizes ≥ 2")])
    if sizes and max(sizes) > MAX_VESSELS:
        raise InputError(
            option,
            [
                Problem(
                    text,
                    f"a fleet has at most {MAX_VESSELS} vessels (a bound on work; raise "
                    "MAX_VESSELS in usv_drake/scenario/schema.py if you mean it)",
                )
            ],
        )
    return sizes


def _speed_table(args: argparse.Namespace) -> int:
    otter = args.plant == "otter"
    sizes = _sizes("--sizes", args.sizes or ("6,100" if otter else _listed(TABLE_SIZES)))
    otter_text = args.otter_sizes
    if otter_text is None:  # the whole default table has Otter rows; a row asked for, not
        otter_text = "" if args.sizes is not None else _listed(TABLE_OTTER_SIZES)
    otter_sizes = [] if otter else _sizes("--otter-sizes", otter_text, empty=True)
    repeats = 5 if args.repeats is None else args.repeats
    if args.steps < 1 or repeats < 1:
        raise InputError("--steps", [Problem("", "--steps and --repeats must be ≥ 1")])
    check_repeats("--repeats", repeats)
    # A batch row of 6-vessel fleets is one fleet of 6 × members vessels.
    check_at_least("--batch", args.batch, 0, MAX_VESSELS // 6, bound_reason("MAX_VESSELS"))
    if args.max_vessel_steps < 0:
        raise InputError("--max-vessel-steps", [Problem(str(args.max_vessel_steps), "must be ≥ 0")])
    if not 0 <= args.waves <= MAX_WAVE_FREQUENCIES:
        message = f"must be from 0 to {MAX_WAVE_FREQUENCIES} components"
        raise InputError("--waves", [Problem(str(args.waves), message)])
    if args.waves and not otter:
        raise InputError("--waves", [Problem(str(args.waves), "needs --plant otter")])
    if otter:
        print(
            speed_table(
                [],
                steps=args.steps,
                repeats=repeats,
                otter_sizes=sizes,
                max_vessel_steps=args.max_vessel_steps,
                otter_per_vessel_max=min(args.per_vessel_max, 6),  # ~1 ms per vessel-step
                wave_components=args.waves,
            )
        )
        return EXIT_OK
    print(
        speed_table(
            sizes,
            steps=args.steps,
            repeats=repeats,
            per_vessel_max=args.per_vessel_max,
            otter_sizes=otter_sizes,
            batch_members=args.batch,
            max_vessel_steps=args.max_vessel_steps,
            otter_per_vessel_max=min(args.per_vessel_max, 6),
        )
    )
    return EXIT_OK


def _names(option: str, text: str | None, known: Sequence[str]) -> list[str] | None:
    """A comma-separated list of known names (``None`` when the option is not given)."""
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in known]
    if not names or unknown:
        wrong = f"unknown: {', '.join(unknown)}" if unknown else "it names none"
        raise InputError(option, [Problem(text, f"must name some of {', '.join(known)}; {wrong}")])
    return names


def _require_valid_combinations(
    base: Scenario, base_path: Path, families: list[str], seed: int, chosen: list[Combination]
) -> None:
    """Every combination on each family's first field, with the base's plant, before any run."""
    for family in families:
        try:  # a family the fleet cannot be given says so before any run
            field = scenario_with_field(base, seed, family)
        except ValueError as error:
            raise InputError("--family", [Problem(family, str(error))]) from None
        for combination in chosen:
            where = f"{base_path} ({combination.label} on the {family} family)"
            require_valid(with_combination(copy.deepcopy(field), combination), where)


def avoidance_command(args: argparse.Namespace) -> int:
    """Every combination on ``--runs`` fields of each family; prints the summary, writes files."""
    raise_it = "a bound on work; raise MAX_RUNS in usv_drake/studies/sweep.py if you mean it"
    check_at_least("--runs", args.runs, 1, MAX_RUNS, raise_it)
    check_at_least("--seed", args.seed, 0)
    check_workers(args.workers)
    if args.failures < 0:
        raise InputError("--failures", [Problem(str(args.failures), "must be 0 or more")])
    families = _names("--family", ",".join(args.family), list(FAMILIES)) if args.family else None
    chosen = combinations(
        _names("--laws", args.laws, list(LAWS)),
        _names("--escapes", args.escapes, list(ESCAPES)),
        _names("--filters", args.filters, list(FILTERS_BENCHED)),
        _names("--guidance", args.guidance, list(PLANNERS)),
    )
    base_path = args.base or shipped_scenario("paper.yaml")
    base = load_scenario(base_path)
    families = families or list(FAMILIES)
    writes = ("runs.csv", "summary.md", "success.png")
    with output_folder(args.out, args.force, writes=writes) as staging:
        _require_valid_combinations(base, base_path, families, args.seed, chosen)
        bar = ProgressBar(len(families) * args.runs * len(chosen), label="runs")
        try:
            rows = run_benchmark(
                base, args.runs, args.seed, families, chosen, args.workers, args.batch, bar.update
            )
        finally:
            bar.close()
        summary = summarize_rows(rows, base.hull_radius)
        markdown = summary_markdown(summary, args.runs, args.seed)
        print(markdown, end="")
        names = ["runs.csv", "summary.md", "success.png", RUN_RECORD]
        write_atomically(staging / names[0], rows_csv(rows))
        write_atomically(staging / names[1], markdown)
        save_figure(figure_success_table(summary), staging / names[2])
        options = {
            "runs": args.runs,
            "seed": args.seed,
            "families": families,
            "combinations": [c.label for c in chosen],
            "batch": args.batch,
        }
        record = study_record(
            base, command_line(getattr(args, "command_line", None)), str(base_path), options
        )
        write_record(staging / RUN_RECORD, record)
        for row in failing_runs(rows, args.failures):
            label = row_combination(row).label
            slug = label.replace(" + ", "_")
            names.append(f"failure_{row['family']}_{row['field_seed']}_{slug}.png")
            result = rerun(base, row)
            draw = figure_guided_run if result.guidance is not None else figure_trajectories
            save_figure(draw(result), staging / names[-1])
    for name in names:
        print(f"wrote {args.out / name}")
    return EXIT_OK


def kernels_command(args: argparse.Namespace) -> int:
    """Prints each kernel's largest error in ulps against mpmath over ``--samples`` inputs."""
    if args.speed:
        print(kernel_speed.float_form_table(), kernel_speed.array_form_table(), sep="\n", end="")
        return EXIT_OK
    raise_it = "a bound on work; raise MAX_SAMPLES in usv_drake/studies/kernel_accuracy.py"
    check_at_least("--samples", args.samples, 1, kernel_accuracy.MAX_SAMPLES, raise_it)
    check_at_least("--seed", args.seed, 0)
    check_at_least("--workers", args.workers)
    names = _names("--functions", args.functions, list(kernel_accuracy.KERNELS))
    names = names or list(kernel_accuracy.KERNELS)
    try:
        kernel_accuracy.require_mpmath()
    except kernel_accuracy.MissingMpmathError as error:
        raise InputError("mpmath", [Problem("", str(error))]) from None
    total = sum(args.samples + len(kernel_accuracy.KERNELS[n].edges) for n in names)
    bar = ProgressBar(total, label="inputs")
    try:
        results = kernel_accuracy.run_study(
            names, args.samples, args.seed, args.workers, lambda done, name: bar.update(done, name)
        )
    finally:
        bar.close()
    print(kernel_accuracy.accuracy_table(results, args.samples, args.seed), end="")
    return EXIT_OK
