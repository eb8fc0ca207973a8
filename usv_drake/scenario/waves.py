"""The scenario's check of its sea state: what relates several of ``environment.waves``."""

from usv_drake.errors import Problem
from usv_drake.model.sea_state import wave_problems
from usv_drake.scenario.schema import Scenario


def check_waves(scenario: Scenario) -> list[Problem]:
    """Problems of ``environment.waves`` that no single field's constraint sees.

    Args:
        scenario: A scenario whose fields passed their own checks.

    Returns:
        The problems found.
    """
    return [Problem(key, message) for key, message in wave_problems(scenario.environment.waves)]
