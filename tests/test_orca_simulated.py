"""ORCA through ``simulate``: ``avoidance.law: orca`` behind a registered controller pair.

Each vessel of these scenes heads straight for its own slot at the goal, ``g + δ_i``,
which is ORCA's preferred velocity; the ORCA stage the law asks for turns it into the
velocity each vessel sails. The known behaviours of ORCA must hold end to end: two vessels
swapping places symmetrically, and an antipodal circle of eight, all arrive without contact.
"""

import numpy as np
import pytest
from pydrake.systems.framework import LeafSystem

from usv_drake import CONTROLLERS, ControllerPair, build_fleet, simulate
from usv_drake.scenario.loading import scenario_from_yaml
from usv_drake.systems.ports import input_view

V_MAX, DT = 0.5, 0.1


class Homing(LeafSystem):
    """Sails toward ``target`` at full speed, slowing to arrive exactly."""

    def __init__(self, target):
        super().__init__()
        self._target = np.asarray(target, float)
        self.state_port = self.DeclareVectorInputPort("state", 5)
        self.DeclareVectorOutputPort("velocity_command", 2, self._command)

    def _command(self, context, output):
        heading = self._target - input_view(self.state_port, context)[:2]
        distance = float(np.hypot(*heading))
        speed = min(V_MAX, distance / DT)
        output.set_value(heading / max(distance, 1e-12) * speed)


def _target(scenario, index):
    return np.asarray(scenario.goal, float) + scenario.offsets[index]


@pytest.fixture
def homing():
    pair = ControllerPair(
        name="homing",
        leader=lambda scenario, index, size: Homing(_target(scenario, index)),
        follower=lambda scenario, index, size: Homing(_target(scenario, index)),
    )
    yield CONTROLLERS.register(pair)
    CONTROLLERS.unregister(pair.name)


def scene(starts, goals, extra=""):
    """A scenario whose vessel ``i`` starts at ``starts[i]`` and sails to ``goals[i]``."""
    starts, goals = np.asarray(starts, float).tolist(), np.asarray(goals, float).tolist()
    goal = goals[0]
    vessels = "\n".join(
        f"  - {{pose: [{s[0]!r}, {s[1]!r}, 0.0], offset: [{g[0] - goal[0]!r}, {g[1] - goal[1]!r}]}}"
        for s, g in zip(starts, goals, strict=True)
    )
    size = len(starts)
    rows = [[0.0] * size for _ in range(size)]
    for i in range(1, size):
        rows[i][0] = 1.0
    text = (
        f"name: orca_scene\nvessels:\n{vessels}\nadjacency: {rows}\n"
        f"goal: [{goal[0]!r}, {goal[1]!r}]\ngoal_tolerance: 0.05\nsteps: 1500\n"
        "controller: homing\nfleet_mode: per_vessel\nescape: {strategy: none}\n"
        "avoidance: {law: orca}\n" + extra
    )
    return scenario_from_yaml(text, source="orca_scene.yaml")


def test_the_law_adds_an_orca_stage_per_vessel_and_keeps_the_margin_in_a_swap(homing):
    starts = np.array([[-3.0, 0.0], [3.0, 0.0]])
    scenario = scene(starts, starts[::-1])
    fleet = build_fleet(scenario)
    assert {"orca_1", "orca_2", "orca_events", "orca_events_log"} <= set(fleet.systems)
    result = simulate(scenario, fleet=fleet, until_fleet_arrives=True)
    metrics = result.metrics
    assert metrics.fleet_arrived and metrics.collisions == 0
    assert metrics.fleet_arrival_time < 20.0  # 12 s for 6 m at full speed, plus the detour
    # ORCA's discs are hull + margin/2: the hulls stay the margin (0.1 m) apart.
    assert metrics.min_separation >= 2 * 0.25 + 0.1 - 1e-6
    positions = result.positions
    # Symmetric in the point reflection through the origin at every step, and both passed
    # port to port (each altered course to starboard).
    np.testing.assert_allclose(positions[:, 0], -positions[:, 1], atol=1e-9)
    assert positions[:, 0, 1].min() < -0.2 and positions[:, 0, 1].max() < 1e-9
    assert metrics.filter_events == {"orca": []}


@pytest.mark.slow
def test_an_antipodal_circle_of_eight_all_arrive_without_contact(homing):
    angle = 2 * np.pi * np.arange(8) / 8
    starts = 4.0 * np.column_stack([np.cos(angle), np.sin(angle)])
    scenario = scene(starts, -starts)
    result = simulate(scenario, until_fleet_arrives=True)
    metrics = result.metrics
    assert metrics.fleet_arrived and metrics.collisions == 0
    assert metrics.min_separation >= 2 * 0.25  # no contact (ORCA's margin is not promised)
    np.testing.assert_allclose(result.positions[-1], -starts, atol=0.05)


@pytest.mark.slow
def test_orca_per_vessel_and_vectorised_sail_the_same_paths():
    text = "\n".join(
        [
            "name: orca_paper",
            "vessels:",
            *[
                f"  - {{pose: [{x}, {y}, 0.0], offset: [{-x}, {-y}]}}"
                for x, y in [(0, 0), (-1, 1), (-1, -1), (-2, 2), (-2, -2), (-2, 0)]
            ],
            "adjacency: [[0,0,0,0,0,0],[1,0,0,0,0,0],[1,0,0,0,0,0],[0,1,0,0,0,0],"
            "[0,0,1,0,0,0],[1,0,0,0,0,0]]",
            "goal: [12, 0]",
            "obstacles: [{position: [6, 0.3], radius: 0.6}, {position: [8, -1.5], radius: 0.4}]",
            "escape: {strategy: none}",
            "avoidance: {law: orca}",
            "steps: 300",
        ]
    )
    runs = {}
    for mode in ("per_vessel", "vectorized"):
        scenario = scenario_from_yaml(text + f"\nfleet_mode: {mode}\n", source="o.yaml")
        runs[mode] = simulate(scenario)
    assert "fleet_orca" in build_fleet(scenario).systems
    # The two fleets' formation laws agree to rounding, and ORCA keeps it so.
    np.testing.assert_allclose(runs["per_vessel"].states, runs["vectorized"].states, atol=1e-9)
    assert runs["vectorized"].metrics.collisions == 0


def test_orca_refuses_another_vessel_model():
    text = (
        "vessels: [{pose: [0, 0, 0]}]\nadjacency: [[0]]\ngoal: [5, 0]\n"
        "avoidance: {law: orca}\nplant: otter\n"
    )
    with pytest.raises(Exception, match="orca needs plant: kinematic"):
        scenario_from_yaml(text, source="o.yaml")
