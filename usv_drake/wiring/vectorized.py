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
The plant comes from the vessel model, the controllers from the controller pair (its
``fleet_followers``), whose ports are connected by name.
"""

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import DiagramBuilder, System
from pydrake.systems.primitives import LogVectorOutput

from usv_drake.model.neighbours import NeighbourSearch
from usv_drake.scenario.controller import (
    COMMAND,
    DRAWS,
    ESCAPE_STATE,
    OBSTACLES,
    STATE,
    ControllerPair,
)
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.scenario.vessel_model import VesselModel
from usv_drake.systems import STATE_SIZE, ObstacleSensor
from usv_drake.systems.vectorized_fleet import FleetCommLink, FleetSensor
from usv_drake.systems.visualizer import FleetVisualizer, VisualizerOptions
from usv_drake.wiring.command_stages import add_command_stages
from usv_drake.wiring.handles import Fleet
from usv_drake.wiring.per_vessel import (
    add_guidance_log,
    connect_formation_offsets,
    output_or_zeros,
    scene_spec,
)
from usv_drake.wiring.port_check import Expected, port_owner, require_ports
from usv_drake.wiring.sea import add_sea_surface


def add_vectorized_fleet(
    builder: DiagramBuilder,
    scenario: Scenario,
    vessel_model: VesselModel,
    controllers: ControllerPair,
    meshcat: Meshcat | None = None,
    visualizer_options: VisualizerOptions | None = None,
) -> Fleet:
    """Adds a scenario's vectorised fleet to ``builder``.

    Args:
        builder: The caller's diagram builder.
        scenario: A validated scenario.
        vessel_model: A model that ``supports_vectorized``.
        controllers: A pair with ``fleet_followers``.
        meshcat: When given, a ``visualizer`` draws the fleet there (as in the per-vessel
            diagram; it only reads the state).
        visualizer_options: How the visualiser draws.

    Returns:
        The fleet's handles (``diagram`` unset).
    """
    topology = scenario.topology
    size = topology.size
    leader = topology.leader
    tag = vessel_tag(scenario.names[leader])
    dt = scenario.time_step
    poses = scenario.initial_poses
    obstacles = scenario.obstacle_array
    tracks = scenario.obstacle_tracks if scenario.has_moving_obstacles else None
    sensing = scenario.sensing

    vessels = vessel_model.add_vectorized_plant(builder, scenario)
    systems: dict[str, System] = dict(vessels.systems)

    def add(name: str, system: System) -> System:
        systems[name] = builder.AddNamedSystem(name, system)
        return system

    is_follower = np.arange(size) != leader
    search = NeighbourSearch(
        obstacles,
        sensing.detection_range,
        sees_vessels=np.full(size, sensing.followers_see_vessels),
        active=is_follower,
    )
    sensors = add("fleet_sensors", FleetSensor(search, size, tracks))
    builder.Connect(vessels.state_port, sensors.fleet_state_port)

    # (sender, receiver), by receiver then sender. The leader listens to no one: a row the
    # scenario fills in for a named leader is ignored, as in the per-vessel diagram.
    edges = [(j, i) for j, i in topology.edges() if i != leader]
    senders = np.array([j for j, _ in edges], dtype=np.intp)
    receivers = np.array([i for _, i in edges], dtype=np.intp)
    initial_states = np.zeros((size, STATE_SIZE))
    initial_states[:, :3] = poses
    links = add(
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
    builder.Connect(vessels.state_port, links.fleet_state_port)

    leader_sensor = ObstacleSensor(
        obstacles, sensing.detection_range, leader, size, sensing.leader_sees_vessels, tracks
    )
    leader_sensor = add(f"sensor_{tag}", leader_sensor)
    builder.Connect(vessels.leader_state_port, leader_sensor.state_port)
    if sensing.leader_sees_vessels:
        builder.Connect(vessels.state_port, leader_sensor.fleet_state_port)
    leader_controller = controllers.leader(scenario, leader, leader_sensor.obstacles_port.size())
    require_ports(
        leader_controller,
        [
            Expected(STATE, STATE_SIZE, "the vessel's [x, y, theta, vx, vy]", required=True),
            Expected(COMMAND, 2, "the velocity command [vx, vy]", required=True, output=True),
        ],
        port_owner("controller", scenario.controller, f"leader_{tag}"),
        "controller",
    )
    leader_controller = add(f"leader_{tag}", leader_controller)
    builder.Connect(vessels.leader_state_port, leader_controller.GetInputPort(STATE))
    if leader_controller.HasInputPort(OBSTACLES):
        builder.Connect(leader_sensor.obstacles_port, leader_controller.GetInputPort(OBSTACLES))

    followers = controllers.fleet_followers(scenario)
    require_ports(
        followers,
        [
            Expected(name, None, "see FleetFollowerController", required=True)
            for name in ("fleet_state", "positions", "delivered", "detections", "leader_command")
        ]
        + [Expected("velocity_commands", None, "every follower's [vx, vy]", True, True)],
        port_owner("controller", scenario.controller, "followers"),
        "controller",
    )
    followers = add("followers", followers)
    builder.Connect(vessels.state_port, followers.GetInputPort("fleet_state"))
    builder.Connect(links.positions_port, followers.GetInputPort("positions"))
    builder.Connect(links.delivered_port, followers.GetInputPort("delivered"))
    builder.Connect(sensors.detections_port, followers.GetInputPort("detections"))
    builder.Connect(
        leader_controller.GetOutputPort(COMMAND), followers.GetInputPort("leader_command")
    )
    connect_formation_offsets(builder, leader_controller, [followers])
    commands, event_logs = add_command_stages(
        builder,
        scenario,
        followers.GetOutputPort("velocity_commands"),
        vessels.state_port,
        systems,
        lambda stage: stage.vectorized,
    )
    builder.Connect(commands, vessels.command_port)

    fleet_log = LogVectorOutput(vessels.state_port, builder, publish_period=dt)
    fleet_log.set_name("fleet_log")
    systems["fleet_log"] = fleet_log
    draws = output_or_zeros(builder, systems, leader_controller, DRAWS, 1)
    draws_log = LogVectorOutput(draws, builder, publish_period=dt)
    draws_log.set_name("escape_log")
    systems["escape_log"] = draws_log
    guidance_log = add_guidance_log(builder, systems, leader_controller, dt)
    escape_state_log = None
    if followers.HasOutputPort("escape_states"):  # the tangent escape
        escape_size = followers.GetInputPort("leader_escape_state").size()
        leader_escape = output_or_zeros(
            builder, systems, leader_controller, ESCAPE_STATE, escape_size
        )
        builder.Connect(leader_escape, followers.GetInputPort("leader_escape_state"))
        escape_state_log = LogVectorOutput(
            followers.GetOutputPort("escape_states"), builder, publish_period=dt
        )
        escape_state_log.set_name("escape_state_log")
        systems["escape_state_log"] = escape_state_log
    visualizer = None
    if meshcat is not None:
        spec = scene_spec(scenario, dict.fromkeys(edges))
        visualizer = add("visualizer", FleetVisualizer(meshcat, spec, visualizer_options))
        builder.Connect(vessels.state_port, visualizer.fleet_state_port)
        add_sea_surface(builder, meshcat, scenario, vessels.state_port, systems)
    return Fleet(
        scenario=scenario,
        mode="vectorized",
        systems=systems,
        plants=[vessels.plant],
        controllers=[leader_controller, followers],
        sensors=[leader_sensor, sensors],
        links=dict.fromkeys(edges, links),
        fleet_state_port=vessels.state_port,
        fleet_log=fleet_log,
        draws_log=draws_log,
        escape_state_log=escape_state_log,
        visualizer=visualizer,
        event_logs=event_logs,
        guidance_log=guidance_log,
    )
