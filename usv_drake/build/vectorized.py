"""Wiring of the vectorised fleet: a few array systems instead of a few systems per vessel.

The diagram has six systems whatever the fleet's size, with stable names:

- ``usv_fleet``: every vessel's plant (:class:`usv_drake.systems.vectorized_fleet.FleetPlant`);
- ``fleet_sensors``: every follower's obstacle sensor, with a k-d tree neighbour search;
- ``fleet_links``: every communication link, as one delay line;
- ``followers``: every follower's controller;
- ``leader_<k>`` and ``sensor_<k>``: the leader's own controller and sensor, the very
  classes of the per-vessel diagram;

plus the loggers ``fleet_log``, ``escape_log`` and, with the ``tangent`` escape,
``escape_state_log`` (every vessel's escape state, laid out as in the per-vessel diagram).
:func:`usv_drake.simulation.simulate` runs it exactly as it runs the per-vessel diagram.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from usv_drake.build.per_vessel import leader_params, scene_spec
from usv_drake.scenario.schema import vessel_tag
from usv_drake.model.neighbours import NeighbourSearch
from usv_drake.scenario.schema import Scenario
from usv_drake.systems import STATE_SIZE, LeaderController, ObstacleSensor
from usv_drake.systems.vectorized_fleet import (
    FleetCommLink,
    FleetFollowerController,
    FleetFollowerParams,
    FleetPlant,
    FleetSensor,
)
from usv_drake.systems.visualizer import FleetVisualizer, VisualizerOptions


@dataclass
class VectorizedFleet:
    """A built vectorised fleet: the diagram and handles to its systems.

    Attributes:
        diagram: The Drake diagram, ready for a ``Simulator``.
        scenario: The scenario it was built from.
        plant: Every vessel's plant.
        sensors: Every follower's sensor.
        links: Every communication link.
        followers: Every follower's controller.
        leader_controller: The leader's controller.
        leader_sensor: The leader's sensor.
        fleet_log: Logger of every vessel's state at every control step.
        draws_log: Logger of the leader's count of escape draws.
        visualizer: The Meshcat visualiser, when the fleet was built with one.
        escape_state_log: With the ``tangent`` escape, logger of every vessel's escape
            state ``[active, side, entry]`` (``None`` otherwise).
    """

    diagram: Diagram
    scenario: Scenario
    plant: FleetPlant
    sensors: FleetSensor
    links: FleetCommLink
    followers: FleetFollowerController
    leader_controller: LeaderController
    leader_sensor: ObstacleSensor
    fleet_log: VectorLogSink
    draws_log: VectorLogSink
    visualizer: FleetVisualizer | None = None
    escape_state_log: VectorLogSink | None = None

    @property
    def leader(self) -> int:
        """Index of the leader."""
        return self.scenario.leader_index

    @property
    def state_system(self) -> LeafSystem:
        """The system whose first output is every vessel's state side by side (``5N``)."""
        return self.plant


def build_vectorized_fleet(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> VectorizedFleet:
    """Builds the vectorised diagram of a scenario.

    Args:
        scenario: A validated scenario.
        meshcat: When given, a ``visualizer`` draws the fleet there (as in the per-vessel
            diagram; it only reads the state).
        visualizer_options: How the visualiser draws.

    Returns:
        The fleet, with its diagram and handles.
    """
    topology = scenario.topology
    size = topology.size
    leader = topology.leader
    tag = vessel_tag(scenario.names[leader])
    dt = scenario.time_step
    poses = scenario.initial_poses
    offsets = scenario.offsets
    obstacles = scenario.obstacle_array
    sensing = scenario.sensing
    builder = DiagramBuilder()

    plant = builder.AddNamedSystem(
        "usv_fleet",
        FleetPlant(poses, leader, scenario.limits.max_speed, scenario.limits.max_acceleration, dt),
    )

    is_follower = np.arange(size) != leader
    search = NeighbourSearch(
        obstacles,
        sensing.detection_range,
        sees_vessels=np.full(size, sensing.followers_see_vessels),
        active=is_follower,
    )
    sensors = builder.AddNamedSystem("fleet_sensors", FleetSensor(search, size))
    builder.Connect(plant.state_port, sensors.fleet_state_port)

    # (sender, receiver), by receiver then sender. The leader listens to no one: a row the
    # scenario fills in for a named leader is ignored, as in the per-vessel diagram.
    edges = [(j, i) for j, i in topology.edges() if i != leader]
    adjacency = topology.adjacency.copy()
    adjacency[leader] = 0.0
    senders = np.array([j for j, _ in edges], dtype=np.intp)
    receivers = np.array([i for _, i in edges], dtype=np.intp)
    initial_states = np.zeros((size, STATE_SIZE))
    initial_states[:, :3] = poses
    links = builder.AddNamedSystem(
        "fleet_links",
        FleetCommLink(
            initial_states,
            senders,
            receivers,
            scenario.communication.delay_steps,
            dt,
            scenario.communication.range,
        ),
    )
    builder.Connect(plant.state_port, links.fleet_state_port)

    leader_sensor = ObstacleSensor(
        obstacles, sensing.detection_range, leader, size, sensing.leader_sees_vessels
    )
    leader_sensor = builder.AddNamedSystem(f"sensor_{tag}", leader_sensor)
    builder.Connect(plant.leader_state_port, leader_sensor.state_port)
    if sensing.leader_sees_vessels:
        builder.Connect(plant.state_port, leader_sensor.fleet_state_port)
    leader_controller = builder.AddNamedSystem(
        f"leader_{tag}",
        LeaderController(leader_params(scenario), leader_sensor.obstacles_port.size(), dt),
    )
    builder.Connect(plant.leader_state_port, leader_controller.state_port)
    builder.Connect(leader_sensor.obstacles_port, leader_controller.obstacles_port)

    gains = scenario.gains
    params = FleetFollowerParams(
        leader=leader,
        offsets=offsets,
        adjacency=adjacency,
        goals=np.asarray(scenario.goal, dtype=float) + offsets,
        consensus_gain=gains.consensus,
        leader_feedforward=gains.leader_feedforward,
        saturation_length=gains.saturation_length,
        repulsion_weight=gains.repulsion,
        law=scenario.avoidance.law,
        repulsion=scenario.repulsion_params,
        max_speed=scenario.limits.max_speed,
        max_acceleration=scenario.limits.max_acceleration,
        time_step=dt,
        escape=scenario.escape.strategy,
        stall_speed=scenario.escape.stall_speed,
        min_slot_distance=scenario.escape.min_goal_distance,
    )
    followers = builder.AddNamedSystem("followers", FleetFollowerController(params))
    builder.Connect(plant.state_port, followers.fleet_state_port)
    builder.Connect(links.positions_port, followers.positions_port)
    builder.Connect(links.delivered_port, followers.delivered_port)
    builder.Connect(sensors.detections_port, followers.detections_port)
    builder.Connect(leader_controller.command_port, followers.leader_command_port)
    builder.Connect(followers.command_port, plant.command_port)

    fleet_log = LogVectorOutput(plant.state_port, builder, publish_period=dt)
    fleet_log.set_name("fleet_log")
    draws_log = LogVectorOutput(leader_controller.draws_port, builder, publish_period=dt)
    draws_log.set_name("escape_log")
    escape_state_log = None
    if followers.escape_states_port is not None:  # the tangent escape
        builder.Connect(leader_controller.escape_state_port, followers.leader_escape_state_port)
        escape_state_log = LogVectorOutput(followers.escape_states_port, builder, publish_period=dt)
        escape_state_log.set_name("escape_state_log")
    visualizer = None
    if meshcat is not None:
        spec = scene_spec(scenario, dict.fromkeys(edges))
        visualizer = builder.AddNamedSystem(
            "visualizer", FleetVisualizer(meshcat, spec, visualizer_options)
        )
        builder.Connect(plant.state_port, visualizer.fleet_state_port)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "fleet")
    return VectorizedFleet(
        diagram=diagram,
        scenario=scenario,
        plant=plant,
        sensors=sensors,
        links=links,
        followers=followers,
        leader_controller=leader_controller,
        leader_sensor=leader_sensor,
        fleet_log=fleet_log,
        draws_log=draws_log,
        visualizer=visualizer,
        escape_state_log=escape_state_log,
    )
