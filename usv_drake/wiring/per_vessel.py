"""Wiring of the per-vessel fleet: a plant, a sensor and a controller per vessel, a link per edge.

System names are stable and speak the user's language: ``usv_3`` (plant), ``leader_6`` or
``follower_3`` (controller), ``sensor_3``, ``link_1_to_3`` (vessel 1's state on its way to
vessel 3), ``fleet_state`` (every plant's state side by side) and ``fleet_log``.
"""

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, Multiplexer

from usv_drake.errors import InputError, Problem
from usv_drake.model import ESCAPES
from usv_drake.scenario.controller import (
    COMMAND,
    DRAWS,
    ESCAPE_STATE,
    FORMATION_OFFSETS,
    GUIDANCE,
    LEADER_STATE,
    OBSTACLES,
    STATE,
    ControllerPair,
)
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.scenario.vessel_model import VesselModel
from usv_drake.systems import STATE_SIZE, ObstacleSensor
from usv_drake.systems.comm_link import make_comm_link
from usv_drake.systems.visualizer import FleetVisualizer, SceneSpec, VisualizerOptions
from usv_drake.wiring.command_stages import add_command_stages
from usv_drake.wiring.handles import Fleet
from usv_drake.wiring.port_check import Expected, port_owner, require_ports
from usv_drake.wiring.sea import add_sea_surface


def add_per_vessel_fleet(
    builder: DiagramBuilder,
    scenario: Scenario,
    vessel_model: VesselModel,
    controllers: ControllerPair,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> Fleet:
    """Adds a scenario's fleet to ``builder``: plants, sensors, controllers and links.

    Followers are wired to their neighbours exactly as the adjacency matrix says: one link
    per non-zero ``a_ij``, into the follower's input port named after vessel ``j``. The
    controllers' ports follow the conventions of ``usv_drake.scenario.controller``.

    Args:
        builder: The caller's diagram builder.
        scenario: A validated scenario.
        vessel_model: The model that adds the plants (the scenario's ``plant``).
        controllers: The pair that makes the controllers (the scenario's ``controller``).
        meshcat: When given, a ``visualizer`` system draws the fleet there every control
            period (it only reads the fleet's state: results do not change).
        visualizer_options: How the visualiser draws (top-down by default).

    Returns:
        The fleet's handles (``diagram`` unset).
    """
    topology = scenario.topology
    names = scenario.names
    tags = [vessel_tag(n) for n in names]
    size = len(names)
    leader = topology.leader
    poses = scenario.initial_poses
    obstacles = scenario.obstacle_array
    tracks = scenario.obstacle_tracks if scenario.has_moving_obstacles else None
    dt = scenario.time_step
    escape = ESCAPES[scenario.escape.strategy]

    vessels = vessel_model.add_plants(builder, scenario)
    _check_plants(scenario, vessels)
    systems: dict[str, System] = dict(vessels.systems)
    plants, state_ports = vessels.plants, vessels.state_ports

    def add(name: str, system: System) -> System:
        systems[name] = builder.AddNamedSystem(name, system)
        return system

    fleet_state = add("fleet_state", Multiplexer([STATE_SIZE] * size))
    for i, port in enumerate(state_ports):
        builder.Connect(port, fleet_state.get_input_port(i))

    sensors: list[ObstacleSensor] = []
    for i in range(size):
        sees_vessels = (
            scenario.sensing.leader_sees_vessels
            if i == leader
            else scenario.sensing.followers_see_vessels
        )
        sensor = ObstacleSensor(
            obstacles, scenario.sensing.detection_range, i, size, sees_vessels, tracks
        )
        sensor = add(f"sensor_{tags[i]}", sensor)
        builder.Connect(state_ports[i], sensor.state_port)
        if sees_vessels:
            builder.Connect(fleet_state.get_output_port(), sensor.fleet_state_port)
        sensors.append(sensor)

    controller_list: list[System] = []
    links: dict[tuple[int, int], System] = {}
    for i in range(size):
        sensor_size = sensors[i].obstacles_port.size()
        if i == leader:
            controller = controllers.leader(scenario, i, sensor_size)
            _check_controller(scenario, controller, f"leader_{tags[i]}", sensor_size, None)
            controller = add(f"leader_{tags[i]}", controller)
        else:
            controller = controllers.follower(scenario, i, sensor_size)
            heard = [names[j] for j in topology.neighbours(i)]
            _check_controller(scenario, controller, f"follower_{tags[i]}", sensor_size, heard)
            controller = add(f"follower_{tags[i]}", controller)
            if controller.HasInputPort(LEADER_STATE):
                builder.Connect(state_ports[leader], controller.GetInputPort(LEADER_STATE))
            for j in topology.neighbours(i):
                if not controller.HasInputPort(names[j]):
                    continue  # this follower does not listen to j: no link to carry it
                link = make_comm_link(
                    [*poses[j], 0.0, 0.0],
                    [*poses[i], 0.0, 0.0],
                    scenario.communication.delay_steps,
                    dt,
                    scenario.communication.range,
                )
                link = add(f"link_{tags[j]}_to_{tags[i]}", link)
                builder.Connect(state_ports[j], link.sender_port)
                if link.receiver_port is not None:  # only links with a range measure it
                    builder.Connect(state_ports[i], link.receiver_port)
                builder.Connect(link.message_port, controller.GetInputPort(names[j]))
                links[(j, i)] = link
        builder.Connect(state_ports[i], controller.GetInputPort(STATE))
        if controller.HasInputPort(OBSTACLES):
            builder.Connect(sensors[i].obstacles_port, controller.GetInputPort(OBSTACLES))
        controller_list.append(controller)

    connect_formation_offsets(builder, controller_list[leader], controller_list)
    commands, event_logs = add_command_stages(
        builder,
        scenario,
        [controller.GetOutputPort(COMMAND) for controller in controller_list],
        fleet_state.get_output_port(),
        systems,
        lambda stage: stage.per_vessel,
    )
    for i, command in enumerate(commands):
        builder.Connect(command, vessels.command_ports[i])

    fleet_log = LogVectorOutput(fleet_state.get_output_port(), builder, publish_period=dt)
    fleet_log.set_name("fleet_log")
    systems["fleet_log"] = fleet_log
    draws = output_or_zeros(builder, systems, controller_list[leader], DRAWS, 1)
    draws_log = LogVectorOutput(draws, builder, publish_period=dt)
    draws_log.set_name("escape_log")
    systems["escape_log"] = draws_log
    guidance_log = add_guidance_log(builder, systems, controller_list[leader], dt)
    visualizer = None
    if meshcat is not None:
        visualizer = add(
            "visualizer",
            FleetVisualizer(meshcat, scene_spec(scenario, links), visualizer_options),
        )
        builder.Connect(fleet_state.get_output_port(), visualizer.fleet_state_port)
        add_sea_surface(builder, meshcat, scenario, fleet_state.get_output_port(), systems)
    escape_state_log = None
    if escape.state_size:
        # Every controller's escape state side by side, logged once per step.
        escape_states = add("fleet_escape_state", Multiplexer([escape.state_size] * size))
        for i, controller in enumerate(controller_list):
            port = output_or_zeros(builder, systems, controller, ESCAPE_STATE, escape.state_size)
            builder.Connect(port, escape_states.get_input_port(i))
        escape_state_log = LogVectorOutput(
            escape_states.get_output_port(), builder, publish_period=dt
        )
        escape_state_log.set_name("escape_state_log")
        systems["escape_state_log"] = escape_state_log
    return Fleet(
        scenario=scenario,
        mode="per_vessel",
        systems=systems,
        plants=list(plants),
        controllers=controller_list,
        sensors=sensors,
        links=links,
        fleet_state_port=fleet_state.get_output_port(),
        fleet_log=fleet_log,
        draws_log=draws_log,
        escape_state_log=escape_state_log,
        visualizer=visualizer,
        event_logs=event_logs,
        guidance_log=guidance_log,
    )


def _check_controller(
    scenario: Scenario,
    controller: System,
    name: str,
    sensor_size: int,
    heard: list[str] | None,
) -> None:
    """The controller ``name`` has the ports the fleet connects, of their sizes.

    ``heard``: the vessels a follower hears (``None`` for the leader).
    """
    escape_size = ESCAPES[scenario.escape.strategy].state_size
    expected = [
        Expected(STATE, STATE_SIZE, "the vessel's [x, y, theta, vx, vy]", required=True),
        Expected(OBSTACLES, sensor_size, "its sensor's report"),
        Expected(COMMAND, 2, "the velocity command [vx, vy]", required=True, output=True),
        Expected(DRAWS, 1, "random draws used so far", output=True),
    ]
    if escape_size:
        expected.append(Expected(ESCAPE_STATE, escape_size, "the escape's state", output=True))
    if heard is not None:
        expected.append(Expected(LEADER_STATE, STATE_SIZE, "the leader's state"))
        message = "a link's message [x, y, theta, vx, vy, delivered]"
        expected += [Expected(n, STATE_SIZE + 1, message) for n in heard]
    owner = port_owner("controller", scenario.controller, name)
    require_ports(controller, expected, owner, "controller")


def _check_plants(scenario: Scenario, vessels) -> None:
    """The vessel model's state outputs have size 5 and its command inputs size 2."""
    problems = []
    for i, (state, command) in enumerate(
        zip(vessels.state_ports, vessels.command_ports, strict=True)
    ):
        owner = port_owner("plant", scenario.plant, scenario.names[i])
        for port, size, meaning in (
            (state, STATE_SIZE, "the state [x, y, theta, vx, vy]"),
            (command, 2, "the velocity command [vx, vy]"),
        ):
            if port.size() != size:
                message = f"{owner}: port {port.get_name()!r} has size {port.size()}"
                problems.append(
                    Problem("plant", f"{message}; the fleet expects {size} ({meaning})")
                )
    if problems:
        raise InputError("", problems)


def add_guidance_log(
    builder: DiagramBuilder, systems: dict[str, System], leader: System, dt: float
):
    """A ``guidance_log`` of the leader's ``guidance`` output, when it has one (else None)."""
    if not leader.HasOutputPort(GUIDANCE):
        return None
    log = LogVectorOutput(leader.GetOutputPort(GUIDANCE), builder, publish_period=dt)
    log.set_name("guidance_log")
    systems["guidance_log"] = log
    return log


def connect_formation_offsets(
    builder: DiagramBuilder, leader: System, followers: list[System]
) -> None:
    """The leader's reshaped ``formation_offsets`` into every follower that reads them."""
    if not leader.HasOutputPort(FORMATION_OFFSETS):
        return
    for follower in followers:
        if follower is not leader and follower.HasInputPort(FORMATION_OFFSETS):
            builder.Connect(
                leader.GetOutputPort(FORMATION_OFFSETS), follower.GetInputPort(FORMATION_OFFSETS)
            )


def output_or_zeros(
    builder: DiagramBuilder, systems: dict[str, System], controller: System, name: str, size: int
) -> OutputPort:
    """The controller's output ``name``, or zeros when it has none (an optional output).

    The zeros come from a ``<controller>_no_<name>`` source, added to ``builder`` and
    ``systems``.
    """
    if controller.HasOutputPort(name):
        return controller.GetOutputPort(name)
    source = f"{controller.get_name()}_no_{name}"
    systems[source] = builder.AddNamedSystem(source, ConstantVectorSource(np.zeros(size)))
    return systems[source].get_output_port()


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
        tracks=scenario.obstacle_tracks if scenario.has_moving_obstacles else None,
    )
