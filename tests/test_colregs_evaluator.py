"""The COLREGs evaluator on hand-built tracks whose scores are worked out by hand.

Full-size ships at 10 m/s, sampled every second, with the default (colav-simulator)
thresholds: detection at 2500 m, close quarters at 1100 m, preferred CPA 190 m. Each
expected score is written from the geometry, not from the evaluator: a pass at or beyond
the preferred CPA has S_safety = 1, and the give-way score is S_safety (1 - P_delay)
(1 - P_na) minus the rule penalties, with P_delay = (r_detect - r_manoeuvre) /
(r_detect - r_cpa).
"""

import json
import math

import numpy as np
import pytest

from usv_drake.analysis.colregs_evaluator import ShipTrack, evaluate_tracks
from usv_drake.analysis.colregs_params import EvaluatorParams
from usv_drake.cli.main import main
from usv_drake.model.colregs_encounters import (
    CROSSING_GIVE_WAY,
    CROSSING_STAND_ON,
    HEAD_ON,
    OVERTAKEN,
    OVERTAKING,
    bearing_and_contact_angle,
    classify,
)
from usv_drake.model.colregs_encounters import EncounterThresholds as Thresholds

T = np.arange(0.0, 601.0)
ROOT2 = math.sqrt(2.0)


def track(name, start, legs):
    """A track from ``start`` along ``legs`` [(t_from, (vx, vy))]: velocity changes at t_from."""
    velocity = np.zeros((len(T), 2))
    for t_from, v in legs:
        velocity[T >= t_from] = v
    position = np.zeros((len(T), 2))
    position[0] = start
    for k in range(1, len(T)):
        position[k] = position[k - 1] + velocity[k - 1] * (T[k] - T[k - 1])
    return ShipTrack(name, position, velocity)


NORTH, EAST, WEST, SOUTH = (0.0, 10.0), (10.0, 0.0), (-10.0, 0.0), (0.0, -10.0)
NORTH_EAST = (5.0 * ROOT2, 5.0 * ROOT2)
NORTH_WEST = (-5.0 * ROOT2, 5.0 * ROOT2)


def evaluate(own, target):
    result = evaluate_tracks(T, [own], [target], EvaluatorParams())
    return result, result.encounters[0]


def test_clean_starboard_pass_head_on():
    # Head on, 6 km apart, closing at 20 m/s: detected at t = 175 s (2500 m); a 90° turn to
    # starboard at t = 180 s (2400 m). CPA at t = 300 s, 1200√2 m, target on the port quarter.
    own = track("own", (0.0, 0.0), [(0, NORTH), (180, EAST)])
    target = track("target", (0.0, 6000.0), [(0, SOUTH)])
    result, e = evaluate(own, target)
    assert e.encounter == HEAD_ON and e.duty == "give_way" and e.risk
    assert e.detection_time == 175.0 and e.manoeuvre_time == 180.0
    assert e.cpa_distance == pytest.approx(1200.0 * ROOT2, rel=1e-12)
    assert e.cpa_time == pytest.approx(300.0, abs=1e-9)
    assert e.turn == "starboard" and e.starboard and e.apparent and e.timely
    assert e.largest_starboard_change == pytest.approx(90.0, abs=1e-9)
    assert not e.collision and not e.near_miss and e.passed and result.passed
    expected = 1.0 * (1.0 - 100.0 / (2500.0 - 1200.0 * ROOT2))
    assert e.rule_score == pytest.approx(expected, rel=1e-12)
    assert result.score == e.rule_score


def test_clean_starboard_pass_crossing():
    # Target on the starboard bow on a collision course (they would meet at (0, 3000) at
    # t = 300 s). Detected at t = 124 s (1760√2 m), 90° starboard at t = 130 s (1700√2 m):
    # the own ship passes astern, CPA 1700 m with the target due north.
    own = track("own", (0.0, 0.0), [(0, NORTH), (130, EAST)])
    target = track("target", (3000.0, 3000.0), [(0, WEST)])
    _, e = evaluate(own, target)
    assert e.encounter == CROSSING_GIVE_WAY
    assert e.bearing_at_detection == pytest.approx(45.0, abs=1e-9)
    assert e.detection_range == pytest.approx(1760.0 * ROOT2, rel=1e-12)
    assert e.cpa_distance == pytest.approx(1700.0, rel=1e-12)
    assert e.crossed_ahead is False and e.passed
    expected = 1.0 - (1760.0 * ROOT2 - 1700.0 * ROOT2) / (1760.0 * ROOT2 - 1700.0)
    assert e.rule_score == pytest.approx(expected, rel=1e-12)


def test_port_turn_crossing_ahead():
    # The same crossing, but a 45° turn to port at t = 130 s: the own ship crosses the
    # target's course ahead of it. Penalties: non-starboard 0.4 and crossing ahead 0.5.
    own = track("own", (0.0, 0.0), [(0, NORTH), (130, NORTH_WEST)])
    target = track("target", (3000.0, 3000.0), [(0, WEST)])
    _, e = evaluate(own, target)
    # After the turn the relative position is (1700, 1700) + v τ with v = (-10 + 5√2, -5√2).
    r0 = np.array([1700.0, 1700.0])
    v = np.array([-10.0 + 5.0 * ROOT2, -5.0 * ROOT2])
    tau = -(r0 @ v) / (v @ v)
    cpa = float(np.linalg.norm(r0 + v * tau))
    assert e.cpa_distance == pytest.approx(cpa, rel=1e-9)
    assert e.turn == "port" and e.starboard is False and e.crossed_ahead is True
    assert e.apparent and e.timely and not e.passed
    assert "turned to port" in e.failures and "crossed ahead" in e.failures
    delay = (1760.0 * ROOT2 - 1700.0 * ROOT2) / (1760.0 * ROOT2 - cpa)
    assert e.rule_score == pytest.approx(1.0 - delay - 0.4 - 0.5, rel=1e-9)


def test_late_turn():
    # The same crossing, 90° to starboard only at t = 230 s (700√2 m, inside 1100 m).
    # CPA at t = 265 s, 700 m, the target due north of the own ship.
    own = track("own", (0.0, 0.0), [(0, NORTH), (230, EAST)])
    target = track("target", (3000.0, 3000.0), [(0, WEST)])
    _, e = evaluate(own, target)
    assert e.cpa_distance == pytest.approx(700.0, rel=1e-12)
    assert e.cpa_time == pytest.approx(265.0, abs=1e-9)
    assert e.starboard and e.apparent and e.timely is False
    assert e.failures == ["late"] and not e.passed
    delay = (1760.0 * ROOT2 - 700.0 * ROOT2) / (1760.0 * ROOT2 - 700.0)
    assert e.rule_score == pytest.approx(1.0 - delay, rel=1e-12)


def test_stand_on_vessel_that_turns_early():
    # Target on the port bow: the own ship stands on. It turns 45° to starboard at t = 130 s,
    # still in stage 2 (1700√2 m > 1100 m): the full course penalty 0.5 · 1.
    own = track("own", (0.0, 0.0), [(0, NORTH), (130, NORTH_EAST)])
    target = track("target", (-3000.0, 3000.0), [(0, EAST)])
    _, e = evaluate(own, target)
    assert e.encounter == CROSSING_STAND_ON and e.duty == "stand_on"
    assert e.cpa_distance > 190.0 and e.safety_score == 1.0
    assert e.stood_on is False and e.failures == ["did not stand on"]
    assert e.rule_score == 0.5


def test_stand_on_vessel_that_stands_on():
    own = track("own", (0.0, 0.0), [(0, NORTH)])
    target = track("target", (-3000.0, 3000.0), [(0, EAST), (200, (10.0, -10.0))])
    _, e = evaluate(own, target)
    assert e.duty == "stand_on" and e.stood_on and e.passed and e.rule_score == 1.0


def test_collision():
    own = track("own", (0.0, 0.0), [(0, NORTH)])
    target = track("target", (0.0, 6000.0), [(0, SOUTH)])
    result, e = evaluate(own, target)
    assert e.cpa_distance == 0.0 and e.cpa_time == pytest.approx(300.0, abs=1e-9)
    assert e.collision and not e.near_miss
    assert e.failures == ["collision", "no manoeuvre", "no starboard turn"]
    assert e.safety_score == 0.0 and e.rule_score == 0.0
    assert result.count("collision") == 1 and not result.passed


def test_stand_on_excused_by_a_give_way_duty():
    # A crosser from port (stand on) and one from starboard (give way) at once: the turn
    # to starboard for the second is owed, so the first keeps gamma_c = 0.2 of its penalty.
    own = track("own", (0.0, 0.0), [(0, NORTH), (130, NORTH_EAST)])
    port = track("port", (-3000.0, 3000.0), [(0, EAST)])
    starboard = track("starboard", (3100.0, 3000.0), [(0, WEST)])
    result = evaluate_tracks(T, [own], [port, starboard])
    stand_on = result.encounters[0]
    assert stand_on.excused_by_give_way and stand_on.passed
    assert stand_on.rule_score == pytest.approx(1.0 - 0.2 * 0.5, rel=1e-15)


def _near_the_head_on_edge():
    """A leader meeting a ship 4° off the head-on line, and a follower 100 m abeam to
    starboard: both turn 90° to starboard at t = 180 s."""
    heading = math.radians(-90.0 + 8.0)  # south, 8° toward east: meets the leader at t = 300 s
    velocity = (10.0 * math.cos(heading), 10.0 * math.sin(heading))
    start = (-300.0 * velocity[0], 3000.0 - 300.0 * velocity[1])
    leader = track("leader", (0.0, 0.0), [(0, NORTH), (180, EAST)])
    follower = track("follower", (100.0, -50.0), [(0, NORTH), (180, EAST)])
    return leader, follower, track("T1", start, [(0, velocity)])


def test_a_formation_owes_the_leaders_duty_to_each_target():
    # At detection the leader sees the ship at β = 356°, α = 4° (head-on, give way); the
    # follower, 100 m to starboard, at β = 353.84°, α = 1.84°: a crossing from port, in which
    # it alone would stand on. The formation gives way as one.
    leader, follower, target = _near_the_head_on_edge()
    result = evaluate_tracks(T, [leader, follower], [target])
    ruling, own = result.encounters
    assert ruling.bearing_at_detection == pytest.approx(356.0, abs=1e-9)
    assert own.bearing_at_detection == pytest.approx(353.84, abs=0.01)
    assert own.contact_angle_at_detection == pytest.approx(1.84, abs=0.01)
    assert ruling.encounter == own.encounter == HEAD_ON and own.duty == "give_way"
    assert own.starboard and own.apparent and own.timely and result.passed
    # Each vessel classified from its own geometry: the follower "did not stand on".
    each = EvaluatorParams(formation_encounter=False)
    result = evaluate_tracks(T, [leader, follower], [target], each)
    assert result.encounters[1].encounter == CROSSING_STAND_ON
    assert result.encounters[1].failures == ["did not stand on"] and not result.passed
    # The duty is the leader's, whichever vessel is listed first.
    result = evaluate_tracks(T, [follower, leader], [target], leader=1)
    assert [e.encounter for e in result.encounters] == [HEAD_ON, HEAD_ON] and result.passed
    with pytest.raises(ValueError, match="leader 2"):
        evaluate_tracks(T, [follower, leader], [target], leader=2)


def test_scaled_params_scale_distances_only():
    p = EvaluatorParams().scaled(0.05)
    assert p.detection_range == 125.0 and p.collision == 1.5 and p.near_miss == 2.5
    assert p.course_apparent == 30.0 and p.speed_reduction_apparent == 0.5
    with pytest.raises(ValueError, match="positive"):
        EvaluatorParams().scaled(0.0)


@pytest.mark.parametrize(
    ("beta", "alpha", "expected"),
    [
        (0.0, 0.0, HEAD_ON),
        (4.0, -4.0, HEAD_ON),
        (45.0, -45.0, CROSSING_GIVE_WAY),
        (315.0, 45.0, CROSSING_STAND_ON),
        (10.0, 180.0, OVERTAKING),
        (180.0, 10.0, OVERTAKEN),
        (180.0, 100.0, "none"),
    ],
)
def test_classification_sectors(beta, alpha, expected):
    assert classify(beta, alpha, Thresholds()) == expected


def test_bearing_and_contact_angle_are_clockwise():
    # Own ship heading north (π/2), target due east heading west (π).
    beta, alpha = bearing_and_contact_angle((0.0, 0.0), math.pi / 2, (1.0, 0.0), math.pi)
    assert beta == pytest.approx(90.0) and alpha == pytest.approx(0.0, abs=1e-12)


def _write_run(folder, own, target, scale=1.0):
    """A run folder as usv-drake run writes it, from hand-built tracks."""
    columns = ["t"] + [f"usv_1.{c}" for c in ("x", "y", "theta", "vx", "vy")]
    theta = np.arctan2(own.velocity[:, 1], own.velocity[:, 0])
    rows = np.column_stack([T, own.position, theta, own.velocity])
    np.savetxt(
        folder / "trajectory.csv", rows, delimiter=",", header=",".join(columns), comments=""
    )
    columns = ["t"] + [f"ship.{c}" for c in ("x", "y", "vx", "vy")]
    rows = np.column_stack([T, target.position, target.velocity])
    np.savetxt(folder / "targets.csv", rows, delimiter=",", header=",".join(columns), comments="")
    info = {"scenario": "x", "leader": "usv_1", "hull_radius": 0.0, "length_scale": scale,
            "targets": [{"name": "ship", "radius": 0.0}]}  # fmt: skip
    (folder / "targets.json").write_text(json.dumps(info), encoding="utf-8")


def test_evaluate_colregs_command_writes_the_table(tmp_path, capsys):
    # The late turn again, written as a run folder, scaled to a tenth: same score.
    own = track("own", (0.0, 0.0), [(0, NORTH), (230, EAST)])
    target = track("target", (3000.0, 3000.0), [(0, WEST)])
    small = [ShipTrack(s.name, s.position / 10.0, s.velocity / 10.0) for s in (own, target)]
    _write_run(tmp_path, *small, scale=0.1)
    assert main(["evaluate", "colregs", str(tmp_path)]) == 0
    document = json.loads((tmp_path / "colregs.json").read_text())
    (encounter,) = document["encounters"]
    assert encounter["encounter"] == CROSSING_GIVE_WAY and encounter["failures"] == ["late"]
    delay = (1760.0 * ROOT2 - 700.0 * ROOT2) / (1760.0 * ROOT2 - 700.0)
    assert document["score"] == pytest.approx(1.0 - delay, rel=1e-9)
    text = (tmp_path / "colregs.txt").read_text()
    assert "FAIL: late" in text and text in capsys.readouterr().out
    # A second evaluation does not overwrite the first without --force.
    assert main(["evaluate", "colregs", str(tmp_path)]) == 2
    assert main(["evaluate", "colregs", str(tmp_path), "--force"]) == 0


def test_evaluate_colregs_refuses_a_folder_without_targets(tmp_path, capsys):
    own = track("own", (0.0, 0.0), [(0, NORTH)])
    _write_run(tmp_path, own, own)
    (tmp_path / "targets.json").unlink()
    (tmp_path / "targets.csv").unlink()
    assert main(["evaluate", "colregs", str(tmp_path)]) == 2
    assert "no targets.csv" in capsys.readouterr().err
    assert main(["evaluate", "colregs", str(tmp_path / "nothing")]) == 2


def test_evaluate_colregs_refuses_a_leader_that_is_not_a_vessel(tmp_path, capsys):
    own = track("own", (0.0, 0.0), [(0, NORTH)])
    target = track("target", (3000.0, 3000.0), [(0, WEST)])
    _write_run(tmp_path, own, target)
    info = json.loads((tmp_path / "targets.json").read_text())
    info["leader"] = "usv_9"
    (tmp_path / "targets.json").write_text(json.dumps(info), encoding="utf-8")
    assert main(["evaluate", "colregs", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "targets.json" in err and "leader" in err and "usv_9" in err
    assert len(err.strip().splitlines()) == 1
