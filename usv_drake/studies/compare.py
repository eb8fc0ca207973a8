"""Side-by-side runs of one scenario under several avoidance laws and escape strategies."""

import copy
import itertools
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from usv_drake.analysis.columns import columns, metrics_table
from usv_drake.analysis.plots import (
    LEGEND_MAX_VESSELS,
    draw_obstacles,
    followers_legend_entry,
    legend_label,
    literal,
)
from usv_drake.analysis.result import SimulationResult
from usv_drake.outputs.figures import remove_titles, save_figure
from usv_drake.palette import vessel_colors
from usv_drake.scenario.schema import Scenario
from usv_drake.scenario.validation import require_valid
from usv_drake.simulation import SimulationDivergedError, simulate, simulate_batch
from usv_drake.studies.batching import BATCH_SIZE, in_batches
from usv_drake.wiring.batched import batch_key
from usv_drake.wiring.fleet import resolved_fleet_mode


@dataclass
class Variant:
    """One combination to run.

    Attributes:
        law: A repulsion law (``avoidance.law``).
        escape: An escape strategy (``escape.strategy``).
    """

    law: str
    escape: str

    @property
    def label(self) -> str:
        """``law + escape``, as tables and figures name the variant."""
        return f"{self.law} + {self.escape}"


def variants(laws: list[str], escapes: list[str]) -> list[Variant]:
    """Every law with every escape, in the order given."""
    return [Variant(law, escape) for law, escape in itertools.product(laws, escapes)]


def with_variant(scenario: Scenario, variant: Variant) -> Scenario:
    """A copy of ``scenario`` using the variant's law and escape (everything else kept)."""
    changed = copy.deepcopy(scenario)
    changed.avoidance.law = variant.law
    changed.escape.strategy = variant.escape
    return changed


def check_variants(scenario: Scenario, chosen: list[Variant], source: str) -> list[Scenario]:
    """Every variant's scenario, each validated with its law and escape before any runs.

    Args:
        scenario: The scenario.
        chosen: The variants.
        source: What to call the scenario in messages (its file).

    Returns:
        The variants' scenarios, in order.

    Raises:
        InputError: Naming the variant and every problem of the first one that is invalid
            (a law its vessel model cannot sail, say).
    """
    scenarios = [with_variant(scenario, v) for v in chosen]
    for changed, variant in zip(scenarios, chosen, strict=True):
        require_valid(changed, f"{source} (variant {variant.label})")
    return scenarios


def run_variants(
    scenario: Scenario, chosen: list[Variant], batch: bool = True
) -> list[SimulationResult]:
    """Runs each variant until the whole fleet is in its slots at the goal (or time is up).

    Variants of a fleet that runs vectorised that can share a batch
    (:func:`usv_drake.wiring.batched.batch_key`: the laws may differ, the escape may not)
    run side by side in one; their results are those of the runs alone. A small fleet
    runs per vessel, alone, since a batch of a few of them is no faster. A batch that
    fails in any way is run again one variant at a time, so a failing variant fails with
    its own error.

    Args:
        scenario: The scenario.
        chosen: The variants.
        batch: Batch the variants that can share a batch (``False``: each runs alone).

    Returns:
        One result per variant, in order.
    """
    scenarios = check_variants(scenario, chosen, scenario.name or "scenario")
    keys = [
        batch_key(s) if batch and resolved_fleet_mode(s) == "vectorized" else None
        for s in scenarios
    ]
    results: list[SimulationResult | None] = [None] * len(scenarios)
    for group in in_batches(list(range(len(scenarios))), keys, BATCH_SIZE):
        members = [scenarios[i] for i in group]
        labels = [chosen[i].label for i in group]
        for index, result in zip(group, _run_together(members, labels), strict=True):
            results[index] = result
    return results


def _run_together(scenarios: list[Scenario], labels: list[str]) -> list[SimulationResult]:
    """The scenarios' results, in one batch when there are several."""
    if len(scenarios) > 1:
        try:
            return simulate_batch(scenarios, until_fleet_arrives=True)
        except Exception:  # noqa: BLE001, S110 (each again alone, where it fails as it does)
            pass
    return [_run_alone(s, label) for s, label in zip(scenarios, labels, strict=True)]


def _run_alone(scenario: Scenario, label: str) -> SimulationResult:
    """One variant's result; a diverged run's error says which variant it was."""
    try:
        return simulate(scenario, until_fleet_arrives=True)
    except SimulationDivergedError as error:
        vessel = f"{label}: {error.vessel}"
        time_at = error.step * scenario.time_step
        raise SimulationDivergedError(
            vessel, error.component, error.step, time_at, error.value
        ) from None


#: The figures ``compare`` shows per variant (names of :data:`COLUMNS`).
COMPARE_COLUMNS = (
    "fleet_arrived",
    "fleet_arrival_time",
    "collisions",
    "min_clearance",
    "min_separation",
    "worst_final_formation_error",
    "worst_rms_formation_error",
)


def format_table(
    chosen: list[Variant],
    results: list[SimulationResult],
    names: tuple[str, ...] = COMPARE_COLUMNS,
) -> str:
    """The variants' figures side by side as an aligned text table.

    Args:
        chosen: The variants.
        results: Their results, in the same order.
        names: The columns to show.

    Returns:
        The table.
    """
    labels = [variant.label for variant in chosen]
    return metrics_table(("variant", labels), [r.metrics for r in results], columns(names))


def _extent(results: list[SimulationResult]) -> tuple[np.ndarray, np.ndarray]:
    """The corners of what every panel shows: the paths, the goal and the obstacles."""
    first = results[0]
    obstacles = first.obstacles
    points = [r.positions.reshape(-1, 2) for r in results]
    points.append(np.asarray(first.goal, dtype=float).reshape(1, 2))
    low = np.min([p.min(axis=0) for p in points], axis=0) - 1.5
    high = np.max([p.max(axis=0) for p in points], axis=0) + 1.5
    if len(obstacles):
        low = np.minimum(low, (obstacles[:, :2] - obstacles[:, 2:3]).min(axis=0) - 0.5)
        high = np.maximum(high, (obstacles[:, :2] + obstacles[:, 2:3]).max(axis=0) + 0.5)
    return low, high


def write_trajectories_figure(
    chosen: list[Variant], results: list[SimulationResult], path: Path, titles: bool = True
) -> None:
    """Writes the variants' trajectories side by side (one panel each) to ``path``.

    Args:
        chosen: The variants.
        results: Their results, in the same order.
        path: The image file (``.png``, ``.svg`` or ``.pdf``).
        titles: Keep the panels' titles (``False``: none).
    """
    figure = trajectories_figure(chosen, results)
    if not titles:
        remove_titles(figure)
    save_figure(figure, path, dpi=110)
    plt.close(figure)


def trajectories_figure(chosen: list[Variant], results: list[SimulationResult]):
    """The variants' trajectories side by side (one panel each), as a matplotlib figure.

    Args:
        chosen: The variants.
        results: Their results, in the same order.

    Returns:
        The figure (close it with ``matplotlib.pyplot.close`` when done).
    """
    matplotlib.use("Agg")

    count = len(results)
    columns = min(count, 3)  # wrap into rows of three panels
    rows = -(-count // columns)
    low, high = _extent(results)
    # Panels of the paths' own shape (equal axes; the plotting area is about 0.8 in
    # narrower than the panel), within bounds, plus room for the two-line title and ticks.
    width = 4.6
    aspect = (high[1] - low[1]) / (high[0] - low[0])
    height = min(max((width - 0.8) * aspect, 1.4), 6.0) + 1.2
    vessels = len(results[0].names)
    entries = vessels if vessels <= LEGEND_MAX_VESSELS else 2  # the leader and "followers"
    legend_rows = 1 if entries <= 6 else 2
    figure, axes = plt.subplots(
        rows, columns, figsize=(width * columns, height * rows + 0.3 * legend_rows), squeeze=False
    )
    for unused in axes.flat[count:]:
        unused.set_visible(False)
    for axis, variant, result in zip(axes.flat[:count], chosen, results, strict=True):
        hull = result.scenario.hull_radius
        colors = vessel_colors(len(result.names), result.leader)
        draw_obstacles(axis, result, label=False)  # moving ones at the end, with tracks
        for i in range(len(result.names)):
            path_xy = result.positions[:, i]
            style = "-" if i == result.leader else "--"
            label = legend_label(result, i)
            axis.plot(path_xy[:, 0], path_xy[:, 1], style, color=colors[i], lw=1.2, label=label)
            axis.add_patch(Circle(path_xy[-1], hull, fill=False, lw=0.8))
        m = result.metrics
        status = (
            f"arrived {m.fleet_arrival_time:.1f} s"
            if m.fleet_arrived
            else f"not arrived in {m.duration:.0f} s"
        )
        axis.set_title(f"{literal(variant.label)}\n{status}, {m.collisions} collisions", fontsize=9)
        axis.set_xlim(low[0], high[0])
        axis.set_ylim(low[1], high[1])
        axis.set_aspect("equal")
        axis.set_xlabel("x (m)")
        axis.set_ylabel("y (m)")
        axis.grid(alpha=0.3)
    # One legend for every panel, below them, where it hides no path.
    followers_legend_entry(axes[0][0], results[0])  # a large fleet's followers: one entry
    handles, labels = axes[0][0].get_legend_handles_labels()
    figure.legend(
        handles, labels, loc="lower center", fontsize=8, ncols=-(-len(labels) // legend_rows)
    )
    figure.tight_layout(rect=(0, 0.3 * legend_rows / figure.get_figheight(), 1, 1))
    return figure
