"""A run's results as files: the trajectory as CSV and the metrics as JSON."""

import csv
import io
import json
from pathlib import Path

from usv_drake.analysis.result import SimulationResult
from usv_drake.outputs.files import write_atomically

#: A vessel's columns in ``trajectory.csv``, after its name and a dot.
STATE_COLUMNS = ("x", "y", "theta", "vx", "vy")


def trajectory_csv(result: SimulationResult) -> str:
    """The trajectory as CSV: ``t``, then ``<vessel>.x, .y, .theta, .vx, .vy`` per vessel.

    Numbers are written with ``repr`` precision, so reading them back gives the same floats.
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["t"] + [f"{n}.{c}" for n in result.names for c in STATE_COLUMNS])
    flat = result.states.reshape(len(result.t), -1)
    # Floats need no CSV quoting; joining their reprs directly is several times faster
    # than csv.writer on NumPy scalars (it matters at a thousand vessels), same bytes.
    for time, row in zip(result.t.tolist(), flat.tolist(), strict=True):
        buffer.write(repr(time) + "," + ",".join(map(repr, row)) + "\n")
    return buffer.getvalue()


def write_trajectory(result: SimulationResult, path: Path) -> None:
    """Writes :func:`trajectory_csv` to ``path`` atomically."""
    write_atomically(path, trajectory_csv(result))


def write_metrics(result: SimulationResult, path: Path) -> None:
    """Writes the run's metrics (:meth:`RunMetrics.as_dict`) as JSON atomically."""
    document = {"scenario": result.scenario.name, **result.metrics.as_dict()}
    write_atomically(path, json.dumps(document, indent=2) + "\n")
