"""Neighbour search for large fleets: what each vessel's sensor reports, for all at once.

A k-d tree (``scipy.spatial.cKDTree``) finds candidate pairs in ``O(N log N)`` instead of
looking at all ``N²`` pairs. The trees' own distance test only proposes candidates (with a
small margin); the decision is the per-vessel sensor's own test, ``hypot(Δx, Δy) - radius
≤ range``, evaluated on the same numbers, so both fleet modes detect exactly the same
things, in the same order: the other vessels in fleet order, then the obstacles in order.

The candidates are kept from step to step (a Verlet list): they are the pairs within the
range plus a skin, listed where the vessels were when the list was made, and they hold
every pair within the range for as long as no vessel has moved half the skin from there.
A step then costs the exact test on the candidates; the trees are built again only when
a vessel has moved that far, or when the obstacles move.
"""

from collections.abc import Iterator
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from usv_drake.model import ieee_math

#: Relative and absolute margin on the trees' search radius; candidates are re-tested exactly.
SEARCH_MARGIN = 1e-9

#: How far beyond the detection range a pair is kept on the candidate list (m).
SKIN = 1.0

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
        self._obstacle_radius = self._padded(self._range + largest + SKIN)
        self._vessel_radius = self._padded(self._range + SKIN)
        self._listed_at: np.ndarray | None = None  # the positions the candidates were listed at
        self._candidates: tuple[np.ndarray, np.ndarray] | None = None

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
        all_obstacles = self._obstacles
        if obstacles is not None and len(all_obstacles):
            all_obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
        if obstacles is not None or not self._still_listed(positions):
            self._candidates = self._list_candidates(positions, all_obstacles)
            self._listed_at = None if obstacles is not None else positions.copy()
        holder, code = self._candidates
        vessel = code < size
        other = np.where(vessel, code, 0)
        obstacle = all_obstacles[np.where(vessel, 0, code - size)] if len(all_obstacles) else None
        # The sensor's own tests: the candidate's position minus the vessel's, less its radius.
        if obstacle is None:
            target_x, target_y, radius = positions[other, 0], positions[other, 1], 0.0
        else:
            target_x = np.where(vessel, positions[other, 0], obstacle[:, 0])
            target_y = np.where(vessel, positions[other, 1], obstacle[:, 1])
            radius = np.where(vessel, 0.0, obstacle[:, 2])
        gap = ieee_math.hypot_array(
            target_x - positions[holder, 0], target_y - positions[holder, 1]
        )
        surface = np.where(vessel, gap, gap - radius)
        keep = surface <= self._range
        holder = holder[keep]
        if len(holder) == 0:
            return _empty(size)
        row = np.column_stack([target_x[keep], target_y[keep], np.where(vessel, 0.0, radius)[keep]])
        counts = np.bincount(holder, minlength=size)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        slot = np.arange(len(holder)) - starts[holder]
        width = int(counts.max())
        padded = np.zeros((size, width, 3))
        padded[holder, slot] = row
        return Detections(rows=padded, counts=counts)

    def _still_listed(self, positions: np.ndarray) -> bool:
        """Whether no vessel has moved half the skin since the candidates were listed.

        Per axis: a move of at most ``SKIN / (2√2)`` along each is at most ``SKIN / 2``.
        """
        if self._listed_at is None or self._listed_at.shape != positions.shape:
            return False
        moved = np.abs(positions - self._listed_at).max(initial=0.0)
        return bool(moved <= 0.35 * SKIN)  # 0.35 < 1/(2√2) = 0.3536

    def _list_candidates(
        self, positions: np.ndarray, obstacles: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Every (vessel, thing) pair within the range and the skin: ``(holders, codes)``.

        A code below ``N`` is another vessel, ``N + m`` obstacle ``m``; sorted by holder,
        then code, the order the detections take.
        """
        size = self._size
        holders, codes = [], []
        points = (
            positions if self._member_axis is None else np.hstack([positions, self._member_axis])
        )
        tree = cKDTree(points)
        if self._sees_vessels.any() and size > 1:
            pairs = tree.query_pairs(self._vessel_radius, output_type="ndarray")
            i = np.concatenate([pairs[:, 0], pairs[:, 1]])
            j = np.concatenate([pairs[:, 1], pairs[:, 0]])
            keep = self._sees_vessels[i]
            holders.append(i[keep])
            codes.append(j[keep])
        if len(obstacles):
            obstacle_tree = (
                self._obstacle_tree
                if obstacles is self._obstacles
                else cKDTree(self._obstacle_points(obstacles))
            )
            near = tree.sparse_distance_matrix(
                obstacle_tree, self._obstacle_radius, output_type="ndarray"
            )
            i = near["i"].astype(np.intp)
            m = near["j"].astype(np.intp)
            keep = self._active[i]
            holders.append(i[keep])
            codes.append(size + m[keep])
        if not holders:
            return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
        holder = np.concatenate(holders).astype(np.intp)
        code = np.concatenate(codes).astype(np.intp)
        order = np.lexsort((code, holder))
        return holder[order], code[order]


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
