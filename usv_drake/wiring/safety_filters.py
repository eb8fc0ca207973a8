"""The built-in safety filters ``cbf`` and ``orca``, registered as a user's filter is.

- ``cbf`` (``safety.filter: cbf``): the control-barrier-function QP of
  :mod:`usv_drake.model.cbf`, per vessel (``safety_<tag>``, Drake's ``MathematicalProgram``)
  or for the whole fleet (``fleet_safety``, solved exactly, batched).
- ``orca`` (the stage of ``avoidance.law: orca``): ORCA of :mod:`usv_drake.model.orca`, per
  vessel (``orca_<tag>``) or for the fleet (``fleet_orca``).

Both assume the kinematic vessel: the next position is the current one plus ``Δt`` times
the command, which is what makes the CBF's guarantee hold at every sample.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import Multiplexer

from usv_drake.errors import Problem
from usv_drake.model import ieee_math
from usv_drake.model.cbf import braking_share, max_rate
from usv_drake.model.moving_obstacles import ObstacleTracks, obstacle_rows_at, step_velocities
from usv_drake.model.orca import (
    MAX_POLYGON_EDGES,
    MAX_POLYGON_SIDES,
    OrcaParams,
    disc_polygons,
    finest_polygon_tolerance,
    polygon_sides,
)
from usv_drake.scenario.safety import FilterPorts, SafetyFilter, register_safety_filter
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.systems.orca_stage import OrcaStage
from usv_drake.systems.safety_filter import CbfFilter, CbfParams, FleetCbfFilter

#: The vessel model whose update the filters' guarantees are derived for.
KINEMATIC = "kinematic"


def scenario_obstacles(scenario: Scenario):
    """``obstacles_at(t)``: the obstacles' rows at ``t``, and their velocities when some move.

    The velocities are the means over the coming step, for which the filter's rows are exact.
    """
    if not scenario.has_moving_obstacles:
        rows = scenario.obstacle_array

        def obstacles_at(time: float) -> tuple[np.ndarray, None]:
            return rows, None

        return obstacles_at
    tracks, time_step = scenario.obstacle_tracks, scenario.time_step

    def moving_obstacles_at(time: float) -> tuple[np.ndarray, np.ndarray]:
        return obstacle_rows_at(tracks, time), step_velocities(tracks, time, time_step)

    return moving_obstacles_at


def fastest_obstacle(tracks: ObstacleTracks) -> float:
    """The largest speed of any obstacle (m/s): a constant velocity's or along waypoints."""
    speeds = np.concatenate([ieee_math.hypot_array(*tracks.velocity.T), tracks.speed, [0.0]])
    return float(speeds.max())


def obstacle_speed(scenario: Scenario) -> float:
    """The fastest obstacle's speed in a scenario (m/s); 0 when none moves."""
    if not scenario.has_moving_obstacles:
        return 0.0
    return fastest_obstacle(scenario.obstacle_tracks)


def cbf_rate(scenario: Scenario) -> float:
    """``safety.rate``, or the largest rate for which the guarantee holds.

    The bound of :func:`usv_drake.model.cbf.max_rate` counts the fastest obstacle's speed,
    so a fleet among moving obstacles gets a smaller rate than among fixed ones.
    """
    if scenario.safety.rate is not None:
        return float(scenario.safety.rate)
    limits = scenario.limits
    speed = obstacle_speed(scenario)
    return max_rate(limits.max_speed, limits.max_acceleration, scenario.time_step, speed)


def cbf_params(scenario: Scenario) -> CbfParams:
    """The filter's parameters for a scenario (it senses as far as a moving row can bind)."""
    return CbfParams(
        hull_radius=scenario.hull_radius,
        margin=scenario.safety.margin,
        rate=cbf_rate(scenario),
        max_speed=scenario.limits.max_speed,
        max_acceleration=scenario.limits.max_acceleration,
        time_step=scenario.time_step,
        obstacle_speed=obstacle_speed(scenario),
        solver=scenario.safety.solver,
        split=scenario.safety.split,
    )


def _events(builder: DiagramBuilder, name: str, ports: list[OutputPort], systems: dict):
    """The per-vessel event ports side by side, in a ``Multiplexer`` called ``name``."""
    mux = builder.AddNamedSystem(name, Multiplexer([1] * len(ports)))
    systems[name] = mux
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    return mux.get_output_port()


def _cbf_per_vessel(
    builder: DiagramBuilder, scenario: Scenario, commands: list[OutputPort], fleet_state
) -> FilterPorts:
    params = cbf_params(scenario)
    obstacles_at = scenario_obstacles(scenario)
    systems: dict[str, System] = {}
    filters = []
    for i, name in enumerate(scenario.names):
        system = builder.AddNamedSystem(
            f"safety_{vessel_tag(name)}", CbfFilter(i, len(commands), params, obstacles_at)
        )
        systems[system.get_name()] = system
        builder.Connect(commands[i], system.nominal_port)
        builder.Connect(fleet_state, system.fleet_state_port)
        filters.append(system)
    events = _events(builder, "safety_events", [f.events_port for f in filters], systems)
    return FilterPorts([f.command_port for f in filters], events, systems)


def _cbf_vectorized(
    builder: DiagramBuilder, scenario: Scenario, commands: OutputPort, fleet_state
) -> FilterPorts:
    params, obstacles_at = cbf_params(scenario), scenario_obstacles(scenario)
    system = FleetCbfFilter(len(scenario.vessels), params, obstacles_at)
    system = builder.AddNamedSystem("fleet_safety", system)
    builder.Connect(commands, system.nominal_port)
    builder.Connect(fleet_state, system.fleet_state_port)
    return FilterPorts(system.command_port, system.events_port, {"fleet_safety": system})


def _kinematic_only(scenario: Scenario, key: str, what: str) -> list[Problem]:
    if scenario.plant != KINEMATIC:
        return [Problem(key, f"{what} needs plant: {KINEMATIC}, got plant: {scenario.plant}")]
    return []


def _start_problems(scenario: Scenario, margin: float, key: str) -> list[Problem]:
    """Vessels that start closer than ``margin`` to each other or to an obstacle surface."""
    problems = []
    positions = scenario.initial_poses[:, :2]
    names = scenario.names
    reach = 2.0 * scenario.hull_radius + margin
    for i in range(len(positions)):
        for j in range(i + 1, len(positions)):
            gap = ieee_math.hypot(*(float(v) for v in positions[i] - positions[j]))
            if gap < reach:
                problems.append(
                    Problem(
                        key,
                        f"{names[i]} and {names[j]} start {gap - 2 * scenario.hull_radius:.3g} "
                        f"m apart (hull to hull), closer than the margin {margin:g} m",
                    )
                )
    for k, (x, y, r) in enumerate(scenario.obstacle_array):
        for i in range(len(positions)):
            gap = ieee_math.hypot(float(positions[i, 0] - x), float(positions[i, 1] - y)) - r
            if gap < scenario.hull_radius + margin:
                problems.append(
                    Problem(
                        key,
                        f"{names[i]} starts {gap - scenario.hull_radius:.3g} m from "
                        f"obstacles[{k}]'s surface, closer than the margin {margin:g} m",
                    )
                )
    return problems


def _check_cbf(scenario: Scenario) -> list[Problem]:
    """Kinematic plant, ``a Δt < v_max``, ``α Δt < 1``, and every start outside the margin."""
    problems = _kinematic_only(scenario, "safety.filter", "the cbf filter")
    limits = scenario.limits
    try:
        braking_share(limits.max_speed, limits.max_acceleration, scenario.time_step)
    except ValueError as error:
        problems.append(Problem("limits.max_acceleration", f"safety.filter cbf: {error}"))
        return problems
    rate = cbf_rate(scenario)
    if rate * scenario.time_step >= 1.0:
        problems.append(
            Problem(
                "safety.rate",
                f"{rate:g} 1/s times time_step {scenario.time_step:g} s must be below 1 "
                f"(the guarantee holds for rates up to {cbf_rate_bound(scenario):.3g} 1/s)",
            )
        )
    return problems + _start_problems(scenario, scenario.safety.margin, "safety.margin")


def cbf_rate_bound(scenario: Scenario) -> float:
    """The largest rate for which the guarantee holds at the scenario's limits."""
    limits = scenario.limits
    return max_rate(limits.max_speed, limits.max_acceleration, scenario.time_step)


#: ``safety.filter: cbf``.
CBF = register_safety_filter(SafetyFilter("cbf", _cbf_per_vessel, _cbf_vectorized, _check_cbf))


def orca_params(scenario: Scenario) -> OrcaParams:
    """ORCA's parameters for a scenario (``avoidance.orca``)."""
    orca = scenario.avoidance.orca
    return OrcaParams(
        radius=scenario.hull_radius + orca.margin / 2.0,
        time_horizon=orca.time_horizon,
        obstacle_time_horizon=orca.obstacle_time_horizon,
        neighbour_distance=orca.neighbour_distance,
        time_step=scenario.time_step,
        max_speed=scenario.limits.max_speed,
        max_acceleration=scenario.limits.max_acceleration,
        starboard_bias=orca.starboard_bias,
    )


def orca_parts(scenario: Scenario):
    """The parameters, the fixed obstacles as polygons, and the moving ones at a time.

    ORCA treats a moving obstacle as an agent that does not give way (responsibility 1),
    with its mean velocity over the coming step.
    """
    orca = scenario.avoidance.orca
    grown = scenario.obstacle_array.copy()
    grown[:, 2] += orca.margin / 2.0
    moving = np.zeros(len(grown), dtype=bool)
    tracks = None
    if scenario.has_moving_obstacles:
        tracks = scenario.obstacle_tracks
        moving = tracks.moving
    polygons = disc_polygons(grown[~moving], orca.polygon_tolerance)
    still = (np.zeros((0, 3)), np.zeros((0, 2)))
    time_step = scenario.time_step

    def moving_at(time: float) -> tuple[np.ndarray, np.ndarray]:
        if tracks is None or not moving.any():
            return still
        rows = obstacle_rows_at(tracks, time)[moving]
        rows[:, 2] += orca.margin / 2.0
        return rows, step_velocities(tracks, time, time_step)[moving]

    return orca_params(scenario), polygons, moving_at


def _orca_per_vessel(
    builder: DiagramBuilder, scenario: Scenario, commands: list[OutputPort], fleet_state
) -> FilterPorts:
    params, polygons, moving_at = orca_parts(scenario)
    systems: dict[str, System] = {}
    stages = []
    for i, name in enumerate(scenario.names):
        system = builder.AddNamedSystem(
            f"orca_{vessel_tag(name)}", OrcaStage(len(commands), params, polygons, moving_at, i)
        )
        systems[system.get_name()] = system
        builder.Connect(commands[i], system.nominal_port)
        builder.Connect(fleet_state, system.fleet_state_port)
        stages.append(system)
    events = _events(builder, "orca_events", [s.events_port for s in stages], systems)
    return FilterPorts([s.command_port for s in stages], events, systems)


def _orca_vectorized(
    builder: DiagramBuilder, scenario: Scenario, commands: OutputPort, fleet_state
) -> FilterPorts:
    params, polygons, moving_at = orca_parts(scenario)
    system = OrcaStage(len(scenario.vessels), params, polygons, moving_at)
    system = builder.AddNamedSystem("fleet_orca", system)
    builder.Connect(commands, system.nominal_port)
    builder.Connect(fleet_state, system.fleet_state_port)
    return FilterPorts(system.command_port, system.events_port, {"fleet_orca": system})


def _check_orca(scenario: Scenario) -> list[Problem]:
    """Kinematic plant; a vessel must not start inside another's ORCA disc; polygons bounded."""
    problems = _kinematic_only(scenario, "avoidance.law", "orca")
    problems += _polygon_problems(scenario)
    return problems + _start_problems(
        scenario, scenario.avoidance.orca.margin, "avoidance.orca.margin"
    )


def _polygon_problems(scenario: Scenario) -> list[Problem]:
    """The fixed obstacles' polygons stay within the bounds on sides (a bound on work)."""
    orca = scenario.avoidance.orca
    radii = scenario.obstacle_array[:, 2] + orca.margin / 2.0
    if scenario.has_moving_obstacles:
        radii = radii[~scenario.obstacle_tracks.moving]
    if not len(radii):
        return []
    key = "avoidance.orca.polygon_tolerance"
    how = "a bound on work; raise {} in usv_drake/model/orca.py if you mean it"
    largest = float(radii.max())
    if polygon_sides(largest, orca.polygon_tolerance) > MAX_POLYGON_SIDES:
        finest = finest_polygon_tolerance(largest)
        return [
            Problem(
                key,
                f"{orca.polygon_tolerance:g} m makes the obstacle of radius {largest:g} m a "
                f"polygon of more than {MAX_POLYGON_SIDES} sides; give at least {finest:.3g} m "
                f"({how.format('MAX_POLYGON_SIDES')})",
            )
        ]
    edges = sum(polygon_sides(float(r), orca.polygon_tolerance) for r in radii)
    if edges > MAX_POLYGON_EDGES:
        return [
            Problem(
                key,
                f"{orca.polygon_tolerance:g} m makes the obstacles' polygons {edges} sides in "
                f"all, more than {MAX_POLYGON_EDGES} ({how.format('MAX_POLYGON_EDGES')})",
            )
        ]
    return []


#: The stage of ``avoidance.law: orca``.
ORCA = register_safety_filter(SafetyFilter("orca", _orca_per_vessel, _orca_vectorized, _check_orca))
