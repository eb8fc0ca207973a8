"""Writing results to disk: trajectory CSV, metrics JSON and diagram graphs, atomically."""

import csv
import io
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from pydrake.systems.framework import Diagram

from usv_drake.simulation import SimulationResult

#: Graphviz does not finish laying out diagrams much larger than this many systems.
MAX_RENDERED_SYSTEMS = 400

STATE_COLUMNS = ("x", "y", "theta", "vx", "vy")


def write_atomically(path: Path, text: str) -> None:
    """Writes ``text`` to a temporary file beside ``path`` and moves it into place.

    An interrupted run therefore never leaves a half-written file under the final name.

    Args:
        path: The destination.
        text: The content.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="") as stream:
            stream.write(text)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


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
    """Writes the run's metrics as JSON atomically."""
    document = {"scenario": result.scenario.name, **result.metrics}
    write_atomically(path, json.dumps(document, indent=2) + "\n")


def diagram_dot(diagram: Diagram, max_depth: int = 1) -> str:
    """The diagram's Graphviz source, identical for identical diagrams.

    Drake names graph nodes after system ids, which count every system the process has
    made, and lists edges in an order that varies between processes; ids are renumbered in
    order of appearance and edges sorted, so that committed graphs can be compared.

    Args:
        diagram: The diagram.
        max_depth: How many levels of nested diagrams to expand.

    Returns:
        The ``dot`` text.
    """
    return canonical_ids(diagram.GetGraphvizString(max_depth=max_depth))


def canonical_ids(dot_text: str) -> str:
    """Renumbers Drake's system ids (``s12``, ``cluster12…``, ``_12``) from 1 in order."""
    numbering: dict[str, str] = {}

    def renumber(match: re.Match) -> str:
        number = numbering.setdefault(match.group(2), str(len(numbering) + 1))
        return f"{match.group(1)}{number}"

    renumbered = re.sub(r"(\bs|\bcluster|digraph _)(\d+)", renumber, dot_text)
    return _sort_edge_runs(renumbered)


def _sort_edge_runs(dot_text: str) -> str:
    """Sorts each run of consecutive ``a -> b`` lines (their order carries no meaning)."""
    lines = dot_text.split("\n")
    out: list[str] = []
    run: list[str] = []
    for line in lines:
        if " -> " in line:
            run.append(line)
            continue
        out.extend(sorted(run, key=_natural_key))
        run = []
        out.append(line)
    out.extend(sorted(run, key=_natural_key))
    return "\n".join(out)


def _natural_key(line: str) -> list:
    """Sort key that orders ``s2`` before ``s10``."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", line)]


def render_svg(dot_text: str, path: Path, system_count: int) -> str | None:
    """Renders ``dot`` text to SVG with Graphviz when it is installed and can lay it out.

    Args:
        dot_text: Graphviz source.
        path: Where to write the SVG.
        system_count: Number of systems in the diagram (large ones are not rendered).

    Returns:
        ``None`` when the SVG was written, otherwise why it was not.
    """
    dot = shutil.which("dot")
    if dot is None:
        return "Graphviz's dot is not installed (Debian package graphviz)"
    if system_count > MAX_RENDERED_SYSTEMS:
        return f"{system_count} systems are more than Graphviz can lay out; wrote .dot only"
    try:
        done = subprocess.run(
            [dot, "-Tsvg"], input=dot_text, capture_output=True, text=True, timeout=120, check=False
        )
    except subprocess.TimeoutExpired:
        return "Graphviz did not finish within 120 s; wrote .dot only"
    if done.returncode != 0:
        return f"Graphviz failed: {done.stderr.strip().splitlines()[0] if done.stderr else '?'}"
    write_atomically(path, done.stdout)
    return None


def write_diagram(diagram: Diagram, dot_path: Path, max_depth: int = 1) -> str | None:
    """Writes ``diagram.dot`` always and the ``.svg`` beside it when Graphviz can.

    Args:
        diagram: The diagram.
        dot_path: Where the ``.dot`` goes; the SVG takes the same name with ``.svg``.
        max_depth: Nesting depth to expand.

    Returns:
        ``None`` when the SVG was written too, otherwise why it was not.
    """
    text = diagram_dot(diagram, max_depth)
    write_atomically(dot_path, text)
    return render_svg(text, dot_path.with_suffix(".svg"), len(diagram.GetSystems()))
