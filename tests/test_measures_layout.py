"""The measures' cheaper formulations give the numbers of the plain ones, bit for bit.

Every distance is ``sqrt(dx² + dy²)`` written out instead of a sum over an axis of two or
``np.linalg.norm`` (formation errors coordinate by coordinate); the minimum separation is
the root of the smallest square; and the metrics run on :func:`planar` positions (an ``x``
plane and a ``y`` plane) instead of the states' strided view. Each must change nothing.
"""

import numpy as np
import pytest

from usv_drake.analysis import measures

from .test_neighbour_lists import mixed_fleet


def awkward_vectors(seed: int) -> np.ndarray:
    """2-vectors of every magnitude, with zeros, signed zeros, ties and subnormals."""
    rng = np.random.default_rng(seed)
    vectors = rng.normal(size=(4000, 2)) * 10.0 ** rng.integers(-160, 160, size=(4000, 1))
    vectors[:50] = 0.0
    vectors[50:100, 0] = -0.0
    vectors[100:150] = 5e-324
    vectors[150:200, 1] = vectors[150:200, 0]
    return vectors


@pytest.mark.parametrize("seed", range(3))
def test_formation_error_lengths_round_as_numpy_norm_of_the_errors(seed):
    positions = awkward_vectors(seed).reshape(200, 20, 2)
    offsets = awkward_vectors(seed + 10)[:20]
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):  # beyond the doubles
        for leader in (0, 7):
            ours = measures.formation_error_lengths(positions, offsets, leader)
            errors = measures.formation_errors(positions, offsets, leader)
            assert ours.tobytes() == np.linalg.norm(errors, axis=-1).tobytes()
            assert ours.tobytes() == np.sqrt(np.sum(errors * errors, axis=-1)).tobytes()
            planes = measures.planar(positions)
            assert measures.formation_error_lengths(planes, offsets, leader).tobytes() == (
                ours.tobytes()
            )


def test_planar_positions_are_the_same_positions_stored_as_two_planes():
    positions, _ = mixed_fleet(0)
    states = np.concatenate([positions, np.ones(positions.shape[:2] + (3,))], axis=-1)
    strided = states[..., :2]
    planes = measures.planar(strided)
    assert planes.shape == strided.shape and np.array_equal(planes, strided)
    assert planes[..., 0].flags.c_contiguous and planes[..., 1].flags.c_contiguous
    assert not np.shares_memory(planes, states)


@pytest.mark.parametrize("seed", range(3))
def test_every_measure_gives_the_same_bits_from_planar_and_strided_positions(seed):
    positions, obstacles = mixed_fleet(seed)
    states = np.concatenate([positions, np.zeros(positions.shape[:2] + (3,))], axis=-1)
    strided, planes = states[..., :2], measures.planar(states[..., :2])
    offsets = np.random.default_rng(seed).normal(size=(positions.shape[1], 2))
    goal = np.array([3.0, 4.0])
    for function, args in [
        (measures.min_separation, ()),
        (measures.min_clearance, (obstacles,)),
        (measures.path_lengths, ()),
        (measures.slot_errors, (offsets, goal)),
        (measures.formation_errors, (offsets, 2)),
    ]:
        expected = function(strided, *args)
        assert function(planes, *args).tobytes() == expected.tobytes(), function.__name__
    count = measures.collision_count(strided, obstacles, 0.2)
    assert measures.collision_count(planes, obstacles, 0.2) == count > 20


def test_the_cheaper_formulas_match_the_old_ones_on_a_fleet_of_every_speed():
    positions, obstacles = mixed_fleet(1)
    steps = np.diff(positions, axis=0)
    assert (
        measures.path_lengths(positions).tobytes()
        == np.sqrt(np.sum(steps * steps, axis=-1)).sum(axis=0).tobytes()
    )
    offsets, goal = np.full((positions.shape[1], 2), 0.5), np.array([1.0, -2.0])
    slots = np.linalg.norm(goal[None, None, :] + offsets[None] - positions, axis=-1)
    assert measures.slot_errors(positions, offsets, goal).tobytes() == slots.tobytes()
