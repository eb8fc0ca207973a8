"""Neighbour search for large fleets: what each vessel's sensor reports, for all at once.

A k-d tree (``scipy.spatial.cKDTree``) finds candidate pairs in ``O(N log N)`` instead of
looking at all ``N²`` pairs. The trees' own distance test only proposes candidates (with a
small margin); the decision is the per-vessel sensor's own test, ``hypot(Δx, Δy) - radius
≤ range``, evaluated on the same numbers, so both fleet modes detect exactly the same
things, in the same order: the other vessels in fleet order, then the obstacles in order.
"""

from collections.abc import Iterator
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from usv_drake.model import ieee_math

#: Relative and absolute margin on the trees' search radius; candidates are re-tested exactly.
SEARCH_MARGIN = 1e-9

#: Distance between batch members along the trees' third axis (m): far beyond twice the
#: sane bound plus any detection range, so no search radius reaches another member.
MEMBER_GAP = 1e9


class Detections(NamedTuple):
    """What every vessel detects, padded to a common length.

    Attributes:
        rows: Detected obstacles as rows ``(x, y, radius)``, shape ``(N, K, 3)``; other
            vessels are points (radius 0). Padding rows are zero.
        counts: Number of detections per vessel, shape ``(N,)``.
    """

    rows: np.ndarray
    counts: np.ndarray


class NeighbourSearch:
    """Finds, for every vessel, the vessels and obstacles within its detection range.

    Args:
        obstacles: Fixed obstacles as rows ``(x, y, radius)``, shape ``(M, 3)``.
        detection_range: ``R`` (m): a thing is detected when its surface is this close.
        sees_vessels: Per vessel, shape ``(N,)``: it reports the other vessels too.
        active: Per vessel, shape ``(N,)``: its detections are wanted at all (the others get
            none, and no work is spent on them).
        members: Per vessel, shape ``(N,)``: the batch member it belongs to (``None``: all
            one fleet). Vessels and obstacles of different members never detect each other.
        obstacle_members: Per obstacle, shape ``(M,)``: its batch member (with ``members``).
    """

    def __init__(
        self,
        obstacles: np.ndarray,
        detection_range: float,
        sees_vessels: np.ndarray,
        active: np.ndarray,
        members: np.ndarray | None = None,
        obstacle_members: np.ndarray | None = None,
    ):
        self._obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
        self._range = float(detection_range)
        self._sees_vessels = np.asarray(sees_vessels, dtype=bool) & np.asarray(active, bool)
        self._active = np.asarray(active, dtype=bool)
        self._size = len(self._active)
        # Members are kept apart by a third tree coordinate, the member index times a gap
        # wider than any search radius between sane positions: the trees only propose
        # candidates, and within a member the third coordinates are equal.
        self._member_axis = self._obstacle_axis = None
        if members is not None:
            self._member_axis = MEMBER_GAP * np.asarray(members, dtype=float)[:, None]
            obstacle_axis = MEMBER_GAP * np.asarray(obstacle_members, dtype=float)
            self._obstacle_axis = obstacle_axis.reshape(-1, 1)
        obstacles_present = len(self._obstacles) > 0
        self._obstacle_tree = (
            cKDTree(self._obstacle_points(self._obstacles)) if obstacles_present else None
        )
        largest = float(self._obstacles[:, 2].max()) if len(self._obstacles) else 0.0
        self._obstacle_radius = self._padded(self._range + largest)
        self._vessel_radius = self._padded(self._range)

    def _obstacle_points(self, obstacles: np.ndarray) -> np.ndarray:
        """The obstacles' tree coordinates: their centres, and their member's axis."""
        if self._obstacle_axis is None:
            return obstacles[:, :2]
        return np.hstack([obstacles[:, :2], self._obstacle_axis])

    @staticmethod
    def _padded(radius: float) -> float:
        return radius * (1.0 + SEARCH_MARGIN) + SEARCH_MARGIN

    def detect(self, positions: np.ndarray, obstacles: np.ndarray | None = None) -> Detections:
        """What every vessel detects.

        Args:
            positions: Every vessel's position, shape ``(N, 2)``.
            obstacles: The obstacles' rows now, when they move (same count and radii as
                at construction); ``None``: the fixed rows given then.

        Returns:
            The detections, ordered per vessel as the per-vessel sensor orders them.
        """
        size = self._size
        holders, codes, rows = [], [], []
        points = (
            positions if self._member_axis is None else np.hstack([positions, self._member_axis])
        )
        tree = cKDTree(points)
        obstacle_tree, all_obstacles = self._obstacle_tree, self._obstacles
        if obstacles is not None and obstacle_tree is not None:
            all_obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
            obstacle_tree = cKDTree(self._obstacle_points(all_obstacles))
        if self._sees_vessels.any() and size > 1:
            pairs = tree.query_pairs(self._vessel_radius, output_type="ndarray")
            i = np.concatenate([pairs[:, 0], pairs[:, 1]])
            j = np.concatenate([pairs[:, 1], pairs[:, 0]])
            keep = self._sees_vessels[i]
            i, j = i[keep], j[keep]
            # The sensor's own test: the candidate's position minus the vessel's.
            gap = ieee_math.hypot_array(
                positions[j, 0] - positions[i, 0], positions[j, 1] - positions[i, 1]
            )
            keep = gap <= self._range
            i, j = i[keep], j[keep]
            holders.append(i)
            codes.append(j)
            rows.append(np.column_stack([positions[j], np.zeros(len(j))]))
        if obstacle_tree is not None:
            near = tree.sparse_distance_matrix(
                obstacle_tree, self._obstacle_radius, output_type="ndarray"
            )
            i = near["i"].astype(np.intp)
            m = near["j"].astype(np.intp)
            keep = self._active[i]
            i, m = i[keep], m[keep]
            obstacle = all_obstacles[m]
            surface = (
                ieee_math.hypot_array(
                    obstacle[:, 0] - positions[i, 0], obstacle[:, 1] - positions[i, 1]
                )
                - obstacle[:, 2]
            )
            keep = surface <= self._range
            holders.append(i[keep])
            codes.append(size + m[keep])
            rows.append(obstacle[keep])
        if not holders:
            return _empty(size)
        holder = np.concatenate(holders)
        code = np.concatenate(codes)
        row = np.concatenate(rows) if rows else np.zeros((0, 3))
        if len(holder) == 0:
            return _empty(size)
        order = np.lexsort((code, holder))
        holder, row = holder[order], row[order]
        counts = np.bincount(holder, minlength=size)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        slot = np.arange(len(holder)) - starts[holder]
        width = int(counts.max())
        padded = np.zeros((size, width, 3))
        padded[holder, slot] = row
        return Detections(rows=padded, counts=counts)


def _empty(size: int) -> Detections:
    """No detections for any of ``size`` vessels."""
    return Detections(
        rows=np.zeros((size, 0, 3)),
        counts=np.zeros(size, dtype=np.intp),
    )


def count_groups(counts: np.ndarray) -> Iterator[tuple[int, np.ndarray]]:
    """``(count, rows)`` for every non-zero count: the rows that have that many items.

    Vessels are processed in groups of equal neighbour or detection count, with no padding:
    a sum over padded rows rounds differently from the per-vessel sum over the real ones,
    and the two fleet modes are meant to give the same numbers, not nearly the same.
    """
    tally = np.bincount(counts)  # the counts present, ascending, as np.unique lists them
    for count in np.flatnonzero(tally[1:]) + 1:
        yield int(count), np.flatnonzero(counts == count)
