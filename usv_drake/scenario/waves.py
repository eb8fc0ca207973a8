"""The scenario's check of its sea state: what relates several of ``environment.waves``."""

from usv_drake.errors import Problem
from usv_drake.model.sea_state import wave_problems
from usv_drake.model.wave_components import sea_spectrum
from usv_drake.scenario.schema import Scenario


def check_waves(scenario: Scenario) -> list[Problem]:
    """Problems of ``environment.waves`` that no single field's constraint sees.

    Args:
        scenario: A scenario whose fields passed their own checks.

    Returns:
        The problems found.
    """
    waves = scenario.environment.waves
    problems = [Problem(key, message) for key, message in wave_problems(waves)]
    if not problems and not waves.is_calm():
        try:  # the spectrum's own refusals (Torsethaugen outside its validity range)
            sea_spectrum(waves, [waves.peak()])
        except ValueError as error:
            problems.append(Problem("environment.waves.spectrum", str(error)))
    return problems
