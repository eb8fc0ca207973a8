"""The vessel model ``kinematic``: the paper's point vessel, per vessel or vectorised.

It sails its velocity command within per-axis speed and acceleration limits
(:class:`~usv_drake.systems.UsvPlant`, :class:`~usv_drake.systems.vectorized_fleet.FleetPlant`).
In a sea (``environment.waves``) the sea's surface Stokes drift carries every vessel as a
current it does not compensate; the waves' forces and the vessel's oscillations are left out.
"""

from pydrake.systems.framework import DiagramBuilder

from usv_drake.errors import Problem
from usv_drake.scenario.schema import Scenario, vessel_tag
from usv_drake.scenario.vessel_model import VectorizedPlant, VesselPlants, register_vessel_model
from usv_drake.systems.plant import UsvPlant
from usv_drake.systems.vectorized_fleet import FleetPlant
from usv_drake.wiring.sea import stokes_drift_of


class KinematicVesselModel:
    """The paper's vessel: it sails the (limited) command it is given; reads ``limits``."""

    name = "kinematic"
    supports_vectorized = True

    def validate(self, scenario: Scenario) -> list[Problem]:
        """No current and no wind: nothing here would act on them (waves drift the vessels).

        Args:
            scenario: A type-checked scenario.

        Returns:
            The problems found.
        """
        if scenario.environment.is_calm():
            return []
        message = "current and wind act on the otter plant only; set plant: otter"
        return [Problem("environment", message)]

    def add_plants(self, builder: DiagramBuilder, scenario: Scenario) -> VesselPlants:
        """Adds one :class:`UsvPlant` per vessel (``usv_3``).

        Args:
            builder: The diagram builder.
            scenario: A validated scenario.

        Returns:
            The plants and their state and command ports.
        """
        limits = scenario.limits
        poses = scenario.initial_poses
        drift = stokes_drift_of(scenario)
        plants = []
        for i, name in enumerate(scenario.names):
            plant = UsvPlant(
                poses[i], limits.max_speed, limits.max_acceleration, scenario.time_step, drift
            )
            plants.append(builder.AddNamedSystem(f"usv_{vessel_tag(name)}", plant))
        return VesselPlants(
            plants=plants,
            state_ports=[plant.state_port for plant in plants],
            command_ports=[plant.command_port for plant in plants],
            systems={plant.get_name(): plant for plant in plants},
        )

    def add_vectorized_plant(self, builder: DiagramBuilder, scenario: Scenario) -> VectorizedPlant:
        """Adds every vessel's plant as one :class:`FleetPlant` (``usv_fleet``).

        Args:
            builder: The diagram builder.
            scenario: A validated scenario.

        Returns:
            The plant and its ports.
        """
        limits = scenario.limits
        plant = FleetPlant(
            scenario.initial_poses,
            scenario.leader_index,
            limits.max_speed,
            limits.max_acceleration,
            scenario.time_step,
            stokes_drift_of(scenario),
        )
        plant = builder.AddNamedSystem("usv_fleet", plant)
        return VectorizedPlant(
            plant=plant,
            state_port=plant.state_port,
            leader_state_port=plant.leader_state_port,
            command_port=plant.command_port,
            systems={"usv_fleet": plant},
        )


KINEMATIC = register_vessel_model(KinematicVesselModel())
