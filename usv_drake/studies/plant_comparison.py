"""The same scenario sailed by different vessel models (``usv-drake compare-plants``).

Each run loads the scenario with ``plant`` overridden, so everything else (geometry, gains,
limits, seed) is the same; the figures of merit are the registered metric columns.
"""

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from usv_drake.analysis.columns import columns, metrics_table
from usv_drake.analysis.measures import formation_error_lengths
from usv_drake.analysis.plots import (
    draw_obstacles,
    followers_legend_entry,
    legend_label,
    literal,
)
from usv_drake.analysis.result import SimulationResult
from usv_drake.errors import InputError
from usv_drake.outputs.figures import remove_titles, save_figure
from usv_drake.palette import vessel_colors
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.schema import Scenario
from usv_drake.simulation import simulate


@dataclass
class PlantRun:
    """One vessel model's run of the scenario.

    Attributes:
        plant: ``kinematic`` or ``otter``.
        result: The simulation result.
        wall_time: Wall time of the simulation (s).
        sea: The current and wind it sailed in, in words; ``calm (… not modelled)`` when
            the scenario has them and this plant does not take them.
    """

    plant: str
    result: SimulationResult
    wall_time: float
    sea: str = "calm"

    def formation_error_norms(self) -> np.ndarray:
        """``‖p_L + δ_i − p_i‖`` of every follower and step, shape ``(T, N − 1)``."""
        errors = formation_error_lengths(
            self.result.positions, self.result.offsets, self.result.leader
        )
        followers = [i for i in range(len(self.result.names)) if i != self.result.leader]
        return errors[:, followers]


def check_plants(
    path: str | Path, plants: list[str], overrides: list[str] | tuple[str, ...] = ()
) -> list[tuple[Scenario, str]]:
    """The scenario once per vessel model, every one loaded and validated before any runs.

    A plant that refuses only the scenario's current and wind (the kinematic vessel) gets
    the scenario in calm water, and its sea says so.

    Returns:
        ``(scenario, sea)`` per plant, in the order given.

    Raises:
        InputError: For the first plant the scenario is invalid for (for anything but the
            environment), naming it.
    """
    checked = []
    for plant in plants:
        settings = [*overrides, f"plant={plant}"]
        try:
            scenario = load_scenario(path, overrides=settings)
            sea = sea_state(scenario)
        except InputError as error:
            if not error.problems or any(p.key != "environment" for p in error.problems):
                raise
            # Only the environment is refused: this plant sails the rest in calm water.
            scenario = load_scenario(path, overrides=[*settings, "environment={}"])
            described = sea_state(load_scenario(path, overrides=overrides))
            sea = f"calm ({described} not modelled by {plant})"
        checked.append((scenario, sea))
    return checked


def compare_plants(
    path: str | Path, plants: list[str], overrides: list[str] | tuple[str, ...] = ()
) -> list[PlantRun]:
    """Simulates a scenario once per vessel model.

    Args:
        path: The scenario file.
        plants: Vessel models, e.g. ``["kinematic", "otter"]``.
        overrides: ``key.path=value`` settings applied to every run (before ``plant``).

    Returns:
        One run per plant, in the order given.

    Each plant gets what it supports: a plant that refuses the scenario's current and
    wind (the kinematic vessel) sails it in calm water, and its run says so (``sea``).

    Raises:
        InputError: When the scenario is invalid for one of the plants (for anything
            but the environment), or a plant is unknown.
    """
    runs = []
    for plant, (scenario, sea) in zip(plants, check_plants(path, plants, overrides), strict=True):
        start = time.perf_counter()
        result = simulate(scenario)
        runs.append(PlantRun(plant, result, time.perf_counter() - start, sea))
    return runs


def sea_state(scenario) -> str:
    """The scenario's current and wind in words: ``current 0.3 m/s → 90°, wind 5 m/s → 0°``."""
    environment = scenario.environment
    if environment.is_calm():
        return "calm"
    parts = []
    current, wind = environment.current, environment.wind
    if current.speed or current.speed_amplitude:
        parts.append(f"current {current.speed:g} m/s → {math.degrees(current.direction):.0f}°")
    if wind.speed:
        parts.append(f"wind {wind.speed:g} m/s → {math.degrees(wind.direction):.0f}°")
    return ", ".join(parts)


#: The figures ``compare-plants`` shows per vessel model (names of :data:`COLUMNS`).
PLANT_COLUMNS = (
    "arrived",
    "arrival_step",
    "arrival_time",
    "worst_final_formation_error",
    "worst_rms_formation_error",
    "worst_max_formation_error",
    "min_separation",
    "min_clearance",
)


def comparison_table(runs: list[PlantRun], names: tuple[str, ...] = PLANT_COLUMNS) -> str:
    """The runs' figures of merit side by side, and each run's wall time.

    Args:
        runs: The runs.
        names: The metric columns to show.

    Returns:
        Printable lines.
    """
    return metrics_table(
        ("plant", [run.plant for run in runs]),
        [run.result.metrics for run in runs],
        columns(names),
        trailing=[
            ("wall s", [f"{run.wall_time:.2f}" for run in runs]),
            ("sea", [run.sea for run in runs]),
        ],
    )


def comparison_summary(runs: list[PlantRun]) -> dict:
    """The runs' metrics as plain data, keyed by plant (for JSON)."""
    return {
        run.plant: {**run.result.metrics.as_dict(), "wall_time": run.wall_time, "sea": run.sea}
        for run in runs
    }


def write_comparison_figure(runs: list[PlantRun], path: Path, titles: bool = True) -> None:
    """Writes :func:`comparison_figure` to ``path`` (PNG, SVG or PDF by suffix).

    Args:
        runs: The runs (one column of panels each).
        path: The image file.
        titles: Keep the panels' titles (``False``: none).
    """
    figure = comparison_figure(runs)
    if not titles:
        remove_titles(figure)
    save_figure(figure, path, dpi=90)


def comparison_figure(runs: list[PlantRun]) -> Figure:
    """Each plant's paths above its followers' formation errors over time.

    Every vessel has its one colour (the leader red, named ``(leader)``) in every panel, as
    in every other view; one legend below the panels serves them all.

    Args:
        runs: The runs (one column of panels each).

    Returns:
        The figure.
    """
    figure = Figure(figsize=(5.5 * len(runs), 9.6), layout="constrained")
    axes = figure.subplots(2, len(runs), squeeze=False)
    worst = max(float(run.formation_error_norms().max(initial=0.0)) for run in runs)
    for column, run in enumerate(runs):
        result = run.result
        colors = vessel_colors(len(result.names), result.leader)
        paths, errors = axes[0, column], axes[1, column]
        for i in range(len(result.names)):
            paths.plot(
                result.positions[:, i, 0],
                result.positions[:, i, 1],
                color=colors[i],
                lw=2.0 if i == result.leader else 1.2,
                label=legend_label(result, i),
                gid=f"trajectory:{result.names[i]}",
            )
        followers_legend_entry(paths, result)
        draw_obstacles(paths, result)
        paths.set_aspect("equal", adjustable="datalim")
        paths.set_title(
            f"{literal(result.scenario.name)}: {literal(run.plant)} plant\n{literal(run.sea)}",
            fontsize=9,
        )
        paths.set_xlabel("x (m)")
        paths.set_ylabel("y (m)")
        paths.grid(alpha=0.3)
        norms = run.formation_error_norms()
        followers = [i for i in range(len(result.names)) if i != result.leader]
        for k, i in enumerate(followers):
            errors.plot(
                result.t,
                norms[:, k],
                color=colors[i],
                lw=1.2,
                gid=f"error_norm:{result.names[i]}",
            )
        errors.set_ylim(0, max(worst, 1e-9) * 1.05)
        errors.set_xlabel("t (s)")
        errors.set_ylabel("formation error ‖p_L + δ_i − p_i‖ (m)")
        errors.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    figure.legend(
        handles, labels, loc="outside lower center", fontsize=8, ncols=min(len(labels), 6)
    )
    return figure


__all__ = [
    "PlantRun",
    "compare_plants",
    "sea_state",
    "comparison_figure",
    "comparison_summary",
    "comparison_table",
    "write_comparison_figure",
]
