"""The same scenario sailed by different vessel models (``usv-drake compare-plants``).

Each run loads the scenario with ``plant`` overridden, so everything else (geometry, gains,
limits, seed) is the same; the figures of merit are the registered metric columns.
"""

import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from usv_drake.analysis.columns import columns, metrics_table
from usv_drake.analysis.plots import literal
from usv_drake.analysis.result import SimulationResult
from usv_drake.outputs.figures import save_figure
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
    """

    plant: str
    result: SimulationResult
    wall_time: float

    def formation_error_norms(self) -> np.ndarray:
        """``‖p_L + δ_i − p_i‖`` of every follower and step, shape ``(T, N − 1)``."""
        errors = np.linalg.norm(self.result.formation_errors(), axis=-1)
        followers = [i for i in range(len(self.result.names)) if i != self.result.leader]
        return errors[:, followers]


def check_plants(
    path: str | Path, plants: list[str], overrides: list[str] | tuple[str, ...] = ()
) -> list[Scenario]:
    """The scenario once per vessel model, every one loaded and validated before any runs.

    Raises:
        InputError: For the first plant the scenario is invalid for, naming it.
    """
    return [load_scenario(path, overrides=[*overrides, f"plant={plant}"]) for plant in plants]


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

    Raises:
        InputError: When the scenario is invalid for one of the plants (for instance a
            current with the kinematic plant), or a plant is unknown.
    """
    runs = []
    for plant, scenario in zip(plants, check_plants(path, plants, overrides), strict=True):
        start = time.perf_counter()
        result = simulate(scenario)
        runs.append(PlantRun(plant, result, time.perf_counter() - start))
    return runs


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
        trailing=[("wall s", [f"{run.wall_time:.2f}" for run in runs])],
    )


def comparison_summary(runs: list[PlantRun]) -> dict:
    """The runs' metrics as plain data, keyed by plant (for JSON)."""
    return {run.plant: {**run.result.metrics.as_dict(), "wall_time": run.wall_time} for run in runs}


def write_comparison_figure(runs: list[PlantRun], path: Path) -> None:
    """Plots each plant's paths and its followers' formation errors over time.

    Args:
        runs: The runs (one column of panels each).
        path: The image file (PNG or SVG by suffix).
    """
    matplotlib.use("Agg")

    figure, axes = plt.subplots(2, len(runs), figsize=(5.5 * len(runs), 9), squeeze=False)
    worst = max(float(run.formation_error_norms().max()) for run in runs)
    for column, run in enumerate(runs):
        result = run.result
        paths, errors = axes[0, column], axes[1, column]
        for i, name in enumerate(result.names):
            paths.plot(result.positions[:, i, 0], result.positions[:, i, 1], lw=1.2, label=name)
        if len(result.obstacles):
            paths.plot(result.obstacles[:, 0], result.obstacles[:, 1], "kx", label="obstacle")
        paths.plot(*result.goal, "r*", ms=12, label="goal")
        paths.set_aspect("equal")
        paths.set_title(f"{literal(result.scenario.name)}: {literal(run.plant)} plant")
        paths.set_xlabel("x (m)")
        paths.set_ylabel("y (m)")
        paths.legend(fontsize=7, loc="lower right")
        norms = run.formation_error_norms()
        followers = [n for i, n in enumerate(result.names) if i != result.leader]
        for k, name in enumerate(followers):
            errors.plot(result.t, norms[:, k], lw=1.2, label=name)
        errors.set_ylim(0, worst * 1.05)
        errors.set_xlabel("t (s)")
        errors.set_ylabel("formation error ‖p_L + δ_i − p_i‖ (m)")
        errors.grid(alpha=0.3)
        errors.legend(fontsize=7)
    figure.tight_layout()
    save_figure(figure, path, dpi=90)
    plt.close(figure)


__all__ = [
    "PlantRun",
    "compare_plants",
    "comparison_summary",
    "comparison_table",
    "write_comparison_figure",
]
