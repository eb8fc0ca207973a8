"""A formation that files into a column where the planned corridor is too narrow for it.

The formation's slots are ``p_L + δ_i``. Where the leader's path, from the last
follower's place in a column behind the leader to ``ahead`` metres in front of it, has a
segment whose clearance is below what the formation needs (its radius, a hull and the
margin: the planner's wide clearance), the offsets move toward a *column*: follower of
rank ``k`` (1, 2, …) sits on the path ``k × spacing`` behind the leader, measured along
the path (:func:`column_offsets`). Once the corridor is wide again along that whole
window, they move back to the nominal offsets. Each step every offset moves at most
``max_step`` toward its target (:func:`step_offsets`), so no slot jumps: with
``max_step = v_max Δt`` the reshaping moves a slot no faster than a vessel can sail.

The offsets are the leader's to set and every follower reads the same ones at the same
step, so the consensus still agrees on one set of slots.

Only ``+ − × ÷``, √ and comparisons are used: the same bits on every machine.
"""

import math

import numpy as np

from usv_drake.model.chart_planner import segment_gaps


def arc_position(position: np.ndarray, waypoints: np.ndarray, segment: int) -> float:
    """The leader's arc length along the path: its projection on the active segment (m).

    The projection is clamped to the segment, so the arc length lies in the path.
    """
    before = 0.0
    for k in range(segment):
        dx = waypoints[k + 1, 0] - waypoints[k, 0]
        dy = waypoints[k + 1, 1] - waypoints[k, 1]
        before += math.sqrt(dx * dx + dy * dy)
    ax, ay = waypoints[segment]
    tx, ty = waypoints[segment + 1, 0] - ax, waypoints[segment + 1, 1] - ay
    length = math.sqrt(tx * tx + ty * ty)
    if length == 0.0:
        return before
    along = ((position[0] - ax) * tx + (position[1] - ay) * ty) / length
    return before + min(max(along, 0.0), length)


def point_at(waypoints: np.ndarray, arc: float) -> tuple[float, float]:
    """The point at arc length ``arc`` along the path.

    Before its start, the point is on the first segment's line extended backward; beyond
    its end, it is the end.
    """
    remaining = arc
    for k in range(len(waypoints) - 1):
        ax, ay = waypoints[k]
        tx, ty = waypoints[k + 1, 0] - ax, waypoints[k + 1, 1] - ay
        length = math.sqrt(tx * tx + ty * ty)
        if length == 0.0:
            continue
        if remaining <= length or k == len(waypoints) - 2:
            if remaining > length:
                return float(waypoints[-1, 0]), float(waypoints[-1, 1])
            return ax + remaining / length * tx, ay + remaining / length * ty
        remaining -= length
    return float(waypoints[-1, 0]), float(waypoints[-1, 1])


def column_offsets(
    position: np.ndarray,
    waypoints: np.ndarray,
    segment: int,
    ranks: np.ndarray,
    spacing: float,
) -> np.ndarray:
    """Offsets of a column on the path behind the leader, shape ``(N, 2)``.

    Args:
        position: The leader's position.
        waypoints: Its path, shape ``(K, 2)``.
        segment: Its active segment.
        ranks: Each vessel's place in the column (0: the leader), shape ``(N,)``.
        spacing: Arc length between consecutive vessels (m).
    """
    arc = arc_position(position, waypoints, segment)
    rows = []
    for rank in ranks.tolist():
        if rank == 0:
            rows.append((0.0, 0.0))
            continue
        x, y = point_at(waypoints, arc - rank * spacing)
        rows.append((x - position[0], y - position[1]))
    return np.array(rows, dtype=float)


def narrow_ahead(
    position: np.ndarray,
    waypoints: np.ndarray,
    segment: int,
    behind: float,
    ahead: float,
    needed: float,
    discs: np.ndarray,
) -> bool:
    """Whether the path near the leader passes closer than ``needed`` to an obstacle.

    Near: the part of the path within ``[s_L − behind, s_L + ahead]`` of arc length,
    ``s_L`` the leader's, each segment clipped to that window and tested exactly.

    Args:
        position: The leader's position.
        waypoints: Its path, shape ``(K, 2)``.
        segment: Its active segment.
        behind: Arc length behind the leader that counts (the column's length).
        ahead: Arc length ahead that counts (m).
        needed: The formation's clearance (m).
        discs: The obstacles, rows ``(x, y, r)``, shape ``(M, 3)``.
    """
    if len(discs) == 0:
        return False
    arc = arc_position(position, waypoints, segment)
    low, high = arc - behind, arc + ahead
    starts, ends = [], []
    start = 0.0
    for k in range(len(waypoints) - 1):
        dx = waypoints[k + 1, 0] - waypoints[k, 0]
        dy = waypoints[k + 1, 1] - waypoints[k, 1]
        length = math.sqrt(dx * dx + dy * dy)
        end = start + length
        if length > 0.0 and end >= low and start <= high:
            a = max(low - start, 0.0) / length
            b = min(high - start, length) / length
            starts.append((waypoints[k, 0] + a * dx, waypoints[k, 1] + a * dy))
            ends.append((waypoints[k, 0] + b * dx, waypoints[k, 1] + b * dy))
        start = end
    if not starts:
        return False
    gaps = segment_gaps(np.array(starts), np.array(ends), discs)
    reach = discs[None, :, 2] + needed
    return bool(np.any(gaps < reach * reach))


def waypoint_offsets(
    current: np.ndarray, target: np.ndarray, tangent: tuple[float, float], clearance: float
) -> np.ndarray:
    """Where each offset heads next on its way to its target, shape ``(N, 2)``.

    A slot that would pass within ``clearance`` of the leader on the straight way to its
    target (a follower ahead that must drop back into the column, or one in the column
    that must move up beside the leader) goes round: in the path frame (along the
    tangent, across to port), it first steps aside to ``clearance`` (to the side it or
    its target is on; to starboard when neither is), then slides along, then moves
    across to its target.

    Args:
        current: The offsets now, shape ``(N, 2)``.
        target: Their targets, shape ``(N, 2)``.
        tangent: The path's unit tangent at the leader.
        clearance: How far from the leader a moving slot stays (m).
    """
    tx, ty = tangent
    result = target.copy()
    for i in range(len(current)):
        ca = current[i, 0] * tx + current[i, 1] * ty
        cc = current[i, 1] * tx - current[i, 0] * ty
        ta = target[i, 0] * tx + target[i, 1] * ty
        tc = target[i, 1] * tx - target[i, 0] * ty
        if (ca == ta and cc == tc) or _segment_origin_gap(ca, cc, ta, tc) >= clearance:
            continue  # there already (the leader's own offset), or a clear way
        side_sum = cc + tc
        side = 1.0 if side_sum > 0.0 else -1.0  # starboard on a tie, as the rule of the road
        lane = side * max(clearance, abs(cc), abs(tc))
        if abs(cc - lane) > 1e-9:
            a, c = ca, lane  # step aside
        elif abs(ca - ta) > 1e-9:
            a, c = ta, lane  # slide along
        else:
            continue
        result[i, 0] = a * tx - c * ty
        result[i, 1] = a * ty + c * tx
    return result


def _segment_origin_gap(ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from the origin to the segment ``a → b``."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else min(max(-(ax * dx + ay * dy) / length2, 0.0), 1.0)
    px, py = ax + t * dx, ay + t * dy
    return math.sqrt(px * px + py * py)


def step_offsets(current: np.ndarray, target: np.ndarray, max_step: float) -> np.ndarray:
    """Every offset moved toward its target by at most ``max_step`` (m), shape ``(N, 2)``."""
    dx = target[:, 0] - current[:, 0]
    dy = target[:, 1] - current[:, 1]
    gap = np.sqrt(dx * dx + dy * dy)
    scale = np.where(gap > max_step, max_step / np.where(gap > 0.0, gap, 1.0), 1.0)
    moved = current.copy()
    moved[:, 0] = current[:, 0] + scale * dx
    moved[:, 1] = current[:, 1] + scale * dy
    # Within reach the target itself, exactly (no drift by rounding).
    close = gap <= max_step
    moved[close] = target[close]
    return moved


def column_ranks(offsets: np.ndarray, leader: int, heading: np.ndarray) -> np.ndarray:
    """Each vessel's place in the column, shape ``(N,)``.

    The leader is 0, then the followers from the one whose nominal slot is farthest ahead
    along ``heading`` (ties: fleet order).
    """
    along = offsets[:, 0] * heading[0] + offsets[:, 1] * heading[1]
    followers = [i for i in range(len(offsets)) if i != leader]
    order = sorted(followers, key=lambda i: (-along[i], i))
    ranks = np.zeros(len(offsets), dtype=int)
    for place, i in enumerate(order, start=1):
        ranks[i] = place
    return ranks
