"""Where moving obstacles are: constant velocity, or a polyline of waypoints at a fixed speed.

Every obstacle has a track, and a fixed obstacle is the track of velocity zero, so one
set of arrays describes a whole field and every function broadcasts over its obstacles
and over times: ``t`` a scalar gives shapes ``(M, 2)``, ``t`` of shape ``(T,)`` gives
``(T, M, 2)`` (what the plots and the replay draw).

A waypoint track starts on its first waypoint at ``t = 0`` and runs along the polyline at
``speed``; at the last waypoint it stops, or, when ``cyclic``, carries on back to the first.
"""

from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math


@dataclass(frozen=True)
class ObstacleTracks:
    """The tracks of ``M`` obstacles.

    Attributes:
        start: Position at ``t = 0``, shape ``(M, 2)``; for a waypoint track, its first
            waypoint.
        velocity: Constant velocity, shape ``(M, 2)``; zero for waypoint tracks.
        waypoints: Shape ``(M, W, 2)``, padded by repeating each track's last waypoint;
            a track without waypoints holds ``W`` copies of ``start``.
        speed: Speed along the waypoints (m/s), shape ``(M,)``; 0 for other tracks.
        cyclic: Whether the track returns from the last waypoint to the first, ``(M,)``.
        radius: Radius of each obstacle (m), shape ``(M,)``.
    """

    start: np.ndarray
    velocity: np.ndarray
    waypoints: np.ndarray
    speed: np.ndarray
    cyclic: np.ndarray
    radius: np.ndarray

    @property
    def moving(self) -> np.ndarray:
        """Which obstacles move, shape ``(M,)``."""
        return np.any(self.velocity != 0.0, axis=-1) | (self.speed > 0.0)


def make_tracks(
    positions: np.ndarray,
    radii: np.ndarray,
    velocities: np.ndarray | None = None,
    waypoints: list[np.ndarray | None] | None = None,
    speeds: np.ndarray | None = None,
    cyclic: np.ndarray | None = None,
) -> ObstacleTracks:
    """Tracks from per-obstacle descriptions (what a scenario's ``obstacles`` list gives).

    Args:
        positions: Position at ``t = 0``, shape ``(M, 2)``.
        radii: Shape ``(M,)``.
        velocities: Constant velocities, shape ``(M, 2)``; None: all fixed.
        waypoints: Per obstacle, None or an array ``(W_k, 2)`` of waypoints after its
            position (the track is ``position, waypoints[0], …``).
        speeds: Speed along the waypoints, shape ``(M,)``.
        cyclic: Shape ``(M,)``.

    Returns:
        The tracks. An obstacle cannot have both a velocity and waypoints.

    Raises:
        ValueError: If an obstacle has both, or waypoints without a positive speed.
    """
    positions = np.asarray(positions, float).reshape(-1, 2)
    count = len(positions)
    velocities = np.zeros((count, 2)) if velocities is None else np.asarray(velocities, float)
    speeds = np.zeros(count) if speeds is None else np.asarray(speeds, float)
    cyclic = np.zeros(count, bool) if cyclic is None else np.asarray(cyclic, bool)
    waypoints = [None] * count if waypoints is None else waypoints
    polylines = []
    for k in range(count):
        extra = waypoints[k]
        if extra is None or len(extra) == 0:
            polylines.append(positions[k][None])
            continue
        if np.any(velocities[k] != 0.0):
            raise ValueError(f"obstacle {k} has both a velocity and waypoints")
        if not speeds[k] > 0.0:
            raise ValueError(f"obstacle {k} has waypoints but no positive speed")
        polylines.append(np.vstack([positions[k][None], np.asarray(extra, float)]))
    width = max((len(p) for p in polylines), default=1)
    padded = np.zeros((count, width, 2))
    for k, line in enumerate(polylines):
        padded[k, : len(line)] = line
        padded[k, len(line) :] = line[-1]
    speeds = np.where([len(p) > 1 for p in polylines], speeds, 0.0) if count else speeds
    return ObstacleTracks(
        start=positions,
        velocity=velocities,
        waypoints=padded,
        speed=speeds,
        cyclic=cyclic,
        radius=np.asarray(radii, float).reshape(count),
    )


def _closed(tracks: ObstacleTracks) -> np.ndarray:
    """Each polyline, closed back to its first waypoint where cyclic: ``(M, W + 1, 2)``."""
    last = np.where(tracks.cyclic[:, None], tracks.waypoints[:, 0], tracks.waypoints[:, -1])
    return np.concatenate([tracks.waypoints, last[:, None]], axis=1)


def _along(tracks: ObstacleTracks, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position on the polylines and unit direction of travel at times ``t``."""
    line = _closed(tracks)
    segment = np.diff(line, axis=1)
    length = ieee_math.hypot_array(segment[..., 0], segment[..., 1])
    cumulative = np.concatenate([np.zeros((len(line), 1)), np.cumsum(length, axis=1)], axis=1)
    total = cumulative[:, -1]
    distance = tracks.speed * t[..., None]
    looping = tracks.cyclic & (total > 0.0)
    distance = np.where(looping, np.mod(distance, np.where(looping, total, 1.0)), distance)
    distance = np.minimum(distance, total)
    # The segment being sailed: the last one whose start lies at or before the distance.
    index = np.sum(cumulative[:, 1:-1] <= distance[..., None], axis=-1)
    count = np.arange(len(line))
    seg_start = line[count, index]
    seg = segment[count, index]
    seg_length = length[count, index]
    safe = np.where(seg_length > 0.0, seg_length, 1.0)
    offset = distance - cumulative[count, index]
    unit = np.where((seg_length > 0.0)[..., None], seg / safe[..., None], 0.0)
    position = seg_start + offset[..., None] * unit
    finished = ~looping & (distance >= total)
    return position, np.where(finished[..., None], 0.0, unit)


def obstacle_positions(tracks: ObstacleTracks, t: float | np.ndarray) -> np.ndarray:
    """Centres at time ``t``: shape ``(M, 2)``, or ``(T, M, 2)`` for ``t`` of shape ``(T,)``."""
    t = np.asarray(t, float)
    straight = tracks.start + t[..., None, None] * tracks.velocity
    if not np.any(tracks.speed > 0.0):  # no waypoint tracks: the same values, less work
        return straight
    on_line, _ = _along(tracks, t)
    return np.where((tracks.speed > 0.0)[:, None], on_line, straight)


def obstacle_velocities(tracks: ObstacleTracks, t: float | np.ndarray) -> np.ndarray:
    """Velocities at time ``t`` (right-continuous at a waypoint), shaped as the positions."""
    t = np.asarray(t, float)
    straight = np.broadcast_to(tracks.velocity, (*t.shape, *tracks.velocity.shape))
    if not np.any(tracks.speed > 0.0):  # no waypoint tracks: the same values, less work
        return straight
    _, unit = _along(tracks, t)
    return np.where((tracks.speed > 0.0)[:, None], tracks.speed[:, None] * unit, straight)


def obstacle_rows_at(tracks: ObstacleTracks, t: float | np.ndarray) -> np.ndarray:
    """Obstacles as rows ``(x, y, radius)`` at time ``t``, what sensors and laws take."""
    positions = obstacle_positions(tracks, t)
    radius = np.broadcast_to(tracks.radius, positions.shape[:-1])
    return np.concatenate([positions, radius[..., None]], axis=-1)


def step_velocities(tracks: ObstacleTracks, t: float, time_step: float) -> np.ndarray:
    """Mean velocity over the coming step, ``(q(t + Δt) − q(t)) / Δt``, shape ``(M, 2)``.

    This, not the instantaneous velocity, is what makes the safety filter's rows exact
    when a waypoint is passed within the step.
    """
    ahead = obstacle_positions(tracks, t + time_step)
    return (ahead - obstacle_positions(tracks, t)) / time_step
