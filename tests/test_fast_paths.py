"""The per-vessel diagram's fast paths give exactly the results of the plain ones.

The C++ link of unlimited range delivers bit-for-bit the messages of the Python link, the
controllers' float paths command bit-for-bit what their array paths do, the sensor's float
loop reports what its array path does, and the leader decides once per step (its command
and its escape update share one cached decision).
"""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import AffineSystem

import usv_drake.wiring.per_vessel
from usv_drake import build_fleet, scenario_from_yaml, simulate
from usv_drake.systems import FollowerController, LeaderController, ObstacleSensor
from usv_drake.systems.comm_link import (
    CPP_LINK_MAX_DELAY,
    CommLink,
    UnlimitedRangeLink,
    make_comm_link,
)


def _python_links(monkeypatch) -> None:
    """Makes build_fleet use the Python CommLink for every link."""
    monkeypatch.setattr(
        usv_drake.wiring.per_vessel,
        "make_comm_link",
        lambda sender, receiver, delay, dt, range=None: CommLink(  # noqa: A006
            sender, receiver, delay, dt, range
        ),
    )


def _messages(link, inputs: np.ndarray, time_step: float) -> np.ndarray:
    """The link's message at t = 0, Δt, … while its sender's state follows ``inputs``."""
    simulator = Simulator(link)
    context = simulator.get_mutable_context()
    if link.receiver_port is not None:
        link.receiver_port.FixValue(context, np.zeros(5))
    simulator.Initialize()
    out = [link.message_port.Eval(context).copy()]
    for k, state in enumerate(inputs):
        link.sender_port.FixValue(context, state)
        simulator.AdvanceTo((k + 1) * time_step)
        out.append(link.message_port.Eval(context).copy())
    return np.array(out)


@pytest.mark.parametrize("delay_steps", [1, 3])
def test_the_cpp_link_delivers_exactly_the_python_links_messages(delay_steps):
    rng = np.random.default_rng(4)
    inputs = rng.normal(scale=50.0, size=(12, 5))
    inputs[3] = [1e-300, -1e300, np.pi, -0.0, 0.0]  # extremes; velocities may be ±0
    initial = np.array([-2.5, 3.25, 0.5, 0.0, 0.0])
    python = _messages(CommLink(initial, np.zeros(5), delay_steps, 0.1), inputs, 0.1)
    cpp = _messages(UnlimitedRangeLink(initial, delay_steps, 0.1), inputs, 0.1)
    np.testing.assert_array_equal(cpp, python)
    np.testing.assert_array_equal(np.signbit(cpp[:, :2]), np.signbit(python[:, :2]))
    # Before the first sample arrives the link delivers the initial state.
    np.testing.assert_array_equal(cpp[:delay_steps], np.tile([*initial, 1.0], (delay_steps, 1)))
    np.testing.assert_array_equal(cpp[delay_steps], [*inputs[0], 1.0])


def test_the_cpp_link_is_used_only_where_it_is_exact():
    start = [1.0, 2.0, 0.0, 0.0, 0.0]
    assert isinstance(make_comm_link(start, start, 1, 0.1), UnlimitedRangeLink)
    assert isinstance(make_comm_link(start, start, 1, 0.1, range=5.0), CommLink)
    # A sender starting on -0.0 keeps it while still; the delay line would deliver +0.0.
    assert isinstance(make_comm_link([-0.0, 2.0, 0.0, 0.0, 0.0], start, 1, 0.1), CommLink)
    assert isinstance(
        make_comm_link([0.0, 2.0, -0.0, -0.0, 0.0], start, 1, 0.1), UnlimitedRangeLink
    )
    # Its matrices grow as the square of the delay: long delays take the Python link.
    assert isinstance(make_comm_link(start, start, CPP_LINK_MAX_DELAY, 0.1), UnlimitedRangeLink)
    assert isinstance(make_comm_link(start, start, CPP_LINK_MAX_DELAY + 1, 0.1), CommLink)


def test_the_cpp_link_is_one_leaf_system_without_feedthrough(reference_scenario):
    fleet = build_fleet(reference_scenario)
    assert all(isinstance(link, UnlimitedRangeLink) for link in fleet.links.values())
    for link in fleet.links.values():
        assert isinstance(link, AffineSystem)
        assert not link.HasAnyDirectFeedthrough()
        assert link.sender_port.size() == 5 and link.message_port.size() == 6


@pytest.mark.parametrize("delay_steps", [1, 3])
def test_fleets_with_cpp_links_sail_exactly_as_with_python_links(
    reference_scenario, monkeypatch, delay_steps
):
    scenario = dataclasses.replace(
        reference_scenario,
        communication=dataclasses.replace(
            reference_scenario.communication, delay_steps=delay_steps
        ),
    )
    fast = simulate(scenario, steps=400, stop_at_goal=False, progress=False)
    _python_links(monkeypatch)
    plain = simulate(scenario, steps=400, stop_at_goal=False, progress=False)
    np.testing.assert_array_equal(fast.states, plain.states)
    assert fast.escape_steps == plain.escape_steps


def test_the_leader_decides_once_per_step(reference_scenario, monkeypatch):
    calls = []
    decide = LeaderController._decide

    def counted(self, context):
        calls.append(context.get_time())
        return decide(self, context)

    monkeypatch.setattr(LeaderController, "_decide", counted)
    result = simulate(reference_scenario, steps=200, stop_at_goal=False, progress=False)
    # One decision per control step (the escape fired while computing steps 171 and 196,
    # and its counter still advanced twice).
    assert len(calls) == 200 and len(set(calls)) == 200
    assert result.escape_steps == [171, 196]


#: Followers listening to three vessels each, over links that lose messages beyond 3 m,
#: through obstacles and each other: every case of the followers' float path.
_CROWDED = """
name: crowded
goal: [40.0, 0.0]
generate:
  formation: {shape: wedge, count: 12, spacing: 1.5, start: [0.0, 0.0]}
  topology: {kind: knn, neighbours: 3}
  obstacles: {density: 0.04, region: [4.0, -8.0, 30.0, 8.0], radius: [0.1, 0.5], seed: 3}
sensing: {detection_range: 1.2, leader_sees_vessels: true}
communication: {delay_steps: 1, range: 3.0}
fleet_mode: per_vessel
steps: 300
stop_at_goal: false
"""


def _array_paths(monkeypatch) -> None:
    """Makes the controllers compute every command with their array paths."""
    monkeypatch.setattr(
        FollowerController,
        "_calc_float_command",
        lambda self, context, output: output.set_value(self._plain_command(context)[0]),
    )
    monkeypatch.setattr(LeaderController, "_plain_decision", lambda self, context: None)


@pytest.mark.slow
@pytest.mark.parametrize("law", ["traditional", "improved", "sensor_weighted"])
def test_the_float_paths_command_exactly_what_the_array_paths_do(monkeypatch, law):
    scenario = scenario_from_yaml(
        _CROWDED + f"avoidance: {{law: {law}}}\nescape: {{strategy: random_kick}}\n",
        source="crowded",
    )
    calls = {"several": 0, "lost": 0, "in range": 0}
    several = FollowerController._several_neighbours_term
    push = FollowerController._float_push

    def counted_several(self, context, position):
        calls["several"] += 1
        flags = [port.EvalBasicVector(context)[5] for port in self.neighbour_ports]
        calls["lost"] += any(flag < 0.5 for flag in flags)
        return several(self, context, position)

    def counted_push(self, position, reading, beta):
        calls["in range"] += 1
        return push(self, position, reading, beta)

    monkeypatch.setattr(FollowerController, "_several_neighbours_term", counted_several)
    monkeypatch.setattr(FollowerController, "_float_push", counted_push)
    fast = simulate(scenario, progress=False)
    assert min(calls.values()) > 20, calls  # each case happened, many times
    _array_paths(monkeypatch)
    plain = simulate(scenario, progress=False)
    np.testing.assert_array_equal(fast.states, plain.states)
    np.testing.assert_array_equal(np.signbit(fast.states), np.signbit(plain.states))
    assert fast.escape_steps == plain.escape_steps


def _reading(sensor, path, state, fleet) -> np.ndarray:
    """The sensor's output computed by ``path`` (its float loop or its array path)."""
    context = sensor.CreateDefaultContext()
    sensor.state_port.FixValue(context, state)
    if sensor.fleet_state_port is not None:
        sensor.fleet_state_port.FixValue(context, fleet)
    output = sensor.obstacles_port.Allocate().get_mutable_value()
    path(context, output)
    return output.get_value().copy()


def _on_the_edge(centre: np.ndarray, reach: float, angle: float, ulps: int) -> np.ndarray:
    """A point ``ulps`` float steps beyond (or within) ``reach`` of ``centre``."""
    distance = reach
    for _ in range(abs(ulps)):
        distance = np.nextafter(distance, np.inf if ulps > 0 else 0.0)
    return centre + distance * np.array([np.cos(angle), np.sin(angle)])


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    detection_range=st.floats(0.1, 5.0),
    sees_vessels=st.booleans(),
    ulps=st.integers(-3, 3),
)
def test_the_sensors_float_loop_reports_what_its_array_path_does(
    seed, detection_range, sees_vessels, ulps
):
    rng = np.random.default_rng(seed)
    own = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5)])
    obstacles = np.column_stack(
        [
            own + rng.uniform(-2 * detection_range, 2 * detection_range, (6, 2)),
            rng.choice([0.0, 0.3, 1.0], 6),
        ]
    )
    fleet = rng.uniform(-5, 5, (5, 5))
    # Candidates exactly on, and a few float steps either side of, the edge of the range
    # (surface distance = range), where the two paths' bounds and hypot must agree.
    for row in range(3):
        angle = rng.uniform(0, 2 * np.pi)
        obstacles[row, :2] = _on_the_edge(own, detection_range + obstacles[row, 2], angle, ulps)
    fleet[1, :2] = _on_the_edge(own, detection_range, rng.uniform(0, 2 * np.pi), ulps)
    fleet[2, :2] = own + [detection_range, 0.0]
    fleet[0, :2] = own
    state = [*own, 0.0, 0.0, 0.0]
    fleet[3] = state
    sensor = ObstacleSensor(obstacles, detection_range, 3, 5, sees_vessels)
    flat_fleet = fleet.ravel()
    loop = _reading(sensor, sensor._calc_one_by_one, state, flat_fleet)
    array = _reading(sensor, sensor._calc_obstacles, state, flat_fleet)
    np.testing.assert_array_equal(loop, array)
    assert np.array_equal(np.signbit(loop), np.signbit(array))
