"""``usv-drake validate``: check a scenario and summarise it in one paragraph."""

import argparse

from usv_drake.cli.arguments import EXIT_OK, add_scenario_arguments, load
from usv_drake.scenario.schema import Scenario
from usv_drake.wiring.fleet import build_fleet


def add_command(commands) -> None:
    """Adds ``validate`` to the command line's subcommands."""
    validate = commands.add_parser("validate", help="check a scenario and summarise it")
    add_scenario_arguments(validate)
    validate.set_defaults(handler=validate_command)


def validate_command(args: argparse.Namespace) -> int:
    """Loads (so validates) the scenario, builds its fleet and prints :func:`describe`.

    Building makes every controller and vessel model the scenario names, so a port that
    breaks the conventions (a misnamed ``velocity_command``) is reported here, with exit 2.
    """
    scenario = load(args)
    build_fleet(scenario)
    print(describe(scenario, str(args.scenario)))
    return EXIT_OK


def describe(scenario: Scenario, source: str) -> str:
    """A one-paragraph summary of a valid scenario.

    Args:
        scenario: A validated scenario.
        source: Where it came from.

    Returns:
        The paragraph (one line), starting ``<source>: valid.``.
    """
    topology = scenario.topology
    names = scenario.names
    leader = names[topology.leader]
    edges = len(topology.edges())
    comm = scenario.communication
    link_range = "unlimited" if comm.range is None else f"{comm.range:g} m"
    ignored = len(topology.neighbours(topology.leader))  # the leader listens to no one
    edges -= ignored
    ignored_note = f" ({ignored} more into the leader, ignored)" if ignored else ""
    return (
        f"{source}: valid. Scenario {scenario.name or '(unnamed)'}: "
        f"{_count(len(names), 'vessel')} led by "
        f"{leader}, {_count(edges, 'communication link')} (delay "
        f"{_count(comm.delay_steps, 'step')}, range {link_range}){ignored_note}, goal "
        f"({scenario.goal[0]:g}, {scenario.goal[1]:g}) within {scenario.goal_tolerance:g} m, "
        f"{_count(len(scenario.obstacles), 'obstacle')}, hull radius {scenario.hull_radius:g} m, "
        f"{scenario.avoidance.law} repulsion "
        f"(range {scenario.influence_range:g} m), escape {scenario.escape.strategy}, "
        f"{_count(scenario.steps, 'step')} of {scenario.time_step:g} s"
        f"{' (stops at the goal)' if scenario.stop_at_goal else ''}, seed {scenario.seed}."
    )


def _count(number: int, noun: str) -> str:
    """``1 vessel``, ``6 vessels``."""
    return f"{number} {noun}{'' if number == 1 else 's'}"
