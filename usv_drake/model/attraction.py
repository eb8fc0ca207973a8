"""Goal attraction (paper Eq. 14-15) in the saturated velocity form of the reference program."""

import math

import numpy as np

from usv_drake.model import ieee_math


def goal_attraction(
    position: np.ndarray, goal: np.ndarray, gain: float, max_length: float
) -> np.ndarray:
    """Attraction toward the goal: ``gain * min(ρ_g, max_length) * unit(g - p)``.

    Within ``max_length`` of the goal this is the paper's ``η (g - p)``; farther away its
    magnitude is held at ``gain * max_length`` so a distant goal does not demand a huge speed.

    Args:
        position: Vessel position(s), shape ``(..., 2)``.
        goal: Goal position, shape ``(2,)`` or broadcastable.
        gain: ``K_N`` (``η``), 1/s.
        max_length: Saturation length ``d_max`` (m).

    Returns:
        The attraction, same shape as ``position``; zero at the goal.
    """
    to_goal = np.asarray(goal, dtype=float) - position
    # √(x·x + y·y) rather than hypot: it rounds as the reference program's transcription.
    x, y = to_goal[..., 0:1], to_goal[..., 1:2]
    distance = np.sqrt(x * x + y * y)
    heading = ieee_math.atan2_array(y, x)
    magnitude = gain * np.minimum(distance, max_length)
    # The reference program goes through the angle (cos, sin of atan2); so do we, to stay
    # bit-compatible with it.
    sine, cosine = ieee_math.sincos_array(heading)
    return np.concatenate([magnitude * cosine, magnitude * sine], axis=-1)


def goal_attraction_potential(
    position: np.ndarray, goal: np.ndarray, gain: float, max_length: float
) -> np.ndarray:
    """Potential whose negative gradient is :func:`goal_attraction`.

    ``½ K ρ²`` inside ``max_length`` (Eq. 14) and the cone ``K d (ρ - d/2)`` beyond it, which
    joins it with a continuous gradient.

    Args:
        position: Vessel position(s), shape ``(..., 2)``.
        goal: Goal position.
        gain: ``K_N``.
        max_length: Saturation length ``d_max``.

    Returns:
        The potential, shape ``(...)``.
    """
    distance = ieee_math.norm_array(np.asarray(goal, dtype=float) - position)
    inside = 0.5 * gain * (distance * distance)
    outside = gain * max_length * (distance - 0.5 * max_length)
    return np.where(distance <= max_length, inside, outside)


def goal_attraction_xy(
    position: tuple[float, float], goal: tuple[float, float], gain: float, max_length: float
) -> tuple[float, float]:
    """:func:`goal_attraction` for one vessel in Python floats, bit-identical.

    Args:
        position: The vessel's position.
        goal: The goal.
        gain: ``K_N``.
        max_length: ``d_max`` (m).

    Returns:
        The attraction as ``(x, y)``.
    """
    dx = goal[0] - position[0]
    dy = goal[1] - position[1]
    heading = ieee_math.atan2(dy, dx)
    distance = math.sqrt(dx * dx + dy * dy)  # as the array form: no hypot
    magnitude = gain * ieee_math.minimum(distance, max_length)
    sine, cosine = ieee_math.sincos(heading)
    return magnitude * cosine, magnitude * sine
