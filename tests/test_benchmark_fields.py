"""The benchmark's families: seeded, clear of the fleet, and feasible as they claim."""

import numpy as np
import pytest
from scipy import ndimage

from usv_drake.model.benchmark_fields import (
    BUOY_RADIUS,
    CLEAR_MARGIN,
    FAMILIES,
    Fleet,
    benchmark_field,
    draw_route,
    formation_width,
)
from usv_drake.model.chart_planner import shortest_path
from usv_drake.scenario.loading import load_scenario
from usv_drake.scenario.variants import scenario_with_field

SEEDS = range(25)
STATIC = ("corridor", "cup", "on_line", "gap", "clutter", "maze")


@pytest.fixture(scope="module")
def paper():
    return load_scenario("scenarios/paper.yaml")


@pytest.fixture(scope="module")
def fleet(paper):
    return Fleet(
        positions=paper.initial_poses[:, :2],
        offsets=paper.offsets,
        leader=paper.leader_index,
        hull_radius=paper.hull_radius,
        base_goal=np.asarray(paper.goal, float),
    )


def keep_clear(fleet, goal):
    return np.vstack([fleet.positions, goal + fleet.offsets])


def free_components(points, obstacles, hull, resolution=0.05):
    """Labels of the free space of hull-grown obstacles on a grid, and each point's label."""
    low = np.minimum(points.min(0), obstacles[:, :2].min(0)) - 12.0
    high = np.maximum(points.max(0), obstacles[:, :2].max(0)) + 12.0
    xs = np.arange(low[0], high[0], resolution)
    ys = np.arange(low[1], high[1], resolution)
    free = np.ones((len(xs), len(ys)), bool)
    for x, y, r in obstacles:
        reach = r + hull
        i0, i1 = np.searchsorted(xs, [x - reach - resolution, x + reach + resolution])
        j0, j1 = np.searchsorted(ys, [y - reach - resolution, y + reach + resolution])
        gx, gy = np.meshgrid(xs[i0:i1], ys[j0:j1], indexing="ij")
        free[i0:i1, j0:j1] &= np.hypot(gx - x, gy - y) > reach
    labels, _ = ndimage.label(free)
    cells = np.round((points - low) / resolution).astype(int)
    return labels[cells[:, 0], cells[:, 1]]


@pytest.mark.slow
@pytest.mark.parametrize("family", list(FAMILIES))
def test_fields_are_seeded_and_clear_of_starts_and_slots(family, fleet):
    for seed in SEEDS:
        field = benchmark_field(family, seed, fleet)
        again = benchmark_field(family, seed, fleet)
        np.testing.assert_array_equal(field.obstacles, again.obstacles)
        np.testing.assert_array_equal(field.velocities, again.velocities)
        assert field.seed == seed and field.family == family
        assert len(field.obstacles) > 0
        points = keep_clear(fleet, field.goal)
        gaps = points[:, None] - field.obstacles[None, :, :2]
        surface = np.hypot(gaps[..., 0], gaps[..., 1]) - field.obstacles[None, :, 2]
        assert surface.min() >= CLEAR_MARGIN - 1e-12
    # Different seeds give different fields, and the same seed the same route in every family.
    assert not np.array_equal(
        benchmark_field(family, 0, fleet).obstacles, benchmark_field(family, 1, fleet).obstacles
    )
    goals = {tuple(benchmark_field(f, 3, fleet).goal) for f in FAMILIES}
    assert len(goals) == 1


@pytest.mark.slow
@pytest.mark.parametrize("family", STATIC)
def test_every_start_connects_to_its_slot_around_hull_grown_obstacles(family, fleet):
    for seed in SEEDS:
        field = benchmark_field(family, seed, fleet)
        count = len(fleet.positions)
        labels = free_components(keep_clear(fleet, field.goal), field.obstacles, fleet.hull_radius)
        assert np.all(labels > 0)
        np.testing.assert_array_equal(labels[:count], labels[count:])


def test_corridor_draws_the_original_benchmark_fields(paper, fleet):
    # Field 0 as the original corridor generator drew it (checked equal on seeds 0-299
    # before that generator was removed): the benchmark's history stays comparable.
    field = benchmark_field("corridor", 0, fleet)
    np.testing.assert_allclose(field.goal, [9.427903466347967, 16.311092446969], rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        field.obstacles[:2],
        [
            [2.3928555698805636, 10.162026007309432, 1.0],
            [1.864256706902927, 2.3002225187438676, 0.3],
        ],
        rtol=0,
        atol=1e-12,
    )


def test_a_scenario_takes_the_field_and_its_moving_obstacles(paper, fleet):
    for family in FAMILIES:
        field = benchmark_field(family, 3, fleet)
        scenario = scenario_with_field(paper, 3, family)
        np.testing.assert_array_equal(scenario.goal, field.goal)
        np.testing.assert_array_equal(scenario.obstacle_array, field.obstacles)
        tracks = scenario.obstacle_tracks
        np.testing.assert_array_equal(tracks.velocity, field.velocities)
        assert scenario.has_moving_obstacles == (family == "crossing")


def segment_distance(points, start, end):
    axis = end - start
    t = np.clip((points - start) @ axis / (axis @ axis), 0.0, 1.0)
    return np.hypot(*(points - start - t[:, None] * axis).T)


def test_cups_lie_across_the_route_and_are_walls(fleet):
    for seed in SEEDS:
        field = benchmark_field("cup", seed, fleet)
        start = fleet.positions[fleet.leader]
        # The straight route runs into a cup (hull-grown).
        d = segment_distance(field.obstacles[:, :2], start, field.goal)
        assert d.min() < BUOY_RADIUS + fleet.hull_radius
        # Neighbouring buoys leave no gap a hull can pass.
        centres = field.obstacles[:, :2]
        nearest = np.sort(np.hypot(*(centres[:, None] - centres[None]).transpose(2, 0, 1)), 1)[:, 1]
        assert np.all(nearest - 2 * BUOY_RADIUS < 2 * fleet.hull_radius)


def test_a_maze_is_closed_and_its_one_way_is_longer_than_twice_the_line(fleet):
    hull = fleet.hull_radius
    start = fleet.positions[fleet.leader]
    for seed in range(2):
        field = benchmark_field("maze", seed, fleet)
        # The box closes the fleet in: a point far outside is in another component.
        outside = field.obstacles[:, :2].min(axis=0) - 5.0
        points = np.vstack([keep_clear(fleet, field.goal), outside])
        labels = free_components(points, field.obstacles, hull)
        assert labels[-1] != labels[0] and np.all(labels[:-1] == labels[0])
        centres = field.obstacles[:, :2]
        nearest = np.sort(np.hypot(*(centres[:, None] - centres[None]).transpose(2, 0, 1)), 1)[:, 1]
        assert np.all(nearest - 2 * BUOY_RADIUS < 2 * hull)
        path = shortest_path(start, field.goal, field.obstacles, (hull,))
        assert path.length > 2.0 * np.hypot(*(field.goal - start))


@pytest.mark.slow
def test_on_line_obstacles_sit_on_the_start_goal_line(fleet):
    for seed in range(200):
        field = benchmark_field("on_line", seed, fleet)
        d = segment_distance(field.obstacles[:, :2], fleet.positions[fleet.leader], field.goal)
        assert d.max() < 1e-9
        assert 3 <= len(field.obstacles) <= 6


def test_gap_is_wider_than_a_hull_and_narrower_than_the_formation(fleet):
    widths = []
    for seed in SEEDS:
        field = benchmark_field("gap", seed, fleet)
        route = draw_route(np.random.default_rng(seed), fleet)
        centres = field.obstacles[:, :2]
        across = np.sort((centres - route.start) @ route.across)
        surface_gaps = np.diff(across) - 2 * BUOY_RADIUS
        wide = surface_gaps[surface_gaps >= 2 * fleet.hull_radius]
        assert len(wide) == 1  # one gap; elsewhere no hull passes
        assert wide[0] == pytest.approx(field.gap_width, abs=1e-9)
        assert 2 * fleet.hull_radius + 0.3 <= field.gap_width < formation_width(fleet, route)
        assert across[0] < -7.0 and across[-1] > 7.0  # the wall reaches 8 m each side
        widths.append(field.gap_width)
    assert max(widths) - min(widths) > 0.5  # the width is drawn, not fixed


def test_a_fleet_too_narrow_for_a_gap_is_refused(fleet):
    single = fleet._replace(positions=fleet.positions[:1], offsets=fleet.offsets[:1] * 0, leader=0)
    with pytest.raises(ValueError, match="no gap fits"):
        benchmark_field("gap", 0, single)


def test_crossing_vessels_cross_the_route_at_their_speeds_and_miss_starts_and_slots(fleet):
    counts = set()
    for seed in SEEDS:
        field = benchmark_field("crossing", seed, fleet)
        route = draw_route(np.random.default_rng(seed), fleet)
        counts.add(len(field.obstacles))
        speed = np.hypot(*field.velocities.T)
        assert np.all((speed >= 0.2) & (speed <= 0.5))
        np.testing.assert_array_equal(field.obstacles[:, 2], fleet.hull_radius)
        points = keep_clear(fleet, field.goal)
        for (x, y, r), v in zip(field.obstacles, field.velocities, strict=True):
            unit = v / np.hypot(*v)
            rel = points - [x, y]
            miss = np.abs(rel[:, 0] * unit[1] - rel[:, 1] * unit[0])
            assert miss.min() >= r + fleet.hull_radius + CLEAR_MARGIN
            # Within 30° of square to the route, and it does cross it.
            assert abs(unit @ route.along) <= np.sin(np.pi / 6) + 1e-12
            side_now = ([x, y] - route.start) @ route.across
            side_later = ([x, y] + 200.0 * v - route.start) @ route.across
            assert side_now * side_later < 0
    assert counts == {1, 2, 3, 4}


def test_unknown_family_is_refused(fleet):
    with pytest.raises(KeyError, match="unknown benchmark family 'labyrinth'"):
        benchmark_field("labyrinth", 0, fleet)
