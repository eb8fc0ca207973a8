"""``usv-drake bench avoidance``: every law × escape on the same seeded random fields."""

import csv
import io
import os
import statistics
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from usv_drake.analysis.columns import columns, csv_cell
from usv_drake.analysis.result import SimulationResult
from usv_drake.build.batched import batch_key
from usv_drake.scenario.schema import ESCAPE_STRATEGIES, Scenario
from usv_drake.scenario.variants import scenario_with_field
from usv_drake.simulation import simulate, simulate_batch
from usv_drake.studies.batching import batch_size, in_batches
from usv_drake.studies.compare import Variant, variants, with_variant

#: The combinations the benchmark runs on every field.
LAWS_BENCHED = ("traditional", "improved", "sensor_weighted")

#: What each run records of its metrics (names of :data:`usv_drake.analysis.columns.COLUMNS`).
BENCH_METRICS = (
    "fleet_arrived",
    "fleet_arrival_time",
    "collisions",
    "min_clearance",
    "worst_rms_formation_error",
)

#: The CSV header: what was run, whether it succeeded, then the metrics.
CSV_COLUMNS = (
    "field_seed",
    "law",
    "escape",
    "obstacles",
    "goal_distance",
    "success",
    *BENCH_METRICS,
)


def run_one(job: tuple[Scenario, int, Variant]) -> dict:
    """Runs one variant on one field; the unit of work of a worker process.

    Args:
        job: ``(base scenario, field seed, variant)``; scenarios are plain dataclasses,
            so they travel to worker processes (Drake diagrams do not).

    Returns:
        One row of the benchmark's CSV.
    """
    base, field_seed, variant = job
    scenario = with_variant(scenario_with_field(base, field_seed), variant)
    return _row(scenario, field_seed, variant, simulate(scenario, until_fleet_arrives=True))


def run_batch(jobs: list[tuple[Scenario, int, Variant]]) -> list[dict]:
    """Runs jobs of one variant side by side in one batch (see :func:`simulate_batch`).

    Args:
        jobs: As :func:`run_one`'s, all with the same base and variant.

    Returns:
        Their rows, in order.
    """
    scenarios = [with_variant(scenario_with_field(base, k), v) for base, k, v in jobs]
    results = simulate_batch(scenarios, until_fleet_arrives=True)
    return [
        _row(scenario, k, v, result)
        for scenario, (_, k, v), result in zip(scenarios, jobs, results, strict=True)
    ]


def _row(scenario: Scenario, field_seed: int, variant: Variant, result: SimulationResult) -> dict:
    m = result.metrics
    leader_start = scenario.initial_poses[scenario.leader_index, :2]
    return {
        "field_seed": field_seed,
        "law": variant.law,
        "escape": variant.escape,
        "obstacles": len(scenario.obstacles),
        "goal_distance": float(np.hypot(*(np.asarray(scenario.goal) - leader_start))),
        "success": m.fleet_arrived and m.collisions == 0,
        **{column.name: column.read(m) for column in columns(BENCH_METRICS)},
    }


def run_benchmark(
    base: Scenario,
    runs: int,
    seed: int,
    workers: int | None = None,
    batch: bool = True,
) -> list[dict]:
    """Every law × escape on ``runs`` fields seeded ``seed, seed + 1, …``.

    Args:
        base: Fleet, gains and limits (its goal and obstacles are replaced per field).
        runs: Number of fields.
        seed: Seed of the first field.
        workers: Worker processes (default: the machine's CPU count, at most 4).
        batch: Run each variant's fields in batches (:func:`simulate_batch`) when the base
            can be batched; their metrics are those of the runs one by one (the tests
            compare the summaries).

    Returns:
        One row per (field, variant), in field order then variant order.
    """
    chosen = variants(list(LAWS_BENCHED), list(ESCAPE_STRATEGIES))
    jobs = [(base, seed + k, v) for k in range(runs) for v in chosen]
    workers = workers or min(4, os.cpu_count() or 1)
    if batch and batch_key(base) is not None:
        return _batched(jobs, chosen, workers)
    if workers == 1:
        return [run_one(job) for job in jobs]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run_one, jobs, chunksize=4))


def _batched(jobs: list, chosen: list[Variant], workers: int) -> list[dict]:
    """The rows of ``jobs``, run in batches of one variant, in the order of ``jobs``."""
    batches = in_batches(jobs, [job[2].label for job in jobs], batch_size(len(jobs), workers))
    if workers == 1:
        done = [run_batch(b) for b in batches]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            done = list(pool.map(run_batch, batches))
    rows = {(row["field_seed"], row["law"], row["escape"]): row for part in done for row in part}
    return [rows[(k, v.law, v.escape)] for _, k, v in jobs]


def summarize_rows(rows: list[dict]) -> list[dict]:
    """Per variant: success rate, collisions, minimum clearance, arrival time, RMS error.

    Args:
        rows: The rows of :func:`run_benchmark`.

    Returns:
        One summary per variant, in first-seen order.
    """
    groups: dict[tuple[str, str], list[dict]] = {}
    for row in rows:
        groups.setdefault((row["law"], row["escape"]), []).append(row)
    summary = []
    for (law, escape), group in groups.items():
        arrivals = [r["fleet_arrival_time"] for r in group if r["success"]]
        clearances = [r["min_clearance"] for r in group if r["min_clearance"] is not None]
        summary.append(
            {
                "law": law,
                "escape": escape,
                "runs": len(group),
                "success_rate": sum(r["success"] for r in group) / len(group),
                "collisions": sum(r["collisions"] for r in group),
                "runs_with_collision": sum(r["collisions"] > 0 for r in group),
                "min_clearance": min(clearances) if clearances else None,
                "mean_arrival_time": statistics.fmean(arrivals) if arrivals else None,
                "rms_formation_error": statistics.fmean(
                    r["worst_rms_formation_error"] for r in group
                ),
            }
        )
    return summary


def rows_csv(rows: list[dict]) -> str:
    """The per-run rows as CSV (cells as :func:`usv_drake.analysis.columns.csv_cell` writes)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    writer.writerows([csv_cell(row[name]) for name in CSV_COLUMNS] for row in rows)
    return buffer.getvalue()


def summary_markdown(summary: list[dict], runs: int, seed: int) -> str:
    """The per-variant summary as a Markdown table."""
    lines = [
        f"{runs} random fields (seeds {seed}–{seed + runs - 1}); success = the whole fleet "
        "in its slots at the goal within the time limit with no collision.",
        "",
        "| law | escape | success | collisions (runs) | min clearance m | mean arrival s "
        "| RMS formation error m |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for s in summary:
        clearance = "—" if s["min_clearance"] is None else f"{s['min_clearance']:.3f}"
        arrival = "—" if s["mean_arrival_time"] is None else f"{s['mean_arrival_time']:.1f}"
        lines.append(
            f"| {s['law']} | {s['escape']} | {100 * s['success_rate']:.1f} % | "
            f"{s['collisions']} ({s['runs_with_collision']}) | {clearance} | {arrival} | "
            f"{s['rms_formation_error']:.3f} |"
        )
    return "\n".join(lines) + "\n"
