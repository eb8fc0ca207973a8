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
        position: Positions, shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.

    Returns:
        ``(distance, away)``: shapes ``(..., M)`` and ``(..., M, 2)``. Where a position is
        exactly on an obstacle's centre, ``away`` is ``(1, 0)`` so the push stays defined.
    """
    delta = position[..., None, :] - obstacles[..., :2]
    centre_distance = np.hypot(delta[..., 0], delta[..., 1])
    on_centre = centre_distance == 0.0
    safe = np.where(on_centre, 1.0, centre_distance)
    away = np.where(on_centre[..., None], [1.0, 0.0], delta / safe[..., None])
    return centre_distance - obstacles[..., 2], away


def _distance_floor(influence_range: float) -> float:
    """:data:`MIN_DISTANCE`, or half the range when the range is smaller still.

    The floor must stay inside the range: evaluated beyond ``ρ₀``, ``1/ρ - 1/ρ₀`` turns
    negative and the "repulsion" would pull a vessel onto the obstacle.
    """
    return min(MIN_DISTANCE, 0.5 * influence_range)


def _active(distance: np.ndarray, influence_range: float, mask: np.ndarray | None) -> np.ndarray:
    """Which obstacles act: within the influence range, and present (``mask``)."""
    inside = distance <= influence_range
    return inside if mask is None else inside & mask


def traditional_repulsion(
    position: np.ndarray,
    obstacles: np.ndarray,
    gain: float,
    influence_range: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Traditional APF repulsion ``Σ k (1/ρ - 1/ρ₀) / ρ² · unit(p - q)`` over ``ρ ≤ ρ₀``.

    ``ρ`` is the distance to the obstacle's surface (its centre for a point obstacle). With
    ``k = 1`` and ``ρ₀ = R`` this is the reference program's ``compute_repulsion``.

    Args:
        position: Position(s), shape ``(..., 2)``: one vessel, or a fleet.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``; ``M`` may be 0.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).
        mask: Optional, shape ``(..., M)``: which rows are real (padding rows are False).

    Returns:
        The repulsive force, shape ``(..., 2)``; zero beyond ``ρ₀``.
    """
    distance, away = _surface_geometry(position, obstacles)
    rho = np.maximum(distance, _distance_floor(influence_range))
    magnitude = gain * (1.0 / rho - 1.0 / influence_range) / rho**2
    magnitude = np.where(_active(distance, influence_range, mask), magnitude, 0.0)
    return np.matmul(magnitude[..., None, :], away)[..., 0, :]


def traditional_repulsion_potential(
    position: np.ndarray,
    obstacles: np.ndarray,
    gain: float,
    influence_range: float,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Potential of :func:`traditional_repulsion`: ``Σ ½ k (1/ρ - 1/ρ₀)²`` over ``ρ ≤ ρ₀``.

    Args:
        position: Position(s), shape ``(..., 2)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(..., M, 3)``.
        gain: ``k``.
        influence_range: ``ρ₀`` (m).
        mask: Optional, shape ``(..., M)``: which rows are real.

    Returns:
        The potential, shape ``(...)``.
    """
    distance, _ = _surface_geometry(position, obstacles)
    rho = np.maximum(distance, _distance_floor(influence_range))
    terms = 0.5 * gain * (1.0 / rho - 1.0 / influence_range) ** 2
    return np.where(_active(distance, influence_range, mask), terms, 0.0).sum(axis=-1)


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

    Both are called as ``f(position, obstacles, goal, params, mask=None)`` and broadcast
    over leading axes, so one call serves one vessel or a whole fleet:

    - ``position``: shape ``(..., 2)``;
    - ``obstacles``: rows ``(x, y, radius)``, shape ``(..., M, 3)``;
    - ``goal``: the vessel's own goal, shape ``(..., 2)``;
    - ``params``: :class:`RepulsionParams`;
    - ``mask``: optional, shape ``(..., M)``, False for padding rows.

    The force returns shape ``(..., 2)``, the potential shape ``(...)``.
    """

    force: Callable[..., np.ndarray]
    potential: Callable[..., np.ndarray]


#: Every selectable repulsion law, by the name scenarios use (``avoidance.law``).
LAWS: dict[str, RepulsionLaw] = {
    "traditional": RepulsionLaw(
        force=lambda p, obstacles, goal, prm, mask=None: traditional_repulsion(
            p, obstacles, prm.gain, prm.influence_range, mask
        ),
        potential=lambda p, obstacles, goal, prm, mask=None: traditional_repulsion_potential(
            p, obstacles, prm.gain, prm.influence_range, mask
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
    """The force of the named law on one vessel (see :data:`LAWS` for fleets).

    Args:
        law: A key of :data:`LAWS`.
        position: The vessel's position, shape ``(2,)``.
        obstacles: Rows ``(x, y, radius)``, shape ``(M, 3)``.
        goal: The vessel's own goal (a follower's is its slot at the goal), shape ``(2,)``.
        params: The law's parameters.

    Returns:
        The repulsive force, shape ``(2,)``.
    """
    if len(obstacles) == 0:  # the usual case: nothing in range, skip the arithmetic
        return np.zeros(2)
    return LAWS[law].force(position, obstacles, goal, params)
