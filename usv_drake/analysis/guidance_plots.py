"""The figure of a guided run: the planned path, its corridor and the formation as it reshapes."""

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from usv_drake.analysis.plots import (
    _colors,
    _plane_axes,
    draw_obstacles,
    followers_legend_entry,
    legend_label,
)
from usv_drake.analysis.result import SimulationResult
from usv_drake.model.guidance import first_plan
from usv_drake.wiring.controllers.paper import leader_guidance

#: Snapshots of the fleet drawn along the run.
SNAPSHOTS = 8


def figure_guided_run(result: SimulationResult) -> Figure:
    """The first planned path, its corridor, the paths sailed and the fleet at a few times.

    The corridor is the band a hull's clearance (the narrow clearance) wide either side
    of the path; segments that keep the formation's clearance are drawn solid, the
    others dashed. The fleet is drawn at :data:`SNAPSHOTS` times, its slots as rings, so
    a column and its re-forming show.

    Args:
        result: A finished run of a scenario with ``guidance.planner``.

    Returns:
        The figure.
    """
    scenario = result.scenario
    guidance = leader_guidance(scenario)
    figure = Figure(figsize=(7.5, 6.5), layout="constrained")
    axes = figure.add_subplot()
    draw_obstacles(axes, result)
    if guidance is not None:
        start = np.array(guidance.start)
        plan = first_plan(guidance.problem(start, np.asarray(scenario.goal, float), 0.0))
        narrow, wide = guidance.params.clearances[-1], guidance.params.clearances[0]
        points = plan.waypoints
        axes.plot(*points.T, color="black", linewidth=0.4 + 72 * narrow / 4, alpha=0.08)
        for k in range(len(points) - 1):
            style = "-" if plan.clearance[k] >= wide else "--"
            axes.plot(*points[k : k + 2].T, style, color="black", linewidth=1.2)
        axes.plot([], [], "-", color="black", label="planned path (formation fits)")
        axes.plot([], [], "--", color="black", label="planned path (a hull fits)")
    colors = _colors(result)
    positions = result.positions
    for i in range(len(result.names)):
        axes.plot(
            positions[:, i, 0],
            positions[:, i, 1],
            color=colors[i],
            linewidth=1.8 if i == result.leader else 1.0,
            alpha=0.8,
            label=legend_label(result, i),
        )
    offsets = None
    if result.guidance is not None and len(result.guidance) > 3:
        offsets = result.guidance[3:].T.reshape(len(result.t), -1, 2)
    for step in np.linspace(0, len(result.t) - 1, SNAPSHOTS).astype(int):
        leader = positions[step, result.leader]
        axes.plot(*positions[step].T, "k.", markersize=3)
        if offsets is not None:
            for slot in leader + offsets[step]:
                axes.add_patch(Circle(slot, 0.25, fill=False, color="tab:gray", linewidth=0.6))
    followers_legend_entry(axes, result)
    arrived = "arrived" if result.metrics.fleet_arrived else "did not arrive"
    _plane_axes(axes, f"{scenario.name or 'run'}: {scenario.guidance.planner} guidance, {arrived}")
    axes.legend(loc="upper left", fontsize="x-small")
    return figure
