"""The one place that knows how a fleet's systems are wired into a Drake diagram.

System names are stable and speak the user's language: ``usv_3`` (plant), ``leader_6`` or
``follower_3`` (controller), ``sensor_3``, ``link_1_to_3`` (vessel 1's state on its way to
vessel 3), ``fleet_state`` (every plant's state side by side) and ``fleet_log``.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, Multiplexer, VectorLogSink

from usv_drake.build.vessel_models import autopilot_params, environment_params, otter_model
from usv_drake.model.escape import ESCAPE_STATE_SIZE
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.scenario.validation import require_valid
from usv_drake.systems import (
    STATE_SIZE,
    CommLink,
    FollowerController,
    LeaderController,
    ObstacleSensor,
    UsvPlant,
)
from usv_drake.systems.autopilot import OtterAutopilot
from usv_drake.systems.comm_link import UnlimitedRangeLink, make_comm_link
from usv_drake.systems.environment import Environment
from usv_drake.systems.follower import FollowerParams
from usv_drake.systems.leader import LeaderParams
from usv_drake.systems.otter_plant import OtterPlant
from usv_drake.systems.visualizer import FleetVisualizer, SceneSpec, VisualizerOptions


@dataclass
class Fleet:
    """A built fleet: the diagram and handles to its parts.

    Attributes:
        diagram: The Drake diagram, ready for a ``Simulator``.
        scenario: The scenario it was built from.
        plants: One plant per vessel, in fleet order.
        controllers: One controller per vessel (the leader's is a ``LeaderController``).
        sensors: One obstacle sensor per vessel.
        links: Communication links, keyed by ``(sender index, receiver index)``: a
            C++ :class:`UnlimitedRangeLink` when the range is unlimited, else a
            :class:`CommLink` (see :func:`usv_drake.systems.comm_link.make_comm_link`).
        fleet_log: Logger of every vessel's state at every control step.
        draws_log: Logger of the leader's count of escape draws.
        autopilots: One autopilot per vessel (``plant: otter`` only).
        environment: The current and wind (``plant: otter`` only).
        visualizer: The Meshcat visualiser, when the fleet was built with one.
        escape_state_log: With the ``tangent`` escape, logger of every controller's escape
            state ``[active, side, entry]`` (``None`` otherwise).
    """

    diagram: Diagram
    scenario: Scenario
    plants: list[UsvPlant] = field(default_factory=list)
    controllers: list[LeafSystem] = field(default_factory=list)
    sensors: list[ObstacleSensor] = field(default_factory=list)
    links: dict[tuple[int, int], CommLink | UnlimitedRangeLink] = field(default_factory=dict)
    fleet_log: VectorLogSink | None = None
    draws_log: VectorLogSink | None = None
    autopilots: list[OtterAutopilot] = field(default_factory=list)
    environment: Environment | None = None
    visualizer: FleetVisualizer | None = None
    escape_state_log: VectorLogSink | None = None

    @property
    def leader(self) -> int:
        """Index of the leader."""
        return self.scenario.leader_index

    @property
    def state_system(self) -> LeafSystem:
        """The system whose one output is every vessel's state side by side (``5N``)."""
        return self.diagram.GetSubsystemByName("fleet_state")


def leader_params(scenario: Scenario) -> LeaderParams:
    """The leader controller's parameters (shared by both fleet modes)."""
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
    )


def build_per_vessel_fleet(
    scenario: Scenario,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> Fleet:
    """Builds the diagram of a scenario: plants, sensors, controllers and links.

    Followers are wired to their neighbours exactly as the adjacency matrix says: one link
    per non-zero ``a_ij``, into the follower's input port named after vessel ``j``. With
    ``fleet_mode: vectorized`` (or ``auto`` for a large fleet) the fleet is built from array
    systems instead (:func:`usv_drake.build.vectorized.build_vectorized_fleet`).

    Args:
        scenario: A validated scenario.
        meshcat: When given, a ``visualizer`` system draws the fleet there every control
            period (it only reads the fleet's state: results do not change).
        visualizer_options: How the visualiser draws (top-down by default).

    Returns:
        The fleet, with its diagram and handles.

    Raises:
        InputError: When the scenario is not valid (see ``usv_drake.scenario.schema.validate``).
    """
    require_valid(scenario)  # nothing is built from a scenario that would run wrong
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
    if scenario.plant == "otter":
        plants, autopilots, environment = _add_otter_plants(builder, scenario, tags)
    else:
        autopilots, environment = [], None
        for i in range(size):
            plant = UsvPlant(
                poses[i], scenario.limits.max_speed, scenario.limits.max_acceleration, dt
            )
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
    links: dict[tuple[int, int], CommLink | UnlimitedRangeLink] = {}
    gains = scenario.gains
    repulsion_params = scenario.repulsion_params
    for i in range(size):
        sensor_size = sensors[i].obstacles_port.size()
        if i == leader:
            params = leader_params(scenario)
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
                link = make_comm_link(
                    [*poses[j], 0.0, 0.0],
                    [*poses[i], 0.0, 0.0],
                    scenario.communication.delay_steps,
                    dt,
                    scenario.communication.range,
                )
                link = builder.AddNamedSystem(f"link_{tags[j]}_to_{tags[i]}", link)
                builder.Connect(plants[j].state_port, link.sender_port)
                if link.receiver_port is not None:  # only links with a range measure it
                    builder.Connect(plants[i].state_port, link.receiver_port)
                builder.Connect(link.message_port, port)
                links[(j, i)] = link
        builder.Connect(plants[i].state_port, controller.state_port)
        builder.Connect(sensors[i].obstacles_port, controller.obstacles_port)
        if autopilots:
            builder.Connect(controller.command_port, autopilots[i].velocity_command_port)
        else:
            builder.Connect(controller.command_port, plants[i].command_port)
        controllers.append(controller)

    fleet_log = LogVectorOutput(fleet_state.get_output_port(), builder, publish_period=dt)
    fleet_log.set_name("fleet_log")
    draws_log = LogVectorOutput(controllers[leader].draws_port, builder, publish_period=dt)
    draws_log.set_name("escape_log")
    visualizer = None
    if meshcat is not None:
        visualizer = builder.AddNamedSystem(
            "visualizer",
            FleetVisualizer(meshcat, scene_spec(scenario, links), visualizer_options),
        )
        builder.Connect(fleet_state.get_output_port(), visualizer.fleet_state_port)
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
        autopilots=autopilots,
        environment=environment,
        visualizer=visualizer,
        escape_state_log=escape_state_log,
    )


def scene_spec(scenario: Scenario, links: dict[tuple[int, int], object]) -> SceneSpec:
    """What the visualiser draws for a scenario whose links are ``links``."""
    return SceneSpec(
        names=scenario.names,
        leader=scenario.leader_index,
        obstacles=scenario.obstacle_array,
        goal=np.asarray(scenario.goal, dtype=float),
        goal_tolerance=scenario.goal_tolerance,
        hull_radius=scenario.hull_radius,
        detection_range=scenario.sensing.detection_range,
        edges=sorted(links),
        communication_range=scenario.communication.range,
        initial_positions=scenario.initial_poses[:, :2],
        time_step=scenario.time_step,
        influence_range=scenario.influence_range,
    )


def _add_otter_plants(
    builder: DiagramBuilder, scenario: Scenario, tags: list[str]
) -> tuple[list[OtterPlant], list[OtterAutopilot], Environment]:
    """Adds one Otter plant and autopilot per vessel, and the environment they share.

    Each autopilot (``autopilot_3``) reads its plant's state and body velocities and the
    environment and drives the plant's propellers; its velocity command input is left for
    the vessel's formation controller.

    Args:
        builder: The diagram builder.
        scenario: A validated scenario with ``plant: otter``.
        tags: The vessels' tags (see :func:`vessel_tag`).

    Returns:
        The plants, the autopilots and the environment, in fleet order.
    """
    model = otter_model(scenario)
    pilot = autopilot_params(scenario)
    environment = builder.AddNamedSystem("environment", Environment(environment_params(scenario)))
    plants, autopilots = [], []
    for i, tag in enumerate(tags):
        plant = OtterPlant(
            scenario.initial_poses[i], model, scenario.time_step, scenario.otter.substeps
        )
        plant = builder.AddNamedSystem(f"usv_{tag}", plant)
        autopilot = builder.AddNamedSystem(f"autopilot_{tag}", OtterAutopilot(model, pilot))
        builder.Connect(environment.environment_port, plant.environment_port)
        builder.Connect(environment.environment_port, autopilot.environment_port)
        builder.Connect(plant.state_port, autopilot.state_port)
        builder.Connect(plant.body_velocity_port, autopilot.body_velocity_port)
        builder.Connect(autopilot.propeller_command_port, plant.command_port)
        plants.append(plant)
        autopilots.append(autopilot)
    return plants, autopilots, environment
