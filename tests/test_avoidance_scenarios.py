"""What the avoidance laws and escapes do on the shipped scenarios (measured, not assumed)."""

import copy
import csv
import io
import json
import re

import numpy as np
import pytest

from usv_drake import load_scenario, simulate
from usv_drake.model import goal_attraction, repulsion

from .conftest import SCENARIOS

#: The benchmark families as error messages list them.
_FAMILIES = "corridor, cup, on_line, gap, clutter, crossing, maze"


def run(name, *overrides):
    return simulate(
        load_scenario(SCENARIOS / f"{name}.yaml", list(overrides)), until_fleet_arrives=True
    )


def leader_command(scenario, position):
    """The leader's plain command (no escape) at a position, from laws/ alone."""
    goal = np.asarray(scenario.goal, dtype=float)
    attraction = goal_attraction(
        position, goal, scenario.gains.goal, scenario.gains.saturation_length
    )
    push = repulsion(
        scenario.avoidance.law, position, scenario.obstacle_array, goal, scenario.repulsion_params
    )
    return attraction + scenario.gains.repulsion * push


def stall_point_on_the_line(scenario, y, x_low, x_high):
    """Where, on the leader's straight line y = const, attraction and repulsion cancel."""
    for _ in range(200):  # bisection on the x-component of the command
        middle = 0.5 * (x_low + x_high)
        if leader_command(scenario, np.array([middle, y]))[0] > 0:
            x_low = middle
        else:
            x_high = middle
    return 0.5 * (x_low + x_high)


@pytest.mark.parametrize("name", ["trap_colinear", "trap_balanced"])
def test_traditional_law_without_escape_stalls_in_the_symmetric_traps(name):
    result = run(name, "avoidance.law=traditional", "escape.strategy=none")
    scenario = result.scenario
    leader = result.states[:, result.leader]
    assert not result.metrics["arrived"] and not result.metrics["fleet_arrived"]
    assert result.metrics["steps"] == scenario.steps  # ran out of time
    # It sits exactly where the field's equilibrium on its line is, far short of the goal.
    stall_x = stall_point_on_the_line(scenario, -3.0, -2.5, 7.5)
    assert leader[-1, 0] == pytest.approx(stall_x, abs=2e-3)
    assert np.max(np.abs(leader[:, 1] + 3.0)) < 1e-12  # never leaves the symmetry line
    assert np.hypot(*leader[-1, 3:5]) < 1e-3
    assert np.linalg.norm(leader[-1, :2] - scenario.goal) > 10.0


def test_random_kick_gets_out_of_the_colinear_trap_but_not_the_balanced_one():
    assert run("trap_colinear", "avoidance.law=traditional", "escape.strategy=random_kick").metrics[
        "fleet_arrived"
    ]
    balanced = run("trap_balanced", "avoidance.law=traditional", "escape.strategy=random_kick")
    assert not balanced.metrics["arrived"]


@pytest.mark.parametrize("name", ["trap_colinear", "trap_balanced"])
def test_improved_law_alone_still_stalls_in_the_symmetric_traps(name):
    result = run(name, "escape.strategy=none")
    assert result.scenario.avoidance.law == "improved"
    assert not result.metrics["arrived"]


@pytest.mark.parametrize("name", ["trap_colinear", "trap_balanced"])
def test_improved_law_with_the_tangent_escape_gets_the_fleet_to_the_goal(name):
    result = run(name)
    m = result.metrics
    assert result.scenario.avoidance.law == "improved"
    assert result.scenario.escape.strategy == "tangent"
    assert m["arrived"] and m["fleet_arrived"]
    assert m["collisions"] == 0
    assert m["min_clearance"] > result.scenario.hull_radius
    assert m["escapes"][result.names[result.leader]] >= 1  # the leader did have to escape


def test_goal_near_an_obstacle_traditional_settles_off_the_goal_improved_reaches_it():
    traditional = run("goal_near_obstacle", "avoidance.law=traditional", "escape.strategy=none")
    scenario = traditional.scenario
    leader = traditional.states[:, traditional.leader]
    gap = np.linalg.norm(leader[:, :2] - scenario.goal, axis=1)
    assert gap.min() > scenario.goal_tolerance and not traditional.metrics["arrived"]
    # It has settled at an equilibrium of the field, not merely been slow.
    assert np.hypot(*leader[-1, 3:5]) < 1e-4
    assert np.linalg.norm(leader_command(scenario, leader[-1, :2])) < 1e-3
    improved = run("goal_near_obstacle")
    m = improved.metrics
    assert m["arrived"] and m["fleet_arrived"] and m["collisions"] == 0
    final_gap = np.linalg.norm(improved.states[-1, improved.leader, :2] - scenario.goal)
    assert final_gap < scenario.goal_tolerance


@pytest.fixture(scope="module")
def paper_result():
    return simulate(load_scenario(SCENARIOS / "paper.yaml"))


def test_paper_scenario_arrives_without_collision_in_formation(paper_result):
    result = paper_result
    m = result.metrics
    assert result.scenario.avoidance.law == "improved"
    assert m["arrived"] and m["collisions"] == 0
    assert m["min_clearance"] > result.scenario.hull_radius
    assert m["min_separation"] > 2 * result.scenario.hull_radius
    # Figure 10: every follower within 0.05 m of its slot beside the leader at arrival ...
    errors = np.linalg.norm(result.formation_errors(), axis=-1)
    followers = [i for i in range(len(result.names)) if i != result.leader]
    arrival = m["arrival_step"]
    assert np.all(errors[arrival, followers] < 0.05)
    # ... and, late in the run, from the moment the errors settle below 0.05 m until
    # arrival, no obstacle is within any vessel's range. Measured: they settle only 1-2 s
    # before arrival, some 19 s after the last avoidance (the README has the figures).
    inside = np.all(errors[: arrival + 1, followers] < 0.05, axis=1)
    assert not inside.all()  # the errors are large during the avoidance
    settled = arrival - int(np.argmin(inside[::-1])) + 1  # first step of the last stretch
    assert 0 < settled < arrival - 10
    positions, obstacles = result.positions[settled : arrival + 1], result.obstacles
    surface = (
        np.linalg.norm(positions[:, :, None, :] - obstacles[None, None, :, :2], axis=-1)
        - obstacles[:, 2]
    )
    assert surface.min() > result.scenario.sensing.detection_range


def test_paper_claim_of_005_m_outside_avoidance_fails_for_chained_followers_while_cruising(
    paper_result,
):
    """Measured, not assumed: one step of link delay lags each hop by |v_L| Δt (0.04 m)."""
    result = paper_result
    errors = np.linalg.norm(result.formation_errors(), axis=-1)
    step = 300  # cruising at full speed, no obstacle in range (see the README)
    speed = np.hypot(*result.states[step, result.leader, 3:5])
    lag = speed * result.scenario.time_step
    by_name = dict(zip(result.names, errors[step], strict=True))
    for direct in ("usv_1", "usv_2", "usv_4"):  # listen to the leader
        assert by_name[direct] == pytest.approx(lag, abs=0.01)
    for chained in ("usv_3", "usv_5"):  # listen to a follower
        assert by_name[chained] == pytest.approx(2 * lag, abs=0.01)
        assert by_name[chained] > 0.05


def test_tangent_escape_runs_are_bit_identical():
    scenario = load_scenario(SCENARIOS / "trap_balanced.yaml")
    first = simulate(scenario, steps=400, stop_at_goal=False)
    second = simulate(scenario, steps=400, stop_at_goal=False)
    np.testing.assert_array_equal(first.states, second.states)
    assert first.metrics["escapes"] == second.metrics["escapes"]


@pytest.mark.slow
def test_narrow_passage_and_cluttered_field_are_crossed_without_collision():
    for name in ("narrow_passage", "cluttered"):
        result = run(name)
        assert len(result.obstacles) >= (15 if name == "cluttered" else 2)
        assert result.metrics["arrived"], name
        assert result.metrics["collisions"] == 0, name
    assert run("narrow_passage").metrics["fleet_arrived"]


@pytest.mark.slow
def test_the_cluttered_field_is_crossed_whatever_the_last_bits_of_the_start():
    """Its outcome has a margin: nudged by nanometres, the leader still gets through.

    A nanometre changes the rounding of every later step, so a crossing that depends on the
    last bits of the arithmetic would fail in some of these runs (the tangent escape does:
    it arrives in some and stays trapped in others, which is why the scenario uses the
    boundary escape). Some followers stay behind in every run (``fleet_arrived`` is false).
    """
    scenario = load_scenario(SCENARIOS / "cluttered.yaml")
    for nudge in (1e-9, 2e-9, 3e-9):
        moved = copy.deepcopy(scenario)
        pose = list(moved.vessels[5].pose)
        pose[0] += nudge
        moved.vessels[5].pose = pose
        m = simulate(moved, progress=False).metrics
        assert m["arrived"] and m["arrival_step"] < 1400 and m["collisions"] == 0, nudge


@pytest.mark.slow
def test_compare_prints_the_table_and_writes_the_figure(tmp_path):
    from .test_cli import run_cli

    out = tmp_path / "cmp"
    done = run_cli(
        "compare",
        SCENARIOS / "trap_colinear.yaml",
        "--law",
        "traditional",
        "--law",
        "improved",
        "--escape",
        "none",
        "--escape",
        "tangent",
        "--set",
        "steps=700",
        "--out",
        out,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    # Columns are two or more spaces apart; labels have single spaces.
    cells = [re.split(r"\s{2,}", line.strip()) for line in lines if " + " in line]
    rows = {label: values for label, *values in cells}
    assert list(rows) == [
        "traditional + none",
        "traditional + tangent",
        "improved + none",
        "improved + tangent",
    ]
    assert rows["traditional + none"][0] == "no" and rows["improved + tangent"][0] == "yes"
    assert rows["improved + tangent"][2] == "0"  # collisions
    assert (out / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "compare.txt").read_text().splitlines()[2:] == [
        row for row in lines if " + " in row
    ]
    record = json.loads((out / "run.json").read_text())
    assert record["run"]["variants"] == list(rows) and record["command"][1] == "compare"


@pytest.mark.slow
def test_compare_batches_the_variants_that_can_share_one_and_prints_the_same_table(
    tmp_path, monkeypatch
):
    from usv_drake.studies import compare

    scenario = load_scenario(SCENARIOS / "paper.yaml")
    chosen = compare.variants(["traditional", "improved", "sensor_weighted"], ["none", "tangent"])
    batches = []
    real = compare.simulate_batch
    monkeypatch.setattr(
        compare, "simulate_batch", lambda s, **k: batches.append(len(s)) or real(s, **k)
    )
    compare.run_variants(scenario, chosen)
    assert batches == []  # six vessels run per vessel, alone: a batch would be no faster
    scenario.fleet_mode = "vectorized"
    batched = compare.run_variants(scenario, chosen)
    assert batches == [3, 3]  # the three laws together, once per escape
    alone = compare.run_variants(scenario, chosen, batch=False)
    assert batches == [3, 3]
    assert compare.format_table(chosen, batched) == compare.format_table(chosen, alone)
    for one, other in zip(batched, alone, strict=True):
        assert one.metrics.as_dict() == other.metrics.as_dict()
        assert np.array_equal(one.states.view(np.uint64), other.states.view(np.uint64))


@pytest.mark.slow
@pytest.mark.parametrize("batch", [[], ["--no-batch"]])
def test_compare_says_in_one_line_which_variant_diverged(tmp_path, batch):
    from .test_cli import run_cli

    # The improved law with a huge exponent overflows at once; the traditional one does not.
    done = run_cli(
        "compare", SCENARIOS / "paper.yaml", "--law", "traditional", "--law", "improved",
        "--escape", "none", "--set", "fleet_mode=vectorized", "--set", "avoidance.exponent=400",
        "--set", "avoidance.reference_length=0.001", "--set", "avoidance.influence_range=0.3",
        "--out", tmp_path / "cmp", *batch,
    )  # fmt: skip
    assert done.returncode == 1
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, done.stderr  # no NumPy warning before it, batched or not
    assert "the run diverged: improved + none: usv_2.x = nan at step 1" in lines[0]
    assert not (tmp_path / "cmp").exists()


@pytest.mark.slow
def test_bench_avoidance_writes_csv_markdown_and_figures(tmp_path):
    from .test_cli import run_cli

    out = tmp_path / "bench"
    done = run_cli(
        "bench", "avoidance", "--runs", "1", "--seed", "3", "--workers", "2", "--out", out,
        "--family", "corridor,crossing", "--laws", "traditional,sensor_weighted",
        "--escapes", "none,tangent", "--filters", "none", "--failures", "1",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    csv_lines = (out / "runs.csv").read_text().splitlines()
    assert csv_lines[0].startswith(
        "family,field_seed,law,escape,filter,guidance,obstacles,goal_distance"
    )
    assert len(csv_lines) == 1 + 2 * 4  # 2 families x 2 laws x 2 escapes on one field each
    rows = list(csv.DictReader(io.StringIO("\n".join(csv_lines))))
    assert {r["family"] for r in rows} == {"corridor", "crossing"}
    assert {r["filter"] for r in rows} == {"none"}
    markdown = (out / "summary.md").read_text()
    assert "### corridor" in markdown and "### crossing" in markdown
    assert markdown.count("\n| ") == 2 * (1 + 4)
    assert "| sensor_weighted + tangent | " in markdown
    assert (out / "success.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    record = json.loads((out / "run.json").read_text())
    assert record["run"]["families"] == ["corridor", "crossing"]
    assert record["scenario"]["name"] == "paper"
    failures = sorted(p.name for p in out.glob("failure_*.png"))
    failed = [r for r in rows if r["success"] == "false"]
    assert len(failures) == len({r["family"] for r in failed})
    names = {
        f"failure_{r['family']}_{r['field_seed']}_{r['law']}_{r['escape']}.png" for r in failed
    }
    assert set(failures) <= names


def test_bench_avoidance_refuses_an_unknown_family():
    from .test_cli import run_cli

    done = run_cli("bench", "avoidance", "--runs", "1", "--family", "corridor,labyrinth")
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith("error: --family: corridor,labyrinth: must name some of corridor, cup")
    assert line.endswith("unknown: labyrinth")


def test_bad_avoidance_settings_are_one_clear_line_each():
    from .test_cli import run_cli

    done = run_cli(
        "validate",
        SCENARIOS / "paper.yaml",
        "--set",
        "avoidance.exponent=-1",
        "--set",
        "escape.strategy=wiggle",
        "--set",
        "avoidance.reference_length=0",
    )
    assert done.returncode == 2
    path = SCENARIOS / "paper.yaml"
    assert done.stderr.strip().splitlines() == [
        f"error: {path}: avoidance.exponent: must be a number ≥ 0, got -1.0",
        f"error: {path}: avoidance.reference_length: must be a positive number, got 0.0",
        f"error: {path}: escape.strategy: must be one of none, random_kick, tangent, boundary, "
        "got 'wiggle'",
    ]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("option", "value", "ending"),
    [
        ("--filters", "cbf,qp", "must name some of none, cbf; unknown: qp"),
        ("--family", ",", "it names none"),
    ],
)
def test_bench_avoidance_refuses_an_unknown_or_empty_list(option, value, ending):
    from .test_cli import run_cli

    done = run_cli("bench", "avoidance", "--runs", "1", option, value)
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert line == f"error: {option}: {value}: " + (
        ending if ending.startswith("must") else f"must name some of {_FAMILIES}; {ending}"
    )
