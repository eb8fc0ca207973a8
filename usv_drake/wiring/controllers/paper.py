"""The paper's controllers, the default pair ``paper``.

Goal attraction for the leader, consensus on formation slots for the followers, both with
obstacle repulsion and the scenario's escape.

Registered with :func:`usv_drake.register_controllers`, as a user's pair is.
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake.model.formation_reshape import column_ranks
from usv_drake.model.guidance import PLANNERS, GuidanceParams
from usv_drake.scenario.controller import ControllerPair, register_controllers
from usv_drake.scenario.schema import Scenario
from usv_drake.systems.follower import FollowerController, FollowerParams
from usv_drake.systems.leader import LeaderController, LeaderGuidance, LeaderParams, Reshape
from usv_drake.systems.vectorized_fleet import FleetFollowerController, FleetFollowerParams


def guidance_margin(scenario: Scenario) -> float:
    """``guidance.margin``, or unset, the repulsion's reach beyond a hull (at least 0.1 m).

    A path whose centre line keeps ``ρ₀`` from every surface meets no repulsion: where
    the water is that wide, the field does not push the leader off its path, nor stop
    it at the mouth of a passage with repulsion from both sides.
    """
    margin = scenario.guidance.margin
    if margin is not None:
        return margin
    return max(0.1, scenario.influence_range - scenario.hull_radius)


def guidance_params(scenario: Scenario) -> GuidanceParams:
    """The guidance's parameters: the clearances from the fleet's hulls and formation.

    The narrow clearance is a hull's radius and the margin; with ``footprint: formation``
    the wide one adds the formation's radius, its largest offset from the leader.
    """
    g = scenario.guidance
    sensed = g.sensor_range
    narrow = scenario.hull_radius + guidance_margin(scenario)
    offsets = scenario.offsets - scenario.offsets[scenario.leader_index]
    radius = float(np.sqrt(offsets[:, 0] * offsets[:, 0] + offsets[:, 1] * offsets[:, 1]).max())
    wide = (narrow + radius,) if g.footprint == "formation" and radius > 0.0 else ()
    return GuidanceParams(
        planner=g.planner,
        look_ahead=g.look_ahead,
        switch_radius=g.switch_radius,
        clearances=(*wide, narrow),
        narrow_cost=g.narrow_cost,
        horizon=g.horizon,
        replan_period=g.replan_period,
        max_waypoints=g.max_waypoints,
        sensing_range=scenario.sensing.detection_range if sensed is None else sensed,
    )


def reshapes(scenario: Scenario) -> bool:
    """Whether the leader's guidance reshapes the formation (a column where it is narrow)."""
    g = scenario.guidance
    return (
        PLANNERS[g.planner].guides
        and g.reshape == "column"
        and len(guidance_params(scenario).clearances) == 2
    )


def leader_guidance(scenario: Scenario) -> LeaderGuidance | None:
    """What the leader's guidance needs, or ``None`` without a planner.

    With ``reshape: column``, the column forms where the path ahead is narrow: ahead as
    far as the leader sails, at its cruising speed ``K_N d_max``, while an offset moves
    the formation's diameter at ``v_max Δt`` a step, plus one spacing.
    """
    if not PLANNERS[scenario.guidance.planner].guides:
        return None
    params = guidance_params(scenario)
    start = scenario.initial_poses[scenario.leader_index, :2]
    reshape = None
    if reshapes(scenario):
        offsets = scenario.offsets - scenario.offsets[scenario.leader_index]
        heading = np.asarray(scenario.goal, dtype=float) - start
        max_step = scenario.limits.max_speed * scenario.time_step
        radius = params.clearances[0] - params.clearances[1]
        cruise = scenario.gains.goal * scenario.gains.saturation_length
        spacing = scenario.guidance.column_spacing
        reshape = Reshape(
            offsets=offsets,
            ranks=column_ranks(offsets, scenario.leader_index, heading),
            spacing=spacing,
            ahead=2.0 * radius / max_step * scenario.time_step * cruise + spacing,
            needed=params.clearances[0],
            max_step=max_step,
        )
    return LeaderGuidance(
        params=params,
        start=(float(start[0]), float(start[1])),
        obstacles=scenario.obstacle_array,
        tracks=scenario.obstacle_tracks if scenario.has_moving_obstacles else None,
        reshape=reshape,
    )


def leader_params(scenario: Scenario) -> LeaderParams:
    """The leader controller's parameters (the same in both fleet modes)."""
    gains = scenario.gains
    return LeaderParams(
        goal=tuple(scenario.goal),
        goal_gain=gains.goal,
        saturation_length=gains.saturation_length,
        repulsion_weight=gains.repulsion,
        law=scenario.avoidance.law,
        repulsion=scenario.repulsion_params,
        escape=scenario.escape.strategy,
        stall_speed=scenario.escape.stall_speed,
        min_goal_distance=scenario.escape.min_goal_distance,
        seed=scenario.seed,
        guidance=leader_guidance(scenario),
    )


def follower_params(scenario: Scenario, index: int) -> FollowerParams:
    """Follower ``index``'s parameters: its slot, its neighbours and the gains."""
    topology = scenario.topology
    names = scenario.names
    offsets = scenario.offsets
    gains = scenario.gains
    neighbours = topology.neighbours(index)
    return FollowerParams(
        offset=tuple(offsets[index]),
        neighbour_names=tuple(names[j] for j in neighbours),
        neighbour_offsets=tuple(tuple(offsets[j]) for j in neighbours),
        neighbour_weights=tuple(float(topology.adjacency[index, j]) for j in neighbours),
        consensus_gain=gains.consensus,
        leader_feedforward=gains.leader_feedforward,
        saturation_length=gains.saturation_length,
        repulsion_weight=gains.repulsion,
        law=scenario.avoidance.law,
        repulsion=scenario.repulsion_params,
        goal=tuple(np.asarray(scenario.goal, dtype=float) + offsets[index]),
        max_speed=scenario.limits.max_speed,
        max_acceleration=scenario.limits.max_acceleration,
        time_step=scenario.time_step,
        escape=scenario.escape.strategy,
        stall_speed=scenario.escape.stall_speed,
        min_slot_distance=scenario.escape.min_goal_distance,
        reshape_rows=(index, tuple(neighbours), len(names)) if reshapes(scenario) else None,
    )


def paper_leader(scenario: Scenario, index: int, sensor_size: int) -> LeafSystem:
    """The leader's controller (:class:`usv_drake.systems.LeaderController`)."""
    return LeaderController(leader_params(scenario), sensor_size, scenario.time_step)


def paper_follower(scenario: Scenario, index: int, sensor_size: int) -> LeafSystem:
    """Follower ``index``'s controller (:class:`usv_drake.systems.FollowerController`)."""
    return FollowerController(follower_params(scenario, index), sensor_size)


def fleet_follower_params(scenario: Scenario, **rows) -> FleetFollowerParams:
    """The vectorised followers' parameters, shared by the fleet and the batch.

    ``rows`` (leader, offsets, adjacency, goals, …) say who and where; the gains, limits,
    law and escape come from ``scenario``.
    """
    gains = scenario.gains
    return FleetFollowerParams(
        **rows,
        consensus_gain=gains.consensus,
        leader_feedforward=gains.leader_feedforward,
        saturation_length=gains.saturation_length,
        repulsion_weight=gains.repulsion,
        law=scenario.avoidance.law,
        repulsion=scenario.repulsion_params,
        max_speed=scenario.limits.max_speed,
        max_acceleration=scenario.limits.max_acceleration,
        time_step=scenario.time_step,
        escape=scenario.escape.strategy,
        stall_speed=scenario.escape.stall_speed,
        min_slot_distance=scenario.escape.min_goal_distance,
        reshape=reshapes(scenario),
    )


def paper_fleet_followers(scenario: Scenario) -> LeafSystem:
    """Every follower's controller in one system, for the vectorised fleet."""
    offsets = scenario.offsets
    adjacency = scenario.topology.adjacency.copy()
    adjacency[scenario.leader_index] = 0.0  # a named leader's own row is ignored
    return FleetFollowerController(
        fleet_follower_params(
            scenario,
            leader=scenario.leader_index,
            offsets=offsets,
            adjacency=adjacency,
            goals=np.asarray(scenario.goal, dtype=float) + offsets,
        )
    )


#: The paper's pair, the default ``controller``.
PAPER = register_controllers(
    ControllerPair(
        name="paper",
        leader=paper_leader,
        follower=paper_follower,
        fleet_followers=paper_fleet_followers,
    )
)
