"""Speed and acceleration limits of the kinematic vessel."""

import numpy as np


def confine(
    velocity: np.ndarray,
    command: np.ndarray,
    max_speed: float,
    max_acceleration: float,
    time_step: float,
) -> np.ndarray:
    """Limits a velocity command per axis, as the reference program does.

    Each axis is first held within ``max_acceleration * time_step`` of the current velocity,
    then within ``±max_speed``. It is a box limit, not a norm limit.

    Args:
        velocity: Current velocity, shape ``(..., 2)``.
        command: Requested velocity, same shape.
        max_speed: Speed limit per axis (m/s).
        max_acceleration: Acceleration limit per axis (m/s²).
        time_step: Control period (s).

    Returns:
        The confined velocity, same shape as ``command``.
    """
    step = max_acceleration * time_step
    # minimum(maximum(...)) is np.clip without its Python overhead (this runs per vessel per
    # step in the per-vessel diagram).
    limited = np.minimum(np.maximum(command, velocity - step), velocity + step)
    return np.minimum(np.maximum(limited, -max_speed), max_speed)


def confine_xy(
    vx: float, vy: float, ux: float, uy: float, max_speed: float, step: float
) -> tuple[float, float]:
    """:func:`confine` of one vessel in Python floats, bit-identical.

    The per-vessel diagram calls this for every plant and follower every step, so
    ``np.minimum(np.maximum(…))`` is written out, the same four steps for each axis (a
    NaN command stays NaN; on a tie of zeros the second operand wins, as in NumPy).

    Args:
        vx: The current velocity's first axis (m/s).
        vy: Its second axis.
        ux: The requested velocity's first axis.
        uy: Its second axis.
        max_speed: Speed limit (m/s).
        step: ``max_acceleration · time_step``, computed once by the caller (m/s).

    Returns:
        The confined velocity as ``(x, y)``.
    """
    low = vx - step
    value = ux if (ux > low or ux != ux) else low
    high = vx + step
    value = value if (value < high or value != value) else high
    value = value if (value > -max_speed or value != value) else -max_speed
    x = value if (value < max_speed or value != value) else max_speed
    low = vy - step
    value = uy if (uy > low or uy != uy) else low
    high = vy + step
    value = value if (value < high or value != value) else high
    value = value if (value > -max_speed or value != value) else -max_speed
    return x, value if (value < max_speed or value != value) else max_speed
