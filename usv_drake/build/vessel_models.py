"""From a scenario's vessel-model sections to the parameters the Otter systems take."""

from usv_drake.model.otter_autopilot import AutopilotParams
from usv_drake.model.otter_dynamics import OtterModel, OtterParams
from usv_drake.model.otter_dynamics import otter_model as derive_otter_model
from usv_drake.scenario.schema import Scenario
from usv_drake.systems.environment import EnvironmentParams


def otter_model(scenario: Scenario) -> OtterModel:
    """The Otter's coefficients with the scenario's payload, propeller lag and trim.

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
