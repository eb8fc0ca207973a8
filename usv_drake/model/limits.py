"""Speed and acceleration limits of the kinematic vessel."""

from types import ModuleType

import numpy as np


def confine(
    velocity: np.ndarray,
    command: np.ndarray,
    max_speed: float,
    max_acceleration: float,
    time_step: float,
    ops: ModuleType = np,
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
        ops: Where ``maximum`` and ``minimum`` come from: NumPy for arrays, or
            :mod:`usv_drake.model.float_ops` for one axis of one vessel as Python floats
            (the same rounding, without NumPy's cost per call).

    Returns:
        The confined velocity, same shape as ``command`` (a float with ``float_ops``).
    """
    step = max_acceleration * time_step
    # minimum(maximum(...)) is np.clip without its Python overhead (this runs per vessel per
    # step in the per-vessel diagram).
    limited = ops.minimum(ops.maximum(command, velocity - step), velocity + step)
    return ops.minimum(ops.maximum(limited, -max_speed), max_speed)
