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


def confine_axis(velocity: float, command: float, max_speed: float, step: float) -> float:
    """:func:`confine` on one axis of one vessel, in Python floats, bit-identical.

    The per-vessel diagram calls this twice per vessel per step, so the four
    ``float_ops.maximum``/``minimum`` of ``confine(..., ops=float_ops)`` are written out
    here (a NaN command stays NaN; on a tie of zeros the second operand wins, as in NumPy).

    Args:
        velocity: The current velocity on this axis (m/s).
        command: The requested one.
        max_speed: Speed limit (m/s).
        step: ``max_acceleration · time_step``, computed once by the caller (m/s).

    Returns:
        The confined velocity on this axis.
    """
    low = velocity - step
    value = command if (command > low or command != command) else low
    high = velocity + step
    value = value if (value < high or value != value) else high
    value = value if (value > -max_speed or value != value) else -max_speed
    return value if (value < max_speed or value != value) else max_speed
