"""The COLREGs bench's parts that cost no simulation: encounters, scenarios, the table."""

import math

import pytest

from tests.conftest import SCENARIOS
from usv_drake.analysis.colregs_run import evaluate_result
from usv_drake.analysis.measures import formation_error_lengths
from usv_drake.cli.main import main
from usv_drake.model.colregs_encounters import (
    ENCOUNTER_TYPES,
    EncounterThresholds,
    bearing_and_contact_angle,
    classify,
)
from usv_drake.model.colregs_traffic import random_encounter
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.validation import validate
from usv_drake.simulation import simulate
from usv_drake.studies.colregs_bench import (
    METHODS,
    encounter_scenario,
    method_scenario,
    summarize,
    summary_markdown,
)


@pytest.mark.parametrize("kind", ENCOUNTER_TYPES)
def test_random_encounters_are_of_their_type_and_on_a_collision_course(kind):
    for seed in range(20):
        e = random_encounter(kind, seed, 0.5, 140.0, max_meeting_time=600.0)
        beta, alpha = bearing_and_contact_angle((0.0, 0.0), math.pi / 2, e.position, e.heading)
        assert classify(beta, alpha, EncounterThresholds()) == kind
        assert math.hypot(*e.position) == pytest.approx(140.0, rel=1e-12)
        # Where the target is at the meeting time is where the own ship is.
        x = e.position[0] + e.speed * math.cos(e.heading) * e.meeting_time
        y = e.position[1] + e.speed * math.sin(e.heading) * e.meeting_time
        assert x == pytest.approx(0.0, abs=1e-9) and y == pytest.approx(0.5 * e.meeting_time)
        assert e.meeting_time <= 600.0


def test_random_encounters_are_seeded():
    assert random_encounter("head_on", 3, 0.5, 140.0) == random_encounter("head_on", 3, 0.5, 140.0)
    assert random_encounter("head_on", 3, 0.5, 140.0) != random_encounter("head_on", 4, 0.5, 140.0)
    with pytest.raises(ValueError, match="unknown encounter type"):
        random_encounter("crossing", 0, 0.5, 140.0)


def test_encounter_scenarios_are_valid_and_methods_change_only_the_controller():
    base = load_scenario("scenarios/imazu/imazu01.yaml")
    scenario = encounter_scenario(base, "crossing_stand_on", 7)
    validate(scenario)
    assert len(scenario.obstacles) == 1 and scenario.obstacles[0].heading is not None
    paper = method_scenario(scenario, METHODS["paper_traditional"], "cbf")
    assert paper.fleet_mode == "vectorized"
    assert (paper.controller, paper.avoidance.law, paper.safety.filter) == (
        "paper",
        "traditional",
        "cbf",
    )
    assert scenario.controller == "colregs"  # the copy left the original alone


def test_summary_of_rows():
    row = {
        "group": "imazu", "case": "imazu01", "method": "colregs", "safety": "none",
        "passed": True, "min_cpa": 10.0, "collisions": 0, "near_misses": 0, "give_way": 2,
        "give_way_starboard": 2, "give_way_apparent": 1, "stand_on": 0, "stand_on_kept": 0,
        "score": 0.9, "mean_score": 0.95, "formation_error_during": 0.1,
        "formation_error_after": 0.2, "filter_overrides": 3, "route_error_final": 0.5,
        "failures": [],
    }  # fmt: skip
    rows = [row, {**row, "passed": False, "min_cpa": 20.0, "score": 0.5}]
    (line,) = summarize(rows)
    assert line["runs"] == 2 and line["pass_rate"] == 0.5
    assert line["cpa_p50"] == 15.0 and line["apparent"] == 0.5 and line["starboard"] == 1.0
    assert line["score"] == 0.7 and line["filter_overrides"] == 6
    assert "| colregs | imazu | 2 | 50 % |" in summary_markdown([line], 0.05)


def test_bench_colregs_refuses_bad_options(capsys):
    assert main(["bench", "colregs", "--cases", "23"]) == 2
    assert main(["bench", "colregs", "--methods", "nope"]) == 2
    assert main(["bench", "colregs", "--safety", "orca"]) == 2
    assert main(["bench", "colregs", "--runs", "100000"]) == 2
    err = capsys.readouterr().err
    assert "--cases" in err and "--methods" in err and "--safety" in err and "--runs" in err


@pytest.mark.slow
def test_the_filtered_formation_keeps_its_slots_and_passes_the_encounter_it_collided_in():
    # A random crossing from port (seed 0), the rule-following formation with the CBF
    # filter. Split around rest, the filter held the followers 6-20 m behind their slots
    # and the laggards met the ship at 1.49 m (a collision by the evaluator's 1.5 m).
    base = load_scenario(SCENARIOS / "imazu" / "imazu01.yaml")
    scenario = encounter_scenario(base, "crossing_stand_on", 0)
    filtered = method_scenario(scenario, METHODS["colregs"], "cbf")
    assert filtered.safety.split == "motion"
    result = simulate(filtered, progress=False)
    evaluation = evaluate_result(result)
    assert evaluation.passed and evaluation.count("collision") == 0
    assert evaluation.min_cpa == pytest.approx(12.4687, abs=1e-4)
    lengths = formation_error_lengths(result.states[:, :, :2], result.offsets, result.leader)
    assert lengths.max() < 1.2  # the wedge forms from rest within its first metre
    assert lengths[len(lengths) // 2 :].max() < 0.1
    assert result.metrics.filter_events == {"cbf": []}
