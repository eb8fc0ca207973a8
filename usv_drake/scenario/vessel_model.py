"""Vessel models (``plant:``): the protocol a model follows, and the registry of models.

A vessel model checks the parts of a scenario it reads and adds one plant per vessel to a
caller's ``DiagramBuilder`` (with whatever else it needs: autopilots, an environment). The
built-in models ``kinematic`` and ``otter`` live in ``usv_drake.wiring.vessel_models`` and
are registered with :func:`register_vessel_model`, exactly as a user's model is::

    from usv_drake import register_vessel_model

    class Raft:
        name = "raft"
        supports_vectorized = False

        def validate(self, scenario):
            return []

        def add_plants(self, builder, scenario):
            ...  # add one plant per vessel, return VesselPlants

    register_vessel_model(Raft())   # then a scenario can say `plant: raft`
"""

from dataclasses import dataclass, field
from typing import Protocol

from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort, System

from usv_drake.errors import Problem
from usv_drake.registry import Registry
from usv_drake.scenario.schema import Scenario


@dataclass
class VesselPlants:
    """What a vessel model added for a per-vessel fleet, in fleet order.

    Attributes:
        plants: One plant per vessel, named ``usv_<tag>`` (see
            :func:`usv_drake.scenario.schema.vessel_tag`).
        state_ports: Each vessel's state ``[x, y, θ, vx, vy]`` (size 5, world frame). It
            must not depend directly on the vessel's command (a state output port), so that
            controller → plant → controller loops are legal.
        command_ports: Where each vessel's velocity command ``[vx, vy]`` (size 2) goes: the
            plant's own input, or the input of what steers it (an autopilot).
        systems: Every system the model added, the plants included, by name.
    """

    plants: list[System]
    state_ports: list[OutputPort]
    command_ports: list[InputPort]
    systems: dict[str, System] = field(default_factory=dict)


@dataclass
class VectorizedPlant:
    """What a vessel model added for a vectorised fleet: one plant for every vessel.

    Attributes:
        plant: The fleet's plant, named ``usv_fleet``.
        state_port: Every vessel's state side by side (size 5N), no direct feedthrough.
        leader_state_port: The leader's state (size 5).
        command_port: Every vessel's velocity command side by side (size 2N).
        systems: Every system the model added, the plant included, by name.
    """

    plant: System
    state_port: OutputPort
    leader_state_port: OutputPort
    command_port: InputPort
    systems: dict[str, System] = field(default_factory=dict)


class VesselModel(Protocol):
    """A vessel model, chosen by a scenario's ``plant`` key.

    Attributes:
        name: The value of ``plant`` that selects it.
        supports_vectorized: Whether it can build the vectorised fleet
            (:meth:`add_vectorized_plant`); ``fleet_mode: auto`` builds per vessel when not.
    """

    name: str
    supports_vectorized: bool

    def validate(self, scenario: Scenario) -> list[Problem]:
        """Everything wrong with the scenario for this model, with key paths."""
        ...

    def add_plants(self, builder: DiagramBuilder, scenario: Scenario) -> VesselPlants:
        """Adds one plant per vessel (and what drives them) to ``builder``."""
        ...

    def add_vectorized_plant(self, builder: DiagramBuilder, scenario: Scenario) -> VectorizedPlant:
        """Adds the whole fleet's plant to ``builder`` (only when ``supports_vectorized``)."""
        ...


#: The vessel models scenarios can name in ``plant``.
VESSEL_MODELS: Registry[VesselModel] = Registry("vessel model", group="usv_drake.vessel_models")


def register_vessel_model(model: VesselModel, *, replace: bool = False) -> VesselModel:
    """Makes ``model`` available to scenarios as ``plant: <model.name>``.

    Args:
        model: The model (see :class:`VesselModel`).
        replace: Replace a model registered under the same name.

    Returns:
        The model.

    Raises:
        ValueError: When the name is taken (and ``replace`` is not set) or not a plain name.
    """
    return VESSEL_MODELS.register(model, replace=replace)


def check_vessel_model(scenario: Scenario) -> list[Problem]:
    """The plant is a registered model, the scenario suits it, and so does the fleet mode.

    Args:
        scenario: A type-checked scenario.

    Returns:
        The problems found.
    """
    model = VESSEL_MODELS.get(scenario.plant)
    if model is None:
        return [Problem("plant", VESSEL_MODELS.unknown(scenario.plant))]
    problems = list(model.validate(scenario))
    if scenario.fleet_mode == "vectorized" and not model.supports_vectorized:
        able = ", ".join(name for name, m in VESSEL_MODELS.items() if m.supports_vectorized)
        message = f"vectorized supports plant: {able} only, not {scenario.plant!r}"
        problems.append(Problem("fleet_mode", message + "; use per_vessel or auto"))
    return problems
