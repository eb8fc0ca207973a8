"""Wiring of the sea: one ``sea`` system for the scenario's ``environment.waves``.

The ``sea`` (:class:`~usv_drake.systems.sea.Sea`) reads every vessel's state, to give the
elevation at each; in the per-vessel diagram a ``sea_fleet_state`` multiplexer gathers the
plants' states for it. With a Meshcat view, a ``sea_surface`` draws it. A calm sea
(``hs: 0``, the default) adds nothing, so a scenario without waves builds the same diagram
as before.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Multiplexer

from usv_drake.model.wave_components import WaveComponents, stokes_drift, wave_components
from usv_drake.scenario.schema import Scenario
from usv_drake.systems.plant import STATE_SIZE
from usv_drake.systems.sea import Sea
from usv_drake.systems.sea_surface import SeaSurface


def sea_components(scenario: Scenario) -> WaveComponents | None:
    """The components of the scenario's sea, or ``None`` in calm water."""
    waves = scenario.environment.waves
    if waves.is_calm():
        return None
    return wave_components(waves)


def stokes_drift_of(scenario: Scenario) -> np.ndarray | None:
    """The surface Stokes drift of the scenario's sea (m/s, world), or ``None`` when calm."""
    components = sea_components(scenario)
    return None if components is None else stokes_drift(components)


def add_sea(
    builder: DiagramBuilder,
    components: WaveComponents,
    state_ports: list[OutputPort] | OutputPort,
    systems: dict,
) -> Sea:
    """Adds the ``sea`` and connects the vessels' states to it.

    Args:
        builder: The diagram builder.
        components: The sea's components.
        state_ports: Each vessel's state port (per-vessel), or the fleet's (vectorised).
        systems: The fleet's systems by name; the ones added here are put in.

    Returns:
        The sea.
    """
    if isinstance(state_ports, list):
        size = len(state_ports)
        mux = builder.AddNamedSystem("sea_fleet_state", Multiplexer([STATE_SIZE] * size))
        for i, port in enumerate(state_ports):
            builder.Connect(port, mux.get_input_port(i))
        systems["sea_fleet_state"] = mux
        fleet_state = mux.get_output_port()
    else:
        size = state_ports.size() // STATE_SIZE
        fleet_state = state_ports
    sea = builder.AddNamedSystem("sea", Sea(components, size))
    builder.Connect(fleet_state, sea.fleet_state_port)
    systems["sea"] = sea
    return sea


def add_sea_surface(
    builder: DiagramBuilder,
    meshcat,
    scenario: Scenario,
    fleet_state: OutputPort,
    systems: dict,
) -> None:
    """Adds a ``sea_surface`` drawing the scenario's sea in ``meshcat`` (nothing when calm).

    Args:
        builder: The diagram builder.
        meshcat: The visualiser's Meshcat.
        scenario: The scenario.
        fleet_state: The fleet's stacked state (the surface follows the fleet).
        systems: The fleet's systems by name; the surface is put in.
    """
    components = sea_components(scenario)
    if components is None:
        return
    surface = SeaSurface(
        meshcat,
        components,
        len(scenario.vessels),
        scenario.time_step,
        float(scenario.environment.waves.hs),
    )
    systems["sea_surface"] = builder.AddNamedSystem("sea_surface", surface)
    builder.Connect(fleet_state, surface.fleet_state_port)
