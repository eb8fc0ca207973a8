"""The vessel model ``otter``: Fossen's 3-DOF Otter USV, steered by an autopilot.

Each vessel is an :class:`~usv_drake.systems.otter_plant.OtterPlant` (``usv_3``) driven by
an :class:`~usv_drake.systems.autopilot.OtterAutopilot` (``autopilot_3``) that turns the
formation controller's velocity command into propeller commands; one ``environment``
(current and wind) acts on every plant and autopilot, and a ``sea`` (when the scenario's
``environment.waves`` has a height) gives every plant its wave loads. Its sections of a
scenario are ``otter``, ``autopilot`` and ``environment``.
"""

import copy
import math

from pydrake.systems.framework import DiagramBuilder

from usv_drake.errors import Problem
from usv_drake.model.environment import EnvironmentParams
from usv_drake.model.otter_autopilot import AutopilotParams
from usv_drake.model.otter_dynamics import KNOT, OtterModel, OtterParams
from usv_drake.model.otter_dynamics import otter_model as derive_otter_model
from usv_drake.model.rao_table import otter_rao_table
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.scenario.vessel_model import VectorizedPlant, VesselPlants, register_vessel_model
from usv_drake.systems.autopilot import OtterAutopilot
from usv_drake.systems.environment import Environment
from usv_drake.systems.otter_plant import OtterPlant
from usv_drake.systems.vectorized_otter import FleetOtterAutopilot, FleetOtterPlant
from usv_drake.wiring.sea import add_sea, sea_components

#: The Otter's top speed (6 knots), the most its autopilot may ask for.
OTTER_MAX_SPEED = OtterParams().max_speed_knots * KNOT


class OtterVesselModel:
    """The Otter USV with its autopilot, in a current and a wind, per vessel or vectorised."""

    name = "otter"
    supports_vectorized = True

    def validate(self, scenario: Scenario) -> list[Problem]:
        """Problems with the ``otter``, ``autopilot`` and ``environment`` sections.

        Args:
            scenario: A type-checked scenario.

        Returns:
            The problems found.
        """
        # Signs, finiteness and integer bounds are declared on the fields themselves
        # (usv_drake.scenario.schema); what is left relates several values.
        problems: list[Problem] = []
        otter, pilot, current = scenario.otter, scenario.autopilot, scenario.environment.current
        if math.isfinite(otter.payload_mass) and otter.payload_mass >= 0:
            try:  # the hull must float upright, and trim within the model's range
                derive_otter_model(
                    OtterParams(
                        payload_mass=otter.payload_mass,
                        quasi_static_attitude=otter.quasi_static_attitude,
                    )
                )
            except ValueError as error:
                problems.append(Problem("otter.payload_mass", str(error)))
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
        components = sea_components(scenario)
        waves = _wave_arguments(components)
        plants, autopilots = [], []
        for i, name in enumerate(scenario.names):
            tag = vessel_tag(name)
            plant = OtterPlant(
                scenario.initial_poses[i],
                model,
                scenario.time_step,
                scenario.otter.substeps,
                **waves,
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
        if components is not None:
            sea = add_sea(builder, components, [p.state_port for p in plants], systems)
            for plant in plants:
                builder.Connect(sea.wave_components_port, plant.wave_components_port)
        return VesselPlants(
            plants=plants,
            state_ports=[plant.state_port for plant in plants],
            command_ports=[autopilot.velocity_command_port for autopilot in autopilots],
            systems=systems,
        )

    def add_vectorized_plant(self, builder: DiagramBuilder, scenario: Scenario) -> VectorizedPlant:
        """Adds every hull as one plant, every autopilot as one system, and the environment.

        They are ``usv_fleet`` (:class:`FleetOtterPlant`), ``autopilots``
        (:class:`FleetOtterAutopilot`) and the ``environment`` both read.

        Args:
            builder: The diagram builder.
            scenario: A validated scenario with ``plant: otter``.

        Returns:
            The plant's state ports and the autopilots' command input, and every system.
        """
        model = otter_model(scenario)
        size = len(scenario.vessels)
        environment = builder.AddNamedSystem(
            "environment", Environment(environment_params(scenario))
        )
        components = sea_components(scenario)
        plant = builder.AddNamedSystem(
            "usv_fleet",
            FleetOtterPlant(
                scenario.initial_poses,
                scenario.leader_index,
                model,
                scenario.time_step,
                scenario.otter.substeps,
                **_wave_arguments(components),
            ),
        )
        autopilots = builder.AddNamedSystem(
            "autopilots", FleetOtterAutopilot(size, model, autopilot_params(scenario))
        )
        builder.Connect(environment.environment_port, plant.environment_port)
        builder.Connect(environment.environment_port, autopilots.environment_port)
        builder.Connect(plant.state_port, autopilots.state_port)
        builder.Connect(plant.body_velocity_port, autopilots.body_velocity_port)
        builder.Connect(autopilots.propeller_command_port, plant.command_port)
        systems = {"environment": environment, "usv_fleet": plant, "autopilots": autopilots}
        if components is not None:
            sea = add_sea(builder, components, plant.state_port, systems)
            builder.Connect(sea.wave_components_port, plant.wave_components_port)
        return VectorizedPlant(
            plant=plant,
            state_port=plant.state_port,
            leader_state_port=plant.leader_state_port,
            command_port=autopilots.velocity_command_port,
            systems=systems,
        )


def _wave_arguments(components) -> dict:
    """The Otter plant's wave arguments: none in calm water, else its RAOs and K."""
    if components is None:
        return {}
    return {"wave_raos": otter_rao_table(), "wave_components": components.count}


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
        quasi_static_attitude=scenario.otter.quasi_static_attitude,
    )
    return derive_otter_model(params)


def autopilot_params(scenario: Scenario) -> AutopilotParams:
    """The autopilot's gains and limits from the scenario (a copy the system keeps)."""
    return copy.deepcopy(scenario.autopilot)


def environment_params(scenario: Scenario) -> EnvironmentParams:
    """The current and the wind from the scenario (a copy the system keeps)."""
    return copy.deepcopy(scenario.environment)


OTTER = register_vessel_model(OtterVesselModel())
