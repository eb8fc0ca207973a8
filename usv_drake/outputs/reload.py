"""A finished run read back from its output folder: ``trajectory.csv`` and ``run.json``."""

import json
from pathlib import Path

import numpy as np

from usv_drake.analysis.result import SimulationResult
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.provenance import FORMAT_VERSION, RUN_RECORD
from usv_drake.outputs.results import STATE_COLUMNS
from usv_drake.scenario.resolved import scenario_from_document
from usv_drake.systems import STATE_SIZE

#: The trajectory's file in an output folder.
TRAJECTORY = "trajectory.csv"

#: Largest ``trajectory.csv`` read back (a 1000-vessel run of 2000 steps is about 200 MB).
MAX_TRAJECTORY_BYTES = 2_000_000_000


def read_run_record(folder: Path) -> dict:
    """The ``run.json`` of an output folder.

    Raises:
        InputError: When it is missing, unreadable, not JSON, or of an unknown format.
    """
    path = Path(folder) / RUN_RECORD
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(
            str(folder),
            [Problem("", f"has no {RUN_RECORD}: not the output folder of a usv-drake run")],
        ) from None
    except (OSError, UnicodeDecodeError) as error:
        why = getattr(error, "strerror", None) or str(error)
        raise InputError(source, [Problem("", f"cannot be read ({why})")]) from None
    try:
        record = json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(source, [Problem("", f"is not JSON ({error.msg})")]) from None
    if not isinstance(record, dict) or record.get("format") != FORMAT_VERSION:
        raise InputError(
            source, [Problem("format", f"must be {FORMAT_VERSION} (written by this version)")]
        )
    for key in ("scenario", "result"):
        if not isinstance(record.get(key), dict):
            raise InputError(source, [Problem(key, "is missing")])
    return record


def read_trajectory(path: Path) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Times, vessel names and states ``(T, N, 5)`` of a ``trajectory.csv``.

    Every number is parsed by Python's ``float``, which reads ``repr`` back to the same bits.

    Raises:
        InputError: When the file is missing or not a trajectory.
    """
    source = str(path)
    try:
        if path.stat().st_size > MAX_TRAJECTORY_BYTES:
            raise InputError(source, [Problem("", f"is larger than {MAX_TRAJECTORY_BYTES} bytes")])
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        why = getattr(error, "strerror", None) or str(error)
        raise InputError(source, [Problem("", f"cannot be read ({why})")]) from None
    if not lines:
        raise InputError(source, [Problem("", "is empty")])
    header = lines[0].split(",")
    columns = header[1:]
    if header[0] != "t" or len(columns) % STATE_SIZE != 0 or not columns:
        raise InputError(source, [Problem("", "has no header 't, <vessel>.x, …'")])
    names = [column.rsplit(".", 1)[0] for column in columns[::STATE_SIZE]]
    expected = [f"{n}.{c}" for n in names for c in STATE_COLUMNS]
    if columns != expected:
        raise InputError(
            source, [Problem("", "has columns other than <vessel>.x, .y, .theta, .vx, .vy")]
        )
    try:
        rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
    except ValueError as error:
        raise InputError(
            source, [Problem("", f"holds a value that is no number ({error})")]
        ) from None
    if not rows or any(len(row) != len(header) for row in rows):
        raise InputError(source, [Problem("", "has rows of the wrong length (or none)")])
    table = np.array(rows, dtype=float)
    states = table[:, 1:].reshape(len(rows), len(names), STATE_SIZE)
    return table[:, 0].copy(), names, states.copy()


def load_result(folder: str | Path) -> SimulationResult:
    """The :class:`SimulationResult` of a run, read back from its output folder.

    The states, the scenario and so the metrics are the original run's, bit for bit
    (``wall_time`` is not kept).

    Args:
        folder: The folder ``usv-drake run`` wrote.

    Returns:
        The result.

    Raises:
        InputError: When the folder holds no complete run.
    """
    folder = Path(folder)
    record = read_run_record(folder)
    source = str(folder / RUN_RECORD)
    scenario = scenario_from_document(record["scenario"], f"{source}: scenario")
    t, names, states = read_trajectory(folder / TRAJECTORY)
    if names != scenario.names:
        raise InputError(
            str(folder / TRAJECTORY),
            [Problem("", f"names vessels other than {RUN_RECORD}'s scenario")],
        )
    logs = record["result"]
    events = logs.get("filter_events")
    return SimulationResult(
        t=t,
        names=names,
        states=states,
        leader=int(logs["leader"]),
        offsets=scenario.offsets,
        goal=np.asarray(scenario.goal, dtype=float),
        obstacles=scenario.obstacle_array,
        escape_steps=[int(k) for k in logs["escape_steps"]],
        escapes=None if logs.get("escapes") is None else dict(logs["escapes"]),
        filter_events=None
        if events is None
        else {stage: [(int(k), str(name)) for k, name in pairs] for stage, pairs in events.items()},
        scenario=scenario,
    )
