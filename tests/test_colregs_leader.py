"""The rule-following leader's decision (scenario-based MPC) on encounters built by hand."""

import math

import pytest

from usv_drake.model.colregs_avoidance import (
    NO_DUTY,
    UNSEEN,
    ColregsParams,
    Target,
    behaviour_command,
    choose_behaviour,
    latch_duties,
    los_course,
)
from usv_drake.model.colregs_encounters import CROSSING_GIVE_WAY, CROSSING_STAND_ON, HEAD_ON
from usv_drake.scenario.loading import load_scenario
from usv_drake.wiring.controllers.colregs import colregs_params

# The Imazu scale: 0.5 m/s, detection at 125 m, stand on until 55 m, pass at 15 m.
P = ColregsParams(
    route_start=(0.0, 0.0),
    goal=(0.0, 1000.0),
    cruise_speed=0.5,
    goal_gain=0.25,
    detection_range=125.0,
    passing_distance=15.0,
    horizon=400.0,
    course_offsets=(0.0, 15.0, 30.0, 45.0, 60.0, 90.0, -15.0, -30.0),
    speed_factors=(1.0, 0.5),
    lookahead=20.0,
    stand_on_range=55.0,
)
NORTH = (0.0, 0.5)


def decide(target, position=(0.0, 100.0)):
    duties = latch_duties(position, NORTH, [target], [UNSEEN], P)
    return duties[0], choose_behaviour(position, NORTH, P.behaviours[0], [target], duties, P)


def test_head_on_gives_way_to_starboard_by_an_apparent_turn():
    duty, (offset, factor) = decide(Target(0.0, 220.0, 0.0, -0.5))
    assert duty == HEAD_ON
    assert offset >= 40.0 and factor == 1.0


def test_crossing_from_starboard_gives_way_to_starboard():
    # On a collision course: both reach (0, 170) at t = 140 s.
    duty, (offset, _) = decide(Target(70.0, 170.0, -0.5, 0.0), position=(0.0, 100.0))
    assert duty == CROSSING_GIVE_WAY and offset >= 40.0


def test_a_fine_crossing_from_starboard_is_given_way_by_a_turn_not_by_slowing_alone():
    # A ship 20° on the starboard bow crossing at a fine angle (a random encounter of the
    # benchmark): halving the speed lets it pass ahead at less risk than any turn does at
    # first, but the evaluator asks a starboard manoeuvre in a crossing, so slowing alone
    # costs a broken rule as a port turn does.
    target = Target(42.79, 125.05, -0.3067, -0.3281)
    duty, (offset, factor) = decide(target, position=(0.0, 8.8))
    assert duty == CROSSING_GIVE_WAY
    assert offset > 0.0 and factor == 1.0


def test_crossing_from_port_stands_on_beyond_the_stand_on_range():
    duty, behaviour = decide(Target(-70.0, 170.0, 0.5, 0.0), position=(0.0, 100.0))
    assert duty == CROSSING_STAND_ON and behaviour == (0.0, 1.0)


def test_crossing_from_port_acts_to_starboard_when_close_and_the_other_does_not():
    position = (0.0, 100.0)
    target = Target(-30.0, 130.0, 0.5, 0.0)
    behaviour = choose_behaviour(position, NORTH, P.behaviours[0], [target], [CROSSING_STAND_ON], P)
    assert behaviour[0] > 0.0 or behaviour[1] < 1.0


def test_a_target_that_passes_clear_owes_nothing_and_the_route_is_kept():
    duty, behaviour = decide(Target(100.0, 150.0, 0.0, 0.5))
    assert duty == NO_DUTY and behaviour == (0.0, 1.0)


def test_line_of_sight_steers_back_to_the_route():
    # 20 m east of a route north, lookahead 20 m: 45° to port of the route, i.e. north-west.
    assert los_course((20.0, 50.0), P) == pytest.approx(math.pi / 2 + math.pi / 4, rel=1e-12)
    vx, vy = behaviour_command((20.0, 50.0), (0.0, 1.0), P)
    assert vx == pytest.approx(-0.5 / math.sqrt(2.0)) and vy == pytest.approx(0.5 / math.sqrt(2.0))
    # Off the route, an offset keeps its size from the route's direction.
    vx, vy = behaviour_command((20.0, 50.0), (90.0, 1.0), P)
    assert vx == pytest.approx(0.5) and vy == pytest.approx(0.0, abs=1e-12)


def test_imazu_scenario_params():
    scenario = load_scenario("scenarios/imazu/imazu01.yaml")
    p = colregs_params(scenario)
    assert p.detection_range == pytest.approx(125.0) and p.stand_on_range == pytest.approx(55.0)
    assert p.passing_distance == pytest.approx(1.25 * 9.5 + 3.0 + 0.25)
    assert p.behaviours[0] == (0.0, 1.0)
