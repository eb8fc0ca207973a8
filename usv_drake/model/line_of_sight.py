"""Line-of-sight (LOS) guidance along a path of straight segments (Fossen 2021, §12.4).

A path is a polyline of waypoints ``p_0 … p_K``. For the active segment ``p_k → p_{k+1}``
with path-tangential angle ``π_k``, a vessel at ``p`` has the *along-track* distance
``s`` and the *cross-track error* ``e`` of the path-fixed frame (Fossen's Eq. 12.55,
the sign of MSS's ``ILOSpsi.m``: positive to port of the path)::

    s =  (x − x_k) cos π_k + (y − y_k) sin π_k
    e = −(x − x_k) sin π_k + (y − y_k) cos π_k

The lookahead-based LOS law steers the course toward the point ``Δ`` ahead of the
vessel's projection on the path: ``χ_d = π_k − atan(e / Δ)`` (:func:`los_course`). The
LOS point itself is :func:`los_point`; here it is held at the segment's end once that is
nearer than ``Δ``, so the vessel aims at the waypoint and never cuts the corner inward (a
path around an obstacle bends toward it at each corner). The active segment advances when
the vessel passes the end's normal (``s ≥`` the segment's length) or comes within the
switching radius of the waypoint (:func:`next_segment`): MSS's circle of acceptance.

These are one-vessel functions on Python floats (``+ − × ÷``, √ and
:mod:`usv_drake.model.ieee_math`), so the same bits come out everywhere; any controller
can use them: the leader's guidance does, and so can a rule-following return-to-track.
"""

import math
from typing import NamedTuple

from usv_drake.model import ieee_math


class TrackErrors(NamedTuple):
    """A position in the frame of one path segment.

    Attributes:
        along: Along-track distance ``s`` from the segment's start (m).
        cross: Cross-track error ``e`` (m), positive to port of the path.
        length: The segment's length (m).
        tangent: The segment's unit tangent ``(cos π_k, sin π_k)``.
    """

    along: float
    cross: float
    length: float
    tangent: tuple[float, float]


def track_errors(
    position: tuple[float, float], start: tuple[float, float], end: tuple[float, float]
) -> TrackErrors:
    """``s`` and ``e`` of ``position`` relative to the segment ``start → end``.

    A segment of zero length has the tangent ``(1, 0)``.
    """
    tx, ty = end[0] - start[0], end[1] - start[1]
    length = math.sqrt(tx * tx + ty * ty)
    if length > 0.0:
        ux, uy = tx / length, ty / length
    else:
        ux, uy = 1.0, 0.0
    dx, dy = position[0] - start[0], position[1] - start[1]
    return TrackErrors(dx * ux + dy * uy, dy * ux - dx * uy, length, (ux, uy))


def los_course(
    position: tuple[float, float],
    start: tuple[float, float],
    end: tuple[float, float],
    look_ahead: float,
) -> float:
    """Fossen's lookahead-based LOS course ``χ_d = π_k − atan(e / Δ)`` (rad).

    Args:
        position: The vessel's position.
        start: The segment's start waypoint.
        end: The segment's end waypoint.
        look_ahead: ``Δ > 0`` (m): shorter turns onto the path more sharply.
    """
    errors = track_errors(position, start, end)
    path_angle = ieee_math.atan2(errors.tangent[1], errors.tangent[0])
    return path_angle - ieee_math.atan2(errors.cross, look_ahead)


def los_point(
    position: tuple[float, float],
    start: tuple[float, float],
    end: tuple[float, float],
    look_ahead: float,
) -> tuple[tuple[float, float], TrackErrors]:
    """The LOS point: ``Δ`` ahead of the vessel's projection, held at the segment's end.

    Aiming at it from ``position`` is :func:`los_course` while the end is farther than
    ``Δ`` along the track; nearer, it is the waypoint itself.

    Returns:
        The point and the vessel's :class:`TrackErrors` on the segment.
    """
    errors = track_errors(position, start, end)
    ahead = ieee_math.minimum(ieee_math.maximum(errors.along, 0.0) + look_ahead, errors.length)
    ux, uy = errors.tangent
    return (start[0] + ahead * ux, start[1] + ahead * uy), errors


def next_segment(
    position: tuple[float, float],
    waypoints: list[tuple[float, float]],
    segment: int,
    switch_radius: float,
) -> int:
    """The active segment after ``position``: it advances past every waypoint reached.

    A waypoint is reached when the vessel is within ``switch_radius`` of it or past the
    normal through it (along-track distance at least the segment's length). The last
    segment stays active.

    Args:
        position: The vessel's position.
        waypoints: The path's waypoints, at least two.
        segment: The active segment ``k`` (from ``waypoints[k]`` to ``waypoints[k + 1]``).
        switch_radius: The circle of acceptance's radius (m).
    """
    last = len(waypoints) - 2
    while segment < last:
        end = waypoints[segment + 1]
        errors = track_errors(position, waypoints[segment], end)
        dx, dy = position[0] - end[0], position[1] - end[1]
        if errors.along >= errors.length or dx * dx + dy * dy <= switch_radius * switch_radius:
            segment += 1
        else:
            break
    return segment


def remaining_length(
    position: tuple[float, float],
    point: tuple[float, float],
    waypoints: list[tuple[float, float]],
    segment: int,
) -> float:
    """The way still to go: to the LOS ``point``, then along the path to its end (m).

    Args:
        position: The vessel's position.
        point: Its LOS point, on segment ``segment``.
        waypoints: The path's waypoints.
        segment: The active segment.
    """
    dx, dy = point[0] - position[0], point[1] - position[1]
    total = math.sqrt(dx * dx + dy * dy)
    ex, ey = waypoints[segment + 1][0] - point[0], waypoints[segment + 1][1] - point[1]
    total += math.sqrt(ex * ex + ey * ey)
    for k in range(segment + 1, len(waypoints) - 1):
        fx = waypoints[k + 1][0] - waypoints[k][0]
        fy = waypoints[k + 1][1] - waypoints[k][1]
        total += math.sqrt(fx * fx + fy * fy)
    return total


def aimed_attraction(
    position: tuple[float, float],
    point: tuple[float, float],
    remaining: float,
    gain: float,
    max_length: float,
) -> tuple[float, float]:
    """The goal attraction aimed at the LOS point: ``K · min(L, d_max) · unit(point − p)``.

    It is :func:`usv_drake.model.attraction.goal_attraction`'s law with the goal
    distance measured along the path (``remaining``, ``L``) and the direction toward the
    LOS point, so the leader cruises at the speed it would toward the goal.

    Returns:
        The attraction ``(x, y)``; zero at the point.
    """
    dx, dy = point[0] - position[0], point[1] - position[1]
    distance = math.sqrt(dx * dx + dy * dy)
    if distance == 0.0:
        return 0.0, 0.0
    scale = gain * ieee_math.minimum(remaining, max_length) / distance
    return scale * dx, scale * dy
