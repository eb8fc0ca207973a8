"""``usv-drake bench avoidance``: every method × escape × filter × guidance on seeded fields.

The families are :mod:`usv_drake.model.benchmark_fields`'s (``corridor``, ``cup``,
``on_line``, ``gap``, ``clutter``, ``crossing``, ``maze``); field ``seed`` of a family is
the same for every combination. A run succeeds when the whole fleet is in its slots at
the goal within the base scenario's step limit, with no collision.
"""

import copy
import csv
import dataclasses
import io
import itertools
import os
import statistics
from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.figure import Figure

from usv_drake.analysis.columns import columns, csv_cell
from usv_drake.analysis.intervals import wilson_interval
from usv_drake.analysis.result import SimulationResult
from usv_drake.model import ESCAPES, LAWS, ieee_math
from usv_drake.model.benchmark_fields import FAMILIES
from usv_drake.model.chart_planner import shortest_path
from usv_drake.scenario.safety import DEADLOCK_STAGE
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.variants import scenario_with_field
from usv_drake.simulation import simulate, simulate_batch
from usv_drake.studies.batching import batch_size, in_batches
from usv_drake.studies.worker_pool import worker_pool
from usv_drake.wiring.batched import batch_key

#: What each run records of its metrics (names of :data:`usv_drake.analysis.columns.COLUMNS`).
BENCH_METRICS = (
    "fleet_arrived",
    "fleet_arrival_time",
    "collisions",
    "min_separation",
    "min_clearance",
    "path_ratio",
    "assembly_time",
    "assembled_rms_formation_error",
    "worst_rms_formation_error",
)

#: The CSV header: what was run, whether it succeeded, then the metrics.
CSV_COLUMNS = (
    "family",
    "field_seed",
    "law",
    "escape",
    "filter",
    "guidance",
    "obstacles",
    "goal_distance",
    "success",
    "shortest_path_ratio",
    "plans",
    "deadlocks",
    *BENCH_METRICS,
)

#: The filter axis when the scenario has no safety filters: none.
NO_FILTER = "none"

#: The guidance axis without a planner: none.
NO_GUIDANCE = "none"

#: The guidance benched by default: none (the reactive methods alone).
GUIDANCE_BENCHED = (NO_GUIDANCE,)


@dataclasses.dataclass(frozen=True)
class Combination:
    """One avoidance method with one escape and one safety filter.

    Attributes:
        law: ``avoidance.law``.
        escape: ``escape.strategy``.
        filter: ``safety.filter`` (``none``: no filter).
        guidance: ``guidance.planner`` (``none``: the leader steers at its goal).
    """

    law: str
    escape: str
    filter: str = NO_FILTER
    guidance: str = NO_GUIDANCE

    @property
    def label(self) -> str:
        """``law + escape`` and, when filtered or guided, ``+ filter``, ``+ planner``."""
        parts = [self.law, self.escape] + ([self.filter] if self.filter != NO_FILTER else [])
        parts += [self.guidance] if self.guidance != NO_GUIDANCE else []
        return " + ".join(parts)


#: The safety filters benched: none, and the CBF filter (ORCA is a law, ``avoidance.law``).
FILTERS_BENCHED = (NO_FILTER, "cbf")


def combinations(
    laws: Sequence[str] | None = None,
    escapes: Sequence[str] | None = None,
    filters: Sequence[str] | None = None,
    guidance: Sequence[str] | None = None,
) -> list[Combination]:
    """Every law × escape × filter × guidance, in that order.

    By default every registered law and escape, both filters and no guidance.
    """
    laws = list(LAWS) if laws is None else list(laws)
    escapes = list(ESCAPES) if escapes is None else list(escapes)
    filters = list(FILTERS_BENCHED) if filters is None else list(filters)
    guidance = list(GUIDANCE_BENCHED) if guidance is None else list(guidance)
    return [Combination(*c) for c in itertools.product(laws, escapes, filters, guidance)]


def bench_scenario(base: Scenario, family: str, seed: int, combination: Combination) -> Scenario:
    """The scenario of one run: field ``seed`` of ``family``, with the combination's settings."""
    return with_combination(scenario_with_field(base, seed, family), combination)


def bench_scenarios(
    jobs: Sequence[tuple[Scenario, str, int, Combination]], to_read: bool = False
) -> list[Scenario]:
    """:func:`bench_scenario` of every job, each field drawn and checked once.

    The combinations of one field share its scenario's drawing (a copy each, since
    :func:`with_combination` changes a scenario in place).

    Args:
        jobs: As :func:`run_one`'s.
        to_read: The scenarios are only read (:func:`batch_key`): each copies only the
            sections a combination sets and shares the rest with its field's.
    """
    fields: dict[tuple[int, str, int], Scenario] = {}
    scenarios = []
    for base, family, seed, combination in jobs:
        key = (id(base), family, seed)
        if key not in fields:
            fields[key] = scenario_with_field(base, seed, family)
        field = fields[key]
        if to_read:
            scenario = copy.copy(field)
            for section in ("avoidance", "escape", "safety", "guidance"):
                setattr(scenario, section, copy.copy(getattr(field, section)))
        else:
            scenario = copy.deepcopy(field)
        scenarios.append(with_combination(scenario, combination))
    return scenarios


def with_combination(scenario: Scenario, combination: Combination) -> Scenario:
    """``scenario`` (changed in place) with the combination's law, escape, filter and guidance.

    Args:
        scenario: A field's scenario (from :func:`scenario_with_field`), or a copy of one.
        combination: The settings to give it.

    Returns:
        ``scenario`` itself.
    """
    scenario.avoidance.law = combination.law
    scenario.escape.strategy = combination.escape
    if combination.filter != NO_FILTER:
        scenario.safety.filter = combination.filter
    if combination.guidance != NO_GUIDANCE:
        scenario.guidance.planner = combination.guidance
    return scenario


def run_one(job: tuple[Scenario, str, int, Combination]) -> dict:
    """Runs one combination on one field; the unit of work of a worker process.

    Args:
        job: ``(base scenario, family, field seed, combination)``; scenarios are plain
            dataclasses, so they travel to worker processes (Drake diagrams do not).

    Returns:
        One row of the benchmark's CSV.
    """
    base, family, seed, combination = job
    scenario = bench_scenario(base, family, seed, combination)
    result = simulate(scenario, until_fleet_arrives=True, progress=False)
    return _row(scenario, job, result)


def run_batch(jobs: list[tuple[Scenario, str, int, Combination]]) -> list[dict]:
    """Runs jobs side by side in one batch (see :func:`simulate_batch`).

    Args:
        jobs: As :func:`run_one`'s, all of one :func:`batch_key`.

    Returns:
        Their rows, in order.
    """
    scenarios = bench_scenarios(jobs)
    results = simulate_batch(scenarios, until_fleet_arrives=True)
    shortest: dict[tuple[str, int], float | None] = {}  # one plan per field
    return [_row(*run, shortest) for run in zip(scenarios, jobs, results, strict=True)]


def _row(
    scenario: Scenario,
    job: tuple,
    result: SimulationResult,
    shortest: dict[tuple[str, int], float | None] | None = None,
) -> dict:
    _, family, seed, combination = job
    m = result.metrics
    leader_start = scenario.initial_poses[scenario.leader_index, :2]
    return {
        "family": family,
        "field_seed": seed,
        "law": combination.law,
        "escape": combination.escape,
        "filter": combination.filter,
        "guidance": combination.guidance,
        "obstacles": len(scenario.obstacles),
        "goal_distance": float(ieee_math.hypot_array(*(np.asarray(scenario.goal) - leader_start))),
        "success": m.fleet_arrived and m.collisions == 0,
        **{column.name: column.read(m) for column in columns(BENCH_METRICS)},
        "shortest_path_ratio": shortest_path_ratio(scenario, result, shortest, (family, seed)),
        "plans": m["guidance"]["plans"] if "guidance" in m else None,
        "deadlocks": len((m.filter_events or {}).get(DEADLOCK_STAGE, [])),
    }


def shortest_path_ratio(
    scenario: Scenario,
    result: SimulationResult,
    lengths: dict | None = None,
    field: tuple[str, int] | None = None,
) -> float | None:
    """The leader's path over the chart planner's shortest path for a hull (None: no path).

    The shortest path keeps a hull's radius and 0.1 m from every fixed obstacle (moving
    ones are left out: around them, waiting may be the shortest way). With ``lengths``,
    the shortest path's length is kept there under ``field`` and read back for the other
    runs of that field.
    """
    if lengths is not None and field in lengths:
        shortest = lengths[field]
    else:
        shortest = _shortest_length(scenario)
        if lengths is not None:
            lengths[field] = shortest
    if shortest is None:
        return None
    sailed = result.metrics.path_length[result.names[result.leader]]
    return float(sailed / shortest)


def _shortest_length(scenario: Scenario) -> float | None:
    """The length of :func:`shortest_path_ratio`'s path (None: no path, or of length 0)."""
    fixed = ~np.array([o.velocity is not None or bool(o.waypoints) for o in scenario.obstacles])
    discs = scenario.obstacle_array[fixed] if len(scenario.obstacles) else np.zeros((0, 3))
    start = scenario.initial_poses[scenario.leader_index, :2]
    path = shortest_path(
        start, np.asarray(scenario.goal, float), discs, (scenario.hull_radius + 0.1,)
    )
    if path is None or path.length == 0.0:
        return None
    return path.length


def run_benchmark(
    base: Scenario,
    runs: int,
    seed: int,
    families: Sequence[str] = tuple(FAMILIES),
    chosen: Sequence[Combination] | None = None,
    workers: int | None = None,
    batch: bool = True,
    progress: Callable[[int], None] | None = None,
) -> list[dict]:
    """Every combination on ``runs`` fields of each family, seeded ``seed, seed + 1, …``.

    Args:
        base: Fleet, gains and limits (its goal and obstacles are replaced per field).
        runs: Fields per family.
        seed: Seed of the first field.
        families: The families, in report order.
        chosen: The combinations (default :func:`combinations`).
        workers: Worker processes (default: the machine's CPU count, at most 4).
        batch: Run the fields that can share a batch (:func:`batch_key`) in batches of
            :func:`simulate_batch`, the rest one by one; the rows are those of the runs
            one by one (the tests compare them).
        progress: Called with the number of runs finished, as batches and runs finish.

    Returns:
        One row per run: by family, then field, then combination.
    """
    chosen = combinations() if chosen is None else list(chosen)
    jobs = [(base, family, seed + k, c) for family in families for k in range(runs) for c in chosen]
    workers = workers or min(4, os.cpu_count() or 1)
    keys = (
        [batch_key(s) for s in bench_scenarios(jobs, to_read=True)] if batch else [None] * len(jobs)
    )
    alone = [job for job, key in zip(jobs, keys, strict=True) if key is None]
    batchable = [(job, key) for job, key in zip(jobs, keys, strict=True) if key is not None]
    size = batch_size(len(batchable), workers)
    batches = in_batches([job for job, _ in batchable], [key for _, key in batchable], size)
    done: list[list[dict]] = []
    finished = 0

    def record(part: list[dict]) -> None:
        nonlocal finished
        done.append(part)
        finished += len(part)
        if progress is not None:
            progress(finished)

    if workers == 1:
        for part in itertools.chain(map(run_batch, batches), ([run_one(j)] for j in alone)):
            record(part)
    else:
        with worker_pool(workers) as pool:
            parts = pool.imap(run_batch, batches)
            ones = pool.imap(run_one, alone, chunksize=2)
            for part in itertools.chain(parts, ([row] for row in ones)):
                record(part)
    rows = {_job_key(row): row for part in done for row in part}
    return [rows[(family, k, c)] for _, family, k, c in jobs]


def _job_key(row: dict) -> tuple[str, int, Combination]:
    return row["family"], row["field_seed"], row_combination(row)


def row_combination(row: dict) -> Combination:
    """The combination a row of :func:`run_benchmark` ran (rows without guidance: none)."""
    return Combination(row["law"], row["escape"], row["filter"], row.get("guidance", NO_GUIDANCE))


def _mean(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.fmean(values) if values else None


def _least(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return min(values) if values else None


def summarize_rows(rows: list[dict], hull_radius: float) -> list[dict]:
    """Per family and combination: success with its 95 % Wilson interval, and the figures.

    Distances are hull to hull and hull to obstacle surface (negative: contact), so a
    safety margin reads directly.

    Args:
        rows: The rows of :func:`run_benchmark`.
        hull_radius: The fleet's hull radius (m).

    Returns:
        One summary per (family, combination), in first-seen order.
    """
    groups: dict[tuple[str, Combination], list[dict]] = {}
    for row in rows:
        key = (row["family"], row_combination(row))
        groups.setdefault(key, []).append(row)
    summary = []
    for (family, combination), group in groups.items():
        successes = sum(r["success"] for r in group)
        low, high = wilson_interval(successes, len(group))
        won = [r for r in group if r["success"]]
        separation = _least([r["min_separation"] for r in group])
        clearance = _least([r["min_clearance"] for r in group])
        summary.append(
            {
                "family": family,
                "combination": combination,
                "runs": len(group),
                "successes": successes,
                "success_rate": successes / len(group),
                "wilson_low": low,
                "wilson_high": high,
                "runs_with_collision": sum(r["collisions"] > 0 for r in group),
                "timeouts": sum(not r["fleet_arrived"] for r in group),
                "min_hull_gap": None if separation is None else separation - 2 * hull_radius,
                "min_obstacle_gap": None if clearance is None else clearance - hull_radius,
                "mean_arrival_time": _mean([r["fleet_arrival_time"] for r in won]),
                "mean_path_ratio": _mean([r["path_ratio"] for r in won]),
                "mean_shortest_path_ratio": _mean([r.get("shortest_path_ratio") for r in won]),
                "mean_assembled_rms": _mean([r["assembled_rms_formation_error"] for r in group]),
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


def _cell(value: float | None, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def summary_markdown(summary: list[dict], runs: int, seed: int) -> str:
    """The summary as one Markdown table per family."""
    lines = [
        f"{runs} seeded fields per family (seeds {seed}–{seed + runs - 1}); success = the "
        "whole fleet in its slots at the goal within the step limit with no collision; "
        "95 % Wilson interval in brackets. Gaps are hull to hull and hull to obstacle "
        "surface over every run (negative: contact); arrival time and path ÷ straight line "
        "over the successful runs; RMS formation error after the formation first "
        "assembles, averaged over the runs where it did.",
    ]
    families = list(dict.fromkeys(s["family"] for s in summary))
    for family in families:
        lines += [
            "",
            f"### {family}",
            "",
            "| method + escape (+ filter) (+ guidance) | success | collisions (runs) "
            "| out of time | min hull gap m | min obstacle gap m | mean arrival s "
            "| path ÷ line | leader's path ÷ shortest | RMS e after assembly m |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for s in (s for s in summary if s["family"] == family):
            lines.append(
                f"| {s['combination'].label} | {100 * s['success_rate']:.0f} % "
                f"[{100 * s['wilson_low']:.0f}, {100 * s['wilson_high']:.0f}] | "
                f"{s['runs_with_collision']} | {s['timeouts']} | "
                f"{_cell(s['min_hull_gap'], 3)} | {_cell(s['min_obstacle_gap'], 3)} | "
                f"{_cell(s['mean_arrival_time'], 1)} | {_cell(s['mean_path_ratio'], 2)} | "
                f"{_cell(s['mean_shortest_path_ratio'], 2)} | "
                f"{_cell(s['mean_assembled_rms'], 3)} |"
            )
    return "\n".join(lines) + "\n"


def figure_success_table(summary: list[dict]) -> Figure:
    """The success table as a heat map: combinations down, families across, with intervals.

    Args:
        summary: The rows of :func:`summarize_rows`.

    Returns:
        The figure.
    """
    families = list(dict.fromkeys(s["family"] for s in summary))
    labels = list(dict.fromkeys(s["combination"].label for s in summary))
    rate = np.full((len(labels), len(families)), np.nan)
    text = [["" for _ in families] for _ in labels]
    for s in summary:
        i, j = labels.index(s["combination"].label), families.index(s["family"])
        rate[i, j] = 100 * s["success_rate"]
        text[i][j] = (
            f"{rate[i, j]:.0f} %\n[{100 * s['wilson_low']:.0f}–{100 * s['wilson_high']:.0f}]"
        )
        if s["runs_with_collision"]:
            text[i][j] += f"\n{s['runs_with_collision']} coll."
    # At least 6.4 in wide: one family's column must still hold the title and the colour bar.
    figure = Figure(figsize=(max(6.4, 1.5 * len(families) + 3.2), 0.62 * len(labels) + 1.9))
    axes = figure.add_subplot()
    image = axes.imshow(rate, cmap="RdYlGn", vmin=0.0, vmax=100.0, aspect="auto")
    for i, j in itertools.product(range(len(labels)), range(len(families))):
        axes.text(j, i, text[i][j], ha="center", va="center", fontsize=7, gid=f"cell:{i}:{j}")
    runs = max((s["runs"] for s in summary), default=0)
    axes.set_xticks(range(len(families)), families)
    axes.set_yticks(range(len(labels)), labels, fontsize=8)
    axes.set_title(f"Success per family\n({runs} fields each; 95 % Wilson interval)")
    figure.colorbar(image, ax=axes, label="success %", shrink=0.8)
    figure.tight_layout()
    return figure


def failing_runs(rows: list[dict], per_family: int = 1) -> list[dict]:
    """Per family, ``per_family`` failing rows of the combinations that succeed most.

    The failures worth looking at are those of the best methods: rows are taken from the
    combination with the most successes over every family first, then the next, in row
    order within each.
    """
    wins: dict[tuple, int] = {}
    for row in rows:
        key = row_combination(row)
        wins[key] = wins.get(key, 0) + bool(row["success"])
    ranked = sorted(rows, key=lambda r: -wins[row_combination(r)])
    taken: dict[str, int] = {}
    chosen = []
    for row in ranked:
        if row["success"] or taken.get(row["family"], 0) >= per_family:
            continue
        taken[row["family"]] = taken.get(row["family"], 0) + 1
        chosen.append(row)
    return chosen


def rerun(base: Scenario, row: dict) -> SimulationResult:
    """Runs a benchmark row again (for its figures): the same field and combination."""
    scenario = bench_scenario(base, row["family"], row["field_seed"], row_combination(row))
    return simulate(scenario, until_fleet_arrives=True, progress=False)
