"""Adds the stages between the controllers and the plants: the law's and the safety filter.

The stages are :func:`usv_drake.scenario.safety.command_stages`: entries of the safety-filter
registry, each given the commands so far and giving the commands the next one (or the
plants) receives. A stage with events gets a logger ``<stage>_events_log``.
"""

from collections.abc import Callable

from pydrake.systems.framework import DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from usv_drake.scenario.safety import FilterPorts, SafetyFilter, command_stages
from usv_drake.scenario.schema import Scenario
from usv_drake.wiring import deadlock_stage as _deadlock_stage  # noqa: F401 (registers)
from usv_drake.wiring import safety_filters as _built_in_filters  # noqa: F401 (registers)


def add_command_stages(
    builder: DiagramBuilder,
    scenario: Scenario,
    commands: list[OutputPort] | OutputPort,
    fleet_state: OutputPort,
    systems: dict[str, System],
    adder: Callable[[SafetyFilter], Callable[..., FilterPorts]],
) -> tuple[list[OutputPort] | OutputPort, dict[str, VectorLogSink]]:
    """Adds the scenario's stages after ``commands``.

    Args:
        builder: The diagram builder.
        scenario: A validated scenario.
        commands: The controllers' commands (per vessel: a list; vectorised: one port).
        fleet_state: Every vessel's state (``5N``).
        systems: The fleet's systems by name; the stages' are added.
        adder: Which of a stage's functions adds it (``per_vessel`` or ``vectorized``).

    Returns:
        The commands for the plants, and the event loggers by stage name.
    """
    logs: dict[str, VectorLogSink] = {}
    for stage in command_stages(scenario):
        ports = adder(stage)(builder, scenario, commands, fleet_state)
        systems.update(ports.systems)
        commands = ports.commands
        if ports.events is not None:
            log = LogVectorOutput(ports.events, builder, publish_period=scenario.time_step)
            log.set_name(f"{stage.name}_events_log")
            systems[log.get_name()] = log
            logs[stage.name] = log
    return commands, logs
