"""Wiring of a batch: ``B`` scenarios with the same vessel count stepped as one diagram.

The members' fleets are stacked row after row into one vectorised fleet of ``B·N`` rows
(row ``b·N + i`` is member ``b``'s vessel ``i``) that never see or hear each other: one
:class:`usv_drake.systems.batched_plant.BatchedPlant` (per-member stop rules), one
follower sensor whose neighbour search keeps members apart, one delay line for every
member's links (block-diagonal adjacency), one
:class:`usv_drake.systems.vectorized_fleet.FleetFollowerController` for every member's
followers and one :class:`usv_drake.systems.fleet_leaders.FleetLeaders` for every
member's leader (the one sensor serves leaders too: it detects what the leader's own
sensor does, in the same order). A member's numbers are those of its scenario run alone
in vectorised mode, bit for bit (the batch tests show it).

What may differ between members: obstacles, goal, goal tolerance, initial poses, formation,
adjacency, seed, steps, stop rule, the gains and the avoidance law with its parameters.
Everything else (limits, escape, sensing, communication, time step, plant) must be equal:
:func:`batch_key` says which scenarios can share a batch.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from usv_drake.model.neighbours import NeighbourSearch
from usv_drake.scenario.schema import Avoidance, Gains, Scenario
from usv_drake.scenario.validation import require_valid
from usv_drake.systems import STATE_SIZE
from usv_drake.systems.batched_plant import BatchedPlant, MemberStop
from usv_drake.systems.fleet_leaders import FleetLeaders
from usv_drake.systems.vectorized_fleet import (
    FleetCommLink,
    FleetFollowerController,
    FleetSensor,
)
from usv_drake.wiring import controllers as _built_in_controllers  # noqa: F401 (registers)
from usv_drake.wiring.controllers.paper import PAPER, fleet_follower_params, leader_params
from usv_drake.wiring.sea import stokes_drift_of


def batch_key(scenario: Scenario) -> str | None:
    """What scenarios must share to run in one batch; ``None`` when it cannot be batched.

    Batched: the kinematic plant with the paper's controllers, and no stage between them
    (no safety filter, no ORCA), among fixed obstacles, without guidance. Two scenarios
    with equal keys can be members of one batch: what the key leaves out (the fleet, the
    field, the goal, the seed, the gains, the avoidance law) may differ.
    """
    if scenario.plant != "kinematic" or scenario.controller != PAPER.name:
        return None
    if scenario.has_moving_obstacles:  # the batch's sensors and laws see fixed rows only
        return None
    if scenario.safety.filter != "none" or scenario.avoidance.law == "orca":
        return None
    if scenario.guidance.planner != "none":  # the batch's leaders steer at their goals
        return None
    shared = dataclasses.replace(
        scenario,
        name="",
        description="",
        vessels=[],
        adjacency=[],
        leader=None,
        goal=[0.0, 0.0],
        goal_tolerance=1.0,
        obstacles=[],
        steps=1,
        stop_at_goal=True,
        seed=0,
        generate=None,
        fleet_mode="auto",
        gains=Gains(),
        avoidance=Avoidance(),
    )
    return f"{len(scenario.vessels)}|{shared!r}"


@dataclass
class Batch:
    """A batch's diagram and the handles its runner reads.

    Attributes:
        scenarios: The members, in batch order.
        diagram: The built diagram.
        plant: The batch's plant (its ``state`` and ``stopped_at`` outputs).
        leaders: Every member's leader controller.
        fleet_log: Logger of every row's state at every control step.
        draws_log: Logger of every member leader's count of escape draws (``B``).
        escape_state_log: With the ``tangent`` escape, logger of every row's escape state.
    """

    scenarios: list[Scenario]
    diagram: Diagram
    plant: BatchedPlant
    leaders: FleetLeaders
    fleet_log: VectorLogSink
    draws_log: VectorLogSink
    escape_state_log: VectorLogSink | None


def member_stop(scenario: Scenario, until_fleet_arrives: bool) -> MemberStop:
    """A scenario's stop rule as :func:`usv_drake.simulation.simulate` applies it."""
    goal = np.asarray(scenario.goal, dtype=float)
    if until_fleet_arrives:
        rule = "fleet"
    else:
        rule = "leader" if scenario.stop_at_goal else "steps"
    return MemberStop(
        steps=scenario.steps,
        rule=rule,
        slots=goal[None, :] + scenario.offsets,
        goal=goal,
        leader=scenario.leader_index,
        tolerance=scenario.goal_tolerance,
    )


def build_batch(scenarios: list[Scenario], until_fleet_arrives: bool = False) -> Batch:
    """Builds one diagram that runs every scenario side by side.

    Args:
        scenarios: Validated scenarios with equal :func:`batch_key` (not ``None``).
        until_fleet_arrives: Each member stops when its whole fleet is in its slots (as
            ``simulate(…, until_fleet_arrives=True)``) instead of on its own rule.

    Returns:
        The batch.

    Raises:
        InputError: When a scenario is not valid.
        ValueError: When the scenarios cannot share a batch.
    """
    if not scenarios:
        raise ValueError("a batch needs at least one scenario")
    for scenario in scenarios:
        require_valid(scenario)
    keys = {batch_key(s) for s in scenarios}
    if None in keys or len(keys) != 1:
        raise ValueError("these scenarios cannot share a batch (see batch_key)")
    first = scenarios[0]
    size = len(first.vessels)
    members = len(scenarios)
    dt = first.time_step
    sensing = first.sensing
    builder = DiagramBuilder()

    rows = np.arange(members * size)
    member_of = rows // size
    base = size * np.arange(members)
    leaders = base + np.array([s.leader_index for s in scenarios])
    leader_of = leaders[member_of]
    poses = np.vstack([s.initial_poses for s in scenarios])
    offsets = np.vstack([s.offsets for s in scenarios])
    goals = np.vstack([np.asarray(s.goal, dtype=float) + s.offsets for s in scenarios])
    adjacency = np.zeros((members * size, members * size))
    for b, s in enumerate(scenarios):
        adjacency[base[b] : base[b] + size, base[b] : base[b] + size] = s.topology.adjacency

    plant = builder.AddNamedSystem(
        "batch_plant",
        BatchedPlant(
            poses,
            size,
            [member_stop(s, until_fleet_arrives) for s in scenarios],
            first.limits.max_speed,
            first.limits.max_acceleration,
            dt,
            stokes_drift_of(first),
        ),
    )
    obstacles = [s.obstacle_array for s in scenarios]
    sees_vessels = np.full(members * size, sensing.followers_see_vessels)
    sees_vessels[leaders] = sensing.leader_sees_vessels
    search = NeighbourSearch(
        np.vstack(obstacles).reshape(-1, 3),
        sensing.detection_range,
        sees_vessels=sees_vessels,
        active=np.ones(members * size, dtype=bool),
        members=member_of,
        obstacle_members=np.concatenate(
            [np.full(len(o), b, dtype=np.intp) for b, o in enumerate(obstacles)]
        ),
    )
    sensors = builder.AddNamedSystem("fleet_sensors", FleetSensor(search, members * size))
    builder.Connect(plant.state_port, sensors.fleet_state_port)

    receivers, senders = np.nonzero(adjacency > 0)  # by receiver, then sender
    initial_states = np.zeros((members * size, STATE_SIZE))
    initial_states[:, :3] = poses
    links = builder.AddNamedSystem(
        "fleet_links",
        FleetCommLink(
            initial_states,
            senders,
            receivers,
            first.communication.delay_steps,
            dt,
            first.communication.range,
        ),
    )
    builder.Connect(plant.state_port, links.fleet_state_port)

    def per_row(value_of) -> list:
        """A member's value on each of its rows, member after member."""
        return [value_of(s) for s in scenarios for _ in range(size)]

    shared = fleet_follower_params(
        first,
        leader=leaders,
        leader_of=leader_of,
        offsets=offsets,
        adjacency=adjacency,
        goals=goals,
    )
    params = dataclasses.replace(
        shared,
        consensus_gain=np.array(per_row(lambda s: s.gains.consensus)),
        leader_feedforward=np.array(per_row(lambda s: s.gains.leader_feedforward)),
        saturation_length=np.array(per_row(lambda s: s.gains.saturation_length)),
        repulsion_weight=np.array(per_row(lambda s: s.gains.repulsion)),
        law=per_row(lambda s: s.avoidance.law),
        repulsion=per_row(lambda s: s.repulsion_params),
    )
    followers = builder.AddNamedSystem("followers", FleetFollowerController(params))
    builder.Connect(plant.state_port, followers.GetInputPort("fleet_state"))
    builder.Connect(links.positions_port, followers.GetInputPort("positions"))
    builder.Connect(links.delivered_port, followers.GetInputPort("delivered"))
    builder.Connect(sensors.detections_port, followers.GetInputPort("detections"))

    leader_system = builder.AddNamedSystem(
        "leaders",
        FleetLeaders([leader_params(s) for s in scenarios], leaders, members * size, dt),
    )
    builder.Connect(plant.state_port, leader_system.fleet_state_port)
    builder.Connect(sensors.detections_port, leader_system.detections_port)
    builder.Connect(leader_system.command_port, followers.GetInputPort("leader_command"))
    tangent = followers.HasOutputPort("escape_states")
    builder.Connect(followers.GetOutputPort("velocity_commands"), plant.command_port)

    fleet_log = LogVectorOutput(plant.state_port, builder, publish_period=dt)
    fleet_log.set_name("fleet_log")
    draws_log = LogVectorOutput(leader_system.draws_port, builder, publish_period=dt)
    draws_log.set_name("escape_log")
    escape_state_log = None
    if tangent:
        builder.Connect(
            leader_system.escape_state_port, followers.GetInputPort("leader_escape_state")
        )
        escape_state_log = LogVectorOutput(
            followers.GetOutputPort("escape_states"), builder, publish_period=dt
        )
        escape_state_log.set_name("escape_state_log")
    diagram = builder.Build()
    diagram.set_name("batch")
    return Batch(
        list(scenarios), diagram, plant, leader_system, fleet_log, draws_log, escape_state_log
    )
