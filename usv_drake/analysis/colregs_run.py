"""The COLREGs evaluation of a finished run's folder, and its table as text.

A run folder holds ``trajectory.csv`` (every vessel's ``x, y, θ, vx, vy``) and, when its
scenario has moving obstacles, ``targets.csv`` and ``targets.json`` (the target ships'
tracks, their sizes, the leader and the encounter's length scale); see
``usv_drake.outputs.targets``.
"""

import json
import math
from pathlib import Path

import numpy as np

from usv_drake.analysis.colregs_evaluator import ColregsEvaluation, ShipTrack, evaluate_tracks
from usv_drake.analysis.colregs_params import EvaluatorParams
from usv_drake.errors import InputError, Problem
from usv_drake.model.moving_obstacles import obstacle_positions, obstacle_velocities

#: The files of a run folder the evaluation reads.
TRAJECTORY, TARGETS, TARGETS_INFO = "trajectory.csv", "targets.csv", "targets.json"


def _read_columns(path: Path, shown: str) -> tuple[list[str], np.ndarray]:
    """A CSV of floats with one header row: the column names and the ``(T, C)`` values."""
    try:
        with open(path, encoding="utf-8") as stream:
            header = stream.readline().strip().split(",")
            values = np.loadtxt(stream, delimiter=",", ndmin=2)
    except FileNotFoundError:
        raise InputError(shown, [Problem("", "is missing: is this a run's folder?")]) from None
    except (OSError, ValueError) as error:
        raise InputError(shown, [Problem("", f"cannot be read as numbers ({error})")]) from None
    if values.shape[1] != len(header) or header[0] != "t":
        raise InputError(
            shown, [Problem("", f"header has {len(header)} columns, rows {values.shape[1]}")]
        )
    if not np.all(np.isfinite(values)):
        raise InputError(shown, [Problem("", "holds a value that is not a finite number")])
    return header, values


def _tracks(header: list[str], values: np.ndarray, columns: tuple[str, ...], shown: str):
    """Per name in the header: positions and velocities (columns ``x y`` and ``vx vy``)."""
    names = []
    for column in header[1:]:
        name, _, _ = column.rpartition(".")
        if name not in names:
            names.append(name)
    index = {c: k for k, c in enumerate(header)}
    found = []
    for name in names:
        wanted = [f"{name}.{c}" for c in columns]
        if any(w not in index for w in wanted):
            raise InputError(shown, [Problem("", f"{name} lacks one of the columns {columns}")])
        found.append(
            (
                name,
                values[:, [index[f"{name}.x"], index[f"{name}.y"]]],
                values[:, [index[f"{name}.vx"], index[f"{name}.vy"]]],
            )
        )
    return found


def read_run(
    folder: Path,
) -> tuple[np.ndarray, list[ShipTrack], list[ShipTrack], dict]:
    """The tracks of a run folder.

    Returns:
        ``(t, vessels, targets, info)``: ``info`` is ``targets.json`` (``leader``,
        ``hull_radius``, ``length_scale``); no targets and an empty ``info`` when the run
        had no moving obstacles.

    Raises:
        InputError: When a file is missing, unreadable or inconsistent (named).
    """
    folder = Path(folder)
    shown = str(folder / TRAJECTORY)
    header, values = _read_columns(folder / TRAJECTORY, shown)
    t = values[:, 0]
    info: dict = {}
    targets: list[ShipTrack] = []
    if (folder / TARGETS_INFO).exists():
        info_shown = str(folder / TARGETS_INFO)
        try:
            info = json.loads((folder / TARGETS_INFO).read_text(encoding="utf-8"))
            radii = {entry["name"]: float(entry["radius"]) for entry in info["targets"]}
            scale = float(info["length_scale"])
            float(info["hull_radius"])
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise InputError(info_shown, [Problem("", f"cannot be read ({error})")]) from None
        if not (scale > 0.0 and math.isfinite(scale)):
            raise InputError(info_shown, [Problem("length_scale", "must be positive")])
        target_shown = str(folder / TARGETS)
        target_header, target_values = _read_columns(folder / TARGETS, target_shown)
        if target_values.shape[0] != len(t) or np.any(target_values[:, 0] != t):
            raise InputError(target_shown, [Problem("t", f"differs from {TRAJECTORY}'s")])
        for name, position, velocity in _tracks(
            target_header, target_values, ("x", "y", "vx", "vy"), target_shown
        ):
            targets.append(ShipTrack(name, position, velocity, radii.get(name, 0.0)))
    hull = float(info.get("hull_radius", 0.0))
    vessels = [
        ShipTrack(name, position, velocity, hull)
        for name, position, velocity in _tracks(header, values, ("x", "y", "vx", "vy"), shown)
    ]
    return t, vessels, targets, info


def evaluate_run(folder: Path, params: EvaluatorParams | None = None) -> ColregsEvaluation:
    """Evaluates a run folder; default parameters scaled by its ``length_scale``.

    Args:
        folder: The run's output folder.
        params: Thresholds and weights at the run's own scale; unset: the defaults times
            the folder's ``length_scale``.

    Returns:
        The evaluation (no encounters when the run had no target ships).
    """
    t, vessels, targets, info = read_run(folder)
    if params is None:
        params = EvaluatorParams().scaled(float(info.get("length_scale", 1.0)))
    names = [vessel.name for vessel in vessels]
    leader = info.get("leader")
    if leader is not None and leader not in names:
        shown = str(Path(folder) / TARGETS_INFO)
        raise InputError(shown, [Problem("leader", f"{leader!r} is not a vessel of {TRAJECTORY}")])
    return evaluate_tracks(
        t, vessels, targets, params, 0 if leader is None else names.index(leader)
    )


def _number(value: float | None, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}f}"


def _flag(value: bool | None) -> str:
    return "-" if value is None else ("yes" if value else "no")


def evaluation_text(evaluation: ColregsEvaluation, title: str = "") -> str:
    """The evaluation as a readable table: one row per (vessel, target), then the verdict."""
    columns = (
        "vessel", "target", "encounter", "duty", "CPA m", "tCPA s", "turn", "dchi",
        "timely", "apparent", "ahead", "stood on", "score", "verdict",
    )  # fmt: skip
    rows = []
    for e in evaluation.encounters:
        change = max(e.largest_starboard_change, e.largest_port_change)
        rows.append(
            (
                e.vessel,
                e.target,
                e.encounter if e.risk or e.encounter == "none" else f"{e.encounter} (no risk)",
                e.duty,
                _number(e.cpa_distance),
                _number(e.cpa_time, 1),
                e.turn if e.duty == "give_way" else "-",
                _number(change, 1) if e.duty != "none" else "-",
                _flag(e.timely),
                _flag(e.apparent),
                _flag(e.crossed_ahead),
                _flag(e.stood_on) + (" (excused)" if e.excused_by_give_way else ""),
                _number(e.rule_score, 3),
                "pass" if e.passed else "FAIL: " + ", ".join(e.failures),
            )
        )
    widths = [max(len(str(r[i])) for r in (columns, *rows)) for i in range(len(columns))]
    lines = [title] if title else []
    lines.append("  ".join(c.ljust(w) for c, w in zip(columns, widths, strict=True)).rstrip())
    for row in rows:
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
    verdict = "passed" if evaluation.passed else "FAILED"
    lines.append(
        f"{verdict}: score {evaluation.score:.3f} (worst encounter), mean "
        f"{evaluation.mean_score:.3f}; {len(evaluation.encounters)} encounters, "
        f"{evaluation.count('collision')} collisions, {evaluation.count('near_miss')} near "
        f"misses, smallest CPA {_number(evaluation.min_cpa)} m"
    )
    return "\n".join(lines) + "\n"


def result_tracks(result) -> tuple[list[ShipTrack], list[ShipTrack]]:
    """The formation's and the target ships' tracks of a :class:`SimulationResult`."""
    scenario = result.scenario
    states = result.states
    vessels = [
        ShipTrack(name, states[:, i, :2], states[:, i, 3:5], scenario.hull_radius)
        for i, name in enumerate(result.names)
    ]
    tracks = scenario.obstacle_tracks
    moving = np.flatnonzero(tracks.moving)
    positions = obstacle_positions(tracks, result.t)
    velocities = obstacle_velocities(tracks, result.t)
    names = scenario.obstacle_names
    targets = [
        ShipTrack(names[k], positions[:, k], velocities[:, k], float(tracks.radius[k]))
        for k in moving
    ]
    return vessels, targets


def evaluate_result(result, params: EvaluatorParams | None = None) -> ColregsEvaluation:
    """Evaluates a finished run in memory (as :func:`evaluate_run` a folder of it)."""
    vessels, targets = result_tracks(result)
    if params is None:
        colregs = result.scenario.colregs
        params = EvaluatorParams().scaled(1.0 if colregs is None else colregs.length_scale)
    return evaluate_tracks(result.t, vessels, targets, params, result.leader)
