"""One scenario in seas of rising height (``usv-drake study sea-state``).

Each run loads the scenario with ``environment.waves.hs`` set to one height (0 is calm
water), so the sea's spectrum, peak, direction, components and seed are the scenario's.
Per height it measures:

- arrival: whether and when the leader reached the goal;
- RMS formation error after assembly: the worst follower's RMS formation error from the
  calm run's assembly (the first step at which every follower is within
  :data:`ASSEMBLED_WITHIN` of its slot) to the end, so every height is measured over the
  same stretch; over the run's second half if the calm fleet never assembles;
- cross-track drift: the leader's largest distance from its calm-water path;
- peak heading error: the leader's largest angle between its heading and its course over
  ground (the sea's yaw moment and sway knock the hull off the course its autopilot
  holds), at speeds above :data:`MOVING_SPEED`, from assembly on;
- collisions: contact onsets, as ``metrics.json`` counts them.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from usv_drake.analysis.result import SimulationResult
from usv_drake.model.rao_table import otter_rao_table
from usv_drake.model.wave_components import wave_components, wave_elevation
from usv_drake.model.wave_loads import wave_load_model, wave_loads
from usv_drake.outputs.figures import save_figure
from usv_drake.scenario.loading import load_scenario
from usv_drake.simulation import simulate

#: A fleet is assembled when every follower is this close to its slot (m).
ASSEMBLED_WITHIN = 2.0
#: Headings are compared with the course only above this speed over ground (m/s).
MOVING_SPEED = 0.3
#: Most heights one study runs (each is a whole simulation).
MAX_HEIGHTS = 20


@dataclass
class SeaStateRun:
    """One height's run and its measures.

    Attributes:
        hs: The significant wave height (m).
        result: The simulation result.
        rms_error: Worst follower's RMS formation error after assembly (m).
        cross_track: Leader's largest distance from its calm path (m).
        heading_error: Leader's largest heading–course angle after assembly (rad).
    """

    hs: float
    result: SimulationResult
    rms_error: float = math.nan
    cross_track: float = math.nan
    heading_error: float = math.nan


def _worst_errors(result: SimulationResult) -> np.ndarray:
    norms = np.linalg.norm(result.formation_errors(), axis=-1)
    followers = [i for i in range(len(result.names)) if i != result.leader]
    return norms[:, followers].max(axis=1) if followers else np.zeros(len(norms))


def assembly_step(result: SimulationResult) -> int | None:
    """The first step at which every follower is within :data:`ASSEMBLED_WITHIN` of its slot."""
    inside = np.flatnonzero(_worst_errors(result) <= ASSEMBLED_WITHIN)
    return int(inside[0]) if inside.size else None


def _distance_to_path(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Each point's distance to a polyline (m)."""
    start, end = path[:-1], path[1:]
    segment = end - start
    length2 = np.maximum(np.sum(segment * segment, axis=1), 1e-300)
    best = np.full(len(points), np.inf)
    for chunk in range(0, len(points), 256):
        p = points[chunk : chunk + 256, None, :]
        along = np.clip(np.sum((p - start) * segment, axis=2) / length2, 0.0, 1.0)
        nearest = start + along[..., None] * segment
        best[chunk : chunk + 256] = np.min(np.linalg.norm(p - nearest, axis=2), axis=1)
    return best


def heading_errors(result: SimulationResult, vessel: int) -> np.ndarray:
    """A vessel's heading minus its course over ground, wrapped to (−π, π] (NaN when slow)."""
    states = result.states[:, vessel]
    speed = np.hypot(states[:, 3], states[:, 4])
    course = np.arctan2(states[:, 4], states[:, 3])
    error = np.angle(np.exp(1j * (states[:, 2] - course)))
    return np.where(speed > MOVING_SPEED, error, np.nan)


def run_sea_states(
    path: str | Path, heights: list[float], overrides: list[str] | tuple[str, ...] = ()
) -> list[SeaStateRun]:
    """Simulates the scenario once per significant height and measures each run.

    Args:
        path: The scenario file (its ``environment.waves`` gives everything but ``hs``).
        heights: The heights (m); 0 is calm water and the reference of the drift.
        overrides: ``key.path=value`` settings applied to every run.

    Returns:
        One run per height, in the order given.
    """
    runs = []
    for hs in heights:
        scenario = load_scenario(path, overrides=[*overrides, f"environment.waves.hs={hs}"])
        runs.append(SeaStateRun(hs, simulate(scenario)))
    calm = next((run for run in runs if run.hs == 0), None)
    if calm is None:
        calm_scenario = load_scenario(path, overrides=[*overrides, "environment.waves.hs=0"])
        calm = SeaStateRun(0.0, simulate(calm_scenario))
    start = assembly_step(calm.result)
    calm_path = calm.result.positions[:, calm.result.leader]
    for run in runs:
        result = run.result
        first = start if start is not None else len(result.t) // 2
        worst = _worst_errors(result)[first:]
        run.rms_error = float(np.sqrt(np.mean(worst * worst))) if worst.size else math.nan
        leader = result.positions[:, result.leader]
        run.cross_track = float(np.max(_distance_to_path(leader, calm_path)))
        errors = np.abs(heading_errors(result, result.leader)[first:])
        run.heading_error = float(np.nanmax(errors)) if np.any(np.isfinite(errors)) else math.nan
    return runs


def sea_state_table(runs: list[SeaStateRun]) -> str:
    """The measures per height, one row each."""
    header = (
        f"{'Hs (m)':>7} {'arrived':>8} {'arrival (s)':>11} {'RMS form. err. (m)':>18} "
        f"{'cross-track (m)':>15} {'peak heading err. (deg)':>23} {'collisions':>10}"
    )
    lines = [header, "-" * len(header)]
    for run in runs:
        metrics = run.result.metrics
        arrival = "—" if metrics.arrival_time is None else f"{metrics.arrival_time:.1f}"
        lines.append(
            f"{run.hs:>7.2f} {'yes' if metrics.arrived else 'no':>8} {arrival:>11} "
            f"{run.rms_error:>18.3f} {run.cross_track:>15.3f} "
            f"{math.degrees(run.heading_error):>23.1f} {metrics.collisions:>10d}"
        )
    return "\n".join(lines)


def write_sea_state_figure(runs: list[SeaStateRun], path: Path) -> None:
    """The measures against the significant height, one panel each.

    Args:
        runs: The runs.
        path: The image file (PNG or SVG by suffix).
    """
    matplotlib.use("Agg")
    heights = [run.hs for run in runs]
    panels = [
        ("RMS formation error after assembly (m)", [run.rms_error for run in runs]),
        ("leader's cross-track drift (m)", [run.cross_track for run in runs]),
        ("leader's peak heading error (deg)", [math.degrees(r.heading_error) for r in runs]),
        (
            "arrival time (s)",
            [
                math.nan if r.result.metrics.arrival_time is None else r.result.metrics.arrival_time
                for r in runs
            ],
        ),
    ]
    figure, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.6))
    for axis, (label, values) in zip(axes, panels, strict=True):
        axis.plot(heights, values, "o-", color="tab:blue")
        axis.set_xlabel("significant wave height Hs (m)")
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    name = runs[0].result.scenario.name if runs else ""
    figure.suptitle(f"{name}: the fleet in seas of rising height")
    figure.tight_layout()
    save_figure(figure, path, dpi=90)
    plt.close(figure)


def write_wave_response_figure(run: SeaStateRun, path: Path, vessel: int | None = None) -> None:
    """Elevation, wave force and heading error over time for one vessel of a run.

    The elevation and the loads are those the run's plant met: the sea at the vessel's
    logged pose and time (the Otter's loads, from its RAO table).

    Args:
        run: A run in waves.
        path: The image file (PNG or SVG by suffix).
        vessel: Which vessel (default: the leader).
    """
    matplotlib.use("Agg")
    result = run.result
    vessel = result.leader if vessel is None else vessel
    waves = result.scenario.environment.waves
    states = result.states[:, vessel]
    figure, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    if not waves.is_calm():
        components = wave_components(waves)
        elevation = wave_elevation(components, states[:, 0], states[:, 1], result.t)
        model = wave_load_model(components, otter_rao_table())
        first = np.array(
            [
                wave_loads(
                    model, states[k : k + 1, 0], states[k : k + 1, 1], states[k : k + 1, 2], t
                )[0][0]
                for k, t in enumerate(result.t)
            ]
        )
        axes[0].plot(result.t, elevation, lw=0.8)
        for column, label in enumerate(("surge X (N)", "sway Y (N)")):
            axes[1].plot(result.t, first[:, column], lw=0.8, label=label)
        axes[1].legend(fontsize=8, loc="upper right")
    axes[2].plot(result.t, np.degrees(heading_errors(result, vessel)), lw=0.8, color="tab:red")
    axes[0].set_ylabel("elevation η (m)")
    axes[1].set_ylabel("first-order wave force (N)")
    axes[2].set_ylabel("heading − course (deg)")
    axes[2].set_xlabel("t (s)")
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[0].set_title(
        f"{result.scenario.name}: {result.names[vessel]} in Hs = {run.hs:g} m "
        f"({waves.spectrum}, {len(wave_components(waves).frequency) if not waves.is_calm() else 0} "
        "components)"
    )
    figure.tight_layout()
    save_figure(figure, path, dpi=90)
    plt.close(figure)


__all__ = [
    "ASSEMBLED_WITHIN",
    "MAX_HEIGHTS",
    "SeaStateRun",
    "assembly_step",
    "run_sea_states",
    "sea_state_table",
    "write_sea_state_figure",
    "write_wave_response_figure",
]
