"""Systems a user adds beside the fleet: read back after the run, drawn outside its boxes."""

import re

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from usv_drake import add_fleet, simulate
from usv_drake.outputs.graphs import diagram_dot, write_diagram


@pytest.fixture(scope="module")
def user_diagram(reference_scenario):
    builder = DiagramBuilder()
    fleet = add_fleet(builder, reference_scenario)
    command = fleet.systems["follower_1"].GetOutputPort("velocity_command")
    command_log = LogVectorOutput(command, builder, publish_period=0.1)
    command_log.set_name("usv_1_command_log")  # named like a vessel's system, but mine
    state_log = LogVectorOutput(fleet.fleet_state_port, builder, publish_period=0.1)
    state_log.set_name("my_state_log")
    return fleet, builder.Build(), command_log, state_log


def test_find_log_reads_a_users_logger_from_the_returned_context(reference_scenario, user_diagram):
    fleet, diagram, command_log, state_log = user_diagram
    result = simulate(
        reference_scenario,
        fleet=fleet,
        diagram=diagram,
        steps=30,
        stop_at_goal=False,
        progress=False,
        return_context=True,
    )
    assert result.diagram is diagram and result.context is not None
    states = state_log.FindLog(result.context)
    assert states.num_samples() == 31
    np.testing.assert_array_equal(states.data().T.reshape(31, 6, 5), result.states)
    commands = command_log.FindLog(result.context).data()
    assert commands.shape == (2, 31)
    # The command at step k moved the vessel from its state after k steps (|v| ≤ 0.5).
    assert np.all(np.abs(commands) <= 0.5 + 1e-12) and np.any(commands != 0.0)


def test_without_return_context_a_result_holds_no_drake_objects(reference_scenario):
    result = simulate(reference_scenario, steps=2, progress=False)
    assert result.context is None and result.simulator is None and result.diagram is None


def _cluster(dot: str, label: str) -> str:
    """The text of the cluster with this label, up to its closing brace."""
    start = dot.index(f'label="{label}"')
    return dot[start : dot.index("\n}", start)]


@pytest.mark.parametrize("own", [False, True])
def test_the_grouped_graph_files_only_the_fleets_systems_under_a_vessel(user_diagram, own):
    fleet, diagram, _, _ = user_diagram
    dot = diagram_dot(diagram, own=fleet.systems if own else None)
    vessel = _cluster(dot, "vessel usv_1")
    assert "name=usv_1\n" in vessel and "name=follower_1\n" in vessel
    assert "name=sensor_1\n" in vessel
    assert "usv_1_command_log" not in vessel
    assert "vessel usv_1_command_log" not in dot
    assert len(re.findall(r"name=usv_1_command_log\n", dot)) == 1  # still drawn, loose


def test_write_diagram_takes_the_fleets_systems(user_diagram, tmp_path):
    fleet, diagram, _, _ = user_diagram
    write_diagram(diagram, tmp_path / "mine.dot", own=fleet.systems)
    assert "vessel usv_1_command_log" not in (tmp_path / "mine.dot").read_text()
