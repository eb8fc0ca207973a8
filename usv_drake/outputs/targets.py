"""The target ships of a run as files: ``targets.csv`` (their tracks) and ``targets.json``.

Written beside ``trajectory.csv`` only when the scenario has moving obstacles, so that a
finished run can be judged by the COLREGs evaluator without its scenario
(``usv-drake evaluate colregs RUN_DIR``). A run without moving obstacles writes neither.
"""

import io
import json
from pathlib import Path

import numpy as np

from usv_drake.analysis.result import SimulationResult
from usv_drake.model.moving_obstacles import obstacle_positions, obstacle_velocities
from usv_drake.outputs.files import write_atomically

#: A target's columns in ``targets.csv``, after its name and a dot.
TARGET_COLUMNS = ("x", "y", "vx", "vy")


def moving_indices(result: SimulationResult) -> list[int]:
    """Indices of the scenario's obstacles that move (the target ships)."""
    return [int(k) for k in np.flatnonzero(result.scenario.obstacle_tracks.moving)]


def targets_csv(result: SimulationResult) -> str:
    """``t``, then ``<target>.x, .y, .vx, .vy`` per moving obstacle, at the run's times.

    The velocity at a sample is the one it sails with from there (right-continuous at a
    waypoint); numbers are written with ``repr`` precision.
    """
    tracks = result.scenario.obstacle_tracks
    moving = moving_indices(result)
    names = result.scenario.obstacle_names
    positions = obstacle_positions(tracks, result.t)[:, moving]
    velocities = obstacle_velocities(tracks, result.t)[:, moving]
    buffer = io.StringIO()
    header = ["t"] + [f"{names[k]}.{c}" for k in moving for c in TARGET_COLUMNS]
    buffer.write(",".join(header) + "\n")
    rows = np.concatenate([positions, velocities], axis=-1)
    flat = rows.reshape(len(result.t), -1)
    for time, row in zip(result.t.tolist(), flat.tolist(), strict=True):
        buffer.write(repr(time) + "," + ",".join(map(repr, row)) + "\n")
    return buffer.getvalue()


def targets_json(result: SimulationResult) -> str:
    """What the evaluator needs beside the tracks: sizes, the leader, the encounter's scale."""
    scenario = result.scenario
    names = scenario.obstacle_names
    colregs = scenario.colregs
    document = {
        "scenario": scenario.name,
        "leader": result.names[result.leader],
        "hull_radius": scenario.hull_radius,
        "length_scale": 1.0 if colregs is None else colregs.length_scale,
        "targets": [
            {"name": names[k], "radius": float(scenario.obstacles[k].radius)}
            for k in moving_indices(result)
        ],
    }
    return json.dumps(document, indent=2) + "\n"


def write_targets(result: SimulationResult, folder: Path) -> list[Path]:
    """Writes ``targets.csv`` and ``targets.json`` into ``folder`` when any obstacle moves.

    Returns:
        The files written (none without moving obstacles).
    """
    if not result.scenario.has_moving_obstacles:
        return []
    csv_path, json_path = Path(folder) / "targets.csv", Path(folder) / "targets.json"
    write_atomically(csv_path, targets_csv(result))
    write_atomically(json_path, targets_json(result))
    return [csv_path, json_path]
