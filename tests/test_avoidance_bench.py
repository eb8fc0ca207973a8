"""The avoidance benchmark's bookkeeping: the combinations, the summary, its table and figure."""

import numpy as np
import pytest

from usv_drake.analysis.intervals import wilson_interval
from usv_drake.model import ESCAPES, LAWS
from usv_drake.scenario.loading import load_scenario
from usv_drake.studies.avoidance_bench import (
    FILTERS_BENCHED,
    NO_FILTER,
    Combination,
    bench_scenario,
    combinations,
    failing_runs,
    figure_success_table,
    summarize_rows,
    summary_markdown,
)


def row(family, seed, law, success, arrival=50.0, collisions=0, separation=1.0, clearance=0.8):
    return {
        "family": family,
        "field_seed": seed,
        "law": law,
        "escape": "tangent",
        "filter": NO_FILTER,
        "success": success,
        "fleet_arrived": success or collisions > 0,
        "fleet_arrival_time": arrival if success or collisions else None,
        "collisions": collisions,
        "min_separation": separation,
        "min_clearance": clearance,
        "path_ratio": 1.2 if success else 1.5,
        "assembled_rms_formation_error": 0.3,
    }


def test_the_filter_axis_starts_with_none_and_combines_in_order():
    assert FILTERS_BENCHED == (NO_FILTER, "cbf")
    assert len(combinations()) == len(LAWS) * len(ESCAPES) * len(FILTERS_BENCHED)
    chosen = combinations(["traditional", "improved"], ["none", "tangent"], [NO_FILTER, "cbf"])
    assert [c.label for c in chosen] == [
        "traditional + none",
        "traditional + none + cbf",
        "traditional + tangent",
        "traditional + tangent + cbf",
        "improved + none",
        "improved + none + cbf",
        "improved + tangent",
        "improved + tangent + cbf",
    ]


def test_the_summary_counts_by_family_and_combination():
    rows = [
        row("cup", 0, "improved", True, arrival=40.0),
        row("cup", 1, "improved", False, collisions=2, separation=0.4, clearance=0.1),
        row("cup", 2, "improved", False),
        row("cup", 3, "improved", True, arrival=60.0),
        row("gap", 0, "improved", True),
    ]
    cup, gap = summarize_rows(rows, hull_radius=0.25)
    assert (cup["family"], gap["family"]) == ("cup", "gap")
    assert cup["runs"] == 4 and cup["successes"] == 2 and cup["success_rate"] == 0.5
    assert (cup["wilson_low"], cup["wilson_high"]) == wilson_interval(2, 4)
    assert cup["runs_with_collision"] == 1 and cup["timeouts"] == 1
    assert cup["min_hull_gap"] == pytest.approx(0.4 - 0.5)
    assert cup["min_obstacle_gap"] == pytest.approx(0.1 - 0.25)
    assert cup["mean_arrival_time"] == 50.0  # the successful runs only
    assert cup["mean_path_ratio"] == pytest.approx(1.2)
    markdown = summary_markdown([cup, gap], runs=4, seed=0)
    assert "### cup" in markdown and "### gap" in markdown
    low, high = wilson_interval(2, 4)
    assert f"| improved + tangent | 50 % [{100 * low:.0f}, {100 * high:.0f}] | 1 | 1 |" in markdown
    figure = figure_success_table([cup, gap])
    cells = {t.get_gid(): t.get_text() for t in figure.axes[0].texts}
    assert cells["cell:0:0"].startswith("50 %") and "1 coll." in cells["cell:0:0"]
    assert cells["cell:0:1"].startswith("100 %")
    assert [r["field_seed"] for r in failing_runs(rows, 1)] == [1]
    # The failures of the combination that succeeds most come first.
    better = [{**r, "law": "traditional", "success": r["family"] == "gap"} for r in rows]
    better[0]["success"] = better[2]["success"] = better[3]["success"] = True
    picked = failing_runs(rows + better, 1)
    assert [(r["law"], r["field_seed"]) for r in picked] == [("traditional", 1)]


def test_a_bench_scenario_is_the_family_field_with_the_combination():
    base = load_scenario("scenarios/paper.yaml")
    scenario = bench_scenario(base, "crossing", 5, Combination("traditional", "none"))
    assert scenario.avoidance.law == "traditional" and scenario.escape.strategy == "none"
    assert scenario.has_moving_obstacles and scenario.name == "paper_crossing_5"
    speeds = np.hypot(*scenario.obstacle_tracks.velocity.T)
    assert np.all((speeds >= 0.2) & (speeds <= 0.5))
    assert base.obstacles != scenario.obstacles  # the base is left alone


def test_the_guidance_axis_comes_last_and_sets_the_planner():
    chosen = combinations(["traditional"], ["boundary"], ["cbf"], ["none", "chart", "local"])
    assert [c.label for c in chosen] == [
        "traditional + boundary + cbf",
        "traditional + boundary + cbf + chart",
        "traditional + boundary + cbf + local",
    ]
    base = load_scenario("scenarios/paper.yaml")
    maze = bench_scenario(base, "maze", 0, chosen[1])
    assert maze.guidance.planner == "chart" and maze.safety.filter == "cbf"
    assert maze.steps == 3 * base.steps and base.guidance.planner == "none"
