"""``usv-drake bench speed --guidance PLANNER``: what the leader's planning costs.

Per benchmark family: the wall time of one plan from the start (the first plan, made
while the fleet is built), over a few fields, and how many plans a guided run makes
(it replans when its path is blocked).
"""

import statistics
import time

import numpy as np

from usv_drake.model.benchmark_fields import FAMILIES
from usv_drake.model.guidance import first_plan
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.variants import scenario_with_field
from usv_drake.simulation import simulate
from usv_drake.wiring.controllers.paper import leader_guidance


def planner_cost(
    base: Scenario,
    planner: str,
    fields: int = 5,
    repeats: int = 3,
    families: tuple[str, ...] = tuple(FAMILIES),
    runs: bool = True,
) -> list[dict]:
    """Per family: milliseconds per plan (median of ``repeats`` per field), and plans per run.

    Args:
        base: The fleet and gains (its goal and obstacles are each field's).
        planner: ``guidance.planner``.
        fields: Fields per family (seeds 0, 1, …).
        repeats: Timed plans per field; the median counts.
        families: The families.
        runs: Also simulate each field with the planner (no filter) to count its plans.

    Returns:
        One row per family: ``family``, ``obstacles`` (mean), ``ms_per_plan`` (mean over
        the fields), ``worst_ms`` and ``plans_per_run`` (mean; None without ``runs``).
    """
    rows = []
    for family in families:
        times, obstacles, plans = [], [], []
        for seed in range(fields):
            scenario = scenario_with_field(base, seed, family)
            scenario.guidance.planner = planner
            guidance = leader_guidance(scenario)
            start = np.array(guidance.start)
            goal = np.asarray(scenario.goal, dtype=float)
            samples = []
            for _ in range(repeats):
                begin = time.perf_counter()
                first_plan(guidance.problem(start, goal, 0.0))
                samples.append(time.perf_counter() - begin)
            times.append(statistics.median(samples))
            obstacles.append(len(scenario.obstacles))
            if runs:
                result = simulate(scenario, until_fleet_arrives=True, progress=False)
                plans.append(result.metrics["guidance"]["plans"])
        rows.append(
            {
                "family": family,
                "obstacles": statistics.fmean(obstacles),
                "ms_per_plan": 1000.0 * statistics.fmean(times),
                "worst_ms": 1000.0 * max(times),
                "plans_per_run": statistics.fmean(plans) if plans else None,
            }
        )
    return rows


def planner_cost_table(rows: list[dict], planner: str, fields: int) -> str:
    """The rows as a Markdown table."""
    lines = [
        f"planner {planner}: {fields} fields per family (seeds 0–{fields - 1}); ms per plan "
        "is the first plan's wall time (median of the repeats), plans per run from a run "
        "of each field without a filter",
        "",
        "| family | obstacles | ms per plan | worst ms | plans per run |",
        "|---|---:|---:|---:|---:|",
    ]
    for row in rows:
        plans = "—" if row["plans_per_run"] is None else f"{row['plans_per_run']:.1f}"
        lines.append(
            f"| {row['family']} | {row['obstacles']:.0f} | {row['ms_per_plan']:.1f} | "
            f"{row['worst_ms']:.1f} | {plans} |"
        )
    return "\n".join(lines) + "\n"
