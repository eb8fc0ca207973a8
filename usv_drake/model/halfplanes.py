"""The closest point of a box cut by half-planes: the 2-D QP of the safety filter and of ORCA.

Both the CBF safety filter and ORCA choose a vessel's next velocity ``u`` as the point
closest to a preferred one within a convex polygon: the per-axis box of ``confine``
intersected with half-planes ``n_k · u ≥ b_k``. In two dimensions that projection has an
exact finite answer: it is the preferred point itself when feasible, otherwise the foot of
the perpendicular on one edge's line, or a vertex where two lines cross. Every candidate is
computed, the infeasible ones are discarded, and the nearest feasible one is the solution.
That is ``O(m²)`` candidates for ``m`` rows, evaluated for all vessels at once without a
loop, and accurate to rounding (a QP solver would stop at its tolerance). Rows that hold at
all four corners of the box hold on all of it, so they are dropped first: what remains
is usually a handful of rows even when hundreds were given.

Arrays broadcast over leading axes: one vessel has ``point`` of shape ``(2,)`` and
``normals`` of shape ``(K, 2)``; a fleet ``(N, 2)`` and ``(N, K, 2)``.
"""

from typing import NamedTuple

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.small_matrices import dot2

#: A candidate counts as feasible when it violates no normalised row by more than this (m/s).
FEASIBILITY_TOLERANCE = 1e-12

#: Rows whose normals are shorter than this are constant: satisfied or not whatever ``u``.
ZERO_NORMAL = 1e-300

#: Two lines whose unit normals' cross product is below this are taken as parallel.
PARALLEL = 1e-12


class Projection(NamedTuple):
    """The closest feasible point.

    Attributes:
        point: The solution, shape ``(..., 2)``; where infeasible, the input point.
        feasible: Whether the polygon is non-empty, shape ``(...)``.
    """

    point: np.ndarray
    feasible: np.ndarray


def box_rows(lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box ``lower ≤ u ≤ upper`` as four rows ``n · u ≥ b``.

    Args:
        lower: Shape ``(..., 2)``.
        upper: Shape ``(..., 2)``.

    Returns:
        ``(normals, offsets)`` of shapes ``(..., 4, 2)`` and ``(..., 4)``.
    """
    lead = np.broadcast_shapes(np.shape(lower)[:-1], np.shape(upper)[:-1])
    normals = np.broadcast_to(
        np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]), (*lead, 4, 2)
    )
    lower = np.broadcast_to(lower, (*lead, 2))
    upper = np.broadcast_to(upper, (*lead, 2))
    offsets = np.concatenate([lower, -upper], axis=-1)
    return normals, offsets


def _binding_rows(
    normals: np.ndarray, offsets: np.ndarray, lower: np.ndarray, upper: np.ndarray, lead: tuple
) -> tuple[np.ndarray, np.ndarray]:
    """The rows that some corner of the box violates, padded to a common count."""
    if normals.shape[-2] == 0:
        return normals, offsets
    lower = np.broadcast_to(lower, (*lead, 2))
    upper = np.broadcast_to(upper, (*lead, 2))
    corners = np.stack(
        [
            lower,
            np.stack([upper[..., 0], lower[..., 1]], -1),
            upper,
            np.stack([lower[..., 0], upper[..., 1]], -1),
        ],
        axis=-2,
    )
    at_corners = (
        normals[..., :, None, 0] * corners[..., None, :, 0]
        + normals[..., :, None, 1] * corners[..., None, :, 1]
    ) - offsets[..., None]
    needed = ~np.all(at_corners >= 0.0, axis=-1)
    width = int(needed.sum(axis=-1).max(initial=0))
    order = np.argsort(~needed, axis=-1, kind="stable")[..., :width]
    keep = np.take_along_axis(needed, order, axis=-1)
    picked_n = np.take_along_axis(normals, order[..., None], axis=-2)
    picked_b = np.take_along_axis(offsets, order, axis=-1)
    return np.where(keep[..., None], picked_n, 0.0), np.where(keep, picked_b, -1.0)


def project(
    point: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> Projection:
    """The point of ``{lower ≤ u ≤ upper, normals · u ≥ offsets}`` closest to ``point``.

    Rows with a zero normal (padding, or a constraint that does not depend on ``u``) are
    satisfied when their offset is at most 0 and make the polygon empty otherwise.

    Args:
        point: The preferred velocity, shape ``(..., 2)``.
        normals: Row normals ``n_k``, shape ``(..., K, 2)``; ``K`` may be 0.
        offsets: Row offsets ``b_k``, shape ``(..., K)``.
        lower: The box's lower corner, shape ``(..., 2)``.
        upper: The box's upper corner, shape ``(..., 2)``.

    Returns:
        The solution and whether the polygon is non-empty.
    """
    point = np.asarray(point, dtype=float)
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    box_n, box_b = box_rows(lower, upper)
    lead = np.broadcast_shapes(point.shape[:-1], box_b.shape[:-1], np.shape(offsets)[:-1])
    normals = np.broadcast_to(normals, (*lead, *np.shape(normals)[-2:]))
    offsets = np.broadcast_to(offsets, (*lead, np.shape(offsets)[-1]))
    normals, offsets = _binding_rows(normals, offsets, lower, upper, lead)
    # Unit normals, so that the tolerance and the parallel test are in m/s and radians.
    length = ieee_math.hypot_array(normals[..., 0], normals[..., 1])
    constant = length < ZERO_NORMAL
    safe = np.where(constant, 1.0, length)
    unit = np.where(constant[..., None], 0.0, normals / safe[..., None])
    bound = np.where(constant, np.where(offsets <= 0.0, -1.0, np.inf), offsets / safe)
    unit = np.concatenate([np.broadcast_to(box_n, (*lead, 4, 2)), unit], axis=-2)
    bound = np.concatenate([np.broadcast_to(box_b, (*lead, 4)), bound], axis=-1)
    point = np.broadcast_to(point, (*lead, 2))

    finite = np.isfinite(bound)
    line = np.where(finite, bound, 0.0)
    # Feet of the perpendiculars from the point on every line.
    gap = line - (unit[..., 0] * point[..., None, 0] + unit[..., 1] * point[..., None, 1])
    feet = point[..., None, :] + gap[..., None] * unit
    # Vertices: every pair of lines that cross.
    rows = unit.shape[-2]
    first, second = np.triu_indices(rows, k=1)
    n1, n2 = unit[..., first, :], unit[..., second, :]
    b1, b2 = line[..., first], line[..., second]
    det = n1[..., 0] * n2[..., 1] - n1[..., 1] * n2[..., 0]
    crossing = (np.abs(det) > PARALLEL) & finite[..., first] & finite[..., second]
    det = np.where(crossing, det, 1.0)
    vx = (b1 * n2[..., 1] - b2 * n1[..., 1]) / det
    vy = (n1[..., 0] * b2 - n2[..., 0] * b1) / det
    vertices = np.stack([vx, vy], axis=-1)
    candidates = np.concatenate([point[..., None, :], feet, vertices], axis=-2)
    usable = np.concatenate(
        [np.ones((*lead, 1), bool), finite, crossing],
        axis=-1,
    )
    candidates = np.where(usable[..., None], candidates, 0.0)
    slack = (
        unit[..., None, :, 0] * candidates[..., :, None, 0]
        + unit[..., None, :, 1] * candidates[..., :, None, 1]
    ) - bound[..., None, :]
    feasible = usable & np.all(slack >= -FEASIBILITY_TOLERANCE, axis=-1)
    offset = candidates - point[..., None, :]
    distance = np.where(feasible, dot2(offset, offset), np.inf)
    best = np.argmin(distance, axis=-1)
    chosen = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    any_feasible = np.any(feasible, axis=-1)
    return Projection(np.where(any_feasible[..., None], chosen, point), any_feasible)
