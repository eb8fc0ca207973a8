"""``usv-drake bench colregs``: the Imazu set and random encounters, per method, by the evaluator.

Each run is judged by :func:`usv_drake.analysis.colregs_run.evaluate_result` at the
scenario's length scale. A run passes when every encounter of every vessel passes: no
collision, no near miss, every give-way to starboard, in time, readily apparent and not
ahead, every stand-on kept. The table gives, per method and encounter set, the pass rate,
the percentiles of the smallest CPA per run, near misses, collisions, the rule scores, the
formation error during the manoeuvre (from the first detection to the last CPA) and after
it, and how often the safety filter overrode the command.
"""

import copy
import math
import os
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from usv_drake.analysis.colregs_run import evaluate_result
from usv_drake.analysis.measures import formation_error_lengths
from usv_drake.analysis.result import SimulationResult
from usv_drake.model.colregs_encounters import ENCOUNTER_TYPES
from usv_drake.model.colregs_traffic import random_encounter
from usv_drake.palette import vessel_colors
from usv_drake.scenario.schema import ObstacleConfig, Scenario
from usv_drake.simulation import simulate
from usv_drake.studies.worker_pool import worker_pool


@dataclass(frozen=True)
class Method:
    """A way of sailing the encounters: a controller pair and a repulsion law."""

    name: str
    controller: str
    law: str


#: The rule-following formation and the paper's two laws.
METHODS = {
    "colregs": Method("colregs", "colregs", "improved"),
    "paper_improved": Method("paper_improved", "paper", "improved"),
    "paper_traditional": Method("paper_traditional", "paper", "traditional"),
}

#: Seconds a random encounter runs past the meeting time (its scale's, times are kept).
AFTER_MEETING = 150.0

#: Longest meeting time of a random encounter (s): bounds a slow overtaking's run.
MAX_MEETING_TIME = 600.0

#: Start range of a random encounter, as a multiple of the detection range.
START_RANGE = 1.12


def method_scenario(scenario: Scenario, method: Method, safety: str) -> Scenario:
    """A copy of ``scenario`` sailed by ``method``, with the safety filter ``safety``.

    With the CBF filter the fleet is vectorised: its one batched QP for the fleet costs
    less than a QP per vessel (the same filter, solved exactly). Its vessels share each
    pair's row around their motion (``safety.split: motion``): split around rest, the
    rows cap each follower's speed toward the vessels ahead of it at a fraction of the
    cruise, and the formation falls apart behind its leader before any ship is near.
    """
    run = copy.deepcopy(scenario)
    run.controller = method.controller
    run.avoidance.law = method.law
    run.safety.filter = safety
    if safety == "cbf":
        run.fleet_mode = "vectorized"
        run.safety.split = "motion"
    return run


def encounter_scenario(base: Scenario, kind: str, seed: int) -> Scenario:
    """``base`` (an Imazu scenario: its fleet, gains and scale) with one random target."""
    scale = base.colregs.length_scale
    speed = base.colregs.cruise_speed
    encounter = random_encounter(
        kind,
        seed,
        speed,
        START_RANGE * 2500.0 * scale,
        max_meeting_time=MAX_MEETING_TIME,
    )
    run = copy.deepcopy(base)
    run.name = f"{kind}_{seed}"
    run.obstacles = [
        ObstacleConfig(
            name="T1",
            position=list(encounter.position),
            radius=base.obstacles[0].radius,
            heading=encounter.heading,
            speed=encounter.speed,
        )
    ]
    end = encounter.meeting_time + AFTER_MEETING
    run.goal = [0.0, speed * end]
    run.steps = int(math.ceil(end / run.time_step)) + 200
    return run


def _formation_error(result: SimulationResult, evaluation) -> tuple[float, float]:
    """RMS formation error (m) during the encounters and after them."""
    positions = result.states[:, :, :2]
    lengths = formation_error_lengths(positions, result.offsets, result.leader)
    followers = [i for i in range(len(result.names)) if i != result.leader]
    lengths = lengths[:, followers]
    starts = [e.detection_time for e in evaluation.encounters if e.detection_time is not None]
    if not starts:
        return math.nan, math.nan
    start = min(starts)
    end = max(e.cpa_time for e in evaluation.encounters)
    during = lengths[(result.t >= start) & (result.t <= end)]
    after = lengths[result.t > end]
    rms = [float(np.sqrt(np.mean(x * x))) if x.size else math.nan for x in (during, after)]
    return rms[0], rms[1]


def _route_error(result: SimulationResult) -> float:
    """The leader's distance from its route (start to goal) at the end of the run (m)."""
    start = result.scenario.initial_poses[result.leader, :2]
    goal = np.asarray(result.scenario.goal, dtype=float)
    along = goal - start
    length = float(np.sqrt(along[0] * along[0] + along[1] * along[1]))
    where = result.states[-1, result.leader, :2] - start
    if length == 0.0:
        return float(np.sqrt(where[0] * where[0] + where[1] * where[1]))
    return float(abs(along[0] * where[1] - along[1] * where[0]) / length)


def run_one(job: tuple[str, str, Scenario]) -> tuple[dict, SimulationResult | None]:
    """Runs one encounter by one method; its row, and for an Imazu case the result.

    Only the Imazu cases' results come back (their figures need them): a worker process
    would otherwise send every run's arrays back.
    """
    group, case, scenario = job
    result = simulate(scenario, progress=False)
    evaluation = evaluate_result(result)
    duties = [e for e in evaluation.encounters if e.duty == "give_way" and e.risk]
    during, after = _formation_error(result, evaluation)
    overrides = 0
    if result.filter_events:
        overrides = sum(len(events) for events in result.filter_events.values())
    row = {
        "group": group,
        "case": case,
        "method": _method_of(scenario),
        "safety": scenario.safety.filter,
        "passed": evaluation.passed,
        "min_cpa": evaluation.min_cpa,
        "collisions": evaluation.count("collision"),
        "near_misses": evaluation.count("near_miss"),
        "give_way": len(duties),
        "give_way_starboard": sum(1 for e in duties if e.starboard),
        "give_way_apparent": sum(1 for e in duties if e.apparent),
        "stand_on": sum(1 for e in evaluation.encounters if e.duty == "stand_on" and e.risk),
        "stand_on_kept": sum(
            1 for e in evaluation.encounters if e.duty == "stand_on" and e.risk and e.passed
        ),
        "score": evaluation.score,
        "mean_score": evaluation.mean_score,
        "formation_error_during": during,
        "formation_error_after": after,
        "filter_overrides": overrides,
        "route_error_final": _route_error(result),
        "failures": sorted({f for e in evaluation.encounters for f in e.failures}),
    }
    return row, (result if group == "imazu" else None)


def _method_of(scenario: Scenario) -> str:
    for method in METHODS.values():
        if method.controller == scenario.controller and method.law == scenario.avoidance.law:
            return method.name
    return f"{scenario.controller}/{scenario.avoidance.law}"


def jobs_for(
    imazu: Sequence[Scenario],
    methods: Sequence[str],
    runs_per_type: int,
    seed: int,
    safety: str,
) -> list[tuple[str, str, Scenario]]:
    """Every (group, case, scenario) to run: the Imazu cases, then the random encounters."""
    jobs = []
    for name in methods:
        method = METHODS[name]
        for scenario in imazu:
            jobs.append(("imazu", scenario.name, method_scenario(scenario, method, safety)))
        for kind in ENCOUNTER_TYPES:
            for k in range(runs_per_type):
                scenario = encounter_scenario(imazu[0], kind, seed + k)
                jobs.append((kind, scenario.name, method_scenario(scenario, method, safety)))
    return jobs


def run_bench(
    jobs: list[tuple[str, str, Scenario]],
    workers: int = 1,
    keep: Callable[[tuple[str, str, Scenario]], bool] = lambda job: False,
    progress: Callable[[int], None] | None = None,
) -> tuple[list[dict], dict[tuple[str, str], SimulationResult]]:
    """Runs the jobs (in worker processes when ``workers > 1``).

    Returns:
        The rows in job order, and the results of the jobs ``keep`` selects, by
        ``(method, case)`` (the figures need them; the rest are dropped at once).
    """
    rows, kept = [], {}

    def record(job, outcome, done):
        row, result = outcome
        rows.append(row)
        if keep(job) and result is not None:
            kept[(row["method"], row["case"])] = result
        if progress is not None:
            progress(done)

    if workers <= 1:
        for done, job in enumerate(jobs, start=1):
            record(job, run_one(job), done)
    else:
        with worker_pool(min(workers, os.cpu_count() or 1)) as pool:
            outcomes = pool.imap(run_one, jobs)
            for done, (job, outcome) in enumerate(zip(jobs, outcomes, strict=True), start=1):
                record(job, outcome, done)
    return rows, kept


def _percentile(values: list[float], q: float) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.percentile(finite, q)) if finite else math.nan


def summarize(rows: list[dict]) -> list[dict]:
    """One line per (method, group): pass rate, CPA percentiles, counts, scores, errors."""
    lines = []
    keys = []
    for row in rows:
        key = (row["method"], row["group"])
        if key not in keys:
            keys.append(key)
    for method, group in keys:
        part = [r for r in rows if r["method"] == method and r["group"] == group]
        cpa = [r["min_cpa"] for r in part]
        give_way = sum(r["give_way"] for r in part)
        stand_on = sum(r["stand_on"] for r in part)
        lines.append(
            {
                "method": method,
                "group": group,
                "runs": len(part),
                "pass_rate": sum(r["passed"] for r in part) / len(part),
                "cpa_p5": _percentile(cpa, 5),
                "cpa_p50": _percentile(cpa, 50),
                "cpa_p95": _percentile(cpa, 95),
                "near_misses": sum(r["near_misses"] for r in part),
                "collisions": sum(r["collisions"] for r in part),
                "starboard": (
                    sum(r["give_way_starboard"] for r in part) / give_way if give_way else math.nan
                ),
                "apparent": (
                    sum(r["give_way_apparent"] for r in part) / give_way if give_way else math.nan
                ),
                "stand_on_kept": (
                    sum(r["stand_on_kept"] for r in part) / stand_on if stand_on else math.nan
                ),
                "score": float(np.mean([r["score"] for r in part])),
                "formation_error_during": _mean([r["formation_error_during"] for r in part]),
                "formation_error_after": _mean([r["formation_error_after"] for r in part]),
                "filter_overrides": sum(r["filter_overrides"] for r in part),
                "route_error_final": _mean([r["route_error_final"] for r in part]),
            }
        )
    return lines


def _mean(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def _cell(value: float, digits: int = 2) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}f}"


def summary_markdown(summary: list[dict], length_scale: float) -> str:
    """The table as Markdown (distances in the scenario's metres and, in brackets, full size)."""
    header = (
        "| method | encounters | runs | passed | CPA p5 / p50 / p95 (m) | near misses | "
        "collisions | give-way to starboard | readily apparent | stood on | score | "
        "formation error during / after (m) | filter overrides | off the route at the end (m) |"
    )
    lines = [header, "|" + "---|" * 14]
    for s in summary:
        lines.append(
            f"| {s['method']} | {s['group']} | {s['runs']} | {100 * s['pass_rate']:.0f} % | "
            f"{_cell(s['cpa_p5'])} / {_cell(s['cpa_p50'])} / {_cell(s['cpa_p95'])} | "
            f"{s['near_misses']} | {s['collisions']} | {_percent(s['starboard'])} | "
            f"{_percent(s['apparent'])} | {_percent(s['stand_on_kept'])} | "
            f"{s['score']:.3f} | {_cell(s['formation_error_during'])} / "
            f"{_cell(s['formation_error_after'])} | {s['filter_overrides']} | "
            f"{_cell(s['route_error_final'])} |"
        )
    scale = f"Distances in scenario metres (full-size: divide by {length_scale:g})."
    return "\n".join(lines) + "\n\n" + scale + "\n"


def _percent(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{100 * value:.0f} %"


def figure_case(results: dict[str, SimulationResult], title: str) -> Figure:
    """One Imazu case, a panel per method: tracks, each target's CPA marked, the verdict."""
    figure = Figure(figsize=(4.2 * len(results), 4.6), layout="constrained")
    axes_list = figure.subplots(1, len(results), squeeze=False)[0]
    for axes, (method, result) in zip(axes_list, results.items(), strict=True):
        evaluation = evaluate_result(result)
        colors = vessel_colors(len(result.names), result.leader)
        for i in range(len(result.names)):
            xy = result.states[:, i, :2]
            axes.plot(xy[:, 0], xy[:, 1], color=colors[i], lw=1.4 if i == result.leader else 0.7)
        vessels_tracks = {n: result.states[:, i, :2] for i, n in enumerate(result.names)}
        tracks = result.scenario.obstacle_tracks
        from_t = result.t
        names = result.scenario.obstacle_names
        moving = np.flatnonzero(tracks.moving)
        for k in moving:
            start = tracks.start[k]
            velocity = tracks.velocity[k]
            line = start[None, :] + from_t[:, None] * velocity[None, :]
            axes.plot(line[:, 0], line[:, 1], color="0.35", lw=1.0, ls="--")
            axes.annotate(names[k], start, fontsize=7, color="0.25")
        for k in moving:
            mine = [e for e in evaluation.encounters if e.target == names[k]]
            worst = min(mine, key=lambda e: e.cpa_distance)
            step = int(np.searchsorted(result.t, worst.cpa_time))
            step = min(step, len(result.t) - 1)
            own = vessels_tracks[worst.vessel][step]
            ship = tracks.start[k] + result.t[step] * tracks.velocity[k]
            axes.plot([own[0], ship[0]], [own[1], ship[1]], color="crimson", lw=1.0)
            axes.plot(*ship, "o", color="crimson", ms=3)
            axes.annotate(f"{worst.cpa_distance:.1f} m", ship, fontsize=7, color="crimson")
        verdict = (
            "passed"
            if evaluation.passed
            else "failed: "
            + ", ".join(sorted({f for e in evaluation.encounters for f in e.failures}))
        )
        axes.set_title(f"{method}\n" + textwrap.fill(verdict, 48), fontsize=8)
        axes.set_aspect("equal", adjustable="datalim")
        axes.set_xlabel("x (m)")
        axes.set_ylabel("y (m)")
        axes.grid(True, lw=0.3)
    figure.suptitle(title, fontsize=10)
    return figure
