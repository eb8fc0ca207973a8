"""The rule-following pair ``colregs``: a COLREGs leader, the paper's followers.

The leader gives way and stands on by the rules of the road and returns to its route by
line of sight (:class:`usv_drake.systems.colregs_leader.ColregsLeaderController`); the
followers keep the formation by the paper's consensus law, with its repulsion, as in the
pair ``paper``. A safety filter (``safety.filter: cbf``) stays the last layer.
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake.model.colregs_avoidance import ColregsParams
from usv_drake.model.moving_obstacles import make_tracks
from usv_drake.scenario.controller import ControllerPair, register_controllers
from usv_drake.scenario.schema import ColregsConfig, Scenario
from usv_drake.systems.colregs_leader import ColregsLeaderController
from usv_drake.wiring.controllers.paper import paper_fleet_followers, paper_follower

#: The evaluator's full-size ranges (m) the defaults scale: detection (r_colregs_2_max),
#: close quarters (r_colregs_3_max) and the preferred CPA (r_pref).
DETECTION, CLOSE_QUARTERS, PREFERRED_CPA = 2500.0, 1100.0, 190.0


def formation_radius(scenario: Scenario) -> float:
    """How far the farthest follower's slot lies from the leader, plus a hull (m)."""
    offsets = scenario.offsets
    reach = np.sqrt(offsets[:, 0] * offsets[:, 0] + offsets[:, 1] * offsets[:, 1])
    return float(np.max(reach, initial=0.0)) + scenario.hull_radius


def colregs_params(scenario: Scenario) -> ColregsParams:
    """The leader's parameters from the scenario's ``colregs`` block (or its defaults)."""
    c = scenario.colregs or ColregsConfig()
    scale = c.length_scale
    leader = scenario.vessels[scenario.leader_index]
    passing = c.passing_distance
    if passing is None:
        passing = 1.25 * PREFERRED_CPA * scale
    offsets = [float(o) for o in c.course_offsets]
    factors = [float(f) for f in c.speed_factors]
    # The route's behaviour comes first: no offset, full speed.
    offsets = [0.0] + [o for o in offsets if o != 0.0]
    factors = [1.0] + [f for f in factors if f != 1.0]
    return ColregsParams(
        route_start=(float(leader.pose[0]), float(leader.pose[1])),
        goal=(float(scenario.goal[0]), float(scenario.goal[1])),
        cruise_speed=c.cruise_speed,
        goal_gain=scenario.gains.goal,
        detection_range=c.detection_range or DETECTION * scale,
        passing_distance=passing + formation_radius(scenario),
        horizon=c.horizon,
        course_offsets=tuple(offsets),
        speed_factors=tuple(factors),
        lookahead=c.lookahead,
        stand_on_range=c.stand_on_range or CLOSE_QUARTERS * scale,
    )


def colregs_leader(scenario: Scenario, index: int, sensor_size: int) -> LeafSystem:
    """The leader's controller, seeing the scenario's moving obstacles as target ships."""
    tracks = scenario.obstacle_tracks
    moving = np.flatnonzero(tracks.moving)
    targets = make_tracks(
        tracks.start[moving],
        tracks.radius[moving],
        velocities=tracks.velocity[moving],
        waypoints=[tracks.waypoints[k, 1:] if tracks.speed[k] > 0.0 else None for k in moving],
        speeds=tracks.speed[moving],
        cyclic=tracks.cyclic[moving],
    )
    period = (scenario.colregs or ColregsConfig()).decision_period
    return ColregsLeaderController(colregs_params(scenario), targets, scenario.time_step, period)


#: The rule-following pair.
COLREGS = register_controllers(
    ControllerPair(
        name="colregs",
        leader=colregs_leader,
        follower=paper_follower,
        fleet_followers=paper_fleet_followers,
    )
)
