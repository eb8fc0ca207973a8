"""``usv-drake bench colregs``: the Imazu set and random encounters per method, by the evaluator."""

import argparse
import json
import math
from pathlib import Path

from usv_drake.cli.arguments import EXIT_OK, check_at_least, shipped_scenario
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.destination import output_folder
from usv_drake.outputs.figures import save_figure
from usv_drake.outputs.files import write_atomically
from usv_drake.progress import ProgressBar
from usv_drake.scenario.loading import load_scenario
from usv_drake.studies.colregs_bench import (
    METHODS,
    figure_case,
    jobs_for,
    run_bench,
    summarize,
    summary_markdown,
)

#: The Imazu cases shipped in scenarios/imazu/.
IMAZU_CASES = 22

#: Most random encounters per type (each is a run of a few thousand steps).
MAX_RUNS_PER_TYPE = 1000

#: The default's cases and runs: quick (a few minutes); ``--full`` is the study.
QUICK_CASES, QUICK_RUNS = (1, 2, 3, 4, 5, 14), 1


def add_bench_command(benches) -> None:
    """Adds ``bench colregs`` to the benchmarks' subcommands."""
    colregs = benches.add_parser(
        "colregs", help="the Imazu set and random encounters, each method, by the evaluator"
    )
    colregs.add_argument(
        "--methods",
        default="colregs,paper_improved",
        help=f"methods, comma-separated ({', '.join(METHODS)}; default colregs,paper_improved)",
    )
    colregs.add_argument(
        "--cases",
        default=None,
        help="Imazu cases, comma-separated (default 1,2,3,4,5,14; --full: all 22)",
    )
    colregs.add_argument(
        "--runs", type=int, default=None, help="random encounters per type (default 1; --full 100)"
    )
    colregs.add_argument("--seed", type=int, default=0, help="seed of the first encounter")
    colregs.add_argument(
        "--safety", default="none", help="safety filter of every run: none or cbf (default none)"
    )
    colregs.add_argument(
        "--full", action="store_true", help="all 22 cases, 100 encounters per type, every method"
    )
    colregs.add_argument("--workers", type=int, default=1, help="worker processes")
    colregs.add_argument(
        "--out", type=Path, default=Path("out/bench_colregs"), help="folder of the results"
    )
    colregs.add_argument("--force", action="store_true", help="replace an earlier bench's files")
    colregs.set_defaults(handler=colregs_command)


def _cases(text: str | None, full: bool) -> list[int]:
    if text is None:
        return list(range(1, IMAZU_CASES + 1)) if full else list(QUICK_CASES)
    try:
        cases = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise InputError("--cases", [Problem(text, "must be case numbers, e.g. 1,5,14")]) from None
    bad = [c for c in cases if not 1 <= c <= IMAZU_CASES]
    if bad:
        raise InputError("--cases", [Problem(str(bad[0]), f"must be 1 to {IMAZU_CASES}")])
    return cases


def colregs_command(args: argparse.Namespace) -> int:
    """Runs the bench, prints the table and writes it with one figure per Imazu case."""
    methods = (
        list(METHODS)
        if args.full and args.methods == "colregs,paper_improved"
        else [m.strip() for m in args.methods.split(",") if m.strip()]
    )
    unknown = [m for m in methods if m not in METHODS]
    if unknown or not methods:
        raise InputError("--methods", [Problem(",".join(unknown), f"one of {', '.join(METHODS)}")])
    if args.safety not in ("none", "cbf"):
        raise InputError("--safety", [Problem(args.safety, "must be none or cbf")])
    runs = args.runs if args.runs is not None else (100 if args.full else QUICK_RUNS)
    check_at_least("--runs", runs, 0)
    if runs > MAX_RUNS_PER_TYPE:
        raise InputError("--runs", [Problem(str(runs), f"at most {MAX_RUNS_PER_TYPE}")])
    check_at_least("--workers", args.workers)
    cases = _cases(args.cases, args.full)
    imazu = [load_scenario(shipped_scenario(f"imazu/imazu{c:02d}.yaml")) for c in cases]
    jobs = jobs_for(imazu, methods, runs, args.seed, args.safety)
    with output_folder(args.out, args.force) as staging:
        bar = ProgressBar(len(jobs), label="runs")
        try:
            rows, kept = run_bench(
                jobs, args.workers, keep=lambda job: job[0] == "imazu", progress=bar.update
            )
        finally:
            bar.close()
        summary = summarize(rows)
        markdown = summary_markdown(summary, imazu[0].colregs.length_scale)
        print(markdown, end="")
        names = ["summary.md", "summary.json", "runs.json"]
        write_atomically(staging / names[0], markdown)
        write_atomically(staging / names[1], json.dumps(_finite(summary), indent=2) + "\n")
        write_atomically(staging / names[2], json.dumps(_finite(rows), indent=2) + "\n")
        for scenario in imazu:
            results = {m: kept[(m, scenario.name)] for m in methods if (m, scenario.name) in kept}
            name = f"{scenario.name}.png"
            save_figure(figure_case(results, scenario.name), staging / name)
            names.append(name)
    for name in names:
        print(f"wrote {args.out / name}")
    return EXIT_OK


def _finite(value):
    """``value`` with NaN and infinities as None (JSON has neither)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value
