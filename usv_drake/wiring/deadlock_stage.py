"""The deadlock rule's stage (``deadlock.rule: starboard``), registered as a safety stage is.

It runs first after the controllers, so ORCA and a safety filter still come after it:
the starboard push changes what they are asked for, never what they guarantee.
"""

from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Demultiplexer, Multiplexer

from usv_drake.errors import Problem
from usv_drake.model.deadlock import DeadlockRule
from usv_drake.model.guidance import PLANNERS
from usv_drake.scenario.safety import (
    DEADLOCK_STAGE,
    FilterPorts,
    SafetyFilter,
    register_safety_filter,
)
from usv_drake.scenario.schema import Scenario
from usv_drake.systems.deadlock_breaker import DeadlockBreaker


def deadlock_rule(scenario: Scenario) -> DeadlockRule:
    """The rule's parameters from the scenario's ``deadlock`` and goal tolerance."""
    d = scenario.deadlock
    return DeadlockRule(
        patience=d.patience,
        progress=d.progress,
        tolerance=scenario.goal_tolerance,
        passing=d.passing,
        speed=d.speed,
        time_step=scenario.time_step,
    )


def _breaker(builder: DiagramBuilder, scenario: Scenario) -> DeadlockBreaker:
    leader = scenario.leader_index
    offsets = scenario.offsets - scenario.offsets[leader]
    system = DeadlockBreaker(
        deadlock_rule(scenario), offsets, leader, scenario.initial_poses[:, :2]
    )
    return builder.AddNamedSystem("deadlock_breaker", system)


def _per_vessel(
    builder: DiagramBuilder, scenario: Scenario, commands: list[OutputPort], fleet_state
) -> FilterPorts:
    size = len(commands)
    mux = builder.AddNamedSystem("deadlock_commands", Multiplexer([2] * size))
    for i, port in enumerate(commands):
        builder.Connect(port, mux.get_input_port(i))
    breaker = _breaker(builder, scenario)
    builder.Connect(mux.get_output_port(), breaker.commands_port)
    builder.Connect(fleet_state, breaker.fleet_state_port)
    demux = builder.AddNamedSystem("deadlock_split", Demultiplexer([2] * size))
    builder.Connect(breaker.command_port, demux.get_input_port())
    systems = {"deadlock_commands": mux, "deadlock_breaker": breaker, "deadlock_split": demux}
    ports = [demux.get_output_port(i) for i in range(size)]
    return FilterPorts(ports, breaker.events_port, systems)


def _vectorized(
    builder: DiagramBuilder, scenario: Scenario, commands: OutputPort, fleet_state
) -> FilterPorts:
    breaker = _breaker(builder, scenario)
    builder.Connect(commands, breaker.commands_port)
    builder.Connect(fleet_state, breaker.fleet_state_port)
    return FilterPorts(breaker.command_port, breaker.events_port, {"deadlock_breaker": breaker})


def _check(scenario: Scenario) -> list[Problem]:
    """The rule measures progress to the nominal slots: not with a formation that reshapes."""
    g = scenario.guidance
    if PLANNERS[g.planner].guides and g.reshape != "none" and g.footprint == "formation":
        return [
            Problem(
                "deadlock.rule",
                "measures progress toward the nominal slots, which guidance.reshape: "
                f"{g.reshape} moves; set guidance.reshape: none or deadlock.rule: none",
            )
        ]
    return []


#: The stage of ``deadlock.rule: starboard``.
DEADLOCK = register_safety_filter(SafetyFilter(DEADLOCK_STAGE, _per_vessel, _vectorized, _check))
