"""Figures: every file is written and what is plotted is exactly the run's data."""

import numpy as np
import pytest

from usv_drake.analysis import plots
from usv_drake.analysis.measures import formation_errors
from usv_drake.outputs import figures
from usv_drake.palette import LEADER_COLOR, vessel_colors


def lines_by_gid(figure) -> dict:
    return {
        line.get_gid(): line
        for axes in figure.axes
        for line in axes.get_lines()
        if line.get_gid() is not None
    }


def patches_by_gid(figure) -> dict:
    return {
        patch.get_gid(): patch
        for axes in figure.axes
        for patch in axes.patches
        if patch.get_gid() is not None
    }


def test_every_figure_is_written_as_png_and_svg(tmp_path, reference_result):
    written = figures.write_figures(reference_result, tmp_path)
    assert [p.name for p in written] == [
        f"{name}.{ext}" for name in plots.FIGURES for ext in ("png", "svg")
    ]
    for path in written:
        data = path.read_bytes()
        assert len(data) > 10_000, path
        if path.suffix == ".png":
            assert data.startswith(b"\x89PNG\r\n\x1a\n")
        else:
            assert data.lstrip().startswith(b"<?xml") and b"</svg>" in data[-100:]
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary file left behind


def test_trajectories_plot_every_state_with_start_and_end(reference_result):
    figure = plots.figure_trajectories(reference_result)
    lines = lines_by_gid(figure)
    positions = reference_result.states[:, :, :2]
    colors = vessel_colors(len(reference_result.names), reference_result.leader)
    for i, name in enumerate(reference_result.names):
        line = lines[f"trajectory:{name}"]
        np.testing.assert_array_equal(line.get_xdata(), positions[:, i, 0])
        np.testing.assert_array_equal(line.get_ydata(), positions[:, i, 1])
        assert line.get_color() == colors[i]
        np.testing.assert_array_equal(lines[f"start:{name}"].get_xydata()[0], positions[0, i])
        np.testing.assert_array_equal(lines[f"end:{name}"].get_xydata()[0], positions[-1, i])
    assert lines["trajectory:usv_6"].get_color() == LEADER_COLOR
    axes = figure.axes[0]
    assert axes.get_xlabel() == "x (m)" and axes.get_ylabel() == "y (m)"
    labels = axes.get_legend_handles_labels()[1]
    assert "usv_6 (leader)" in labels and "obstacle" in labels and "goal" in labels
    obstacles = patches_by_gid(figure)
    for k, row in enumerate(reference_result.obstacles):
        np.testing.assert_array_equal(obstacles[f"obstacle:{k}"].center, row[:2])
        reach = obstacles[f"influence:{k}"]
        np.testing.assert_array_equal(reach.center, row[:2])
        assert reach.radius == row[2] + reference_result.scenario.influence_range


def test_formation_error_panels_are_the_errors_of_each_follower(reference_result):
    figure = plots.figure_formation_error(reference_result)
    lines = lines_by_gid(figure)
    states = reference_result.states
    leader = reference_result.leader
    expected = states[:, leader : leader + 1, :2] + reference_result.offsets - states[:, :, :2]
    np.testing.assert_array_equal(
        expected,
        formation_errors(states[:, :, :2], reference_result.offsets, leader),
    )
    for i, name in enumerate(reference_result.names):
        if i == leader:
            assert f"error_x:{name}" not in lines
            continue
        np.testing.assert_array_equal(lines[f"error_x:{name}"].get_xdata(), reference_result.t)
        np.testing.assert_array_equal(lines[f"error_x:{name}"].get_ydata(), expected[:, i, 0])
        np.testing.assert_array_equal(lines[f"error_y:{name}"].get_ydata(), expected[:, i, 1])
        np.testing.assert_allclose(
            lines[f"error_norm:{name}"].get_ydata(),
            np.hypot(expected[:, i, 0], expected[:, i, 1]),
            rtol=1e-15,
            atol=0,
        )
        # The final error is the one the metrics report.
        assert lines[f"error_norm:{name}"].get_ydata()[-1] == pytest.approx(
            reference_result.metrics["final_formation_error"][name], rel=1e-14
        )
    assert [a.get_ylabel() for a in figure.axes] == ["e_x (m)", "e_y (m)", "‖e‖ (m)"]
    assert figure.axes[-1].get_xlabel() == "time (s)"


def test_arrival_snapshot_shows_the_fleet_at_the_arrival_step(reference_result):
    figure = plots.figure_arrival(reference_result)
    step = reference_result.metrics["arrival_step"]
    assert step == 593
    lines = lines_by_gid(figure)
    patches = patches_by_gid(figure)
    states = reference_result.states[step]
    for i, name in enumerate(reference_result.names):
        np.testing.assert_array_equal(lines[f"at:{name}"].get_xydata()[0], states[i, :2])
        hull = patches[f"hull:{name}"].get_xy()
        # The hull's bow (first corner) points along the heading.
        bow = hull[0] - states[i, :2]
        assert np.arctan2(bow[1], bow[0]) == pytest.approx(states[i, 2], abs=1e-12)
    np.testing.assert_array_equal(
        lines["slots"].get_xydata(), states[reference_result.leader, :2] + reference_result.offsets
    )
    links = sorted(g for g in patches if g.startswith("link:"))
    assert links == sorted(
        f"link:{reference_result.names[j]}_to_{reference_result.names[i]}"
        for j, i in reference_result.scenario.topology.edges()
    )


def test_potential_map_uses_the_laws_and_draws_the_leader_path(reference_result):
    figure = plots.figure_potential(reference_result, resolution=61)
    path = lines_by_gid(figure)["leader_path"]
    leader = reference_result.leader
    np.testing.assert_array_equal(path.get_xdata(), reference_result.states[:, leader, 0])
    np.testing.assert_array_equal(path.get_ydata(), reference_result.states[:, leader, 1])
    # Far from every obstacle the field is the goal's cone K d (ρ - d / 2).
    gains = reference_result.scenario.gains
    far = np.array([-5.0, 14.0])
    rho = np.linalg.norm(far - reference_result.goal)
    expected = gains.goal * gains.saturation_length * (rho - gains.saturation_length / 2)
    assert plots.leader_potential(reference_result, far) == pytest.approx(expected, rel=1e-14)
    # Close to an obstacle the repulsion dominates (β = 10, k = 1, ρ₀ = 1).
    near = reference_result.obstacles[0, :2] + [0.5, 0.0]
    attraction = plots.leader_potential(reference_result, near) - 10 * 0.5 * (1 / 0.5 - 1) ** 2
    rho_near = np.linalg.norm(near - reference_result.goal)
    cone = gains.goal * gains.saturation_length * (rho_near - gains.saturation_length / 2)
    assert attraction == pytest.approx(cone, rel=1e-12)


def test_separation_and_clearance_curves_with_contact_thresholds(reference_result):
    figure = plots.figure_separation(reference_result)
    lines = lines_by_gid(figure)
    separation = lines["min_separation"].get_ydata()
    clearance = lines["min_clearance"].get_ydata()
    np.testing.assert_array_equal(lines["min_separation"].get_xdata(), reference_result.t)
    assert separation.min() == reference_result.metrics["min_separation"]
    assert clearance.min() == reference_result.metrics["min_clearance"]
    # Spot check one step against the states directly.
    p = reference_result.states[300, :, :2]
    gaps = np.linalg.norm(p[:, None] - p[None, :], axis=-1)[np.triu_indices(len(p), 1)]
    assert separation[300] == pytest.approx(gaps.min(), rel=1e-15)
    radius = reference_result.scenario.hull_radius
    thresholds = sorted(
        line.get_ydata()[0]
        for axes in figure.axes
        for line in axes.get_lines()
        if line.get_linestyle() == "--"
    )
    assert thresholds == [radius, 2 * radius]


def test_a_lone_vessel_without_obstacles_still_gets_every_figure(tmp_path):
    import warnings

    from usv_drake import scenario_from_yaml, simulate

    scenario = scenario_from_yaml(
        "name: solo\nvessels: [{name: usv_1}]\nadjacency: [[0]]\ngoal: [3, 3]\nsteps: 30\n"
    )
    result = simulate(scenario, progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "no artists" or "inf" complaints from matplotlib
        written = figures.write_figures(result, tmp_path, formats=("png",))
    assert len(written) == len(plots.FIGURES) and all(p.stat().st_size > 5000 for p in written)
    trajectory = lines_by_gid(plots.figure_trajectories(result))["trajectory:usv_1"]
    np.testing.assert_array_equal(trajectory.get_xdata(), result.states[:, 0, 0])


def test_large_fleets_name_only_the_leader_in_legends():
    from usv_drake import simulate
    from usv_drake.scenario.loading import scenario_from_yaml

    text = (
        "name: grid_20\ngoal: [20.0, 0.0]\nsteps: 5\nstop_at_goal: false\n"
        "generate:\n  formation: {shape: grid, count: 20, spacing: 1.5, start: [0.0, 0.0]}\n"
        "  topology: {kind: star}\n"
    )
    result = simulate(scenario_from_yaml(text))
    for figure in (
        plots.figure_trajectories(result),
        plots.figure_arrival(result),
        plots.figure_formation_error(result),
    ):
        labels = [
            text.get_text()
            for axes in figure.axes
            if axes.get_legend()
            for text in axes.get_legend().get_texts()
        ]
        assert "followers (19)" in labels
        assert not any(label.startswith("usv_2") for label in labels)
    # Every vessel's data is still drawn.
    trajectories = plots.figure_trajectories(result)
    drawn = [
        line
        for line in trajectories.axes[0].lines
        if (line.get_gid() or "").startswith("trajectory:")
    ]
    assert len(drawn) == 20
