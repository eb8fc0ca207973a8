"""A rule-following leader: scenario-based MPC over course and speed offsets, with LOS return.

The method is the scenario-based model predictive control of Johansen, Perez and
Cristofaro (2016, IEEE Trans. Intelligent Transportation Systems 17(12)): a few control
behaviours (course offsets from the route and speed factors) are each predicted over a
horizon against every target ship held at its course and speed, and the behaviour of least
cost is sailed. Here the cost is:

- a collision risk: for every target whose predicted CPA lies within the horizon and
  closer than the passing distance, the shortfall ``(D - dcpa) / D``, weighted by
  :attr:`ColregsParams.risk_weight`;
- the rules (weighted by :attr:`ColregsParams.rule_weight`), for each target classified
  by :mod:`usv_drake.model.colregs_encounters` at the leader's present course:

  - give way (head-on, crossing from starboard, overtaking): a turn to port (of the route,
    or of the present course: no return to the route while giving way), a turn to
    starboard smaller than the readily apparent ``apparent_change`` (Rule 8), slowing
    without a turn in a head-on or crossing encounter (the evaluator's starboard
    manoeuvre, as in its ``gamma_non_starboard``; an overtaking ship may pass either side
    and may slow), a CPA
    closer than the passing distance however far ahead it lies (early action, Rule 16),
    or passing ahead of the target at its CPA (Rule 15) cost; a head-on target must pass
    port to port (Rule 14);
  - stand on (crossing from port, being overtaken): while the target is farther than the
    stand-on range, any behaviour but the route's costs (Rule 17(a)(i)); closer, the
    leader may act (17(a)(ii)), and a turn to port costs (17(c));
- a small cost of leaving the route, of slowing, and of changing from one manoeuvre to
  another (so the choice does not chatter; going back to the route costs nothing, so the
  leader returns as soon as the route is clear).

Behaviour 0 (offset 0, full speed) is the route itself: line-of-sight guidance back to the
straight line from the route's start to the goal, ``χ = π_p - atan(e / Δ)``. A non-zero
offset ``o`` sails the course ``π_p - o`` (starboard positive), so a manoeuvre keeps its
size while the leader is off the route. Everything is Python floats with
:mod:`usv_drake.model.ieee_math`, so the per-vessel and any other caller agree.
"""

import math
from dataclasses import dataclass

from usv_drake.model import ieee_math
from usv_drake.model.colregs_encounters import (
    DEGREES,
    GIVE_WAY_TYPES,
    HEAD_ON,
    OVERTAKING,
    STAND_ON_TYPES,
    EncounterThresholds,
    bearing_and_contact_angle,
    classify,
)


@dataclass(frozen=True)
class ColregsParams:
    """The rule-following leader's parameters (scenario units: m, s, degrees for offsets).

    Attributes:
        route_start: The route's first point ``(x, y)``.
        goal: Its last point, where the leader stops.
        cruise_speed: Speed along the route (m/s).
        goal_gain: Near the goal the speed is at most ``goal_gain · distance``.
        detection_range: Targets closer than this are weighed (m).
        passing_distance: CPA kept from every target (m), the formation's radius included.
        horizon: Prediction horizon (s).
        course_offsets: Course offsets considered (degrees, starboard positive); the first
            must be 0 (the route).
        speed_factors: Speed factors considered; the first must be 1.
        lookahead: LOS lookahead distance ``Δ`` (m).
        stand_on_range: A stand-on leader keeps its course and speed until the target is
            this close (m).
        apparent_change: Smallest course change it makes when giving way (degrees): the
            evaluator's readily apparent 30° and a margin for the followers' lag.
        risk_weight: Weight of the collision risk.
        rule_weight: Weight of a rule broken.
        deviation_weight: Weight of the course offset (per 90°).
        slowing_weight: Weight of slowing (per unit of speed factor given up).
        change_weight: Weight of changing the behaviour from the last step's.
        stand_on_weight: Weight of acting while standing on in stage 2: more than any risk,
            so the leader stands on until the stand-on range.
        thresholds: The encounter sectors.
    """

    route_start: tuple[float, float]
    goal: tuple[float, float]
    cruise_speed: float
    goal_gain: float
    detection_range: float
    passing_distance: float
    horizon: float
    course_offsets: tuple[float, ...]
    speed_factors: tuple[float, ...]
    lookahead: float
    stand_on_range: float
    apparent_change: float = 40.0
    risk_weight: float = 10.0
    rule_weight: float = 5.0
    deviation_weight: float = 0.2
    slowing_weight: float = 0.5
    change_weight: float = 0.3
    stand_on_weight: float = 100.0
    thresholds: EncounterThresholds = EncounterThresholds()

    @property
    def behaviours(self) -> tuple[tuple[float, float], ...]:
        """Every ``(course offset, speed factor)`` pair; the route's first."""
        return tuple((o, f) for f in self.speed_factors for o in self.course_offsets)


@dataclass(frozen=True)
class Target:
    """A target ship as the leader sees it (AIS: position and velocity)."""

    x: float
    y: float
    vx: float
    vy: float


def path_angle_and_error(position: tuple[float, float], p: ColregsParams) -> tuple[float, float]:
    """The route's direction ``π_p`` (rad) and the cross-track error ``e`` (m, left positive)."""
    dx, dy = p.goal[0] - p.route_start[0], p.goal[1] - p.route_start[1]
    angle = ieee_math.atan2(dy, dx)
    length = math.sqrt(dx * dx + dy * dy)
    if length == 0.0:
        return angle, 0.0
    rx, ry = position[0] - p.route_start[0], position[1] - p.route_start[1]
    return angle, (dx * ry - dy * rx) / length


def los_course(position: tuple[float, float], p: ColregsParams) -> float:
    """Line-of-sight course back to the route: ``π_p - atan(e / Δ)`` (rad)."""
    angle, error = path_angle_and_error(position, p)
    return angle - ieee_math.atan2(error, p.lookahead)


def _candidate_velocity(
    position: tuple[float, float], offset: float, factor: float, p: ColregsParams
) -> tuple[float, float]:
    """The velocity of behaviour ``(offset, factor)``: LOS for offset 0, else ``π_p - o``."""
    if offset == 0.0:
        course = los_course(position, p)
    else:
        angle, _ = path_angle_and_error(position, p)
        course = angle - offset / DEGREES
    gx, gy = p.goal[0] - position[0], p.goal[1] - position[1]
    speed = ieee_math.minimum(factor * p.cruise_speed, p.goal_gain * math.sqrt(gx * gx + gy * gy))
    return speed * ieee_math.cos(course), speed * ieee_math.sin(course)


def _cpa(rx: float, ry: float, vx: float, vy: float) -> tuple[float, float]:
    """DCPA and TCPA (≥ 0) of relative position ``r`` and relative velocity ``v``."""
    speed_squared = vx * vx + vy * vy
    tcpa = 0.0
    if speed_squared > 0.0:
        tcpa = ieee_math.maximum(-(rx * vx + ry * vy) / speed_squared, 0.0)
    cx, cy = rx + vx * tcpa, ry + vy * tcpa
    return math.sqrt(cx * cx + cy * cy), tcpa


#: The leader is under way, and classifies what it sees, from this share of its cruise on.
UNDER_WAY = 0.9

#: A target's duty before it is first seen; once seen, its encounter type (a duty) or
#: :data:`NO_DUTY` when there was no risk of collision at first detection.
UNSEEN, NO_DUTY = "unseen", "none"


def latch_duties(
    position: tuple[float, float],
    velocity: tuple[float, float],
    targets: list[Target],
    duties: list[str],
    p: ColregsParams,
) -> list[str]:
    """Each target's duty, fixed when it is first within the detection range.

    The encounter is classified once, at first detection once under way (at 0.9 of the
    cruise speed; turning changes the bearings, not the duty): its type when the
    straight-line CPA on the present course is closer than the passing distance (risk of
    collision, Rule 7), :data:`NO_DUTY` otherwise.
    """
    speed = math.sqrt(velocity[0] * velocity[0] + velocity[1] * velocity[1])
    latched = list(duties)
    if not speed >= UNDER_WAY * p.cruise_speed:
        return latched  # gathering way: the rules speak of a ship's course and speed
    course = ieee_math.atan2(velocity[1], velocity[0])
    for k, target in enumerate(targets):
        if latched[k] != UNSEEN:
            continue
        rx, ry = target.x - position[0], target.y - position[1]
        if math.sqrt(rx * rx + ry * ry) > p.detection_range:
            continue
        target_course = ieee_math.atan2(target.vy, target.vx)
        beta, alpha = bearing_and_contact_angle(
            position, course, (target.x, target.y), target_course
        )
        encounter = classify(beta, alpha, p.thresholds)
        dcpa, _ = _cpa(rx, ry, target.vx - velocity[0], target.vy - velocity[1])
        latched[k] = encounter if dcpa < p.passing_distance else NO_DUTY
    return latched


def behaviour_cost(
    position: tuple[float, float],
    velocity: tuple[float, float],
    offset: float,
    factor: float,
    previous: tuple[float, float],
    targets: list[Target],
    duties: list[str],
    p: ColregsParams,
) -> float:
    """The cost of sailing behaviour ``(offset, factor)`` from here (see the module)."""
    vx, vy = _candidate_velocity(position, offset, factor, p)
    cost = p.deviation_weight * abs(offset) / 90.0 + p.slowing_weight * (1.0 - factor)
    back_to_route = offset == 0.0 and factor == 1.0
    if (offset != previous[0] or factor != previous[1]) and not back_to_route:
        cost += p.change_weight  # hysteresis between manoeuvres; the route is always free
    active = []
    for target, duty in zip(targets, duties, strict=True):
        rx, ry = target.x - position[0], target.y - position[1]
        distance = math.sqrt(rx * rx + ry * ry)
        # Still closing on the present course: the encounter is not past and clear.
        closing = rx * (target.vx - velocity[0]) + ry * (target.vy - velocity[1]) < 0.0
        active.append(duty not in (UNSEEN, NO_DUTY) and closing and distance <= p.detection_range)
    giving_way = any(a and d in GIVE_WAY_TYPES for a, d in zip(active, duties, strict=True))
    # sin of the detectable course change (2°): a candidate more to port than this turns to
    # port, cross(v_now, v) > sin(2°) |v_now| |v|.
    port_limit = 0.03489949670250097
    speed = math.sqrt(vx * vx + vy * vy)
    speed_now = math.sqrt(velocity[0] * velocity[0] + velocity[1] * velocity[1])
    for target, duty, acting in zip(targets, duties, active, strict=True):
        if duty == UNSEEN:
            continue
        rx, ry = target.x - position[0], target.y - position[1]
        wx, wy = target.vx - vx, target.vy - vy
        dcpa, tcpa = _cpa(rx, ry, wx, wy)
        if tcpa < p.horizon and dcpa < p.passing_distance:
            cost += p.risk_weight * (p.passing_distance - dcpa) / p.passing_distance
        if not acting:
            continue
        if duty in GIVE_WAY_TYPES:
            if offset < 0.0 or 0.0 < offset < p.apparent_change:
                cost += p.rule_weight  # not to starboard, or not readily apparent
            elif offset == 0.0 and factor != 1.0 and duty != OVERTAKING:
                cost += p.rule_weight  # slowing alone: head-on and crossing need a turn
            if vy * velocity[0] - vx * velocity[1] > port_limit * speed * speed_now:
                cost += p.rule_weight  # a turn to port of the present course while giving way
            if dcpa < p.passing_distance:
                cost += p.rule_weight  # not keeping out of the way, however far (Rule 16)
            cx, cy = rx + wx * tcpa, ry + wy * tcpa  # target minus leader at the CPA
            target_speed = math.sqrt(target.vx * target.vx + target.vy * target.vy)
            if duty != HEAD_ON and target_speed > 0.0 and tcpa > 0.0:
                ahead = -(cx * target.vx + cy * target.vy) / target_speed
                if ahead > 0.0:
                    cost += p.rule_weight  # passing ahead of the target (Rules 13, 15)
            if duty == HEAD_ON and tcpa > 0.0 and vx * cy - vy * cx < 0.0:
                cost += p.rule_weight  # target on the starboard side: not port to port
        elif duty in STAND_ON_TYPES:
            distance = math.sqrt(rx * rx + ry * ry)
            if distance > p.stand_on_range and not giving_way:
                if offset != 0.0 or factor != 1.0:
                    cost += p.stand_on_weight  # keep course and speed (Rule 17(a)(i))
            elif offset < 0.0:
                cost += p.rule_weight  # acting: not to port (Rule 17(c))
    return cost


def choose_behaviour(
    position: tuple[float, float],
    velocity: tuple[float, float],
    previous: tuple[float, float],
    targets: list[Target],
    duties: list[str],
    p: ColregsParams,
) -> tuple[float, float]:
    """The behaviour ``(offset, factor)`` of least cost; ties go to the earlier one."""
    if all(d == UNSEEN for d in duties):
        return p.behaviours[0]
    best, best_cost = p.behaviours[0], math.inf
    for offset, factor in p.behaviours:
        cost = behaviour_cost(position, velocity, offset, factor, previous, targets, duties, p)
        if cost < best_cost:
            best, best_cost = (offset, factor), cost
    return best


def behaviour_command(
    position: tuple[float, float], behaviour: tuple[float, float], p: ColregsParams
) -> tuple[float, float]:
    """The velocity command of a behaviour."""
    return _candidate_velocity(position, behaviour[0], behaviour[1], p)
