"""Moving obstacles in runs: sensors, laws, metrics, figures and the visualiser see them move."""

import copy
import dataclasses

import numpy as np
import pytest

from tests.test_visual_system import RecordingMeshcat, publish
from usv_drake import simulate
from usv_drake.analysis.measures import collision_count, min_clearance
from usv_drake.analysis.plots import figure_arrival, figure_separation, figure_trajectories
from usv_drake.model.cbf import max_rate
from usv_drake.model.moving_obstacles import (
    make_tracks,
    obstacle_positions,
    obstacle_rows_at,
    step_velocities,
)
from usv_drake.model.neighbours import NeighbourSearch
from usv_drake.model.orca import disc_polygons
from usv_drake.scenario.loading import scenario_from_yaml
from usv_drake.scenario.schema import ObstacleConfig
from usv_drake.systems import ObstacleSensor
from usv_drake.systems.sensor import unpack_detections
from usv_drake.systems.vectorized_fleet import FleetSensor
from usv_drake.systems.visualizer import ROOT, FleetVisualizer, SceneSpec
from usv_drake.wiring.safety_filters import cbf_params, cbf_rate, orca_parts, scenario_obstacles

# Three vessels sailing east; a vessel-sized obstacle crosses their route from the north,
# timed to meet the leader, and a buoy shuttles on a cyclic waypoint track to the south.
CROSSING = """
name: crossing_test
vessels:
  - {name: lead, pose: [0.0, 0.0, 0.0], offset: [0.0, 0.0]}
  - {name: port, pose: [-1.5, 1.5, 0.0], offset: [-1.5, 1.5]}
  - {name: starboard, pose: [-1.5, -1.5, 0.0], offset: [-1.5, -1.5]}
adjacency: [[0, 0, 0], [1, 0, 0], [1, 0, 0]]
goal: [16.0, 0.0]
obstacles:
  - {position: [6.0, 0.8], radius: 0.4}
  - {position: [8.0, 9.0], radius: 0.25, velocity: [0.0, -0.45]}
  - {position: [4.0, -6.0], radius: 0.3, waypoints: [[10.0, -6.0], [10.0, -3.0]],
     speed: 0.4, cyclic: true}
sensing: {detection_range: 1.5, leader_sees_vessels: true, followers_see_vessels: true}
avoidance: {law: sensor_weighted, gain: 1.0}
escape: {strategy: tangent}
steps: 1200
"""


@pytest.fixture(scope="module")
def scenario():
    return scenario_from_yaml(CROSSING)


@pytest.fixture(scope="module")
def runs(scenario):
    per_vessel = copy.deepcopy(scenario)
    per_vessel.fleet_mode = "per_vessel"
    vectorized = copy.deepcopy(scenario)
    vectorized.fleet_mode = "vectorized"
    frozen = copy.deepcopy(scenario)
    for obstacle in frozen.obstacles:  # the same obstacles where they start, fixed
        obstacle.velocity, obstacle.waypoints, obstacle.speed, obstacle.cyclic = (
            None,
            [],
            None,
            False,
        )
    return [simulate(s, progress=False) for s in (per_vessel, vectorized, frozen)]


def test_the_scenario_describes_the_tracks(scenario):
    tracks = scenario.obstacle_tracks
    assert scenario.has_moving_obstacles
    np.testing.assert_array_equal(tracks.moving, [False, True, True])
    np.testing.assert_allclose(obstacle_positions(tracks, 10.0)[1], [8.0, 4.5], atol=1e-12)
    # 6 m east then 3 m north at 0.4 m/s: after 20 s it is 2 m up the second leg.
    np.testing.assert_allclose(obstacle_positions(tracks, 20.0)[2], [10.0, -4.0], atol=1e-12)


def test_a_sensor_sees_a_moving_obstacle_where_it_is_now(scenario):
    tracks = scenario.obstacle_tracks
    rows = scenario.obstacle_array
    sensor = ObstacleSensor(rows, 1.0, 0, 3, False, tracks)
    context = sensor.CreateDefaultContext()
    sensor.state_port.FixValue(context, [8.0, 0.0, 0.0, 0.0, 0.0])
    context.SetTime(0.0)
    assert len(unpack_detections(sensor.obstacles_port.Eval(context))) == 0
    context.SetTime(20.0)  # the crossing obstacle is at (8, 0): on top of the vessel
    np.testing.assert_allclose(
        unpack_detections(sensor.obstacles_port.Eval(context)), [[8.0, 0.0, 0.25]], atol=1e-12
    )
    # A fixed field's sensor keeps the rows of t = 0 whatever the time.
    fixed = ObstacleSensor(rows, 1.0, 0, 3, False)
    fixed_context = fixed.CreateDefaultContext()
    fixed.state_port.FixValue(fixed_context, [8.0, 0.0, 0.0, 0.0, 0.0])
    fixed_context.SetTime(20.0)
    assert len(unpack_detections(fixed.obstacles_port.Eval(fixed_context))) == 0


def test_the_fleet_sensor_agrees_with_the_per_vessel_sensor(scenario):
    tracks = scenario.obstacle_tracks
    rows = scenario.obstacle_array
    positions = np.array([[8.0, 0.3], [6.0, 1.5], [9.5, -3.5]])
    search = NeighbourSearch(rows, 1.0, np.ones(3, bool), np.ones(3, bool))
    fleet = FleetSensor(search, 3, tracks)
    context = fleet.CreateDefaultContext()
    states = np.zeros((3, 5))
    states[:, :2] = positions
    fleet.fleet_state_port.FixValue(context, states.ravel())
    for time in (0.0, 17.5, 20.0, 31.0):
        context.SetTime(time)
        detections = fleet.detections_port.Eval(context)
        for i in range(3):
            sensor = ObstacleSensor(rows, 1.0, i, 3, True, tracks)
            own = sensor.CreateDefaultContext()
            own.SetTime(time)
            sensor.state_port.FixValue(own, states[i])
            sensor.fleet_state_port.FixValue(own, states.ravel())
            expected = unpack_detections(sensor.obstacles_port.Eval(own))
            count = detections.counts[i]
            np.testing.assert_array_equal(detections.rows[i, :count], expected)
    assert detections.counts.sum() > 0


def test_both_fleet_modes_agree_and_the_laws_react_to_the_motion(runs):
    per_vessel, vectorized, frozen = runs
    assert per_vessel.states.shape == vectorized.states.shape
    np.testing.assert_allclose(per_vessel.states, vectorized.states, rtol=0, atol=1e-9)
    # Frozen where they start, the obstacles are never met on the route: the paths differ.
    common = min(len(per_vessel.t), len(frozen.t))
    assert np.abs(per_vessel.positions[:common] - frozen.positions[:common]).max() > 0.1
    assert per_vessel.metrics.arrived and per_vessel.metrics.collisions == 0


def test_clearance_is_measured_to_where_the_obstacles_are(runs):
    run = runs[0]
    rows = run.obstacles_over_time
    assert rows.shape == (len(run.t), 3, 3)
    np.testing.assert_array_equal(rows, obstacle_rows_at(run.scenario.obstacle_tracks, run.t))
    # Brute force: the start, then 101 instants along each step's straight motion of the
    # vessels and the obstacles (the swept minimum lies at or below the finest sampling).
    t = np.linspace(0.0, 1.0, 101)[:, None, None, None]
    expected = [min(np.hypot(*(p - o[:2])) - o[2] for p in run.positions[0] for o in rows[0])]
    for k in range(1, len(run.t)):
        vessels = run.positions[k - 1] + t * (run.positions[k] - run.positions[k - 1])
        centres = rows[k - 1, :, :2] + t * (rows[k, :, :2] - rows[k - 1, :, :2])
        gaps = vessels[:, :, :, None, :] - centres[:, :, None, :, :]
        expected.append((np.hypot(gaps[..., 0], gaps[..., 1]) - rows[k, :, 2]).min())
    swept = min_clearance(run.positions, rows)
    assert np.all(swept <= np.array(expected) + 1e-12)
    np.testing.assert_allclose(swept, expected, rtol=0, atol=1e-7)
    assert run.metrics.min_clearance == pytest.approx(min(expected), abs=1e-7)


def test_moving_measures_equal_the_fixed_ones_for_rows_that_stay_put():
    rng = np.random.default_rng(4)
    positions = rng.uniform(-3, 3, (40, 5, 2))
    rows = np.column_stack([rng.uniform(-3, 3, (6, 2)), rng.uniform(0.1, 0.6, 6)])
    repeated = np.broadcast_to(rows, (40, 6, 3))
    np.testing.assert_array_equal(
        min_clearance(positions, repeated), min_clearance(positions, rows)
    )
    assert collision_count(positions, repeated, 0.25) == collision_count(positions, rows, 0.25)


def test_a_collision_with_a_moving_obstacle_is_counted_once_per_contact():
    # A vessel waits at the origin; an obstacle passes over it, then comes back.
    tracks = make_tracks(
        np.array([[-3.0, 0.0]]),
        np.array([0.5]),
        waypoints=[np.array([[3.0, 0.0]])],
        speeds=np.array([1.0]),
        cyclic=np.array([True]),
    )
    t = np.arange(0.0, 12.01, 0.1)
    positions = np.zeros((len(t), 1, 2))
    rows = obstacle_rows_at(tracks, t)
    assert collision_count(positions, rows, 0.25) == 2
    assert collision_count(positions, rows[:1, :, :].repeat(len(t), 0), 0.25) == 0
    # The large-fleet path counts the same.
    many = np.zeros((len(t), 70, 2))
    many[:, :, 1] = 10.0 + np.arange(70)  # far away, except vessel 0
    many[:, 0] = 0.0
    assert collision_count(many, rows, 0.25) == 2


def test_the_figures_draw_the_tracks_and_the_obstacles_where_they_are(runs):
    run = runs[0]
    rows = run.obstacles_over_time
    figure = figure_trajectories(run)
    artists = {a.get_gid(): a for a in figure.axes[0].get_children() if a.get_gid()}
    assert "obstacle_track:0" not in artists
    for k in (1, 2):
        track = artists[f"obstacle_track:{k}"]
        np.testing.assert_array_equal(track.get_xdata(), rows[:, k, 0])
        np.testing.assert_array_equal(track.get_ydata(), rows[:, k, 1])
        np.testing.assert_array_equal(artists[f"obstacle:{k}"].center, rows[-1, k, :2])
    arrival = figure_arrival(run)
    step = run.metrics.arrival_step
    artists = {a.get_gid(): a for a in arrival.axes[0].get_children() if a.get_gid()}
    np.testing.assert_array_equal(artists["obstacle:1"].center, rows[step, 1, :2])
    separation = figure_separation(run)
    (line,) = [a for a in separation.axes[1].get_lines() if a.get_gid() == "min_clearance"]
    np.testing.assert_array_equal(line.get_ydata(), min_clearance(run.positions, rows))


def test_the_visualiser_moves_the_moving_obstacles_only(scenario):
    meshcat = RecordingMeshcat()
    spec = SceneSpec(
        names=scenario.names,
        leader=0,
        obstacles=scenario.obstacle_array,
        goal=np.asarray(scenario.goal),
        goal_tolerance=0.5,
        hull_radius=0.25,
        detection_range=1.5,
        edges=[],
        communication_range=None,
        initial_positions=scenario.initial_poses[:, :2],
        time_step=0.1,
        influence_range=1.0,
        tracks=scenario.obstacle_tracks,
    )
    visualizer = FleetVisualizer(meshcat, spec)
    publish(visualizer, np.zeros((3, 5)), 20.0)
    (moved,) = [a for a in meshcat.find("SetTransform", f"{ROOT}/obstacles/1") if len(a) == 3]
    np.testing.assert_allclose(moved[1].translation(), [8.0, 0.0, 0.2], atol=1e-12)
    assert moved[2] == pytest.approx(20.025)  # step 200, a quarter frame in
    (influence,) = [
        a for a in meshcat.find("SetTransform", f"{ROOT}/obstacles/1_influence") if len(a) == 3
    ]
    np.testing.assert_allclose(influence[1].translation(), [8.0, 0.0, 0.0], atol=1e-12)
    assert [a for a in meshcat.find("SetTransform", f"{ROOT}/obstacles/0") if len(a) == 3] == []


def test_a_fixed_field_builds_sensors_without_tracks(scenario):
    fixed = copy.deepcopy(scenario)
    fixed.obstacles = [ObstacleConfig(position=[6.0, 0.8], radius=0.4)]
    assert not fixed.has_moving_obstacles
    assert not fixed.obstacle_tracks.moving.any()


def test_the_safety_filter_and_orca_see_the_obstacles_where_they_are(scenario):
    tracks = scenario.obstacle_tracks
    params = cbf_params(scenario)
    assert params.obstacle_speed == pytest.approx(0.45, abs=1e-15)  # the fastest track
    assert cbf_rate(scenario) == max_rate(0.5, 0.5, 0.1, obstacle_speed=0.45)
    fixed = dataclasses.replace(params, obstacle_speed=0.0)
    assert params.obstacle_reach(0.25) > fixed.obstacle_reach(0.25)  # senses farther
    rows, velocities = scenario_obstacles(scenario)(12.3)
    np.testing.assert_array_equal(rows, obstacle_rows_at(tracks, 12.3))
    np.testing.assert_array_equal(velocities, step_velocities(tracks, 12.3, 0.1))
    _, polygons, moving_at = orca_parts(scenario)
    # Only the fixed buoy is a polygon (at its place, grown by half ORCA's margin).
    orca = scenario.avoidance.orca
    buoy = np.array([[6.0, 0.8, 0.4 + orca.margin / 2.0]])
    np.testing.assert_array_equal(polygons.point, disc_polygons(buoy, orca.polygon_tolerance).point)
    moving, moving_velocities = moving_at(12.3)
    grown = obstacle_rows_at(tracks, 12.3)[1:]
    grown[:, 2] += orca.margin / 2.0
    np.testing.assert_array_equal(moving, grown)
    np.testing.assert_array_equal(moving_velocities, step_velocities(tracks, 12.3, 0.1)[1:])


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["per_vessel", "vectorized"])
def test_the_cbf_filter_keeps_its_margin_from_crossing_obstacles(scenario, mode):
    filtered = copy.deepcopy(scenario)
    filtered.fleet_mode, filtered.safety.filter = mode, "cbf"
    result = simulate(filtered, progress=False)
    margin = filtered.safety.margin
    hull = filtered.hull_radius
    clearance = min_clearance(result.positions, result.obstacles_over_time)
    assert clearance.min() - hull >= margin - 1e-9
    assert result.metrics.min_separation - 2 * hull >= margin - 1e-9
    assert result.metrics.collisions == 0 and result.metrics.filter_event_count == 0
