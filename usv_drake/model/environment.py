"""The water and the air the vessels sail in: an ocean current and a wind (pure NumPy).

Directions are where the flow goes *toward*, in radians counter-clockwise from the world
``+x`` axis (the convention of the vessels' headings). The current may vary slowly: its
speed and direction oscillate sinusoidally with ``period`` around their mean values (a
tidal-like variation); with zero amplitudes it is constant.

These dataclasses are also the scenario's ``environment`` section, so each parameter and
the values it accepts are declared once.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.constraints import finite, not_negative, positive
from usv_drake.model.sea_state import WaveParams


@dataclass
class CurrentParams:
    """An ocean current, constant or varying slowly (sinusoidally) in speed and direction.

    Attributes:
        speed: Mean speed (m/s).
        direction: Mean direction it flows toward (rad, counter-clockwise from +x).
        speed_amplitude: Amplitude of the speed's oscillation (m/s).
        direction_amplitude: Amplitude of the direction's oscillation (rad).
        period: Period of the oscillation (s).
    """

    speed: float = not_negative(0.0)
    direction: float = finite(0.0)
    speed_amplitude: float = not_negative(0.0)
    direction_amplitude: float = finite(0.0)
    period: float = positive(600.0)


@dataclass
class WindParams:
    """A constant wind.

    Attributes:
        speed: Speed (m/s).
        direction: Direction it blows toward (rad, counter-clockwise from +x).
    """

    speed: float = not_negative(0.0)
    direction: float = finite(0.0)


@dataclass
class EnvironmentParams:
    """What the water and the air do.

    Current and wind act on the Otter plant only; the waves act on the Otter (loads and
    drift) and on the kinematic plant (their Stokes drift).

    Attributes:
        current: The ocean current.
        wind: The wind.
        waves: The sea state (calm by default).
    """

    current: CurrentParams = field(default_factory=CurrentParams)
    wind: WindParams = field(default_factory=WindParams)
    waves: WaveParams = field(default_factory=WaveParams)

    def is_calm(self) -> bool:
        """No current and no wind (the waves are asked separately: ``waves.is_calm()``)."""
        c = self.current
        return c.speed == 0 and c.speed_amplitude == 0 and self.wind.speed == 0


def environment_at(params: EnvironmentParams, time: float) -> np.ndarray:
    """The current and wind velocities at ``time``.

    Args:
        params: The environment.
        time: Simulation time (s).

    Returns:
        ``[current_x, current_y, wind_x, wind_y]`` (m/s, world frame).
    """
    current, wind = params.current, params.wind
    phase = ieee_math.sin(2.0 * math.pi * time / current.period)
    speed = current.speed + current.speed_amplitude * phase
    direction = current.direction + current.direction_amplitude * phase
    return np.array(
        [
            speed * ieee_math.cos(direction),
            speed * ieee_math.sin(direction),
            wind.speed * ieee_math.cos(wind.direction),
            wind.speed * ieee_math.sin(wind.direction),
        ]
    )
