"""Figures that read on their own: legends beside the data, labelled axes, one colour a vessel."""

import matplotlib.pyplot as plt
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex

from usv_drake.analysis.plots import FIGURES
from usv_drake.palette import LEADER_COLOR, vessel_colors
from usv_drake.studies.compare import Variant, trajectories_figure
from usv_drake.studies.plant_comparison import PlantRun, comparison_figure


def drawn(figure):
    if figure.canvas is None or not hasattr(figure.canvas, "get_renderer"):
        FigureCanvasAgg(figure)
    figure.canvas.draw()
    return figure.canvas.get_renderer()


def legends(figure):
    found = list(figure.legends)
    found += [a.get_legend() for a in figure.get_axes() if a.get_legend() is not None]
    return found


def assert_legends_cover_no_axes(figure):
    renderer = drawn(figure)
    boxes = legends(figure)
    assert boxes, "the figure has no legend"
    for legend in boxes:
        outline = legend.get_window_extent(renderer)
        for axes in figure.get_axes():
            if not axes.get_visible():
                continue
            area = axes.get_window_extent(renderer)
            overlap = outline.intersection(outline, area)
            assert overlap is None or overlap.width * overlap.height < 1.0, (
                f"a legend covers the axes {axes.get_ylabel() or axes.get_title()!r}"
            )


def assert_axes_labelled(figure):
    for axes in figure.get_axes():
        if not axes.get_visible() or axes.get_label() == "<colorbar>":
            continue
        assert axes.get_ylabel(), f"no y label: {axes.get_title()!r}"
        shares = axes.get_shared_x_axes().get_siblings(axes)
        assert any(a.get_xlabel() for a in shares), f"no x label: {axes.get_title()!r}"


@pytest.mark.parametrize("name", list(FIGURES))
def test_every_run_figure_keeps_its_legend_off_the_data_and_labels_its_axes(name, reference_result):
    figure = FIGURES[name](reference_result)
    assert_legends_cover_no_axes(figure)
    assert_axes_labelled(figure)


def test_the_compare_figure_labels_its_axes_and_keeps_its_legend_off_the_panels(
    reference_result,
):
    chosen = [Variant("traditional", "random_kick"), Variant("improved", "tangent")]
    figure = trajectories_figure(chosen, [reference_result, reference_result])
    try:
        panels = [a for a in figure.get_axes() if a.get_visible()]
        assert len(panels) == 2
        for axes in panels:
            assert axes.get_xlabel() == "x (m)" and axes.get_ylabel() == "y (m)"
        assert_legends_cover_no_axes(figure)
    finally:
        plt.close(figure)


def test_compare_plants_colours_each_vessel_as_everywhere_the_leader_red_and_named(
    reference_result,
):
    run = PlantRun("kinematic", reference_result, 0.0, "calm")
    figure = comparison_figure([run, run])
    colors = vessel_colors(len(reference_result.names), reference_result.leader)
    for axes in figure.get_axes()[:1]:
        lines = {line.get_gid(): line for line in axes.get_lines() if line.get_gid()}
        for i, name in enumerate(reference_result.names):
            line = lines[f"trajectory:{name}"]
            assert to_hex(line.get_color()) == colors[i]
        leader = lines["trajectory:usv_6"]
        assert to_hex(leader.get_color()) == LEADER_COLOR and leader.get_label() == "usv_6 (leader)"
    errors = figure.get_axes()[2]  # the first plant's formation errors
    for line in errors.get_lines():
        if line.get_gid():
            name = line.get_gid().split(":")[1]
            assert to_hex(line.get_color()) == colors[reference_result.names.index(name)]
    assert_legends_cover_no_axes(figure)
    assert_axes_labelled(figure)
