"""How a run's metrics read in tables and CSV files: one definition per column.

A column is one number (or flag) per run, read from its :class:`RunMetrics`. Sweeps,
``compare``, ``compare-plants`` and the avoidance benchmark pick columns from
:data:`COLUMNS` by name; none formats a metric of its own. The built-in columns are
registered below exactly as a user's would be::

    register_column(Column("peak_speed", "peak v m/s", lambda m: m["peak_speed"], digits=2))

A metric registered with :func:`usv_drake.register_metric` is a column too, by its name,
without registering one (its heading is its name, its floats get three decimals in text
tables): :func:`columns` and :func:`available_columns` include every registered metric.
"""

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

from usv_drake.analysis.metrics import METRICS, RunMetrics
from usv_drake.errors import require_type
from usv_drake.plugins import add_entry_point_group

#: What a column holds for one run.
Cell = bool | int | float | str | None


@dataclass(frozen=True)
class Column:
    """One figure of a run, as tables and CSV files show it.

    Attributes:
        name: The CSV header, and the name studies pick it by.
        heading: Its heading in text tables (short, with the unit).
        read: Its value from a run's metrics.
        digits: Decimals of a float in text tables (CSV files keep full precision).
    """

    name: str
    heading: str
    read: Callable[[RunMetrics], Cell]
    digits: int = 3

    def csv(self, metrics: RunMetrics) -> str:
        """The run's value as CSV text (:func:`csv_cell`)."""
        return csv_cell(self.read(metrics))

    def text(self, metrics: RunMetrics) -> str:
        """The run's value as a text table shows it (:func:`text_cell`)."""
        return text_cell(self.read(metrics), self.digits)


#: Every column, by name, in registration order.
COLUMNS: dict[str, Column] = {}


def register_column(column: Column) -> Column:
    """Makes a column available to every table and CSV file by its name.

    Args:
        column: The column.

    Returns:
        The column.

    Raises:
        ValueError: When its name is empty or taken.
    """
    require_type("register_column", "column", column, Column, "a usv_drake.Column")
    if COLUMNS.get(column.name) is column:
        return column  # the very same column again (a plug-in's module and entry point)
    if not column.name or column.name in COLUMNS:
        raise ValueError(f"column name {column.name!r} is empty or already registered")
    COLUMNS[column.name] = column
    return column


def column_named(name: str) -> Column | None:
    """The column of this name: a registered column, or a registered metric's; else ``None``."""
    if name in COLUMNS:
        return COLUMNS[name]
    if name in METRICS:
        return Column(name, name, lambda m: m[name])
    return None


def available_columns() -> list[str]:
    """Every column name: the registered columns, then the registered metrics without one."""
    return [*COLUMNS, *(name for name in METRICS if name not in COLUMNS)]


# Installed packages add columns through this entry-point group (see usv_drake.plugins).
add_entry_point_group("usv_drake.columns", register_column)


def columns(names: Iterable[str]) -> tuple[Column, ...]:
    """The columns of these names (:func:`column_named`), in the order given.

    Raises:
        KeyError: Naming an unknown column and the known ones.
    """
    found = []
    for name in names:
        column = column_named(name)
        if column is None:
            raise KeyError(f"no column {name!r}; known: {', '.join(available_columns())}")
        found.append(column)
    return tuple(found)


def csv_cell(value: Cell) -> str:
    """A value as CSV text: empty for none, ``true``/``false``, floats at full precision."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def text_cell(value: Cell, digits: int = 3) -> str:
    """A value as text tables show it: ``—`` for none, ``yes``/``no``, fixed decimals."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def text_table(headings: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Aligned plain-text table: the first column left, the others right, two spaces apart.

    Args:
        headings: One per column.
        rows: The cells, as text.

    Returns:
        The heading line, a rule and one line per row.
    """
    widths = [max(len(cell) for cell in column) for column in zip(headings, *rows, strict=True)]

    def line(cells: Sequence[str]) -> str:
        first = cells[0].ljust(widths[0])
        rest = (cell.rjust(width) for cell, width in zip(cells[1:], widths[1:], strict=True))
        return "  ".join([first, *rest]).rstrip()

    header = line(headings)
    return "\n".join([header, "-" * len(header), *(line(row) for row in rows)])


def metrics_table(
    label: tuple[str, Sequence[str]],
    runs: Sequence[RunMetrics],
    chosen: Sequence[Column],
    trailing: Sequence[tuple[str, Sequence[str]]] = (),
) -> str:
    """Runs side by side in a text table: a label column, the chosen columns, then more.

    Args:
        label: The first column's heading and one label per run.
        runs: The runs' metrics.
        chosen: The metric columns.
        trailing: Further ``(heading, cells)`` columns that are not metrics (wall time).

    Returns:
        The table (:func:`text_table`).
    """
    heading, labels = label
    headings = [heading, *(c.heading for c in chosen), *(h for h, _ in trailing)]
    rows = [
        [labels[k], *(c.text(m) for c in chosen), *(cells[k] for _, cells in trailing)]
        for k, m in enumerate(runs)
    ]
    return text_table(headings, rows)


# The built-in columns, registered as a user's would be.
register_column(Column("vessels", "vessels", lambda m: m.vessels))
register_column(Column("steps", "steps", lambda m: m.steps))
register_column(Column("duration", "duration s", lambda m: m.duration, 1))
register_column(Column("arrived", "arrived", lambda m: m.arrived))
register_column(Column("arrival_step", "arrival step", lambda m: m.arrival_step))
register_column(Column("arrival_time", "arrival s", lambda m: m.arrival_time, 1))
register_column(Column("fleet_arrived", "fleet arrived", lambda m: m.fleet_arrived))
register_column(Column("fleet_arrival_step", "fleet step", lambda m: m.fleet_arrival_step))
register_column(Column("fleet_arrival_time", "fleet arrival s", lambda m: m.fleet_arrival_time, 1))
register_column(Column("final_leader_x", "leader x m", lambda m: m.final_leader_position[0]))
register_column(Column("final_leader_y", "leader y m", lambda m: m.final_leader_position[1]))
register_column(
    Column("worst_final_formation_error", "final e m", lambda m: m.worst_final_formation_error)
)
register_column(
    Column("worst_max_formation_error", "max e m", lambda m: m.worst_max_formation_error)
)
register_column(
    Column("worst_rms_formation_error", "RMS e m", lambda m: m.worst_rms_formation_error)
)
register_column(
    Column("mean_rms_formation_error", "mean RMS e m", lambda m: m.mean_rms_formation_error)
)
register_column(Column("min_separation", "min sep m", lambda m: m.min_separation))
register_column(Column("min_clearance", "min clear m", lambda m: m.min_clearance))
register_column(Column("collisions", "collisions", lambda m: m.collisions))
# The number of the leader's escape steps (metrics.json's "escapes" counts per vessel).
register_column(Column("escapes", "escape steps", lambda m: len(m.escape_steps)))
# Steps at which a vessel's safety filter fell back to the brake (infeasible QPs).
register_column(Column("filter_events", "filter events", lambda m: m.filter_event_count))
register_column(Column("assembly_time", "assembled s", lambda m: m["assembly_time"], 1))
register_column(
    Column(
        "assembled_rms_formation_error",
        "RMS e after assembly m",
        lambda m: m["assembled_rms_formation_error"],
    )
)
register_column(Column("path_ratio", "path / line", lambda m: m["path_ratio"], 2))
