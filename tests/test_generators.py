"""Generators: formation shapes, topologies and obstacle fields, expanded at load time."""

import math

import numpy as np
import pytest

from usv_drake import InputError, scenario_from_yaml
from usv_drake.model.obstacle_fields import uniform_field
from usv_drake.model.topology import unreachable
from usv_drake.scenario.expansion import formation_offsets, topology_matrix


def nearest_gaps(offsets):
    gaps = np.linalg.norm(offsets[:, None, :] - offsets[None, :, :], axis=-1)
    np.fill_diagonal(gaps, np.inf)
    return gaps.min(axis=1)


@pytest.mark.parametrize("count", [1, 2, 7, 50, 1000])
@pytest.mark.parametrize("shape", ["line", "wedge", "circle", "grid"])
def test_every_shape_gives_count_distinct_slots_leader_first_at_zero(shape, count):
    offsets = formation_offsets(shape, count, spacing=1.5)
    assert offsets.shape == (count, 2)
    np.testing.assert_array_equal(offsets[0], [0.0, 0.0])
    if count > 1:
        assert nearest_gaps(offsets).min() >= 1.5 - 1e-9  # nobody closer than the spacing


def test_wedge_is_a_triangular_lattice_behind_the_leader():
    offsets = formation_offsets("wedge", 10, spacing=2.0)
    np.testing.assert_allclose(nearest_gaps(offsets), 2.0, atol=1e-12)
    assert np.all(offsets[1:, 0] < 0)  # everyone behind the leader
    rows = np.round(-offsets[:, 0] / (2.0 * math.sqrt(3) / 2)).astype(int)
    assert list(np.bincount(rows)) == [1, 2, 3, 4]
    # Ordered by distance from the leader.
    distance = np.linalg.norm(offsets, axis=1)
    assert np.all(np.diff(distance) >= -1e-12)


def test_line_circle_and_grid_geometry():
    line = formation_offsets("line", 5, spacing=1.0)
    np.testing.assert_allclose(line, [[0, 0], [0, 1], [0, -1], [0, 2], [0, -2]])
    circle = formation_offsets("circle", 101, spacing=1.0)
    radius = np.linalg.norm(circle[1:], axis=1)
    np.testing.assert_allclose(radius, 1 / (2 * math.sin(math.pi / 100)))
    np.testing.assert_allclose(nearest_gaps(circle[1:]), 1.0)
    grid = formation_offsets("grid", 12, spacing=1.0, columns=3)
    assert sorted(set(np.round(grid[:, 1], 9))) == [-1.0, 0.0, 1.0]
    assert sorted(set(np.round(grid[:, 0], 9))) == [-3.0, -2.0, -1.0, 0.0]


@pytest.mark.parametrize("kind", ["star", "chain", "tree", "knn"])
def test_every_generated_topology_has_a_spanning_tree_from_the_leader(kind):
    offsets = formation_offsets("wedge", 200, spacing=1.5)
    adjacency = topology_matrix(kind, offsets, branching=3, neighbours=4)
    assert adjacency.shape == (200, 200)
    assert np.all(np.diag(adjacency) == 0) and adjacency[0].sum() == 0
    assert unreachable(adjacency, 0) == []
    degrees = adjacency.sum(axis=1)[1:]
    expected = {"star": 1, "chain": 1, "tree": 1}.get(kind)
    if expected is not None:
        assert np.all(degrees == expected)
    else:
        assert degrees.max() == 4 and degrees[0] == 1  # vessel 2 has only the leader ahead


def test_tree_and_knn_structure():
    offsets = formation_offsets("line", 7, spacing=1.0)
    tree = topology_matrix("tree", offsets, branching=2)
    assert [int(np.flatnonzero(row)[0]) for row in tree[1:]] == [0, 0, 1, 1, 2, 2]
    knn = topology_matrix("knn", offsets, neighbours=2)
    # Vessel 4 (offset (0, 2)) listens to the two nearest ahead of it: (0, 1) and (0, 0).
    assert list(np.flatnonzero(knn[3])) == [0, 1]


def test_obstacle_field_is_seeded_and_keeps_its_clearance():
    keep = np.array([[0.0, 0.0], [5.0, 5.0]])
    field = uniform_field(np.array([-10, -10, 10, 10.0]), 60, (0.1, 0.5), 3, keep, 1.0)
    assert field.shape == (60, 3)
    again = uniform_field(np.array([-10, -10, 10, 10.0]), 60, (0.1, 0.5), 3, keep, 1.0)
    np.testing.assert_array_equal(field, again)
    other = uniform_field(np.array([-10, -10, 10, 10.0]), 60, (0.1, 0.5), 4, keep, 1.0)
    assert not np.array_equal(field, other)
    assert np.all((field[:, 2] >= 0.1) & (field[:, 2] <= 0.5))
    assert np.all(np.abs(field[:, :2]) <= 10)
    surface = np.linalg.norm(field[:, None, :2] - keep[None], axis=-1) - field[:, 2:3]
    assert surface.min() > 1.0


GENERATED = """
name: generated
goal: [30, 10]
generate:
  formation: {shape: wedge, count: 20, spacing: 1.5, start: [1, 2]}
  topology: {kind: knn, neighbours: 2}
  obstacles: {density: 0.05, region: [5, -5, 25, 15], radius: [0.2, 0.4], seed: 5}
obstacles: [{position: [40, 40], radius: 1.0}]
"""


def test_a_generate_section_expands_into_an_ordinary_scenario():
    scenario = scenario_from_yaml(GENERATED)
    assert scenario.names == [f"usv_{k}" for k in range(1, 21)]
    heading = math.atan2(8, 29)
    poses = scenario.initial_poses
    np.testing.assert_allclose(poses[0], [1, 2, heading])
    np.testing.assert_allclose(poses[:, :2] - [1, 2], scenario.offsets, atol=1e-12)
    # The wedge is turned toward the goal: every follower is behind the leader.
    forward = scenario.offsets @ [math.cos(heading), math.sin(heading)]
    assert np.all(forward[1:] < 0)
    assert scenario.topology.leader == 0
    # The explicit obstacle stays first; the field adds density × area of them.
    assert scenario.obstacles[0].position == [40.0, 40.0]
    assert len(scenario.obstacles) == 1 + round(0.05 * 20 * 20)
    assert scenario_from_yaml(GENERATED).obstacles == scenario.obstacles


@pytest.mark.parametrize(
    ("snippet", "key", "message"),
    [
        ("generate: {formation: {shape: hexagon}}", "generate.formation.shape", "must be one of"),
        ("generate: {formation: {count: 0}}", "generate.formation.count", "must be at least 1"),
        ("generate: {formation: {spacing: -1}}", "generate.formation.spacing", "positive"),
        (
            "generate: {formation: {count: 3}, topology: {kind: ring}}",
            "generate.topology.kind",
            "must be one of",
        ),
        (
            "generate: {formation: {shape: explicit, offsets: [[1, 0]]}}",
            "generate.formation.offsets",
            "must be [0, 0]",
        ),
        (
            "generate: {formation: {count: 3}, obstacles: {region: [0, 0, 1, 1]}}",
            "generate.obstacles",
            "exactly one of count and density",
        ),
        (
            "generate: {formation: {count: 3}, obstacles: {count: 5, region: [0, 0, -1, 1]}}",
            "generate.obstacles.region",
            "x_min < x_max",
        ),
        (
            "generate: {formation: {count: 3}, obstacles: {count: 5, region: [0, 0, 9, 9], "
            "radius: [2, 1]}}",
            "generate.obstacles.radius",
            "r_min ≤ r_max",
        ),
        (
            "generate: {formation: {count: 3}, obstacles: {count: 500, region: [-1, -1, 1, 1]}}",
            "generate.obstacles",
            "only 0 of 500 obstacles fit",
        ),
        (
            "vessels: [{pose: [0, 0, 0]}]\ngenerate: {formation: {count: 3}}",
            "generate.formation",
            "together with a vessels list",
        ),
        ("generate: {formation: {count: 3}}\nfleet_mode: fast", "fleet_mode", "must be one of"),
        (
            "generate: {formation: {count: 3}, obstacles: {count: 2, region: [2, -5, 8, 5], "
            "seed: -1}}",
            "generate.obstacles.seed",
            "must be at least 0, got -1",
        ),
    ],
)
def test_bad_generator_keys_are_named(snippet, key, message):
    with pytest.raises(InputError) as error:
        scenario_from_yaml("goal: [10, 0]\n" + snippet, source="gen.yaml")
    problems = error.value.problems
    assert any(p.key == key and message in p.message for p in problems), problems
