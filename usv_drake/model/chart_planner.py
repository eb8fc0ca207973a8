"""The shortest path around round obstacles on a chart: a visibility graph and Dijkstra.

Every obstacle is a disc ``(x, y, r)``. A path must keep a *clearance* ``c`` from every
surface: its centre line stays at least ``r + c`` from every centre. The planner grows
each disc by ``c`` and replaces the grown disc by the regular ``n``-gon that circumscribes
it (:data:`RING_SIDES` sides, corners a hair outside the circumscribed circle). Among
polygons, the shortest path is a polyline through polygon corners (the visibility graph's
classical theorem), and at each corner it bends round the polygon, so each edge
*supports* the polygon at its ends: both of a corner's neighbours on its ring lie on one
side of the edge. The graph keeps only such edges, which leaves a few per cent of the
corner pairs, and tests each against every disc exactly (closest point of the segment to
each centre). Dijkstra then finds the shortest path in the graph.

The path found keeps the clearance from every disc exactly (every edge was tested against
the discs themselves), and it is the shortest path around the polygons, which stand at
most ``(r + c)(sec(π/n) − 1)`` outside the grown discs (2 % of ``r + c`` with 16 sides).

*Two clearances.* A formation is wide, a single hull narrow. With ``clearances = (wide,
narrow)`` the graph has the corners of both growths; an edge must keep ``narrow`` and is
*wide* when it keeps ``wide`` too. A narrow edge costs ``1 + narrow_cost`` times its
length, so the path keeps the formation's clearance wherever that is not much longer,
and threads a passage only the column fits through where it must.

*Start and goal.* A vessel may already be closer to an obstacle than the clearance (a
slot near a rock, a leader pushed aside). An edge from such a point only has to keep the
clearance the point itself has from that obstacle: it may not get any closer.

Only ``+ − × ÷``, square roots and comparisons reach the path, and the corners' angles go
through :mod:`usv_drake.model.ieee_math`, so the path is the same on every machine.
"""

import heapq
from typing import NamedTuple

import numpy as np

from usv_drake.model import ieee_math

#: Sides of the polygon that replaces each grown disc.
RING_SIDES = 16

#: Corners stand this fraction farther out than the circumscribed circle, so that an edge
#: along a polygon's side clears its disc by a margin rounding cannot eat.
RING_SLACK = 1e-9

#: Segment–disc tests per chunk of the visibility test (memory, not results).
CHUNK = 2_000_000


class ChartPath(NamedTuple):
    """A planned path.

    Attributes:
        waypoints: The polyline from start to goal, shape ``(K, 2)``, ``K ≥ 2``.
        wide: Per segment, whether it keeps the wide clearance, shape ``(K − 1,)``.
        length: Its length (m).
        clearance: Per segment, its least distance to any obstacle surface (m), shape
            ``(K − 1,)``; ``inf`` without obstacles.
    """

    waypoints: np.ndarray
    wide: np.ndarray
    length: float
    clearance: np.ndarray


def _ring(discs: np.ndarray, clearance: float, sides: int) -> tuple[np.ndarray, np.ndarray]:
    """Corners of every grown disc's polygon: shape ``(M, sides, 2)``, and the angles' unit."""
    step = 2.0 * np.pi / sides
    angles = step * np.arange(sides)
    unit = np.stack([ieee_math.cos_array(angles), ieee_math.sin_array(angles)], axis=-1)
    radius = (discs[:, 2] + clearance) / ieee_math.cos(np.pi / sides) * (1.0 + RING_SLACK)
    return discs[:, None, :2] + radius[:, None, None] * unit[None, :, :], unit


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def segment_gaps(a: np.ndarray, b: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """Squared distance from each segment to each disc centre, shape ``(P, M)``.

    Args:
        a: Segment starts, shape ``(P, 2)``.
        b: Segment ends, shape ``(P, 2)``.
        discs: Rows ``(x, y, r)``, shape ``(M, 3)``.
    """
    dx = (b[:, 0] - a[:, 0])[:, None]
    dy = (b[:, 1] - a[:, 1])[:, None]
    qx = discs[None, :, 0] - a[:, 0:1]
    qy = discs[None, :, 1] - a[:, 1:2]
    length2 = dx * dx + dy * dy
    safe = np.where(length2 > 0.0, length2, 1.0)
    t = np.clip((qx * dx + qy * dy) / safe, 0.0, 1.0)
    t = np.where(length2 > 0.0, t, 0.0)
    ex = qx - t * dx
    ey = qy - t * dy
    return ex * ex + ey * ey


def point_clearances(points: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """Distance from each point to each disc's surface, shape ``(P, M)``."""
    dx = points[:, None, 0] - discs[None, :, 0]
    dy = points[:, None, 1] - discs[None, :, 1]
    return np.sqrt(dx * dx + dy * dy) - discs[None, :, 2]


def shortest_path(
    start: np.ndarray,
    goal: np.ndarray,
    discs: np.ndarray,
    clearances: tuple[float, ...],
    narrow_cost: float = 1.0,
    sides: int = RING_SIDES,
) -> ChartPath | None:
    """The shortest path from ``start`` to ``goal`` that keeps its clearance from every disc.

    Args:
        start: Shape ``(2,)``.
        goal: Shape ``(2,)``.
        discs: Obstacles, rows ``(x, y, r)``, shape ``(M, 3)``.
        clearances: ``(c,)``, or ``(wide, narrow)`` with ``wide > narrow`` (see the module).
        narrow_cost: What a metre that keeps only the narrow clearance costs beyond a metre.
        sides: Sides of each grown disc's polygon.

    Returns:
        The path, or None when no path keeps the narrow clearance.
    """
    start = np.asarray(start, dtype=float).reshape(2)
    goal = np.asarray(goal, dtype=float).reshape(2)
    discs = np.asarray(discs, dtype=float).reshape(-1, 3)
    narrow = float(clearances[-1])
    wide = float(clearances[0])
    ends = np.stack([start, goal])
    # What each end may keep from each disc: the clearance, or less where it already is.
    end_caps = np.minimum(point_clearances(ends, discs), narrow)
    end_caps_wide = np.minimum(point_clearances(ends, discs), wide)

    corners, turns = [], []
    for clearance in dict.fromkeys(clearances):  # each growth once, widest first
        ring, _ = _ring(discs, clearance, sides)
        # The ring neighbours of each corner, for the supporting-edge test.
        previous = np.roll(ring, 1, axis=1).reshape(-1, 2)
        following = np.roll(ring, -1, axis=1).reshape(-1, 2)
        ring = ring.reshape(-1, 2)
        # A corner inside another disc grown by its own clearance is on no path that
        # keeps that clearance: a narrow corner is on no path at all, a wide one on no
        # wide path (where a narrow path passes, the narrow corners serve).
        if len(ring):
            keep = ~(point_clearances(ring, discs) < clearance).any(axis=1)
            ring, previous, following = ring[keep], previous[keep], following[keep]
        corners.append(ring)
        turns.append(np.concatenate([previous, following], axis=1))
    corners = np.concatenate(corners) if corners else np.zeros((0, 2))
    turns = np.concatenate(turns) if turns else np.zeros((0, 4))
    nodes = np.concatenate([ends, corners])
    count = len(nodes)

    # Candidate edges: pairs i < j that support the polygon at their corner ends, found
    # a block of rows at a time (the pairs are count² / 2, the candidates a few per cent).
    supports = _supporting(nodes, turns)
    edges_a, edges_b, edges_wide = [], [], []
    per_chunk = max(1, CHUNK // max(1, len(discs)))
    rows = max(1, CHUNK // max(1, count))
    pending_i, pending_j = [], []
    for lo in range(0, count, rows):
        block = np.arange(lo, min(count, lo + rows))
        ok = supports(block)  # (rows, count): the edge supports at both ends
        ok &= np.arange(count)[None, :] > block[:, None]
        bi, bj = np.nonzero(ok)
        pending_i.append(block[bi])
        pending_j.append(bj)
    first = np.concatenate(pending_i) if pending_i else np.zeros(0, int)
    second = np.concatenate(pending_j) if pending_j else np.zeros(0, int)

    # Each candidate against every disc, exactly, in chunks.
    for lo in range(0, len(first), per_chunk):
        i, j = first[lo : lo + per_chunk], second[lo : lo + per_chunk]
        if len(discs):
            gaps = segment_gaps(nodes[i], nodes[j], discs)
            reach = discs[None, :, 2] + np.full((len(i), len(discs)), narrow)
            reach_wide = discs[None, :, 2] + np.full((len(i), len(discs)), wide)
            for end in (i, j):
                at_end = np.flatnonzero(end < 2)
                if len(at_end):
                    caps = end_caps[end[at_end]]
                    caps_wide = end_caps_wide[end[at_end]]
                    reach[at_end] = np.minimum(reach[at_end], discs[None, :, 2] + caps)
                    reach_wide[at_end] = np.minimum(
                        reach_wide[at_end], discs[None, :, 2] + caps_wide
                    )
            clear = np.all(gaps >= reach * reach, axis=1)
            clear_wide = clear & np.all(gaps >= reach_wide * reach_wide, axis=1)
        else:
            clear = np.ones(len(i), dtype=bool)
            clear_wide = clear
        edges_a.append(i[clear])
        edges_b.append(j[clear])
        edges_wide.append(clear_wide[clear])
    a = np.concatenate(edges_a) if edges_a else np.zeros(0, int)
    b = np.concatenate(edges_b) if edges_b else np.zeros(0, int)
    is_wide = np.concatenate(edges_wide) if edges_wide else np.zeros(0, bool)
    dx = nodes[b, 0] - nodes[a, 0]
    dy = nodes[b, 1] - nodes[a, 1]
    lengths = np.sqrt(dx * dx + dy * dy)
    costs = np.where(is_wide, lengths, lengths * (1.0 + narrow_cost))
    route = _dijkstra(count, a, b, costs, 0, 1)
    if route is None:
        return None
    waypoints = nodes[route]
    pair_wide = {}
    for x, y, w in zip(a.tolist(), b.tolist(), is_wide.tolist(), strict=True):
        pair_wide[(x, y)] = w
        pair_wide[(y, x)] = w
    wide_flags = np.array([pair_wide[(u, v)] for u, v in zip(route[:-1], route[1:], strict=True)])
    return ChartPath(
        waypoints,
        wide_flags.astype(bool),
        polyline_length(waypoints),
        path_clearance(waypoints, discs),
    )


def _supporting(nodes: np.ndarray, turns: np.ndarray):
    """A test of rows of node pairs: does the edge support the polygon at each corner end?

    Nodes 0 and 1 (start, goal) are not corners: any edge suits them. ``turns`` holds each
    corner's ring neighbours ``(previous x, y, following x, y)``.
    """
    count = len(nodes)
    corner = np.arange(count) >= 2
    previous = np.zeros((count, 2))
    following = np.zeros((count, 2))
    previous[2:], following[2:] = turns[:, :2], turns[:, 2:]

    def at(block: np.ndarray) -> np.ndarray:
        vx = nodes[None, :, 0] - nodes[block, 0][:, None]
        vy = nodes[None, :, 1] - nodes[block, 1][:, None]
        # At the block's own end: both its ring neighbours on one side of the edge.
        px = (previous[block, 0] - nodes[block, 0])[:, None]
        py = (previous[block, 1] - nodes[block, 1])[:, None]
        fx = (following[block, 0] - nodes[block, 0])[:, None]
        fy = (following[block, 1] - nodes[block, 1])[:, None]
        here = _cross(vx, vy, px, py) * _cross(vx, vy, fx, fy) >= 0.0
        here |= ~corner[block][:, None]
        # At the other end, seen from it (the edge reversed).
        qx = previous[None, :, 0] - nodes[None, :, 0]
        qy = previous[None, :, 1] - nodes[None, :, 1]
        gx = following[None, :, 0] - nodes[None, :, 0]
        gy = following[None, :, 1] - nodes[None, :, 1]
        there = _cross(-vx, -vy, qx, qy) * _cross(-vx, -vy, gx, gy) >= 0.0
        there |= ~corner[None, :]
        return here & there

    return at


def polyline_length(waypoints: np.ndarray) -> float:
    """The length of a polyline (m), its segments added in order."""
    dx = np.diff(waypoints[:, 0])
    dy = np.diff(waypoints[:, 1])
    total = 0.0
    for length in np.sqrt(dx * dx + dy * dy).tolist():
        total += length
    return total


def _dijkstra(
    count: int, a: np.ndarray, b: np.ndarray, costs: np.ndarray, source: int, target: int
) -> list[int] | None:
    """The cheapest node sequence from ``source`` to ``target`` over undirected edges."""
    neighbours: list[list[tuple[float, int]]] = [[] for _ in range(count)]
    for x, y, c in zip(a.tolist(), b.tolist(), costs.tolist(), strict=True):
        neighbours[x].append((c, y))
        neighbours[y].append((c, x))
    best = [float("inf")] * count
    previous = [-1] * count
    best[source] = 0.0
    queue = [(0.0, source)]
    while queue:
        cost, node = heapq.heappop(queue)
        if cost > best[node]:
            continue
        if node == target:
            break
        for step, other in neighbours[node]:
            total = cost + step
            if total < best[other]:  # ties keep the first found: deterministic
                best[other] = total
                previous[other] = node
                heapq.heappush(queue, (total, other))
    if best[target] == float("inf"):
        return None
    route = [target]
    while route[-1] != source:
        route.append(previous[route[-1]])
    return route[::-1]


def path_clearance(waypoints: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """Per segment, the smallest distance from it to any disc's surface, shape ``(K − 1,)``.

    ``inf`` where there are no discs.
    """
    discs = np.asarray(discs, dtype=float).reshape(-1, 3)
    if len(discs) == 0:
        return np.full(len(waypoints) - 1, np.inf)
    gaps = segment_gaps(waypoints[:-1], waypoints[1:], discs)
    return np.min(np.sqrt(gaps) - discs[None, :, 2], axis=1)
