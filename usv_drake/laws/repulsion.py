"""Obstacle repulsion laws and their potentials (paper Eq. 16-17)."""

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

# Below this surface distance (m) the repulsion is evaluated as if at this distance, so that
# a vessel exactly on an obstacle gets a large finite push instead of a division by zero.
MIN_DISTANCE = 1e-6


def _surface_geometry(position: np.ndarray, obstacles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances to the obstacles' surfaces and unit vectors pointing away from them.

    Args:
        position: One position, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.

    Returns:
        ``(distance, away)``: shapes ``(M,)`` and ``(M, 2)``. Where the position is exactly on
        an obstacle's centre, ``away`` is ``(1, 0)`` so the push stays well defined.
    """
    delta = position - obstacles[:, :2]
    centre_distance = np.hypot(delta[:, 0], delta[:, 1])
    safe = np.where(centre_distance > 0.0, centre_distance, 1.0)
    away = np.where(centre_distance[:, None] > 0.0, delta / safe[:, None], [1.0, 0.0])
    return centre_distance - obstacles[:, 2], away


def traditional_repulsion(
    position: np.ndarray, obstacles: np.ndarray, gain: float, influence_range: float
) -> np.ndarray:
    """Traditional APF repulsion ``Σ k (1/ρ - 1/ρ₀) / ρ² · unit(p - q)`` over ``ρ ≤ ρ₀``.

    ``ρ`` is the distance to the obstacle's surface (its centre for a point obstacle). With
    ``k = 1`` and ``ρ₀ = R`` this is the reference program's ``compute_repulsion``.

    Args:
        position: The vessel's position, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``; may be empty.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).

    Returns:
        The repulsive force, shape ``(2,)``; zero beyond ``ρ₀``.
    """
    if len(obstacles) == 0:
        return np.zeros(2)
    distance, away = _surface_geometry(position, obstacles)
    inside = distance <= influence_range
    rho = np.maximum(distance[inside], MIN_DISTANCE)
    magnitude = gain * (1.0 / rho - 1.0 / influence_range) / rho**2
    return magnitude @ away[inside]


def traditional_repulsion_potential(
    position: np.ndarray, obstacles: np.ndarray, gain: float, influence_range: float
) -> float:
    """Potential of :func:`traditional_repulsion`: ``Σ ½ k (1/ρ - 1/ρ₀)²`` over ``ρ ≤ ρ₀``.

    Args:
        position: The vessel's position, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).

    Returns:
        The potential (a float).
    """
    if len(obstacles) == 0:
        return 0.0
    distance, _ = _surface_geometry(position, obstacles)
    rho = np.maximum(distance[distance <= influence_range], MIN_DISTANCE)
    return float(np.sum(0.5 * gain * (1.0 / rho - 1.0 / influence_range) ** 2))


@dataclass(frozen=True)
class RepulsionParams:
    """Parameters shared by the repulsion laws (each law reads the ones it needs).

    Attributes:
        gain: ``k``.
        influence_range: ``ρ₀`` (m): no force beyond this surface distance.
    """

    gain: float = 1.0
    influence_range: float = 1.0


class RepulsionLaw(NamedTuple):
    """A repulsion law: its force and the potential whose negative gradient it is.

    Both are called as ``f(position, obstacles, goal, params)`` with ``position`` and
    ``goal`` of shape ``(2,)``, ``obstacles`` rows ``(x, y, radius)`` and
    :class:`RepulsionParams`; the force returns shape ``(2,)``, the potential a float.
    """

    force: Callable[[np.ndarray, np.ndarray, np.ndarray, RepulsionParams], np.ndarray]
    potential: Callable[[np.ndarray, np.ndarray, np.ndarray, RepulsionParams], float]


#: Every selectable repulsion law, by the name scenarios use (``avoidance.law``).
LAWS: dict[str, RepulsionLaw] = {
    "traditional": RepulsionLaw(
        force=lambda p, obstacles, goal, prm: traditional_repulsion(
            p, obstacles, prm.gain, prm.influence_range
        ),
        potential=lambda p, obstacles, goal, prm: traditional_repulsion_potential(
            p, obstacles, prm.gain, prm.influence_range
        ),
    ),
}


def repulsion(
    law: str,
    position: np.ndarray,
    obstacles: np.ndarray,
    goal: np.ndarray,
    params: RepulsionParams,
) -> np.ndarray:
    """The force of the named law (see :data:`LAWS`).

    Args:
        law: A key of :data:`LAWS`.
        position: The vessel's position, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.
        goal: The vessel's own goal (a follower's is its slot at the goal), shape ``(2,)``.
        params: The law's parameters.

    Returns:
        The repulsive force, shape ``(2,)``.
    """
    if len(obstacles) == 0:
        return np.zeros(2)
    return LAWS[law].force(position, obstacles, goal, params)
