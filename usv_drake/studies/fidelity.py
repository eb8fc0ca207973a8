"""Fidelity to a source: the Otter model against Fossen's own, on his reference manoeuvres.

The reference is the output of Fossen's 6-DOF ``vehicles/otter.py`` (Python Vehicle
Simulator, run unchanged; see ``usv_drake/data/README.md``): both propeller shaft speeds
commanded constant from rest for 120 s. Each manoeuvre is sailed again by the project's
3-DOF model with the same commands, and the two are set side by side: the steady speed,
yaw rate and turning radius over the last 60 s, and how far the paths part in the first
30 s.

Frames are converted explicitly when the file is read. Fossen writes NED: ``north``,
``east``, ``yaw`` clockwise from north, body ``y`` (sway ``v``) to starboard, ``r``
clockwise. The project's world has ``y`` to the left of ``x`` and its body ``y`` to port:
with ``x = north``, ``y = −east``, ``ψ = −yaw``, ``v = −v_NED`` and ``r = −r_NED`` the
start pose (origin, heading 0) is the same in both and every turn keeps its sense.
"""

import csv
import math
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

import numpy as np

from usv_drake.errors import InputError, Problem
from usv_drake.model.otter_dynamics import (
    OTTER_STATE_SIZE,
    PSI,
    SURGE,
    SWAY,
    YAW_RATE,
    OtterModel,
    otter_step,
)

#: Fossen's reference manoeuvres, shipped with the package (every 0.5 s).
REFERENCE_MANOEUVRES = files("usv_drake") / "data" / "otter_fossen_manoeuvres.csv"
#: Columns the reference file must have.
COLUMNS = ("manoeuvre", "n_left_cmd", "n_right_cmd", "t", "north", "east", "yaw", "u", "v", "r")
#: Largest reference file read (bytes): the shipped one is under 0.1 MB.
MAX_REFERENCE_BYTES = 20_000_000

#: Longest manoeuvre sailed (s): each is simulated as long as its reference lasts, in
#: steps of 0.1 s (an hour is 36 000 steps, about a minute of work).
MAX_REFERENCE_SECONDS = 3600.0


def _raise_it(name: str) -> str:
    return f"a bound on work; raise MAX_REFERENCE_{name} in usv_drake/studies/fidelity.py"


#: The steady figures are averaged over this last stretch of a manoeuvre (s).
STEADY_WINDOW = 60.0
#: The paths are compared over this first stretch (s).
PATH_WINDOW = 30.0


@dataclass(frozen=True)
class Manoeuvre:
    """One manoeuvre sailed from rest at the origin, heading 0, in the project's frames.

    Attributes:
        name: E.g. ``turn_left_full_right_off``.
        command: Constant ``(n_left, n_right)`` shaft speeds (rad/s).
        t: Sample times (s), shape ``(K,)``.
        position: ``(x, y)`` (m), shape ``(K, 2)``.
        heading: ``ψ`` (rad, counter-clockwise), shape ``(K,)``.
        velocity: Body ``(u, v, r)`` (m/s, m/s with v to port, rad/s counter-clockwise),
            shape ``(K, 3)``.
    """

    name: str
    command: tuple[float, float]
    t: np.ndarray
    position: np.ndarray
    heading: np.ndarray
    velocity: np.ndarray


@dataclass(frozen=True)
class SteadyFigures:
    """A manoeuvre's steady state.

    Attributes:
        speed: Mean speed over ground (m/s).
        yaw_rate: Mean yaw rate (rad/s, clockwise positive as Fossen counts it).
        radius: Radius of the least-squares circle through the positions (m); ``None``
            for a straight run.
    """

    speed: float
    yaw_rate: float
    radius: float | None


@dataclass(frozen=True)
class Comparison:
    """One manoeuvre by Fossen's model and by the project's.

    Attributes:
        name: The manoeuvre.
        command: ``(n_left, n_right)`` (rad/s).
        reference: Fossen's steady figures.
        model: The project's.
        path_deviation: Largest distance between the two paths in the first
            :data:`PATH_WINDOW` seconds (m).
        path_length: Distance Fossen's Otter sails in that time (m).
    """

    name: str
    command: tuple[float, float]
    reference: SteadyFigures
    model: SteadyFigures
    path_deviation: float
    path_length: float


def load_manoeuvres(path: Path | None = None) -> dict[str, Manoeuvre]:
    """Reads Fossen's manoeuvres and converts them from NED to the project's frames.

    Args:
        path: A CSV with the columns of :data:`COLUMNS`; the shipped one when ``None``.

    Returns:
        The manoeuvres by name, in the file's order.

    Raises:
        InputError: When the file cannot be read or a row is malformed.
    """
    source = str(path) if path is not None else "otter_fossen_manoeuvres.csv (shipped)"
    try:
        # Bounded by the bytes read, not by st_size: a device or a pipe reports 0.
        with open(REFERENCE_MANOEUVRES if path is None else Path(path), "rb") as stream:
            data = stream.read(MAX_REFERENCE_BYTES + 1)
        if len(data) > MAX_REFERENCE_BYTES:
            raise InputError(
                source,
                [Problem("", f"is larger than {MAX_REFERENCE_BYTES} bytes ({_raise_it('BYTES')})")],
            )
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise InputError(source, [Problem("", f"cannot be read ({reason})")]) from None
    reader = csv.DictReader(text.splitlines())
    missing = [c for c in COLUMNS if c not in (reader.fieldnames or ())]
    if missing:
        raise InputError(source, [Problem("", f"lacks the columns {', '.join(missing)}")])
    rows: dict[str, list[list[float]]] = {}
    commands: dict[str, tuple[float, float]] = {}
    for line, row in enumerate(reader, start=2):
        try:
            numbers = [float(row[c]) for c in COLUMNS[1:]]
        except (TypeError, ValueError):
            problem = Problem(f"line {line}", "has a value that is not a number")
            raise InputError(source, [problem]) from None
        if not all(math.isfinite(x) for x in numbers):
            raise InputError(source, [Problem(f"line {line}", "has a value that is not finite")])
        name = row["manoeuvre"]
        command = (numbers[0], numbers[1])
        if commands.setdefault(name, command) != command:
            raise InputError(
                source, [Problem(f"line {line}", f"changes the commands of {name} mid-run")]
            )
        rows.setdefault(name, []).append(numbers[2:])
    if not rows:
        raise InputError(source, [Problem("", "has no manoeuvres")])
    manoeuvres = {}
    for name, values in rows.items():
        t, north, east, yaw, u, v, r = np.array(values).T
        if len(t) < 2 or np.any(np.diff(t) <= 0) or t[0] != 0.0:
            raise InputError(
                source, [Problem(name, "must start at t = 0 with increasing sample times")]
            )
        if t[-1] > MAX_REFERENCE_SECONDS:
            raise InputError(
                source,
                [
                    Problem(
                        name,
                        f"lasts {t[-1]:g} s, more than the {MAX_REFERENCE_SECONDS:g} s a "
                        f"manoeuvre may ({_raise_it('SECONDS')})",
                    )
                ],
            )
        manoeuvres[name] = Manoeuvre(
            name=name,
            command=commands[name],
            t=t,
            position=np.column_stack([north, -east]),
            heading=-yaw,
            velocity=np.column_stack([u, -v, -r]),
        )
    return manoeuvres


def sail(
    command: tuple[float, float],
    duration: float,
    model: OtterModel,
    time_step: float = 0.1,
    substeps: int = 2,
) -> Manoeuvre:
    """Sails the project's Otter from rest with constant shaft-speed commands.

    Args:
        command: ``(n_left, n_right)`` (rad/s).
        duration: How long (s).
        model: The Otter model.
        time_step: Sampling and control period (s), the plant's.
        substeps: RK4 steps per period, as the plant's.

    Returns:
        Every ``time_step``, from 0 to ``duration``.
    """
    steps = round(duration / time_step)
    state = np.zeros(OTTER_STATE_SIZE)
    states = [state]
    commands, calm = np.array(command, dtype=float), np.zeros(2)
    for _ in range(steps):
        state = otter_step(state, commands, calm, calm, model, time_step, substeps)
        states.append(state)
    states = np.array(states)
    return Manoeuvre(
        name="usv_drake",
        command=command,
        t=np.arange(steps + 1) * time_step,
        position=states[:, :2],
        heading=states[:, PSI],
        velocity=states[:, [SURGE, SWAY, YAW_RATE]],
    )


def circle_radius(points: np.ndarray) -> float:
    """Radius of the least-squares circle ``x² + y² = 2ax + 2by + c`` through ``points``."""
    design = np.column_stack([2.0 * points, np.ones(len(points))])
    (a, b, c), *_ = np.linalg.lstsq(design, np.sum(points**2, axis=1), rcond=None)
    return math.sqrt(c + a * a + b * b)


def steady_figures(manoeuvre: Manoeuvre, window: float = STEADY_WINDOW) -> SteadyFigures:
    """Speed, yaw rate and turning radius over the last ``window`` seconds.

    Args:
        manoeuvre: The run.
        window: How much of its end counts as steady (s).

    Returns:
        The figures; the radius is ``None`` when the vessel turns less than 0.01 rad/s.
    """
    last = manoeuvre.t >= manoeuvre.t[-1] - window - 1e-9
    u, v, r = manoeuvre.velocity[last].T
    yaw_rate = 0.0 - float(np.mean(r))  # clockwise positive, as Fossen counts it (no −0)
    radius = circle_radius(manoeuvre.position[last]) if abs(yaw_rate) >= 0.01 else None
    return SteadyFigures(float(np.mean(np.hypot(u, v))), yaw_rate, radius)


def path_deviation(ours: Manoeuvre, reference: Manoeuvre, window: float = PATH_WINDOW):
    """How far ``ours`` strays from ``reference`` at its sample times within ``window``.

    Args:
        ours: The project's run, sampled at least as often as the reference.
        reference: Fossen's.
        window: The first stretch compared (s).

    Returns:
        ``(largest distance, distance the reference sails)`` (m, m).
    """
    times = reference.t[reference.t <= window + 1e-9]
    x = np.interp(times, ours.t, ours.position[:, 0])
    y = np.interp(times, ours.t, ours.position[:, 1])
    gap = np.hypot(x - reference.position[: len(times), 0], y - reference.position[: len(times), 1])
    sailed = np.sum(np.hypot(*np.diff(reference.position[: len(times)], axis=0).T))
    return float(gap.max()), float(sailed)


def compare_with_fossen(
    model: OtterModel, manoeuvres: dict[str, Manoeuvre], substeps: int = 2
) -> list[Comparison]:
    """Sails every reference manoeuvre with ``model`` and compares.

    Args:
        model: The project's Otter.
        manoeuvres: Fossen's (:func:`load_manoeuvres`).
        substeps: RK4 steps per 0.1 s period.

    Returns:
        One comparison per manoeuvre, in order.
    """
    comparisons = []
    for reference in manoeuvres.values():
        ours = sail(reference.command, float(reference.t[-1]), model, substeps=substeps)
        deviation, sailed = path_deviation(ours, reference)
        comparisons.append(
            Comparison(
                name=reference.name,
                command=reference.command,
                reference=steady_figures(reference),
                model=steady_figures(ours),
                path_deviation=deviation,
                path_length=sailed,
            )
        )
    return comparisons


def _pair(reference: float | None, ours: float | None, digits: int) -> str:
    """``Fossen | usv_drake | difference`` cells."""
    if reference is None or ours is None:
        return "— | — | —"
    change = f"{100.0 * (ours / reference - 1.0):+.1f} %" if reference else "—"
    return f"{reference:.{digits}f} | {ours:.{digits}f} | {change}"


def comparison_table(comparisons: list[Comparison]) -> str:
    """The side-by-side table, as Markdown."""
    lines = [
        "| manoeuvre | n left / right (rad/s) | speed Fossen | usv_drake | Δ "
        "| yaw rate Fossen (rad/s) | usv_drake | Δ | radius Fossen (m) | usv_drake | Δ "
        "| path gap in the first 30 s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in comparisons:
        lines.append(
            f"| {c.name} | {c.command[0]:.2f} / {c.command[1]:.2f} "
            f"| {_pair(c.reference.speed, c.model.speed, 3)} "
            f"| {_pair(c.reference.yaw_rate, c.model.yaw_rate, 3)} "
            f"| {_pair(c.reference.radius, c.model.radius, 2)} "
            f"| {c.path_deviation:.2f} m of {c.path_length:.0f} m |"
        )
    return "\n".join(lines)
