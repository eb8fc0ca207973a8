"""The paper's figures and a safety figure, drawn from a :class:`SimulationResult`.

Every figure is a matplotlib ``Figure`` made without pyplot (no global state, no display:
it renders with Agg). Each vessel has one colour everywhere (``usv_drake.palette``), the
leader its own. Artists that carry the result's data have a ``gid`` (``trajectory:usv_3``,
``error_norm:usv_1`` …), so the plotted numbers can be read back and checked.

- Figure 3: the leader's potential field (attraction + β · repulsion) with its path.
- Figure 8: the fleet at arrival (hulls along their headings, links, formation slots).
- Figure 9: the trajectories with start and end markers and the obstacles.
- Figure 10: each follower's formation error ``p_L + δ_i - p_i`` against time: x, y, norm.
- Separation and clearance against time, with the hull-contact thresholds.
"""

from collections.abc import Callable

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Polygon

from usv_drake.analysis.measures import min_clearance, min_separation
from usv_drake.analysis.result import SimulationResult
from usv_drake.model import LAWS, goal_attraction_potential
from usv_drake.palette import EDGE_COLOR, GOAL_COLOR, OBSTACLE_COLOR, vessel_colors
from usv_drake.systems.visualizer import POINT_OBSTACLE_RADIUS, hull_outline


def _colors(result: SimulationResult) -> list[str]:
    return vessel_colors(len(result.names), result.leader)


#: Fleets larger than this name only the leader in legends (a legend of hundreds of vessel
#: names would cover the plot); the followers get one "followers" entry.
LEGEND_MAX_VESSELS = 12


def literal(text: str) -> str:
    """Text a figure shows as written: a ``$`` would start matplotlib's mathtext.

    A scenario's name is the user's text (``x$^$``), never a formula to typeset.
    """
    return text.replace("$", r"\$")


def legend_label(result: SimulationResult, i: int) -> str:
    """Legend label of vessel ``i`` (``_nolegend_`` for followers of large fleets)."""
    if i == result.leader:
        return f"{result.names[i]} (leader)"
    return result.names[i] if _names_in_legend(result) else "_nolegend_"


def _names_in_legend(result: SimulationResult) -> bool:
    return len(result.names) <= LEGEND_MAX_VESSELS


def followers_legend_entry(axes, result: SimulationResult) -> None:
    """For large fleets: one legend entry standing for every follower."""
    if not _names_in_legend(result):
        count = len(result.names) - 1
        axes.plot([], [], "--", color="0.5", label=f"followers ({count})")


def legend_beside(axes, **options) -> None:
    """The axes' legend outside them, to their right, where it covers no data."""
    axes.legend(
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        borderaxespad=0.0,
        fontsize="small",
        **options,
    )


def draw_obstacles(
    axes, result: SimulationResult, label: bool = True, step: int | None = None
) -> None:
    """Obstacles as discs of their radius (point obstacles as small dots), and the goal.

    A moving obstacle is drawn where it is at ``step`` (default: the last), with its track
    over the run dashed and a faint disc where it started.
    """
    rows = result.obstacles
    if result.moving_obstacles:
        over_time = result.obstacles_over_time
        rows = over_time[len(result.t) - 1 if step is None else step]
        moving = result.scenario.obstacle_tracks.moving
        for n, k in enumerate(np.flatnonzero(moving)):
            track = over_time[:, k, :2]
            axes.plot(
                track[:, 0],
                track[:, 1],
                linestyle="--",
                linewidth=1.0,
                color=OBSTACLE_COLOR,
                zorder=2,
                label="moving obstacle's track" if label and n == 0 else None,
                gid=f"obstacle_track:{k}",
            )
            axes.add_patch(
                Circle(
                    track[0],
                    max(float(rows[k, 2]), POINT_OBSTACLE_RADIUS),
                    color=OBSTACLE_COLOR,
                    alpha=0.25,
                    zorder=2,
                    gid=f"obstacle_start:{k}",
                )
            )
    for k, (x, y, radius) in enumerate(rows):
        disc = Circle(
            (x, y),
            radius if radius > 0 else POINT_OBSTACLE_RADIUS,
            color=OBSTACLE_COLOR,
            zorder=3,
            label="obstacle" if label and k == 0 else None,
            gid=f"obstacle:{k}",
        )
        axes.add_patch(disc)
        # Where its repulsion acts (ρ₀ beyond the surface).
        reach = Circle(
            (x, y),
            radius + result.scenario.influence_range,
            fill=False,
            linestyle=":",
            linewidth=0.8,
            color=OBSTACLE_COLOR,
            zorder=2,
            label="repulsion range" if label and k == 0 else None,
            gid=f"influence:{k}",
        )
        axes.add_patch(reach)
    tolerance = result.scenario.goal_tolerance
    axes.add_patch(
        Circle(result.goal, tolerance, color=GOAL_COLOR, alpha=0.25, zorder=1, gid="goal_area")
    )
    axes.plot(
        *result.goal,
        marker="*",
        markersize=14,
        color=GOAL_COLOR,
        linestyle="none",
        label="goal" if label else None,
        zorder=4,
        gid="goal",
    )


def _plane_axes(axes, title: str, adjustable: str = "datalim") -> None:
    axes.set_aspect("equal", adjustable=adjustable)
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(title)
    axes.grid(True, alpha=0.3)


def _arrival_step(result: SimulationResult) -> int:
    step = result.metrics.arrival_step
    return len(result.t) - 1 if step is None else int(step)


def figure_trajectories(result: SimulationResult) -> Figure:
    """Figure 9: every vessel's path, start (circle) and end (square), obstacles and goal.

    Args:
        result: A finished run.

    Returns:
        The figure.
    """
    figure = Figure(figsize=(9.0, 6.5), layout="constrained")
    axes = figure.add_subplot()
    colors = _colors(result)
    positions = result.positions
    for i in range(len(result.names)):
        name = result.names[i]
        axes.plot(
            positions[:, i, 0],
            positions[:, i, 1],
            color=colors[i],
            linewidth=2.2 if i == result.leader else 1.4,
            label=legend_label(result, i),
            gid=f"trajectory:{name}",
        )
        axes.plot(*positions[0, i], "o", color=colors[i], markersize=7, gid=f"start:{name}")
        axes.plot(*positions[-1, i], "s", color=colors[i], markersize=7, gid=f"end:{name}")
    followers_legend_entry(axes, result)
    draw_obstacles(axes, result)
    axes.plot([], [], "o", color="black", fillstyle="none", label="start")
    axes.plot([], [], "s", color="black", fillstyle="none", label="end")
    name = literal(result.scenario.name or "run")
    _plane_axes(axes, f"{name}: trajectories ({result.t[-1]:.1f} s)")
    legend_beside(axes)
    return figure


def figure_arrival(result: SimulationResult) -> Figure:
    """Figure 8: the fleet when the leader arrives (or at the end of the run).

    Hulls point along their headings; arrows are the communication links (sender to
    receiver); hollow circles are the formation slots ``p_L + δ_i``; faint lines are the
    paths so far.

    Args:
        result: A finished run.

    Returns:
        The figure.
    """
    step = _arrival_step(result)
    figure = Figure(figsize=(9.0, 6.5), layout="constrained")
    axes = figure.add_subplot()
    colors = _colors(result)
    states = result.states[step]
    outline = hull_outline(result.scenario.hull_radius)
    for i in range(len(result.names)):
        name = result.names[i]
        path = result.positions[: step + 1, i]
        axes.plot(path[:, 0], path[:, 1], color=colors[i], alpha=0.35, linewidth=1.0)
        x, y, theta = states[i, :3]
        rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
        corners = outline @ rotation.T + [x, y]
        axes.add_patch(Polygon(corners, closed=True, color=colors[i], zorder=5, gid=f"hull:{name}"))
        axes.plot(x, y, ".", color="white", markersize=2, zorder=6, gid=f"at:{name}")
        axes.plot(
            [],
            [],
            "p",
            color=colors[i],
            markersize=9,
            linestyle="none",
            label=legend_label(result, i),
        )
    slots = states[result.leader, :2] + result.offsets
    axes.plot(
        slots[:, 0],
        slots[:, 1],
        "o",
        markersize=14,
        fillstyle="none",
        color="0.4",
        linestyle="none",
        label="formation slot",
        gid="slots",
    )
    for j, i in result.scenario.topology.edges():
        axes.add_patch(
            FancyArrowPatch(
                states[j, :2],
                states[i, :2],
                arrowstyle="-|>",
                mutation_scale=12,
                color=EDGE_COLOR,
                shrinkA=6,
                shrinkB=6,
                zorder=4,
                gid=f"link:{result.names[j]}_to_{result.names[i]}",
            )
        )
    axes.plot([], [], color=EDGE_COLOR, label="link (sender → receiver)")
    followers_legend_entry(axes, result)
    draw_obstacles(axes, result, step=step)
    when = "arrival" if result.metrics.arrival_step is not None else "end of run"
    _plane_axes(axes, f"Fleet at {when}: step {step}, t = {result.t[step]:.1f} s")
    legend_beside(axes)
    return figure


def figure_formation_error(result: SimulationResult) -> Figure:
    """Figure 10: each follower's formation error against time (x, y and norm).

    Args:
        result: A finished run.

    Returns:
        The figure, three panels sharing the time axis.
    """
    errors = result.formation_errors()
    norms = np.linalg.norm(errors, axis=-1)
    figure = Figure(figsize=(9.5, 7.5), layout="constrained")
    panels = figure.subplots(3, 1, sharex=True)
    colors = _colors(result)
    followers = [i for i in range(len(result.names)) if i != result.leader]
    series = (("x", errors[..., 0]), ("y", errors[..., 1]), ("norm", norms))
    for axes, (component, values) in zip(panels, series, strict=True):
        for i in followers:
            axes.plot(
                result.t,
                values[:, i],
                color=colors[i],
                label=legend_label(result, i),
                gid=f"error_{component}:{result.names[i]}",
            )
        axes.axhline(0.0, color="black", linewidth=0.6)
        axes.grid(True, alpha=0.3)
        unit = "‖e‖ (m)" if component == "norm" else f"e_{component} (m)"
        axes.set_ylabel(unit)
    for step in result.escape_steps:
        for axes in panels:
            axes.axvline(result.t[step], color="0.6", linestyle=":", linewidth=0.8)
    if result.escape_steps:
        panels[0].plot([], [], color="0.6", linestyle=":", label="leader escape")
    panels[0].set_title("Formation error e = p_L + δ_i − p_i of each follower")
    panels[-1].set_xlabel("time (s)")
    if followers:
        followers_legend_entry(panels[0], result)
        # Beside the panels, not over them: a large error (an Otter follower's 27 m
        # peak) would run under a legend drawn inside.
        legend_beside(panels[0])
    else:
        panels[0].text(0.5, 0.5, "no followers", transform=panels[0].transAxes, ha="center")
    return figure


def leader_potential(result: SimulationResult, points: np.ndarray) -> np.ndarray:
    """The leader's potential ``U_att + β · U_rep`` at ``points`` (shape ``(..., 2)``).

    It is the potential whose negative gradient is the leader's command before saturation
    and limits, from the same ``laws`` functions the controllers use.

    Args:
        result: A finished run (for its scenario).
        points: Positions, shape ``(..., 2)``.

    Returns:
        The potential, shape ``(...)``.
    """
    scenario = result.scenario
    gains = scenario.gains
    attraction = goal_attraction_potential(points, result.goal, gains.goal, gains.saturation_length)
    if len(result.obstacles) == 0:
        return attraction
    law = LAWS[scenario.avoidance.law]
    repulsion = law.potential(points, result.obstacles, result.goal, scenario.repulsion_params)
    return attraction + gains.repulsion * repulsion


#: Grid point × obstacle pairs evaluated at once by the potential figure.
_POTENTIAL_CHUNK = 2_000_000


def figure_potential(result: SimulationResult, resolution: int = 241) -> Figure:
    """Figure 3: the leader's potential field as a contour map, with the leader's path.

    The repulsion grows without bound at an obstacle; the colour scale is capped at the
    field's 97th percentile over the map, so the shape of the rest stays visible.

    Args:
        result: A finished run.
        resolution: Grid points along each axis.

    Returns:
        The figure.
    """
    positions = result.positions
    extent = np.vstack(
        [positions.reshape(-1, 2), result.goal[None, :]]
        + ([result.obstacles[:, :2]] if len(result.obstacles) else [])
    )
    low, high = extent.min(axis=0) - 1.5, extent.max(axis=0) + 1.5
    xs = np.linspace(low[0], high[0], resolution)
    ys = np.linspace(low[1], high[1], resolution)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1)
    # The repulsion relates every grid point to every obstacle: rows of the grid at a time
    # keep that table near _POTENTIAL_CHUNK entries, whatever the obstacle count.
    rows = max(1, _POTENTIAL_CHUNK // (resolution * max(len(result.obstacles), 1)))
    field = np.concatenate(
        [
            leader_potential(result, grid[start : start + rows])
            for start in range(0, resolution, rows)
        ]
    )
    cap = float(np.percentile(field, 97))
    figure = Figure(figsize=(7.5, 6.5), layout="constrained")
    axes = figure.add_subplot()
    filled = axes.contourf(xs, ys, np.minimum(field, cap), levels=30, cmap="viridis")
    axes.contour(xs, ys, np.minimum(field, cap), levels=15, colors="white", linewidths=0.4)
    colorbar = figure.colorbar(filled, ax=axes)
    colorbar.set_label(f"U = U_att + β·U_rep (m²/s, capped at {cap:.3g})")
    leader = result.leader
    axes.plot(
        positions[:, leader, 0],
        positions[:, leader, 1],
        color=_colors(result)[leader],
        linewidth=2.0,
        label=f"{result.names[leader]} (leader) path",
        gid="leader_path",
    )
    draw_obstacles(axes, result)
    axes.set_xlim(low[0], high[0])
    axes.set_ylim(low[1], high[1])
    law = result.scenario.avoidance.law
    _plane_axes(axes, f"Leader's potential field ({law} repulsion) and path", "box")
    # Below the map (the colour bar takes its right side), where it covers no data.
    figure.legend(
        *axes.get_legend_handles_labels(), loc="outside lower center", fontsize="small", ncols=3
    )
    return figure


def figure_separation(result: SimulationResult) -> Figure:
    """Smallest vessel-to-vessel separation and vessel-to-obstacle clearance against time.

    Two hulls of radius ``r`` touch when their centres are ``2 r`` apart; a hull touches an
    obstacle when its centre is ``r`` from the obstacle's surface. Both lines are drawn.

    Args:
        result: A finished run.

    Returns:
        The figure, two panels sharing the time axis.
    """
    radius = result.scenario.hull_radius
    separation = min_separation(result.positions)
    clearance = min_clearance(result.positions, result.obstacles_over_time)
    figure = Figure(figsize=(9.5, 5.5), layout="constrained")
    top, bottom = figure.subplots(2, 1, sharex=True)
    if len(result.names) > 1:
        top.plot(result.t, separation, color="black", label="min separation", gid="min_separation")
    else:
        top.text(0.5, 0.5, "one vessel", transform=top.transAxes, ha="center")
    top.axhline(
        2 * radius, color="red", linestyle="--", label=f"hulls touch (2r = {2 * radius:g} m)"
    )
    top.set_ylabel("centre distance (m)")
    top.set_title("Closest pair of vessels and closest vessel to an obstacle")
    if len(result.obstacles):
        bottom.plot(result.t, clearance, color="black", label="min clearance", gid="min_clearance")
    else:
        bottom.text(0.5, 0.5, "no obstacles", transform=bottom.transAxes, ha="center")
    bottom.axhline(radius, color="red", linestyle="--", label=f"hull touches (r = {radius:g} m)")
    bottom.set_ylabel("centre to surface (m)")
    bottom.set_xlabel("time (s)")
    for axes in (top, bottom):
        axes.set_ylim(bottom=0.0)
        axes.grid(True, alpha=0.3)
        if axes.get_legend_handles_labels()[0]:
            legend_beside(axes)
    return figure


#: Every figure, by the file name it is written under.
FIGURES: dict[str, Callable[[SimulationResult], Figure]] = {
    "fig3_potential": figure_potential,
    "fig8_arrival": figure_arrival,
    "fig9_trajectories": figure_trajectories,
    "fig10_formation_error": figure_formation_error,
    "separation_clearance": figure_separation,
}
