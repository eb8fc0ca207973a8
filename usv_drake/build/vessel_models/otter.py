"""The vessel model ``otter``: Fossen's 3-DOF Otter USV, steered by an autopilot.

Each vessel is an :class:`~usv_drake.systems.otter_plant.OtterPlant` (``usv_3``) driven by
an :class:`~usv_drake.systems.autopilot.OtterAutopilot` (``autopilot_3``) that turns the
formation controller's velocity command into propeller commands; one ``environment``
(current and wind) acts on every plant and autopilot. Its sections of a scenario are
``otter``, ``autopilot`` and ``environment``.
"""

import math

from pydrake.systems.framework import DiagramBuilder

from usv_drake.errors import Problem
from usv_drake.model.otter_autopilot import AutopilotParams
from usv_drake.model.otter_dynamics import KNOT, OtterModel, OtterParams
from usv_drake.model.otter_dynamics import otter_model as derive_otter_model
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.scenario.vessel_model import VesselPlants, register_vessel_model
from usv_drake.systems.autopilot import OtterAutopilot
from usv_drake.systems.environment import Environment, EnvironmentParams
from usv_drake.systems.otter_plant import OtterPlant

#: The Otter's top speed (6 knots), the most its autopilot may ask for.
OTTER_MAX_SPEED = OtterParams().max_speed_knots * KNOT


class OtterVesselModel:
    """The Otter USV with its autopilot, in a current and a wind (per-vessel fleets only)."""

    name = "otter"
    supports_vectorized = False

    def validate(self, scenario: Scenario) -> list[Problem]:
        """Problems with the ``otter``, ``autopilot`` and ``environment`` sections.

        Args:
            scenario: A type-checked scenario.

        Returns:
            The problems found.
        """
        problems: list[Problem] = []
        otter, pilot = scenario.otter, scenario.autopilot
        current, wind = scenario.environment.current, scenario.environment.wind
        positive = [
            ("otter.propeller_time_constant", otter.propeller_time_constant),
            ("autopilot.heading_gain", pilot.heading_gain),
            ("autopilot.max_turn_rate", pilot.max_turn_rate),
            ("autopilot.yaw_rate_bandwidth", pilot.yaw_rate_bandwidth),
            ("autopilot.surge_bandwidth", pilot.surge_bandwidth),
            ("autopilot.max_speed", pilot.max_speed),
            ("environment.current.period", current.period),
        ]
        not_negative = [
            ("otter.payload_mass", otter.payload_mass),
            ("autopilot.min_speed", pilot.min_speed),
            ("environment.current.speed", current.speed),
            ("environment.current.speed_amplitude", current.speed_amplitude),
            ("environment.wind.speed", wind.speed),
        ]
        finite = [
            ("environment.current.direction", current.direction),
            ("environment.current.direction_amplitude", current.direction_amplitude),
            ("environment.wind.direction", wind.direction),
        ]
        for key, value in positive:
            if not (math.isfinite(value) and value > 0):
                problems.append(Problem(key, f"must be a positive number, got {value}"))
        for key, value in not_negative:
            if not (math.isfinite(value) and value >= 0):
                problems.append(Problem(key, f"must be a number ≥ 0, got {value}"))
        for key, value in finite:
            if not math.isfinite(value):
                problems.append(Problem(key, f"must be a finite number, got {value}"))
        if otter.substeps < 1:
            problems.append(Problem("otter.substeps", f"must be at least 1, got {otter.substeps}"))
        if current.speed_amplitude > current.speed:
            problems.append(
                Problem(
                    "environment.current.speed_amplitude",
                    f"must not exceed the mean speed {current.speed} (the speed would turn "
                    "negative)",
                )
            )
        top_speed = OTTER_MAX_SPEED
        if math.isfinite(pilot.max_speed) and pilot.max_speed > top_speed:
            problems.append(
                Problem(
                    "autopilot.max_speed",
                    f"must not exceed the Otter's top speed {top_speed:.3f} m/s, got "
                    f"{pilot.max_speed}",
                )
            )
        return problems

    def add_plants(self, builder: DiagramBuilder, scenario: Scenario) -> VesselPlants:
        """Adds one Otter plant and autopilot per vessel, and the environment they share.

        Each autopilot reads its plant's state and body velocities and the environment and
        drives the plant's propellers; its velocity command input is the vessel's command.

        Args:
            builder: The diagram builder.
            scenario: A validated scenario with ``plant: otter``.

        Returns:
            The plants, their state ports, the autopilots' command inputs, and every system.
        """
        model = otter_model(scenario)
        pilot = autopilot_params(scenario)
        environment = builder.AddNamedSystem(
            "environment", Environment(environment_params(scenario))
        )
        systems = {"environment": environment}
        plants, autopilots = [], []
        for i, name in enumerate(scenario.names):
            tag = vessel_tag(name)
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
            systems[plant.get_name()] = plant
            systems[autopilot.get_name()] = autopilot
            plants.append(plant)
            autopilots.append(autopilot)
        return VesselPlants(
            plants=plants,
            state_ports=[plant.state_port for plant in plants],
            command_ports=[autopilot.velocity_command_port for autopilot in autopilots],
            systems=systems,
        )


def otter_model(scenario: Scenario) -> OtterModel:
    """The Otter's coefficients with the scenario's payload and propeller lag.

    Args:
        scenario: A validated scenario.

    Returns:
        The derived model.
    """
    params = OtterParams(
        payload_mass=scenario.otter.payload_mass,
        propeller_time_constant=scenario.otter.propeller_time_constant,
    )
    return derive_otter_model(params)


def autopilot_params(scenario: Scenario) -> AutopilotParams:
    """The autopilot's gains and limits from the scenario.

    Args:
        scenario: A validated scenario.

    Returns:
        The parameters.
    """
    a = scenario.autopilot
    return AutopilotParams(
        heading_gain=a.heading_gain,
        max_turn_rate=a.max_turn_rate,
        yaw_rate_bandwidth=a.yaw_rate_bandwidth,
        surge_bandwidth=a.surge_bandwidth,
        max_speed=a.max_speed,
        min_speed=a.min_speed,
        current_compensation=a.current_compensation,
    )


def environment_params(scenario: Scenario) -> EnvironmentParams:
    """The current and the wind from the scenario.

    Args:
        scenario: A validated scenario.

    Returns:
        The parameters.
    """
    current, wind = scenario.environment.current, scenario.environment.wind
    return EnvironmentParams(
        current_speed=current.speed,
        current_direction=current.direction,
        current_speed_amplitude=current.speed_amplitude,
        current_direction_amplitude=current.direction_amplitude,
        current_period=current.period,
        wind_speed=wind.speed,
        wind_direction=wind.direction,
    )


OTTER = register_vessel_model(OtterVesselModel())
