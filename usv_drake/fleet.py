"""The one place that knows how a fleet's systems are wired into a Drake diagram.

System names are stable and speak the user's language: ``usv_3`` (plant), ``leader_6`` or
``follower_3`` (controller), ``sensor_3``, ``link_1_to_3`` (vessel 1's state on its way to
vessel 3), ``fleet_state`` (every plant's state side by side) and ``fleet_log``.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, Multiplexer, VectorLogSink

from usv_drake.laws.escape import ESCAPE_STATE_SIZE
from usv_drake.scenario import Scenario
from usv_drake.systems import (
    STATE_SIZE,
    CommLink,
    FollowerController,
    LeaderController,
    ObstacleSensor,
    UsvPlant,
)
from usv_drake.systems.follower import FollowerParams
from usv_drake.systems.leader import LeaderParams


def vessel_tag(name: str) -> str:
    """The part of a vessel's name used in system names: ``usv_3`` → ``3``."""
    return name[4:] if name.startswith("usv_") and len(name) > 4 else name


@dataclass
class Fleet:
    """A built fleet: the diagram and handles to its parts.

    Attributes:
        diagram: The Drake diagram, ready for a ``Simulator``.
        scenario: The scenario it was built from.
        plants: One plant per vessel, in fleet order.
        controllers: One controller per vessel (the leader's is a ``LeaderController``).
        sensors: One obstacle sensor per vessel.
        links: Communication links, keyed by ``(sender index, receiver index)``.
        fleet_log: Logger of every vessel's state at every control step.
        draws_log: Logger of the leader's count of escape draws.
        escape_state_log: With the ``tangent`` escape, logger of every controller's escape
            state ``[active, side, entry]`` (``None`` otherwise).
    """

    diagram: Diagram
    scenario: Scenario
    plants: list[UsvPlant] = field(default_factory=list)
    controllers: list[LeafSystem] = field(default_factory=list)
    sensors: list[ObstacleSensor] = field(default_factory=list)
    links: dict[tuple[int, int], CommLink] = field(default_factory=dict)
    fleet_log: VectorLogSink | None = None
    draws_log: VectorLogSink | None = None
    escape_state_log: VectorLogSink | None = None

    @property
    def leader(self) -> int:
        """Index of the leader."""
        return self.scenario.leader_index


def build_fleet(scenario: Scenario) -> Fleet:
    """Builds the diagram of a scenario: plants, sensors, controllers and links.

    Followers are wired to their neighbours exactly as the adjacency matrix says: one link
    per non-zero ``a_ij``, into the follower's input port named after vessel ``j``.

    Args:
        scenario: A validated scenario.

    Returns:
        The fleet, with its diagram and handles.
    """
    topology = scenario.topology
    names = scenario.names
    tags = [vessel_tag(n) for n in names]
    size = len(names)
    leader = topology.leader
    poses = scenario.initial_poses
    offsets = scenario.offsets
    obstacles = scenario.obstacle_array
    dt = scenario.time_step
    builder = DiagramBuilder()
    plants: list[UsvPlant] = []
    for i in range(size):
        plant = UsvPlant(poses[i], scenario.limits.max_speed, scenario.limits.max_acceleration, dt)
        plants.append(builder.AddNamedSystem(f"usv_{tags[i]}", plant))

    fleet_state = builder.AddNamedSystem("fleet_state", Multiplexer([STATE_SIZE] * size))
    for i, plant in enumerate(plants):
        builder.Connect(plant.state_port, fleet_state.get_input_port(i))

    sensors: list[ObstacleSensor] = []
    for i in range(size):
        sees_vessels = (
            scenario.sensing.leader_sees_vessels
            if i == leader
            else scenario.sensing.followers_see_vessels
        )
        sensor = ObstacleSensor(obstacles, scenario.sensing.detection_range, i, size, sees_vessels)
        sensor = builder.AddNamedSystem(f"sensor_{tags[i]}", sensor)
        builder.Connect(plants[i].state_port, sensor.state_port)
        if sees_vessels:
            builder.Connect(fleet_state.get_output_port(), sensor.fleet_state_port)
        sensors.append(sensor)

    controllers: list[LeafSystem] = []
    links: dict[tuple[int, int], CommLink] = {}
    gains = scenario.gains
    repulsion_params = scenario.repulsion_params
    for i in range(size):
        sensor_size = sensors[i].obstacles_port.size()
        if i == leader:
            params = LeaderParams(
                goal=tuple(scenario.goal),
                goal_gain=gains.goal,
                saturation_length=gains.saturation_length,
                repulsion_weight=gains.repulsion,
                law=scenario.avoidance.law,
                repulsion=repulsion_params,
                escape=scenario.escape.strategy,
                stall_speed=scenario.escape.stall_speed,
                min_goal_distance=scenario.escape.min_goal_distance,
                seed=scenario.seed,
            )
            controller = builder.AddNamedSystem(
                f"leader_{tags[i]}", LeaderController(params, sensor_size, dt)
            )
        else:
            neighbours = topology.neighbours(i)
            params = FollowerParams(
                offset=tuple(offsets[i]),
                neighbour_names=tuple(names[j] for j in neighbours),
                neighbour_offsets=tuple(tuple(offsets[j]) for j in neighbours),
                neighbour_weights=tuple(float(topology.adjacency[i, j]) for j in neighbours),
                consensus_gain=gains.consensus,
                leader_feedforward=gains.leader_feedforward,
                saturation_length=gains.saturation_length,
                repulsion_weight=gains.repulsion,
                law=scenario.avoidance.law,
                repulsion=repulsion_params,
                goal=tuple(np.asarray(scenario.goal, dtype=float) + offsets[i]),
                max_speed=scenario.limits.max_speed,
                max_acceleration=scenario.limits.max_acceleration,
                time_step=dt,
                escape=scenario.escape.strategy,
                stall_speed=scenario.escape.stall_speed,
                min_slot_distance=scenario.escape.min_goal_distance,
            )
            controller = builder.AddNamedSystem(
                f"follower_{tags[i]}", FollowerController(params, sensor_size)
            )
            builder.Connect(plants[leader].state_port, controller.leader_state_port)
            for j, port in zip(neighbours, controller.neighbour_ports, strict=True):
                link = CommLink(
                    [*poses[j], 0.0, 0.0],
                    [*poses[i], 0.0, 0.0],
                    scenario.communication.delay_steps,
                    dt,
                    scenario.communication.range,
                )
                link = builder.AddNamedSystem(f"link_{tags[j]}_to_{tags[i]}", link)
                builder.Connect(plants[j].state_port, link.sender_port)
                builder.Connect(plants[i].state_port, link.receiver_port)
                builder.Connect(link.message_port, port)
                links[(j, i)] = link
        builder.Connect(plants[i].state_port, controller.state_port)
        builder.Connect(sensors[i].obstacles_port, controller.obstacles_port)
        builder.Connect(controller.command_port, plants[i].command_port)
        controllers.append(controller)

    fleet_log = LogVectorOutput(fleet_state.get_output_port(), builder, publish_period=dt)
    fleet_log.set_name("fleet_log")
    draws_log = LogVectorOutput(controllers[leader].draws_port, builder, publish_period=dt)
    draws_log.set_name("escape_log")
    escape_state_log = None
    if scenario.escape.strategy == "tangent":
        # Every controller's [active, side, entry] side by side, logged once per step.
        escape_states = builder.AddNamedSystem(
            "fleet_escape_state", Multiplexer([ESCAPE_STATE_SIZE] * size)
        )
        for i, controller in enumerate(controllers):
            builder.Connect(controller.escape_state_port, escape_states.get_input_port(i))
        escape_state_log = LogVectorOutput(
            escape_states.get_output_port(), builder, publish_period=dt
        )
        escape_state_log.set_name("escape_state_log")
    diagram = builder.Build()
    diagram.set_name(scenario.name or "fleet")
    return Fleet(
        diagram=diagram,
        scenario=scenario,
        plants=plants,
        controllers=controllers,
        sensors=sensors,
        links=links,
        fleet_log=fleet_log,
        draws_log=draws_log,
        escape_state_log=escape_state_log,
    )
