"""The environment every vessel sails in: an ocean current and a wind, as one system."""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

#: The environment output: ``[current_x, current_y, wind_x, wind_y]`` (m/s, world frame).
ENVIRONMENT_SIZE = 4


@dataclass(frozen=True)
class EnvironmentParams:
    """Current and wind.

    Directions are where the flow goes *toward*, in radians counter-clockwise from the
    world ``+x`` axis (the convention of the vessels' headings).

    The current may vary slowly: its speed and direction oscillate sinusoidally with
    ``period`` around their mean values (a tidal-like variation); with zero amplitudes it
    is constant.

    Attributes:
        current_speed: Mean current speed (m/s).
        current_direction: Mean current direction (rad).
        current_speed_amplitude: Amplitude of the speed's oscillation (m/s).
        current_direction_amplitude: Amplitude of the direction's oscillation (rad).
        current_period: Period of the oscillation (s).
        wind_speed: Wind speed (m/s), constant.
        wind_direction: Wind direction (rad), constant.
    """

    current_speed: float = 0.0
    current_direction: float = 0.0
    current_speed_amplitude: float = 0.0
    current_direction_amplitude: float = 0.0
    current_period: float = 600.0
    wind_speed: float = 0.0
    wind_direction: float = 0.0


def environment_at(params: EnvironmentParams, time: float) -> np.ndarray:
    """The current and wind velocities at ``time``.

    Args:
        params: The environment.
        time: Simulation time (s).

    Returns:
        ``[current_x, current_y, wind_x, wind_y]`` (m/s, world frame).
    """
    phase = math.sin(2.0 * math.pi * time / params.current_period)
    speed = params.current_speed + params.current_speed_amplitude * phase
    direction = params.current_direction + params.current_direction_amplitude * phase
    return np.array(
        [
            speed * math.cos(direction),
            speed * math.sin(direction),
            params.wind_speed * math.cos(params.wind_direction),
            params.wind_speed * math.sin(params.wind_direction),
        ]
    )


class Environment(LeafSystem):
    """Publishes the current and the wind; one instance feeds every plant and autopilot.

    The output is a function of time alone (no state, no inputs), so it can be evaluated
    any number of times; plants sample it at their update times and hold it over the
    control period.

    Ports:
        environment (output, 4): ``[current_x, current_y, wind_x, wind_y]`` (m/s).

    Args:
        params: The environment.
    """

    def __init__(self, params: EnvironmentParams):
        super().__init__()
        self._params = params
        self.environment_port = self.DeclareVectorOutputPort(
            "environment",
            ENVIRONMENT_SIZE,
            self._calc_environment,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _calc_environment(self, context, output) -> None:
        output.set_value(environment_at(self._params, context.get_time()))
