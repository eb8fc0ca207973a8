"""An exponential repulsion law, installed as a plug-in of usv_drake.

Each obstacle within the influence range ``ρ₀`` pushes the vessel straight away from its
centre with ``F = k e^{-3ρ/ρ₀}``, where ``ρ`` is the distance to its surface: strongest
at contact (``k``), a twentieth of that at the edge of the range. Its potential is
``U = (k ρ₀ / 3) e^{-3ρ/ρ₀}``, whose negative gradient the force is.

``pyproject.toml`` registers :data:`EXPONENTIAL` in the entry-point group
``usv_drake.laws`` under the name it carries, so once the package is installed a scenario
says ``avoidance.law: exponential``. The arithmetic is usv_drake's portable kind (``+ - * /``
and :mod:`usv_drake.model.ieee_math`), so runs give the same bytes on every machine.
"""

import numpy as np

from usv_drake.model.ieee_math import exp_array, hypot_array

#: How many e-foldings the force decays across the influence range.
DECAY = 3.0


def _geometry(position, obstacles, params, mask):
    """Per obstacle: the way from its centre to the vessel, that length, and the force's size."""
    position = np.asarray(position, dtype=float)
    obstacles = np.asarray(obstacles, dtype=float)
    away = position[..., None, :] - obstacles[..., :2]
    centre = hypot_array(away[..., 0], away[..., 1])
    surface = np.maximum(centre - obstacles[..., 2], 0.0)
    active = surface < params.influence_range
    if mask is not None:
        active = active & np.asarray(mask, dtype=bool)
    decay = exp_array(-DECAY * surface / params.influence_range)
    return away, centre, np.where(active, decay, 0.0)


class ExponentialLaw:
    """``F = k e^{-3ρ/ρ₀}`` away from each obstacle within ``ρ₀`` (a ``RepulsionLaw``)."""

    name = "exponential"

    def force(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """The force, shape ``(..., 2)``."""
        away, centre, decay = _geometry(position, obstacles, params, mask)
        length = np.where(centre > 0.0, centre, 1.0)
        size = params.gain * decay / length
        return np.stack(
            [(size * away[..., 0]).sum(axis=-1), (size * away[..., 1]).sum(axis=-1)], axis=-1
        )

    def potential(self, position, obstacles, goal, params, mask=None) -> np.ndarray:
        """The potential, shape ``(...)``."""
        _, _, decay = _geometry(position, obstacles, params, mask)
        return (params.gain * params.influence_range / DECAY * decay).sum(axis=-1)


#: The law the entry point registers.
EXPONENTIAL = ExponentialLaw()
